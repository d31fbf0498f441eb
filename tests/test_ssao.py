"""SSAO against a reference that is not SSAO: brute-force ambient occlusion, ray-cast in numpy
against the analytic scene the demo draws; the blur against the noise it must remove."""

from __future__ import annotations

import numpy as np
import pytest

from glslkit import geometry
from glslkit.demos import ssao
from glslkit.images import display

W, H = 192, 144


def _run(gpu, **options):
    pipe, made = ssao.pipeline(gpu, (W, H), **options)
    try:
        with pipe:
            pipe.run()
            return {k: pipe.read(k) for k in pipe.textures}
    finally:
        for obj in reversed(made):
            obj.release()


def _rays(step: int = 10):
    """World-space rays through a grid of pixel centres (rows top first, like glslkit images)."""
    cam = ssao.camera()
    inv = np.linalg.inv(cam.projection(W / H) @ cam.view())
    ys, xs = np.mgrid[step // 2 : H : step, step // 2 : W : step]
    ndc = np.stack([(xs + 0.5) / W * 2 - 1, 1 - (ys + 0.5) / H * 2], -1).reshape(-1, 2)

    def at(z: float) -> np.ndarray:
        h = np.concatenate([ndc, np.full((len(ndc), 1), z), np.ones((len(ndc), 1))], 1) @ inv.T
        return h[:, :3] / h[:, 3:]

    near, far = at(-1.0), at(1.0)
    d = far - near
    return near, d / np.linalg.norm(d, axis=1, keepdims=True), ys.reshape(-1), xs.reshape(-1)


@pytest.fixture(scope="module")
def reference():
    """Brute-force AO (256 cosine-weighted rays within the SSAO radius) at each grid pixel."""
    scene = geometry.ssao_scene()
    near, d, ys, xs = _rays()
    t, n = scene.intersect(near, d)
    hit = np.isfinite(t)
    points = near[hit] + d[hit] * t[hit, None]
    ao = scene.ambient_occlusion(points, n[hit], radius=0.5, rays=256)
    return {"ao": ao, "ys": ys[hit], "xs": xs[hit], "points": points, "normals": n[hit]}


def test_ssao_correlates_with_brute_force_occlusion(gpu, reference):
    out = _run(gpu, samples=32, kernel="hemisphere")
    got = out["blurY.ao"][reference["ys"], reference["xs"], 0].astype(np.float64)
    r = np.corrcoef(reference["ao"], got)[0, 1]
    assert r >= 0.85, f"Pearson r = {r:.3f}"  # 0.89-0.91 on llvmpipe at 192x144, 32 samples


def test_the_creases_are_as_dark_as_the_brute_force_reference(gpu, reference):
    """Where the reference is dark (an inside corner hides up to half the hemisphere), SSAO is
    dark too, and tracks it: not only a correlation, the level and the slope. Measured on
    llvmpipe at 192x144, 32 samples: mean 0.67 where the reference means 0.57 (0.87 with the
    centre-weighted kernel of the tutorials), slope 0.73 (0.30), 1st percentile 0.58."""
    out = _run(gpu, samples=32, kernel="hemisphere")["blurY.ao"][..., 0].astype(np.float64)
    ref = reference["ao"]
    got = out[reference["ys"], reference["xs"]]
    dark = ref < 0.7
    assert dark.sum() >= 5
    assert got[dark].mean() < ref[dark].mean() + 0.15, (got[dark].mean(), ref[dark].mean())
    assert np.polyfit(ref, got, 1)[0] > 0.55
    assert np.percentile(got, 1) < 0.68


def test_open_floor_is_unoccluded_and_an_inside_corner_is_dark(gpu, reference):
    out = _run(gpu, samples=32, kernel="hemisphere")["blurY.ao"][..., 0].astype(np.float64)
    pts, ao_ref = reference["points"], reference["ao"]
    on_floor = np.abs(pts[:, 1]) < 1e-6
    open_floor = on_floor & (ao_ref > 0.999)
    got = out[reference["ys"], reference["xs"]]
    assert open_floor.sum() > 20
    assert np.median(got[open_floor]) > 0.97
    # towards the crease between the floor and the back wall (z = -1.95): darker, monotonically
    wall = geometry.ssao_scene().boxes[0]
    front = wall.centre[2] + wall.half[2]
    near_wall = (
        on_floor & (np.abs(pts[:, 0]) < 0.3) & (pts[:, 2] > front) & (pts[:, 2] < front + 1.0)
    )
    if near_wall.sum() >= 3:
        dist = pts[near_wall, 2] - front
        assert np.corrcoef(dist, got[near_wall])[0, 1] > 0.5  # the closer to the corner, the darker
    assert got[on_floor].min() < 0.9  # contacts and creases do occlude


def test_the_lectures_sphere_kernel_also_finds_the_creases(gpu, reference):
    out = _run(gpu, samples=32, kernel="sphere")["blurY.ao"][..., 0].astype(np.float64)
    got = out[reference["ys"], reference["xs"]]
    r = np.corrcoef(reference["ao"], got)[0, 1]
    assert r > 0.5, f"Pearson r = {r:.3f}"  # weaker: half its samples sit inside every surface


WALL_ONLY = geometry.Scene(boxes=(geometry.ssao_scene().boxes[0],), spheres=())


def test_the_blur_removes_the_noise_pattern(gpu):
    """On a wall above the floor (nothing else in the scene), where the floor partly occludes
    the flat wall, the raw AO carries the 4x4 rotation tile's noise; the blur removes it."""
    w, h = 384, 288
    pipe, made = ssao.pipeline(
        gpu, (w, h), samples=8, radius=1.5, scene=WALL_ONLY.mesh(), view=ssao.camera()
    )
    try:
        with pipe:
            pipe.run()
            raw = pipe.read("ao.ao")[..., 0].astype(np.float64)
            blurred = pipe.read("blurY.ao")[..., 0].astype(np.float64)
            normal = pipe.read("gbuffer.normal")[..., :3].astype(np.float64)
    finally:
        for obj in reversed(made):
            obj.release()
    wall_n = normal[40, w - 40]  # the wall's face, above the crease (the floor sees little)
    wall = np.linalg.norm(normal - wall_n, axis=-1) < 1e-3
    occluded = (raw < 0.999) & wall  # the band lies on one plane: the blur mixes no edge
    counts = occluded.sum(axis=1)  # the 16 rows most occluded all along, then their longest
    r0 = int(np.argmax([counts[r : r + 16].min() for r in range(h - 16)]))  # run of columns
    r1 = r0 + 16
    every = np.concatenate([[False], occluded[r0:r1].all(axis=0), [False]]).astype(np.int8)
    starts, ends = np.where(np.diff(every) == 1)[0], np.where(np.diff(every) == -1)[0]
    longest = int(np.argmax(ends - starts))
    c0 = int(starts[longest]) + 4
    c1 = c0 + (int(ends[longest]) - 4 - c0) // 4 * 4  # whole tiles across
    assert c1 - c0 >= 8, (r0, r1, starts, ends)

    def band(a: np.ndarray) -> np.ndarray:
        b = a[r0:r1, c0:c1]
        return b - b.mean()

    def tile_power(b: np.ndarray) -> float:
        """Mean power at the tile's frequencies (periods 4 and 2, in x, y and both)."""
        p = np.abs(np.fft.fft2(b)) ** 2
        ny, nx = p.shape
        ks = [
            (ky, kx)
            for ky in (0, ny // 4, ny // 2, 3 * ny // 4)
            for kx in (0, nx // 4, nx // 2, 3 * nx // 4)
        ]
        return float(np.mean([p[k] for k in ks if k != (0, 0)]))

    def detail(b: np.ndarray) -> np.ndarray:
        """The band less a smooth surface fitted to it (a cubic in x and y, least squares): the
        occlusion's own gradient towards the crease is not noise."""
        yy, xx = np.mgrid[0 : b.shape[0], 0 : b.shape[1]]
        y, x = yy.ravel() / b.shape[0], xx.ravel() / b.shape[1]
        basis = np.stack([x**i * y**j for i in range(4) for j in range(4 - i)], axis=1)
        fit, *_ = np.linalg.lstsq(basis, b.ravel(), rcond=None)
        return b - (basis @ fit).reshape(b.shape)

    mean_raw = float((np.abs(np.fft.fft2(detail(band(raw)))) ** 2).mean())
    # stated: the blur leaves about 1% of the band's detail variance (0.008x on llvmpipe)
    assert detail(band(blurred)).var() < detail(band(raw)).var() / 2
    # the tile's frequencies carry the raw noise (about 30x the detail's mean power) and are
    # gone after the 4-wide blur (about 0.008x)
    assert tile_power(detail(band(raw))) > 0.3 * mean_raw
    assert tile_power(detail(band(blurred))) < 0.05 * mean_raw


def test_the_compute_pass_gives_the_same_occlusion(gpu):
    frag = _run(gpu, samples=16)["ao.ao"][..., 0].astype(np.float64)
    comp = _run(gpu, samples=16, compute=True)["ao.aoImage"][..., 0].astype(np.float64)
    assert np.abs(frag - comp).max() < 2e-3  # r16f against r32f storage


def test_half_resolution_ao(gpu):
    out = _run(gpu, samples=16, half=True)
    assert out["ao.ao"].shape[:2] == (H // 2, W // 2)
    assert out["composite.color"].shape[:2] == (H, W)


def test_every_pass_matches_its_golden(gpu):
    from pathlib import Path

    from glslkit.testing import assert_image_close

    out = _run(gpu, samples=16)
    golden = Path(__file__).parent / "golden" / "ssao_passes"
    for key in (
        "gbuffer.normal",
        "gbuffer.albedo",
        "gbuffer.depth",
        "ao.ao",
        "blurY.ao",
        "composite.color",
    ):
        picture = (np.clip(display(out[key], key)[0], 0, 1) * 255 + 0.5).astype(np.uint8)
        assert_image_close(picture, golden / f"{key}.png", context=gpu)
