"""`glslkit demo`: the lecture's case studies, rendered."""

from __future__ import annotations

import argparse
import inspect
import sys
import time
from pathlib import Path

from ..errors import UsageError
from ..images import check_writable
from . import _args, _flags
from ._build import QUIET, context

HELP = "the lecture's case studies, rendered"
EXAMPLE = "glslkit demo life --pattern gosper-glider-gun --steps 200 -o out"
OPTIONS = ("size", "steps", "variant", "pattern", "ao_samples", "kernel", "frames", "count", "mesh")


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..demos import DEMOS

    p.add_argument(
        "name", nargs="?", metavar="NAME", help=f"one demo (default: all): {', '.join(DEMOS)}"
    )
    p.add_argument("--list", action="store_true", help="list the demos")
    p.add_argument(
        "-o",
        "--output",
        default="out",
        metavar="DIR",
        help="folder for the pictures (default: out)",
    )
    p.add_argument(
        "--size", type=_args.side, default=None, metavar="N", help="panel size in pixels (N or NxN)"
    )
    p.add_argument(
        "--steps",
        type=_args.positive,
        default=None,
        metavar="S",
        help="life, life3d, particles, hair: steps to run",
    )
    p.add_argument(
        "--variant",
        default=None,
        help="life, life3d: fetch, gather, gather4, compute, packed or numpy",
    )
    p.add_argument("--pattern", default=None, metavar="NAME|FILE.rle",
                   help="life, life3d: soup, glider, pulsar, gosper-glider-gun, r-pentomino, ... or an .rle file")  # fmt: skip
    p.add_argument(
        "--ao-samples",
        type=_args.positive,
        default=None,
        metavar="N",
        help="ssao: AO samples per pixel",
    )
    p.add_argument(
        "--kernel", choices=("sphere", "hemisphere"), default=None, help="ssao: sample kernel"
    )
    p.add_argument(
        "--frames", type=_args.positive, default=None, metavar="N", help="animated demos: frames"
    )
    p.add_argument(
        "--count", type=_args.positive, default=None, metavar="N", help="particles, hair: how many"
    )
    p.add_argument("--mesh", default=None, metavar="NAME|PATH",
                   help="smooth: the mesh to smooth (a built-in name or a mesh file)")  # fmt: skip
    _flags.device(p)
    _flags.timeout(p)


class _Reporter:
    """A long demo's progress on stderr: one line rewritten on a terminal, else a line at each
    quarter (logs stay short); nothing with -q."""

    def __init__(self, demo: str):
        self.demo, self.said = demo, set[tuple[str, int]]()

    def __call__(self, what: str, done: int, total: int) -> None:
        if QUIET["on"] or total <= 0:
            return
        if sys.stderr.isatty():
            end = "\n" if done >= total else ""
            print(f"\r{self.demo}: {what} {done}/{total}", end=end, file=sys.stderr, flush=True)
            return
        quarter = 4 * done // total
        if (what, quarter) not in self.said and (done == 0 or 4 * done % total < 4):
            self.said.add((what, quarter))
            print(f"{self.demo}: {what} {done}/{total}", file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> int:
    from ..demos import DEMOS

    if args.list:
        width = max(len(n) for n in DEMOS)
        for name, mod in DEMOS.items():
            print(f"{name:<{width}}  {mod.TITLE}")
        return 0
    if args.name and args.name not in DEMOS:
        raise UsageError(f"no demo {args.name!r}; the demos are: {', '.join(DEMOS)}")
    names = [args.name] if args.name else list(DEMOS)
    keys = {"ao_samples": "samples"}  # flag -> the demo's parameter
    flags = {k: getattr(args, k) for k in OPTIONS if k != "size" and getattr(args, k) is not None}
    if flags and not args.name:
        raise UsageError(f"--{next(iter(flags)).replace('_', '-')} needs a demo name")
    extra = {keys.get(k, k): v for k, v in flags.items()}
    if extra:
        accepted = inspect.signature(DEMOS[args.name].run).parameters
        wrong = [k for k in flags if keys.get(k, k) not in accepted]
        if wrong:
            raise UsageError(f"demo {args.name} takes no --{wrong[0].replace('_', '-')}")
    if "variant" in extra:
        from ..life import VARIANTS

        if extra["variant"] not in VARIANTS:
            raise UsageError(
                f"--variant {extra['variant']!r}: the variants are {', '.join(VARIANTS)}"
            )
    outdir = Path(args.output)
    if outdir.exists() and not outdir.is_dir():
        raise UsageError(f"-o {args.output}: is a file; demos write into a folder")

    from ..demos._common import outdir as make_outdir

    make_outdir(outdir)  # a folder that cannot be made is named, before any GL work
    check_writable(outdir / "probe.png", None, "demo pictures")
    from ..demos._common import report_to

    with context(args) as gpu:
        print(f"renderer: {gpu.caps.renderer}")
        for name in names:
            t0 = time.perf_counter()
            kwargs = ({"size": args.size} if args.size else {}) | extra
            report_to(_Reporter(name))
            try:
                written = DEMOS[name].run(gpu, outdir, **kwargs)
            finally:
                report_to(None)
            dt = time.perf_counter() - t0
            for path in written:
                print(f"{name}: wrote {path}")
            print(f"{name}: done in {dt:.1f} s")
    return 0
