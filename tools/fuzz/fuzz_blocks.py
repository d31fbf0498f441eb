"""Fuzz the block parser and the std140/std430 engine, packing included."""

from glslkit.errors import GlslkitError
from glslkit.layout import block_layouts


def one_input(data: bytes) -> None:
    try:
        for b in block_layouts(data.decode("utf-8", errors="replace"), "f.glsl"):
            b.leaves()
            b.pack_paths({})
    except GlslkitError:
        pass


if __name__ == "__main__":
    from _harness import run

    run(one_input)
