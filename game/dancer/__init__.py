"""The virtual dancer: a figure on the stage that dances the chart's steps in time with the song.

GL-free core: ``layout`` (mat and dancer frame), ``skeleton`` (19 joints, forward kinematics), ``planner``
(notes -> timed foot plants), ``ik`` (two-bone IK), ``motion`` (``DancerMotion.pose(t)``, a pure function
of song time) and ``report`` (touchdowns measured from the pose). GL side: ``figure`` (``DancerView``:
DrawItems for ``StageRenderer.render(..., extra_items)``) and ``frames`` (PNG frames, per-frame cost).
The GL modules are not imported here, so the core stays importable without OpenGL.
"""

from game.dancer.motion import DancerMotion
from game.dancer.planner import StepPlan, plan_steps
from game.dancer.report import dancer_report

__all__ = ["DancerMotion", "StepPlan", "dancer_report", "plan_steps"]
