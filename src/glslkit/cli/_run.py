"""Verbs that run the project's own workloads: demo, bench."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from ._common import UsageProblem, _context


def demo(args: argparse.Namespace) -> int:
    from ..demos import DEMOS

    if args.list:
        width = max(len(n) for n in DEMOS)
        for name, mod in DEMOS.items():
            print(f"{name:<{width}}  {mod.TITLE}")
        return 0
    if args.name and args.name not in DEMOS:
        raise UsageProblem(f"no demo {args.name!r}; the demos are: {', '.join(DEMOS)}")
    names = [args.name] if args.name else list(DEMOS)
    extra = {
        k: getattr(args, k) for k in ("steps", "variant", "pattern") if getattr(args, k) is not None
    }
    if extra and not args.name:
        raise UsageProblem(f"--{next(iter(extra))} needs a demo name (life or life3d)")
    if extra:
        import inspect

        accepted = inspect.signature(DEMOS[args.name].run).parameters
        wrong = [k for k in extra if k not in accepted]
        if wrong:
            raise UsageProblem(f"demo {args.name} takes no --{wrong[0]}")
    if "variant" in extra:
        from ..life import VARIANTS

        if extra["variant"] not in VARIANTS:
            raise UsageProblem(
                f"--variant {extra['variant']!r}: the variants are {', '.join(VARIANTS)}"
            )
    outdir = Path(args.output)
    with _context(args) as gpu:
        print(f"renderer: {gpu.caps.renderer}")
        for name in names:
            t0 = time.perf_counter()
            kwargs = ({"size": args.size} if args.size else {}) | extra
            written = DEMOS[name].run(gpu, outdir, **kwargs)
            dt = time.perf_counter() - t0
            for path in written:
                print(f"{name}: wrote {path}")
            print(f"{name}: done in {dt:.1f} s")
    return 0


def bench(args: argparse.Namespace) -> int:
    from ..benchmarks import BENCHMARKS

    if args.list:
        for name, mod in BENCHMARKS.items():
            print(f"{name:<8}  {mod.TITLE}")
        return 0
    if args.name and args.name not in BENCHMARKS:
        raise UsageProblem(
            f"no benchmark {args.name!r}; the benchmarks are: {', '.join(BENCHMARKS)}"
        )
    from ..life import VARIANTS

    for v in args.variant or ():
        if v not in VARIANTS:
            raise UsageProblem(f"--variant {v!r}: the variants are {', '.join(VARIANTS)}")
    names = [args.name] if args.name else list(BENCHMARKS)
    results = []
    with _context(args) as gpu:
        for name in names:
            mod = BENCHMARKS[name]
            if not args.json:
                print(f"== {name}: {mod.TITLE}", flush=True)
            kwargs: dict = {"size": args.size} if args.size else {}
            if name == "life":
                if args.steps:
                    kwargs["steps"] = args.steps
                if args.variant:
                    kwargs["variants"] = tuple(args.variant)
            result = mod.run(gpu, **kwargs)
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
