"""Fuzz the driver-log rewriter: any log against a real stage's line map."""

from glslkit.source import parse_effect, parse_log

STAGE = parse_effect("-- Vertex\n/* c */\tvoid main() { x; }\n", "l.glsl").stages["vertex"]


def one_input(data: bytes) -> None:
    for d in parse_log(data.decode("utf-8", errors="replace"), STAGE):
        d.format()


if __name__ == "__main__":
    from _harness import run

    run(one_input)
