"""The GL tests' offscreen window and context: the ``gl_window`` and ``ctx`` fixtures live in tests/conftest.py
(one window per session, shared with the drawn-text fuzz campaign in tests/fuzz)."""
