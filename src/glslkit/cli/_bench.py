"""`glslkit bench`: throughput figures, each with its baseline measured in the same run."""

from __future__ import annotations

import argparse
import inspect
import json
import sys

from ..errors import UsageError
from ..images import check_writable
from . import _args, _flags
from ._build import context

HELP = "throughput figures, with the baseline measured in the same run"
EXAMPLE = "glslkit bench life --size 1024"


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..benchmarks import BENCHMARKS

    p.add_argument(
        "name",
        nargs="?",
        metavar="NAME",
        help=f"one benchmark (default: all): {', '.join(BENCHMARKS)}",
    )
    p.add_argument("--list", action="store_true", help="list the benchmarks")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument(
        "--size",
        type=_args.side,
        default=None,
        metavar="N",
        help="board or image size (default per benchmark)",
    )
    p.add_argument(
        "--steps",
        type=_args.positive,
        default=None,
        metavar="S",
        help="life: generations per variant (default 64)",
    )
    p.add_argument(
        "--variant", action="append", default=None, help="life: only these variants (repeatable)"
    )
    p.add_argument("--ao-samples", type=_args.positive, action="append", default=None, metavar="N",
                   help="ssao: sample counts to time (repeatable)")  # fmt: skip
    p.add_argument("--packed", type=_packed, action="append", default=None, metavar="GENS:BAND[:BANDS]",
                   help="life: also time the packed wave kernel with these generations a dispatch and band rows")  # fmt: skip
    p.add_argument(
        "--plot",
        metavar="PNG",
        help="life: also run 256, 512 and --size, and plot cells/s per variant and size",
    )
    _flags.device(p)
    _flags.timeout(p)


def _packed(text: str) -> dict:
    try:
        parts = [int(p) for p in text.split(":")]
    except ValueError:
        parts = []
    if not 2 <= len(parts) <= 3 or min(parts) < 1 or parts[0] > 31:
        raise argparse.ArgumentTypeError(
            f"{text!r}: write GENS:BAND[:BANDS], GENS 1..31, e.g. 8:128:2"
        )
    out = {"kernel": "wave", "gens": parts[0], "band": parts[1]}
    if len(parts) == 3:
        out["bands"] = parts[2]
    return out


def run(args: argparse.Namespace) -> int:
    from ..benchmarks import BENCHMARKS

    if args.list:
        for name, mod in BENCHMARKS.items():
            print(f"{name:<10}  {mod.TITLE}")
        return 0
    if args.name and args.name not in BENCHMARKS:
        raise UsageError(f"no benchmark {args.name!r}; the benchmarks are: {', '.join(BENCHMARKS)}")
    if args.variant:
        from ..life import VARIANTS

        for v in args.variant:
            if v not in VARIANTS:
                raise UsageError(f"--variant {v!r}: the variants are {', '.join(VARIANTS)}")
    if args.plot:
        if args.name != "life":
            raise UsageError(f"--plot: bench life plots its cells/s per variant and size; "
                             f"bench {args.name or '(all)'} has no plot")  # fmt: skip
        check_writable(args.plot, (".png",), "plot")
    names = [args.name] if args.name else list(BENCHMARKS)
    results = []
    with context(args) as gpu:
        for name in names:
            mod = BENCHMARKS[name]
            accepted = inspect.signature(mod.run).parameters
            kwargs: dict = {}
            for flag, key in (
                ("size", "size"),
                ("steps", "steps"),
                ("variant", "variants"),
                ("packed", "packed"),
                ("ao_samples", "samples"),
            ):
                value = getattr(args, flag)
                if value is None:
                    continue
                if key not in accepted:
                    if args.name:
                        raise UsageError(f"bench {name} takes no --{flag.replace('_', '-')}")
                    continue
                kwargs[key] = tuple(value) if isinstance(value, list) else value
            if not args.json:
                print(f"== {name}: {mod.TITLE}", flush=True)
            try:
                result = mod.run(gpu, **kwargs)
            except UsageError as exc:
                if args.name:
                    raise
                print(
                    f"   skipped: {exc}", file=sys.stderr, flush=True
                )  # e.g. no Chromium for live
                continue
            results.append(result)
            if not args.json:
                print("\n".join(mod.table(result)), flush=True)
            if name == "life" and args.plot:
                sizes = sorted({256, 512, result["size"]})
                runs = [
                    mod.run(gpu, **(kwargs | {"size": n})) if n != result["size"] else result
                    for n in sizes
                ]
                mod.plot(runs, args.plot)
                if not args.json:
                    print(f"plot: {args.plot}")
    if args.json:
        print(json.dumps(results if len(results) > 1 else results[0], indent=2))
    return 0
