"""Every bundled stage frames its dancer along its camera's whole path (issue 18): tall enough to follow the feet,
inside the frame, clear of the arrow lanes for one and two players, unhidden by the stage, lit, and facing the
camera; and the check itself sees a buried mat, a dancer under a lane, in shadow or behind the speakers.

The rules and the measures are game.render.composition's; the lanes are the track view's (TrackLayout). The
figures of the bundled stages are in docs/STAGES.md (``run_game.py stages --composition``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from game.commands.stages import bundled_motions, lane_spans
from game.dancer.motion import DancerMotion
from game.render.composition import MIN_HEIGHT, Composition, compose, path_times, project
from game.render.stage_renderer import spot_light, stage_view
from game.stages import StageDescriptor, find_stage, load_model, scan_stages
from game.stages.registry import BUNDLED_STAGES
from game.stages.stage import CameraDesc, DancerDesc

WIDE, NARROW = (1280, 720), (1024, 768)  # the default window, and the 4:3 one of the options' resolutions
BUNDLED = sorted(stage.name for stage in scan_stages([BUNDLED_STAGES])[0])


@pytest.fixture(scope="module")
def motions() -> list[DancerMotion]:
    """The dancer as every bundled chart moves it."""
    return bundled_motions()


def lanes(size: tuple[int, int]) -> dict[int, list[tuple[float, float]]]:
    return {players: lane_spans(size, players) for players in (1, 2)}


def composed(stage: StageDescriptor, motions: list[DancerMotion], size: tuple[int, int] = WIDE) -> Composition:
    return compose(stage, motions, size, lanes(size))


def test_every_bundled_stage_is_checked() -> None:
    assert {"simple", "campus", "stonehenge", "showcase"} <= set(BUNDLED)


@pytest.mark.parametrize("size", [WIDE, NARROW], ids=["16x9", "4x3"])
@pytest.mark.parametrize("name", BUNDLED)
def test_stage_frames_its_dancer(name: str, size: tuple[int, int], motions: list[DancerMotion]) -> None:
    composition = composed(find_stage(name), motions, size)
    assert composition.problems() == []
    figures = composition.figures()
    assert figures["min_height_1p"] >= MIN_HEIGHT  # one player is never zoomed out
    assert len(composition.times) >= 64 and np.ptp(composition.times) > 0.9 * (
        find_stage(name).camera.cycle()[1] or 60.0)  # the camera's whole cycle is sampled


def test_lanes_are_the_track_views() -> None:
    """1P: one lane centred at 0.3 of the width; 2P: at 0.25 and 0.75; each 4 columns of 0.095 of the height."""
    (one,), (left, right) = lane_spans(WIDE, 1), lane_spans(WIDE, 2)
    assert np.allclose([sum(one) / 2, sum(left) / 2, sum(right) / 2], [384, 320, 960])
    assert np.allclose([one[1] - one[0], right[1] - right[0]], 4 * 0.095 * 720)


@pytest.mark.parametrize("name", BUNDLED)
def test_the_camera_target_lands_where_screen_x_says(name: str) -> None:
    """The renderer's view (the one the check projects through) puts the target at screen_x of the width, half
    way up; two players on a 4:3 frame also zoom out about the frame's centre."""
    stage = find_stage(name)
    light = spot_light(stage)
    for players, size in ((1, WIDE), (2, WIDE), (1, NARROW), (2, NARROW)):
        for t in (0.0, 17.0):
            view = stage_view(stage, light, t, size, players=players)
            _, target = stage.camera.pose(t)
            px, w = project(view.proj @ view.view, target, size)
            assert w > 0
            np.testing.assert_allclose(px, [stage.camera.screen_x[players - 1] * size[0], size[1] / 2], atol=1e-6)
    wide = stage_view(stage, light, 0.0, NARROW, players=1).proj
    narrow = stage_view(stage, light, 0.0, NARROW, players=2).proj
    assert np.isclose(narrow[1, 1] / wide[1, 1], 0.75)


def with_dancer(stage: StageDescriptor, **changes: object) -> StageDescriptor:
    return dataclasses.replace(stage, dancer=dataclasses.replace(stage.dancer, **changes))


@pytest.fixture(scope="module")
def few(motions: list[DancerMotion]) -> list[DancerMotion]:
    return motions[::4]


def test_the_check_sees_a_buried_mat(few: list[DancerMotion]) -> None:
    """Campus as it was: the mat (top 0.025 m x 1.3) on the lawn (top 0.05 m), not on the plaza."""
    stage = with_dancer(find_stage("campus"), position=(2.0, 0.0, 9.0))
    composition = composed(stage, few)
    assert composition.mat_above < 0 and composition.mat_occluded.min() == 1.0
    problems = "\n".join(composition.problems())
    assert "the mat is buried 0.018 m" in problems and "mat's panels hidden by the stage" in problems


def test_the_check_sees_a_dancer_under_a_lane(few: list[DancerMotion]) -> None:
    stage = find_stage("simple")
    stage = dataclasses.replace(stage, camera=dataclasses.replace(stage.camera, screen_x=(0.3, 0.75)))
    composition = composed(stage, few)
    assert composition.clearance[1].max() < 0 and composition.clearance[2].max() < 0
    problems = composition.problems()
    assert any("1P dancer or mat under a lane" in line for line in problems)
    assert any("2P dancer or mat under a lane" in line for line in problems)


def test_the_check_sees_a_dancer_in_shadow_and_too_small(few: list[DancerMotion]) -> None:
    """Stonehenge as it was: on the turf east of the ring, in the stones' long evening shadows, far away."""
    stage = with_dancer(find_stage("stonehenge"), position=(25.0, 0.0, 11.0), facing_deg=60.0)
    camera = CameraDesc(position=(34.0, 4.0, 17.0), target=(10.0, 3.0, 1.0), fov=55.0, near=0.2, far=900.0)
    composition = composed(dataclasses.replace(stage, camera=camera), few)
    assert composition.lit.max() == 0.0  # every sample's ray to the sun hits a stone
    problems = "\n".join(composition.problems())
    assert "dancer in shadow" in problems and "camera on the dancer's unlit side" in problems
    far = with_dancer(find_stage("simple"), scale=0.5)
    assert any("under 0.25 of the frame's height" in line for line in composed(far, few).problems())


def test_the_check_sees_a_dancer_behind_the_speakers(few: list[DancerMotion]) -> None:
    """The simple stage's old orbit: its camera went behind the speaker cabinets, facing the dancer's back."""
    stage = find_stage("simple")
    orbit = dataclasses.replace(stage.camera, path=(), loop=False, position=(0.0, 2.6, 7.5), target=(0.0, 0.8, 0.0),
                                orbit_deg_per_s=4.0, screen_x=(0.5, 0.5))
    composition = composed(dataclasses.replace(stage, camera=orbit, dancer=DancerDesc()), few)
    assert composition.occluded.max() > 0.1 and composition.facing_deg.max() > 170
    problems = "\n".join(composition.problems())
    assert "dancer hidden by the stage" in problems and "turned away from the camera" in problems


def front_pillars_in_lanes(stage: StageDescriptor) -> list[tuple[int, float]]:
    """(players, song time) where the box of a front pillar or its cap (between the camera and the dancer)
    reaches into an arrow lane, over the camera's path."""
    light = spot_light(stage)
    placement = stage.models[0].matrix()
    boxes = [part.bounds(placement) for part in load_model(stage.models[0].path).meshes
             if part.name.startswith("pillar_") and part.bounds(placement)[0, 2] > 0]
    assert len(boxes) == 4  # two pillars, two caps
    corners = np.array([[[box[i, 0], box[j, 1], box[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
                        for box in boxes])  # (4, 8, 3)
    found = []
    for players in (1, 2):
        spans = lane_spans(WIDE, players)
        for t in path_times(stage):
            view = stage_view(stage, light, float(t), WIDE, players=players)
            px, w = project(view.proj @ view.view, corners, WIDE)
            for box_px, box_w in zip(px, w, strict=True):
                if (box_w <= 0).any() or box_px[:, 1].max() < 0 or box_px[:, 1].min() > WIDE[1]:
                    continue  # behind the camera's plane (out of the picture) or above or below the frame
                x0, x1 = box_px[:, 0].min(), box_px[:, 0].max()
                if any(x1 > left and x0 < right for left, right in spans):
                    found.append((players, float(t)))
    return found


def test_the_simple_stage_keeps_its_front_pillars_out_of_the_lanes() -> None:
    """Its old orbit swung a front pillar's cap into the arrow lane; the swing in front keeps the front pillars
    at the frame's left edge in 1P and out of the picture in 2P."""
    stage = find_stage("simple")
    assert front_pillars_in_lanes(stage) == []
    orbit = dataclasses.replace(stage.camera, path=(), loop=False, position=(0.0, 2.6, 7.5), target=(0.0, 0.8, 0.0),
                                orbit_deg_per_s=4.0, screen_x=(0.5, 0.5))
    assert front_pillars_in_lanes(dataclasses.replace(stage, camera=orbit))  # the check sees the old one's
