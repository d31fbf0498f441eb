"""GPU particles against a numpy integration of the same equations (demos/particles)."""

from __future__ import annotations

import numpy as np
import pytest

from glslkit.demos import particles as pt


@pytest.mark.parametrize("method", ["compute", "feedback"])
def test_steps_match_numpy(gpu, method):
    n, k = 3000, 40  # 40 steps of 1/60 s: most particles fly, some bounce, some respawn
    sim = pt.Simulation(gpu, n, method, seed=7)
    try:
        start = sim.read()
        np.testing.assert_array_equal(start, pt.initial_state(n, seed=7))
        sim.step(k)
        got = sim.read()
    finally:
        sim.release()
    ref = pt.step_numpy(start, k, seed=7)
    respawned = ref[:, 7] > start[:, 7]
    assert 0.05 < respawned.mean() < 0.95  # the test exercises both paths
    assert (ref[:, 1] < 0.5).any()
    np.testing.assert_array_equal(got[:, 7], ref[:, 7])  # the same respawn decisions
    # float32 throughout; the GPU may fuse a multiply-add (one rounding fewer): 1e-4 over 40 steps
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-4)


def test_compute_and_feedback_agree(gpu):
    a = pt.Simulation(gpu, 2000, "compute", seed=3)
    b = pt.Simulation(gpu, 2000, "feedback", seed=3)
    try:
        a.step(25)
        b.step(25)
        np.testing.assert_allclose(a.read(), b.read(), rtol=0, atol=1e-5)
    finally:
        a.release()
        b.release()


def test_geometry_shader_emits_two_triangles_a_particle(gpu):
    n = 1234
    sim = pt.Simulation(gpu, n, "compute")
    r = pt.Renderer(gpu, n, (64, 64))
    try:
        sim.step(5)
        stats = r.draw(sim, stats=True)
        assert stats.primitives == 2 * n  # a 4-vertex strip per point: 2 triangles
    finally:
        r.release()
        sim.release()


def test_same_seed_same_image(gpu):
    def picture(seed: int) -> np.ndarray:
        sim = pt.Simulation(gpu, 5000, "compute", seed=seed)
        r = pt.Renderer(gpu, 5000, (96, 96))
        try:
            sim.step(30)
            r.draw(sim)
            return r.read()
        finally:
            r.release()
            sim.release()

    a, b, c = picture(5), picture(5), picture(6)
    assert (a == b).all()
    assert (a != c).any()
    assert a[..., :3].astype(float).mean() > 3  # not blank


def test_bad_method(gpu):
    from glslkit import InputError

    with pytest.raises(InputError, match="compute or feedback"):
        pt.Simulation(gpu, 10, "verlet")
