"""`glslkit check`: compile and link every stage; stage files of one effect grouped by stem."""

from __future__ import annotations

import argparse
import sys

from ..errors import GlslkitError, ShaderError
from ..source import STAGE_TITLES, stage_of_file, stage_stem
from . import _flags
from ._build import context, load, plural, require_files

HELP = "compile and link every stage; errors mapped to your files"
EXAMPLE = "glslkit check examples/icosphere.glsl examples/quad.glsl"


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    _flags.device(p)
    _flags.timeout(p)


def groups(paths: list[str], forced: dict[str, str]) -> list[list[str]]:
    """Stage files of one effect together (a.vert a.cont a.eval a.frag), other files alone."""
    out: list[list[str]] = []
    by_stem: dict[str, list[str]] = {}
    for p in paths:
        if stage_of_file(p) is None and p not in forced:
            out.append([p])
            continue
        key = stage_stem(p)
        if key not in by_stem:
            by_stem[key] = []
            out.append(by_stem[key])
        by_stem[key].append(p)
    return out


def run(args: argparse.Namespace) -> int:
    require_files(args.effect)
    failed = 0
    with context(args) as gpu:
        for group in groups(args.effect, dict(args.stage)):
            label = " + ".join(group)
            try:
                fx = load(gpu, args, group)
            except ShaderError as exc:
                failed += 1
                print(str(exc), file=sys.stderr)
                continue
            except GlslkitError as exc:
                if exc.exit_code == 2:
                    raise
                failed += 1
                print(exc.format() if hasattr(exc, "format") else f"error: {exc}", file=sys.stderr)
                continue
            stages = ", ".join(
                STAGE_TITLES[s].removesuffix(" shader")
                + (" (supplied)" if s in fx.source.supplied else "")
                for s in fx.stages
            )
            print(f"ok  {label}  ({stages}; {plural(len(fx.uniforms), 'uniform')}, "
                  f"{plural(len(fx.attributes), 'input')})")  # fmt: skip
            fx.release()
    return 1 if failed else 0
