"""The synthetic tracker check: calibrate the synthetic rig from its chessboard views, then track the
feet of a chart's steps from rendered stereo pairs and compare with the truth.

The report has the feet's position error (cm), the press events against the chart's note times
(missed, extra, timing error in ms) and the tracker's time per stereo pair (detection + triangulation).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from game.chart.notes import NoteTrack
from game.input.tracker.calibrate import StereoCalibration, calibrate_stereo
from game.input.tracker.interface import FeetToPanels
from game.input.tracker.steps import ChartSteps, FeetPath
from game.input.tracker.stereo import StereoTracker
from game.input.tracker.synthetic import SyntheticRig
from game.render.context import RenderContext

MATCH_WINDOW_S = 0.1  # a press this close to a note on its panel is that note's press


def calibrate_rig(rig: SyntheticRig, views: int = 12) -> StereoCalibration:
    """Calibrate the rig from ``views`` rendered chessboard pairs."""
    return calibrate_stereo([rig.render_board(pose) for pose in rig.board_poses(views)], rig.chessboard)


def match_presses(truth: list[tuple[float, int]], presses: list[tuple[float, int]]) -> tuple[list[float], int, int]:
    """Pair each true (t, panel) with the nearest unused press on its panel within MATCH_WINDOW_S.

    Returns the timing errors (press - truth, s) of the pairs, the missed notes and the extra presses.
    """
    used = [False] * len(presses)
    errors = []
    for t, panel in truth:
        best = None
        for i, (tp, pp) in enumerate(presses):
            near = not used[i] and pp == panel and abs(tp - t) <= MATCH_WINDOW_S
            if near and (best is None or abs(tp - t) < abs(presses[best][0] - t)):
                best = i
        if best is not None:
            used[best] = True
            errors.append(presses[best][0] - t)
    return errors, len(truth) - len(errors), used.count(False)


def run_check(ctx: RenderContext, notes: NoteTrack, start: float, end: float, fps: float = 60.0,
              calibration: StereoCalibration | None = None, path: FeetPath | None = None,
              frames_dir: Path | None = None) -> dict[str, object]:
    """Render ``[start, end]`` of the chart's steps at ``fps`` and track them; the report as a dict.

    ``path`` replaces the chart stepper (e.g. the dancer's feet); its presses are then compared with
    the note times of ``notes`` all the same. ``frames_dir`` gets a PNG of every 30th stereo pair.
    """
    rig = SyntheticRig(ctx)
    try:
        calibration_s = None  # only when calibrated here
        if calibration is None:
            began = time.perf_counter()
            calibration = calibrate_rig(rig)
            calibration_s = time.perf_counter() - began
        steps = ChartSteps(notes, start, end)
        path = path or steps
        tracker = StereoTracker(calibration)
        mapper = FeetToPanels(_NoFrames())
        errors, lost, seconds = [], 0, []
        times = start + np.arange(int(round((end - start) * fps)) + 1) / fps
        for index, t in enumerate(times):
            truth = path.feet_at(float(t))
            left, right = rig.render_feet(truth)
            if frames_dir is not None and index % 30 == 0:
                _save_pair(frames_dir / f"stereo_{index:04d}.png", left, right)
            began = time.perf_counter()
            frame = tracker.track(left, right, float(t))
            seconds.append(time.perf_counter() - began)
            mapper.feed(frame)
            seen = np.all(np.isfinite(frame.position[0]), axis=1)
            lost += int((~seen).sum())
            errors += np.linalg.norm(frame.position[0][seen] - truth[seen], axis=1).tolist()
        presses = [(e.t, e.panel) for e in mapper.poll(np.inf) if e.pressed]
    finally:
        rig.release()
    timing, missed, extra = match_presses(steps.note_times(), presses)
    err = np.asarray(errors if errors else [np.nan]) * 100.0
    ms = np.asarray(timing if timing else [np.nan]) * 1000.0
    return {
        "frames": len(times), "fps": fps,
        "mean_error_cm": float(err.mean()), "max_error_cm": float(err.max()), "lost_foot_frames": lost,
        "events": len(presses), "notes": len(steps.note_times()), "missed": missed, "extra": extra,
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
