"""Which meshes may be drawn with back faces culled (game.stages.model.is_closed)."""

from __future__ import annotations

import numpy as np
import trimesh

from game.stages.model import is_closed


def test_a_box_is_closed_whole_or_split_at_its_seams() -> None:
    box = trimesh.creation.box()
    assert is_closed(box.vertices, box.faces)
    box.unmerge_vertices()  # every face its own vertices, as a UV or normal seam leaves them in a file
    assert is_closed(box.vertices, box.faces)


def test_two_separate_boxes_are_closed() -> None:
    a, b = trimesh.creation.box(), trimesh.creation.box()
    b.apply_translation((3.0, 0.0, 0.0))
    both = trimesh.util.concatenate([a, b])
    assert is_closed(both.vertices, both.faces)


def test_open_inside_out_or_inconsistent_meshes_are_not() -> None:
    box = trimesh.creation.box()
    assert not is_closed(box.vertices, box.faces[1:])  # a hole
    assert not is_closed(box.vertices, box.faces[:, ::-1])  # wound inwards: negative volume
    flipped = box.faces.copy()
    flipped[0] = flipped[0, ::-1]
    assert not is_closed(box.vertices, flipped)  # one face against its neighbours
    plane = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], float)
    assert not is_closed(plane, [[0, 2, 1], [0, 3, 2]])
    assert not is_closed(box.vertices, np.zeros((0, 3), int))


def test_degenerate_triangles_do_not_open_a_closed_mesh() -> None:
    box = trimesh.creation.box()
    faces = np.vstack([box.faces, [[0, 0, 1]]])  # a zero-area sliver on an edge
    assert is_closed(box.vertices, faces)
