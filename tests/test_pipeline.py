"""Multi-pass pipelines: files equal the same passes in Python, feedback across frames,
Shadertoy buffers, and errors that name the line and the key before any GL work."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from glslkit.cli import main
from glslkit.images import flip_rows
from glslkit.pipeline import Pass, Pipeline, load_pipeline

GRADIENT = """#version 430 core
-- Fragment
in vec2 uv;
uniform float gain;
out vec4 value;
void main() { value = vec4(uv * gain, 0.25, 1.0); }
"""
INVERT = """#version 430 core
-- Fragment
in vec2 uv;
uniform sampler2D src;
out float inverted;
void main() { inverted = 1.0 - texture(src, uv).r * texture(src, uv).g; }
"""
ACCUMULATE = """#version 430 core
-- Fragment
in vec2 uv;
uniform sampler2D last;
out float total;
void main() { total = texture(last, uv).r + 1.0; }
"""

TWO_PASS = """size = [40, 30]
output = "invert.inverted"

[[pass]]
name = "gradient"
effect = "gradient.glsl"
outputs = { value = "rgba32f" }
uniforms = { gain = 2.0 }

[[pass]]
name = "invert"
effect = "invert.glsl"
inputs = { src = "gradient.value" }
outputs = { inverted = "r32f" }
"""


def _files(tmp_path: Path, toml: str) -> Path:
    (tmp_path / "gradient.glsl").write_text(GRADIENT)
    (tmp_path / "invert.glsl").write_text(INVERT)
    (tmp_path / "accumulate.glsl").write_text(ACCUMULATE)
    p = tmp_path / "two.toml"
    p.write_text(toml)
    return p


def test_a_two_pass_file_equals_the_same_passes_in_python(gpu, tmp_path, capsys):
    toml = _files(tmp_path, TWO_PASS)
    out = tmp_path / "inv.npy"
    assert main(["render", str(toml), "-o", str(out)]) == 0
    from_file = flip_rows(np.load(out))  # a .npy is in GL order; read() is a picture
    with gpu.effect(tmp_path / "gradient.glsl") as a, gpu.effect(tmp_path / "invert.glsl") as b, \
            Pipeline(gpu, (40, 30)) as pipe:  # fmt: skip
        pipe.add(Pass("gradient", a, outputs={"value": "rgba32f"}, uniforms={"gain": 2.0}))
        pipe.add(Pass("invert", b, inputs={"src": "gradient.value"}, outputs={"inverted": "r32f"}))
        pipe.run()
        in_python = pipe.read("invert.inverted")
    np.testing.assert_array_equal(from_file, in_python)  # bit-exact
    yy, xx = np.mgrid[0:30, 0:40]
    u, v = (xx + 0.5) / 40 * 2, (29 - yy + 0.5) / 30 * 2
    np.testing.assert_allclose(from_file[..., 0], 1.0 - u * v, atol=1e-5)  # and right
    assert "2 passes" in capsys.readouterr().out


def test_show_writes_intermediates_and_a_contact_sheet(gpu, tmp_path, capsys):
    toml = _files(tmp_path, TWO_PASS)
    out = tmp_path / "final.png"
    assert main(["render", str(toml), "-o", str(out), "--show", "invert", "--show", "all",
                 "--show", f"gradient.value={tmp_path / 'g.npy'}"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    assert (tmp_path / "final.invert.inverted.png").exists() and "0..1 -> 0..65535" in text
    assert (tmp_path / "final.passes.png").exists()
    assert np.load(tmp_path / "g.npy").shape == (30, 40, 4)


def test_a_pass_reads_its_own_previous_frame(gpu, tmp_path):
    toml = _files(
        tmp_path,
        """size = [8, 8]
[[pass]]
name = "acc"
effect = "accumulate.glsl"
inputs = { last = "acc.total@previous" }
outputs = { total = "r32f" }
""",
    )
    out = tmp_path / "acc.npy"
    with gpu.effect(tmp_path / "accumulate.glsl") as fx, Pipeline(gpu, (8, 8)) as pipe:
        pipe.add(Pass("acc", fx, inputs={"last": "acc.total@previous"}, outputs={"total": "r32f"}))
        for _ in range(5):
            pipe.run()
        np.testing.assert_allclose(pipe.read("acc.total")[..., 0], 5.0)
    assert main(["render", str(toml), "-o", str(tmp_path / "acc.gif"), "--frames", "3"]) == 0
    del out


def test_shadertoy_buffer_a_feeding_the_image(gpu, tmp_path):
    (tmp_path / "bufa.glsl").write_text("""// Buffer A: a counter kept in its own last frame
void mainImage(out vec4 o, in vec2 p) {
    vec4 last = texture(iChannel0, p / iResolution.xy);
    o = vec4(last.r + 0.125, 0.0, 0.0, 1.0);
}
""")
    (tmp_path / "image.glsl").write_text("""void mainImage(out vec4 o, in vec2 p) {
    o = vec4(texture(iChannel0, p / iResolution.xy).r, 0.5, 0.0, 1.0);
}
""")
    (tmp_path / "toy.toml").write_text("""size = [16, 16]
output = "image"
[[pass]]
name = "bufA"
effect = "bufa.glsl"
inputs = { iChannel0 = "bufA@previous" }
outputs = { glslkit_FragColor = "rgba32f" }
[[pass]]
name = "image"
effect = "image.glsl"
inputs = { iChannel0 = "bufA" }
""")
    out = tmp_path / "toy.npy"
    assert main(["render", str(tmp_path / "toy.toml"), "-o", str(out), "--frames", "1"]) == 0
    np.testing.assert_allclose(np.load(out)[..., 0], 0.125, atol=1e-6)


@pytest.mark.parametrize(
    ("body", "code", "message", "line"),
    [
        (
            '[[pass]]\nname = "a"\neffect = "invert.glsl"\ninputs = { src = "b.value" }\n\n[[pass]]\nname = "b"\neffect = "gradient.glsl"\noutputs = { value = "rgba8" }\n',
            1,
            "runs later (a cycle)",
            4,
        ),
        (
            '[[pass]]\nname = "a"\neffect = "invert.glsl"\ninputs = { src = "nothere.x" }\n',
            1,
            "no pass 'nothere'",
            4,
        ),
        (
            '[[pass]]\nname = "a"\neffect = "gradient.glsl"\noutputs = { value = "rgb9e5" }\n',
            1,
            "unknown format 'rgb9e5'",
            4,
        ),
        ('[[pass]]\nname = "a"\neffect = "gradient.glsl"\nsize = "huge"\n', 1, "size = 'huge'", 4),
        ('[[pass]]\nname = "a"\neffect = "nope.glsl"\n', 1, "does not exist", 3),
        (
            '[[pass]]\nname = "a"\neffect = "gradient.glsl"\nshaders = 3\n',
            1,
            "unknown key 'shaders'",
            4,
        ),
        ('size = [0, 4]\n[[pass]]\nname = "a"\neffect = "gradient.glsl"\n', 1, "size = [0, 4]", 1),
        ("[[pass]\nname = ", 1, "not valid TOML", 1),
    ],
)
def test_pipeline_file_errors_name_the_line_and_key(
    gpu, tmp_path, capsys, body, code, message, line
):
    toml = _files(tmp_path, body)
    out = tmp_path / "x.png"
    out.write_bytes(b"earlier")
    assert main(["render", str(toml), "-o", str(out), "--show", "all"]) == code
    err = capsys.readouterr().err
    assert message in err and f"{toml}:{line}:" in err, err
    assert out.read_bytes() == b"earlier"
    assert not list(tmp_path.glob(".x.png*")) and not (tmp_path / "x.passes.png").exists()


def test_load_pipeline_reads_every_key(tmp_path):
    toml = _files(tmp_path, TWO_PASS)
    spec = load_pipeline(toml)
    assert spec.size == (40, 30) and [p.name for p in spec.passes] == ["gradient", "invert"]
    assert spec.passes[1].inputs == {"src": "gradient.value"}


def test_the_ssao_example_pipeline_runs(gpu, tmp_path):
    example = Path(__file__).resolve().parent.parent / "examples" / "ssao.toml"
    out = tmp_path / "ssao.png"
    assert main(["render", str(example), "--size", "96x72", "-o", str(out)]) == 0
    from PIL import Image

    img = np.asarray(Image.open(out))
    assert img.shape == (72, 96, 4) and img[..., :3].std() > 10


def _write_all(tmp: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (tmp / name).write_text(text)


def test_feedback_across_passes_compute_and_integer_outputs(gpu, tmp_path, capsys):
    """A pass reading a later pass's @previous gets last frame's (was two frames back); a
    compute pass reads its own image's last frame (was a KeyError); an integer output reaches
    the next pass (was a linear-filtered, incomplete texture: zeros)."""
    _write_all(tmp_path, {
        "pa.frag": "#version 330 core\nuniform int iFrame;\nuniform sampler2D bprev;\nout vec4 o;\n"
                   "void main() { o = vec4(float(iFrame), texelFetch(bprev, ivec2(0), 0).x, 0, 1); }\n",
        "pb.frag": "#version 330 core\nuniform sampler2D acur;\nout vec4 o;\n"
                   "void main() { vec4 a = texelFetch(acur, ivec2(0), 0); o = vec4(a.x * 10.0, a.y, 0, 1); }\n",
        "ab.toml": 'size = [4, 4]\n[[pass]]\nname = "a"\neffect = "pa.frag"\ninputs = { bprev = "b.o@previous" }\n'
                   'outputs = { o = "rgba32f" }\n[[pass]]\nname = "b"\neffect = "pb.frag"\n'
                   'inputs = { acur = "a.o" }\noutputs = { o = "rgba32f" }\n',
        "step.comp": "#version 430\nlayout(local_size_x = 8, local_size_y = 8) in;\n"
                     "layout(r32f) uniform writeonly image2D state;\nuniform sampler2D last;\n"
                     "void main() { ivec2 p = ivec2(gl_GlobalInvocationID.xy);\n"
                     "  imageStore(state, p, vec4(texelFetch(last, p, 0).r + 1.0)); }\n",
        "cs.toml": 'size = [8, 8]\n[[pass]]\nname = "st"\neffect = "step.comp"\n'
                   'inputs = { last = "st.state@previous" }\noutputs = { state = "r32f" }\n',
        "ids.frag": "#version 330 core\nlayout(location = 0) out uint objId;\n"
                    "void main() { objId = uint(gl_FragCoord.x) * 1000u + uint(gl_FragCoord.y); }\n",
        "show.frag": "#version 330 core\nuniform usampler2D ids;\nout vec4 c;\n"
                     "void main() { c = vec4(float(texelFetch(ids, ivec2(gl_FragCoord.xy), 0).r), 0, 0, 1); }\n",
        "ids.toml": 'size = [8, 8]\n[[pass]]\nname = "g"\neffect = "ids.frag"\noutputs = { objId = "r32ui" }\n'
                    '[[pass]]\nname = "s"\neffect = "show.frag"\ninputs = { ids = "g.objId" }\n'
                    'outputs = { c = "rgba32f" }\n',
    })  # fmt: skip
    for frames in (3, 4):  # frame f: a = (f, b of frame f-1 = 10 (f-1)), b = 10 a
        a = tmp_path / "a.npy"
        assert main(["render", str(tmp_path / "ab.toml"), "--frames", str(frames), "-o",
                     str(tmp_path / "ab.gif"), "--show", f"a.o={a}"]) == 0  # fmt: skip
        np.testing.assert_array_equal(np.load(a)[0, 0, :2], [frames - 1, 10 * (frames - 2)])
    st = tmp_path / "st.npy"
    assert main(["render", str(tmp_path / "cs.toml"), "--frames", "5", "-o", str(tmp_path / "cs.gif"),
                 "--show", f"st.state={st}"]) == 0  # fmt: skip
    np.testing.assert_array_equal(np.load(st), 5.0)  # +1 a frame from black
    c = tmp_path / "c.npy"
    assert (
        main(
            [
                "render",
                str(tmp_path / "ids.toml"),
                "-o",
                str(tmp_path / "ids.png"),
                "--show",
                f"s.c={c}",
            ]
        )
        == 0
    )
    y, x = np.mgrid[0:8, 0:8]
    np.testing.assert_array_equal(np.load(c)[..., 0], x * 1000 + y)  # .npy in GL order: [y, x]


def test_a_pipeline_size_of_a_pass_word_is_refused_and_wxh_is_read(gpu, tmp_path, capsys):
    """From a newcomer pass: top-level `size = "full"` raised a ValueError traceback (exit 70),
    and "WxH", which the README lists, was refused."""
    from glslkit.cli import main

    (tmp_path / "a.frag").write_text(
        "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    )
    bad = tmp_path / "full.toml"
    bad.write_text('size = "full"\n[[pass]]\nname = "a"\neffect = "a.frag"\n')
    assert main(["render", str(bad), "-o", str(tmp_path / "o.png")]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:1: error:" in err and "full, half and quarter are sizes of a pass" in err
    assert "Traceback" not in err
    good = tmp_path / "wxh.toml"
    good.write_text('size = "64x32"\n[[pass]]\nname = "a"\neffect = "a.frag"\nsize = "16x8"\n')
    out = tmp_path / "o.npy"
    assert main(["render", str(good), "-o", str(out)]) == 0
    assert np.load(out).shape[:2] == (8, 16)
