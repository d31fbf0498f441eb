"""printf, probes, overdraw and invocation counts (glslkit debug), against numpy and the mesh."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import glslkit as gk
from glslkit.cli import main

FRAG = """
#version 430
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position.xy, 0.0, 1.0); }
-- Fragment
uniform float k = 0.37;
out vec4 colour;
void main() {
    float v = sin(gl_FragCoord.x * k) + 0.25 * gl_FragCoord.y;
    printf("v=%f at %v2.1f i=%d", v, gl_FragCoord.xy, int(gl_FragCoord.x) * 3);
    colour = vec4(fract(v), 0.0, 0.0, 1.0);
}
"""


def test_printf_at_pixels_equals_numpy(gpu):
    with gpu.effect(source=FRAG, debug=True) as fx, gpu.target((16, 12)) as t:
        for x, y in ((3, 5), (0, 0), (15, 11)):
            fx.debug_select(pixel=(x, y))
            t.draw(fx, gk.meshes.fullscreen())
            out = fx.debug_records()
            assert len(out) == 1 and out.dropped == 0
            r = out.records[0]
            assert r.stage == "fragment" and r.where["x"] == x + 0.5 and r.where["y"] == y + 0.5
            v, xy, i = r.values
            assert v == pytest.approx(
                np.sin(np.float32(x + 0.5) * np.float32(0.37)) + 0.25 * (y + 0.5), abs=1e-5
            )
            assert xy == (x + 0.5, y + 0.5) and i == 3 * x
            assert r.text == f"v={v:f} at ({x + 0.5:.1f}, {y + 0.5:.1f}) i={3 * x}"
            assert (r.path, r.line) == ("<string>", 11)


def test_printf_at_vertices_and_instances(gpu):
    src = """
-- Vertex
in vec3 in_Position;
uniform float scale = 2.5;
void main() {
    vec3 p = in_Position * scale;
    printf("p=%v3f", p);
    gl_Position = vec4(p, 1.0);
}
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
"""
    mesh = gk.meshes.cube()
    with gpu.effect(source=src, debug=True) as fx, gpu.target((8, 8)) as t:
        fx.debug_select(vertex=5)
        t.draw(fx, mesh, instances=3)
        out = fx.debug_records()
    # vertex 5 runs once per instance (a vertex cache may not share across instances)
    instances = sorted({r.where["instance"] for r in out.records})
    assert instances == [0, 1, 2]
    for r in out.records:
        assert r.where["vertex"] == 5
        np.testing.assert_allclose(r.values[0], mesh.positions[5] * 2.5, rtol=1e-6)


def test_printf_in_tessellation_evaluation(gpu):
    src = """
#version 410 core
-- Vertex
in vec3 in_Position;
out vec3 vp;
void main() { vp = in_Position; }
-- TessControl
layout(vertices = 4) out;
in vec3 vp[];
out vec3 tp[];
void main() {
    tp[gl_InvocationID] = vp[gl_InvocationID];
    gl_TessLevelInner[0] = gl_TessLevelInner[1] = 3.0;
    gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = gl_TessLevelOuter[3] = 2.0;
}
-- TessEval
layout(quads, equal_spacing, ccw) in;
in vec3 tp[];
void main() {
    vec3 a = mix(tp[0], tp[1], gl_TessCoord.x), b = mix(tp[3], tp[2], gl_TessCoord.x);
    vec3 p = mix(a, b, gl_TessCoord.y);
    printf("uv=%v2f p=%v3f", gl_TessCoord.xy, p);
    gl_Position = vec4(p, 1.0);
}
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
"""
    mesh = gk.meshes.quad_patch()
    corners = mesh.positions[mesh.indices[:4]] if mesh.indices is not None else mesh.positions[:4]
    with gpu.effect(source=src, debug=True) as fx, gpu.target((8, 8)) as t:
        fx.debug_select(patch=0)
        t.draw(fx, mesh)
        out = fx.debug_records()
    # outer 2, inner 3: a ring of 8 vertices and 2x2 inside (the tessellator may repeat some)
    assert len({r.values[0] for r in out.records}) == 12
    for r in out.records:
        assert r.stage == "tess_eval" and r.where["patch"] == 0
        u, v = r.values[0]
        assert (u, v) == (r.where["u"], r.where["v"])
        a = corners[0] + (corners[1] - corners[0]) * u
        b = corners[3] + (corners[2] - corners[3]) * u
        np.testing.assert_allclose(r.values[1], a + (b - a) * v, atol=1e-6)


def test_printf_in_compute_and_through_includes(gpu, tmp_path):
    (tmp_path / "helpers.glsl").write_text(
        '// helpers\nuint twice(uint x) {\n    printf("twice(%u)", x);\n    return 2u * x;\n}\n'
    )
    (tmp_path / "main.comp").write_text(
        '#version 430\nlayout(local_size_x = 8, local_size_y = 4) in;\n#include "helpers.glsl"\n'
        "layout(std430) buffer Out { uint v[]; };\n"
        "void main() {\n    uvec3 g = gl_GlobalInvocationID;\n"
        '    uint r = twice(g.x + 100u * g.y);\n    printf("g=%v3u r=%u", g, r);\n'
        "    v[g.y * 16u + g.x] = r;\n}\n"
    )
    with gpu.effect(tmp_path / "main.comp", debug=True) as fx, gpu.buffer(size=4 * 16 * 8) as buf:
        fx.bind_block("Out", buf)
        fx.debug_select(invocation=(11, 6, 0))
        fx.dispatch(2, 2)
        out = fx.debug_records()
    assert [(r.path.rsplit("/", 1)[-1], r.line) for r in out.records] in (
        [("helpers.glsl", 3), ("main.comp", 8)],
        [("main.comp", 8), ("helpers.glsl", 3)],
    )
    by_line = {r.line: r for r in out.records}
    assert by_line[3].values == (611,)
    assert by_line[8].values == ((11, 6, 0), 1222)
    assert by_line[8].where == {"x": 11, "y": 6, "z": 0}


def test_cap_reports_what_it_dropped(gpu):
    with gpu.effect(source=FRAG, debug=True, debug_cap=10) as fx, gpu.target((16, 16)) as t:
        t.draw(fx, gk.meshes.fullscreen())
        out = fx.debug_records()
    assert len(out) == 10 and out.dropped == 16 * 16 - 10
    assert "246 more dropped" in out.text()


def test_without_debug_the_same_picture(gpu):
    plain = FRAG.replace(
        '    printf("v=%f at %v2.1f i=%d", v, gl_FragCoord.xy, int(gl_FragCoord.x) * 3);\n', ""
    )
    assert plain != FRAG
    pictures = []
    for text, debug in ((FRAG, False), (plain, False), (FRAG, True)):
        with gpu.effect(source=text, debug=debug, debug_cap=2000) as fx, gpu.target((32, 32)) as t:
            t.draw(fx, gk.meshes.fullscreen())
            pictures.append(t.read())
            if debug:
                assert len(fx.debug_records()) == 32 * 32
    assert (pictures[0] == pictures[1]).all() and (pictures[0] == pictures[2]).all()


def test_bad_printf_is_a_mapped_error(gpu):
    bad = FRAG.replace(
        '"v=%f at %v2.1f i=%d", v, gl_FragCoord.xy, int(gl_FragCoord.x) * 3', '"%d %d", 1'
    )
    with pytest.raises(gk.EffectError, match=r"<string>:11: printf .* 2 conversion\(s\) but 1"):
        gpu.effect(source=bad, debug=True)
    with pytest.raises(gk.EffectError, match="string literal"):
        gpu.effect(source=FRAG.replace('"v=%f at %v2.1f i=%d"', "v"), debug=True)


def test_probe_of_frag_coord_at_a_pixel(gpu, tmp_path, capsys):
    fx = tmp_path / "flat.frag"
    fx.write_text(
        "#version 400 core\nout vec4 colour;\nvoid main() {\n    colour = vec4(1.0);\n}\n"
    )
    assert (
        main(
            [
                "debug",
                str(fx),
                "--size",
                "16",
                "--pixel",
                "3,5",
                "--probe",
                f"{fx.name}:4:gl_FragCoord.xy",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "fragment pixel (3, 5)" in out
    assert (
        f"{fx}:4: gl_FragCoord.xy = (3.5, 5.5)" in out
    )  # counted from the bottom-left, as GL does
    assert main(["debug", str(fx), "--pixel", "3,5", "--probe", f"{fx.name}:4:nothingHere"]) == 1
    err = capsys.readouterr().err
    assert f"{fx}:4: error:" in err and "nothingHere" in err
    assert (
        main(["debug", str(fx), "--probe", f"{fx.name}:2:gl_FragCoord"]) == 1
    )  # outside a function
    assert "inside a function" in capsys.readouterr().err


def test_overdraw_of_stacked_quads(gpu):
    src = "-- Fragment\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    with gpu.effect(source=src, overdraw=True) as fx, gpu.target((24, 16)) as t:
        for n in (1, 3, 7):
            t.clear()
            counts, _ = t.overdraw(fx, gk.meshes.fullscreen(), instances=n, depth_test=False)
            assert (counts == n).all()


def test_overdraw_of_the_icosahedron_equals_its_triangles(gpu):
    """Each pixel counts the triangles whose projection covers its centre, front and back."""
    src = """
-- Vertex
uniform mat4 mvp;
in vec3 in_Position;
void main() { gl_Position = mvp * vec4(in_Position, 1.0); }
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
"""
    mesh = gk.meshes.icosahedron()
    size = 48
    cam = gk.OrbitCamera.framing(np.zeros(3), 1.0, azimuth=20, elevation=15)
    with gpu.effect(source=src, overdraw=True) as fx, gpu.target((size, size)) as t:
        counts = {}
        for cull in (False, True):
            t.clear()
            counts[cull], _ = t.overdraw(fx, mesh, camera=cam, cull=cull)
    # the reference: project the triangles with the same matrix, count those covering each centre
    mvp = cam.uniforms(1.0)["mvp"]
    p = np.c_[mesh.positions, np.ones(len(mesh.positions))] @ mvp.T
    ndc = p[:, :2] / p[:, 3:4]
    px = (ndc + 1) / 2 * size  # window coordinates, y up
    tri = px[mesh.indices.reshape(-1, 3)]
    ys, xs = np.mgrid[0:size, 0:size] + 0.5
    ref = {False: np.zeros((size, size), int), True: np.zeros((size, size), int)}
    for a, b, c in tri:
        area = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
        w0 = (b[0] - xs) * (c[1] - ys) - (c[0] - xs) * (b[1] - ys)
        w1 = (c[0] - xs) * (a[1] - ys) - (a[0] - xs) * (c[1] - ys)
        w2 = (a[0] - xs) * (b[1] - ys) - (b[0] - xs) * (a[1] - ys)
        inside = ((w0 >= 0) & (w1 >= 0) & (w2 >= 0)) | ((w0 <= 0) & (w1 <= 0) & (w2 <= 0))
        ref[False] += inside
        if area > 0:  # counter-clockwise in window space: front-facing
            ref[True] += inside
    for cull in (False, True):
        got = counts[cull]  # GL order, as the reference counts
        agree = (got == ref[cull]).mean()
        assert agree > 0.97, (cull, agree)  # edge pixels: the rasterizer's tie-breaking rule
    assert set(np.unique(counts[False])) == {0, 2} and set(np.unique(counts[True])) == {0, 1}


def test_debug_verb_overdraw_png_and_invocations(gpu, tmp_path, capsys):
    from glslkit.demos._common import shader_path

    ico = str(shader_path("icosphere.glsl"))
    png = tmp_path / "od.png"
    assert main(["debug", ico, "--set", "innerTess=2", "--set", "outerTess=2", "--size", "64",
                 "--overdraw", str(png), "-o", str(tmp_path / "f.png")]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "printf: nothing printed" in out  # no printf, no probe: said so
    assert "tess control (patches) 20" in out  # the icosahedron's 20 patches, from the driver
    assert "primitives emitted 120" in out  # 20 * floor(3 * 2^2 / 2)
    assert "overdraw: max 2 fragments per pixel" in out
    heat = np.asarray(Image.open(png).convert("RGB"))
    assert heat.shape[0] > 64 and (tmp_path / "f.png").exists()
    assert main(["debug", ico, "--overdraw", str(tmp_path / "x.jpg")]) == 2


def test_render_debug_prints_and_still_writes(gpu, tmp_path, capsys):
    fx = tmp_path / "v.glsl"
    fx.write_text(FRAG)
    out = tmp_path / "v.png"
    assert (
        main(
            [
                "render",
                str(fx),
                "--mesh",
                "fullscreen",
                "--size",
                "16",
                "--debug",
                "--pixel",
                "2,2",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "fragment pixel (2, 2)" in text and f"{fx}:11: v=" in text and out.exists()


COMPUTE = """#version 430
layout(local_size_x = 8) in;
layout(std430) buffer Data { float v[]; };
void main() {
    uint i = gl_GlobalInvocationID.x;
    PRINT
    v[i] = float(i);
}
"""


def _compute(gpu, body: str):
    return gpu.effect(source=COMPUTE.replace("PRINT", body), debug=True)


def test_the_record_counters_cannot_wrap(gpu):
    """Item 6 of issue 26: started one uvec4 short of 2^32, the slot counter must not wrap round
    and overwrite record 0: it stops counting at the capacity, and the calls are counted as
    dropped. The drop count stops short of wrapping too."""
    with _compute(gpu, 'printf("i=%u", i);') as fx, gpu.buffer(size=64) as data:
        fx.bind_block("Data", data)
        dbg = fx._debug
        marker = np.full(dbg.buffer.size // 4, 7, np.uint32)
        marker[:4] = (0, 2**32 - 1, 0, 0)
        dbg.buffer.write(marker)
        fx.dispatch(1)
        words = dbg.buffer.read(np.uint32)
        assert words[1] == 2**32 - 1  # not advanced, not wrapped
        assert words[0] == 8  # every call counted as dropped
        assert (words[4:] == 7).all()  # nothing written
        out = fx.debug_records()
        assert len(out) == 0 and out.dropped == 8 and not out.saturated
        fx.dispatch(1)  # the reset put the counters back: records again
        out = fx.debug_records()
        assert sorted(r.values[0] for r in out.records) == list(range(8)) and out.dropped == 0
        dbg.buffer.write(np.array([0xF0000000 - 3, dbg.capacity], np.uint32))
        fx.dispatch(1)
        dropped = int(dbg.buffer.read(np.uint32)[0])
        assert 0xF0000000 <= dropped < 0xF0000000 + 64  # it stops (by at most the invocations
        # that passed the check together), far from wrapping
        out = fx.debug_records()
        assert out.saturated and "at least" in out.text()


def test_printf_text_escapes_shapes_and_dead_code(gpu, tmp_path, capsys):
    with _compute(gpu, 'if (i == 0u) printf("café %f\\t|\\"q\\"", 1.5);') as fx:
        with gpu.buffer(size=64) as data:
            fx.bind_block("Data", data)
            fx.dispatch(1)
            (r,) = fx.debug_records().records
    assert r.text == 'café 1.500000\t|"q"'  # UTF-8 as written, escapes as C has them
    with pytest.raises(gk.EffectError, match=r"unknown escape '\\x'"):
        _compute(gpu, 'printf("a\\x %f", 1.0);')
    for body, words in (('printf("%f", vec3(1.0));', "argument is a vec3"),
                        ('printf("%v3f", 1.0);', "3 components of float"),
                        ('printf("%f", mat2(1.0));', "argument is a mat2")):  # fmt: skip
        with pytest.raises(gk.ShaderError) as err:
            _compute(gpu, body)
        assert words in str(err.value) and "printf" in str(err.value)
    # a printf the preprocessor drops is never checked: the file renders with --debug too
    comp = tmp_path / "dead.comp"
    comp.write_text(COMPUTE.replace("PRINT", '#if 0\n    printf("%f %f", 1.0);\n#endif'))
    out = tmp_path / "v.npy"
    assert (
        main(["dispatch", str(comp), "--buffer", "Data=32", "--out", f"Data={out}", "--debug"]) == 0
    )


ES_PAIR = """-- Vertex
#version VERSION
in vec3 position;
out highp vec2 vUv;
void main() {
    vUv = position.xy * 0.5 + 0.5;
    printf("corner %v2f", position.xy);
    gl_Position = vec4(position, 1.0);
}
-- Fragment
#version VERSION
precision mediump float;
in highp vec2 vUv;
out vec4 fragColor;
void main() {
    printf("uv %v2.3f at %v2f", vUv, gl_FragCoord.xy);
    fragColor = vec4(vUv, 0.0, 1.0);
}
"""


@pytest.mark.parametrize("version", ["300 es", "310 es"])
def test_printf_in_glsl_es_stages(tmp_path, capsys, version):
    """GLSL ES has no storage buffers before 3.10: a 3.00 program is debugged as 3.10 (both
    stages: ES links one version), and a fragment stage before 3.20 has no gl_PrimitiveID.
    The pixel's uv is what the triangle interpolates there (the full-screen mesh's corners)."""
    fx = tmp_path / "es.glsl"
    fx.write_text(ES_PAIR.replace("VERSION", version))
    size = 8
    assert main(["debug", str(fx), "--mesh", "fullscreen", "--size", str(size),
                 "--pixel", "2,5", "-q"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    u, v = 2.5 / size, 5.5 / size
    assert f"{fx}:16: uv ({u:.3f}, {v:.3f}) at (2.500000, 5.500000)" in out
    corners = [line for line in out.splitlines() if ": corner (" in line]
    assert len(corners) == 3  # the vertex stage printed too, once a vertex
    # only the vertex stage prints: the fragment stage, untouched, is made 3.10 with it
    fx.write_text(ES_PAIR.replace("VERSION", version).replace('printf("uv', '// printf("uv'))
    assert main(["debug", str(fx), "--mesh", "fullscreen", "--size", "4", "-q"]) == 0
    assert capsys.readouterr().out.count(": corner (") == 3


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("#version 120\nvoid main() {\n    printf(\"x=%f\", 1.0);\n    gl_FragColor = vec4(1.0);\n}\n",
         "GLSL 1.30 or later (this stage is 1.20)"),
        ("precision mediump float;\nvoid main() {\n    printf(\"x=%f\", 1.0);\n"
         "    gl_FragColor = vec4(1.0);\n}\n", "GLSL ES 1.00 (WebGL 1)"),
    ],
)  # fmt: skip
def test_printf_before_unsigned_integers_is_a_clear_error(tmp_path, capsys, text, words):
    """No uint before GLSL 1.30 (or in ES 1.00): said at the file's first line, exit 1, and
    without --debug the same file renders (its printf stripped)."""
    frag = tmp_path / "old.frag"
    frag.write_text(text)
    assert main(["debug", str(frag), "--size", "4"]) == 1
    err = capsys.readouterr().err
    assert f"{frag}:1:" in err and words in err and "Traceback" not in err
    assert main(["render", str(frag), "--size", "4", "-o", str(tmp_path / "a.png"), "-q"]) == 0


def test_each_call_adds_the_same_code_and_many_calls_get_a_note():
    """Compile time: a call is one slot atomic and one store a uvec4 of its record, the last
    only of the words it has (the counter is read once where main starts, the drop count
    added once where an invocation ends), whatever else the stage holds, so the code grows
    linearly in the calls; from MANY_CALLS on, the note says what llvmpipe makes of them."""
    from glslkit.source import parse_effect
    from glslkit.source._printf import MANY_CALLS, instrument

    def stage(n: int) -> str:
        body = "\n".join(f'    printf("i=%d c=%v3f", {i}, c);' for i in range(n))
        src = f"#version 430\nout vec4 o;\nvoid main() {{\n    vec3 c = vec3(1.0);\n{body}\n    o = vec4(c, 1.0);\n}}\n"
        inst, _ = instrument(parse_effect(src))
        return inst.stages["fragment"].text, inst.notes

    (one, _), (many, notes) = stage(1), stage(MANY_CALLS)
    code = one.split("\n", 2)[2]  # after #version and the preamble
    assert code.count("atomicAdd(") == 1 and code.count("_gk_data[") == 2  # 1 + 2 + 4 words
    assert "_gk_drop()" not in code and "_gk_used <" not in code  # no load a call
    assert code.count("_gk_used >=") == 1 and code.count("_gk_settle()") == 1
    assert "_gk_data[_gk_at + 1u].xyz = uvec3(" in code  # 7 words: a uvec4 and 3 more
    body = many.split("\n", 2)[2]
    assert body.count("atomicAdd(") == MANY_CALLS and body.count("_gk_data[") == 2 * MANY_CALLS
    assert any(f"{MANY_CALLS} printf calls" in n and "#if 0" in n for n in notes)
    assert not any("printf calls" in n for n in stage(MANY_CALLS - 1)[1])


EXITS = """
#version 430
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position.xy, 0.0, 1.0); }
-- Fragment
out vec4 colour;
void cut(float x) { if (x < 4.0) discard; }
void ENTRY() {
    printf("a %f", gl_FragCoord.x);
    cut(gl_FragCoord.x);  // x < 4 ends here, in a function
    printf("b %f", gl_FragCoord.y);
    if (gl_FragCoord.y < 8.0) { colour = vec4(1.0); return; }
    if (gl_FragCoord.x > 12.0) discard;
    printf("c %d", 1);
    colour = vec4(0.5);
}
"""


@pytest.mark.parametrize("entry", ["main", "MAIN\n#define MAIN main"], ids=["settled", "per-call"])
def test_drops_are_counted_however_an_invocation_ends(gpu, entry):
    """A call's drop is counted where its invocation ends (main's end, a return of main, a
    discard in any function), or, when no single `void main() {` is in the text, by the call
    itself: the same counts either way. 16x16 pixels: 'a' in all 256, 'b' in the 192 with x
    from 4, 'c' in the 64 with x in 4..12 and y from 8."""
    name, _, define = entry.partition("\n")
    source = EXITS.replace("void ENTRY", f"{define}\nvoid {name}" if define else "void main")
    want = {"a": 256, "b": 192, "c": 64}
    with gpu.effect(source=source, debug=True) as fx, gpu.target((16, 16)) as t:
        assert ("_gk_settle(); return;" in fx.source.stages["fragment"].text) == (not define)
        t.draw(fx, gk.meshes.fullscreen())
        out = fx.debug_records()
        assert out.dropped == 0
        assert {k: sum(r.text.startswith(k) for r in out.records) for k in want} == want
    with gpu.effect(source=source, debug=True, debug_cap=10) as fx, gpu.target((16, 16)) as t:
        t.draw(fx, gk.meshes.fullscreen())
        out = fx.debug_records()
        assert len(out) == 10 and out.dropped == sum(want.values()) - 10


HOSTILE_EXITS = {  # fragment body -> calls made on 16x16 pixels (x, y the pixel centres)
    # a discard inside a macro: each call counts its own drop (256 a + 128 b)
    '#define KILL discard\nout vec4 o;\nvoid main() {\n printf("a %f", gl_FragCoord.x);\n'
    ' if (gl_FragCoord.x < 8.0) KILL;\n printf("b %f", gl_FragCoord.y);\n o = vec4(1.0);\n}\n': 384,
    # a brace from a macro would end main early
    '#define BEGIN {\nout vec4 o;\nvoid main() {\n printf("a %f", gl_FragCoord.x);\n'
    ' if (gl_FragCoord.x < 8.0) BEGIN o = vec4(0.0); }\n printf("b %f", gl_FragCoord.y);\n'
    " if (gl_FragCoord.y < 4.0) return;\n o = vec4(1.0);\n}\n": 512,
    # which main the driver compiles depends on its extension macro
    'out vec4 o;\nvoid report(float x) { printf("x %f", x); }\n#ifdef GL_ARB_gpu_shader5\n'
    "void main() { report(gl_FragCoord.x); o = vec4(1.0); }\n#else\n"
    "void main() { report(gl_FragCoord.y); o = vec4(0.0); }\n#endif\n": 256,
    # braces and a main in a format string
    '#define MAIN main\nout vec4 o;\nvoid f(float x) { printf("} void main() { %f", x); }\n'
    "void MAIN() { f(gl_FragCoord.x); o = vec4(1.0); }\n": 256,
    # a newline before the ';' of discard and of return (a comment across lines too)
    'out vec4 o;\nvoid main() {\n printf("a %f", gl_FragCoord.x);\n'
    " if (gl_FragCoord.x < 8.0) discard\n  ;\n if (gl_FragCoord.y < 2.0) return /* early\n"
    '  out */ ;\n printf("b %f", gl_FragCoord.y);\n o = vec4(1.0);\n}\n': 256 + 8 * 14,
}


@pytest.mark.parametrize("body", list(HOSTILE_EXITS), ids=["macro-discard", "macro-brace",
                         "driver-macro-mains", "format-braces", "split-statements"])  # fmt: skip
def test_drops_are_exact_when_exits_hide_in_macros_strings_and_lines(gpu, body):
    """From the review of the settled drop count: exits behind macros, braces in a format,
    a main chosen by a driver macro and statements split over lines keep the drop count
    exact (such stages count each call's drop) and every line where it was."""
    source = "#version 430\n" + body
    with gpu.effect(source=source, debug=True, debug_cap=10) as fx, gpu.target((16, 16)) as t:
        t.draw(fx, gk.meshes.fullscreen())
        out = fx.debug_records()
        assert len(out) == 10 and out.dropped == HOSTILE_EXITS[body] - 10
    broken = source.replace("o = vec4(1.0);", "o = vec4(1.0) + undefined_thing;", 1)
    with pytest.raises(gk.ShaderError) as err:
        gpu.effect(source=broken, debug=True)
    want = next(i for i, ln in enumerate(broken.split("\n"), 1) if "undefined_thing" in ln)
    assert {d.line for d in err.value.errors} == {want}


def test_the_settled_drop_count_reads_at_least_once_it_passes_two_to_the_32(gpu):
    """From the review of the settled drop count: invocations that each lost 2^31 calls add
    them at once (8 a SIMD group on llvmpipe, 32 a warp); the sum passes 2^32, and the count
    must read "at least" the saturation mark, not the sum modulo 2^32. Small losses add up
    exactly. The preamble's own _gk_settle() runs, on a real buffer."""
    from glslkit.source._printf import BLOCK, SATURATED, _preamble

    src = ("#version 430\nlayout(local_size_x = 8) in;\n" + _preamble("compute")
           + "\nuniform uint lost;\nvoid main() { _gk_lost = lost; _gk_settle(); }\n")  # fmt: skip
    with gpu.effect(source=src) as fx, gpu.buffer(size=64) as buf:
        fx.bind_block(BLOCK, buf)
        for lost, groups, want in ((5, 3, 5 * 24), (2**31, 1, None), (2**31 + 7, 4, None)):
            buf.write(np.zeros(16, np.uint32))
            fx["lost"] = lost
            fx.dispatch(groups)
            dropped = int(buf.read(np.uint32)[0])
            if want is not None:
                assert dropped == want
            else:  # 8 x 2^31 and 32 x (2^31 + 7) wrap round 2^32
                assert dropped >= SATURATED, hex(dropped)


@pytest.mark.parametrize("value", ["-1", "0x110000", "0xD800", "66"])
def test_printf_of_any_character_code_prints(tmp_path, capsys, value):
    """From the verification pass (item 9): %c of a value that is no character was an
    OverflowError or a UnicodeEncodeError traceback (exit 70): it prints U+FFFD."""
    f = tmp_path / "chr.frag"
    f.write_text(f"#version 430 core\nout vec4 c;\nvoid main() {{ int i = int({value}); "
                 'printf("[%c]", i); c = vec4(1.0); }\n')  # fmt: skip
    assert main(["debug", str(f), "--size", "1"]) == 0
    out = capsys.readouterr().out
    assert ("[B]" if value == "66" else "[\ufffd]") in out


def test_printf_widths_are_bounded(tmp_path, capsys):
    """A width of 10^8 wrote 1.6 GB for a 4x4 target: widths and precisions stop at 64."""
    from glslkit.source._printf import MAX_WIDTH

    f = tmp_path / "wide.frag"
    for fmt, ok in (
        ("%100000000d", False),
        ("%.65f", False),
        (f"%{MAX_WIDTH}d", True),
        ("%s", False),
    ):
        f.write_text(
            f'#version 430 core\nout vec4 c;\nvoid main() {{ printf("{fmt}", 1); c = vec4(1.0); }}\n'
        )
        code = main(["debug", str(f), "--size", "1"])
        err = capsys.readouterr().err
        assert (code == 0) == ok, (fmt, err)
        if not ok:
            assert "wide.frag:3:" in err and ("at most 64" in err or "conversions:" in err)


def test_printf_joins_string_literals_side_by_side(gpu):
    """From the verification pass: printf("a" "b") printed `a" "b`; C joins the literals."""
    with _compute(gpu, 'if (i == 0u) printf("a, " "b=%d"  "\\t!", 7);') as fx:
        with gpu.buffer(size=64) as data:
            fx.bind_block("Data", data)
            fx.dispatch(1)
            (r,) = fx.debug_records().records
    assert r.text == "a, b=7\t!"
    with pytest.raises(gk.EffectError, match="needs a string literal first"):
        _compute(gpu, 'printf("x" y);')


def test_printf_in_a_macro_prints_at_each_use(gpu):
    """From the verification pass: a printf inside a #define was left as written (the driver's
    'unexpected invalid token'); it is rewritten in the macro, each use printing (at the
    #define's line). Under #if 0 it is still never checked."""
    body = '#if 0\n#define BAD printf("%d", 1.5)\n#endif\n#define P(v) printf("p=%u", v)\n'
    src = COMPUTE.replace("void main() {", body + "void main() {").replace(
        "PRINT", "if (i < 2u) { P(i); P(i + 10u); }"
    )
    with gpu.effect(source=src, debug=True) as fx, gpu.buffer(size=64) as data:
        fx.bind_block("Data", data)
        fx.dispatch(1)
        out = fx.debug_records()
    assert sorted(r.values[0] for r in out.records) == [0, 1, 10, 11]
    assert {r.line for r in out.records} == {7}


def test_a_fragment_record_says_its_pixel_at_the_far_edge_of_a_wide_target(gpu):
    """A fragment record holds its pixel in one word (half-pixel steps, 16 bits each): exact
    pixel centres to the last column of the widest target llvmpipe makes."""
    width = min(16384, gpu.caps.limit("GL_MAX_TEXTURE_SIZE"))
    with gpu.effect(source=FRAG, debug=True) as fx, gpu.target((width, 2)) as t:
        for x, y in ((width - 1, 1), (width // 2 + 1, 0)):
            fx.debug_select(pixel=(x, y))
            t.draw(fx, gk.meshes.fullscreen())
            (r,) = fx.debug_records().records
            assert (r.where["x"], r.where["y"]) == (x + 0.5, y + 0.5)
            assert r.values[1] == (x + 0.5, y + 0.5) and r.location() == f"pixel ({x}, {y})"
