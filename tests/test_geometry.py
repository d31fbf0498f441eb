"""Built-in meshes and the camera, pure numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from glslkit import geometry as g


def _face_normals(mesh):
    f = mesh.positions[mesh.indices.reshape(-1, 3)].astype(np.float64)
    return np.cross(f[:, 1] - f[:, 0], f[:, 2] - f[:, 0]), f.mean(axis=1)


def test_icosahedron():
    m = g.icosahedron()
    assert m.vertex_count == 12 and len(m.indices) == 60
    np.testing.assert_allclose(np.linalg.norm(m.positions, axis=1), 1.0, rtol=1e-6)
    n, c = _face_normals(m)
    assert (np.einsum("ij,ij->i", n, c) > 0).all()  # ccw seen from outside
    edges = {
        tuple(sorted(e))
        for f in m.indices.reshape(-1, 3)
        for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))
    }
    assert len(edges) == 30  # closed: V - E + F = 2


@pytest.mark.parametrize("make", [g.cube, g.uv_sphere])
def test_closed_shapes_wind_outward(make):
    n, c = _face_normals(make())
    ok = np.linalg.norm(n, axis=1) > 1e-9
    assert (np.einsum("ij,ij->i", n, c)[ok] > 0).all()


def test_teapot_patches():
    t = g.teapot()
    assert t.vertex_count == 306 and t.primitive == "patches" and t.patch_size == 16
    assert len(t.indices) == 32 * 16


def test_camera_framing_fills_the_requested_fraction():
    cam = g.OrbitCamera.framing(np.array([1.0, 2.0, 3.0]), 2.0, fill=0.6)
    assert cam.silhouette_radius(2.0) == pytest.approx(0.6)
    mvp = cam.uniforms(1.0)["mvp"]
    centre = mvp @ np.array([1.0, 2.0, 3.0, 1.0])
    np.testing.assert_allclose(centre[:2] / centre[3], 0.0, atol=1e-9)
    assert math.isclose(np.linalg.norm(cam.eye - np.array([1.0, 2.0, 3.0])), cam.distance)


def test_unknown_mesh_name():
    from glslkit.errors import InputError

    with pytest.raises(InputError, match="unknown mesh"):
        g.mesh("dodecahedron")
