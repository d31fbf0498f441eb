"""Fuzz the RLE pattern parser."""

import contextlib

from glslkit.errors import GlslkitError
from glslkit.life import parse_rle


def one_input(data: bytes) -> None:
    with contextlib.suppress(GlslkitError):
        parse_rle(data.decode("utf-8", errors="replace"))


if __name__ == "__main__":
    from _harness import run

    run(one_input)
