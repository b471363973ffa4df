"""The synthetic tracker check: calibrate the synthetic rig from its chessboard views, then track the
virtual dancer's feet through a chart excerpt from rendered stereo pairs and compare with the truth.

The report has the feet's position error (cm) against the soles where the rendered dancer's markers
put them, the frames where a foot's marker was hidden from a camera, the press events against the
chart's note times (missed, extra, timing error in ms) and the tracker's time per stereo pair.
Presses and notes within ``EDGE_S`` of the excerpt's ends are left out of the count (a foot standing
on a panel when the cameras start is no step; a note at the very end has no time to commit).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from game.chart.song import Chart
from game.input.tracker.dancer_path import DancerFeetPath
from game.input.tracker.interface import FeetToPanels
from game.input.tracker.rig_calibration import StereoCalibration, calibrate_stereo
from game.input.tracker.stereo import StereoTracker
from game.render.context import RenderContext
from game.tracker_check.rig import SyntheticRig

MATCH_WINDOW_S = 0.1  # a press this close to a note on its panel is that note's press
EDGE_S = 0.1  # presses and notes this close to the excerpt's ends are not counted


def calibrate_rig(rig: SyntheticRig, views: int = 12) -> StereoCalibration:
    """Calibrate the rig from ``views`` rendered chessboard pairs."""
    return calibrate_stereo([rig.render_board(pose) for pose in rig.board_poses(views)], rig.chessboard)


def match_presses(truth: list[tuple[float, int]], presses: list[tuple[float, int]],
                  counted: tuple[float, float] = (-np.inf, np.inf)) -> tuple[list[float], int, int]:
    """Pair each true (t, panel) with the nearest unused press on its panel within MATCH_WINDOW_S.

    Returns the timing errors (press - truth, s) of the pairs, the missed notes and the extra presses,
    each only of those inside ``counted`` (an interval of time).
    """
    used = [False] * len(presses)
    errors, missed = [], 0
    for t, panel in truth:
        best = None
        for i, (tp, pp) in enumerate(presses):
            near = not used[i] and pp == panel and abs(tp - t) <= MATCH_WINDOW_S
            if near and (best is None or abs(tp - t) < abs(presses[best][0] - t)):
                best = i
        inside = counted[0] <= t <= counted[1]
        if best is not None:
            used[best] = True
            if inside:
                errors.append(presses[best][0] - t)
        missed += best is None and inside
    extra = sum(not u and counted[0] <= tp <= counted[1] for u, (tp, _) in zip(used, presses, strict=True))
    return errors, missed, extra


def run_check(ctx: RenderContext, chart: Chart, start: float, end: float, fps: float = 60.0,
              calibration: StereoCalibration | None = None, frames_dir: Path | None = None) -> dict[str, object]:
    """Render the dancer dancing ``[start, end]`` of ``chart`` at ``fps`` and track it; the report as a dict.

    ``frames_dir`` gets a PNG of every 30th stereo pair.
    """
    dancer = DancerFeetPath.from_chart(chart)
    rig = SyntheticRig(ctx)
    try:
        calibration_s = None  # only when calibrated here
        if calibration is None:
            began = time.perf_counter()
            calibration = calibrate_rig(rig)
            calibration_s = time.perf_counter() - began
        tracker = StereoTracker(calibration)
        mapper = FeetToPanels(_NoFrames())
        errors, hidden, seconds = [], 0, []
        times = start + np.arange(int(round((end - start) * fps)) + 1) / fps
        for index, t in enumerate(times):
            skeleton = dancer.pose_at(float(t))
            left, right = rig.render_dancer(skeleton)
            if frames_dir is not None and index % 30 == 0:
                _save_pair(frames_dir / f"stereo_{index:04d}.png", left, right)
            began = time.perf_counter()
            frame = tracker.track(left, right, float(t))
            seconds.append(time.perf_counter() - began)
            mapper.feed(frame)
            truth = dancer.feet_at(float(t))
            seen = np.all(np.isfinite(frame.position[0]), axis=1)
            hidden += int((~seen).sum())
            errors += np.linalg.norm(frame.position[0][seen] - truth[seen], axis=1).tolist()
        presses = [(e.t, e.panel) for e in mapper.poll(np.inf) if e.pressed]
    finally:
        rig.release()
    counted = (start + EDGE_S, end - EDGE_S)
    truth_notes = dancer.note_times(chart.notes, start - 1.0, end + 1.0)
    timing, missed, extra = match_presses(truth_notes, presses, counted)
    err = np.asarray(errors if errors else [np.nan]) * 100.0
    ms = np.asarray(timing if timing else [np.nan]) * 1000.0
    return {
        "frames": len(times), "fps": fps,
        "mean_error_cm": float(err.mean()), "max_error_cm": float(err.max()), "lost_foot_frames": hidden,
        "events": sum(counted[0] <= t <= counted[1] for t, _ in presses),
        "notes": sum(counted[0] <= t <= counted[1] for t, _ in truth_notes), "missed": missed, "extra": extra,
        "event_error_ms": {"mean": float(ms.mean()), "max_abs": float(np.abs(ms).max())},
        "calibration_rms_px": calibration.rms, "calibration_s": calibration_s,
        "tracker_ms_per_pair": {"mean": 1000.0 * float(np.mean(seconds)), "median": 1000.0 * float(np.median(seconds)),
                                "max": 1000.0 * float(np.max(seconds))},
        "image_size": list(rig.cameras[0].size),
    }


class _NoFrames:
    """A tracker stand-in for a mapper that is fed frames directly."""

    players = 1

    def frames(self, now: float) -> list:
        return []


def _save_pair(path: Path, left: np.ndarray, right: np.ndarray) -> None:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.hstack([left, right])).save(path)
