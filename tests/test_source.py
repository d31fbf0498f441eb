"""Effect files without GL: styles, #version, #include, source maps, log rewriting."""

from __future__ import annotations

from pathlib import Path

import pytest

from glslkit.errors import EffectError
from glslkit.source import load_effect, parse_effect, parse_log

SECTIONS = """\
uniform float k;
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position * k, 1); }
-- Fragment
out vec4 c;
void main() { c = vec4(k); }
"""


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    p = tmp_path / name
    p.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


def test_sections_share_the_preamble_and_inject_version(tmp_path):
    fx = load_effect(_write(tmp_path, "a.glsl", SECTIONS))
    assert fx.style == "sections"
    assert list(fx.stages) == ["vertex", "fragment"]
    for stage in fx.stages.values():
        assert stage.text.startswith("#version 400 core\n")
        assert "uniform float k;" in stage.text
    assert "in_Position" not in fx.stages["fragment"].text
    assert any("no #version" in n and "1.10" in n for n in fx.notes)


def test_section_names_are_case_insensitive_with_aliases():
    fx = parse_effect(
        "-- VERTEX\nvoid main(){}\n-- tesscontrol\nlayout(vertices=3) out; void main(){}\n-- TessEval\nlayout(triangles) in; void main(){}\n-- fragment\nvoid main(){}\n"
    )
    assert list(fx.stages) == ["vertex", "tess_control", "tess_eval", "fragment"]


def test_version_is_kept_and_lines_map_back():
    fx = parse_effect(
        "#version 430 core\n-- Vertex\nvoid main() {}\n-- Fragment\nout vec4 c;\nvoid main() {}\n",
        "x.glsl",
    )
    frag = fx.stages["fragment"]
    assert frag.text.startswith("#version 430 core\n")
    assert fx.notes == ()
    # line 6 of x.glsl is "void main() {}" in the fragment section; no #line is written
    assert "#line" not in frag.text
    n = frag.text.splitlines().index("void main() {}", 3) + 1
    assert frag.locate(n) == ("x.glsl", 6, "void main() {}")


def test_guard_style_defines_one_stage_each_and_keeps_shared_text():
    src = "#version 400 core\nuniform float r;\n#ifdef _VERTEX_\nvoid main(){}\n#endif\n#ifdef _FRAGMENT_\nout vec4 c; void main(){ c = vec4(r); }\n#endif\n"
    fx = parse_effect(src)
    assert fx.style == "guards"
    assert list(fx.stages) == ["vertex", "fragment"]
    assert "#define _VERTEX_ 1" in fx.stages["vertex"].text
    assert "#define _FRAGMENT_" not in fx.stages["vertex"].text
    assert "uniform float r;" in fx.stages["fragment"].text


def test_shader_macro_spelling_is_accepted():
    fx = parse_effect(
        "#if defined(VERTEX_SHADER)\nvoid main(){}\n#elif defined(FRAGMENT_SHADER)\nvoid main(){}\n#endif\n"
    )
    assert list(fx.stages) == ["vertex", "fragment"]


def test_compatibility_profile_is_refused_with_a_reason():
    with pytest.raises(EffectError, match="core") as info:
        parse_effect("#version 400 compatibility\n-- Vertex\nvoid main(){}\n", "c.glsl")
    assert info.value.line == 1
    assert "c.glsl:1" in str(info.value)


def test_one_file_per_stage(tmp_path):
    v = _write(tmp_path, "s.vert", "#version 410 core\nvoid main(){}\n")
    f = _write(tmp_path, "s.frag", "#version 410 core\nout vec4 c; void main(){ c = vec4(1); }\n")
    fx = load_effect([v, f])
    assert fx.style == "files"
    assert list(fx.stages) == ["vertex", "fragment"]


def test_include_is_expanded_and_every_line_maps_to_its_file(tmp_path):
    _write(tmp_path, "lib/util.glsl", "// util\nfloat twice(float x) { return 2.0 * x; }\n")
    main = _write(
        tmp_path,
        "main.glsl",
        '#include "lib/util.glsl"\n-- Vertex\nvoid main() { gl_Position = vec4(twice(1.0)); }\n',
    )
    fx = load_effect(main)
    vs = fx.stages["vertex"]
    assert "float twice" in vs.text and "#line" not in vs.text
    lines = vs.text.splitlines()
    n = lines.index("float twice(float x) { return 2.0 * x; }") + 1
    path, line, text = vs.locate(n)
    assert path.endswith("util.glsl") and line == 2 and text.startswith("float twice")
    # the line after the included text is main.glsl's own line 3
    assert vs.locate(n + 1)[0].endswith("main.glsl") and vs.locate(n + 1)[1] == 3
    assert [p.endswith(("main.glsl", "util.glsl")) for p in fx.paths] == [True, True]


def test_include_search_path(tmp_path):
    _write(tmp_path, "shared/common.glsl", "const float PI = 3.14159;\n")
    main = _write(tmp_path, "fx/main.glsl", '#include "common.glsl"\n-- Vertex\nvoid main(){}\n')
    with pytest.raises(EffectError, match="no such file"):
        load_effect(main)
    fx = load_effect(main, include_path=[tmp_path / "shared"])
    assert "PI" in fx.stages["vertex"].text


def test_include_cycle_prints_the_chain(tmp_path):
    _write(tmp_path, "a.glsl", '#include "b.glsl"\n')
    _write(tmp_path, "b.glsl", '#include "a.glsl"\n')
    main = _write(tmp_path, "main.glsl", '#include "a.glsl"\n-- Vertex\nvoid main(){}\n')
    with pytest.raises(EffectError, match="cycle") as info:
        load_effect(main)
    assert "a.glsl -> " in str(info.value) and "b.glsl -> " in str(info.value)


def test_include_outside_the_roots_is_refused(tmp_path):
    _write(tmp_path, "secret.glsl", "float s;\n")
    main = _write(tmp_path, "fx/main.glsl", '#include "../secret.glsl"\n-- Vertex\nvoid main(){}\n')
    with pytest.raises(EffectError, match="outside the allowed roots") as info:
        load_effect(main)
    assert info.value.line == 1


def test_include_inside_a_comment_is_ignored():
    fx = parse_effect(
        '/* #include "nope.glsl" */\n// #include "nope.glsl"\n-- Vertex\nvoid main(){}\n'
    )
    assert "vertex" in fx.stages


def test_pragma_once(tmp_path):
    _write(tmp_path, "once.glsl", "#pragma once\nfloat one() { return 1.0; }\n")
    main = _write(
        tmp_path, "m.glsl", '#include "once.glsl"\n#include "once.glsl"\n-- Vertex\nvoid main(){}\n'
    )
    assert load_effect(main).stages["vertex"].text.count("float one()") == 1


def test_defines_from_the_command_line_come_after_version():
    fx = parse_effect(
        "#version 450 core\n-- Vertex\nvoid main(){}\n", defines={"N": "4", "FLAG": None}
    )
    head = fx.stages["vertex"].text.splitlines()[:3]
    assert head == ["#version 450 core", "#define N 4", "#define FLAG"]


@pytest.mark.parametrize(
    ("text", "match", "line"),
    [
        ("-- Vertex\nvoid main(){}\n-- Pixelz\nvoid main(){}\n", "unknown stage '-- Pixelz'", 3),
        ("-- Vertex\nvoid main(){}\n#endif\n", "#endif without a matching", 3),
        ("#ifdef _VERTEX_\nvoid main(){}\n", "never closed", 1),
        ("-- Vertex\nvoid main(){}\n-- Vertex\nvoid main(){}\n", "second", 3),
        ("-- Geometry\nvoid main(){}\n", "no vertex shader", None),
        (
            "-- Vertex\nvoid main(){}\n-- Compute\nvoid main(){}\n",
            "compute shader cannot share",
            None,
        ),
        ("#version 200\n-- Vertex\nvoid main(){}\n", "does not exist", 1),
    ],
)
def test_malformed_effects_give_clear_errors(text, match, line):
    with pytest.raises(EffectError, match=match) as info:
        parse_effect(text, "bad.glsl")
    assert info.value.line == line
    assert str(info.value).startswith("bad.glsl")


def test_non_utf8_bytes_name_the_line(tmp_path):
    p = _write(tmp_path, "latin.glsl", b"-- Vertex\n// caf\xe9\nvoid main(){}\n")
    with pytest.raises(EffectError, match="not UTF-8") as info:
        load_effect(p)
    assert info.value.line == 2


def test_missing_file():
    with pytest.raises(EffectError, match="file not found"):
        load_effect("definitely/not/here.glsl")


# -- log rewriting ------------------------------------------------------------

INCLUDED = (
    "\n".join(f"// line {i}" for i in range(1, 7))
    + "\nfloat broken() { return undefined_thing; }\n"
)


def _planted(tmp_path: Path):
    _write(tmp_path, "inc.glsl", INCLUDED)
    main = _write(
        tmp_path, "main.glsl", '#version 400 core\n#include "inc.glsl"\n-- Vertex\nvoid main(){}\n'
    )
    vs = load_effect(main).stages["vertex"]
    broken = vs.text.splitlines().index("float broken() { return undefined_thing; }") + 1
    return vs, broken


def test_mesa_log_maps_into_the_included_file(tmp_path):
    vs, n = _planted(tmp_path)
    # Mesa's format: source string 0 (glslkit sends one) and the compiled line number
    log = f"0:{n}(26): error: `undefined_thing' undeclared\n0:{n}(19): error: return value of type error\n"
    diags = parse_log(log, vs)
    assert [(d.path.endswith("inc.glsl"), d.line, d.column) for d in diags] == [
        (True, 7, 26),
        (True, 7, 19),
    ]
    text = diags[0].format()
    assert "inc.glsl:7:26: error: `undefined_thing' undeclared" in text
    assert "float broken() { return undefined_thing; }" in text
    caret_line = text.splitlines()[-1]
    assert caret_line.index("^") - caret_line.index("|") - 2 == 25


def test_nvidia_log_maps_the_same_way(tmp_path):
    vs, n = _planted(tmp_path)
    main_line = next(
        i for i in range(1, 40) if vs.locate(i)[0].endswith("main.glsl") and vs.locate(i)[1] == 4
    )
    log = f'0({n}) : error C1008: undefined variable "undefined_thing"\n0({main_line}) : warning C7050: "x" might be used before being initialized\n'
    diags = parse_log(log, vs)
    assert (
        diags[0].path.endswith("inc.glsl") and diags[0].line == 7 and diags[0].severity == "error"
    )
    assert "C1008" in diags[0].message
    # NVIDIA gives no column; the name it quotes stands once in the line, so that is the column
    assert diags[0].column == diags[0].source_line.index("undefined_thing") + 1 == 25
    assert (
        diags[1].path.endswith("main.glsl")
        and diags[1].line == 4
        and diags[1].severity == "warning"
    )


def test_amd_intel_log_format(tmp_path):
    vs, n = _planted(tmp_path)
    diags = parse_log(
        f"ERROR: 0:{n}: 'undefined_thing' : undeclared identifier\nERROR: 1 compilation errors.\n",
        vs,
    )
    assert diags[0].path.endswith("inc.glsl") and diags[0].line == 7
    assert diags[0].column == 25  # the quoted name, found once in the line
    assert len(diags) == 1  # the summary line is not an error of its own


@pytest.mark.parametrize("where", ["0(0) :", "0(999) :", "(0) :"])
def test_an_nvidia_error_at_the_end_of_the_file_is_on_the_users_last_line(where):
    """NVIDIA put `unexpected $end ... at token "<EOF>"` on no line of the text (seen on an
    H200, 580.178.04): the end of the file is the user's last line, not glslkit's."""
    fx = parse_effect("#version 330 core\nout vec4 o;\nvoid main() { o = vec4(1)", "nl.frag")
    vs = fx.stages["fragment"]
    log = f'{where} error C0000: syntax error, unexpected $end, expecting ";" at token "<EOF>"'
    d = parse_log(log, vs)[0]
    assert (d.path, d.line, d.source_line) == ("nl.frag", 3, "void main() { o = vec4(1)")
    other = parse_log(f'{where} error C1008: undefined variable "x"', vs)[0]
    assert other.path != "nl.frag"  # only the end of the file moves


def test_an_nvidia_eof_inside_comment_is_shown_where_the_comment_opens():
    """NVIDIA says `EOF inside comment (C0151)` on the line of the `/*` without a column (seen on
    an H200, 580.178.04); Mesa says `unterminated comment` at the end. Both point at the `/*`."""
    src = "#version 430 core\nout vec4 o;\nfloat k = 1.0; /* never closed\nvoid main() { o = vec4(k); }\n"
    vs = parse_effect(src, "u.frag").stages["fragment"]
    last = len(vs.line_map)
    for log in (f"0({last}) : error C0151: EOF inside comment",
                f"0:{last}(1): error: unterminated comment"):  # fmt: skip
        d = parse_log(log, vs)[0]
        assert (d.path, d.line, d.column) == ("u.frag", 3, 16), (log, d)
        assert "never closed with */" in d.message


def test_injected_lines_are_named_as_glslkits(tmp_path):
    fx = parse_effect("-- Vertex\nvoid main(){}\n", defines={"BAD": "1 +"})
    diags = parse_log("0:2(1): error: syntax error", fx.stages["vertex"])
    assert diags[0].path == "<glslkit>"
    assert diags[0].source_line == "#define BAD 1 +"


def test_nvidia_link_logs_are_placed_by_their_stage_part():
    """NVIDIA's link log heads each stage's messages ("Fragment info") and numbers lines in
    that stage's text; an undefined function is its whole prototype, a stage without main()
    is "no program defined". (Log lines as NVIDIA's driver writes them.)"""
    from glslkit.source._decls import EffectDeclarations
    from glslkit.source._log import parse_link_log

    fx = parse_effect(
        "#version 330 core\n-- Vertex\nin vec3 p;\nvoid main() { gl_Position = vec4(p, 1.0); }\n"
        "-- Fragment\nvec4 shade(float k);\nout vec4 c;\nvoid main() {\n    c = shade(0.5);\n}\n",
        "calls.glsl",
    )
    fs = fx.stages["fragment"]
    n = next(i for i in range(1, 60) if fs.locate(i)[1] == 9)  # the call, in the compiled text
    log = (f'Fragment info\n-------------\n0({n}) : error C3002: call to undefined function '
           f'"vec4 shade(float);"\n')  # fmt: skip
    d = parse_link_log(log, fx.stages, EffectDeclarations.of(fx))[0]
    assert (d.path, d.line, d.stage) == ("calls.glsl", 9, "fragment shader")
    assert d.source_line.strip() == "c = shade(0.5);" and "C3002" in d.message
    # the same message with no line (an older driver): placed at the call by the name
    d = parse_link_log('error: call to undefined function "vec4 shade(float);"', fx.stages,
                       EffectDeclarations.of(fx))[0]  # fmt: skip
    assert (d.path, d.line) == ("calls.glsl", 9)
    d = parse_link_log("Fragment info\n-------------\n(0) : error C3001: no program defined\n",
                       fx.stages, EffectDeclarations.of(fx))[0]  # fmt: skip
    assert (d.path, d.stage, d.message) == (
        "calls.glsl",
        "fragment shader",
        "no program defined (C3001)",
    )


def test_a_tessellation_link_message_points_at_the_stage_it_names_last():
    """Both tessellation titles begin "tessellation": the stage named last ("... but
    tessellation evaluation shader input ...") is the one the message is about."""
    from glslkit.source._decls import EffectDeclarations
    from glslkit.source._log import parse_link_log

    fx = parse_effect(
        "#version 410 core\n-- Vertex\nvoid main() { gl_Position = vec4(0); }\n"
        "-- TessControl\nlayout(vertices = 3) out;\npatch out vec3 centre;\n"
        "void main() { centre = vec3(0); gl_TessLevelOuter[0] = 1.0; }\n"
        "-- TessEval\nlayout(triangles) in;\npatch in vec4 centre;\n"
        "void main() { gl_Position = centre; }\n"
        "-- Fragment\nout vec4 c;\nvoid main() { c = vec4(1); }\n",
        "t.glsl",
    )
    log = ("error: tessellation control shader output `centre' declared as type `vec3', but "
           "tessellation evaluation shader input declared as type `vec4'")  # fmt: skip
    d = parse_link_log(log, fx.stages, EffectDeclarations.of(fx))[0]
    assert (d.line, d.stage) == (10, "tessellation evaluation shader"), d
