"""Shader source loading: ``#include`` expansion, ``#define`` variants and driver logs mapped to files.

A program named ``toon`` is ``<root>/toon.vert`` + ``<root>/toon.frag``. Includes are resolved against the
shader root (``#include "common/lighting.glsl"``), each file at most once per stage (so snippets may include
each other freely), and a file including itself through any chain is an error. The expanded text keeps a
per-line origin table, so a driver message for expanded line 57 is reported as ``common/x.glsl:12``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

DEFAULT_VERSION = "#version 330 core"
STAGE_SUFFIXES = {"vertex": ".vert", "fragment": ".frag", "geometry": ".geom"}

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*(?://.*)?$')
_VERSION = re.compile(r"^\s*#\s*version\b")
_IDENTIFIER = re.compile(r"^[A-Za-z_]\w*$")
# driver log formats: Mesa "0:12(7): error: ...", NVIDIA "0(12) : error ...", AMD/Intel "ERROR: 0:12: ..."
_LOG_PATTERNS = (
    re.compile(r"^(?P<pre>)(?P<src>\d+):(?P<line>\d+)\(\d+\):\s*(?P<msg>.*)$"),
    re.compile(r"^(?P<pre>)(?P<src>\d+)\((?P<line>\d+)\)\s*:\s*(?P<msg>.*)$"),
    re.compile(r"^(?P<pre>(?:ERROR|WARNING):\s*)(?P<src>\d+):(?P<line>\d+):\s*(?P<msg>.*)$"),
)
_UNIFORM_DECL = re.compile(r"\buniform\s+(?:(?:lowp|mediump|highp)\s+)?\w+\s+([^;{]+);")


class ShaderError(Exception):
    """A shader file is missing, malformed or fails to compile/link; names the original file and line."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None, log: str = ""):
        super().__init__(message)
        self.file = file
        self.line = line
        self.log = log


@dataclass(frozen=True)
class ExpandedSource:
    """One stage's preprocessed text and, per output line (1-based index - 1), its (file, line) origin."""

    name: str
    text: str
    origins: tuple[tuple[str, int], ...]

    def origin(self, line: int) -> tuple[str, int]:
        """The (file, line) that expanded line ``line`` (1-based) came from."""
        if 1 <= line <= len(self.origins):
            return self.origins[line - 1]
        return (self.name, line)

    def declared_uniforms(self) -> frozenset[str]:
        """Uniform names declared anywhere in the text (also ones the driver may optimise out)."""
        names: set[str] = set()
        for match in _UNIFORM_DECL.finditer(self.text):
            for part in match.group(1).split(","):
                names.add(part.split("[")[0].split("=")[0].strip())
        return frozenset(names)


def format_defines(defines: Mapping[str, object] | None) -> list[str]:
    """``#define`` lines for a variant dict: True -> 1, False/None -> not defined, others via str()."""
    lines = []
    for key, value in sorted((defines or {}).items()):
        if not _IDENTIFIER.match(key):
            raise ShaderError(f"shader define name {key!r} is not an identifier")
        if value is None or value is False:
            continue
        lines.append(f"#define {key} {1 if value is True else value}")
    return lines


class ShaderLibrary:
    """Reads shader files from one root directory and expands includes and defines."""

    def __init__(self, root: Path | str):
        self.root = Path(root)

    @staticmethod
    def stage_file(name: str, stage: str) -> str:
        """The root-relative file of ``stage`` ("vertex", "fragment", "geometry") for program ``name``."""
        return f"{name}{STAGE_SUFFIXES[stage]}"

    def has_stage(self, name: str, stage: str) -> bool:
        """Whether program ``name`` has a file for ``stage``."""
        return (self.root / self.stage_file(name, stage)).is_file()

    def expand(self, relative: str, defines: Mapping[str, object] | None = None) -> ExpandedSource:
        """Expand ``relative`` (a path under the root) with its includes; defines go after ``#version``."""
        lines: list[str] = []
        origins: list[tuple[str, int]] = []
        self._expand_file(relative, lines, origins, stack=[], done=set(), top=True, where=None)
        version_at = next((i for i, text in enumerate(lines) if _VERSION.match(text)), None)
        if version_at is None:
            lines.insert(0, DEFAULT_VERSION)
            origins.insert(0, ("<version>", 1))
            version_at = 0
        elif any(not _is_blank_or_comment(text) for text in lines[:version_at]):
            file, line = origins[version_at]
            raise ShaderError(f"{self.root / file}:{line}: #version must come first", file, line)
        define_lines = format_defines(defines)
        lines[version_at + 1:version_at + 1] = define_lines
        origins[version_at + 1:version_at + 1] = [("<defines>", i + 1) for i in range(len(define_lines))]
        return ExpandedSource(relative, "\n".join(lines) + "\n", tuple(origins))

    def _expand_file(self, relative: str, lines: list[str], origins: list[tuple[str, int]], stack: list[str],
                     done: set[str], top: bool, where: tuple[str, int] | None) -> None:
        key = Path(relative).as_posix()
        if key in stack:
            chain = " -> ".join([*stack, key])
            file, line = where if where is not None else (key, None)
            raise ShaderError(f"{self.root / file}:{line}: #include cycle: {chain}", file, line)
        if key in done:
            return  # included once per stage
        path = self.root / key
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            reason = "file not found" if isinstance(exc, FileNotFoundError) else str(exc)
            if where is None:
                raise ShaderError(f"{path}: cannot read shader: {reason}", key) from exc
            raise ShaderError(f"{self.root / where[0]}:{where[1]}: cannot include {key!r}: {reason}",
                              where[0], where[1]) from exc
        stack.append(key)
        for number, line in enumerate(text.splitlines(), start=1):
            match = _INCLUDE.match(line)
            if match:
                self._expand_file(match.group(1), lines, origins, stack, done, top=False, where=(key, number))
                continue
            if not top and _VERSION.match(line):
                raise ShaderError(f"{path}:{number}: included files must not declare #version", key, number)
            lines.append(line)
            origins.append((key, number))
        stack.pop()
        done.add(key)


def _is_blank_or_comment(line: str) -> bool:
    stripped = line.strip()
    return not stripped or stripped.startswith("//")


def map_log(log: str, source: ExpandedSource, root: Path | None = None) -> tuple[str, tuple[str, int] | None]:
    """Rewrite a driver info log so each message names its original file and line.

    Returns the rewritten log and the first error's (file, line), or None if no line could be parsed.
    """
    out: list[str] = []
    located: list[tuple[bool, tuple[str, int]]] = []
    for raw in log.splitlines():
        line = raw.strip()
        for pattern in _LOG_PATTERNS:
            match = pattern.match(line)
            if match:
                file, number = source.origin(int(match.group("line")))
                shown = str(root / file) if root is not None and not file.startswith("<") else file
                out.append(f"{shown}:{number}: {match.group('pre')}{match.group('msg')}")
                located.append(("error" in line.lower(), (file, number)))
                break
        else:
            if line:
                out.append(line)
    errors = [where for is_error, where in located if is_error] or [where for _, where in located]
    return "\n".join(out), (errors[0] if errors else None)
