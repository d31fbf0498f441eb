"""A block packed by glslkit, bound at a shared binding, read back by shaders."""

from __future__ import annotations

import re

import numpy as np
import pytest

import glslkit as gk
from glslkit.layout import block_layouts

BLOCK = """
struct Light { vec3 pos; float r; };
layout(std140) uniform Params {
    float f; ivec2 iv; uvec3 uv; bool b; vec3 v3; float after; mat3 m;
    layout(row_major) mat2x3 rm; float arr[3]; Light lights[2];
};
"""
# Each output texel is one value read from the block.
READS = [
    "f", "float(iv.y)", "float(uv.z)", "b ? 1.0 : 0.0", "v3.z", "after", "m[1][2]", "rm[1][0]",
    "arr[2]", "lights[1].pos.y", "lights[1].r", "m[2][0]",
]  # fmt: skip


def _effect_source() -> str:
    n = len(READS)
    body = " ".join(f"if (i == {k}) x = {e};" for k, e in enumerate(READS))
    return (
        f"#version 430 core\n{BLOCK}\n-- Vertex\nvoid main() {{ gl_Position = vec4(float(2 * gl_VertexID - {n - 1}) / {n}.0, 0, 0, 1); }}\n"
        f"-- Fragment\nout vec4 c;\nvoid main() {{ int i = int(gl_FragCoord.x); float x = -1.0; {body} c = vec4(x); }}\n"
    )


VALUES = {
    "f": 1.5, "iv": (-3, 7), "uv": (1, 2, 9), "b": True, "v3": (0.1, 0.2, 0.3), "after": 4.25,
    "m": np.arange(9.0).reshape(3, 3), "rm": np.arange(6.0).reshape(3, 2) + 10, "arr": [5, 6, 7],
    "lights": [{"pos": (1, 2, 3), "r": 4}, {"pos": (5, 6, 7), "r": 8}],
}  # fmt: skip


def test_packed_block_reads_back_in_the_shader(gpu):
    (layout,) = block_layouts(BLOCK)
    expected = [
        1.5,
        7,
        9,
        1,
        0.3,
        4.25,
        VALUES["m"][2, 1],
        VALUES["rm"][0, 1],
        7,
        6,
        8,
        VALUES["m"][0, 2],
    ]
    mesh = gk.meshes.make_mesh("points", np.zeros((len(READS), 3)), primitive="points")
    with (
        gpu.effect(source=_effect_source()) as fx,
        gpu.block_buffer(layout, VALUES) as buf,
        gpu.target((len(READS), 1), color=["r32f"]) as t,
    ):
        t.clear((-2, 0, 0, 0))
        with pytest.raises(gk.UniformError, match="Params has no buffer bound"):
            t.draw(fx, mesh)
        fx.bind_block("Params", buf)
        t.draw(fx, mesh)
        got = t.read()[0, :, 0]
    np.testing.assert_allclose(got, expected, rtol=1e-6)


def test_two_programs_share_one_binding(gpu):
    src = "#version 430 core\nlayout(std140) uniform Shared { vec4 color; };\n-- Vertex\nvoid main() { gl_Position = vec4(0, 0, 0, 1); }\n-- Fragment\nout vec4 c; void main() { c = color * {k}; }\n"
    (layout,) = block_layouts("layout(std140) uniform Shared { vec4 color; };")
    mesh = gk.meshes.make_mesh("pt", np.zeros((1, 3)), primitive="points")
    with gpu.effect(source=src.replace("{k}", "1.0")) as a, gpu.effect(source=src.replace("{k}", "2.0")) as b, \
            gpu.block_buffer(layout, {"color": (0.25, 0.125, 0.0625, 0.5)}) as buf, gpu.target((1, 1), color=["rgba32f"]) as t:  # fmt: skip
        a.bind_block("Shared", buf)
        b.bind_block("Shared", buf)
        assert a.blocks["Shared"].binding == b.blocks["Shared"].binding
        t.clear()
        t.draw(a, mesh)
        np.testing.assert_allclose(t.read()[0, 0], [0.25, 0.125, 0.0625, 0.5])
        t.clear()
        t.draw(b, mesh)
        np.testing.assert_allclose(t.read()[0, 0], [0.5, 0.25, 0.125, 1.0])
        with pytest.raises(gk.UniformError, match="did you mean 'Shared'"):
            a.bind_block("Shard", buf)


@pytest.mark.parametrize("qualifier", ["shared", "packed", "std140"])
def test_shared_and_packed_blocks_pack_at_the_drivers_offsets(gpu, qualifier):
    decl = (
        f"struct L {{ vec3 pos; float r; }};\nlayout({qualifier}) uniform Params {{ float f; vec3 v; mat3 m;"
        " float arr[3]; L lights[2]; };\n"
    )
    reads = ["f", "v.y", "m[2][1]", "arr[1]", "lights[1].pos.z", "lights[0].r"]
    n = len(reads)
    body = " ".join(f"if (i == {k}) x = {e};" for k, e in enumerate(reads))
    src = (
        f"#version 430 core\n{decl}\n-- Vertex\nvoid main() {{ gl_Position = vec4(float(2 * gl_VertexID - {n - 1}) / {n}.0, 0, 0, 1); }}\n"
        f"-- Fragment\nout vec4 c;\nvoid main() {{ int i = int(gl_FragCoord.x); float x = -1.0; {body} c = vec4(x); }}\n"
    )
    values = {"f": 2.5, "v": (1, 2, 3), "m": np.arange(9.0).reshape(3, 3), "arr": [4, 5, 6],
              "lights": [{"pos": (7, 8, 9), "r": 10}, {"pos": (11, 12, 13), "r": 14}]}  # fmt: skip
    mesh = gk.meshes.make_mesh("points", np.zeros((n, 3)), primitive="points")
    with gpu.effect(source=src) as fx:
        layout = fx.block_layout("Params")
        if qualifier == "std140":
            assert layout.std == "std140"
        with gpu.block_buffer(layout, values) as buf, gpu.target((n, 1), color=["r32f"]) as t:
            fx.bind_block("Params", buf)
            t.draw(fx, mesh)
            got = t.read()[0, :, 0]
    np.testing.assert_allclose(got, [2.5, 2, values["m"][1, 2], 5, 13, 10])


def test_a_packed_member_kept_in_one_element_and_dropped_in_another_packs_where_kept():
    """NVIDIA (H200, 580.178.04) reported `lights[1].pos` and `lights[0].r` but no
    `lights[0].pos` where only those were read: element starts come from the leaves each
    element kept, children from any element that has them (here the driver's offsets are
    std140's, as NVIDIA's are, less the one it dropped)."""
    from dataclasses import replace
    from types import SimpleNamespace

    from glslkit.layout import driver_layout, layout_block, parse_declarations

    decls = parse_declarations("struct L { vec3 pos; float r; };\n"
                               "layout(packed) uniform Params { float f; L lights[3]; };\n")  # fmt: skip
    block = decls.blocks[0]
    structure = replace(layout_block(decls, replace(block, layout="std140"), "std140"), decl=block)
    ours = {leaf.name: leaf for leaf in structure.leaves()}
    assert ours["lights[1].pos"].offset == 32 and ours["lights[0].r"].offset == 28
    members = {name: SimpleNamespace(offset=leaf.offset, array_stride=0, matrix_stride=0, row_major=False)
               for name, leaf in ours.items() if name not in ("lights[0].pos", "lights[2].pos")}  # fmt: skip
    layout = driver_layout(structure, members, 64)
    values = {"f": 1, "lights": [{"pos": (2, 3, 4), "r": 5}, {"pos": (6, 7, 8), "r": 9},
                                 {"pos": (0, 0, 0), "r": 10}]}  # fmt: skip
    words = np.frombuffer(layout.pack(values), np.float32)
    assert words[0] == 1 and list(words[8:12]) == [6, 7, 8, 9] and words[7] == 5 and words[15] == 10
    # every element dropped: the member is dropped as a whole
    members = {k: v for k, v in members.items() if not k.startswith("lights")}
    assert driver_layout(structure, members, 16).dropped == frozenset({"lights"})


def test_a_member_after_an_array_of_double_matrices_reads_what_was_set_on_any_driver(gpu):
    """NVIDIA 580.178.04 (H200) puts `b` 16 bytes early in std140 after `dmat4 m[1]` (at 144,
    the rules say 160): glslkit packs at the driver's offsets where they differ from the
    rules, and warns; where the driver follows the rules (Mesa) nothing changes."""
    import warnings

    from glslkit.gpu import member_differences
    from glslkit.layout import layout_block, parse_declarations

    decl = "layout(std140) uniform B { float a; dmat4 m[1]; float b; vec4 c; };\n"
    src = (f"#version 400 core\n{decl}-- Vertex\nvoid main() {{ gl_Position = vec4(0, 0, 0, 1); }}\n"
           "-- Fragment\nout vec4 o;\nvoid main() { o = vec4(a + float(m[0][3][3]), b, c.x, c.w); }\n")  # fmt: skip
    mesh = gk.meshes.make_mesh("pt", np.zeros((1, 3)), primitive="points")
    values = {"a": 0.25, "m": [np.eye(4) * 0.5], "b": 7.0, "c": (3, 4, 5, 6)}
    with gpu.effect(source=src) as fx:
        decls = parse_declarations(decl)
        rules = layout_block(decls, decls.blocks[0])
        differs = bool(member_differences(rules, fx.driver_blocks()["B"]))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            layout = fx.block_layout("B")
        warned = [w for w in caught if issubclass(w.category, gk.GlslkitWarning)]
        assert bool(warned) == differs, [str(w.message) for w in warned]
        if warned:
            assert "packs the block at the driver's offsets" in str(warned[0].message)
        with gpu.block_buffer(layout, values) as buf, gpu.target((1, 1), color=["rgba32f"]) as t:
            fx.bind_block("B", buf)
            t.draw(fx, mesh)
            np.testing.assert_allclose(t.read()[0, 0], [0.75, 7.0, 3.0, 6.0])


def test_a_std140_block_the_driver_places_otherwise_packs_at_the_drivers_offsets():
    """The relayout the test above takes on NVIDIA, from the offsets NVIDIA reported."""
    from types import SimpleNamespace

    from glslkit.layout import driver_layout, layout_block, parse_declarations

    decls = parse_declarations("layout(std140) uniform B { float a; dmat4 m[1]; float b; };\n")
    rules = layout_block(decls, decls.blocks[0])
    leaves = {leaf.name: leaf for leaf in rules.leaves()}
    assert leaves["b"].offset == 160
    members = {n: SimpleNamespace(offset=144 if n == "b" else lf.offset, array_stride=lf.array_stride,
                                  matrix_stride=lf.matrix_stride, row_major=lf.row_major)
               for n, lf in leaves.items()}  # fmt: skip
    placed = driver_layout(rules, members, 160)
    data = placed.pack({"a": 1, "m": [np.zeros((4, 4))], "b": 9})
    assert np.frombuffer(data, np.float32)[144 // 4] == 9 and len(data) >= 148


def test_packed_block_members_the_driver_dropped_are_skipped(gpu):
    src = (
        "#version 430 core\nlayout(packed) uniform P { float used; vec4 unused; };\n-- Vertex\n"
        "void main() { gl_Position = vec4(0, 0, 0, 1); }\n-- Fragment\nout vec4 c; void main() { c = vec4(used); }\n"
    )
    mesh = gk.meshes.make_mesh("pt", np.zeros((1, 3)), primitive="points")
    with gpu.effect(source=src) as fx:
        layout = fx.block_layout("P")
        assert "unused" in layout.dropped
        with (
            gpu.block_buffer(layout, {"used": 0.75, "unused": (1, 2, 3, 4)}) as buf,
            gpu.target((1, 1), color=["r32f"]) as t,
        ):
            fx.bind_block("P", buf)
            t.draw(fx, mesh)
            assert t.read()[0, 0, 0] == np.float32(0.75)


def test_layout_lists_every_member_of_a_packed_block(gpu, tmp_path, capsys):
    """`glslkit layout` read a packed block from a probe that used its first member only, so
    the driver dropped the rest and the table showed one member (found by a newcomer pass)."""
    from glslkit.cli import main

    f = tmp_path / "packed.frag"
    f.write_text("#version 430 core\nlayout(packed) uniform PackedBlock { vec3 p_a; float p_b; vec4 p_c; };\n"
                 "out vec4 FragColor;\nvoid main() { FragColor = vec4(p_a * p_b, 1.0) + p_c; }\n")  # fmt: skip
    assert main(["layout", str(f), "--verify"]) == 0
    out = capsys.readouterr().out
    with gpu.effect(source=f.read_text().replace("\n", "\n-- Fragment\n", 1)) as fx:
        driver = fx.driver_blocks()["PackedBlock"].members  # the program that reads all three
    for name, kind in (("p_a", "vec3"), ("p_b", "float"), ("p_c", "vec4")):
        assert re.search(rf"^\s+{driver[name].offset}\s+\d+.*\b{kind} {name}$", out, re.M), out
    assert "with every member in use" in out


@pytest.mark.parametrize("qualifier", ["shared", "packed", "std140"])
def test_every_element_of_an_instance_array_takes_its_values(gpu, qualifier):
    """Found by a hostile-input pass: the driver lists a shared/packed instance array's
    members once, under one element, so `B[1]` had no members and its values were dropped."""
    src = (f"#version 430 core\nlayout({qualifier}) uniform B {{ float u; vec4 v[2]; }} bb[2];\n"
           "-- Vertex\nvoid main() { gl_Position = vec4(0, 0, 0, 1); }\n-- Fragment\nout vec4 c;\n"
           "void main() { c = vec4(bb[0].v[1].y, bb[1].v[0].x, bb[1].u, bb[0].u); }\n")  # fmt: skip
    values = [
        {"u": 1, "v": [(0, 0, 0, 0), (0, 6, 0, 0)]},
        {"u": 9, "v": [(11, 0, 0, 0), (0, 0, 0, 0)]},
    ]
    mesh = gk.meshes.make_mesh("pt", np.zeros((1, 3)), primitive="points")
    with gpu.effect(source=src) as fx, gpu.target((1, 1), color=["rgba32f"]) as t:
        bufs = [gpu.block_buffer(fx.block_layout(f"B[{i}]"), values[i]) for i in range(2)]
        try:
            for i, buf in enumerate(bufs):
                fx.bind_block(f"B[{i}]", buf)
            t.draw(fx, mesh)
            np.testing.assert_allclose(t.read()[0, 0], [6, 11, 9, 1])
        finally:
            for buf in bufs:
                buf.release()


def test_layout_json_names_a_packed_block_without_verify_and_gives_instance_sizes(tmp_path, capsys):
    """From a hostile-input pass: `layout --json` printed [] for a file of one packed block
    (the text form names it), and an instance array's size was missing."""
    import json

    from glslkit.cli import main

    f = tmp_path / "b.frag"
    f.write_text("#version 430 core\nlayout(packed) uniform P { float a; };\n"
                 "layout(std140) uniform Inst { vec4 v; } inst[2];\nout vec4 c;\nvoid main() { c = inst[1].v * a; }\n")  # fmt: skip
    assert main(["layout", str(f), "--json"]) == 0
    doc = {b["block"]: b for b in json.loads(capsys.readouterr().out)}
    assert doc["P"]["offsets"] == "driver (run with --verify)" and doc["P"]["line"] == 2
    assert doc["Inst"]["instance"] == "inst" and doc["Inst"]["instance_dims"] == [2]


def test_a_block_buffers_runtime_array_has_the_length_it_was_given(gpu):
    """From a hostile-input pass: `block_buffer(layout, {"values": []})` read length() 4 on
    Mesa (its 16-byte minimum), and after update() with fewer elements the old length."""
    src = ("#version 430\nlayout(local_size_x = 1) in;\nlayout(std430, binding = 0) buffer Data { float values[]; };\n"
           "layout(std430, binding = 1) buffer Result { uint count; };\nvoid main() { count = uint(values.length()); }\n")  # fmt: skip
    with (
        gpu.effect(source=src) as fx,
        gpu.block_buffer(fx.block_layout("Result"), {"count": 99}) as r,
    ):
        fx.bind_block("Result", r)
        for n in (0, 1, 3, 10):
            with gpu.block_buffer(fx.block_layout("Data"), {"values": [1.0] * n}) as d:
                fx.bind_block("Data", d)
                fx.dispatch(1)
                assert r.read()["count"] == n
                d.update({"values": [2.0] * 2})
                fx.dispatch(1)
                assert r.read()["count"] == 2
