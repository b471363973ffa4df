"""The benchmark: run time against error for shadows and shading, frames per stage, timing, loading, reliability.

``python run_game.py bench [--quick] [--gpu-timers] --out DIR`` (``game.commands.bench``) writes bench.json,
bench.md and PNG plots. Modules: ``references`` and ``shadow_truth`` (numpy and ray-cast truths, shared with
the GL tests), ``scenes``, ``timers``, ``shadow_sweep``, ``dynamic``, ``shading``, ``sky``, ``frames``, ``timing``,
``loading``, ``soak`` and ``fuzz`` (reliability), ``autochart`` and ``realsongs`` (autochart on real music),
``run``, ``report``, ``plots``.
"""

