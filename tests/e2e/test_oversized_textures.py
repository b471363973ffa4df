"""A stage with a texture wider than any GL allows: ``stages`` lists it broken with one line naming the
image, ``render`` exits 2 with that line and no traceback (it used to pass one and crash the other)."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

OBJ = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl skin\nf 1/1 2/2 3/3\n"


def _wide_stage(root: Path) -> Path:
    (root / "models").mkdir(parents=True)
    (root / "stages").mkdir()
    Image.new("RGB", (100000, 1), (200, 30, 30)).save(root / "models" / "wide.png")
    (root / "models" / "m.mtl").write_text("newmtl skin\nKd 1 1 1\nmap_Kd wide.png\n")
    (root / "models" / "m.obj").write_text(OBJ)
    (root / "stages" / "wide.toml").write_text('name = "wide"\n[[models]]\npath = "models/m.obj"\n')
    return root / "stages"


def test_stages_and_render_refuse_the_texture_in_one_line(game, tmp_path: Path) -> None:
    stages = _wide_stage(tmp_path / "extra")
    listing = game("stages", "--stages-dir", str(stages))
    broken = [line for line in listing.stdout.splitlines() if line.startswith(f"BROKEN {stages / 'wide.toml'}")]
    assert len(broken) == 1 and "wide.png" in broken[0] and "100000x1" in broken[0], listing.stdout
    out = tmp_path / "never.png"
    result = game("render", "--stages-dir", str(stages), "--stage", "wide", "--out", str(out), expect=2)
    assert len(result.stderr.strip().splitlines()) == 1 and "wide.png" in result.stderr, result.stderr  # errors: stderr
    assert "Traceback" not in result.stderr and not out.exists()
