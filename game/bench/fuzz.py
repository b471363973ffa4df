"""Fuzz campaigns: damaged replay, scores, stage, settings, simfile and model files against the real loaders;
drawn text and oversized images (``game.bench.fuzz_media``); hostile arguments to every command
(``game.bench.fuzz_cli``).

Each target writes a valid base file into a folder, then hypothesis feeds ``damaged`` copies of it (bytes
deleted, replaced, repeated, swapped, cut off, deeply nested) to the loader. A case passes when it loads as a
sound item or fails with the target's error type and a message that starts with the file's path; anything
else (another exception, a message not naming the file, a broken item) is counted as a failure, and the run
goes on. hypothesis is a test extra: it is imported only when a campaign runs. Used by the bench's ``fuzz``
section and tests/fuzz. The player's saved files (replays, scores) are set up in :mod:`game.bench.fuzz_saved`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from game.bench.fuzz_core import Campaign, FuzzResult, all_finite, damaged, names_file, one_short_line
from game.bench.fuzz_media import GL_SETUPS, image_campaign

if TYPE_CHECKING:
    from collections.abc import Iterator

    from game.render.context import RenderContext

# Cases per target in the test suite (and the full bench), explicit examples aside.
CASES = {"replay": 3000, "scores": 1500, "stage": 3000, "settings": 3000, "simfile_ssc": 1500, "simfile_sm": 1500,
         "model_obj": 1500, "model_glb": 1500, "model_gltf": 1000, "image": 200, "text": 150, "cli_args": 400}
DEFAULT_CASES = 1000  # a target of SETUPS not (yet) given its count in CASES

def _saved(target: str) -> Callable[[Path], Campaign]:
    """A target of the player's saved files, set up by game.bench.fuzz_saved (imported when it runs)."""

    def setup(tmp: Path) -> Campaign:
        from game.bench.fuzz_saved import SETUPS as SAVED

        return SAVED[target](tmp)

    return setup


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
filter = "gauss3"
"""


def _stage(tmp: Path) -> Campaign:
    from game.stages.stage import StageError, load_stage

    (tmp / "stages").mkdir()
    (tmp / "models").mkdir()
    (tmp / "models" / "box.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp / "models" / "loop.obj").symlink_to(tmp / "models" / "loop.obj")  # a link to itself

    def check(path: Path) -> str | None:
        try:
            stage = load_stage(path)
        except StageError as exc:
            return names_file(exc, path)
        if not all(all_finite(*stage.camera.pose(t)) for t in (0.0, 3.3, 1e7)):
            return "camera pose not finite"
        return None if all(all_finite(ref.matrix()) for ref in stage.models) else "model matrix not finite"

    examples = (b"a = " + b"[" * 100000, b"a = " + b"{b=" * 100000,
                STAGE.replace(b"models/box.obj", b"models/\\u0000box.obj"),
                STAGE.replace(b"models/box.obj", b"models/" + b"a" * 5000 + b".obj"),
                STAGE.replace(b"models/box.obj", b"models/loop.obj"))
    return Campaign("stage", tmp / "stages" / "club.toml", STAGE, check, examples=examples)


SETTINGS = b"""audio_offset_ms = -12.5
visual_delay_ms = 8.0
scroll_speed = 3.5
judge_preset = "itg"
judge_scale = 1.2
fail_enabled = false
volume = 0.5
width = 1920
height = 1080
fullscreen = true
vsync = false
default_stage = "campus"

[bindings.p1]
left = "a"
down = ["s", "down"]

[bindings.p2]
right = "l"
"""


# Numbers every setting must refuse with a warning: huge integers (no float holds them), 1e309 (inf), nan, inf,
# a bool, a string, a table; -0.0 is a number (0.0).
HOSTILE_NUMBERS = (b"1" * 400, b"-" + b"9" * 400, b"1e309", b"-1e309", b"nan", b"inf", b"-inf", b"-0.0", b"true",
                   b'"1"', b"{}", b"[1]", b"0x7fffffffffffffffffff", b"1_000_000_000_000_000_000_000")


def settings_examples() -> tuple[bytes, ...]:
    """Every setting given every hostile number, beside a valid file's other lines; and deep nesting."""
    from game.config import Settings

    lines = SETTINGS.splitlines(keepends=True)
    top = [line for line in lines if b"=" in line and not line.startswith(b"[")][:12]
    examples = [b"volume = " + b"[" * 100000, b"bindings = " + b"{a=" * 100000]
    for name in Settings.__dataclass_fields__:
        rest = b"".join(line for line in top if not line.startswith(name.encode() + b" "))
        examples += [rest + name.encode() + b" = " + value + b"\n" for value in HOSTILE_NUMBERS]
    return tuple(examples)


def _settings(tmp: Path) -> Campaign:
    import tomllib

    import tomli_w

    from game.config import Settings, load_settings, save_settings, settings_diff, settings_from_dict, validated

    def same(a: object, b: object) -> bool:  # TOML values compared as written (nan is nan)
        return b is not None and tomli_w.dumps({"v": a}) == tomli_w.dumps({"v": b})

    def usable(name: str, value: object) -> object:  # the value the setting takes from it, or None
        try:
            return validated(name, value)
        except (ValueError, AttributeError):
            return None

    def check(path: Path) -> str | None:
        data = path.read_bytes()
        loaded, warnings = load_settings(path)  # never raises: defaults where the file is broken
        unnamed = [w for w in warnings if not w.startswith(f"{path}: ")]
        if unnamed:
            return f"warning does not name the file: {unnamed[0]}"
        # whatever was kept is valid: what would be saved reads back unchanged, without a warning
        if settings_from_dict(tomllib.loads(tomli_w.dumps(settings_diff(loaded)))) != (loaded, []):
            return "kept settings do not read back unchanged"
        aside = sorted(path.parent.glob(f"{path.name}.corrupt-*"))
        if aside:  # a broken file: kept byte for byte, and nothing written in its place
            kept = len(aside) == 1 and aside[0].read_bytes() == data and not path.exists()
            for leftover in aside:
                leftover.unlink()
            return None if kept else "a broken file was not kept aside byte for byte"
        if not path.exists():
            return "the file was removed" if data else None
        before = tomllib.loads(data.decode("utf-8"))
        save_settings(loaded, path)  # nothing the player wrote is lost by saving
        after = tomllib.loads(path.read_text(encoding="utf-8"))
        lost = [k for k, v in before.items() if k not in after and usable(k, v) != getattr(Settings(), k, None)]
        changed = [k for k, v in after.items() if k in before and not same(v, before[k])
                   and not same(v, usable(k, before[k]))]
        if lost or changed or load_settings(path)[0] != loaded:
            return f"saving lost or changed entries: {(lost + changed)[:3]}"
        return None

    return Campaign("settings", tmp / "settings.toml", SETTINGS, check, examples=settings_examples())


# Taps, a hold (2..3), a mine, a roll (4..3) and a lift over two measures of eighths.
NOTES = "1000\n0100\n2010\n0001\n1M00\n0100\n3010\n0001\n,\n1000\n0100\n0040\n0001\n0030\n0000\n000L\n0000\n;\n"
HEADER = "#TITLE:Test Song;\n#ARTIST:Test Artist;\n#MUSIC:song.ogg;\n#OFFSET:0.000;\n#BPMS:0.000=120.000;\n"
SIMFILES = {
    ".ssc": (f"#VERSION:0.83;\n{HEADER}#STOPS:1.5=0.25;\n#DELAYS:3=0.1;\n#WARPS:6=1;\n#FAKES:7=0.5;\n"
             f"#NOTEDATA:;\n#STEPSTYPE:dance-single;\n#DESCRIPTION:fuzz;\n#DIFFICULTY:Hard;\n#METER:8;\n#NOTES:\n{NOTES}"
             f"#NOTEDATA:;\n#STEPSTYPE:dance-single;\n#DESCRIPTION:;\n#DIFFICULTY:Easy;\n#METER:3;\n"
             f"#BPMS:0=150,4=75;\n#STOPS:2=0.5;\n#OFFSET:0.1;\n#NOTES:\n{NOTES}").encode(),
    ".sm": (f"{HEADER}#STOPS:1.5=0.25;\n#DISPLAYBPM:120;\n#SAMPLESTART:1.0;\n"
            f"#NOTES:\n     dance-single:\n     fuzz:\n     Hard:\n     8:\n     0,0,0,0,0:\n{NOTES}").encode(),
}


SIMFILE_SECONDS = 2.0  # the longest one damaged simfile may take to load or be refused (real ones: ms)


def _simfile(tmp: Path, suffix: str) -> Campaign:
    import soundfile

    from game.bench.fuzz_examples import check_song, simfile_examples
    from game.chart.loader import SongLoadError, load_song

    folder = tmp / "Song"
    folder.mkdir()
    soundfile.write(str(folder / "song.ogg"), np.zeros(1600, dtype=np.float32), 8000, format="OGG", subtype="VORBIS")

    def check(path: Path) -> str | None:
        start = time.perf_counter()
        try:
            song = load_song(path.parent)
        except SongLoadError as exc:
            problem = one_short_line(exc, path)
        else:
            problem = check_song(song)
        if problem is None and time.perf_counter() - start > SIMFILE_SECONDS:
            problem = f"slow: {time.perf_counter() - start:.1f} s"
        return problem

    return Campaign(f"simfile_{suffix[1:]}", folder / f"Song{suffix}", SIMFILES[suffix], check,
                    examples=simfile_examples(SIMFILES[suffix]))


OBJ = b"""mtllib box.mtl
o box
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
usemtl skin
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/3/1
f -1/-1/-1 -2/-2/-1 -3/-3/-1
"""


def _check_model(path: Path) -> str | None:
    from game.stages.model import ModelError, load_model

    try:
        model = load_model(path)
    except ModelError as exc:
        return one_short_line(exc, path)
    if not model.meshes:
        return "a model without meshes"
    for mesh in model.meshes:  # what is uploaded is float32: it must be finite as float32
        uvs = () if mesh.uvs is None else (mesh.uvs,)
        if not all_finite(mesh.positions, mesh.normals, mesh.transform.astype(np.float32), *uvs):
            return "mesh data not finite as float32"
        if not (mesh.indices.size and int(mesh.indices.max()) < mesh.vertex_count):
            return "no indices or an index out of range"
    return None


def _model(tmp: Path, kind: str) -> Campaign:
    import trimesh
    from PIL import Image

    from game.bench.fuzz_examples import gltf_examples, obj_examples

    if kind == "obj":
        (tmp / "box.mtl").write_text("newmtl skin\nKd 0.8 0.2 0.1\nmap_Kd skin.png\n")
        Image.new("RGBA", (4, 4), (200, 40, 20, 255)).save(tmp / "skin.png")
        return Campaign("model_obj", tmp / "box.obj", OBJ, _check_model, examples=obj_examples(OBJ))
    if kind == "glb":
        box = trimesh.creation.box()
        box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(1).random((len(box.vertices), 2)),
                                                   image=Image.new("RGB", (4, 4), (10, 200, 30)))
        scene = trimesh.Scene()
        scene.add_geometry(box, node_name="a", transform=trimesh.transformations.translation_matrix([1, 0, 0]))
        scene.add_geometry(trimesh.creation.icosphere(1), node_name="b")
        return Campaign("model_glb", tmp / "scene.glb", scene.export(file_type="glb"), _check_model, max_edits=3)
    files = trimesh.Scene(trimesh.creation.box()).export(file_type="gltf")  # JSON plus a separate buffer
    for name, data in files.items():
        (tmp / name).write_bytes(data)
    return Campaign("model_gltf", tmp / "model.gltf", files["model.gltf"], _check_model, max_edits=4,
                    examples=(b"[" * 100000, *gltf_examples(files["model.gltf"])))  # "[": RecursionError once


SETUPS: dict[str, Callable[[Path], Campaign]] = {
    "replay": _saved("replay"), "scores": _saved("scores"), "stage": _stage, "settings": _settings,
    "simfile_ssc": lambda tmp: _simfile(tmp, ".ssc"), "simfile_sm": lambda tmp: _simfile(tmp, ".sm"),
    "model_obj": lambda tmp: _model(tmp, "obj"), "model_glb": lambda tmp: _model(tmp, "glb"),
    "model_gltf": lambda tmp: _model(tmp, "gltf"), "image": image_campaign,
}


def prepare(target: str, folder: Path, ctx: RenderContext | None = None) -> Campaign:
    """Write ``target``'s base files into ``folder`` (made if needed), the base file included; GL targets
    (``GL_SETUPS``) need ``ctx``."""
    folder.mkdir(parents=True, exist_ok=True)
    campaign = GL_SETUPS[target](folder, ctx) if target in GL_SETUPS else SETUPS[target](folder)
    campaign.path.write_bytes(campaign.base)
    return campaign


def run_campaign(campaign: Campaign, cases: int) -> FuzzResult:
    """The explicit examples, then ``cases`` hypothesis examples; every case is tried, failures are counted.

    Raises RuntimeError when the base file itself fails its check (the campaign would measure nothing).
    The campaign's ``cleanup`` runs at the end either way.
    """
    try:
        return _run(campaign, cases)
    finally:
        campaign.cleanup()


def _run(campaign: Campaign, cases: int) -> FuzzResult:
    from hypothesis import HealthCheck, given, settings

    problem = campaign.check(campaign.path)
    if problem is not None:
        raise RuntimeError(f"{campaign.path}: the valid base file fails: {problem}")
    result = FuzzResult(campaign.name)
    start = time.perf_counter()

    def one(data: bytes) -> None:
        campaign.path.write_bytes(data)
        t0 = time.perf_counter()
        try:
            problem = campaign.check(campaign.path)
        except Exception as exc:  # noqa: BLE001 - an unhandled exception is the failure being counted
            problem = f"{type(exc).__name__}: {str(exc)[:200]}"
        result.slowest_case_ms = max(result.slowest_case_ms, 1000 * (time.perf_counter() - t0))
        result.cases += 1
        if problem is not None:
            result.failures += 1
            kind = problem.split(":")[0]
            result.failure_kinds[kind] = result.failure_kinds.get(kind, 0) + 1
            if result.first_failure is None:
                result.first_failure = f"{problem} (input {data[:80]!r}, {len(data)} bytes)"

    for data in campaign.examples:
        one(data)

    @settings(max_examples=cases, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=campaign.strategy() if campaign.strategy else damaged(campaign.base, campaign.max_edits,
                                                                      campaign.tokens))
    def generated(data: bytes) -> None:
        one(data)

    generated()
    result.seconds = time.perf_counter() - start
    return result


def targets() -> list[str]:
    """Every fuzz target: those of ``CASES`` in its order, then any other of ``SETUPS`` or ``GL_SETUPS`` (a new
    target shows up in the campaigns and the bench report whichever table it is added to first)."""
    return [*CASES, *(target for target in (*SETUPS, *GL_SETUPS) if target not in CASES)]


def _run_target(target: str, folder: Path, cases: int, ctx: RenderContext | None) -> FuzzResult:
    """One target's campaign; a target without a set-up, or whose set-up or base file fails, is one failure."""
    if target == "cli_args":  # every command's arguments: its own campaign (hostile argv, real processes)
        from game.bench.fuzz_cli import run_cli_campaign

        return run_cli_campaign(folder / target, cases)
    if target not in SETUPS and target not in GL_SETUPS:
        return FuzzResult(target, failures=1, first_failure="no set-up: add it to game.bench.fuzz.SETUPS",
                          failure_kinds={"no set-up": 1})
    try:
        return run_campaign(prepare(target, folder / target, ctx), cases)
    except Exception as exc:  # noqa: BLE001 - one broken campaign must not hide the others' counts
        kind = type(exc).__name__
        return FuzzResult(target, failures=1, first_failure=f"{kind}: {str(exc)[:200]}", failure_kinds={kind: 1})


def fuzz_all(folder: Path, cases: int | None = None, log: Callable[[str], None] = print,
             ctx: RenderContext | None = None) -> dict[str, Any]:
    """Every target (``cases`` each; None: the test suite's counts, ``DEFAULT_CASES`` for a target not in
    ``CASES``) in sub-folders of ``folder``; the GL targets draw on ``ctx`` (without one, on a hidden window of
    their own; skipped without OpenGL).

    ``{"targets": [FuzzResult records], "cases": total, "failures": total}``, or ``{"skipped": ...}`` when
    hypothesis is not installed.
    """
    try:
        import hypothesis  # noqa: F401 - a test extra: only its presence is checked here
    except ModuleNotFoundError:
        return {"skipped": "hypothesis not installed"}
    from hypothesis.configuration import set_hypothesis_home_dir

    records = []
    set_hypothesis_home_dir(folder / ".hypothesis")  # its cache goes there, not into the caller's working folder
    try:
        with gl_context(ctx) as gl:
            for target in targets():
                if target in GL_SETUPS and gl is None:
                    log(f"fuzz: {target}: skipped, no OpenGL")
                    continue
                result = _run_target(target, folder, CASES.get(target, DEFAULT_CASES) if cases is None else cases,
                                     gl)
                problem = f" (first: {result.first_failure[:160]})" if result.failures else ""
                log(f"fuzz: {target}: {result.cases} cases, {result.failures} failures, {result.seconds:.1f} s"
                    f"{problem}")
                records.append(asdict(result))
    finally:
        set_hypothesis_home_dir(None)
    total_cases, total_failures = sum(r["cases"] for r in records), sum(r["failures"] for r in records)
    log(f"fuzz: all {len(records)} targets: {total_cases} cases, {total_failures} failures")
    return {"targets": records, "cases": total_cases, "failures": total_failures}


@contextmanager
def gl_context(ctx: RenderContext | None) -> Iterator[RenderContext | None]:
    """``ctx``, or the context of a hidden window made (and closed) here; None when there is no OpenGL."""
    if ctx is not None:
        yield ctx
        return
    from game.render.window import GLUnavailableError, Window

    try:
        window = Window.create(size=(64, 64), title="cam2dance-fuzz", headless=True, vsync=False)
    except GLUnavailableError:
        yield None
        return
    try:
        yield window.ctx
    finally:
        window.close()
