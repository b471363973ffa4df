"""A stage whose texture is too big for GL: one ModelError naming the model file, no GL object left alive,
and a play falls back to the plain background with that line."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from game.render.context import RenderContext
from game.render.stage_renderer import StageRenderer
from game.screens.stage_choice import FALLBACK_NOTE, open_stage
from game.stages import ModelError, find_stage

OBJ = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl skin\nf 1/1 2/2 3/3\n"


def _stage(root: Path, size: tuple[int, int]) -> Path:
    """An asset root with stage "tex": one triangle textured with a ``size`` PNG."""
    (root / "models").mkdir(parents=True)
    (root / "stages").mkdir()
    Image.new("RGB", size, (200, 30, 30)).save(root / "models" / "skin.png")
    (root / "models" / "m.mtl").write_text("newmtl skin\nKd 1 1 1\nmap_Kd skin.png\n")
    (root / "models" / "m.obj").write_text(OBJ)
    (root / "stages" / "tex.toml").write_text('name = "tex"\n[[models]]\npath = "models/m.obj"\n')
    return root / "stages"


def test_a_texture_over_the_drivers_limit_is_one_model_error(ctx: RenderContext, tmp_path: Path,
                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """A driver whose limit is below the loader's (here lowered to 64): the upload names the file."""
    stages = _stage(tmp_path, (128, 2))
    monkeypatch.setattr(ctx, "max_texture_size", 64)
    live = set(ctx.live_objects())
    with pytest.raises(ModelError) as caught:
        StageRenderer(ctx, find_stage("tex", [stages]))
    message = str(caught.value)
    assert message.startswith(f"{tmp_path / 'models' / 'm.obj'}: ") and "128x2" in message and "64" in message
    assert set(ctx.live_objects()) == live, "nothing of the half-built stage is left alive"
    assert not ctx.errors()
    renderer, problem = open_stage(ctx, "tex", [stages])
    assert renderer is None and "m.obj" in problem and problem.endswith(FALLBACK_NOTE)
    assert set(ctx.live_objects()) == live and not ctx.errors()


def test_a_100000_pixel_wide_texture_falls_back_with_one_line(ctx: RenderContext, tmp_path: Path) -> None:
    stages = _stage(tmp_path, (100000, 1))
    live = set(ctx.live_objects())
    renderer, problem = open_stage(ctx, "tex", [stages])
    assert renderer is None and "skin.png" in problem and "100000x1" in problem and "\n" not in problem
    assert set(ctx.live_objects()) == live and not ctx.errors()


def test_a_texture_within_the_limit_is_drawn(ctx: RenderContext, tmp_path: Path) -> None:
    renderer = StageRenderer(ctx, find_stage("tex", [_stage(tmp_path, (64, 2))]))
    assert [t.size for t in renderer.textures] == [(64, 2)]
    renderer.release()
