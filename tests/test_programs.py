"""Programs as people link them (issue 25, item 5): check groups files the way render links
them, library files beside a stage's main, two-word section headers, _tc/_te/_geo names, a
stage-less vertex shader without gl_Position, v_/f_ uniform prefixes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from glslkit.cli import main
from glslkit.geometry._conventions import role_of
from glslkit.source import guess_stage, programs, stage_of_file

VS = """#version 330 core
layout (location = 0) in vec3 aPos;
layout (location = 2) in vec2 aTexCoords;
out vec2 TexCoords;
void main() { TexCoords = aTexCoords; gl_Position = vec4(aPos, 1.0); }
"""
GEOMETRY_VS = """#version 330 core
layout (location = 0) in vec3 aPos;
out vec3 TexCoords;
void main() { TexCoords = aPos; gl_Position = vec4(aPos, 1.0); }
"""
FS = """#version 330 core
in vec2 TexCoords;
out vec4 FragColor;
void main() { FragColor = vec4(TexCoords, 0.0, 1.0); }
"""


def _write(tmp: Path, **files: str) -> dict[str, str]:
    out = {}
    for name, text in files.items():
        path = tmp / name.replace("__", ".")
        path.write_text(text)
        out[name] = str(path)
    return out


def test_check_links_the_files_render_links_and_splits_only_several_mains(tmp_path, capsys):
    f = _write(tmp_path, **{"9__ssao__vs": VS, "9__ssao__fs": FS, "9__ssao_blur__fs": FS,
                            "9__ssao_geometry__vs": GEOMETRY_VS, "9__ssao_geometry__fs": FS})  # fmt: skip
    # one vertex and one fragment file are one program, as render links them, whatever
    # their names: a geometry-pass vertex shader's TexCoords is not the blur's
    assert main(["check", f["9__ssao_geometry__vs"], f["9__ssao_blur__fs"]]) == 1
    err = capsys.readouterr().err
    assert "TexCoords" in err
    assert main(["render", f["9__ssao_geometry__vs"], f["9__ssao_blur__fs"],
                 "-o", str(tmp_path / "x.png")]) == 1  # fmt: skip
    # the whole chapter: each main of a stage with several starts a program; the blur takes
    # the vertex shader whose stem starts its own
    capsys.readouterr()
    assert main(["check", *f.values()]) == 1  # the geometry pair: vec3 TexCoords to a vec2
    out = capsys.readouterr().out
    assert f"ok  {f['9__ssao__vs']} + {f['9__ssao__fs']}" in out
    assert f"ok  {f['9__ssao__vs']} + {f['9__ssao_blur__fs']}" in out
    groups = programs(list(f.values()))
    assert [f["9__ssao_geometry__vs"], f["9__ssao_geometry__fs"]] in groups
    assert len(groups) == 3


def test_programs_keep_effect_files_alone_and_libraries_with_every_program(tmp_path):
    f = _write(tmp_path, a__vert=VS, a__frag=FS, b__frag=FS, lib__frag="vec4 tint() { return vec4(1.0); }\n",
               fx__glsl="-- Vertex\nvoid main(){}\n-- Fragment\nvoid main(){}\n")  # fmt: skip
    got = programs([f["fx__glsl"], f["a__vert"], f["lib__frag"], f["a__frag"]])
    assert got == [[f["fx__glsl"]], [f["a__vert"], f["lib__frag"], f["a__frag"]]]
    got = programs([f["a__vert"], f["a__frag"], f["b__frag"], f["lib__frag"]])
    assert got == [
        [f["a__vert"], f["a__frag"], f["lib__frag"]],
        [f["a__vert"], f["b__frag"], f["lib__frag"]],
    ]
    # --stage names a stage for a file whose name does not
    f2 = _write(tmp_path, one__txt=VS, two__txt=FS)
    assert programs(list(f2.values()), {f2["one__txt"]: "vert", f2["two__txt"]: "frag"}) == [
        list(f2.values())
    ]


def test_a_stage_from_a_main_file_and_a_library_file(tmp_path, capsys):
    f = _write(
        tmp_path,
        quad__vert=VS,
        lib__frag="#version 330 core\nvec4 tint(vec2 uv) { return vec4(uv.yx, 0.25, 1.0); }\n",
        main__frag=(
            "#version 330 core\nvec4 tint(vec2 uv);\nin vec2 TexCoords;\nout vec4 FragColor;\n"
            "void main() { FragColor = tint(TexCoords); }\n"
        ),
    )
    out = tmp_path / "c.npy"
    args = [
        f["quad__vert"],
        f["lib__frag"],
        f["main__frag"],
        "--mesh",
        "fullscreen",
        "--size",
        "8x8",
    ]
    assert main(["render", *args, "-o", str(tmp_path / "o.png"), "--out", f"FragColor={out}"]) == 0
    got = np.load(out)  # GL order: got[y, x]
    # the full-screen triangle's texcoords run 0..1 over the target: pixel centres
    centres = (np.arange(8) + 0.5) / 8
    np.testing.assert_allclose(got[:, :, 0], np.tile(centres[:, None], (1, 8)), atol=1e-5)
    np.testing.assert_allclose(got[:, :, 1], np.tile(centres[None, :], (8, 1)), atol=1e-5)
    capsys.readouterr()
    assert main(["check", *args[:3]]) == 0
    assert f"{f['lib__frag']} + {f['main__frag']}" in capsys.readouterr().out
    # a library error is reported in the library's own file and line
    Path(f["lib__frag"]).write_text("#version 330 core\nvec4 tint(vec2 uv) { return undefined; }\n")
    assert main(["check", *args[:3]]) == 1
    assert f"{f['lib__frag']}:2:" in capsys.readouterr().err


def test_two_files_of_one_stage_with_main_are_an_error_that_says_what_to_do(tmp_path, capsys):
    f = _write(tmp_path, a__vert=VS, a__frag=FS, b__frag=FS)
    assert main(["render", *f.values(), "-o", str(tmp_path / "o.png")]) == 1
    err = capsys.readouterr().err
    assert f["b__frag"] in err and "a second fragment shader with main()" in err
    assert "glslkit check" in err
    lib = _write(tmp_path, l1__frag="vec4 f();\n", l2__frag="vec4 g();\n")
    assert main(["check", f["a__vert"], *lib.values()]) == 1
    assert "none has main()" in capsys.readouterr().err


def test_check_takes_stage_for_files_of_several_programs(tmp_path, capsys):
    f = _write(tmp_path, a__txt=VS, a2__txt=FS, b__vert=VS, b__frag=FS, c__vert=GEOMETRY_VS)
    assert main(["check", f["a__txt"], f["a2__txt"], f["b__vert"], f["b__frag"],
                 "--stage", f"{f['a__txt']}=vert", "--stage", f"{f['a2__txt']}=frag"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert f"ok  {f['b__vert']} + {f['b__frag']}" in out
    assert main(["check", f["b__vert"], "--stage", f"{f['a__txt']}=vert"]) == 2
    assert "not one of the files given" in capsys.readouterr().err


@pytest.mark.parametrize(
    "header",
    [
        "-- vertex shader|-- fragment shader",
        "-- Vertex Shader|-- Fragment Shader",
        "-- Vertex|--  Fragment  Shader",
    ],  # fmt: skip
)
def test_two_word_section_headers(tmp_path, header):
    vertex, fragment = header.split("|")
    fx = tmp_path / "fx.glsl"
    fx.write_text(
        f"{vertex}\n#version 330 core\nlayout(location = 0) in vec3 position;\n"
        "void main() { gl_Position = vec4(position, 1.0); }\n"
        f"{fragment}\n#version 330 core\nout vec4 color;\nvoid main() {{ color = vec4(0.25, 0.5, 1.0, 1.0); }}\n"
    )
    out = tmp_path / "c.npy"
    assert main(["render", str(fx), "--mesh", "fullscreen", "--size", "4x4",
                 "-o", str(tmp_path / "o.png"), "--out", f"color={out}"]) == 0  # fmt: skip
    np.testing.assert_allclose(np.load(out)[..., :3], np.broadcast_to([0.25, 0.5, 1.0], (4, 4, 3)))


def test_a_two_word_line_that_names_no_stage_is_not_a_header(tmp_path, capsys):
    fx = tmp_path / "fx.glsl"
    fx.write_text("-- Vertex\nvoid main() { gl_Position = vec4(0.0); }\n-- not a stage\n")
    assert main(["check", str(fx)]) == 1
    assert "unknown stage" not in capsys.readouterr().err  # the driver's error on that line


def test_short_stage_names():
    assert stage_of_file("terrain_tc.glsl") == "tess_control"
    assert stage_of_file("terrain_te.glsl") == "tess_eval"
    assert stage_of_file("explode_geo.glsl") == "geometry"
    assert stage_of_file("shader.geo") == "geometry"
    assert stage_of_file("te.glsl") is None  # a stage word alone is a stage only from 4 letters


def test_a_vertex_shader_that_writes_no_gl_position_is_guessed_a_vertex_shader():
    feedback = """#version 330
in vec2 in_pos;
in vec2 in_vel;
out vec2 out_pos;
out vec2 out_vel;
uniform float dt;
void main() { out_pos = in_pos + in_vel * dt; out_vel = in_vel; }
"""
    assert guess_stage(feedback) == "vertex"
    assert guess_stage("#version 330\nlayout(location=0) in vec3 aPos;\nout float r;\n"
                       "void main() { r = length(aPos); }\n") == "vertex"  # fmt: skip
    for fragment in (
        "in vec2 uv; out vec4 color; uniform sampler2D t; void main() { color = texture(t, uv); }",
        "in vec3 normal; out vec4 FragColor; void main() { FragColor = vec4(normal, 1.0); }",
        "in vec2 uv; layout(location = 0) out vec3 gPosition; layout(location = 1) out vec4 gAlbedo;\n"
        "uniform sampler2D t; void main() { gPosition = vec3(uv, 0.0); gAlbedo = texture(t, uv); }",
    ):
        assert guess_stage(fragment) == "fragment", fragment


def test_stage_prefixed_uniforms_get_their_roles():
    assert role_of("v_projection", "mat4") == "projection"
    assert role_of("f_time", "float") == "time"
    assert role_of("v_matrix", "mat4") == "view"  # the whole name first
    assert role_of("f_time", "mat4") is None
