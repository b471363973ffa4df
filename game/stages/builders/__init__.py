"""Procedural model builders: deterministic generators that write the bundled model files."""
