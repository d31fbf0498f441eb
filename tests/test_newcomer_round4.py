"""Found by a newcomer pass over tutorial-style shaders (this round): each case as it broke."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from glslkit.cli import main

SAXPY = """#version 430
layout(local_size_x = 8) in;
layout(std430, binding = 0) readonly buffer InX { float x[]; };
layout(std430, binding = 1) buffer InOutY { float y[]; };
uniform float a;
uniform uint n;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < n) y[i] = a * x[i] + y[i];
}
"""


def _write(path: Path, text: str) -> str:
    path.write_text(text)
    return str(path)


def test_dispatch_refuses_a_plain_uniform_left_unset(gpu, tmp_path, capsys):
    """`dispatch saxpy.comp` without --set ran with a = 0 and n = 0 and left y as it was, exit
    0; render refuses the same. A compute shader fills no uniform by convention."""
    comp = _write(tmp_path / "saxpy.comp", SAXPY)
    x, y = np.arange(16, dtype=np.float32), np.ones(16, np.float32)
    np.save(tmp_path / "x.npy", x)
    np.save(tmp_path / "y.npy", y)
    base = ["dispatch", comp, "--buffer", f"InX={tmp_path / 'x.npy'}", "--buffer",
            f"InOutY={tmp_path / 'y.npy'}", "--out", f"InOutY={tmp_path / 'o.npy'}"]  # fmt: skip
    assert main(base) == 1
    err = capsys.readouterr().err
    assert f"{comp}:5: error: uniforms not set: float a, uint n." in err, err
    assert not (tmp_path / "o.npy").exists()
    assert main([*base, "--set", "a=2", "--set", "n=12"]) == 0
    want = y.copy()
    want[:12] += 2 * x[:12]
    np.testing.assert_allclose(np.load(tmp_path / "o.npy"), want)
    capsys.readouterr()


COUNT = """#version 430
layout(local_size_x = 32) in;
layout(std430, binding = 0) buffer Data { float v[]; };
layout(binding = 0) uniform atomic_uint total;
void main() {
    if (gl_GlobalInvocationID.x == 0u) printf("first of %u\\n", uint(v.length()));
    atomicCounterIncrement(total);
}
"""


def test_debug_runs_as_many_groups_as_a_plain_dispatch(gpu, tmp_path, capsys):
    """Without --groups, one invocation an element of the user's runtime array: --debug had
    sized the grid by glslkit's own printf buffer (63 groups, total 2016 instead of 128). And
    without --debug the printf under an `if` with no braces took its `;` along when it was
    removed, so the next statement became the if's body (total 1)."""
    comp = _write(tmp_path / "count.comp", COUNT)
    for extra in ([], ["--debug", "--invocation", "0,0,0"]):
        out = tmp_path / "t.npy"
        assert (
            main(["dispatch", comp, "--buffer", "Data=512", "--out", f"total={out}", *extra]) == 0
        )
        assert int(np.load(out).ravel()[0]) == 512 // 4  # one an element: 4 groups of 32
        assert "4 groups of 32, an invocation an element of Data.v" in capsys.readouterr().err


def test_removing_a_printf_keeps_an_unbraced_if_around_nothing(gpu, tmp_path):
    """The render side of the same removal: the colour after `if (...) printf(...);` is set
    for every pixel, not only where the if held."""
    frag = _write(tmp_path / "p.frag", "#version 430\nout vec4 colour;\nvoid main() {\n"
                  "    colour = vec4(0.0, 1.0, 0.0, 1.0);\n"
                  "    if (gl_FragCoord.x < 2.0) printf(\"left %f\\n\", gl_FragCoord.y);\n"
                  "    colour.r = gl_FragCoord.x / 8.0;\n}\n")  # fmt: skip
    out = tmp_path / "p.npy"
    assert main(["render", frag, "--size", "8x2", "-o", str(out)]) == 0
    red = np.load(out)[..., 0].astype(np.float64)
    np.testing.assert_allclose(
        red, np.broadcast_to((np.arange(8) + 0.5) / 8 * 255, (2, 8)), atol=0.6
    )


QUAD_FROM_IDS = """#version 330 core
// two triangles from gl_VertexID alone, as attribute-less tutorials draw a quad
const vec2 corner[6] = vec2[](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
void main() { gl_Position = vec4(corner[gl_VertexID] * 0.5, 0.0, 1.0); }
"""


def test_a_vertex_shader_with_no_inputs_draws_as_many_vertices_as_asked(gpu, tmp_path, capsys):
    """It drew the full-screen triangle's 3 vertices, half a quad, exit 0, with no way to ask
    for more: --mesh vertices:N (a pipeline pass's mesh too), and the note says so."""
    vert = _write(tmp_path / "q.vert", QUAD_FROM_IDS)
    frag = _write(
        tmp_path / "q.frag", "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    )
    want = np.zeros((8, 8), bool)
    want[2:6, 2:6] = True  # clip -0.5..0.5 covers pixel centres 2.5..5.5
    out = tmp_path / "q.npy"
    assert main(["render", vert, frag, "--size", "8", "-o", str(out)]) == 0
    assert "draws N vertices with --mesh vertices:N" in capsys.readouterr().err
    assert main(["render", vert, frag, "--size", "8", "--mesh", "vertices:6", "-o", str(out)]) == 0
    np.testing.assert_array_equal(np.load(out)[..., 0] > 0, want)
    (tmp_path / "q.toml").write_text('size = [8, 8]\n[[pass]]\nname = "quad"\neffect = ["q.vert", "q.frag"]\n'
                                     'mesh = "vertices:6"\noutputs = { c = "rgba8" }\n')  # fmt: skip
    assert main(["render", str(tmp_path / "q.toml"), "-o", str(out)]) == 0
    np.testing.assert_array_equal(np.load(out)[..., 0] > 0, want)
    capsys.readouterr()
    assert main(["render", vert, frag, "--mesh", "vertices:0", "-o", str(out)]) == 1
    assert "vertices:0: give a count of 1 to 16777216" in capsys.readouterr().err


def test_render_of_a_compute_shader_says_dispatch_first(gpu, tmp_path, capsys):
    """It asked for --image first, and said 'dispatch it' only once that was given."""
    comp = _write(tmp_path / "img.comp", "#version 430\nlayout(local_size_x = 8, local_size_y = 8) in;\n"
                  "layout(rgba8, binding = 0) uniform writeonly image2D outImg;\n"
                  "void main() { imageStore(outImg, ivec2(gl_GlobalInvocationID.xy), vec4(1.0)); }\n")  # fmt: skip
    assert main(["render", comp, "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "img.comp is a compute shader; dispatch it" in err and "--image" not in err


GLSLVIEWER = """#ifdef GL_ES
precision mediump float;
#endif
uniform sampler2D u_buffer0;
uniform sampler2D u_tex0;
uniform vec2 u_tex0Resolution;
uniform vec2 u_resolution;
#ifdef BUFFER_0
void main() { gl_FragColor = vec4(u_tex0Resolution / 100.0, 0.0, 1.0); }  // the size, no sampling
#else
void main() {
    vec2 st = gl_FragCoord.xy / u_resolution;
    gl_FragColor = texture2D(u_buffer0, st) + 0.0 * texture2D(u_tex0, st);
}
#endif
"""


def test_a_glslviewer_pass_gets_a_textures_size_without_sampling_it(gpu, tmp_path, capsys):
    """glslViewer gives u_tex0Resolution to every pass; glslkit filled it only where the pass
    sampled u_tex0 ('uniform not set: vec2 u_tex0Resolution', exit 1)."""
    from PIL import Image

    Image.new("RGB", (40, 20), (9, 9, 9)).save(tmp_path / "marker.png")
    frag = _write(tmp_path / "gv.frag", GLSLVIEWER)
    out = tmp_path / "gv.npy"
    assert main(["render", frag, "--texture", f"u_tex0={tmp_path / 'marker.png'}", "--size", "4",
                 "-o", str(out)]) == 0  # fmt: skip
    got = np.load(out)[0, 0, :2].astype(np.float64)
    np.testing.assert_allclose(got, np.array([40, 20]) / 100 * 255, atol=0.6)
    capsys.readouterr()


def test_compile_spirv_of_old_glsl_es_names_the_users_version_line(tmp_path, capsys):
    """`compile --spirv` of GLSL ES 3.00 printed `<glslkit>: error: ... require version 310`
    once a stage; it names the user's #version line now, and says what compiles."""
    import shutil

    import pytest

    if not shutil.which("glslangValidator"):
        pytest.skip("needs glslang-tools (make test installs them as root)")
    frag = _write(tmp_path / "es.frag", "#version 300 es\nprecision mediump float;\nout vec4 c;\n"
                  "void main() { c = vec4(1.0); }\n")  # fmt: skip
    assert main(["compile", frag, "--spirv", str(tmp_path / "spv")]) == 1
    err = capsys.readouterr().err
    assert (
        f"{frag}:1: error: GLSL ES 3.00: glslang makes SPIR-V of GLSL ES 3.10 and later" in err
    ), err
    assert "<glslkit>" not in err and not (tmp_path / "spv").exists()


def test_too_many_bytes_for_a_block_of_fixed_members_say_its_size(gpu, tmp_path, capsys):
    """`--buffer Hist=33` for `uint bins[8]` said '33 bytes is not a whole number of uint[8]
    elements', of a block that has no elements to count; it says the block's size now."""
    comp = _write(tmp_path / "hist.comp", "#version 430\nlayout(local_size_x = 16) in;\n"
                  "layout(std430, binding = 0) buffer Hist { uint bins[8]; };\n"
                  "void main() { atomicAdd(bins[gl_LocalInvocationID.x % 8u], 1u); }\n")  # fmt: skip
    out = tmp_path / "h.npy"
    assert (
        main(["dispatch", comp, "--groups", "1", "--buffer", "Hist=33", "--out", f"Hist={out}"])
        == 2
    )
    assert "block 'Hist' has no runtime-sized array and holds 32 bytes; give --buffer Hist=32" in (
        capsys.readouterr().err)  # fmt: skip
    assert (
        main(["dispatch", comp, "--groups", "1", "--buffer", "Hist=16", "--out", f"Hist={out}"])
        == 0
    )
    np.testing.assert_array_equal(np.load(out), np.full(8, 2))  # 16 invocations over 8 bins
    capsys.readouterr()


def test_flag_messages_speak_of_flags(gpu, tmp_path, capsys):
    """A --bind typo was told in Python's words (bindings['gWVPx'] = 'mvp'); --time inf was
    'the clock starts at 0 seconds or later'; one number for a vec3 said 'value(s)'."""
    vs = _write(tmp_path / "shader.vs", "#version 330 core\nin vec3 Position;\nuniform mat4 gWVP;\n"
                "void main() { gl_Position = gWVP * vec4(Position, 1.0); }\n")  # fmt: skip
    fs = _write(tmp_path / "shader.fs", "#version 330 core\nuniform vec3 lightPos;\nout vec4 c;\n"
                "void main() { c = vec4(lightPos, 1.0); }\n")  # fmt: skip
    out = str(tmp_path / "o.png")
    assert main(["render", vs, fs, "--bind", "gWVPx=mvp", "-o", out]) == 1
    assert (
        f"{vs}:3: error: --bind gWVPx=mvp: no uniform 'gWVPx'; did you mean 'gWVP'?"
        in capsys.readouterr().err
    )
    assert main(["render", vs, fs, "--bind", "gWVP=mvp", "--set", "lightPos=true", "-o", out]) == 1
    err = capsys.readouterr().err
    assert "uniform 'lightPos' is vec3 (3 components); got 1 value (1), expected 3" in err, err
    assert "comma-separated" in err and "(s)" not in err
    try:
        main(["render", vs, fs, "--time", "inf", "-o", out])
    except SystemExit as exc:
        assert exc.code == 2
    assert "'inf': give a finite number of seconds" in capsys.readouterr().err


def test_hostile_pass_edges_of_this_round(gpu, tmp_path, capsys):
    """From a hostile pass over this round's features, each as it broke: BYTES that look like
    numbers (-4, 1e3, 0x10) said 'no such file'; 0 bytes for a runtime array ran nothing, exit
    0; an element the driver dropped from a sampler array was 'past the end' of a shorter
    array; a flat depth's PNG was all black; a pipeline's mesh = "vertices:0" had no line."""
    from PIL import Image

    comp = _write(tmp_path / "s.comp", SAXPY)
    for bad in ("-4", "1e3", "0x10"):
        try:
            main(["dispatch", comp, "--buffer", f"InX={bad}", "--out", f"InX={tmp_path / 'o.npy'}"])
        except SystemExit as exc:
            assert exc.code == 2
        assert "BYTES is a whole number of bytes" in capsys.readouterr().err
    assert main(["dispatch", comp, "--buffer", "InX=0", "--buffer", "InOutY=64", "--set", "a=1",
                 "--set", "n=4", "--out", f"InOutY={tmp_path / 'o.npy'}"]) == 2  # fmt: skip
    assert "0 bytes hold none of its elements (4 bytes each)" in capsys.readouterr().err
    trimmed = _write(tmp_path / "t.frag", "#version 330 core\nuniform sampler2D texs[4];\nout vec4 c;\n"
                     "void main() { c = texture(texs[0], vec2(0.5)) + texture(texs[1], vec2(0.5)); }\n")  # fmt: skip
    np.save(tmp_path / "w.npy", np.ones((2, 2, 4), np.float32))
    w = tmp_path / "w.npy"
    assert main(["render", trimmed, "--texture", f"texs[0]={w}", "--texture", f"texs[1]={w}", "--texture",
                 f"texs[3]={w}", "--size", "4", "-o", str(tmp_path / "t.png")]) == 0  # fmt: skip
    assert "'texs[3]' is declared in source but inactive" in capsys.readouterr().err
    flat = _write(tmp_path / "flat.vert", "#version 330 core\nconst vec2 p[3] = vec2[](vec2(-1, -1), "
                  "vec2(3, -1), vec2(-1, 3));\nvoid main() { gl_Position = vec4(p[gl_VertexID], -0.5, 1.0); }\n")  # fmt: skip
    frag = _write(
        tmp_path / "flat.frag", "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    )
    depth = tmp_path / "d.png"
    assert main(["render", flat, frag, "--mesh", "vertices:3", "--size", "4", "-o", str(tmp_path / "c.png"),
                 "--out", f"depth={depth}"]) == 0  # fmt: skip
    assert "depth as 16-bit grey" in capsys.readouterr().err
    grey = np.asarray(Image.open(depth)).astype(np.float64) / 65535
    np.testing.assert_allclose(grey, 0.25, atol=1e-3)  # z -0.5 is depth 0.25 (GL's -1..1 -> 0..1)
    (tmp_path / "v0.toml").write_text('size = [4, 4]\n[[pass]]\nname = "p"\neffect = ["flat.vert", "flat.frag"]\n'
                                      'mesh = "vertices:0"\noutputs = { c = "rgba8" }\n')  # fmt: skip
    assert main(["render", str(tmp_path / "v0.toml"), "-o", str(tmp_path / "v.png")]) == 1
    assert (
        f"{tmp_path / 'v0.toml'}:5: error: pass 'p': mesh = 'vertices:0'" in capsys.readouterr().err
    )


def test_show_of_an_integer_pipeline_output_keeps_its_values(gpu, tmp_path, capsys):
    """--show gen.iv of an rg32i output said 'floats clamped to 0..1': 1, 2, 3 came out 255."""
    from PIL import Image

    (tmp_path / "ints.frag").write_text("#version 330 core\nout ivec2 iv;\n"
                                        "void main() { iv = ivec2(int(gl_FragCoord.x) * 50, 300); }\n")  # fmt: skip
    (tmp_path / "p.toml").write_text('size = [4, 4]\noutput = "gen.iv"\n[[pass]]\nname = "gen"\n'
                                     'effect = "ints.frag"\noutputs = { iv = "rg32i" }\n')  # fmt: skip
    shown = tmp_path / "iv.png"
    assert main(["render", str(tmp_path / "p.toml"), "-o", str(tmp_path / "o.npy"), "--show",
                 f"gen.iv={shown}"]) == 0  # fmt: skip
    assert "integers, 0..255 as they are" in capsys.readouterr().out
    rgb = np.asarray(Image.open(shown).convert("RGB"))
    np.testing.assert_array_equal(rgb[0, :, 0], [0, 50, 100, 150])
    np.testing.assert_array_equal(rgb[0, :, 1], [255] * 4)  # 300, clamped


def test_each_image_of_an_array_of_images_is_given_and_saved_by_its_element(gpu, tmp_path, capsys):
    """The unbound message said `--image imgs[1]=WxH:FORMAT`, which the flag refused; and
    `--out imgs[1]=` was 'no fragment output of that name'."""
    comp = _write(tmp_path / "imgs.comp", "#version 430\nlayout(local_size_x = 4, local_size_y = 4) in;\n"
                  "layout(rgba8, binding = 0) uniform writeonly image2D imgs[2];\n"
                  "void main() { ivec2 p = ivec2(gl_GlobalInvocationID.xy);\n"
                  "  imageStore(imgs[0], p, vec4(1, 0, 0, 1)); imageStore(imgs[1], p, vec4(0, 0, 1, 1)); }\n")  # fmt: skip
    a, b = tmp_path / "a.npy", tmp_path / "b.npy"
    assert main(["dispatch", comp, "--image", "imgs[0]=4x4:rgba8", "--image", "imgs[1]=4x4:rgba8",
                 "--out", f"imgs[0]={a}", "--out", f"imgs[1]={b}"]) == 0  # fmt: skip
    np.testing.assert_array_equal(np.load(a), np.broadcast_to([255, 0, 0, 255], (4, 4, 4)))
    np.testing.assert_array_equal(np.load(b), np.broadcast_to([0, 0, 255, 255], (4, 4, 4)))
    assert main(["dispatch", comp, "--image", "imgs[0]=4x4:rgba8", "--out", f"imgs[1]={b}"]) == 1
    assert (
        "image2D imgs[1] has nothing bound; give --image imgs[1]=WxH:FORMAT"
        in capsys.readouterr().err
    )


def test_review_of_this_round(gpu, tmp_path, capsys):
    """From a review of the round: an integer attachment was cleared with a float's bits
    (1065353216 where nothing was drawn); a Vulkan compute pass in a pipeline wrote its image
    upside down; --mesh vertices:N framed a point, so a shader that uses mvp drew nothing."""
    frag = _write(tmp_path / "d.frag", "#version 330 core\nout uvec4 v;\n"
                  "void main() { if (gl_FragCoord.x < 2.0) discard; v = uvec4(7u); }\n")  # fmt: skip
    out = tmp_path / "d.npy"
    assert main(["render", frag, "--size", "4", "-o", str(out)]) == 0
    got = np.load(out)
    np.testing.assert_array_equal(
        got[:, :2], np.broadcast_to([0, 0, 0, 1], (4, 2, 4))
    )  # the background
    np.testing.assert_array_equal(got[:, 2:], 7)
    import shutil

    if shutil.which("glslangValidator") and shutil.which("spirv-cross"):
        (tmp_path / "rows.comp").write_text(
            "#version 450\nlayout(local_size_x = 8, local_size_y = 8) in;\n"
            "layout(set = 0, binding = 0, rgba8) uniform writeonly image2D target;\n"
            "void main() { ivec2 p = ivec2(gl_GlobalInvocationID.xy);\n"
            "  imageStore(target, p, vec4(p.y < 2 ? 1.0 : 0.0, 0.0, 0.0, 1.0)); }\n")  # fmt: skip
        (tmp_path / "rows.toml").write_text('size = [8, 8]\noutput = "rows.target"\n[[pass]]\nname = "rows"\n'
                                            'effect = "rows.comp"\noutputs = { target = "rgba8" }\n')  # fmt: skip
        from PIL import Image

        png = tmp_path / "rows.png"
        assert main(["render", str(tmp_path / "rows.toml"), "-o", str(png)]) == 0
        np.testing.assert_array_equal(
            np.asarray(Image.open(png))[:, 0, 0] > 127, [True] * 2 + [False] * 6
        )
    vert = _write(tmp_path / "mvp.vert", "#version 330 core\nuniform mat4 mvp;\n"
                  "const vec2 p[3] = vec2[](vec2(-0.5, -0.5), vec2(0.5, -0.5), vec2(0.0, 0.5));\n"
                  "void main() { gl_Position = mvp * vec4(p[gl_VertexID], 0.0, 1.0); }\n")  # fmt: skip
    white = _write(
        tmp_path / "w.frag", "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    )
    assert (
        main(["render", vert, white, "--mesh", "vertices:3", "--size", "32", "-o", str(out)]) == 0
    )
    assert (np.load(out)[..., 0] > 0).mean() > 0.02  # the camera frames a unit sphere, not a point
    capsys.readouterr()


def test_layout_of_an_empty_file_says_so_as_check_does(tmp_path, capsys):
    """layout exited 0 ('no uniform or buffer blocks') where check and render say exit 1."""
    empty = _write(tmp_path / "empty.frag", "\n  \n")
    assert main(["layout", empty]) == 1
    assert f"{empty}: error: empty, no shader code" in capsys.readouterr().err
    assert main(["check", empty]) == 1


def test_a_flag_value_that_starts_with_a_dash_is_read_as_its_value(gpu, tmp_path, capsys):
    """`--orbit -30,20` said 'expected one argument' (argparse took -30,20 for a flag), and so
    did `--size -5x10` instead of saying what a size is."""
    fx = _write(
        tmp_path / "t.frag", "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    )
    assert (
        main(["render", fx, "--orbit", "-30,20", "--size", "4", "-o", str(tmp_path / "o.png")]) == 0
    )
    assert main(["render", fx, "--size", "-5x10", "-o", str(tmp_path / "o.png")]) == 2
    assert "'-5x10' is not a size" in capsys.readouterr().err


def test_web_shaders_held_to_webgls_rules(gpu, tmp_path, capsys):
    """From a newcomer pass over web shaders: texture2D in #version 300 es and two outputs with
    no locations rendered, exit 0 (the desktop driver takes them; WebGL 2 does not); a WebGL 1
    gl_FragData[1] was dropped without a word, and --out spoke of gl_FragColor."""
    t2d = _write(tmp_path / "t2d.frag", "#version 300 es\nprecision mediump float;\nuniform sampler2D u_tex0;\n"
                 "out vec4 o;\nvoid main() { o = texture2D(u_tex0, vec2(0.5)); }\n")  # fmt: skip
    assert main(["check", t2d]) == 1
    assert (
        f"{t2d}:5: error: texture2D is GLSL ES 1.00's; #version 300 es has texture()"
        in capsys.readouterr().err
    )
    aliased = _write(tmp_path / "a.frag", "#version 300 es\n#define texture2D texture\nprecision mediump float;\n"
                     "uniform sampler2D u_tex0;\nout vec4 o;\nvoid main() { o = texture2D(u_tex0, vec2(0.5)); }\n")  # fmt: skip
    assert main(["check", aliased]) == 0  # as three.js defines it for WebGL 2
    two = _write(tmp_path / "two.frag", "#version 300 es\nprecision mediump float;\nout vec4 albedo;\n"
                 "out vec4 normal;\nvoid main() { albedo = vec4(1.0); normal = vec4(0.0); }\n")  # fmt: skip
    assert main(["check", two]) == 1
    assert f"{two}:3: error: GLSL ES 3.00: a fragment shader of 2 outputs gives each a layout(location" in (
        capsys.readouterr().err)  # fmt: skip
    fd = _write(tmp_path / "fd.frag", "#extension GL_EXT_draw_buffers : require\nprecision mediump float;\n"
                "void main() { gl_FragData[0] = vec4(1.0); gl_FragData[1] = vec4(0.0, 0.0, 1.0, 1.0); }\n")  # fmt: skip
    assert main(["render", fd, "--size", "4", "-o", str(tmp_path / "fd.png")]) == 0
    assert "-o saves gl_FragData[0]; gl_FragData[1] not saved" in capsys.readouterr().err
    assert (
        main(
            [
                "render",
                fd,
                "--size",
                "4",
                "-o",
                str(tmp_path / "fd.png"),
                "--out",
                f"x={tmp_path / 'x.png'}",
            ]
        )
        == 1
    )
    assert "the shader writes gl_FragData[], no named output" in capsys.readouterr().err


def test_alpha_keep_leaves_what_nothing_drew_transparent(gpu, tmp_path, capsys):
    """--alpha keep with a discard gave opaque black where the fragment was discarded (the
    background's alpha 1) unless --background 0,0,0,0 was given; a WebGL canvas clears to 0."""
    from PIL import Image

    frag = _write(tmp_path / "d.frag", "#version 330 core\nout vec4 c;\n"
                  "void main() { if (gl_FragCoord.x < 2.0) discard; c = vec4(1.0, 0.0, 0.0, 0.5); }\n")  # fmt: skip
    out = tmp_path / "d.png"
    for extra, alpha in (([], 0), (["--background", "0,0,0,1"], 255)):
        assert main(["render", frag, "--size", "4", "--alpha", "keep", *extra, "-o", str(out)]) == 0
        px = np.asarray(Image.open(out))
        assert px[0, 0, 3] == alpha and px[0, 3, 3] == 128, (extra, px[0])
    assert main(["render", frag, "--size", "4", "-o", str(out)]) == 0
    assert (
        np.asarray(Image.open(out).convert("RGBA"))[0, 0, 3] == 255
    )  # opaque, as a screen shows it
    capsys.readouterr()
