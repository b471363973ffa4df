"""Stage descriptors: a stage is a TOML file naming its models, light, camera, sky and effect.

Paths inside a stage file are relative to its asset root: the folder above the one holding the TOML
(``assets/`` for ``assets/stages/simple.toml``, so a model is ``"models/simple_floor.glb"``). A path that
is absolute, or that leaves the root (``../``, a symlink pointing out), is refused. Every value is
checked here, ``[effect_params]`` too: against the selected effect's parameter type
(``game.stages.effect_params``), so a misspelt filter is refused when the stage loads, not when it is drawn.
A string in ``[effect_params]`` that looks like a file name (``"ramps/three.png"``: no spaces, ends in a
letter-led extension) is an asset path too: it is resolved the same way and handed to the effect as a
``Path``. Problems raise ``StageError("<file>: <problem>")``. Pure data and numpy: no GL.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from game.messages import quoted
from game.numeric import NumberError, finite_float
from game.paths import PathRefused, inside
from game.stages.effect_params import EFFECT_NAMES, parse_effect_params
from game.stages.model import FORMATS
from game.userfile import read_user_text

SKY_KINDS = ("gradient", "none")
SKY_MIN_RESOLUTION = 0.125  # coarser than 1/8 of the frame the clouds smear
_NAME = re.compile(r"^[a-z0-9][a-z0-9_-]*$")
_FILE_NAME = re.compile(r"^\S+\.[A-Za-z][A-Za-z0-9]{0,4}$")
Vec3 = tuple[float, float, float]
STAGE_READ_LIMIT = 4 << 20  # bytes: a stage file is a few kB
FRAMED_ASPECT = 16 / 9  # the frame shape stages frame their dancer for (CameraDesc.screen_x)


class StageError(Exception):
    """A stage file cannot be used; the message names the file and the problem."""


@dataclass(frozen=True)
class ModelRef:
    """One model placed on the stage: world = translate @ rotate_y @ scale @ model."""

    path: Path
    translate: Vec3 = (0.0, 0.0, 0.0)
    rotate_y_deg: float = 0.0
    scale: Vec3 = (1.0, 1.0, 1.0)
    static: bool = True
    outline: bool = True
    casts_shadow: bool = True

    def matrix(self) -> np.ndarray:
        """The 4x4 float64 placement matrix."""
        c, s = math.cos(math.radians(self.rotate_y_deg)), math.sin(math.radians(self.rotate_y_deg))
        m = np.eye(4)
        m[:3, :3] = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]) * np.asarray(self.scale)
        m[:3, 3] = self.translate
        return m


@dataclass(frozen=True)
class LightDesc:
    """The stage's spotlight (world space; cone half-angles in degrees; colours linear RGB)."""

    position: Vec3 = (0.0, 6.0, 3.0)
    target: Vec3 = (0.0, 0.0, 0.0)
    color: Vec3 = (1.0, 1.0, 1.0)
    inner_deg: float = 25.0
    outer_deg: float = 35.0
    ambient: Vec3 = (0.15, 0.15, 0.15)
    near: float = 0.5
    far: float = 100.0


@dataclass(frozen=True)
class CameraKey:
    """A camera path key: where the camera is and looks at ``t`` seconds into the song."""

    t: float
    position: Vec3
    target: Vec3


@dataclass(frozen=True)
class CameraDesc:
    """The camera: fixed, orbiting the target about the vertical axis, or following a path of keys.

    ``screen_x`` is where across the frame's width the camera's target appears, for one player and for two
    (0.5: centred). The picture is shifted sideways (a lens shift: the perspective is unchanged), so a stage can
    keep its dancer clear of the arrow lanes: right of the one player's lane, between the two players' lanes.
    Two players' lanes close in on a frame narrower than ``FRAMED_ASPECT``: there the picture also zooms out by
    the ratio of the aspects (see ``lens``).
    """

    position: Vec3 = (0.0, 2.0, 6.0)
    target: Vec3 = (0.0, 1.0, 0.0)
    fov: float = 45.0
    near: float = 0.1
    far: float = 200.0
    orbit_deg_per_s: float = 0.0
    path: tuple[CameraKey, ...] = ()
    loop: bool = False
    screen_x: tuple[float, float] = (0.5, 0.5)

    def lens(self, players: int = 1, aspect: float = FRAMED_ASPECT) -> tuple[float, float]:
        """(sideways shift in normalised device x (-1..1 spans the frame), zoom (1: the stage's fov; below 1
        the picture shrinks about the frame's centre)) for ``players`` players on a frame of ``aspect``."""
        two = players > 1
        zoom = min(1.0, aspect / FRAMED_ASPECT) if two else 1.0
        return 2.0 * self.screen_x[1 if two else 0] - 1.0, zoom

    def cycle(self) -> tuple[float, float]:
        """(start, length) in song seconds of one full camera motion: a looping path's period, an orbit's
        turn, an open path's keys (it then holds still); (0, 0) for a fixed camera."""
        if self.path:
            return self.path[0].t, self.path[-1].t - self.path[0].t
        if self.orbit_deg_per_s:
            return 0.0, 360.0 / abs(self.orbit_deg_per_s)
        return 0.0, 0.0

    def pose(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(position, target) at song time ``t``; a pure function of ``t``."""
        if self.path:
            return _path_pose(self.path, t, self.loop)
        target = np.asarray(self.target, np.float64)
        offset = np.asarray(self.position, np.float64) - target
        a = math.radians(self.orbit_deg_per_s * t)
        c, s = math.cos(a), math.sin(a)
        rotated = np.array([c * offset[0] + s * offset[2], offset[1], -s * offset[0] + c * offset[2]])
        return target + rotated, target


@dataclass(frozen=True)
class CloudsDesc:
    """Procedural clouds on a plane above the stage: ``coverage`` 0..1, feature ``scale`` in metres."""

    coverage: float = 0.4
    color: Vec3 = (1.0, 1.0, 1.0)
    scale: float = 40.0
    wind: tuple[float, float] = (2.0, 0.5)  # metres per second in x and z
    height: float = 60.0


@dataclass(frozen=True)
class SkyDesc:
    """The background: a vertical gradient (top, horizon, bottom colours) with optional clouds, or none."""

    kind: str = "gradient"
    top: Vec3 = (0.18, 0.32, 0.62)
    horizon: Vec3 = (0.70, 0.78, 0.88)
    bottom: Vec3 = (0.20, 0.20, 0.22)
    clouds: CloudsDesc | None = None
    resolution: float = 0.5  # shaded at this fraction of the frame per axis, then scaled up (see game.render.sky)


@dataclass(frozen=True)
class DancerDesc:
    """Where the dancer's mat lies: its centre on the floor (metres), a scale, and the way it faces."""

    position: Vec3 = (0.0, 0.0, 0.0)
    scale: float = 1.0
    facing_deg: float = 0.0  # 0 faces +z (towards the default camera)


@dataclass(frozen=True)
class StageDescriptor:
    """Everything a stage file says; model paths are resolved and known to exist."""

    name: str
    title: str
    path: Path  # the TOML file
    root: Path  # the asset root its paths are relative to
    models: tuple[ModelRef, ...]
    light: LightDesc
    camera: CameraDesc
    sky: SkyDesc
    effect: str
    effect_params: Mapping[str, Any] = field(default_factory=dict)
    dancer: DancerDesc = DancerDesc()

    def resolve(self, relative: str) -> Path:
        """An asset path of this stage (e.g. an effect's ramp PNG), checked to stay inside its root."""
        return resolve_inside(self.root, relative, self.path)


def resolve_inside(root: Path, relative: str, stage_file: Path) -> Path:
    """``root / relative``, refused when absolute or when it (or a symlink on the way) leaves ``root`` (the one
    rule of ``game.paths``, shared with simfiles and models)."""
    if not isinstance(relative, str) or not relative:
        raise StageError(f"{stage_file}: a path must be a non-empty string, got {relative!r}")
    try:
        return inside(root, relative, f"the stage's asset root {root}")
    except PathRefused as refused:
        raise StageError(f"{stage_file}: path {quoted(relative, 80)} {refused}") from None


def load_stage(path: Path | str, root: Path | str | None = None) -> StageDescriptor:
    """Parse and check a stage file; ``root`` (default: the folder above the file's folder) anchors paths."""
    path = Path(path)
    root = Path(root) if root is not None else path.resolve().parent.parent
    try:
        data = tomllib.loads(read_user_text(path, STAGE_READ_LIMIT))
    except FileNotFoundError:
        raise StageError(f"{path}: stage file not found") from None
    except OSError as exc:  # a FIFO or a device is refused without blocking
        raise StageError(f"{path}: cannot read the stage file ({exc.strerror or exc})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise StageError(f"{path}: not valid TOML: {exc}") from exc
    except RecursionError:
        raise StageError(f"{path}: not valid TOML: nested too deeply") from None
    return _Parser(path, root).stage(data)


class _Parser:
    """Typed reads from the TOML tables, each error naming the file and the key."""

    def __init__(self, path: Path, root: Path):
        self.path = path
        self.root = root

    def fail(self, problem: str) -> StageError:
        return StageError(f"{self.path}: {problem}")

    def table(self, data: Mapping[str, Any], key: str, allowed: tuple[str, ...]) -> dict[str, Any]:
        value = data.get(key, {})
        if not isinstance(value, dict):
            raise self.fail(f"[{key}] must be a table")
        self.known(value, allowed, f"[{key}]")
        return value

    def known(self, value: Mapping[str, Any], allowed: tuple[str, ...], where: str) -> None:
        unknown = sorted(set(value) - set(allowed))
        if unknown:
            raise self.fail(f"unknown key(s) {', '.join(unknown)} in {where} (known: {', '.join(allowed)})")

    def number(self, value: Any, where: str, lo: float = -math.inf, hi: float = math.inf,
               open_lo: bool = False) -> float:
        """``value`` through game.numeric, the one validator (huge integers, 1e309, nan, bools refused)."""
        try:
            return finite_float(value, lo, hi, open_lo=open_lo)
        except NumberError as exc:
            raise self.fail(f"{where} {exc}") from None

    def vector(self, value: Any, where: str, n: int = 3, lo: float = -math.inf,
               hi: float = math.inf) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != n:
            raise self.fail(f"{where} must be a list of {n} numbers, got {quoted(value)}")
        return tuple(self.number(v, where, lo, hi) for v in value)

    def color(self, value: Any, where: str) -> Vec3:
        """RGB 0..1 (light colours may exceed 1 for intensity; only negatives are refused)."""
        if isinstance(value, int | float) and not isinstance(value, bool):
            value = [value] * 3
        return self.vector(value, where, lo=0.0)

    def flag(self, value: Any, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(f"{where} must be true or false, got {quoted(value)}")
        return value

    def text(self, value: Any, where: str) -> str:
        if not isinstance(value, str):
            raise self.fail(f"{where} must be a string, got {quoted(value)}")
        return value

    # ---- sections ------------------------------------------------------------------------------------------

    def stage(self, data: dict[str, Any]) -> StageDescriptor:
        self.known(data, ("name", "title", "effect", "models", "light", "camera", "sky", "effect_params",
                          "dancer"), "the stage file")
        name = self.text(data.get("name", self.path.stem), "name")
        if not _NAME.match(name):
            raise self.fail(f"name {name!r} must be lowercase letters, digits, '-' or '_'")
        effect = self.text(data.get("effect", "phong"), "effect")
        if effect not in EFFECT_NAMES:
            raise self.fail(f"effect {effect!r} is not one of {', '.join(EFFECT_NAMES)}")
        params = data.get("effect_params", {})
        if not isinstance(params, dict):
            raise self.fail("[effect_params] must be a table")
        params = self.asset_paths(params)
        try:
            parse_effect_params(effect, params)
        except ValueError as exc:
            raise self.fail(f"[effect_params] {exc}") from None
        models = data.get("models")
        if not isinstance(models, list) or not models:
            raise self.fail("a stage needs at least one [[models]] entry")
        return StageDescriptor(
            name=name,
            title=self.text(data.get("title", name), "title"),
            path=self.path,
            root=self.root,
            models=tuple(self.model(m, i) for i, m in enumerate(models)),
            light=self.light(self.table(data, "light", tuple(LightDesc.__dataclass_fields__))),
            camera=self.camera(self.table(data, "camera", (*CameraDesc.__dataclass_fields__,))),
            sky=self.sky(self.table(data, "sky", tuple(SkyDesc.__dataclass_fields__))),
            effect=effect,
            effect_params=params,
            dancer=self.dancer(self.table(data, "dancer", tuple(DancerDesc.__dataclass_fields__))),
        )

    def dancer(self, t: dict[str, Any]) -> DancerDesc:
        d = DancerDesc()
        return DancerDesc(position=self.vector(t.get("position", list(d.position)), "[dancer] position"),
                          scale=self.number(t.get("scale", d.scale), "[dancer] scale", 0.0, open_lo=True),
                          facing_deg=self.number(t.get("facing_deg", d.facing_deg), "[dancer] facing_deg"))

    def asset_paths(self, value: Any) -> Any:
        """``value`` with every file-name-like string resolved inside the asset root (recursively)."""
        if isinstance(value, str) and _FILE_NAME.match(value):
            return resolve_inside(self.root, value, self.path)
        if isinstance(value, dict):
            return {key: self.asset_paths(v) for key, v in value.items()}
        if isinstance(value, list):
            return [self.asset_paths(v) for v in value]
        return value

    def model(self, entry: Any, index: int) -> ModelRef:
        where = f"models[{index}]"
        if not isinstance(entry, dict):
            raise self.fail(f"{where} must be a table")
        self.known(entry, tuple(ModelRef.__dataclass_fields__), where)
        if "path" not in entry:
            raise self.fail(f"{where} has no path")
        path = resolve_inside(self.root, self.text(entry["path"], f"{where}.path"), self.path)
        if path.suffix.lower() not in FORMATS:
            raise self.fail(f"{where}.path {entry['path']!r}: unsupported format (use .glb, .gltf or .obj)")
        try:
            found = path.is_file()
        except OSError:  # e.g. a name too long for the file system
            found = False
        if not found:
            raise self.fail(f"{where}.path {entry['path']!r}: model file not found")
        scale = entry.get("scale", 1.0)
        if not isinstance(scale, list):
            scale = [scale] * 3
        scale = self.vector(scale, f"{where}.scale")
        if min(abs(s) for s in scale) < 1e-9:
            raise self.fail(f"{where}.scale must not be zero, got {quoted(entry.get('scale'))}")
        return ModelRef(
            path=path,
            translate=self.vector(entry.get("translate", [0, 0, 0]), f"{where}.translate"),
            rotate_y_deg=self.number(entry.get("rotate_y_deg", 0.0), f"{where}.rotate_y_deg"),
            scale=scale,
            **{key: self.flag(entry.get(key, True), f"{where}.{key}")
               for key in ("static", "outline", "casts_shadow")},
        )

    def light(self, t: dict[str, Any]) -> LightDesc:
        d = LightDesc()
        light = LightDesc(
            position=self.vector(t.get("position", list(d.position)), "light.position"),
            target=self.vector(t.get("target", list(d.target)), "light.target"),
            color=self.color(t.get("color", list(d.color)), "light.color"),
            inner_deg=self.number(t.get("inner_deg", d.inner_deg), "light.inner_deg", 0.0, 89.0),
            outer_deg=self.number(t.get("outer_deg", d.outer_deg), "light.outer_deg", 0.0, 89.0,
                                  open_lo=True),
            ambient=self.color(t.get("ambient", list(d.ambient)), "light.ambient"),
            near=self.number(t.get("near", d.near), "light.near", 0.0, open_lo=True),
            far=self.number(t.get("far", d.far), "light.far", 0.0, open_lo=True),
        )
        if light.inner_deg > light.outer_deg:
            raise self.fail(f"light.inner_deg ({light.inner_deg:g}) must not exceed outer_deg "
                            f"({light.outer_deg:g})")
        if light.far <= light.near:
            raise self.fail(f"light.far ({light.far:g}) must be greater than light.near ({light.near:g})")
        if np.linalg.norm(np.subtract(light.target, light.position)) < 1e-6:
            raise self.fail("light.target must differ from light.position")
        return light

    def camera(self, t: dict[str, Any]) -> CameraDesc:
        d = CameraDesc()
        if "orbit_deg_per_s" in t and "path" in t:
            raise self.fail("camera: give either orbit_deg_per_s or path, not both")
        camera = CameraDesc(
            position=self.vector(t.get("position", list(d.position)), "camera.position"),
            target=self.vector(t.get("target", list(d.target)), "camera.target"),
            fov=self.number(t.get("fov", d.fov), "camera.fov", 1.0, 170.0),
            near=self.number(t.get("near", d.near), "camera.near", 0.0, open_lo=True),
            far=self.number(t.get("far", d.far), "camera.far", 0.0, open_lo=True),
            orbit_deg_per_s=self.number(t.get("orbit_deg_per_s", 0.0), "camera.orbit_deg_per_s", -3600, 3600),
            path=self.path_keys(t["path"]) if "path" in t else (),
            loop=self.flag(t.get("loop", False), "camera.loop"),
            screen_x=self.vector(t.get("screen_x", list(d.screen_x)), "camera.screen_x (one player, two)", n=2,
                                 lo=0.0, hi=1.0),
        )
        if camera.loop and camera.path and (camera.path[0].position, camera.path[0].target) != (
                camera.path[-1].position, camera.path[-1].target):
            raise self.fail("camera.loop: the last path key must repeat the first one's position and target")
        if not camera.path and np.linalg.norm(np.subtract(camera.target, camera.position)) < 1e-6:
            raise self.fail("camera.target must differ from camera.position")
        if camera.far <= camera.near:
            raise self.fail(f"camera.far ({camera.far:g}) must be greater than camera.near ({camera.near:g})")
        return camera

    def path_keys(self, keys: Any) -> tuple[CameraKey, ...]:
        if not isinstance(keys, list) or len(keys) < 2:
            raise self.fail("camera.path must be a list of at least 2 keys {t, position, target}")
        out = []
        for i, key in enumerate(keys):
            where = f"camera.path[{i}]"
            if not isinstance(key, dict) or "t" not in key or "position" not in key:
                raise self.fail(f"{where} must be a table with t and position (and optionally target)")
            self.known(key, ("t", "position", "target"), where)
            out.append(CameraKey(
                t=self.number(key["t"], f"{where}.t"),
                position=self.vector(key["position"], f"{where}.position"),
                target=self.vector(key.get("target", list(out[-1].target if out else (0, 1, 0))),
                                   f"{where}.target"),
            ))
        if any(b.t <= a.t for a, b in zip(out, out[1:], strict=False)):
            raise self.fail("camera.path times t must increase strictly")
        return tuple(out)

    def sky(self, t: dict[str, Any]) -> SkyDesc:
        d = SkyDesc()
        kind = self.text(t.get("kind", d.kind), "sky.kind")
        if kind not in SKY_KINDS:
            raise self.fail(f"sky.kind {kind!r} is not one of {', '.join(SKY_KINDS)}")
        clouds = t.get("clouds")
        return SkyDesc(
            kind=kind,
            top=self.color(t.get("top", list(d.top)), "sky.top"),
            horizon=self.color(t.get("horizon", list(d.horizon)), "sky.horizon"),
            bottom=self.color(t.get("bottom", list(d.bottom)), "sky.bottom"),
            clouds=None if clouds is None else self.clouds(clouds),
            resolution=self.number(t.get("resolution", d.resolution), "sky.resolution", SKY_MIN_RESOLUTION, 1.0),
        )

    def clouds(self, t: Any) -> CloudsDesc:
        if not isinstance(t, dict):
            raise self.fail("sky.clouds must be a table")
        self.known(t, tuple(CloudsDesc.__dataclass_fields__), "[sky.clouds]")
        d = CloudsDesc()
        return CloudsDesc(
            coverage=self.number(t.get("coverage", d.coverage), "sky.clouds.coverage", 0.0, 1.0),
            color=self.color(t.get("color", list(d.color)), "sky.clouds.color"),
            scale=self.number(t.get("scale", d.scale), "sky.clouds.scale", 0.0, open_lo=True),
            wind=self.vector(t.get("wind", list(d.wind)), "sky.clouds.wind", n=2),
            height=self.number(t.get("height", d.height), "sky.clouds.height", 0.0, open_lo=True),
        )


def _path_pose(keys: tuple[CameraKey, ...], t: float, loop: bool) -> tuple[np.ndarray, np.ndarray]:
    """Catmull-Rom through the keys (smooth velocity); clamped at the ends, or wrapped when looping."""
    times = np.array([k.t for k in keys])
    points = np.array([[*k.position, *k.target] for k in keys], np.float64)
    if loop:
        period = times[-1] - times[0]
        t = times[0] + (t - times[0]) % period
    else:
        t = min(max(t, times[0]), times[-1])
    i = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(keys) - 2))
    u = (t - times[i]) / (times[i + 1] - times[i])
    last = len(keys) - 1

    def at(j: int) -> np.ndarray:
        # looping paths treat the last key as the first again; open ones repeat their end keys
        if loop:
            return points[j % last]
        return points[min(max(j, 0), last)]

    p0, p1, p2, p3 = at(i - 1), at(i), at(i + 1), at(i + 2)
    value = 0.5 * ((2 * p1) + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u
                   + (-p0 + 3 * p1 - 3 * p2 + p3) * u ** 3)
    return value[:3], value[3:]
