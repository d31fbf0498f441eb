"""What a user sees and touches: values read back as GL holds them, messages, quiet mode."""

from __future__ import annotations

import numpy as np
import pytest

import glslkit as gk

VALUES = """#version 330 core
-- Vertex
void main() { gl_Position = vec4(0.0); }
-- Fragment
uniform float gain;
uniform int count;
uniform vec3 tint;
uniform mat2 m;
uniform sampler2D tex;
out vec4 c;
void main() { c = texture(tex, vec2(0.5)) * gain * float(count) + vec4(tint, m[0][1]); }
"""


def test_a_uniform_reads_back_what_gl_holds(gpu):
    with gpu.effect(source=VALUES) as fx, gpu.texture((1, 1), "rgba8") as tex:
        fx["gain"] = 1  # an int for a float uniform
        fx["count"] = 3
        fx["tint"] = np.array([0.5, 0.25, 2])
        fx["m"] = [1, 2, 3, 4]
        fx["tex"] = tex
        assert fx["gain"] == 1.0 and isinstance(fx["gain"], float)
        assert fx["count"] == 3 and isinstance(fx["count"], int)
        assert fx["tint"] == pytest.approx((0.5, 0.25, 2.0))
        assert fx["m"] == pytest.approx((1.0, 2.0, 3.0, 4.0))  # flat, column-major
        assert fx["tex"] is tex
        with pytest.raises(gk.UniformError, match="gian|gain"):
            fx["gian"]


TOY = "void mainImage(out vec4 o, in vec2 f) { o = vec4(f / iResolution.xy, 0.0, 1.0); }\n"


def test_quiet_keeps_results_and_errors_and_drops_notes(gpu, tmp_path, capsys):
    from glslkit.cli import main

    toy = tmp_path / "toy.glsl"
    toy.write_text(TOY)
    out = tmp_path / "o.png"
    assert main(["render", str(toy), "--size", "8", "-o", str(out)]) == 0
    loud = capsys.readouterr()
    assert "note: " in loud.err and "Shadertoy" in loud.err
    assert "(8x8, 1 primitive, " in loud.out  # one, not "1 primitives"
    assert main(["render", str(toy), "--size", "8", "-q", "-o", str(out)]) == 0
    quiet = capsys.readouterr()
    assert quiet.err == "" and "wrote" in quiet.out
    toy.write_text(TOY.replace("f / iResolution", "f / iResolutionn"))
    assert main(["render", str(toy), "-q", "-o", str(out)]) == 1
    assert "iResolutionn" in capsys.readouterr().err  # errors still say what is wrong
