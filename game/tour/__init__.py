"""The screen tour: ``record`` (its report and clocks), ``script`` (the legs, driven by key events) and
``runner`` (each leg a fresh App on the real screens). The command is ``game.commands.tour``."""
