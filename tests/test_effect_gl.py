"""Effects on a real llvmpipe context: counts from the GL spec, mapped errors, checked uniforms."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import glslkit as gk
from glslkit.pipeline import RenderSpec, render

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture
def ico(gpu):
    fx = gpu.effect(EXAMPLES / "icosphere.glsl")
    yield fx
    fx.release()


@pytest.mark.parametrize("n", range(1, 9))
def test_icosphere_triangle_count_follows_the_spec(gpu, ico, n):
    # GL spec, triangle tessellation with uniform level n (equal_spacing): floor(3 n^2 / 2) per patch
    expected = 20 * math.floor(3 * n * n / 2)
    with gpu.target((64, 64)) as t:
        stats = t.draw(
            ico, gk.meshes.icosahedron(), uniforms={"innerTess": n, "outerTess": n}, stats=True
        )
    assert stats.primitives == expected
    assert stats.patch_vertices == 3 and stats.mode == "patches"


def test_icosphere_disc_has_the_projected_radius(gpu, ico):
    size = 256
    mesh = gk.meshes.icosahedron()
    cam = gk.OrbitCamera.framing(*mesh.bounding_sphere())
    image, _ = render(
        gpu,
        ico,
        mesh,
        RenderSpec(
            (size, size), {"innerTess": 8, "outerTess": 8}, camera=cam, background=(0, 0, 0, 0)
        ),
    )
    covered = image[..., 3] > 0  # alpha is 1 wherever a fragment landed
    measured = math.sqrt(covered.sum() / math.pi)
    expected = gk.meshes.projected_radius_px(cam, 1.0, size)
    assert abs(measured - expected) / expected < 0.03, (measured, expected)
    ys, xs = np.nonzero(covered)
    assert abs(xs.mean() - (size - 1) / 2) < 1.5 and abs(ys.mean() - (size - 1) / 2) < 1.5


def test_error_in_included_file_is_reported_at_its_line(gpu, tmp_path):
    lines = [f"// filler {i}" for i in range(1, 7)] + ["float broken() { return undefined_thing; }"]
    (tmp_path / "inc.glsl").write_text("\n".join(lines) + "\n")
    (tmp_path / "fx.glsl").write_text(
        '#version 400 core\n#include "inc.glsl"\n-- Vertex\nvoid main() { gl_Position = vec4(broken()); }\n'
        "-- Fragment\nout vec4 c;\nvoid main() { c = vec4(nope); }\n"
    )
    with pytest.raises(gk.ShaderError) as info:
        gpu.effect(tmp_path / "fx.glsl")
    errors = info.value.errors
    inc = [d for d in errors if d.path and d.path.endswith("inc.glsl")]
    assert inc and all(d.line == 7 for d in inc)
    assert inc[0].source_line.startswith("float broken()")
    # every failing stage is reported, not only the first
    frag = [d for d in errors if d.path and d.path.endswith("fx.glsl")]
    assert frag and frag[0].line == 7 and frag[0].stage == "fragment shader"
    assert "nope" in frag[0].message


def test_uniform_type_and_shape_checks(gpu, ico):
    with pytest.raises(gk.UniformError, match="'radius' is float.*'a'"):
        ico["radius"] = "a"
    with pytest.raises(gk.UniformError, match="expected 16"):
        ico["projMatrix"] = [1, 2, 3]
    with pytest.raises(gk.UniformError, match="did you mean 'innerTess'"):
        ico["innerTes"] = 1.0
    ico["projMatrix"] = np.eye(4)
    ico["innerTess"] = 3


def test_inactive_uniform_warns_once(gpu):
    src = "-- Vertex\nuniform float unused;\nvoid main() { gl_Position = vec4(0); }\n-- Fragment\nout vec4 c; void main() { c = vec4(1); }\n"
    with gpu.effect(source=src) as fx:
        with pytest.warns(gk.GlslkitWarning, match="declared in source but inactive"):
            fx["unused"] = 1.0
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("error")
            fx["unused"] = 2.0  # once only


def test_matrix_uniform_is_math_convention(gpu):
    src = (
        "-- Vertex\nuniform mat4 m;\nout vec4 v;\nvoid main() { v = m * vec4(1, 2, 3, 1); gl_Position = vec4(0, 0, 0, 1); }\n"
        "-- Fragment\nin vec4 v; out vec4 c; void main() { c = v; }\n"
    )
    with gpu.effect(source=src) as fx:
        m = np.arange(16, dtype=np.float64).reshape(4, 4) / 10
        fx["m"] = m
        with gpu.target((1, 1), color=["rgba32f"]) as t:
            t.clear()
            t.draw(
                fx, gk.meshes.make_mesh("pt", np.zeros((1, 3)), primitive="points"), mode="points"
            )
            got = t.read()[0, 0]
    np.testing.assert_allclose(got, m @ np.array([1, 2, 3, 1]), rtol=1e-6)


def test_unset_uniform_is_reported_by_name(gpu, ico):
    with (
        gpu.target((16, 16)) as t,
        pytest.raises(gk.UniformError, match="float innerTess.*float outerTess"),
    ):
        t.draw(ico, gk.meshes.icosahedron())


def test_optimised_out_inputs_are_fine_and_missing_inputs_are_named(gpu):
    src = "-- Vertex\nin vec3 in_Position; in vec4 in_Weights;\nvoid main() { gl_Position = vec4(in_Position, 1) + in_Weights; }\n-- Fragment\nout vec4 c; void main() { c = vec4(1); }\n"
    with gpu.effect(source=src) as fx, gpu.target((8, 8)) as t:
        with pytest.raises(gk.InputError, match="in_Weights.*it has: position.*--attr in_Weights="):
            t.draw(fx, gk.meshes.icosahedron())
    # the lecture's shader declares in_Normal and in_TexCoord and never reads them
    with gpu.effect(EXAMPLES / "icosphere.glsl") as fx:
        assert set(fx.attributes) == {"in_Position"}


@pytest.mark.parametrize(
    "name",
    [
        "in_Position",
        "inPosition",
        "aPos",
        "a_position",
        "position",
        "vertex",
        "Position",
        "in_position",
    ],
)
def test_attribute_names_match_by_convention(name):
    from glslkit.gpu._bind import attribute_key

    assert attribute_key(name) == "position"


@pytest.mark.parametrize(
    ("name", "key"),
    [
        ("in_texcoord_0", "texcoord"),
        ("Texcoord", "texcoord"),
        ("aTexCoords", "texcoord"),
        ("uv0", "texcoord"),
        ("aNormal", "normal"),
        ("in_normal", "normal"),
        ("Color", "color"),
        ("aColor", "color"),
        ("aOffset", None),
        ("aInstanceMatrix", None),
    ],
)
def test_attribute_names_of_real_code(name, key):
    from glslkit.gpu._bind import attribute_key

    assert attribute_key(name) == key


def test_a_name_that_means_nothing_is_fed_only_at_location_zero(gpu):
    src = "-- Vertex\nlayout(location = {loc}) in vec3 whatever;\nout vec3 n;\nvoid main() {{ n = whatever; gl_Position = vec4(0, 0, 0, 1); }}\n-- Fragment\nin vec3 n; out vec4 c; void main() {{ c = vec4(n, 1); }}\n"
    mesh = gk.meshes.make_mesh(
        "pt", np.array([[0.25, 0.5, 0.75]]), normals=np.array([[1.0, 0.0, 0.0]]), primitive="points"
    )
    with gpu.effect(source=src.format(loc=0)) as fx, gpu.target((1, 1), color=["rgba32f"]) as t:
        t.clear()
        stats = t.draw(fx, mesh, stats=True)
        np.testing.assert_allclose(t.read()[0, 0, :3], [0.25, 0.5, 0.75])  # the positions
        assert any("location 0" in n for n in stats.notes)
    # at location 1 a tutorial's aOffset is not a normal: an error that says what to do
    with gpu.effect(source=src.format(loc=1)) as fx, gpu.target((1, 1)) as t:
        with pytest.raises(gk.InputError, match="whatever.*location 1.*--attr whatever="):
            t.draw(fx, mesh)


def test_geometry_shader_input_must_match_the_draw(gpu):
    src = (
        "-- Vertex\nin vec3 in_Position; void main() { gl_Position = vec4(in_Position, 1); }\n"
        "-- Geometry\nlayout(triangles) in; layout(triangle_strip, max_vertices = 3) out;\n"
        "void main() { for (int i = 0; i < gl_in.length(); i++) { gl_Position = gl_in[i].gl_Position; EmitVertex(); } EndPrimitive(); }\n"
        "-- Fragment\nout vec4 c; void main() { c = vec4(1); }\n"
    )
    with gpu.effect(source=src) as fx, gpu.target((8, 8)) as t:
        with pytest.raises(
            gk.InputError, match=r"layout\(triangles\) in.*'points'.*gives it points"
        ):
            t.draw(fx, gk.meshes.icosahedron(), mode="points")
        stats = t.draw(fx, gk.meshes.icosahedron(), stats=True)
        assert stats.primitives == 20  # the trivial geometry shader: triangles in, triangles out


def test_patch_size_must_divide_the_vertex_count(gpu, ico):
    with gpu.target((8, 8)) as t, pytest.raises(gk.InputError, match="not a multiple of 7"):
        t.draw(
            ico,
            gk.meshes.icosahedron(),
            patch_vertices=7,
            uniforms={"innerTess": 1, "outerTess": 1},
        )


def test_patch_vertices_is_not_left_behind(gpu, ico):
    before = gpu.mgl.patch_vertices
    with gpu.target((8, 8)) as t:
        t.draw(ico, gk.meshes.icosahedron(), uniforms={"innerTess": 1, "outerTess": 1})
    assert gpu.mgl.patch_vertices == before


def test_caps(gpu):
    caps = gpu.caps
    assert caps.version >= (4, 0)
    assert caps.limit("GL_MAX_PATCH_VERTICES") >= 32
    assert caps.limit("GL_MAX_TESS_GEN_LEVEL") >= 64
    assert isinstance(caps.is_software, bool)


def test_release_is_safe_twice(gpu):
    fx = gpu.effect(EXAMPLES / "quad.glsl")
    fx.release()
    fx.release()
    t = gpu.target((4, 4))
    t.release()
    t.release()
    assert fx.released and t.released
    with pytest.raises(gk.ReleasedError, match="was released"):
        fx["TessLevelInner"] = 1.0
    with pytest.raises(gk.ReleasedError, match="was released"):
        t.read()


def test_a_geometry_shader_of_points_draws_the_mesh_vertices_as_points(gpu):
    """Sprites and billboards: layout(points) in, no mode given: the vertices, as points."""
    src = (
        "-- Vertex\nin vec3 in_Position; void main() { gl_Position = vec4(in_Position, 1); }\n"
        "-- Geometry\nlayout(points) in; layout(points, max_vertices = 1) out;\n"
        "void main() { gl_Position = gl_in[0].gl_Position; EmitVertex(); EndPrimitive(); }\n"
        "-- Fragment\nout vec4 c; void main() { c = vec4(1); }\n"
    )
    mesh = gk.meshes.icosahedron()
    with gpu.effect(source=src) as fx, gpu.target((8, 8)) as t:
        stats = t.draw(fx, mesh, stats=True)
        assert stats.mode == "points" and stats.primitives == len(
            mesh.positions
        )  # each vertex once
        assert any("takes points" in n for n in stats.notes)
        with pytest.raises(gk.InputError, match="gives it triangles; draw with --mode points"):
            t.draw(fx, mesh, mode="triangles")
