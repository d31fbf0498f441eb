"""PN triangles (demos/smooth.glsl): level 1 is the input, the icosahedron bulges onto its
sphere, and the surface is watertight (captured triangles, welded, close up)."""

from __future__ import annotations

import numpy as np
import pytest

import glslkit as gk
from glslkit.demos import smooth
from glslkit.demos._common import shader_path


def captured(gpu, mesh, level: float, pn: int) -> np.ndarray:
    """Every triangle the geometry shader emitted, in object space: (T, 3, 3)."""
    with gpu.effect(shader_path("smooth.glsl")) as fx, gpu.target((16, 16)) as t:
        cap = t.capture(fx, mesh, uniforms={"level": level, "pn": pn})
    return cap["gPosition"].reshape(-1, 3, 3).astype(np.float64)


def test_level_one_is_the_input(gpu):
    mesh = smooth.prepared(gk.meshes.icosahedron())
    tris = captured(gpu, mesh, 1.0, 1)
    given = mesh.positions[mesh.indices.reshape(-1, 3)].astype(np.float64)
    assert tris.shape == given.shape == (20, 3, 3)
    # the same triangles (the tessellator may start each at another corner)
    key = lambda t: tuple(sorted(map(tuple, np.round(t, 5))))  # noqa: E731
    assert sorted(map(key, tris)) == sorted(map(key, given))


def test_icosahedron_bulges_onto_the_sphere(gpu):
    mesh = smooth.prepared(gk.meshes.icosahedron())
    r = np.linalg.norm(mesh.positions, axis=1)
    np.testing.assert_allclose(r, r[0], rtol=1e-6)  # a regular icosahedron, radius r[0]
    dev = {}
    for mode in (0, 1):
        p = captured(gpu, mesh, 16.0, mode).reshape(-1, 3)
        dev[mode] = np.abs(np.linalg.norm(p, axis=1) / r[0] - 1).max()
    # flat: the face centres sit at the inradius, 1 - 0.7947 = 20.5 % inside the sphere;
    # PN triangles: 5.9 % at worst (a cubic patch over a 63-degree arc), 3.5x closer
    assert 0.19 < dev[0] < 0.21
    assert dev[1] < 0.065
    assert dev[1] < dev[0] / 3


@pytest.mark.parametrize("name", ["icosahedron", "cube"])
def test_watertight(gpu, name):
    mesh = smooth.prepared(gk.meshes.mesh(name))
    tris = captured(gpu, mesh, 7.0, 1)
    keys = np.round(tris.reshape(-1, 3) / 1e-5).astype(np.int64)
    _, ids = np.unique(keys, axis=0, return_inverse=True)
    faces = ids.ravel().reshape(-1, 3)
    faces = faces[
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    ]
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert (counts == 2).all(), f"{(counts != 2).sum()} edges not shared by exactly two triangles"
    # Euler: a closed surface of genus 0 has V - E + F = 2
    v, e, f = len(np.unique(faces)), len(counts), len(faces)
    assert v - e + f == 2
