"""Fuzz campaigns: damaged replay, stage, settings, simfile and model files against the real loaders, and
hostile arguments to every command (``game.bench.fuzz_cli``).

Each target writes a valid base file into a folder, then hypothesis feeds ``damaged`` copies of it (bytes
deleted, replaced, repeated, swapped, cut off, deeply nested) to the loader. A case passes when it loads as a
sound item or fails with the target's error type and a message that starts with the file's path; anything
else (another exception, a message not naming the file, a broken item) is counted as a failure, and the run
goes on. hypothesis is a test extra: it is imported only when a campaign runs. Used by the bench's ``fuzz``
section and tests/fuzz.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

# Cases per target in the test suite (and the full bench), explicit examples aside.
CASES = {"replay": 3000, "stage": 3000, "settings": 3000, "simfile_ssc": 1500, "simfile_sm": 1500,
         "model_obj": 1500, "model_glb": 1500, "model_gltf": 1000}

# Bytes that matter to the formats under test (separators, quotes, signs, digits), mixed with random ones.
_SPECIAL = list(b"#:;,=.-+0123456789/\\[]{}\"'\n\r\t ") + [0, 0xFF, 0xC3]
_OPENERS = (b"[", b"{", b'{"a":', b"a=[", b"{a=")


def damaged(base: bytes, max_edits: int = 6) -> Any:
    """A hypothesis strategy: mostly ``base`` after 1..max_edits random edits; now and then random bytes or text.

    One of the edits is deep nesting: recursive parsers must not overflow the stack.
    """
    from hypothesis import strategies as st

    payload = st.binary(max_size=12) | st.lists(st.sampled_from(_SPECIAL), max_size=12).map(bytes)
    kinds = ("delete", "insert", "replace", "repeat", "truncate", "swap", "nest")

    def edit(draw: Callable[[Any], Any], data: bytes) -> bytes:
        at, span, kind = draw(st.integers(0, len(data))), draw(st.integers(0, 16)), draw(st.sampled_from(kinds))
        if kind == "delete":
            return data[:at] + data[at + span:]
        if kind == "insert":
            return data[:at] + draw(payload) + data[at:]
        if kind == "replace":
            return data[:at] + draw(payload) + data[at + span:]
        if kind == "repeat":
            return data[:at] + data[at:at + span] * draw(st.integers(2, 50)) + data[at:]
        if kind == "nest":
            return data[:at] + draw(st.sampled_from(_OPENERS)) * draw(st.integers(100, 5000)) + data[at:]
        if kind == "truncate":
            return data[:at]
        a, b = sorted((at, draw(st.integers(0, len(data)))))  # swap two spans
        return data[:a] + data[b:b + span] + data[a + span:b] + data[a:a + span] + data[b + span:]

    @st.composite
    def edited(draw: Callable[[Any], Any]) -> bytes:
        data = base
        for _ in range(draw(st.integers(1, max_edits))):
            data = edit(draw, data)
        return data

    text = st.text(max_size=200).map(lambda s: s.encode("utf-8", "surrogatepass"))
    return st.one_of(edited(), edited(), edited(), st.binary(max_size=200), text)


@dataclass(frozen=True)
class Campaign:
    """One target: the file that gets damaged, its valid contents, and the check of one load."""

    name: str
    path: Path
    base: bytes
    check: Callable[[Path], str | None]  # None: a sound item or a clear error; else the problem
    max_edits: int = 6
    examples: tuple[bytes, ...] = ()  # inputs tried before the random ones (earlier finds)


@dataclass
class FuzzResult:
    """What one campaign found."""

    target: str
    cases: int = 0
    failures: int = 0
    seconds: float = 0.0
    slowest_case_ms: float = 0.0
    first_failure: str | None = None  # the problem and the start of the input
    failure_kinds: dict[str, int] = field(default_factory=dict)  # problem's first word -> count


def _names_file(exc: Exception, path: Path) -> str | None:
    return None if str(exc).startswith(f"{path}: ") else f"message does not name the file: {exc}"


def _finite(*arrays: Any) -> bool:
    return all(np.isfinite(a).all() for a in arrays)


def _replay(tmp: Path) -> Campaign:
    from game.input.events import PanelEvent
    from game.input.replay import ReplayError, ReplayHeader, ReplayRecorder, load_replay

    recorder = ReplayRecorder(ReplayHeader("Song", "Hard", 9, "0" * 40, "2024-05-01T12:00:00+00:00", {"speed": 2.0}))
    recorder.extend(PanelEvent(i % 2, i % 4, i % 3 == 0, 0.25 * i) for i in range(12))
    recorder.save(tmp / "valid.jsonl")

    def check(path: Path) -> str | None:
        try:
            replay = load_replay(path)
        except ReplayError as exc:
            return _names_file(exc, path)
        times = [e.t for e in replay.events]
        return None if times == sorted(times) else "events out of time order"

    return Campaign("replay", tmp / "fuzzed.jsonl", (tmp / "valid.jsonl").read_bytes(), check,
                    examples=(b"[" * 100000 + b"\n",))  # found by the fuzzer: RecursionError escaped json.loads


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


def _stage(tmp: Path) -> Campaign:
    from game.scenes.stage import StageError, load_stage

    (tmp / "stages").mkdir()
    (tmp / "models").mkdir()
    (tmp / "models" / "box.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp / "models" / "loop.obj").symlink_to(tmp / "models" / "loop.obj")  # a link to itself

    def check(path: Path) -> str | None:
        try:
            stage = load_stage(path)
        except StageError as exc:
            return _names_file(exc, path)
        if not all(_finite(*stage.camera.pose(t)) for t in (0.0, 3.3, 1e7)):
            return "camera pose not finite"
        return None if all(_finite(ref.matrix()) for ref in stage.models) else "model matrix not finite"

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


def _simfile(tmp: Path, suffix: str) -> Campaign:
    import soundfile

    from game.chart.loader import SongLoadError, load_song

    folder = tmp / "Song"
    folder.mkdir()
    soundfile.write(str(folder / "song.ogg"), np.zeros(1600, dtype=np.float32), 8000, format="OGG", subtype="VORBIS")

    def check(path: Path) -> str | None:
        try:
            song = load_song(path.parent)
        except SongLoadError as exc:
            return _names_file(exc, path)
        if not song.charts:
            return "a song without charts"
        for chart in song.charts:
            notes = chart.notes
            if not (len(notes) and _finite(notes.time, notes.end_time)):
                return "no notes or times not finite"
            if not ((np.diff(notes.time) >= 0).all() and ((notes.panel >= 0) & (notes.panel < 4)).all()):
                return "notes out of order or panel out of range"
        return None

    # found by the fuzzer: a file cut after an escaping backslash made msdparser's lexer fail an assert
    return Campaign(f"simfile_{suffix[1:]}", folder / f"Song{suffix}", SIMFILES[suffix], check,
                    examples=(SIMFILES[suffix][:SIMFILES[suffix].index(b"#MUSIC") + 6] + b"\\",))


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
    from game.scenes.model import ModelError, load_model

    try:
        model = load_model(path)
    except ModelError as exc:
        return _names_file(exc, path)
    if not model.meshes:
        return "a model without meshes"
    for mesh in model.meshes:
        if not _finite(mesh.positions, mesh.normals, mesh.transform):
            return "mesh data not finite"
        if not (mesh.indices.size and int(mesh.indices.max()) < mesh.vertex_count):
            return "no indices or an index out of range"
    return None


def _model(tmp: Path, kind: str) -> Campaign:
    import trimesh
    from PIL import Image

    if kind == "obj":
        (tmp / "box.mtl").write_text("newmtl skin\nKd 0.8 0.2 0.1\nmap_Kd skin.png\n")
        Image.new("RGBA", (4, 4), (200, 40, 20, 255)).save(tmp / "skin.png")
        return Campaign("model_obj", tmp / "box.obj", OBJ, _check_model)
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
                    examples=(b"[" * 100000,))  # found by the fuzzer: RecursionError escaped json.loads


SETUPS: dict[str, Callable[[Path], Campaign]] = {
    "replay": _replay, "stage": _stage, "settings": _settings,
    "simfile_ssc": lambda tmp: _simfile(tmp, ".ssc"), "simfile_sm": lambda tmp: _simfile(tmp, ".sm"),
    "model_obj": lambda tmp: _model(tmp, "obj"), "model_glb": lambda tmp: _model(tmp, "glb"),
    "model_gltf": lambda tmp: _model(tmp, "gltf"),
}


def prepare(target: str, folder: Path) -> Campaign:
    """Write ``target``'s base files into ``folder`` (made if needed), the base file included."""
    folder.mkdir(parents=True, exist_ok=True)
    campaign = SETUPS[target](folder)
    campaign.path.write_bytes(campaign.base)
    return campaign


def run_campaign(campaign: Campaign, cases: int) -> FuzzResult:
    """The explicit examples, then ``cases`` hypothesis examples; every case is tried, failures are counted.

    Raises RuntimeError when the base file itself fails its check (the campaign would measure nothing).
    """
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
    @given(data=damaged(campaign.base, campaign.max_edits))
    def generated(data: bytes) -> None:
        one(data)

    generated()
    result.seconds = time.perf_counter() - start
    return result


def fuzz_all(folder: Path, cases: int | None = None, log: Callable[[str], None] = print) -> dict[str, Any]:
    """Every target (``cases`` each; None: the test suite's counts) in sub-folders of ``folder``.

    ``{"targets": [FuzzResult records]}``, or ``{"skipped": ...}`` when hypothesis is not installed.
    """
    try:
        import hypothesis  # noqa: F401 - a test extra: only its presence is checked here
    except ModuleNotFoundError:
        return {"skipped": "hypothesis not installed"}
    from hypothesis.configuration import set_hypothesis_home_dir

    records = []
    set_hypothesis_home_dir(folder / ".hypothesis")  # its cache goes there, not into the caller's working folder
    try:
        for target in SETUPS:
            result = run_campaign(prepare(target, folder / target), CASES[target] if cases is None else cases)
            log(f"fuzz: {target} {result.cases} cases, {result.failures} failures, {result.seconds:.1f} s")
            records.append(asdict(result))
        from game.bench.fuzz_cli import CLI_CASES, run_cli_campaign  # every command's arguments

        result = run_cli_campaign(folder / "cli_args", CLI_CASES if cases is None else cases)
        log(f"fuzz: cli_args {result.cases} cases, {result.failures} failures, {result.seconds:.1f} s")
        records.append(asdict(result))
    finally:
        set_hypothesis_home_dir(None)
    return {"targets": records}
