"""The dancer's GL side: its body and mat uploaded once through the RenderContext, drawn as three DrawItems.

``DancerFigure`` turns a skeleton pose into DrawItems for ``StageRenderer.render(..., extra_items)``. The
whole body is one dynamic mesh, skinned on the CPU each frame (every vertex follows one joint; ~3k
vertices, one upload) so the dancer costs one draw per pass instead of one per part; its colours come
from a small palette texture that every effect already samples (white base colour times the texel of the
vertex's material). The body moves (``static=False``), casts shadows and gets outlines; the mat is static,
casts none, and each panel glows while lit: there is one palette per set of lit panels (16, made once), so
lighting a panel swaps a texture instead of uploading one (an upload into a texture still being drawn with
stalls a software renderer for a whole frame). ``DancerView`` ties it to a
DancerMotion: ``items(t, player_panels)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from game.chart.notes import PANELS
from game.dancer.geometry import Part, body_parts, mat_parts
from game.dancer.layout import placement_matrix
from game.dancer.motion import PoseCache
from game.dancer.skeleton import Skeleton, joint_index
from game.render.effects.base import DrawItem, Material, culls_back
from game.render.resources import interleave

if TYPE_CHECKING:
    from game.dancer.motion import DancerMotion
    from game.render.context import RenderContext
    from game.render.resources import Mesh
    from game.render.textures import Texture

__all__ = ["DancerFigure", "DancerView", "placement_matrix"]  # placement_matrix: from layout

PALETTE = {  # linear RGBA
    "shirt": (0.85, 0.18, 0.32, 1.0), "pants": (0.12, 0.16, 0.36, 1.0), "skin": (0.86, 0.62, 0.48, 1.0),
    "hair": (0.10, 0.07, 0.06, 1.0), "visor": (0.05, 0.05, 0.08, 1.0), "shoe": (0.95, 0.95, 0.92, 1.0),
    "base": (0.09, 0.09, 0.11, 1.0), "centre": (0.22, 0.22, 0.26, 1.0), "arrow": (0.96, 0.96, 0.98, 1.0),
}
PANEL_COLORS = ((0.75, 0.25, 0.85), (0.2, 0.65, 0.95), (0.25, 0.85, 0.35), (0.95, 0.55, 0.15))
PANEL_DIM = 0.35  # an unlit panel's brightness; a lit one is its colour mixed halfway to white
TEXELS = (*PALETTE, "panel0", "panel1", "panel2", "panel3")  # the palette texture, left to right
SURFACE = Material(base_color=np.ones(4), specular=np.full(3, 0.3), shininess=24.0)  # times the palette texel


def palette_uv(name: str) -> np.ndarray:
    """The texture coordinate of a material's palette texel (its centre)."""
    return np.array([(TEXELS.index(name) + 0.5) / len(TEXELS), 0.5])


def panel_rgba(lit: Sequence[bool]) -> np.ndarray:
    """(4, 4) the four panels' colours, lit ones mixed halfway to white."""
    colors = np.array(PANEL_COLORS, np.float64)
    on = np.asarray(lit, bool)[:, None]
    return np.c_[np.where(on, 0.5 * (colors + 1.0), colors * PANEL_DIM), np.ones(4)]


def merge(parts: Sequence[tuple[str, Part]]) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """(attributes, indices) of ``parts`` ((material, part) pairs) as one mesh, uvs on each palette texel."""
    positions, normals, uvs, indices, start = [], [], [], [], 0
    for material, (p, n, i) in parts:
        positions.append(p)
        normals.append(n)
        uvs.append(np.tile(palette_uv(material), (len(p), 1)))
        indices.append(np.asarray(i) + start)
        start += len(p)
    attributes = {"in_position": np.concatenate(positions), "in_normal": np.concatenate(normals),
                  "in_uv": np.concatenate(uvs)}
    return attributes, np.concatenate(indices)


class DancerFigure:
    """The figure and mat meshes on one RenderContext, placed on the stage by ``placement`` (stage from
    dancer frame; default ``placement_matrix()``: at the origin, back to the camera)."""

    def __init__(self, ctx: RenderContext, placement: np.ndarray | None = None) -> None:
        self.ctx = ctx
        self.placement = placement_matrix() if placement is None else np.asarray(placement, np.float64)
        self.meshes: list[Mesh] = []
        self.palettes: list[Texture] = []  # by lit-panel mask: bit p set while panel p is lit
        parts = sorted(body_parts(), key=lambda part: joint_index(part[0]))  # each joint's vertices in one run
        rest, indices = merge([(material, part) for _, material, part in parts])
        joints = np.concatenate([np.full(len(part[0]), joint_index(joint)) for joint, _, part in parts])
        starts = np.flatnonzero(np.r_[True, joints[1:] != joints[:-1]])
        self._runs = [(int(joints[a]), int(a), int(b)) for a, b in zip(starts, [*starts[1:], len(joints)], strict=True)]
        self._rest = rest  # in the joints' frames
        self._rows, _ = interleave(rest)  # the skinned vertices as the body mesh holds them, written in place
        # each run's reach from its joint: world bounds from the joints' positions, not from every vertex
        self._reach = np.array([np.linalg.norm(rest["in_position"][a:b], axis=1).max() for _, a, b in self._runs])
        self._run_joints = np.array([joint for joint, _, _ in self._runs])
        pieces = mat_parts()
        try:
            for mask in range(16):
                lit = [bool(mask >> p & 1) for p in range(PANELS)]
                self.palettes.append(ctx.texture2d((len(TEXELS), 1), 4, "f4", data=self._palette_image(lit),
                                                   filter="nearest", label=f"dancer:palette{mask}"))
            self.body = self._item(ctx.mesh(rest, indices, dynamic=True, label="dancer/body"), np.eye(4),
                                   static=False, casts_shadow=True, outline=True, name="dancer/body")
            boxes = [(name, part) for name, part in pieces if not name.startswith("arrow")]
            arrows = [("arrow", part) for name, part in pieces if name.startswith("arrow")]
            boxes, plates = merge(boxes), merge(arrows)
            self.mat = self._place(self._item(ctx.mesh(*boxes, label="mat/boxes"), self.placement, static=True,
                                              casts_shadow=False, outline=True, name="mat/boxes"), boxes[0])
            # open plates: no outline (an inverted hull of a plate is the plate) and both faces drawn
            self.arrows = self._place(self._item(ctx.mesh(*plates, label="mat/arrows"), self.placement,
                                                 closed=False, static=True, casts_shadow=False, outline=False,
                                                 name="mat/arrows"), plates[0])
        except BaseException:
            self.release()
            raise

    def _item(self, mesh: Mesh, model: np.ndarray, closed: bool = True, **flags: object) -> DrawItem:
        self.meshes.append(mesh)
        material = Material(SURFACE.base_color.copy(), SURFACE.specular.copy(), SURFACE.shininess, self.palettes[0])
        return DrawItem(mesh=mesh, model=model, material=material, cull_back=culls_back(closed, model), **flags)

    def _place(self, item: DrawItem, attributes: dict[str, np.ndarray]) -> DrawItem:
        """``item`` with the world bounds of its vertices under ``item.model`` (for culling)."""
        points = attributes["in_position"] @ item.model[:3, :3].T + item.model[:3, 3]
        item.bounds = np.stack([points.min(axis=0), points.max(axis=0)])
        return item

    @staticmethod
    def _palette_image(lit: Sequence[bool]) -> np.ndarray:
        return np.concatenate([np.array(list(PALETTE.values())), panel_rgba(lit)])[None].astype(np.float32)

    def body_items(self, skeleton: Skeleton) -> list[DrawItem]:
        """The body posed by ``skeleton`` (world (J, 4, 4)), without the mat: one item in stage space."""
        if not self.meshes:
            raise RuntimeError("dancer figure: items after release")
        world = self.placement @ skeleton.world  # (J, 4, 4)
        # every joint is a rotation times the placement's uniform scale: its normals turn by the rotation alone
        scale = np.maximum(np.cbrt(np.abs(np.linalg.det(world[:, :3, :3]))), 1e-30)
        turns = world[:, :3, :3] / scale[:, None, None]
        rest_positions, rest_normals, rows = self._rest["in_position"], self._rest["in_normal"], self._rows
        at, along = self.body.mesh.columns["in_position"], self.body.mesh.columns["in_normal"]
        for joint, a, b in self._runs:  # ~20 runs: a small matrix product each, no per-vertex matrices
            rows[a:b, at] = rest_positions[a:b] @ world[joint, :3, :3].T + world[joint, :3, 3]
            rows[a:b, along] = rest_normals[a:b] @ turns[joint].T  # stay unit length
        self.body.mesh.write_rows(rows)
        centres, reach = world[self._run_joints, :3, 3], (self._reach * scale[self._run_joints])[:, None]
        self.body.bounds = np.stack([(centres - reach).min(axis=0), (centres + reach).max(axis=0)])
        return [self.body]

    def items(self, skeleton: Skeleton, lit: Sequence[bool] = (False,) * 4) -> list[DrawItem]:
        """This frame's draw items: the posed body, and the mat with the panels in ``lit`` glowing."""
        body = self.body_items(skeleton)
        self.mat.material.texture = self.palettes[sum(1 << p for p, on in enumerate(lit) if on)]
        return [*body, self.mat, self.arrows]

    def release(self) -> None:
        """Release every mesh and the palettes (idempotent)."""
        for mesh in self.meshes:
            mesh.release()
        self.meshes.clear()
        for palette in self.palettes:
            palette.release()
        self.palettes.clear()


class DancerView:
    """A DancerMotion drawn by a DancerFigure: the dancer's DrawItems at song time ``t``."""

    def __init__(self, ctx: RenderContext, motion: DancerMotion, placement: np.ndarray | None = None) -> None:
        self.motion = motion
        self.poses = PoseCache(motion)
        self.figure = DancerFigure(ctx, placement)

    def items(self, t: float, player_panels: Sequence[bool] = (False,) * 4) -> list[DrawItem]:
        """DrawItems at song time ``t``; a panel lights where the dancer or the player (``player_panels``,
        e.g. the panels held down in play) stands."""
        own = self.motion.pressed_panels(t)
        lit = [a or bool(b) for a, b in zip(own, player_panels, strict=True)]
        return self.figure.items(self.poses.pose(t), lit)

    def release(self) -> None:
        """Release the figure's GL objects."""
        self.figure.release()
