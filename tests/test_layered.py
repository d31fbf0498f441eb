"""Layered rendering (demos/layered): one draw writes six faces, each equal to that face drawn
alone through its own camera."""

from __future__ import annotations

import numpy as np

from glslkit.demos import layered


def test_each_face_equals_its_own_render(gpu):
    size = 48
    faces, emitted = layered.render_layered(gpu, size)
    assert faces.shape == (6, size, size, 4)
    triangles = sum(item["mesh"].element_count // 3 for item in layered.scene())
    assert emitted == 6 * triangles  # six invocations a triangle, each emits it once
    for i, (name, _, _) in enumerate(layered.FACES):
        alone = layered.render_face(gpu, size, i)
        diff = np.abs(faces[i].astype(int) - alone.astype(int))
        assert diff.max() <= 1, f"face {name}: max difference {diff.max()}"
    # and the faces differ from one another: each saw its own object
    colours = [faces[i][..., :3].reshape(-1, 3).mean(0) for i in range(6)]
    assert min(np.abs(a - b).sum() for j, a in enumerate(colours) for b in colours[j + 1 :]) > 1


def test_cross_places_the_faces(gpu):
    faces = np.stack([np.full((4, 4, 4), 40 * (i + 1), np.uint8) for i in range(6)])
    c = layered.cross(faces)
    assert c.shape == (12, 16, 4)
    names = [n for n, _, _ in layered.FACES]
    assert c[1, 5, 0] == 40 * (names.index("+Y") + 1)  # top middle
    assert c[5, 5, 0] == 40 * (names.index("-Z") + 1)  # the centre
    assert c[5, 13, 0] == 40 * (names.index("+Z") + 1)  # far right: behind
    assert c[9, 5, 0] == 40 * (names.index("-Y") + 1)
