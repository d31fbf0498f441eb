"""glslViewer's conventions: one fragment file of BUFFER_N / DOUBLE_BUFFER_N passes runs as a
pipeline with no pipeline file (ping-pong feedback included), u_tex0 from --texture, its 3D
scene passes refused by name; checked against numpy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from glslkit.cli import main
from glslkit.pipeline import build, load_pipeline

MULTI = """// two buffers and the main pass, glslViewer style
#ifdef GL_ES
precision mediump float;
#endif
uniform sampler2D u_buffer0;
uniform sampler2D u_doubleBuffer0;
uniform sampler2D u_tex0;
uniform vec2 u_resolution;
uniform int u_frame;

void main() {
    vec2 st = gl_FragCoord.xy / u_resolution;
#if defined(BUFFER_0)
    gl_FragColor = vec4(st.x, 0.0, texture2D(u_tex0, st).b, 1.0);
#elif defined(DOUBLE_BUFFER_0)
    vec4 last = texture2D(u_doubleBuffer0, st);
    gl_FragColor = u_frame == 0 ? vec4(0.0) : last + vec4(0.0, 0.25, 0.0, 0.0);
#else
    gl_FragColor = texture2D(u_buffer0, st) + texture2D(u_doubleBuffer0, st);
#endif
}
"""


def _file(tmp: Path, text: str = MULTI) -> Path:
    p = tmp / "multi.frag"
    p.write_text(text)
    Image.fromarray(np.full((4, 4, 3), (0, 0, 255), np.uint8)).save(tmp / "blue.png")
    return p


def test_buffers_and_a_double_buffer_run_in_glslviewers_order(gpu, tmp_path):
    spec = load_pipeline(_file(tmp_path), [("u_tex0", str(tmp_path / "blue.png"))])
    assert [p.name for p in spec.passes] == ["buffer0", "doubleBuffer0", "main"]
    w, h, frames = 8, 4, 3
    pipe, made = build(gpu, spec, size=(w, h))
    try:
        with pipe:
            for f in range(frames):
                pipe.run(time=f / 30, frame=f)
            got = pipe.read(spec.output)[..., :3].astype(np.float64) / 255
    finally:
        for obj in reversed(made):
            obj.release()
    x = (np.arange(w) + 0.5) / w
    want = np.zeros((h, w, 3))
    want[..., 0] = x  # buffer0's red: st.x
    want[..., 1] = 0.25 * (frames - 1)  # the double buffer adds 0.25 a frame after frame 0
    want[..., 2] = 1.0  # u_tex0's blue through buffer0
    np.testing.assert_allclose(got, want, atol=1.5 / 255)


def test_render_takes_the_file_and_its_texture(gpu, tmp_path, capsys):
    fx = _file(tmp_path)
    out = tmp_path / "o.png"
    assert main(["render", str(fx), "--texture", f"u_tex0={tmp_path / 'blue.png'}", "--size", "8",
                 "-o", str(out)]) == 0  # fmt: skip
    assert "3 passes" in capsys.readouterr().out
    assert (np.asarray(Image.open(out))[..., 2] == 255).all()


def test_a_scene_pass_is_refused_by_name(gpu, tmp_path, capsys):
    fx = _file(
        tmp_path,
        MULTI.replace(
            "#else", "#elif defined(POSTPROCESSING)\n    gl_FragColor = vec4(1.0);\n#else"
        ),
    )
    assert main(["render", str(fx), "-o", str(tmp_path / "o.png")]) == 1
    err = capsys.readouterr().err
    assert "POSTPROCESSING" in err and "multi.frag:" in err


def test_a_plain_glslviewer_shader_is_one_effect(gpu, tmp_path):
    fx = tmp_path / "plain.frag"
    fx.write_text("#ifdef GL_ES\nprecision mediump float;\n#endif\nuniform vec2 u_resolution;\n"
                  "void main() { gl_FragColor = vec4(gl_FragCoord.xy / u_resolution, 0.0, 1.0); }\n")  # fmt: skip
    out = tmp_path / "p.npy"
    assert main(["render", str(fx), "--size", "4", "-q", "-o", str(out)]) == 0
    assert np.load(out).shape == (4, 4, 4)


def test_glslviewer_and_three_js_names_have_their_roles():
    from glslkit.geometry._conventions import role_of

    names = {  # glslViewer
        ("u_resolution", "vec2"): "resolution", ("u_time", "float"): "time",
        ("u_delta", "float"): "time_delta", ("u_mouse", "vec2"): "mouse",
        ("u_date", "vec4"): "date", ("u_frame", "int"): "frame",
        ("u_camera", "vec3"): "camera_position", ("u_cameraPosition", "vec3"): "camera_position",
        ("u_modelViewProjectionMatrix", "mat4"): "mvp", ("u_projectionMatrix", "mat4"): "projection",
        ("u_viewMatrix", "mat4"): "view", ("u_modelMatrix", "mat4"): "model",
        ("u_normalMatrix", "mat3"): "normal",
        # three.js
        ("modelViewMatrix", "mat4"): "modelview", ("projectionMatrix", "mat4"): "projection",
        ("modelMatrix", "mat4"): "model", ("viewMatrix", "mat4"): "view",
        ("normalMatrix", "mat3"): "normal", ("cameraPosition", "vec3"): "camera_position",
    }  # fmt: skip
    wrong = {k: role_of(*k) for k, role in names.items() if role_of(*k) != role}
    assert not wrong, wrong


def test_check_compiles_every_pass(gpu, tmp_path, capsys):
    assert main(["check", str(_file(tmp_path)), "-q"]) == 0
    out = capsys.readouterr().out
    assert out.count("ok  ") == 3 and "pass doubleBuffer0" in out


def test_an_unbound_sampler_is_an_error_and_texture_options_apply(gpu, tmp_path, capsys):
    fx = _file(tmp_path)
    assert main(["render", str(fx), "--size", "8", "-o", str(tmp_path / "o.png")]) == 1
    assert "u_tex0 has nothing bound; give --texture u_tex0=IMAGE" in capsys.readouterr().err
    two = tmp_path / "two.png"
    Image.fromarray(np.array([[[0, 0, 0], [0, 0, 255]]], np.uint8)).save(two)
    picks = {}
    for filt in ("nearest", "linear"):
        out = tmp_path / f"{filt}.npy"
        assert main(["render", str(fx), "--texture", f"u_tex0={two}:filter={filt}", "--size", "3",
                     "-q", "-o", str(out)]) == 0  # fmt: skip
        picks[filt] = np.load(out)[..., 2].astype(int)
    assert set(np.unique(picks["nearest"])) <= {0, 255} and not np.array_equal(
        picks["nearest"], picks["linear"]
    )


def test_a_samplers_resolution_uniform_is_its_textures_size(gpu, tmp_path):
    fx = tmp_path / "res.frag"
    fx.write_text("#ifdef GL_ES\nprecision mediump float;\n#endif\nuniform sampler2D u_tex0;\n"
                  "uniform vec2 u_tex0Resolution;\n"
                  "void main() { gl_FragColor = vec4(u_tex0Resolution / 255.0, texture2D(u_tex0, vec2(0.5)).r, 1.0); }\n")  # fmt: skip
    Image.fromarray(np.zeros((3, 5, 3), np.uint8)).save(tmp_path / "five.png")
    out = tmp_path / "r.npy"
    assert main(["render", str(fx), "--texture", f"u_tex0={tmp_path / 'five.png'}", "--size", "2",
                 "-q", "-o", str(out)]) == 0  # fmt: skip
    assert np.load(out)[0, 0, :2].tolist() == [5, 3]  # (width, height) in texels
