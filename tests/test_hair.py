"""Hair (demos/hair): ribbons exactly as wide on screen as asked, at any depth and angle; the
chain simulation keeps roots, segment lengths and the head."""

from __future__ import annotations

import numpy as np
import pytest

import glslkit as gk
from glslkit.demos import hair as hr
from glslkit.demos._common import load


def strand(gpu, a, b, nodes: int = 8) -> hr.Hair:
    t = np.linspace(0, 1, nodes)[:, None]
    pts = np.ones((nodes, 4), np.float32)
    pts[:, :3] = (1 - t) * np.asarray(a) + t * np.asarray(b)
    root = np.array([[*a, np.linalg.norm(np.subtract(b, a)) / (nodes - 1)]], np.float32)
    return hr.Hair(gpu, 1, nodes, root=root, start=pts)


def lit_mask(gpu, h: hr.Hair, width: float, distance: float, size: int = 128) -> np.ndarray:
    cam = gk.OrbitCamera(target=(0.0, 0.0, 0.0), distance=distance, azimuth=0.0, elevation=0.0)
    with load(gpu, "hair/draw.glsl") as fx, gpu.target((size, size)) as t:
        hr.draw(gpu, h, t, fx, None, cam, width)
        img = t.read()
    return img[..., :3].max(-1) > 40


@pytest.mark.parametrize("width", [2.0, 6.0, 11.0])
@pytest.mark.parametrize("distance", [3.0, 7.0])
def test_ribbon_width_in_pixels(gpu, width, distance):
    h = strand(gpu, (-0.6, 0.0, 0.0), (0.6, 0.0, 0.0))
    try:
        lit = lit_mask(gpu, h, width, distance)
    finally:
        h.release()
    cols = lit.sum(0)
    inside = np.nonzero(cols)[0][2:-2]  # columns away from the strand's two ends
    assert len(inside) > 20
    assert (cols[inside] == width).all(), cols[inside]


def test_diagonal_ribbon_area(gpu):
    h = strand(gpu, (-0.5, -0.4, 0.0), (0.5, 0.4, 0.0))
    try:
        lit = lit_mask(gpu, h, 5.0, 3.0, size=160)
    finally:
        h.release()
    ys, xs = np.nonzero(lit)
    length = np.hypot(xs.max() - xs.min(), ys.max() - ys.min())
    assert abs(lit.sum() / length - 5.0) < 0.35  # area / length = the width, across the slope


def test_chains_keep_roots_lengths_and_the_head(gpu):
    h = hr.Hair(gpu, 300, nodes=12, seed=4)
    try:
        start = h.read().copy()
        h.step(240)
        end = h.read()
    finally:
        h.release()
    np.testing.assert_allclose(end[:, 0], h.root[:, :3], atol=1e-6)  # roots stay
    seg = np.linalg.norm(np.diff(end, axis=1), axis=2)
    given = np.repeat(h.root[:, 3:4], 11, 1)
    q = seg / given  # a node pushed out of the head moves its segments by up to ~1.3 %
    assert (np.abs(q - 1) < 0.02).all()
    assert np.median(np.abs(seg / given - 1)) < 1e-4  # most segments exact
    assert (np.linalg.norm(end, axis=2) >= 1.0 - 1e-5).all()  # nothing inside the head
    assert end[:, -1, 1].mean() < start[:, -1, 1].mean() - 1.0  # the tips fell
