"""Dance pads: control names, a fake joystick through the registry (hot-plug, slots, hats, axes, SDL's
mapping), pad bindings in settings, StepMania's debounce, and stamps placed on the song clock."""

from __future__ import annotations

import time

import pygame
import pytest

from game.audio.music import AudioSongClock, MusicPlayer
from game.clock import ManualClock, WallClock, input_time
from game.config import Settings, bind_pad, key_bindings, load_settings, save_settings
from game.input.controls import ControlError, Debouncer, parse_control
from game.input.keyboard import BindingError, KeyBindings
from game.input.pads import PadRegistry
from game.sdl.pad_events import ControlEvent, menu_key_event


class FakeJoystick:
    def __init__(self, instance_id: int, name: str) -> None:
        self.instance_id, self.name, self.closed = instance_id, name, False

    def get_instance_id(self) -> int:
        return self.instance_id

    def get_name(self) -> str:
        return self.name

    def quit(self) -> None:
        self.closed = True


def registry(devices: dict[int, tuple[int, str, dict]]) -> PadRegistry:
    """A registry whose device index ``i`` opens the fake (instance id, name) with SDL mapping."""
    return PadRegistry(open_pad=lambda i: (FakeJoystick(devices[i][0], devices[i][1]), devices[i][2]))


def ev(kind: int, **attrs: object) -> pygame.event.Event:
    return pygame.event.Event(kind, **attrs)


def test_control_names_parse_and_refuse() -> None:
    assert parse_control("JOY0:Button3").name == "joy0:button3"
    assert parse_control("joy1:hat0:left").name == "joy1:hat0:left"
    assert parse_control("joy0:axis1:-").name == "joy0:axis1:-"
    for bad in ("joy:button1", "joy0:hat0:middle", "joy0:axis1", "pad0:button1"):
        with pytest.raises(ControlError):
            parse_control(bad)


def test_pads_get_the_lowest_free_slot_and_keep_it_across_a_reconnection() -> None:
    pads = registry({0: (10, "Dance Pad A", {}), 1: (11, "Dance Pad B", {}), 2: (12, "Dance Pad A", {})})
    assert "joy0" in pads.connect(0) and "joy1" in pads.connect(1)
    line, held = pads.disconnect(10)
    assert line == "pad 'Dance Pad A' (joy0) disconnected" and held == []
    assert "joy0" in pads.connect(2)  # plugged back (SDL gives it a new instance id): the free slot 0
    assert pads.disconnect(999) == (None, [])  # an unknown pad: nothing to say, no crash


def test_buttons_hats_and_axes_become_named_controls() -> None:
    pads = registry({0: (7, "Pad", {})})
    pads.connect(0)
    assert pads.changes(ev(pygame.JOYBUTTONDOWN, instance_id=7, button=3)) == [("joy0:button3", True)]
    assert pads.changes(ev(pygame.JOYHATMOTION, instance_id=7, hat=0, value=(-1, 1))) == [
        ("joy0:hat0:left", True), ("joy0:hat0:up", True)]
    assert pads.changes(ev(pygame.JOYHATMOTION, instance_id=7, hat=0, value=(1, 0))) == [
        ("joy0:hat0:left", False), ("joy0:hat0:up", False), ("joy0:hat0:right", True)]
    assert pads.changes(ev(pygame.JOYAXISMOTION, instance_id=7, axis=1, value=-0.9)) == [("joy0:axis1:-", True)]
    assert pads.changes(ev(pygame.JOYAXISMOTION, instance_id=7, axis=1, value=-0.4)) == []  # hysteresis
    assert pads.changes(ev(pygame.JOYAXISMOTION, instance_id=7, axis=1, value=0.8)) == [
        ("joy0:axis1:-", False), ("joy0:axis1:+", True)]
    assert pads.changes(ev(pygame.JOYBUTTONDOWN, instance_id=99, button=0)) == []  # unknown pad
    line, held = pads.disconnect(7)
    assert held == ["joy0:axis1:+", "joy0:button3", "joy0:hat0:right"]  # let go for the player


def test_a_pad_sdl_knows_comes_with_its_dpad_bound() -> None:
    mapping = {"dpleft": "h0.8", "dpdown": "h0.4", "dpup": "h0.1", "dpright": "h0.2", "start": "b7",
               "back": "b6", "a": "b0"}
    pads = registry({0: (5, "Xbox Controller", mapping), 1: (6, "No-name mat", {})})
    assert "player 1 on its d-pad" in pads.connect(0)
    assert "bind it in Options" in pads.connect(1)
    panels, menu = pads.suggested_bindings()
    assert panels == {"joy0:hat0:left": (0, 0), "joy0:hat0:down": (0, 1), "joy0:hat0:up": (0, 2),
                      "joy0:hat0:right": (0, 3)}
    assert menu == {"joy0:button7": (0, "start"), "joy0:button6": (0, "back")}
    # The player's own pad binding wins over the suggestion for that panel.
    own = KeyBindings.from_dict({"p1": {"left": ["left", "joy0:button2"]}}).with_pads(panels, menu)
    assert own.lookup("joy0:button2") == (0, 0) and own.lookup("joy0:hat0:left") is None
    assert own.lookup("joy0:hat0:up") == (0, 2) and own.lookup(pygame.K_LEFT) == (0, 0)


def test_pad_bindings_round_trip_through_the_settings_file(tmp_path) -> None:
    settings = Settings(bindings={"p1": {"left": "joy0:button3"}})
    settings.bindings = bind_pad(settings.bindings, 1, {"left": "joy1:button0", "down": "joy1:button1",
                                                        "up": "joy1:button2", "right": "joy1:button3",
                                                        "start": "joy1:button9"})
    path = tmp_path / "settings.toml"
    save_settings(settings, path)
    assert 'start = "joy1:button9"' in path.read_text()
    loaded, warnings = load_settings(path)
    assert not warnings
    table = key_bindings(loaded)
    assert table.lookup("joy0:button3") == (0, 0) and table.lookup("joy1:button2") == (1, 2)
    assert table.lookup(pygame.K_LEFT) is None  # p1.left = the pad alone (as written)
    assert table.lookup(pygame.K_KP8) == (1, 2)  # keys stay next to the pad
    assert table.menu == {"joy1:button9": (1, "start")}


@pytest.mark.parametrize(("data", "message"), [
    ({"p1": {"left": "joy0:button"}}, "bindings.p1.left: 'joy0:button' is not a pad control"),
    ({"p1": {"start": "return"}}, "menu buttons are pad controls"),
    ({"p1": {"left": "joy0:button1", "down": "joy0:button1"}}, "pad control 'joy0:button1' is bound to both"),
])
def test_bad_pad_bindings_name_the_problem(data: dict, message: str) -> None:
    with pytest.raises(BindingError, match=message):
        KeyBindings.from_dict(data)


def test_binding_a_pad_moves_a_control_and_keeps_keys() -> None:
    first = bind_pad({}, 0, {"left": "joy0:button0", "down": "joy0:button1", "up": "joy0:button2",
                             "right": "joy0:button3"})
    second = bind_pad(first, 1, {"left": "joy0:button0", "down": "joy1:button1", "up": "joy1:button2",
                                 "right": "joy1:button3"})
    table = KeyBindings.from_dict(second)
    assert table.lookup("joy0:button0") == (1, 0) and table.lookup("joy0:button1") == (0, 1)
    assert table.lookup(pygame.K_LEFT) == (0, 0) and table.lookup(pygame.K_KP4) == (1, 0)


def test_a_pad_press_is_a_menu_key_on_menu_screens() -> None:
    table = KeyBindings.from_dict({"p2": {"up": "joy1:hat0:up", "back": "joy1:button8"}})
    up = menu_key_event(table, ControlEvent("joy1:hat0:up", True, 1.0))
    assert up.type == pygame.KEYDOWN and up.key == pygame.K_UP and up.stamp == 1.0 and up.from_pad
    assert menu_key_event(table, ControlEvent("joy1:button8", True)).key == pygame.K_ESCAPE
    assert menu_key_event(table, ControlEvent("joy1:hat0:up", False)) is None
    assert menu_key_event(table, ControlEvent("joy3:button0", True)) is None


def debounced() -> tuple[Debouncer, list[tuple[str, bool, float]]]:
    out: list[tuple[str, bool, float]] = []
    return Debouncer(lambda c, p, t: out.append((c, p, t))), out


def test_a_bounce_inside_20_ms_is_dropped_and_the_first_press_keeps_its_time() -> None:
    bounce, out = debounced()
    bounce.feed("joy0:button0", True, 1.000)
    bounce.feed("joy0:button0", False, 1.004)  # contact chatter
    bounce.feed("joy0:button0", True, 1.007)
    bounce.flush(1.1)
    assert out == [("joy0:button0", True, 1.000)]


def test_a_release_inside_the_debounce_time_waits_and_keeps_its_own_time() -> None:
    bounce, out = debounced()
    bounce.feed("k", True, 2.000)
    bounce.feed("k", False, 2.010)  # a real, quick release: passed on when 20 ms have gone by
    bounce.flush(2.015)
    assert out == [("k", True, 2.000)]
    bounce.flush(2.020)
    assert out == [("k", True, 2.000), ("k", False, 2.010)]
    bounce.feed("k", True, 2.030)  # 10 ms after that report: waits too
    bounce.feed("other", True, 2.031)  # another control is not held back by it
    assert out[-1] == ("other", True, 2.031)
    bounce.flush(2.040)
    assert out[-1] == ("k", True, 2.030)


def test_presses_20_ms_apart_all_pass() -> None:
    bounce, out = debounced()
    for n in range(6):
        bounce.feed("k", n % 2 == 0, 3.0 + 0.02 * n)
    assert [p for _, p, _ in out] == [True, False, True, False, True, False]


def test_a_stamped_event_is_placed_on_a_real_time_clock_at_its_stamp() -> None:
    wall = WallClock()
    wall.start(10.0)
    stamp = time.perf_counter()
    time.sleep(0.02)
    late = input_time(wall, ev(pygame.KEYDOWN, key=1, stamp=stamp))
    assert abs(late - (10.0 + (stamp - wall._t0 - 10.0))) < 1e-9 and wall.now() - late >= 0.019
    silent = AudioSongClock(MusicPlayer(None, 44100, 1024))
    silent.start(-1.0)
    stamp = time.perf_counter()
    time.sleep(0.02)
    assert abs((silent.now() - input_time(silent, ev(pygame.KEYDOWN, key=1, stamp=stamp))) - 0.02) < 0.005
    manual = ManualClock(60.0)
    manual.step(30)  # a headless run: the frame that reads the event decides, whatever its stamp
    assert input_time(manual, ev(pygame.KEYDOWN, key=1, stamp=stamp)) == manual.now() == 0.5
    assert input_time(wall, ev(pygame.KEYDOWN, key=1)) <= wall.now()  # no stamp: read now


class FakeEvdev:
    """An evdev node: a pipe to make ``select`` wake, and the events to hand out."""

    def __init__(self, name: str, keys: list[int], abs_codes: list[int]) -> None:
        import os

        self.name, self.path = name, f"/dev/input/event-{name}"
        self._caps = {1: keys, 3: [(c, None) for c in abs_codes]}
        self._r, self._w = os.pipe()
        self.events: list = []
        self.closed = False

    def capabilities(self) -> dict:
        return self._caps

    def fileno(self) -> int:
        return self._r

    def send(self, *events) -> None:
        import os

        self.events.extend(events)
        os.write(self._w, b"x")

    def read(self):
        import os

        os.read(self._r, 64)
        out, self.events = self.events, []
        return out

    def close(self) -> None:
        self.closed = True


def test_buttons_are_numbered_as_sdl_numbers_them() -> None:
    from game.input.evdev_pads import button_numbers, hat_numbers

    # BTN_TRIGGER (288) .. and a BTN_SOUTH (304), plus KEY_A (30) below BTN_JOYSTICK: SDL counts it last
    assert button_numbers([304, 30, 288, 289]) == {288: 0, 289: 1, 304: 2, 30: 3}
    assert hat_numbers([0x10, 0x11, 0x14, 0x15, 0x00]) == {0x10: 0, 0x11: 0, 0x14: 1, 0x15: 1}


def test_a_pad_read_from_the_kernel_keeps_the_kernels_time_and_sdls_copies_are_ignored() -> None:
    import evdev

    node = FakeEvdev("Kernel Mat", [288, 289, 290, 291], [0x10, 0x11])
    got: list[tuple[str, bool, float]] = []
    pads = PadRegistry(open_pad=lambda i: (FakeJoystick(50, "Kernel Mat"), {}), twin=lambda name, taken: node)
    pads.on_control = lambda c, p, s: got.append((c, p, s))
    assert "kernel timestamps" in pads.connect(0)
    kernel = time.time() - 0.030  # the kernel saw the press 30 ms ago
    node.send(evdev.InputEvent(int(kernel), int(kernel % 1 * 1e6), 1, 289, 1),
              evdev.InputEvent(int(kernel), int(kernel % 1 * 1e6), 3, 0x11, -1))  # hat up (evdev: -1 is up)
    deadline = time.monotonic() + 2
    while len(got) < 2 and time.monotonic() < deadline:
        time.sleep(0.005)
    assert [(c, p) for c, p, _ in got] == [("joy0:button1", True), ("joy0:hat0:up", True)]
    assert abs((time.perf_counter() - got[0][2]) - 0.030) < 0.02  # stamped when the kernel saw it
    assert pads.changes(ev(pygame.JOYBUTTONDOWN, instance_id=50, button=1)) == []  # SDL's copy
    line, held = pads.disconnect(50)
    assert held == ["joy0:button1", "joy0:hat0:up"]
    deadline = time.monotonic() + 2
    while not node.closed and time.monotonic() < deadline:
        time.sleep(0.01)
    assert node.closed  # the reader stopped and closed the node


def test_without_evdev_access_sdl_events_are_used() -> None:
    pads = PadRegistry(open_pad=lambda i: (FakeJoystick(60, "Mat"), {}), twin=lambda name, taken: None)
    pads.on_control = lambda c, p, s: None
    assert "kernel" not in pads.connect(0)
    assert pads.changes(ev(pygame.JOYBUTTONDOWN, instance_id=60, button=1)) == [("joy0:button1", True)]


def test_the_bindings_are_made_again_only_when_they_or_the_pads_change(tmp_path) -> None:
    from game.services import Services, UserDirs

    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "c", tmp_path / "d"),
                        pads=registry({0: (70, "Pad", {"dpleft": "b4"})}))
    first = services.bindings()
    assert services.bindings() is first  # asked for every pad event: not parsed again
    services.pads.connect(0)
    assert services.bindings().lookup("joy0:button4") == (0, 0)
    services.settings.bindings = bind_pad({}, 0, {"left": "joy0:button9", "down": "joy0:button1",
                                                  "up": "joy0:button2", "right": "joy0:button3"})
    assert services.bindings().lookup("joy0:button9") == (0, 0)
