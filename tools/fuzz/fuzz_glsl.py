"""Fuzz the effect parser, the preprocessor and the declaration reader with raw bytes."""

from glslkit.errors import GlslkitError
from glslkit.source import parse_effect, scan


def one_input(data: bytes) -> None:
    try:
        fx = parse_effect(data, "fuzz.glsl")
    except GlslkitError:
        return
    for stage in fx.stages.values():
        scan(stage)


if __name__ == "__main__":
    from _harness import run

    run(one_input)
