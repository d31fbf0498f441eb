"""The tessellation demos' claims, checked: watertight LOD, culling counts, GS ribbons, wireframes."""

from __future__ import annotations

import numpy as np
import pytest

import glslkit as gk
from glslkit.demos import bezier, cull, isolines, lod
from glslkit.demos._common import load
from glslkit.pipeline import RenderSpec, render

from . import _tessref as ref


def _edge_points(cap, patch: int, axis: int, value: float) -> np.ndarray:
    sel = (cap["tePatch"][:, 0] == patch) & np.isclose(cap["teCoord"][:, axis], value)
    pts = np.unique(np.round(cap["tePosition"][sel], 5), axis=0)
    return pts[np.lexsort(pts.T[::-1])]


def _cracks(gpu, edge_levels: int) -> int:
    mesh, n = lod.terrain(), lod.GRID
    with load(gpu, "lod.glsl", EDGE_LEVELS=str(edge_levels)) as fx, gpu.target((256, 256)) as t:
        cap = t.capture(fx, mesh, camera=lod.camera())
    bad = 0
    for j in range(n):
        for i in range(n):
            k = j * n + i
            if i + 1 < n:  # the u = 1 edge of k is the u = 0 edge of its right neighbour
                a, b = _edge_points(cap, k, 0, 1.0), _edge_points(cap, k + 1, 0, 0.0)
                bad += a.shape != b.shape or not np.allclose(a, b, atol=1e-4)
            if j + 1 < n:  # the v = 1 edge of k is the v = 0 edge of the patch above
                a, b = _edge_points(cap, k, 1, 1.0), _edge_points(cap, k + n, 1, 0.0)
                bad += a.shape != b.shape or not np.allclose(a, b, atol=1e-4)
    return bad


def test_lod_terrain_is_watertight(gpu):
    assert _cracks(gpu, edge_levels=1) == 0


def test_per_patch_levels_crack_so_the_check_can_fail(gpu):
    assert _cracks(gpu, edge_levels=0) > 10


def _kept_patches(mesh: gk.Mesh, cam: gk.OrbitCamera, aspect: float) -> int:
    """The TCS's one-plane test, in numpy on the undisplaced corners."""
    u = cam.uniforms(aspect)
    corners = mesh.positions[mesh.indices.reshape(-1, 4)]
    clip = (
        np.concatenate([corners, np.ones(corners.shape[:2] + (1,))], axis=-1)
        @ (u["projMatrix"] @ u["modelviewMatrix"]).T
    )
    w = clip[..., 3]
    outside = np.zeros(len(clip), dtype=bool)
    for axis in range(3):
        outside |= (clip[..., axis] < -w).all(axis=1) | (clip[..., axis] > w).all(axis=1)
    return int((~outside).sum())


def test_culling_drops_the_patches_out_of_view_and_keeps_the_picture(gpu):
    size = 160
    both = cull.run_both(gpu, size)
    mesh = gk.meshes.quad_grid(cull.GRID, 6.0)
    per_patch = ref.quads(6, 6, "equal")
    kept = _kept_patches(mesh, cull.camera(), 1.0)
    assert 0 < kept < 0.6 * cull.GRID**2  # the camera sees a corner of the field
    assert both["all"][1] == cull.GRID**2 * per_patch
    assert both["culled"][1] == kept * per_patch
    diff = np.abs(both["all"][0].astype(int) - both["culled"][0].astype(int)).max(axis=-1)
    assert (diff > 0).mean() < 0.001  # the same picture where patches are visible


def test_isolines_ribbons_are_two_triangles_per_line(gpu):
    with load(gpu, "isolines.glsl") as fx, gpu.target((64, 64)) as t:
        for curves, segments in ((3, 5), (16, 8)):
            stats = t.draw(
                fx,
                isolines.patch(),
                uniforms={"curves": curves, "segments": segments},
                camera=isolines.camera(),
                stats=True,
            )
            assert stats.primitives == 2 * curves * segments
            cap = t.capture(
                fx,
                isolines.patch(),
                uniforms={"curves": curves, "segments": segments},
                camera=isolines.camera(),
            )
            assert cap.primitive == "triangles" and cap.primitives == 2 * curves * segments


def test_teapot_patch_counts_and_normals(gpu):
    with load(gpu, "bezier.glsl") as fx, gpu.target((64, 64)) as t:
        for level in (1, 3, 8):
            stats = t.draw(
                fx,
                gk.meshes.teapot(),
                uniforms={"level": level},
                camera=bezier.camera(),
                stats=True,
            )
            assert stats.primitives == 32 * ref.quads(level, level, "equal")
        cap = t.capture(fx, gk.meshes.teapot(), uniforms={"level": 4}, camera=bezier.camera())
    np.testing.assert_allclose(np.linalg.norm(cap["teNormal"], axis=1), 1.0, atol=1e-4)
    # Bezier patches interpolate their corner control points: every corner appears in the capture
    corners = (
        gk.meshes.teapot()
        .positions[gk.meshes.teapot().indices.reshape(32, 16)[:, [0, 3, 12, 15]]]
        .reshape(-1, 3)
    )
    got = cap["tePosition"]
    nearest = np.min(np.linalg.norm(got[None, :, :] - corners[:, None, :], axis=-1), axis=1)
    assert nearest.max() < 1e-4


@pytest.mark.parametrize("sequence", ["wfw", "fwf"])
def test_wireframe_and_fill_alternate_safely(gpu, sequence):
    # llvmpipe corrupts its heap when one tessellation program alternates polygon modes;
    # glslkit draws wireframes with a twin program. Every draw must equal a fresh one.
    mesh, cam = gk.meshes.teapot(), bezier.camera()
    with load(gpu, "bezier.glsl") as fx:
        images = [
            render(
                gpu, fx, mesh, RenderSpec((96, 96), {"level": 2}, camera=cam, wireframe=c == "w")
            )[0]
            for c in sequence
        ]
    with load(gpu, "bezier.glsl") as fresh_w, load(gpu, "bezier.glsl") as fresh_f:
        wire = render(
            gpu, fresh_w, mesh, RenderSpec((96, 96), {"level": 2}, camera=cam, wireframe=True)
        )[0]
        fill = render(gpu, fresh_f, mesh, RenderSpec((96, 96), {"level": 2}, camera=cam))[0]
    for c, img in zip(sequence, images, strict=True):
        np.testing.assert_array_equal(img, wire if c == "w" else fill)
    assert wire[..., :3].max() > 0 and not np.array_equal(wire, fill)
