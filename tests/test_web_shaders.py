"""Shaders written for the web and for GLSL ES run as they are: WebGL 1 (no #version,
precision statements, gl_FragColor, texture2D, varying), GLSL ES 3.00/3.10 (#version 300 es,
310 es), compiled by the desktop driver through GL_ARB_ES2/ES3/ES3_1_compatibility; errors
mapped to the user's file; each checked against numpy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glslkit.cli import main


def _write(tmp: Path, name: str, text: str) -> str:
    p = tmp / name
    p.write_text(text)
    return str(p)


def _render(
    fx: str, tmp: Path, *flags: str, size: str = "16x8", extra: list[str] = ()
) -> np.ndarray:
    out = tmp / "out.npy"
    assert main(["render", fx, *extra, "--size", size, "-o", str(out), *flags]) == 0
    arr = np.load(out)  # GL order: [y, x]; the rgba8 attachment's bytes
    return arr / 255.0 if arr.dtype == np.uint8 else arr


def _centres(n: int) -> np.ndarray:
    return (np.arange(n) + 0.5) / n


BOOK = """// in the style of The Book of Shaders: no #version, a precision statement, u_ uniforms
#ifdef GL_ES
precision mediump float;
#endif
uniform vec2 u_resolution;
uniform float u_time;
void main() {
    vec2 st = gl_FragCoord.xy / u_resolution.xy;
    gl_FragColor = vec4(st.x, st.y, u_time, 1.0);
}
"""


def test_a_book_of_shaders_fragment_runs_as_glsl_es_1(gpu, tmp_path, capsys):
    fx = _write(tmp_path, "book.frag", BOOK)
    png = tmp_path / "book.png"
    assert main(["render", fx, "--size", "16x8", "-o", str(png)]) == 0
    err = capsys.readouterr().err
    assert "GLSL ES 1.00 (#version 100)" in err and "WebGL 1" in err
    img = np.asarray(Image.open(png)).astype(np.float64) / 255  # a picture: top row first
    np.testing.assert_allclose(img[0, :, 0], _centres(16), atol=1 / 255)
    np.testing.assert_allclose(img[::-1, 0, 1], _centres(8), atol=1 / 255)
    assert (img[..., 2] == 0).all()  # u_time = 0 in a still


def test_webgl1_varyings_and_texture2d(gpu, tmp_path):
    """A varying the supplied vertex stage feeds (0..1 across the target) and texture2D of
    an image given for u_tex0."""
    fx = _write(tmp_path, "tex.frag", """precision highp float;
varying vec2 v_texcoord;
uniform sampler2D u_tex0;
void main() { gl_FragColor = vec4(v_texcoord, texture2D(u_tex0, v_texcoord).r, 1.0); }
""")  # fmt: skip
    pic = np.zeros((8, 16, 3), np.uint8)
    pic[:4] = 255  # the picture's top half white
    Image.fromarray(pic).save(tmp_path / "half.png")
    got = _render(fx, tmp_path, "--texture", f"u_tex0={tmp_path / 'half.png'}")
    np.testing.assert_allclose(got[0, :, 0], _centres(16), atol=0.6 / 255)
    np.testing.assert_allclose(got[:, 0, 1], _centres(8), atol=0.6 / 255)
    np.testing.assert_array_equal(got[:, 3, 2], [0, 0, 0, 0, 1, 1, 1, 1])  # top (y = 4..7) white


def test_glsl_es_300_fragment_and_a_vertex_fragment_pair(gpu, tmp_path, capsys):
    frag = _write(tmp_path, "es.frag", """#version 300 es
precision highp float;
uniform vec2 u_resolution;
out vec4 fragColor;
void main() { fragColor = vec4(gl_FragCoord.xy / u_resolution, 0.25, 1.0); }
""")  # fmt: skip
    got = _render(frag, tmp_path)
    np.testing.assert_allclose(got[0, :, 0], _centres(16), atol=0.6 / 255)
    assert "GLSL ES 3.00" in capsys.readouterr().err
    pair = _write(tmp_path, "pair.glsl", """-- Vertex
#version 300 es
in vec3 position;
uniform mat4 modelViewProjectionMatrix;
void main() { gl_Position = modelViewProjectionMatrix * vec4(position, 1.0); }
-- Fragment
#version 300 es
precision mediump float;
out vec4 fragColor;
void main() { fragColor = vec4(1.0, 0.5, 0.0, 1.0); }
""")  # fmt: skip
    got = _render(pair, tmp_path, "--mesh", "sphere", size="32x32")
    lit = (got[..., 0] == 1.0) & (np.abs(got[..., 1] - 0.5) < 1 / 255)
    assert 0.2 < lit.mean() < 0.9  # the framed sphere covers the middle


def test_glsl_es_310_compute_writes_a_buffer(gpu, tmp_path):
    comp = _write(tmp_path, "sq.comp", """#version 310 es
layout(local_size_x = 8) in;
layout(std430, binding = 0) buffer Data { highp float v[]; };
void main() { uint i = gl_GlobalInvocationID.x; v[i] = v[i] * v[i]; }
""")  # fmt: skip
    data = np.arange(16, dtype=np.float32)
    np.save(tmp_path / "d.npy", data)
    out = tmp_path / "r.npy"
    assert main(["dispatch", comp, "--groups", "2", "--buffer", f"Data={tmp_path / 'd.npy'}",
                 "--out", f"Data={out}", "-q"]) == 0  # fmt: skip
    np.testing.assert_array_equal(np.load(out), data * data)


def test_es_errors_say_what_the_file_needs(gpu, tmp_path, capsys):
    comp = _write(
        tmp_path, "c.comp", "#version 300 es\nlayout(local_size_x = 1) in;\nvoid main() {}\n"
    )
    assert main(["check", comp]) == 1
    assert "GLSL ES 3.00 has no compute shaders: write #version 310 es" in capsys.readouterr().err
    mixed = _write(tmp_path, "m.glsl", "-- Vertex\n#version 300 es\nvoid main() { gl_Position = vec4(0.0); }\n"
                   "-- Fragment\n#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n")  # fmt: skip
    assert main(["check", mixed]) == 1
    assert "GL links stages of one language version" in capsys.readouterr().err
    bad = _write(tmp_path, "b.frag", "#version 200 es\nvoid main() {}\n")
    assert main(["check", bad]) == 1
    assert "GLSL ES is 100 (WebGL 1), 300 es (WebGL 2)" in capsys.readouterr().err
    typo = _write(tmp_path, "t.frag", "#version 300 es\nprecision mediump float;\nout vec4 c;\n"
                  "void main() {\n    c = vec4(undefinedThing);\n}\n")  # fmt: skip
    assert main(["check", typo]) == 1
    assert f"{typo}:5:" in capsys.readouterr().err  # the user's line, not glslkit's


def test_an_old_desktop_shader_without_version_is_glsl_110(gpu, tmp_path, capsys):
    fx = _write(
        tmp_path,
        "old.frag",
        "varying vec2 uv;\nvoid main() { gl_FragColor = vec4(uv, 0.0, 1.0); }\n",
    )
    got = _render(fx, tmp_path)
    np.testing.assert_allclose(got[0, :, 0], _centres(16), atol=0.6 / 255)
    assert "compiled as #version 110" in capsys.readouterr().err


@pytest.mark.parametrize("version", ["100", "300 es", "310 es"])
def test_the_wireframe_overlay_runs_on_es_effects(gpu, tmp_path, version):
    out = "gl_FragColor" if version == "100" else "fragColor"
    decl = "" if version == "100" else "out vec4 fragColor;\n"
    fx = _write(tmp_path, "w.frag", f"#version {version}\nprecision mediump float;\n{decl}"
                f"void main() {{ {out} = vec4(0.0, 0.0, 1.0, 1.0); }}\n")  # fmt: skip
    assert (
        main(["render", fx, "--size", "16", "--wireframe", "-q", "-o", str(tmp_path / "w.png")])
        == 0
    )


THREE_VERT = """// a three.js ShaderMaterial's vertex shader, as pasted: three.js declares the rest
varying vec2 vUv;
varying vec3 vNormal;
void main() {
    vUv = uv;
    vNormal = normalize(normalMatrix * normal);
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}
"""
THREE_FRAG = """uniform vec3 tint;
varying vec2 vUv;
varying vec3 vNormal;
void main() {
    gl_FragColor = vec4(tint * (0.5 + 0.5 * vNormal.z), vUv.x);
}
"""


def test_a_three_js_shader_material_runs_with_its_built_ins(gpu, tmp_path, capsys):
    vert = _write(tmp_path, "m.vert", THREE_VERT)
    frag = _write(tmp_path, "m.frag", THREE_FRAG)
    out = tmp_path / "m.npy"
    assert main(["render", vert, frag, "--mesh", "sphere", "--set", "tint=1,0.5,0.25",
                 "--size", "32", "--alpha", "keep", "-o", str(out)]) == 0  # fmt: skip
    assert "three.js ShaderMaterial" in capsys.readouterr().err
    got = np.load(out).astype(np.float64) / 255
    centre = got[16, 16]  # the sphere's nearest point faces the camera: normal z = 1
    np.testing.assert_allclose(centre[:3], [1.0, 0.5, 0.25], atol=0.03)
    assert (got[0, 0, :3] == 0).all()  # the corner is background
    # the same pair with what three.js declares written out is the same picture
    full = _write(tmp_path, "full.vert", "#version 300 es\nuniform mat4 modelViewMatrix;\n"
                  "uniform mat4 projectionMatrix;\nuniform mat3 normalMatrix;\nin vec3 position;\n"
                  "in vec3 normal;\nin vec2 uv;\n" + THREE_VERT.replace("varying", "out"))  # fmt: skip
    fullf = _write(tmp_path, "full.frag", "#version 300 es\nprecision highp float;\nout vec4 c;\n"
                   + THREE_FRAG.replace("varying", "in").replace("gl_FragColor", "c"))  # fmt: skip
    out2 = tmp_path / "f.npy"
    assert main(["render", full, fullf, "--mesh", "sphere", "--set", "tint=1,0.5,0.25",
                 "--size", "32", "--alpha", "keep", "-o", str(out2), "-q"]) == 0  # fmt: skip
    np.testing.assert_array_equal(np.load(out2), np.load(out))


def test_a_webgl1_pair_is_one_glsl_es_program(gpu, tmp_path):
    """Only the fragment shader of a WebGL 1 pair has a precision statement; the vertex
    shader is GLSL ES 1.00 all the same."""
    vert = _write(tmp_path, "w.vert", "attribute vec3 position;\nvarying vec2 v_uv;\n"
                  "void main() { v_uv = position.xy * 0.5 + 0.5; gl_Position = vec4(position, 1.0); }\n")  # fmt: skip
    frag = _write(tmp_path, "w.frag", "precision mediump float;\nvarying vec2 v_uv;\n"
                  "void main() { gl_FragColor = vec4(v_uv, 0.0, 1.0); }\n")  # fmt: skip
    got = _render(vert, tmp_path, "--mesh", "fullscreen", extra=[frag])
    np.testing.assert_allclose(got[0, :, 0], _centres(16), atol=0.6 / 255)


@pytest.mark.parametrize("decl", ["#version 450\nin vec2 p;\nout vec4 c;\nvoid main() { c = vec4(p, 0.0, 1.0); }\n",
                                  "#version 450\nlayout(location = 0) in vec2 inUV;\nlayout(location = 0) out vec4 c;\n"
                                  "void main() { c = vec4(inUV, 0.0, 1.0); }\n",
                                  "precision mediump float;\nvarying vec2 position;\n"
                                  "void main() { gl_FragColor = vec4(position, 0.0, 1.0); }\n"])  # fmt: skip
def test_the_supplied_vertex_stage_feeds_any_input_name_and_location(gpu, tmp_path, decl):
    fx = _write(tmp_path, "f.frag", decl)
    got = _render(fx, tmp_path)
    np.testing.assert_allclose(got[0, :, 0], _centres(16), atol=0.6 / 255)  # runs 0..1 across


TOY_ES = """#version 300 es
precision highp float;
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(fragCoord / iResolution.xy, 0.25, 1.0);
}
"""

TOY_OWN_UNIFORMS = """precision mediump float;
uniform vec3 iResolution;   // a WebGL port declares Shadertoy's inputs itself
uniform float iTime;
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(fragCoord / iResolution.xy, sin(iTime), 1.0);
}
"""


@pytest.mark.parametrize("text", [TOY_ES, TOY_OWN_UNIFORMS], ids=["es300", "own-uniforms"])
def test_shadertoy_code_in_es_or_with_its_own_uniforms_runs_as_it_is(gpu, tmp_path, text):
    fx = _write(tmp_path, "toy.frag", text)
    got = _render(fx, tmp_path, "--set", "iTime=0.5")
    want_x, want_y = _centres(16), _centres(8)
    np.testing.assert_allclose(got[..., 0], np.broadcast_to(want_x, (8, 16)), atol=1.5 / 255)
    np.testing.assert_allclose(
        got[..., 1], np.broadcast_to(want_y[:, None], (8, 16)), atol=1.5 / 255
    )
    blue = 0.25 if "300 es" in text else np.sin(0.5)
    np.testing.assert_allclose(got[..., 2], blue, atol=1.5 / 255)


def test_a_flag_prefix_is_not_taken_for_a_longer_flag(gpu, tmp_path, capsys):
    """`--time 1` once meant `--timeout 1` (argparse's prefixes); a prefix is now unknown."""
    fx = _write(tmp_path, "toy.frag", TOY_ES)
    assert main(["render", fx, "--timeo", "1", "-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert "unknown flag --timeo" in err and "did you mean" in err
    assert not (tmp_path / "o.png").exists()


@pytest.mark.parametrize("workers", [None, "2"])
def test_time_sets_the_clock_of_a_still_and_of_the_first_frame(gpu, tmp_path, workers):
    import imageio.v3 as iio

    fx = _write(tmp_path, "toy.frag", TOY_OWN_UNIFORMS)
    still = tmp_path / "still.npy"
    assert main(["render", fx, "--size", "16x8", "--time", "0.5", "-o", str(still)]) == 0
    np.testing.assert_allclose(np.load(still)[..., 2] / 255, np.sin(0.5), atol=1.5 / 255)
    anim = tmp_path / "a.gif"
    extra = ["--workers", workers] if workers else []
    assert main(["render", fx, "--size", "16x8", "--time", "0.5", "--frames", "3", "--fps", "2",
                 "-o", str(anim), *extra]) == 0  # fmt: skip
    blue = iio.imread(anim, index=None)[:, 4, 8, 2] / 255
    np.testing.assert_allclose(blue, np.sin([0.5, 1.0, 1.5]), atol=1.5 / 255)  # time + i / fps


def test_a_missing_uniform_suggests_a_default_only_where_glsl_has_initializers(
    gpu, tmp_path, capsys
):
    es1 = _write(tmp_path, "es1.frag", "precision mediump float;\nuniform float u_light;\n"
                 "void main() { gl_FragColor = vec4(u_light); }\n")  # fmt: skip
    core = _write(tmp_path, "core.frag", "#version 330 core\nuniform float u_light;\nout vec4 c;\n"
                  "void main() { c = vec4(u_light); }\n")  # fmt: skip
    for fx, default in ((es1, False), (core, True)):
        assert main(["render", fx, "--size", "4", "-o", str(tmp_path / "o.png")]) == 1
        err = capsys.readouterr().err
        assert "uniform not set: float u_light" in err and "--set u_light=VALUE" in err
        assert ("uniform float x = 1.0;" in err) is default, err


SANDBOX_FEEDBACK = """// in the style of GLSL Sandbox: time, resolution, and its own last frame as backbuffer
#ifdef GL_ES
precision mediump float;
#endif
uniform float time;
uniform vec2 resolution;
uniform sampler2D backbuffer;
void main() {
    vec2 uv = gl_FragCoord.xy / resolution;
    gl_FragColor = vec4(texture2D(backbuffer, uv).rgb + vec3(0.1, 0.05, 0.0), 1.0);
}
"""


def test_glsl_sandbox_backbuffer_is_the_last_frame_shown(gpu, tmp_path, capsys):
    import imageio.v3 as iio

    fx = _write(tmp_path, "feedback.frag", SANDBOX_FEEDBACK)
    out = tmp_path / "f.gif"
    assert main(["render", fx, "--size", "8", "--frames", "4", "-o", str(out)]) == 0
    frames = iio.imread(out, index=None)[..., :3].astype(float)
    assert frames.shape[0] == 4
    centre = frames[:, 4, 4]
    for k in range(4):  # black before the first frame; each frame adds 0.1 and 0.05 (rgba8 steps)
        np.testing.assert_allclose(
            centre[k, :2], [(k + 1) * 25.5, (k + 1) * 12.75], atol=1.0 * (k + 1)
        )
    assert (frames == frames[:, :1, :1]).all()  # every pixel the same


def test_glsl_sandbox_surface_position_is_centred_and_one_unit_high(gpu, tmp_path):
    fx = _write(tmp_path, "surf.frag", "#ifdef GL_ES\nprecision mediump float;\n#endif\n"
                "uniform vec2 resolution;\nvarying vec2 surfacePosition;\n"
                "void main() { gl_FragColor = vec4(surfacePosition * 0.5 + 0.5, 0.0, 1.0); }\n")  # fmt: skip
    got = _render(fx, tmp_path)  # 16x8: aspect 2, so x runs -1..1 and y -0.5..0.5
    x, y = (_centres(16) - 0.5) * 2.0, _centres(8) - 0.5
    np.testing.assert_allclose(got[..., 0], np.broadcast_to(x * 0.5 + 0.5, (8, 16)), atol=1.5 / 255)
    np.testing.assert_allclose(
        got[..., 1], np.broadcast_to((y * 0.5 + 0.5)[:, None], (8, 16)), atol=1.5 / 255
    )
