"""The display check before the window (game.render.display): the GL version rule, the platform of each SDL driver,
the no-display reasons, and the command path when the check fails. No display, no GL: the probe's parts are
replaced where a test says so."""

from __future__ import annotations

import ast
import os
import sys
from pathlib import Path

import pytest

from game import cli
from game.quiet import c_stderr_kept
from game.render import display
from game.render.errors import GLUnavailableError, GLVersionError, NoDisplayError, check_gl_version, gl_version


@pytest.mark.parametrize("text", ["3.3 (Core Profile) Mesa 22.3.6", "4.6.0 NVIDIA 535.54.03", "4.1 Metal - 83.1"])
def test_opengl_33_and_newer_pass(text: str) -> None:
    check_gl_version(text)


@pytest.mark.parametrize(("text", "shown"), [("2.1 Mesa 20.0.8", "OpenGL 2.1"), ("3.0 Mesa 22.3.6", "OpenGL 3.0"),
                                             ("OpenGL ES 3.2 Mesa 22.3.6", "OpenGL ES 3.2"),
                                             ("", "an OpenGL of no known version")])
def test_older_opengl_is_one_line_naming_both_versions(text: str, shown: str) -> None:
    with pytest.raises(GLVersionError) as caught:
        check_gl_version(text, "llvmpipe (LLVM 15.0.6, 256 bits)")
    message = str(caught.value)
    assert message.startswith(f"OpenGL 3.3 core is needed, but the graphics driver offers {shown} ({text!r}, llvmpipe")
    assert "\n" not in message and caught.value.found == text


def test_gl_version_reads_the_first_number_pair() -> None:
    assert gl_version("4.5 (Core Profile) Mesa 22.3.6") == (4, 5) and gl_version("no digits") is None


def test_each_sdl_driver_gets_the_api_of_its_contexts() -> None:
    assert [display.gl_platform(d, {}) for d in ("x11", "wayland", "offscreen", "kmsdrm", "windows", "cocoa")] == [
        "glx", "egl", "egl", "egl", None, None]
    assert display.gl_platform("x11", {"SDL_VIDEO_X11_FORCE_EGL": "1"}) == "egl"
    assert display.gl_platform("x11", {"SDL_VIDEO_FORCE_EGL": "0"}) == "glx"


def test_an_opengl_already_loaded_with_another_platform_is_one_line(monkeypatch) -> None:
    class GLXPlatform:
        pass

    class Loaded:
        PLATFORM = GLXPlatform()

    monkeypatch.setitem(sys.modules, "OpenGL.platform", Loaded())
    assert display.use_gl_platform("x11") == "glx"
    with pytest.raises(GLUnavailableError, match="SDL's wayland video driver makes EGL contexts, but OpenGL was "
                                                 "already imported with GLXPlatform; set PYOPENGL_PLATFORM=egl"):
        display.use_gl_platform("wayland")


@pytest.mark.parametrize(("env", "reason"), [
    ({}, "DISPLAY and WAYLAND_DISPLAY are unset"),
    ({"DISPLAY": ":1"}, "X display ':1' cannot be opened"),
    ({"WAYLAND_DISPLAY": "wayland-0", "XDG_RUNTIME_DIR": "/run/user/1"},
     "Wayland display 'wayland-0' cannot be reached"),
    ({"SDL_VIDEODRIVER": "dummy"}, "SDL_VIDEODRIVER=dummy: that driver shows no OpenGL window"),
])
def test_no_display_reasons(env: dict[str, str], reason: str) -> None:
    assert display.no_display_reason(env) == reason
    message = str(NoDisplayError(reason))
    assert message.startswith(f"no display for the game window ({reason}): ") and "demo --headless" in message


@pytest.mark.parametrize("argv", [["play"], ["solo"], ["demo", "--autoplay"]])
def test_the_commands_stop_at_a_failed_gl_check_with_one_line(monkeypatch, capsys, argv: list[str]) -> None:
    """The probe made to find OpenGL 3.0 (its SDL and GL calls replaced): the command says so in one line, exit 1,
    before reading songs or probing cameras."""
    monkeypatch.delenv("SDL_VIDEODRIVER", raising=False)  # a window's command, not a headless one
    monkeypatch.setattr(display, "start_video", lambda headless: "x11")
    monkeypatch.setattr(display, "use_gl_platform", lambda driver: "glx")
    monkeypatch.setattr(display, "open_gl_surface", lambda *args, **kwargs: None)
    monkeypatch.setattr(display, "_sees_context", lambda: True)
    monkeypatch.setattr(display, "_gl_strings", lambda: ("3.0 Mesa 20.3.5", "llvmpipe (LLVM 11.0.1, 256 bits)"))
    monkeypatch.setattr("game.commands.play.load_services", lambda *a: pytest.fail("read songs after the check"))
    assert cli.main(argv) == 1
    out, err = capsys.readouterr()
    assert out == "" and err == ("OpenGL 3.3 core is needed, but the graphics driver offers OpenGL 3.0 ('3.0 Mesa "
                                 "20.3.5', llvmpipe (LLVM 11.0.1, 256 bits)): update the graphics driver (Mesa 17 or "
                                 "newer, or the GPU vendor's)\n")


def test_a_context_pyopengl_cannot_see_is_refused(monkeypatch) -> None:
    """The crash of issue 23 (SDL made the context through EGL, PyOpenGL looks through GLX): one line instead."""
    monkeypatch.setattr(display, "_sees_context", lambda: False)
    with pytest.raises(GLUnavailableError, match="sees no current OpenGL context on SDL's offscreen video driver"):
        display.current_gl("offscreen")


def test_c_stderr_is_kept_off_the_console(capfd) -> None:
    with c_stderr_kept("test") as lines:
        os.write(2, b"ALSA lib confmisc.c:855:(parse_card) cannot find card '0'\n\n")
    print("ours", file=sys.stderr)
    assert lines == ["ALSA lib confmisc.c:855:(parse_card) cannot find card '0'"]
    assert capfd.readouterr().err == "ours\n"


def shown_windows(source: str) -> list[ast.Call]:
    """The ``Window.create(...)`` calls of ``source`` not made with ``headless=True``."""
    calls = [node for node in ast.walk(ast.parse(source)) if isinstance(node, ast.Call)
             and isinstance(node.func, ast.Attribute) and node.func.attr == "create"
             and isinstance(node.func.value, ast.Name) and node.func.value.id == "Window"]
    return [call for call in calls if not any(k.arg == "headless" and isinstance(k.value, ast.Constant)
                                              and k.value.value is True for k in call.keywords)]


def test_every_command_that_may_open_a_window_checks_the_display_first() -> None:
    """A command module that makes a Window that may be shown (not ``headless=True``, not an OFFSCREEN command)
    checks the display before anything else."""
    windows = set()
    for module in cli.command_modules():
        source = Path(module.__file__).read_text(encoding="utf-8")
        if set(module.COMMANDS) - set(getattr(module, "OFFSCREEN", ())) and shown_windows(source):
            windows.add(module.__name__)
            assert "display_problem(" in source, module.__name__
    assert windows == {"game.commands.play", "game.commands.demo"}


def test_the_command_line_imports_no_opengl_and_no_pygame_before_the_check() -> None:
    """PyOpenGL must be free to take the platform the check picks, and pygame's banner is hidden by ``main``."""
    import subprocess

    code = ("import sys, game.cli, game.commands.play, game.commands.demo\n"
            "print(sorted(m for m in ('OpenGL', 'pygame') if m in sys.modules))")
    env = {k: v for k, v in os.environ.items() if k != "PYGAME_HIDE_SUPPORT_PROMPT"}
    result = subprocess.run([sys.executable, "-c", code], cwd=Path(__file__).resolve().parents[2], env=env,
                            capture_output=True, text=True, timeout=30)
    assert (result.returncode, result.stdout, result.stderr) == (0, "[]\n", "")
