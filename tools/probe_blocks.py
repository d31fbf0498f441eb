"""glslkit's block layouts against the driver's for the cases drivers get wrong most (doubles,
dmat3 arrays, vec3 arrays): `python tools/probe_blocks.py [FILE.glsl ...]`.

Uses the library's one verification (`glslkit.gpu.verify_layouts`, as `glslkit layout
--verify` and the property tests do); with files, checks their blocks instead.
"""

import sys
from pathlib import Path

import glslkit as gk
from glslkit.gpu import verify_layouts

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


def main() -> int:
    texts = [(p, Path(p).read_text()) for p in sys.argv[1:]] or [
        ("<case>", f"#version 430\n{c}\n") for c in CASES
    ]
    bad = 0
    with gk.Context() as gpu:
        print(gpu.caps.renderer)
        for name, text in texts:
            layouts, diffs = verify_layouts(gpu, text, name)
            for layout in layouts:
                mine = [
                    d
                    for d in diffs
                    if d.startswith(f"{layout.name}:") or d.startswith(f"{layout.name}.")
                ]
                print(
                    f"{'DIFF' if mine else 'ok  '} {name if name != '<case>' else text.splitlines()[1]}"
                )
                for d in mine:
                    print(f"       {d}")
                bad += bool(mine)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
