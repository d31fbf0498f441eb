"""What GL leaves to the driver, glslkit fixes: storage made without data starts clean, and the
texture-unit shadow never mistakes a reused GL name for the texture it used to name. llvmpipe
happens to zero new storage and never reuses names, so these pin the contract for a GPU
driver, where both differ."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import glslkit as gk
from glslkit.gpu._target import FORMATS


def _fill(fmt: str) -> np.ndarray:
    comps, _, ndtype = FORMATS[fmt]
    shape = (8, 8) if comps == 1 else (8, 8, comps)
    return np.full(shape, 3, np.dtype(ndtype))


@pytest.fixture(params=["now", "gl42"])
def driver(gpu, request):
    """The context as it is, and as a GL 4.0-4.2 driver (no glClearTexImage nor glClearBufferData): the fallbacks."""
    if request.param == "now":
        yield gpu
        return
    real = gpu.caps
    gpu._caps = dataclasses.replace(real, version=(4, 2))
    try:
        yield gpu
    finally:
        gpu._caps = real


@pytest.mark.parametrize(
    "fmt", ["rgba8", "rgb8", "r16f", "rgba32f", "r8ui", "r32ui", "rgba32i", "rgba16ui"]
)
def test_a_texture_made_without_data_reads_zeros(driver, fmt):
    old = driver.texture((8, 8), fmt, _fill(fmt))  # leave something behind for the next one
    old.release()
    with driver.texture((8, 8), fmt) as t:
        got = t.read()
    assert got.shape[:2] == (8, 8)
    assert not got.any(), fmt
    if FORMATS[fmt][1][0] in "iu":
        with pytest.raises(gk.InputError, match="no mipmaps"):
            driver.texture((8, 8), fmt, mipmaps=True)
        return
    with driver.texture((8, 8), fmt, mipmaps=True) as t:  # mipmaps built from the clean level
        assert not t.read().any()


def test_a_depth_texture_starts_at_the_far_plane(driver):
    with driver.depth_texture((8, 8)) as d:
        np.testing.assert_array_equal(d.read(), np.ones((8, 8, 1), np.float32))


def test_a_depth_texture_is_ready_to_draw_into_without_a_clear(gpu):
    src = """#version 330 core
-- Vertex
in vec3 position;
void main() { gl_Position = vec4(position.xy, 0.5, 1.0); }
-- Fragment
out vec4 color;
void main() { color = vec4(1.0); }
"""
    with (
        gpu.effect(source=src) as fx,
        gpu.texture((8, 8), "rgba8") as color,
        gpu.depth_texture((8, 8)) as depth,
        gpu.target_for(color, depth=depth) as t,
    ):
        t.draw(fx, gk.meshes.fullscreen())
        assert (t.read()[..., 0] == 255).all()  # depth 0.5 passes "less" against 1.0 everywhere
        np.testing.assert_allclose(depth.read(), 0.75, atol=1e-6)  # (0.5 + 1) / 2 in window space


def test_a_buffer_of_a_size_reads_zeros(driver):
    old = driver.buffer(np.full(256, 0xFFFFFFFF, np.uint32))
    old.release()
    with driver.buffer(size=1024) as b:
        assert not np.frombuffer(b.read(), np.uint8).any()


def test_the_unit_shadow_rebinds_a_texture_that_took_a_freed_name(gpu):
    """A texture freed behind the shadow, and a new one given its GL name (NVIDIA reuses the
    lowest free name): the new one must still be bound."""
    with gpu.texture((4, 4), "rgba8") as first:
        gpu.state.use_texture(3, first)

        class SameName:  # what a new texture with the freed name looks like to the shadow
            calls: list[int] = []

            class tex:
                glo = first.tex.glo

                @staticmethod
                def use(unit: int) -> None:
                    SameName.calls.append(unit)

        gpu.state.use_texture(3, SameName)
        assert SameName.calls == [3]
        gpu.state.use_texture(3, SameName)  # bound now: no second call
        assert SameName.calls == [3]
    gpu.state.forget()


def _gl_objects(gpu) -> tuple[int, int]:
    gl = gpu.gl
    top = gl.names_from()[0] + 64
    return (sum(bool(gl.glIsProgram(n)) for n in range(1, top)),
            sum(bool(gl.glIsShader(n)) for n in range(1, top)))  # fmt: skip


@pytest.mark.parametrize("broken", [
    "-- Vertex\nvoid main() { gl_Position = vec4(0.0); }\n-- Fragment\nout vec4 c;\nvoid main() { c = vec4(nope); }\n",
    "-- Vertex\nout vec3 v;\nvoid main() { gl_Position = vec4(0.0); }\n-- Fragment\nin vec4 v;\nout vec4 c;\nvoid main() { c = v; }\n",
    "layout(local_size_x = 1) in;\nvoid main() { nope(); }\n",
], ids=["compile", "link", "compute"])  # fmt: skip
def test_a_failed_build_leaves_no_program_or_shader_behind(gpu, broken):
    """moderngl keeps the program and shaders of a failed build; the live view rebuilds every
    broken save, so they would pile up."""
    before = _gl_objects(gpu)
    for _ in range(10):
        with pytest.raises(gk.ShaderError):
            gpu.effect(source="#version 430\n" + broken)
    assert _gl_objects(gpu) == before


def test_stage_interfaces_that_disagree_are_named_without_a_driver():
    """GL makes `out vec3 v;` then `in vec4 v;` a link error; Mesa refuses it, NVIDIA links it.
    glslkit's own check says so on every driver (here without GL)."""
    from glslkit.source import parse_effect
    from glslkit.source._decls import EffectDeclarations
    from glslkit.source._lint import interface_mismatches

    def found(text: str) -> list:
        source = parse_effect("#version 430 core\n" + text, "fx.glsl")
        return interface_mismatches(source, EffectDeclarations.of(source))

    bad = found("-- Vertex\nout vec3 vColor;\nvoid main() { vColor = vec3(1); gl_Position = vec4(0); }\n"
                "-- Fragment\nin vec4 vColor;\nout vec4 c;\nvoid main() { c = vColor; }\n")  # fmt: skip
    assert len(bad) == 1
    d = bad[0]
    assert (d.path, d.line, d.stage) == ("fx.glsl", 6, "fragment shader")
    assert "input vColor is vec4" in d.message and "output is vec3 (fx.glsl:3)" in d.message
    assert d.source_line == "in vec4 vColor;"
    # arrays of the per-vertex kind, patch outputs, locations and matching types are fine
    assert not found("""-- Vertex
out vec3 p; out float w[2];
void main() { p = vec3(0); w[0] = w[1] = 0.0; gl_Position = vec4(0); }
-- TessControl
layout(vertices = 3) out;
in vec3 p[]; in float w[][2];
out vec3 q[]; patch out float level;
void main() { q[gl_InvocationID] = p[gl_InvocationID]; level = w[0][1]; gl_TessLevelOuter[0] = 1.0; }
-- TessEval
layout(triangles) in;
in vec3 q[]; patch in float level;
out vec2 uv;
void main() { uv = q[0].xy * level; gl_Position = vec4(0); }
-- Geometry
layout(triangles) in; layout(points, max_vertices = 1) out;
in vec2 uv[3];
out vec2 uv2;
void main() { uv2 = uv[0]; EmitVertex(); }
-- Fragment
layout(location = 0) in vec4 uv2;
out vec4 c;
void main() { c = uv2; }
""")
    # one type written two ways, sizes on the type and the name, and declarations under
    # #if branches only the driver can decide: none of them is a mismatch
    assert not found("-- Vertex\nout mat4 m; out mat3x3 n; out float[2] w[3];\n"
                     "void main() { gl_Position = vec4(0); }\n-- Fragment\n"
                     "in mat4x4 m; in mat3 n; in float w[3][2];\nout vec4 c;\nvoid main() { c = m[0]; }\n")  # fmt: skip
    assert not found("-- Vertex\nout float w[2];\nvoid main() { gl_Position = vec4(0); }\n"
                     "-- Geometry\nlayout(points) in; layout(points, max_vertices = 1) out;\n"
                     "in float[2] w[1];\nvoid main() { EmitVertex(); }\n"
                     "-- Fragment\nout vec4 c;\nvoid main() { c = vec4(1); }\n")  # fmt: skip
    assert not found("-- Vertex\n#ifdef GL_ARB_gpu_shader5\nout vec4 v;\n#else\nout vec3 v;\n#endif\n"
                     "void main() { gl_Position = vec4(0); }\n-- Fragment\nin vec4 v;\nout vec4 c;\n"
                     "void main() { c = vec4(v.x); }\n")  # fmt: skip
    bad = found("-- Vertex\nout vec3 p;\nvoid main() { p = vec3(0); gl_Position = vec4(0); }\n"
                "-- Geometry\nlayout(points) in; layout(points, max_vertices = 1) out;\n"
                "in vec2 p[];\nvoid main() { EmitVertex(); }\n-- Fragment\nout vec4 c;\nvoid main() { c = vec4(1); }\n")  # fmt: skip
    assert [b.line for b in bad] == [7] and "input p is vec2" in bad[0].message


def test_a_struct_member_the_driver_dropped_is_a_warning_not_an_unknown_name(gpu):
    """NVIDIA drops struct members no stage reads (`lights[0].position` of a shader that sums
    colours); Mesa keeps them. Setting a declared member the driver dropped warns, as a
    dropped uniform does; a misspelt member or an index past the array is still an error."""
    src = """#version 410 core
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position, 1.0); }
-- Fragment
struct Light { vec3 position; vec3 color; };
uniform Light lights[3];
uniform Light spare;
uniform float weights[4];
out vec4 c;
void main() { c = vec4(lights[0].color * (weights[0] + weights[3]), 1.0); }
"""
    with gpu.effect(source=src) as fx:
        assert not any(n.startswith("spare") for n in fx.uniforms)  # unused: every driver drops it
        with pytest.warns(
            gk.GlslkitWarning, match="spare.position' is declared in source but inactive"
        ):
            fx["spare.position"] = (1, 2, 3)
        with pytest.warns(gk.GlslkitWarning, match="inactive"):
            fx["spare"] = {"position": (1, 2, 3), "color": (0, 0, 0)}
        with pytest.raises(gk.UniformError, match="no uniform 'spare.colour'"):
            fx["spare.colour"] = (1, 0, 0)
        with pytest.raises(gk.UniformError, match=r"no uniform 'lights\[3\].position'"):
            fx["lights[3].position"] = (1, 0, 0)
        # one element of an array the driver keeps is not "dropped": the array is set whole
        with pytest.raises(gk.UniformError, match=r"uniform 'weights' is an array \(float\[4\]\); "
                           r"set it whole \(weights=\.\.\.\), not 'weights\[2\]'"):  # fmt: skip
            fx["weights[2]"] = 1.0
        with pytest.raises(gk.UniformError, match=r"no uniform 'lights\[0\].color\[1\]'"):
            fx["lights[0].color[1]"] = 1.0
