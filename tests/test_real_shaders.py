"""Real shaders as people write them, run from the CLI with no edits: fragment-only and
Shadertoy files, tutorial camera names, sample-suite stage files and uniform blocks,
per-instance attributes, variant sections, and compute shaders with storage buffers.
Every shader here was written for these tests, each in the style it stands for."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from glslkit.cli import main


def _png(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGBA")).astype(np.float64)


def _write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)
    return p


# -- fragment-only and Shadertoy ------------------------------------------------------------


def test_a_plain_fragment_file_gets_a_full_screen_vertex_stage(gpu, tmp_path, capsys):
    frag = _write(tmp_path, "gradient.frag", """#version 330 core
in vec2 uv;
uniform vec2 resolution;
out vec4 fragColor;
void main() {
    fragColor = vec4(uv.x, gl_FragCoord.y / resolution.y, 0.25, 1.0);
}
""")  # fmt: skip
    out = tmp_path / "g.png"
    assert main(["render", str(frag), "--size", "64x32", "-o", str(out)]) == 0
    img = _png(out)
    assert img.shape == (32, 64, 4)
    x = (np.arange(64) + 0.5) / 64
    np.testing.assert_allclose(img[16, :, 0] / 255, x, atol=1.5 / 255)  # uv.x runs 0..1
    y = (np.arange(32)[::-1] + 0.5) / 32  # top row first
    np.testing.assert_allclose(img[:, 10, 1] / 255, y, atol=1.5 / 255)
    assert "supplies a full-screen triangle" in capsys.readouterr().err


SHADERTOY = """// a ring whose radius follows iTime, tinted by iChannel0, vignetted by iResolution
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 p = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    float ring = smoothstep(0.02, 0.0, abs(length(p) - 0.25 - 0.5 * fract(iTime)));
    vec3 tint = texture(iChannel0, fragCoord / iResolution.xy).rgb;
    fragColor = vec4(ring * tint, 1.0);
}
"""


def test_shadertoy_code_runs_with_its_inputs_and_a_channel(gpu, tmp_path, capsys):
    toy = _write(tmp_path, "ring.glsl", SHADERTOY)
    tint = np.zeros((4, 4, 3), np.uint8)
    tint[..., 1] = 200  # green
    Image.fromarray(tint).save(tmp_path / "green.png")
    out = tmp_path / "ring.png"
    assert main(["render", str(toy), "--channel", f"0={tmp_path / 'green.png'}", "--size", "80x60",
                 "-o", str(out)]) == 0  # fmt: skip
    img = _png(out)
    # at iTime = 0 the ring has radius 0.25 (in units of half the height)
    h, w = 60, 80
    yy, xx = np.mgrid[0:h, 0:w]
    px = (2 * (xx + 0.5) - w) / h
    py = (2 * ((h - 1 - yy) + 0.5) - h) / h
    d = np.abs(np.hypot(px, py) - 0.25)
    lit = img[..., 1] > 100
    assert lit.any() and np.all(d[lit] < 0.03)
    assert img[..., 0].max() == 0 and img[..., 2].max() == 0  # the tint is green only
    assert "Shadertoy" in capsys.readouterr().err
    # animated: iTime advances, so the ring grows
    gif = tmp_path / "ring.gif"
    assert main(["render", str(toy), "--channel", f"0={tmp_path / 'green.png'}", "--size", "40x30",
                 "--frames", "3", "--fps", "4", "-o", str(gif)]) == 0  # fmt: skip
    frames = Image.open(gif)
    first = np.asarray(frames.convert("RGB")).copy()
    frames.seek(2)
    assert not np.array_equal(first, np.asarray(frames.convert("RGB")))


def test_vec3_resolution_and_a_vec3_colour_are_not_refused_or_invisible(gpu, tmp_path):
    frag = _write(tmp_path, "rgb.glsl", """#version 400 core
uniform vec3 resolution;
out vec3 color;
void main() { color = vec3(gl_FragCoord.xy / resolution.xy, resolution.z); }
""")  # fmt: skip
    out = tmp_path / "rgb.png"
    assert main(["render", str(frag), "--size", "16x16", "-o", str(out)]) == 0
    img = _png(out)
    assert img[..., 3].min() == 255  # --alpha opaque (the default): visible as the screen shows it
    assert img[..., 2].min() == 255  # resolution.z is 1
    keep = tmp_path / "keep.png"
    assert main(["render", str(frag), "--size", "16x16", "--alpha", "keep", "-o", str(keep)]) == 0
    assert _png(keep)[..., 3].max() == 0  # the shader's own alpha (a vec3 output leaves 0)


# -- tutorial camera names, stage files, blocks ---------------------------------------------

TUTORIAL_VS = """#version 330 core
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;
out VS_OUT { vec3 normal; } vs_out;
uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;
void main() {
    vs_out.normal = mat3(transpose(inverse(view * model))) * aNormal;
    gl_Position = projection * view * model * vec4(aPos, 1.0);
}
"""
TUTORIAL_GS = """#version 330 core
layout (triangles) in;
layout (triangle_strip, max_vertices = 3) out;
in VS_OUT { vec3 normal; } gs_in[];
out vec3 fNormal;
void main() {
    for (int i = 0; i < 3; i++) {
        fNormal = gs_in[i].normal;
        gl_Position = gl_in[i].gl_Position;
        EmitVertex();
    }
    EndPrimitive();
}
"""
TUTORIAL_FS = """#version 330 core
in vec3 fNormal;
out vec4 FragColor;
void main() { FragColor = vec4(normalize(fNormal) * 0.5 + 0.5, 1.0); }
"""
MVP_EFFECT = """#version 330 core
uniform mat4 mvp;
-- Vertex
in vec3 in_Position;
void main() { gl_Position = mvp * vec4(in_Position, 1.0); }
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
"""


def _coverage(path: Path) -> np.ndarray:
    return _png(path)[..., :3].max(axis=-1) > 0


def test_tutorial_projection_view_model_with_a_geometry_shader(gpu, tmp_path, capsys):
    vs = _write(tmp_path, "normals.vs", TUTORIAL_VS)
    gs = _write(tmp_path, "normals.gs", TUTORIAL_GS)
    fs = _write(tmp_path, "normals.fs", TUTORIAL_FS)
    out, ref = tmp_path / "n.png", tmp_path / "ref.png"
    assert (
        main(
            [
                "render",
                str(vs),
                str(gs),
                str(fs),
                "--mesh",
                "cube",
                "--size",
                "64x64",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    mvp = _write(tmp_path, "mvp.glsl", MVP_EFFECT)
    assert main(["render", str(mvp), "--mesh", "cube", "--size", "64x64", "-o", str(ref)]) == 0
    # projection * view * model filled by name covers exactly what glslkit's own mvp covers
    np.testing.assert_array_equal(_coverage(out), _coverage(ref))
    assert _coverage(out).mean() > 0.1
    # check groups the three stage files into one effect by their common stem
    capsys.readouterr()
    assert main(["check", str(vs), str(gs), str(fs)]) == 0
    assert capsys.readouterr().out.count("ok ") == 1


SAMPLE_VERT = """#version 420 core
#define POSITION 0
#define TRANSFORM 1
layout(std140, column_major) uniform;
layout(binding = TRANSFORM) uniform transform { mat4 MVP; } Transform;
layout(location = POSITION) in vec3 Position;
void main() { gl_Position = Transform.MVP * vec4(Position, 1.0); }
"""
SAMPLE_FRAG = """#version 420 core
#define FRAG_COLOR 0
layout(std140) uniform material { vec4 Diffuse; } Material;
layout(location = FRAG_COLOR, index = 0) out vec4 Color;
void main() { Color = Material.Diffuse; }
"""


def test_a_sample_suite_uniform_block_is_filled_by_role_and_by_set(gpu, tmp_path):
    vert = _write(tmp_path, "sample.vert", SAMPLE_VERT)
    frag = _write(tmp_path, "sample.frag", SAMPLE_FRAG)
    out, ref = tmp_path / "s.png", tmp_path / "ref.png"
    args = ["render", str(vert), str(frag), "--mesh", "sphere", "--size", "48x48"]
    assert main([*args, "-o", str(out)]) == 1  # Material.Diffuse has no value: named
    assert main([*args, "--set", "material.Diffuse=0.25,0.5,1,1", "-o", str(out)]) == 0
    mvp = _write(tmp_path, "mvp.glsl", MVP_EFFECT)
    assert main(["render", str(mvp), "--mesh", "sphere", "--size", "48x48", "-o", str(ref)]) == 0
    np.testing.assert_array_equal(_coverage(out), _coverage(ref))
    inside = _png(out)[24, 24]
    np.testing.assert_allclose(inside[:3], [64, 128, 255], atol=1)


def test_an_array_of_blocks_is_named_by_element(gpu, tmp_path, capsys):
    src = _write(tmp_path, "pair.glsl", """#version 430 core
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position, 1.0); }
-- Fragment
layout(std140, binding = 2) uniform Tint { vec4 color; } tints[2];
out vec4 c;
void main() { c = tints[0].color + tints[1].color; }
""")  # fmt: skip
    out = tmp_path / "p.png"
    args = ["render", str(src), "--mesh", "fullscreen", "--size", "8x8", "-o", str(out)]
    assert main([*args, "--set", "tints.color=1,0,0,1"]) == 1
    assert "is an array; name an element" in capsys.readouterr().err
    assert (
        main([*args, "--set", "Tint[0].color=0.5,0,0,1", "--set", "Tint[1].color=0,0.25,0,0"]) == 0
    )
    np.testing.assert_allclose(_png(out)[4, 4], [128, 64, 0, 255], atol=1)


def test_per_instance_offsets_from_an_array(gpu, tmp_path):
    src = _write(tmp_path, "inst.glsl", """#version 330 core
-- Vertex
layout (location = 0) in vec2 aPos;
layout (location = 1) in vec3 aColor;
layout (location = 2) in vec2 aOffset;
out vec3 fColor;
void main() {
    fColor = aColor;
    gl_Position = vec4(aPos * 0.05 + aOffset, 0.0, 1.0);
}
-- Fragment
in vec3 fColor;
out vec4 FragColor;
void main() { FragColor = vec4(fColor, 1.0); }
""")  # fmt: skip
    offsets = np.array([[-0.5, -0.5], [0.5, -0.5], [0.0, 0.5]], np.float32)
    np.save(tmp_path / "offsets.npy", offsets)
    out = tmp_path / "i.png"
    base = ["render", str(src), "--mesh", "cube", "--size", "64x64", "-o", str(out)]
    # the tutorial's aOffset at location 2 is not a texcoord: refused until it is given data
    assert main(base + ["--instances", "3"]) == 1
    assert main(base + ["--instances", "3", "--attr", f"aOffset={tmp_path / 'offsets.npy'}:1"]) == 0
    lit = _coverage(out)
    for ox, oy in offsets:  # each instance's square sits at its offset
        col = int((ox + 1) / 2 * 64)
        row = int((1 - (oy + 1) / 2) * 64)
        assert lit[row - 1 : row + 2, col - 1 : col + 2].all(), (ox, oy)
    assert lit.sum() < 64 * 64 * 0.1
    assert main(base + ["--instances", "4", "--attr", f"aOffset={tmp_path / 'offsets.npy'}:1"]) == 1


def test_glsw_variant_sections_and_gl_sample_stage_names(gpu, tmp_path, capsys):
    src = _write(tmp_path, "tess.glsl", """-- Vertex
in vec3 in_Position;
out vec3 vPosition;
void main() { vPosition = in_Position; }
-- TessControl
layout(vertices = 3) out;
in vec3 vPosition[];
out vec3 tcPosition[];
void main() {
    tcPosition[gl_InvocationID] = vPosition[gl_InvocationID];
    gl_TessLevelInner[0] = 3.0;
    gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = 3.0;
}
-- TessEval
layout(triangles, equal_spacing, ccw) in;
in vec3 tcPosition[];
void main() { gl_Position = vec4(normalize(gl_TessCoord.x * tcPosition[0] + gl_TessCoord.y * tcPosition[1] + gl_TessCoord.z * tcPosition[2]) * 0.5, 1.0); }
-- FlatTessEval
layout(triangles, equal_spacing, ccw) in;
in vec3 tcPosition[];
void main() { gl_Position = vec4((gl_TessCoord.x * tcPosition[0] + gl_TessCoord.y * tcPosition[1] + gl_TessCoord.z * tcPosition[2]) * 0.5, 1.0); }
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
""")  # fmt: skip
    out_round, out_flat = tmp_path / "round.npz", tmp_path / "flat.npz"
    assert main(["capture", str(src), "--mesh", "icosahedron", "-o", str(out_round)]) == 0
    assert main(["capture", str(src), "--mesh", "icosahedron", "--section", "TessEval=FlatTessEval",
                 "-o", str(out_flat)]) == 0  # fmt: skip
    r = np.linalg.norm(np.load(out_round)["gl_Position"][:, :3], axis=1)
    f = np.linalg.norm(np.load(out_flat)["gl_Position"][:, :3], axis=1)
    np.testing.assert_allclose(r, 0.5, atol=1e-5)  # normalised onto the sphere
    assert f.min() < 0.45  # flat facets dip inside it
    assert (
        main(["capture", f"{src}#FlatTessEval", "--mesh", "icosahedron", "-o", str(out_flat)]) == 0
    )
    # .cont / .eval stage files of a GL 4 sample suite
    body = src.read_text().split("-- ")
    parts = {p.split("\n", 1)[0]: p.split("\n", 1)[1] for p in body if p}
    names = {
        "Vertex": "t.vert",
        "TessControl": "t.cont",
        "TessEval": "t.eval",
        "Fragment": "t.frag",
    }
    files = [_write(tmp_path, names[k], "#version 400 core\n" + parts[k]) for k in names]
    assert (
        main(["capture", *map(str, files), "--mesh", "icosahedron", "-o", str(tmp_path / "c.npz")])
        == 0
    )
    assert np.load(tmp_path / "c.npz")["faces"].shape[0] == 20 * 13


def test_moderngl_window_style_guards_with_an_unquoted_include(gpu, tmp_path):
    _write(tmp_path, "lib/colors.glsl", "vec3 palette(float t) { return vec3(t, 1.0 - t, 0.5); }\n")
    src = _write(tmp_path, "program.glsl", """#version 330
#if defined VERTEX_SHADER
in vec3 in_position;
in vec2 in_texcoord_0;
uniform mat4 m_proj;
uniform mat4 m_camera;
uniform mat4 m_model;
out vec2 uv;
void main() { uv = in_texcoord_0; gl_Position = m_proj * m_camera * m_model * vec4(in_position, 1.0); }
#elif defined FRAGMENT_SHADER
#include lib/colors.glsl
in vec2 uv;
out vec4 fragColor;
void main() { fragColor = vec4(palette(uv.x), 1.0); }
#endif
""")  # fmt: skip
    out = tmp_path / "m.png"
    assert main(["render", str(src), "--mesh", "sphere", "--size", "48x48", "-o", str(out)]) == 0
    ref = tmp_path / "ref.png"
    mvp = _write(tmp_path, "mvp.glsl", MVP_EFFECT)
    assert main(["render", str(mvp), "--mesh", "sphere", "--size", "48x48", "-o", str(ref)]) == 0
    np.testing.assert_array_equal(_coverage(out), _coverage(ref))


def test_capture_reads_output_blocks_and_ignores_fragment_only_uniforms(gpu, tmp_path):
    src = _write(tmp_path, "blk.glsl", """#version 410 core
-- Vertex
in vec3 in_Position;
out Varyings { vec3 world; float height; } Out;
void main() { Out.world = in_Position * 2.0; Out.height = in_Position.y; gl_Position = vec4(in_Position, 1.0); }
-- Fragment
in Varyings { vec3 world; float height; } In;
uniform vec3 fogColor;
out vec4 c;
void main() { c = vec4(fogColor * In.height, 1.0); }
""")  # fmt: skip
    out = tmp_path / "b.npz"
    assert main(["capture", str(src), "--mesh", "icosahedron", "-o", str(out)]) == 0
    data = np.load(out)
    np.testing.assert_allclose(data["Varyings.world"], data["gl_Position"][:, :3] * 2.0, rtol=1e-6)
    np.testing.assert_allclose(data["Varyings.height"][:, 0], data["gl_Position"][:, 1], rtol=1e-6)


# -- compute --------------------------------------------------------------------------------


def test_dispatch_a_compute_shader_over_a_storage_buffer(gpu, tmp_path, capsys):
    comp = _write(tmp_path, "saxpy.comp", """#version 430
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Input { float xs[]; };
layout(std430, binding = 1) writeonly buffer Output { float ys[]; };
uniform float a;
uniform float b;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < uint(xs.length())) ys[i] = a * xs[i] + b;
}
""")  # fmt: skip
    xs = np.linspace(-3, 3, 256).astype(np.float32)
    np.save(tmp_path / "xs.npy", xs)
    out = tmp_path / "ys.npy"
    assert main(["dispatch", str(comp), "--groups", "4", "--buffer", f"Input={tmp_path / 'xs.npy'}",
                 "--buffer", "Output=1024", "--set", "a=2.5", "--set", "b=-1", "--out", f"Output={out}"]) == 0  # fmt: skip
    np.testing.assert_allclose(np.load(out)[:256], 2.5 * xs - 1, rtol=1e-6)
    assert "dispatched 4x1x1 groups of 64x1x1" in capsys.readouterr().out
    # a draw effect is not dispatched; an unknown block is named
    assert (
        main(
            [
                "dispatch",
                str(tmp_path / "saxpy.comp"),
                "--buffer",
                "Nope=16",
                "--out",
                f"Output={out}",
            ]
        )
        == 1
    )


def test_dispatch_writes_an_image(gpu, tmp_path):
    comp = _write(tmp_path, "uv.comp", """#version 430
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba32f, binding = 0) uniform writeonly image2D dst;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    imageStore(dst, p, vec4(vec2(p) / 32.0, 0.0, 1.0));
}
""")  # fmt: skip
    out = tmp_path / "uv.npy"
    assert main(["dispatch", str(comp), "--image", "dst=32x16:rgba32f", "--out", f"dst={out}"]) == 0
    img = np.load(out)  # GL order, as every .npy: img[y, x] is what imageStore wrote at (x, y)
    assert img.shape == (16, 32, 4)
    np.testing.assert_allclose(img[0, 5, :2], [5 / 32, 0.0])
    np.testing.assert_allclose(img[15, 31, :2], [31 / 32, 15 / 32])
    y, x = np.mgrid[0:16, 0:32]
    np.testing.assert_allclose(img[..., :2], np.stack([x, y], -1) / 32.0)
    png = tmp_path / "uv.png"
    assert main(["dispatch", str(comp), "--image", "dst=32x16:rgba32f", "--out", f"dst={png}"]) == 0
    pic = _png(png)  # a picture is upright: its top row is y = 15
    np.testing.assert_allclose(pic[0, :, 1] / 255, 15 / 32, atol=1 / 255)
    np.testing.assert_allclose(pic[-1, :, 1] / 255, 0.0, atol=1 / 255)


def test_layout_lists_memory_qualified_and_default_qualified_blocks_of_a_comp_file(
    gpu, tmp_path, capsys
):
    comp = _write(tmp_path, "particles.comp", """#version 430
layout(local_size_x = 128) in;
layout(std430) buffer;
struct Particle { vec3 position; float mass; vec3 velocity; };
layout(binding = 0) readonly restrict buffer Particles { Particle particles[]; };
layout(binding = 1) writeonly buffer Forces { vec4 forces[]; };
void main() { forces[gl_GlobalInvocationID.x] = vec4(particles[gl_GlobalInvocationID.x].velocity, 0.0); }
""")  # fmt: skip
    assert main(["layout", str(comp), "--verify"]) == 0
    out = capsys.readouterr().out
    assert "buffer block Particles (std430, readonly, restrict)" in out
    assert "buffer block Forces (std430, writeonly)" in out
    assert "no differences" in out


def test_mesa_overload_candidates_are_one_error(gpu, tmp_path, capsys):
    bad = _write(tmp_path, "bad.glsl", """#version 400 core
-- Vertex
void main() { gl_Position = vec4(0.0); }
-- Fragment
uniform sampler2D t;
out vec4 o;
void main() { o = texture(t, 1.0); }
""")  # fmt: skip
    assert main(["check", str(bad)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:7:" in err and "1 error in the fragment shader" in err
    assert "=====" not in err and "GLSL Compiler failed" not in err
    if gpu.caps.is_software:  # Mesa lists the candidates; they are folded under the error
        assert "candidates are" in err and "... and" in err


def test_up_axis_for_z_up_models(gpu, tmp_path):
    """The plane lies in xz: seen with y up from 20 degrees it is a thin band; with z up the
    same plane stands up in front of the camera."""
    src = _write(tmp_path, "mvp.glsl", MVP_EFFECT)
    up, default = tmp_path / "up.png", tmp_path / "y.png"
    args = ["render", str(src), "--mesh", "plane", "--size", "48x48"]
    assert main([*args, "-o", str(default)]) == 0
    assert main([*args, "--up", "z", "-o", str(up)]) == 0
    assert _coverage(up).mean() > 2 * _coverage(default).mean()
