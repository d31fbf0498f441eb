"""The tessellator's output captured and counted against the GL spec, on a real context."""

from __future__ import annotations

import numpy as np
import pytest

import glslkit as gk
from glslkit.demos._common import shader_path

from . import _tessref as ref

ICOSPHERE = shader_path("icosphere.glsl")

FACTS = {  # ../shared/FACTS.md, uniform inner = outer = n, n = 1..8, measured on this machine
    ("triangles", "equal"): [1, 6, 13, 24, 37, 54, 73, 96],
    ("triangles", "fractional_odd"): [1, 13, 13, 37, 37, 73, 73, 121],
    ("triangles", "fractional_even"): [6, 6, 24, 24, 54, 54, 96, 96],
    ("quads", "equal"): [2, 8, 18, 32, 50, 72, 98, 128],
    ("quads", "fractional_odd"): [2, 18, 18, 50, 50, 98, 98, 162],
    ("quads", "fractional_even"): [8, 8, 32, 32, 72, 72, 128, 128],
    ("isolines", "equal"): [1, 4, 9, 16, 25, 36, 49, 64],
    ("isolines", "fractional_odd"): [1, 6, 9, 20, 25, 42, 49, 72],
    ("isolines", "fractional_even"): [2, 4, 12, 16, 30, 36, 56, 64],
}

TEMPLATE = """
#version 400 core
-- Vertex
in vec3 in_Position;
out vec3 vPosition;
void main() { vPosition = in_Position; }
-- TessControl
layout(vertices = {n}) out;
in vec3 vPosition[];
out vec3 tcPosition[];
uniform float inner;
uniform float outer;
void main() {
    tcPosition[gl_InvocationID] = vPosition[gl_InvocationID];
    if (gl_InvocationID == 0) {
        gl_TessLevelInner[0] = inner;
        gl_TessLevelInner[1] = inner;
        gl_TessLevelOuter[0] = {outer0};
        gl_TessLevelOuter[1] = outer;
        gl_TessLevelOuter[2] = outer;
        gl_TessLevelOuter[3] = outer;
    }
}
-- TessEval
layout({mode}, {spacing}_spacing, ccw) in;
in vec3 tcPosition[];
out vec3 teCoord;
void main() {
    teCoord = gl_TessCoord;
    gl_Position = vec4(gl_TessCoord, 1.0);
}
-- Fragment
out vec4 c;
void main() { c = vec4(1); }
"""

MESHES = {"triangles": ("icosahedron", 3), "quads": ("quad", 4), "isolines": ("quad", 4)}


def _effect(gpu, mode: str, spacing: str, uniform_outer0: bool):
    n = MESHES[mode][1]
    src = TEMPLATE.replace("{n}", str(n)).replace("{mode}", mode).replace("{spacing}", spacing)
    src = src.replace("{outer0}", "inner" if not uniform_outer0 else "outer")
    return gpu.effect(source=src)


def _patch_mesh(mode: str) -> gk.Mesh:
    if mode == "triangles":
        p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
        return gk.meshes.make_mesh("tri", p, primitive="patches", patch_size=3)
    return gk.meshes.quad_patch()


@pytest.mark.parametrize("mode", ["triangles", "quads", "isolines"])
@pytest.mark.parametrize("spacing", ["equal", "fractional_odd", "fractional_even"])
def test_uniform_levels_match_the_spec_and_facts(gpu, mode, spacing):
    counter = {"triangles": ref.triangles, "quads": ref.quads, "isolines": ref.isolines}[mode]
    mesh = _patch_mesh(mode)
    with _effect(gpu, mode, spacing, uniform_outer0=True) as fx, gpu.target((4, 4)) as t:
        got = [
            t.capture(fx, mesh, uniforms={"inner": n, "outer": n}).primitives for n in range(1, 9)
        ]
    assert got == [counter(n, n, spacing) for n in range(1, 9)]
    assert got == FACTS[(mode, spacing)]


@pytest.mark.parametrize("mode", ["triangles", "quads"])
def test_grid_of_inner_and_outer_levels_equal_spacing(gpu, mode):
    counter = ref.triangles if mode == "triangles" else ref.quads
    mesh = _patch_mesh(mode)
    with _effect(gpu, mode, "equal", uniform_outer0=True) as fx, gpu.target((4, 4)) as t:
        for inner in range(1, 9):
            for outer in range(1, 9):
                got = t.capture(fx, mesh, uniforms={"inner": inner, "outer": outer}).primitives
                assert got == counter(inner, outer, "equal"), (inner, outer)


def test_isolines_grid(gpu):
    mesh = _patch_mesh("isolines")
    with _effect(gpu, "isolines", "equal", uniform_outer0=False) as fx, gpu.target((4, 4)) as t:
        for lines in range(1, 9):
            for segments in range(1, 9):
                c = t.capture(fx, mesh, uniforms={"inner": lines, "outer": segments})
                assert c.primitive == "lines"
                assert c.primitives == lines * segments, (lines, segments)


def test_fractional_levels_capture_the_rounded_count(gpu):
    mesh = _patch_mesh("triangles")
    with (
        _effect(gpu, "triangles", "fractional_odd", uniform_outer0=True) as fx,
        gpu.target((4, 4)) as t,
    ):
        for level in (1.5, 2.25, 3.0, 3.75, 4.5, 6.1):
            got = t.capture(fx, mesh, uniforms={"inner": level, "outer": level}).primitives
            assert got == ref.triangles(level, level, "fractional_odd"), level


def test_icosphere_positions_lie_on_the_sphere_and_coords_are_barycentric(gpu):
    src = ICOSPHERE.read_text()
    with gpu.effect(source=src) as fx, gpu.target((8, 8)) as t:
        fx["radius"] = 2.5
        c = t.capture(fx, gk.meshes.icosahedron(), uniforms={"innerTess": 5, "outerTess": 5})
    assert c.primitives == 20 * ref.triangles(5, 5, "equal")
    # the geometry shader passes tePatchDistance (the TES's gl_TessCoord) through
    np.testing.assert_allclose(c["gPatchDistance"].sum(axis=1), 1.0, atol=1e-6)
    normals = c["gFacetNormal"]
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
    tri = c["gTriDistance"].reshape(-1, 3, 3)
    np.testing.assert_array_equal(tri[0], np.eye(3))  # triangles in -> triangles out, one per input


def test_tes_positions_on_the_sphere(gpu):
    src = ICOSPHERE.read_text()
    # capture the TES output by removing the geometry stage
    start, end = src.index("#ifdef _GEOMETRY_"), src.index("#ifdef _FRAGMENT_")
    no_gs = src[:start] + src[end:].replace(
        "in vec3 gFacetNormal;", "in vec3 tePosition; vec3 gFacetNormal = tePosition;"
    )
    no_gs = no_gs.replace(
        "in vec3 gPatchDistance;", "in vec3 tePatchDistance; vec3 gPatchDistance = tePatchDistance;"
    )
    no_gs = no_gs.replace("in vec3 gTriDistance;", "vec3 gTriDistance = vec3(1);")
    with gpu.effect(source=no_gs) as fx, gpu.target((8, 8)) as t:
        fx["radius"] = 1.75
        c = t.capture(fx, gk.meshes.icosahedron(), uniforms={"innerTess": 6, "outerTess": 6})
    np.testing.assert_allclose(np.linalg.norm(c["tePosition"], axis=1), 1.75, rtol=1e-5)
    np.testing.assert_allclose(c["tePatchDistance"].sum(axis=1), 1.0, atol=1e-5)
    assert c.position_name() == "tePosition"


def test_zero_level_discards_the_patch_and_says_why(gpu):
    mesh = _patch_mesh("quads")
    with _effect(gpu, "quads", "equal", uniform_outer0=True) as fx, gpu.target((4, 4)) as t:
        c = t.capture(fx, mesh, uniforms={"inner": 3, "outer": 0})
    assert c.primitives == 0
    assert any("discarded" in n for n in c.notes)
