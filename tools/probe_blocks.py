"""Print the driver's offsets for small blocks next to glslkit's: `python tools/probe_blocks.py`."""

import glslkit as gk
from glslkit.layout import block_layouts

CASES = [
    "layout(std140) uniform B { float a; dmat3 m[1]; float b; };",
    "layout(std140) uniform B { float a; dmat3 m; float b; };",
    "layout(std140) uniform B { float a; dvec3 v[2]; float b; };",
    "layout(std140) uniform B { float a; dvec3 v; float b; };",
    "layout(std140) uniform B { float a; dmat2x3 m[2]; float b; };",
    "layout(std140) uniform B { float a; dmat4x3 m[1]; float b; };",
    "layout(std430) buffer B { float a; dmat3 m[1]; float b; };",
    "layout(std140) uniform B { float a; mat3 m[1]; float b; };",
]

with gk.Context() as gpu:
    print(gpu.caps.renderer)
    for case in CASES:
        use = "if (a != 0.0) k = 1.0;"
        if "buffer" in case:
            use = "if (a != b) k = 1.0; if (m[0] != dmat3(0)) k = 2.0;"
        src = f"#version 430 core\n-- Vertex\n{case}\nvoid main() {{ float k = 0.0; {use} gl_Position = vec4(k); }}\n"
        with gpu.effect(source=src) as fx:
            d = fx.driver_blocks()["B"]
        ours = {lf.name: lf for lf in block_layouts(case)[0].leaves(every_element=True)}
        got = {n: (m.offset, m.array_stride, m.matrix_stride) for n, m in d.members.items()}
        mine = {
            n: (lf.offset, lf.array_stride, lf.matrix_stride) for n, lf in ours.items() if n in got
        }
        flag = "ok " if got == mine else "DIFF"
        print(
            flag,
            case,
            "\n     driver",
            d.size,
            got,
            "\n     glslkit",
            block_layouts(case)[0].size,
            mine,
        )
