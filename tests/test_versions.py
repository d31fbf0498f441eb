"""Versions and built-ins (issue 25, item 6): every desktop #version the driver compiles,
a stage its version lacks named before the driver, the "no #version" note also on failure,
compute without #version defaulting to 4.30, a redeclared gl_FragCoord, printf and probes in
a #version 330 geometry shader."""

from __future__ import annotations

import numpy as np
import pytest

from glslkit.cli import main
from glslkit.source import parse_effect

SECTIONS = """-- Vertex
#version {v}
in vec3 position;
out vec3 colour;
void main() {{ colour = position * 0.5 + 0.5; gl_Position = vec4(position, 1.0); }}
-- Fragment
#version {v}
in vec3 colour;
out vec4 fragColor;
void main() {{ fragColor = vec4(colour, 1.0); }}
"""


@pytest.mark.parametrize("version", ["140", "150", "150 core", "330", "330 core", "410 core"])
def test_core_versions_render_alike(tmp_path, version):
    fx = tmp_path / "fx.glsl"
    fx.write_text(SECTIONS.format(v=version))
    out = tmp_path / "c.npy"
    assert main(["render", str(fx), "--mesh", "fullscreen", "--size", "8", "-o", str(tmp_path / "o.png"),
                 "--out", f"fragColor={out}"]) == 0  # fmt: skip
    got = np.load(out)
    centres = (np.arange(8) + 0.5) / 8
    np.testing.assert_allclose(got[::-1, :, 0], np.tile(centres, (8, 1)), atol=1e-5)


def test_legacy_glsl_renders_with_a_note(tmp_path, capsys):
    fx = tmp_path / "old.frag"
    fx.write_text(
        "#version 120\nuniform vec3 tint;\nvoid main() { gl_FragColor = vec4(tint, 1.0); }\n"
    )
    out = tmp_path / "o.npy"
    tint = "tint=0.25,0.75,1"  # no .5 ties: drivers round those either way
    assert main(["render", str(fx), "--size", "4", "--set", tint, "-o", str(out)]) == 0
    want = np.round(np.array([0.25, 0.75, 1.0]) * 255)  # gl_FragColor into the rgba8 target
    np.testing.assert_array_equal(np.load(out)[..., :3], np.broadcast_to(want, (4, 4, 3)))
    assert "#version 120 is GLSL from before core profiles" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "-- Vertex\n#version 140\nvoid main() { gl_Position = vec4(0.0); }\n"
            "-- Geometry\n#version 140\nlayout(points) in;\nlayout(points, max_vertices = 1) out;\n"
            "void main() { EmitVertex(); }\n",
            "geometry shaders came in GLSL 1.50",
        ),
        (
            "-- Vertex\n#version 330\nvoid main() { gl_Position = vec4(0.0); }\n"
            "-- TessEval\n#version 330\nlayout(triangles) in;\nvoid main() { gl_Position = vec4(0.0); }\n",
            "tessellation evaluation shaders came in GLSL 4.00",
        ),
        ("#version 200\nvoid main() {}\n", "does not exist"),
    ],  # fmt: skip
)
def test_a_stage_its_version_lacks_is_named_with_its_line(text, message):
    with pytest.raises(Exception, match=message):
        parse_effect(text, "fx.glsl")


def test_a_tessellation_stage_in_330_with_the_extension_is_fine(gpu):
    src = parse_effect(
        "-- Vertex\n#version 330\nvoid main() { gl_Position = vec4(0.0); }\n"
        "-- TessEval\n#version 330\n#extension GL_ARB_tessellation_shader : require\n"
        "layout(triangles) in;\nvoid main() { gl_Position = vec4(0.0); }\n",
        "fx.glsl",
    )
    assert "tess_eval" in src.stages


def test_a_compute_shader_without_version_defaults_to_430(tmp_path, capsys):
    fx = tmp_path / "c.comp"
    fx.write_text("layout(local_size_x = 1) in;\nvoid main() {}\n")
    assert main(["check", str(fx)]) == 0
    err = capsys.readouterr().err
    assert "using #version 430 core" in err and "require" not in err


def test_the_no_version_note_comes_with_a_failure_too(tmp_path, capsys):
    fx = tmp_path / "bad.frag"
    fx.write_text("out vec4 c;\nvoid main() { c = vec4(missing); }\n")
    assert main(["check", str(fx)]) == 1
    err = capsys.readouterr().err
    assert f"{fx}:2:" in err and "note: no #version; using #version 400 core" in err


def test_a_fragment_only_file_that_redeclares_gl_fragcoord(tmp_path):
    fx = tmp_path / "coord.frag"
    fx.write_text(
        "#version 150 core\nlayout(origin_upper_left) in vec4 gl_FragCoord;\nout vec4 c;\n"
        "void main() { c = vec4(gl_FragCoord.xy / 4.0, 0.0, 1.0); }\n"
    )
    out = tmp_path / "c.npy"
    assert (
        main(["render", str(fx), "--size", "4", "-o", str(tmp_path / "o.png"), "--out", f"c={out}"])
        == 0
    )
    got = np.load(out)  # GL order (row 0 is the bottom); origin_upper_left counts y from the top
    centres = (np.arange(4) + 0.5) / 4
    np.testing.assert_allclose(got[::-1, :, 1], np.tile(centres[:, None], (1, 4)), atol=1e-6)


GS330 = """-- Vertex
#version 330 core
layout (location = 0) in vec3 aPos;
out VS_OUT { vec3 normal; } vs_out;
void main() { vs_out.normal = vec3(0.0, 0.0, 1.0); gl_Position = vec4(aPos, 1.0); }
-- Geometry
#version 330 core
layout (triangles) in;
layout (line_strip, max_vertices = 6) out;
in VS_OUT { vec3 normal; } gs_in[];
void spike(int i) {
    gl_Position = gl_in[i].gl_Position;
    EmitVertex();
    vec4 tip = gl_in[i].gl_Position + vec4(gs_in[i].normal, 0.0) * 0.5;
    gl_Position = tip;
    EmitVertex();
    EndPrimitive();
}
void main() { spike(0); spike(1); spike(2); printf("first %v4f", gl_in[0].gl_Position); }
-- Fragment
#version 330 core
out vec4 FragColor;
void main() { FragColor = vec4(1.0); }
"""


def test_printf_and_probes_in_a_330_geometry_shader(tmp_path, capsys):
    fx = tmp_path / "gs.glsl"
    fx.write_text(GS330)
    assert (
        main(
            [
                "debug",
                str(fx),
                "--mesh",
                "fullscreen",
                "--size",
                "8",
                "--probe",
                f"{fx.name}:15:tip",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    # the full-screen triangle (-1,-1) (3,-1) (-1,3): each tip is its corner plus 0.5 in z
    for corner in ("(-1, -1, 0.5, 1)", "(3, -1, 0.5, 1)", "(-1, 3, 0.5, 1)"):
        assert f"tip = {corner}" in out
    assert "first (-1.000000, -1.000000, 0.000000, 1.000000)" in out and "invocation 0" in out
