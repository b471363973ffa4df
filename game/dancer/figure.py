"""The dancer's GL side: its body and mat uploaded once through the RenderContext, drawn as DrawItems.

``DancerFigure`` owns one mesh per body part and mat piece (created in ``__init__``, freed in
``release``) and turns a skeleton pose into DrawItems for ``StageRenderer.render(..., extra_items)``:
body parts move (``static=False``), cast shadows and get outlines; the mat is static, casts none, and
each panel glows while lit. ``DancerView`` ties it to a DancerMotion: ``items(t, player_panels)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from game.dancer.geometry import body_parts, mat_parts
from game.dancer.layout import placement_matrix
from game.dancer.skeleton import Skeleton, joint_index
from game.render.effects.base import DrawItem, Material

if TYPE_CHECKING:
    from game.dancer.motion import DancerMotion
    from game.render.context import RenderContext
    from game.render.resources import Mesh

__all__ = ["DancerFigure", "DancerView", "placement_matrix"]  # placement_matrix: from layout

PALETTE = {  # linear RGBA, specular strength
    "shirt": ((0.85, 0.18, 0.32, 1.0), 0.25), "pants": ((0.12, 0.16, 0.36, 1.0), 0.2),
    "skin": ((0.86, 0.62, 0.48, 1.0), 0.2), "hair": ((0.10, 0.07, 0.06, 1.0), 0.4),
    "visor": ((0.05, 0.05, 0.08, 1.0), 0.9), "shoe": ((0.95, 0.95, 0.92, 1.0), 0.35),
    "base": ((0.09, 0.09, 0.11, 1.0), 0.3), "centre": ((0.22, 0.22, 0.26, 1.0), 0.3),
}
PANEL_COLORS = ((0.75, 0.25, 0.85), (0.2, 0.65, 0.95), (0.25, 0.85, 0.35), (0.95, 0.55, 0.15))
PANEL_DIM = 0.35  # an unlit panel's brightness; a lit one is its colour mixed halfway to white


def _material(name: str) -> Material:
    color, specular = PALETTE[name]
    return Material(base_color=np.array(color), specular=np.full(3, specular), shininess=24.0)


class DancerFigure:
    """The figure and mat meshes on one RenderContext, placed on the stage by ``placement`` (stage from
    dancer frame; default ``placement_matrix()``: at the origin, back to the camera)."""

    def __init__(self, ctx: RenderContext, placement: np.ndarray | None = None) -> None:
        colors = np.array(PANEL_COLORS, np.float64)  # (4, 3); [0] unlit, [1] lit RGBA per panel, made once
        self._panel_rgba = np.stack([np.c_[colors * PANEL_DIM, np.ones(4)], np.c_[0.5 * (colors + 1.0), np.ones(4)]])
        self.ctx = ctx
        self.placement = placement_matrix() if placement is None else np.asarray(placement, np.float64)
        self.meshes: list[Mesh] = []
        self._body: list[tuple[int, DrawItem]] = []
        self._panels: list[DrawItem] = []
        self._mat: list[DrawItem] = []
        try:
            for joint, material, part in body_parts():
                item = DrawItem(mesh=self._upload(part, f"dancer/{joint}"), model=np.eye(4),
                                material=_material(material), static=False, casts_shadow=True, outline=True,
                                name=f"dancer/{joint}")
                self._body.append((joint_index(joint), item))
            for name, part in mat_parts():
                material = _material(name) if name in PALETTE else self._panel_material(name)
                item = DrawItem(mesh=self._upload(part, f"mat/{name}"), model=self.placement, material=material,
                                static=True, casts_shadow=False, outline=not name.startswith("arrow"),
                                name=f"mat/{name}")
                self._mat.append(item)
                if name.startswith("panel"):
                    self._panels.append(item)
        except BaseException:
            self.release()
            raise

    @staticmethod
    def _panel_material(name: str) -> Material:
        if name.startswith("arrow"):
            return Material(base_color=np.array([0.96, 0.96, 0.98, 1.0]), specular=np.full(3, 0.2))
        return Material(base_color=np.append(np.array(PANEL_COLORS[int(name[-1])]) * PANEL_DIM, 1.0),
                        specular=np.full(3, 0.3))

    def _upload(self, part: tuple[np.ndarray, np.ndarray, np.ndarray], label: str) -> Mesh:
        positions, normals, indices = part
        mesh = self.ctx.mesh({"in_position": positions, "in_normal": normals}, indices, label=label)
        self.meshes.append(mesh)
        return mesh

    def body_items(self, skeleton: Skeleton) -> list[DrawItem]:
        """The body parts posed by ``skeleton`` (world (J, 4, 4)), without the mat."""
        if not self.meshes:
            raise RuntimeError("dancer figure: items after release")
        world = self.placement @ skeleton.world  # (J, 4, 4)
        for joint, item in self._body:
            item.model = world[joint]
        return [item for _, item in self._body]

    def items(self, skeleton: Skeleton, lit: Sequence[bool] = (False,) * 4) -> list[DrawItem]:
        """This frame's draw items: the posed body, and the mat with the panels in ``lit`` glowing."""
        body = self.body_items(skeleton)
        for p, item in enumerate(self._panels):
            item.material.base_color = self._panel_rgba[int(bool(lit[p])), p]
        return body + self._mat

    def release(self) -> None:
        """Release every mesh (idempotent)."""
        for mesh in self.meshes:
            mesh.release()
        self.meshes.clear()


class DancerView:
    """A DancerMotion drawn by a DancerFigure: the dancer's DrawItems at song time ``t``."""

    def __init__(self, ctx: RenderContext, motion: DancerMotion, placement: np.ndarray | None = None) -> None:
        self.motion = motion
        self.figure = DancerFigure(ctx, placement)

    def items(self, t: float, player_panels: Sequence[bool] = (False,) * 4) -> list[DrawItem]:
        """DrawItems at song time ``t``; a panel lights where the dancer or the player (``player_panels``,
        e.g. the panels held down in play) stands."""
        feet = self.motion.feet(t)
        own = self.motion.pressed_panels(t, feet)
        lit = [a or bool(b) for a, b in zip(own, player_panels, strict=True)]
        return self.figure.items(self.motion.pose(t, feet), lit)

    def release(self) -> None:
        """Release the figure's GL objects."""
        self.figure.release()
