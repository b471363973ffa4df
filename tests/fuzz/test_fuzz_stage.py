"""Fuzz stage TOML: every damaged stage file loads (with a finite camera) or raises StageError naming it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, example, given, settings

from game.scenes.stage import StageDescriptor, StageError, load_stage
from tests.fuzz.mutations import damaged

CASES = 3000  # plus the explicit examples
STAGE = b"""
name = "club"
effect = "shadow"

[[models]]
path = "models/box.obj"
translate = [1.0, 0.0, -2.0]
rotate_y_deg = 90
scale = 2

[light]
position = [0, 8, 2]
color = [1.0, 0.9, 0.8]
inner_deg = 20
outer_deg = 30
ambient = 0.1

[camera]
fov = 50
near = 0.2
far = 150
path = [{ t = 0, position = [0, 2, 6], target = [0, 1, 0] }, { t = 4, position = [4, 2, 0] },
        { t = 8, position = [0, 2, 6], target = [0, 1, 0] }]
loop = true

[sky]
kind = "gradient"
top = [0.1, 0.2, 0.5]
clouds = { coverage = 0.5, scale = 30, wind = [1, 2] }

[effect_params]
map_size = 1024
ramp = "ramps/bands.png"
nested = { colors = ["#ff0000", "ramps/other.png"] }
"""


def test_damaged_stage_files(tmp_path: Path) -> None:
    (tmp_path / "stages").mkdir()
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "box.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "models" / "loop.obj").symlink_to(tmp_path / "models" / "loop.obj")  # a link to itself
    path = tmp_path / "stages" / "club.toml"
    path.write_bytes(STAGE)
    load_stage(path)  # the base case is valid

    @settings(max_examples=CASES, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=damaged(STAGE))
    @example(data=b"a = " + b"[" * 100000)
    @example(data=b"a = " + b"{b=" * 100000)
    @example(data=STAGE.replace(b"models/box.obj", b"models/\\u0000box.obj"))
    @example(data=STAGE.replace(b"models/box.obj", b"models/" + b"a" * 5000 + b".obj"))
    @example(data=STAGE.replace(b"models/box.obj", b"models/loop.obj"))
    def check(data: bytes) -> None:
        path.write_bytes(data)
        try:
            stage = load_stage(path)
        except StageError as exc:
            assert str(exc).startswith(f"{path}: "), exc
            return
        assert isinstance(stage, StageDescriptor)
        for t in (0.0, 3.3, 1e7):
            position, target = stage.camera.pose(t)
            assert np.isfinite(position).all() and np.isfinite(target).all()
        for ref in stage.models:
            assert np.isfinite(ref.matrix()).all()

    check()
