"""Cam2Dance: an open-source dance game (arrows, judging, a 3D stage and a virtual dancer)."""

__version__ = "0.1.0"
