"""A Shadertoy JSON export runs as a pipeline: Common prepended, buffers before the image,
a buffer reading itself reads its previous frame (checked against the recurrence in numpy),
keyboard as no key pressed, unsupported inputs refused by name."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from glslkit.cli import main
from glslkit.pipeline import build, load_pipeline

BUFFER_A = """void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    vec4 last = iFrame == 0 ? vec4(0.0) : texture(iChannel0, uv);
    fragColor = vec4(uv * 0.5, offset(), 1.0) + last * 0.5;
}"""
BUFFER_B = """void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    // Buffer A ran first this frame: its current value; the keyboard reads no key pressed
    fragColor = texture(iChannel0, fragCoord / iResolution.xy) * 2.0
              + vec4(texelFetch(iChannel1, ivec2(32, 0), 0).x);
}"""
IMAGE = """void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = texture(iChannel0, fragCoord / iResolution.xy);
}"""


def _export(tmp: Path, **changes: object) -> Path:
    passes = [
        {"name": "Common", "type": "common", "code": "float offset() { return 0.25; }",
         "inputs": [], "outputs": []},
        {"name": "Buffer A", "type": "buffer", "code": BUFFER_A,
         "outputs": [{"id": "4dXGR8", "channel": 0}],
         "inputs": [{"id": "4dXGR8", "ctype": "buffer", "channel": 0}]},
        {"name": "Buffer B", "type": "buffer", "code": BUFFER_B,
         "outputs": [{"id": "XsXGR8", "channel": 0}],
         "inputs": [{"id": "4dXGR8", "ctype": "buffer", "channel": 0},
                    {"id": "4dXGr8", "ctype": "keyboard", "channel": 1}]},
        {"name": "Image", "type": "image", "code": IMAGE, "outputs": [{"id": "4dfGRr", "channel": 0}],
         "inputs": [{"id": "XsXGR8", "ctype": "buffer", "channel": 0}]},
    ]  # fmt: skip
    for i, rp in changes.get("passes", {}).items():  # type: ignore[union-attr]
        passes[i] = rp
    p = tmp / "toy.json"
    p.write_text(json.dumps({"Shader": {"info": {"name": "test"}, "renderpass": passes}}))
    return p


def test_an_export_runs_its_buffers_with_shadertoys_feedback(gpu, tmp_path):
    w, h, frames = 8, 4, 3
    spec = load_pipeline(_export(tmp_path))
    assert [p.name for p in spec.passes] == ["BufferA", "BufferB", "Image"]
    pipe, made = build(gpu, spec, size=(w, h))
    try:
        with pipe:
            for f in range(frames):
                pipe.run(time=f / 30, frame=f)
            got = pipe.read(spec.output)[..., :3].astype(np.float64) / 255  # a picture
    finally:
        for obj in reversed(made):
            obj.release()
    y, x = np.mgrid[0:h, 0:w]
    frame = np.stack([(x + 0.5) / w * 0.5, (y + 0.5) / h * 0.5, np.full((h, w), 0.25)], -1)
    a = np.zeros_like(frame)
    for _ in range(frames):  # Buffer A: this frame's term plus half of its last frame
        a = frame + a * 0.5
    want = np.clip(a * 2.0, 0, 1)[::-1]  # Buffer B doubles A's current frame; upright picture
    np.testing.assert_allclose(got, want, atol=1.5 / 255)


def test_render_takes_the_export(gpu, tmp_path, capsys):
    out = tmp_path / "o.png"
    assert (
        main(["render", str(_export(tmp_path)), "--size", "16x8", "--frames", "1", "-o", str(out)])
        == 0
    )
    assert out.exists() and "3 passes" in capsys.readouterr().out


@pytest.mark.parametrize(("change", "said"), [
    ({"ctype": "music", "id": "x", "channel": 2}, "iChannel2 is a music track"),
    ({"ctype": "webcam", "id": "x", "channel": 3}, "iChannel3 is the webcam"),
    ({"ctype": "texture", "id": "x", "channel": 2, "src": "/media/a/abc.png"},
     "save it beside the JSON as abc.png"),
])  # fmt: skip
def test_inputs_glslkit_cannot_give_are_refused_by_name(gpu, tmp_path, capsys, change, said):
    image = {"name": "Image", "type": "image", "code": IMAGE, "outputs": [],
             "inputs": [{"id": "XsXGR8", "ctype": "buffer", "channel": 0}, change]}  # fmt: skip
    path = _export(tmp_path, passes={3: image})
    assert main(["render", str(path), "--size", "8", "-o", str(tmp_path / "o.png")]) == 1
    err = capsys.readouterr().err
    assert said in err and "toy.json" in err


def test_a_texture_beside_the_export_is_its_channel(gpu, tmp_path):
    from PIL import Image

    Image.fromarray(np.full((2, 2, 3), 200, np.uint8)).save(tmp_path / "abc.png")
    image = {"name": "Image", "type": "image", "code": IMAGE.replace("iChannel0", "iChannel2"),
             "outputs": [], "inputs": [{"ctype": "texture", "id": "x", "channel": 2,
                                        "src": "/media/a/abc.png"}]}  # fmt: skip
    path = _export(tmp_path, passes={3: image})
    out = tmp_path / "o.png"
    assert main(["render", str(path), "--size", "8", "-q", "-o", str(out)]) == 0
    assert (np.asarray(Image.open(out))[..., :3] == 200).all()


def test_a_sound_pass_is_refused(gpu, tmp_path, capsys):
    sound = {"name": "Sound", "type": "sound", "code": "vec2 mainSound(float t) { return vec2(0); }",
             "inputs": [], "outputs": []}  # fmt: skip
    path = _export(tmp_path, passes={0: sound})
    assert main(["render", str(path), "-o", str(tmp_path / "o.png")]) == 1
    assert "'Sound' is a sound pass" in capsys.readouterr().err


def test_check_compiles_every_pass_of_an_export(gpu, tmp_path, capsys):
    assert main(["check", str(_export(tmp_path)), "-q"]) == 0
    out = capsys.readouterr().out
    assert out.count("ok  ") == 3 and "toy.json [Buffer B]" in out


def test_a_channels_sampler_settings_are_honoured(gpu, tmp_path):
    """nearest vs linear on a two-texel texture, repeat vs clamp past its edge, vflip."""
    from PIL import Image

    Image.fromarray(np.array([[[0, 0, 0], [255, 255, 255]]], np.uint8)).save(tmp_path / "two.png")
    code = ("void mainImage(out vec4 o, in vec2 f) {\n"
            "    o = vec4(texture(iChannel0, vec2(0.5, 0.5)).r,\n"     # the seam between the texels
            "             texture(iChannel0, vec2(1.2, 0.5)).r, 0.0, 1.0);\n"  # past the right edge
            "}")  # fmt: skip

    def run(sampler: dict) -> np.ndarray:
        image = {"name": "Image", "type": "image", "code": code, "outputs": [],
                 "inputs": [{"ctype": "texture", "id": "t", "channel": 0, "src": "/media/a/two.png",
                             "sampler": sampler}]}  # fmt: skip
        path = _export(tmp_path, passes={3: image})
        out = tmp_path / "o.npy"
        assert main(["render", str(path), "--size", "1", "-q", "-o", str(out)]) == 0
        return np.load(out)[0, 0, :2].astype(int)

    nearest_repeat = run({"filter": "nearest", "wrap": "repeat"})
    linear_clamp = run({"filter": "linear", "wrap": "clamp"})
    assert (
        nearest_repeat[0] in (0, 255) and 100 < linear_clamp[0] < 155
    )  # the seam: a texel, or a blend
    assert (
        nearest_repeat[1] == 0 and linear_clamp[1] == 255
    )  # x = 1.2: wraps to the black texel, or clamps


def test_an_input_the_code_does_not_sample_is_fine(gpu, tmp_path):
    image = {"name": "Image", "type": "image", "code": IMAGE, "outputs": [],
             "inputs": [{"id": "XsXGR8", "ctype": "buffer", "channel": 0},
                        {"id": "k", "ctype": "keyboard", "channel": 3}]}  # fmt: skip
    path = _export(tmp_path, passes={3: image})
    assert main(["render", str(path), "--size", "8", "-q", "-o", str(tmp_path / "o.png")]) == 0


def test_errors_name_the_export_and_the_pass_line(gpu, tmp_path, capsys):
    broken = {"name": "Buffer A", "type": "buffer", "outputs": [{"id": "4dXGR8", "channel": 0}],
              "code": BUFFER_A.replace("vec4 last", "vec4 oops = undefinedThing;\n    vec4 last"),
              "inputs": [{"id": "4dXGR8", "ctype": "buffer", "channel": 0}]}  # fmt: skip
    path = _export(tmp_path, passes={1: broken})
    for verb in (["check", str(path)], ["render", str(path), "-o", str(tmp_path / "o.png")]):
        assert main(verb) == 1
        err = capsys.readouterr().err
        assert "toy.json [Buffer A]:3:" in err and "undefinedThing" in err  # line 3 of its code


def test_channel_flags_on_an_export_say_where_channels_come_from(gpu, tmp_path, capsys):
    assert (
        main(
            [
                "render",
                str(_export(tmp_path)),
                "--channel",
                "0=x.png",
                "-o",
                str(tmp_path / "o.png"),
            ]
        )
        == 2
    )
    assert "is a Shadertoy export; a channel is an input of its pass" in capsys.readouterr().err


def test_passes_answer_to_shadertoys_names_and_old_pass_code_is_pruned(gpu, tmp_path, capsys):
    import os
    import tempfile
    import time

    root = Path(tempfile.gettempdir()) / "glslkit-shadertoy"
    stale = root / "0000stale0000000"
    stale.mkdir(parents=True, exist_ok=True)
    (stale / "x.glsl").write_text("// an export loaded long ago")
    week = time.time() - 8 * 24 * 3600
    os.utime(stale, (week, week))
    path = _export(tmp_path)
    out = tmp_path / "a.npy"
    assert main(["render", str(path), "--size", "8", "-o", str(tmp_path / "i.png"),
                 "--show", f"Buffer A={out}"]) == 0  # fmt: skip
    assert out.is_file()
    assert not stale.exists()


def test_check_and_notes_name_the_exports_passes_not_glslkits_files(gpu, tmp_path, capsys):
    import tempfile

    path = _export(tmp_path)
    assert main(["check", str(path)]) == 0
    captured = capsys.readouterr()
    assert "ok  toy.json [Image]" in captured.out
    assert tempfile.gettempdir() not in captured.out + captured.err
    assert main(["render", str(path), "--size", "8", "-o", str(tmp_path / "i.png")]) == 0
    err = capsys.readouterr().err
    assert "note: toy.json [Image]:" in err and "glslkit-shadertoy" not in err


def test_check_prints_an_error_of_the_common_tab_once(gpu, tmp_path, capsys):
    """An error in Common was printed once a pass (three times for three passes)."""
    bad = {"name": "Common", "type": "common", "code": "float offset() { return undefined_thing; }",
           "inputs": [], "outputs": []}  # fmt: skip
    toy = _export(tmp_path, passes={0: bad})
    assert main(["check", str(toy)]) == 1
    err = capsys.readouterr().err
    assert err.count("`undefined_thing' undeclared") == 1, err
    assert f"{toy.name} [Image]: the same errors as above" in err


def test_vflip_false_keeps_the_pictures_top_row_at_y_0(gpu, tmp_path):
    """vflip (Shadertoy's default, true) puts a picture's top row at the top of uv; false keeps
    its top row at y = 0. A review found false doing nothing after the Vulkan row work: the
    pipeline turned the file back over between passes."""
    from PIL import Image

    Image.fromarray(np.array([[[255, 255, 255]], [[0, 0, 0]]], np.uint8)).save(tmp_path / "tb.png")
    code = (
        "void mainImage(out vec4 o, in vec2 f) { o = vec4(texture(iChannel0, vec2(0.5, 0.25)).r); }"
    )

    def low_quarter(vflip: str) -> int:
        image = {"name": "Image", "type": "image", "code": code, "outputs": [],
                 "inputs": [{"ctype": "texture", "id": "t", "channel": 0, "src": "/media/a/tb.png",
                             "sampler": {"filter": "nearest", "wrap": "clamp", "vflip": vflip}}]}  # fmt: skip
        out = tmp_path / "o.npy"
        assert (
            main(
                [
                    "render",
                    str(_export(tmp_path, passes={3: image})),
                    "--size",
                    "1",
                    "-q",
                    "-o",
                    str(out),
                ]
            )
            == 0
        )
        return int(np.load(out)[0, 0, 0])

    assert low_quarter("true") == 0  # y = 0.25 is the lower half: the picture's black bottom row
    assert low_quarter("false") == 255  # y = 0 is the picture's top row: white
