"""Hardening, third round (issue 26): each defect found by an attacker, through the CLI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from glslkit.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SOLID = """-- Vertex
in vec3 in_Position; uniform mat4 mvp;
void main() { gl_Position = mvp * vec4(in_Position, 1.0); }
-- Fragment
out vec4 c; void main() { c = vec4(1.0); }
"""


def test_an_empty_effect_says_so(gpu, tmp_path, capsys):
    for name, text in (
        ("empty.glsl", ""),
        ("blank.frag", "\n\n  \n"),
        ("said.frag", "// nothing\n"),
    ):
        f = tmp_path / name
        f.write_text(text)
        for verb, extra in (("render", ["-o", str(tmp_path / "x.png")]),
                            ("capture", ["-o", str(tmp_path / "x.ply")]), ("debug", []),
                            ("dispatch", ["--out", f"x={tmp_path / 'x.npy'}"]), ("check", [])):  # fmt: skip
            assert main([verb, str(f), *extra]) == 1
            err = capsys.readouterr().err
            assert f"{name}: error: empty, no shader code" in err, (verb, err)
            assert "#version 400 core" not in err and "syntax error" not in err


def test_messages_name_the_file_and_the_fix(gpu, tmp_path, capsys):
    assert main(["layout", str(EXAMPLES / "blocks.glsl"), "--std430", "--verify"]) == 1
    err = capsys.readouterr().err
    assert (
        "blocks.glsl:10: error: uniform block 'Scene' cannot be std430" in err
        and "<glslkit>" not in err
    )
    assert main(["demo", "life", "-o", "/proc/no/such/place", "--steps", "1", "--size", "8"]) == 1
    assert "/proc/no/such/place: error: cannot make the output folder" in capsys.readouterr().err
    (tmp_path / "g.gltf").write_text("garbage")
    fx = tmp_path / "solid.glsl"
    fx.write_text(SOLID)
    assert (
        main(["render", str(fx), "--mesh", str(tmp_path / "g.gltf"), "-o", str(tmp_path / "x.png")])
        == 1
    )
    err = capsys.readouterr().err
    assert "g.gltf: error: cannot read mesh: not a valid GLTF file" in err
    assert main(["demo", "life", "--pattern", "/dev/zero", "--steps", "1", "--size", "8",
                 "-o", str(tmp_path / "life")]) == 1  # fmt: skip
    assert "/dev/zero: error: is a device" in capsys.readouterr().err
    (tmp_path / "t.txt").write_text("hello")
    tex = tmp_path / "t.frag"
    tex.write_text(
        "uniform sampler2D tex; out vec4 c; void main() { c = texture(tex, vec2(0.5)); }\n"
    )
    assert (
        main(
            [
                "render",
                str(tex),
                "--texture",
                f"tex={tmp_path / 't.txt'}",
                "-o",
                str(tmp_path / "x.png"),
            ]
        )
        == 1
    )
    err = capsys.readouterr().err
    assert "not an image file glslkit can read" in err and "BytesIO" not in err
    assert main(["bench", "draw", "--plot", str(tmp_path / "p.png")]) == 2
    assert "bench draw has no plot" in capsys.readouterr().err


def test_a_tiny_up_vector_still_frames_the_mesh(gpu, tmp_path):
    fx = tmp_path / "solid.glsl"
    fx.write_text(SOLID)
    out = {}
    for name, up in (("tiny", "0,1e-300,0"), ("plain", "y")):
        out[name] = tmp_path / f"{name}.png"
        assert (
            main(
                [
                    "render",
                    str(fx),
                    "--mesh",
                    "cube",
                    "--size",
                    "32",
                    "--up",
                    up,
                    "-o",
                    str(out[name]),
                ]
            )
            == 0
        )
    tiny, plain = (np.asarray(Image.open(out[k])) for k in ("tiny", "plain"))
    assert (tiny[..., 0] > 0).sum() > 50 and np.array_equal(tiny, plain)
