"""What a user's shader test looks like with the glslkit plugin: three lines each."""

from pathlib import Path

import numpy as np
import pytest

from glslkit.testing import assert_image_close, capture, render

HERE = Path(__file__).resolve().parent
SPHERE = HERE.parent / "icosphere.glsl"


def test_sphere_matches_its_golden(gl):
    image = render(gl, SPHERE.as_posix(), "icosahedron", (96, 96), {"innerTess": 3, "outerTess": 3})
    assert_image_close(image, HERE / "golden" / "sphere.png", context=gl)


def test_tessellation_emits_the_spec_count(gl):
    cap = capture(gl, SPHERE.as_posix(), "icosahedron", {"innerTess": 4, "outerTess": 4})
    assert cap.primitives == 20 * 24  # floor(3 n^2 / 2) triangles per patch at level n = 4
    np.testing.assert_allclose(np.linalg.norm(cap.positions(), axis=1), 1.0, atol=1e-4)


@pytest.mark.requires_gl(4, 3)
def test_compute_needs_gl_43(gl):
    fx = gl.effect(
        source="#version 430 core\n-- Compute\nlayout(local_size_x = 1) in;\nvoid main() {}\n"
    )
    fx.dispatch(1)
    fx.release()
