"""`glslkit watch`: re-render on every save of the effect or anything it includes."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..errors import GlslkitError, UsageError
from ..images import Outputs
from . import _args
from ._build import context, load, require_files

HELP = "live preview on every save (includes too): a browser page (--serve), a window (--window) or a PNG; the last good frame kept, errors mapped"
EXAMPLE = "glslkit watch examples/icosphere.glsl --set innerTess=4 --set outerTess=4 --serve 8000"


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ._render import add_arguments as render_arguments

    render_arguments(p)
    for action in p._actions:
        if action.dest == "output":  # a page or a window needs no file
            action.required = False
            action.help = (
                "the PNG rewritten on every good save (not needed with --serve or --window)"
            )
    p.add_argument("--interval", type=_args.seconds, default=0.02,
                   help="seconds between looks at the files (default 0.02)")  # fmt: skip
    p.add_argument("--duration", type=_args.seconds, default=None, metavar="SECONDS",
                   help="stop after this many seconds (default: run until Ctrl-C)")  # fmt: skip
    p.add_argument("--serve", nargs="?", const="127.0.0.1:0", default=None, metavar="[HOST:]PORT",
                   help="serve a live page of the frame, errors and uniform controls (default 127.0.0.1, a free port)")  # fmt: skip
    p.add_argument(
        "--allow-remote",
        action="store_true",
        help="--serve: allow binding to an address other than localhost",
    )
    p.add_argument(
        "--window",
        action="store_true",
        help="show the frame in a native window (needs glfw and a display)",
    )
    for action in p._actions:
        if action.dest == "timeout":
            action.default = (
                0.0  # a watch runs until stopped; each render is bounded by the page instead
            )


def watched_files(args: argparse.Namespace, fx, failed_paths: set[Path]) -> list[Path]:  # noqa: ANN001
    files = [Path(p.split("#", 1)[0]) for p in args.effect]
    if fx is not None:
        files += [Path(f) for f in fx.source.paths]
    files += sorted(failed_paths)
    return list(dict.fromkeys(files))


def run(args: argparse.Namespace) -> int:
    require_files(args.effect)
    if args.serve is not None and args.window:
        raise UsageError("--serve or --window: one at a time")
    if args.serve is not None:
        from ..live._server import serve

        return serve(args)
    if args.window:
        from ..live._window import window

        return window(args)
    if args.output is None:
        raise UsageError("watch needs -o OUT.png, --serve [HOST:]PORT or --window")
    if Path(args.output).suffix.lower() != ".png":
        raise UsageError(f"-o {args.output}: watch writes a .png")
    from ..live._session import stamps

    deadline = time.monotonic() + args.duration if args.duration else None
    with context(args) as gpu:
        state = {"fx": None, "include_errors": set()}
        seen: dict[Path, int] = {}
        print(f"watching {', '.join(args.effect)} -> {args.output} ({gpu.caps.renderer}); Ctrl-C to stop",
              flush=True)  # fmt: skip
        try:
            while deadline is None or time.monotonic() < deadline:
                files = watched_files(args, state["fx"], state["include_errors"])
                now = stamps(files)
                if now != seen:
                    _once(gpu, args, state)
                    seen = stamps(watched_files(args, state["fx"], state["include_errors"]))
                time.sleep(args.interval)
        except KeyboardInterrupt:
            pass
        if state["fx"] is not None:
            state["fx"].release()
    return 0


def _once(gpu, args: argparse.Namespace, state: dict) -> None:  # noqa: ANN001
    from ._render import _draw_all

    stamp = time.strftime("%H:%M:%S")
    good = state["fx"]
    try:
        fx = load(gpu, args)
    except GlslkitError as exc:
        path = getattr(exc, "path", None)
        diags = getattr(exc, "diagnostics", [])
        state["include_errors"] = {
            Path(p) for p in [path, *(d.path for d in diags)] if p and Path(p).exists()
        }
        text = str(exc) if diags else (exc.format() if hasattr(exc, "format") else str(exc))
        print(f"[{stamp}] {text}\n[{stamp}] kept the last good program; {args.output} is unchanged",
              file=sys.stderr, flush=True)  # fmt: skip
        return
    state["include_errors"] = set()
    outputs = Outputs()
    try:
        outputs.check(args.output, (".png",), "image")
        stats, _ = _draw_all(gpu, fx, args, outputs)
        outputs.commit()
    except GlslkitError as exc:
        outputs.abort()
        print(
            f"[{stamp}] {exc.format() if hasattr(exc, 'format') else exc}",
            file=sys.stderr,
            flush=True,
        )
        fx.release()
        return
    if good is not None:
        good.release()
    state["fx"] = fx
    n = stats.primitives
    print(f"[{stamp}] rendered {args.output} ({n} primitive{'s' * (n != 1)})", flush=True)
