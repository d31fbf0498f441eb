"""`glslkit watch`: re-render on every save of the effect or anything it includes."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from typing import TYPE_CHECKING, Any

from .._words import plural
from ..errors import UsageError
from ..gpu import Context
from ..images import Outputs
from . import _args, _flags
from ._build import note
from ._job import job_from_args

if TYPE_CHECKING:
    from ..live import LiveOptions
    from ..scene import Job

HELP = "live preview on every save (includes too): a browser page (--serve), a window (--window) or a PNG; the last good frame kept, errors mapped"
EXAMPLE = "glslkit watch examples/icosphere.glsl --set innerTess=4 --set outerTess=4 --serve 8000"


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    _flags.mesh(p)
    _flags.camera(p)
    _flags.inputs(p)
    _flags.draw(p)
    _flags.output(p, required=False,
                  help="the PNG rewritten on every good save (with --window: where S saves)")  # fmt: skip
    _flags.alpha(p)
    _flags.frames(p, help="with playback: loop time over N frames at --fps (default: no loop)")
    _flags.debug(p)
    p.add_argument("--interval", type=_args.seconds, default=0.02,
                   help="seconds between looks at the files (default 0.02)")  # fmt: skip
    p.add_argument("--duration", type=_args.seconds, default=None, metavar="SECONDS",
                   help="stop after this many seconds (default: run until Ctrl-C)")  # fmt: skip
    p.add_argument("--serve", nargs="?", const="127.0.0.1:0", default=None, metavar="[HOST:]PORT",
                   help="serve a live page of the frame, errors and uniform controls (default 127.0.0.1, a free port)")  # fmt: skip
    p.add_argument("--allow-remote", nargs="?", const="", default=None, metavar="HOST[,HOST]",
                   help="--serve: allow binding to an address other than localhost; the page answers "
                        "only to these host names (default: this machine's own names and addresses)")  # fmt: skip
    p.add_argument("--window", action="store_true",
                   help="show the frame in a native window (needs glfw and a display)")  # fmt: skip
    _flags.device(p)
    _flags.timeout(p, help_more="; with --serve, a frame that takes longer is stopped and shown "
                                "as an error on the page, and the page keeps answering")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    from ..live import LiveOptions

    job = job_from_args(args)
    job.effect.require()
    options = LiveOptions(interval=args.interval, duration=args.duration, serve=args.serve,
                          allow_remote=args.allow_remote, save=args.output,
                          timeout=args.timeout)  # fmt: skip
    if args.serve is not None and args.window:
        raise UsageError("--serve or --window: one at a time")
    if args.serve is None and "timeout" in getattr(args, "given", ()):
        raise UsageError("--timeout: watch bounds frames with --serve (its renderer is a process "
                         "it can stop); a window and -o draw in this process")  # fmt: skip
    if args.serve is not None:
        from ..live._server import serve

        return serve(job, options, on_note=note)
    if args.window:
        from ..live._window import window

        return window(job, options, on_note=note)
    if args.output is None:
        raise UsageError("watch needs -o OUT.png, --serve [HOST:]PORT or --window")
    return _to_file(job, options)


def _to_file(job: Job, options: LiveOptions) -> int:
    """-o: the live session's frame written to the PNG after every good save."""
    from ..live import LiveSession

    out = options.save
    assert out is not None
    with Outputs(job.files()) as check:
        check.check(out, (".png",), "image")
    deadline = time.monotonic() + options.duration if options.duration else None
    with Context(device=job.device) as gpu:
        session = LiveSession(gpu, job, on_note=note)
        print(f"watching {job.effect.name} -> {out} ({gpu.caps.renderer}); Ctrl-C to stop",
              flush=True)  # fmt: skip
        try:
            while deadline is None or time.monotonic() < deadline:
                if session.poll() and session.error is None:
                    _write(session, out)
                time.sleep(options.interval)
        except KeyboardInterrupt:
            pass
        finally:
            session.close()
    return 0


def _write(session: Any, out: str) -> None:
    before = session.frame.id if session.frame is not None else 0
    # a long draw holds the main thread in the driver, where KeyboardInterrupt cannot reach
    # it: Ctrl-C ends the process at once meanwhile (the shell's 130), nothing being written
    previous = signal.signal(signal.SIGINT, signal.SIG_DFL)
    try:
        frame = session.render()
    finally:
        signal.signal(signal.SIGINT, previous)
    stamp = time.strftime("%H:%M:%S")
    if frame is None or frame.id == before:  # the draw failed: the session printed why
        print(f"[{stamp}] {session.error['text'] if session.error else 'nothing drawn'}\n"
              f"[{stamp}] {out} is unchanged", file=sys.stderr, flush=True)  # fmt: skip
        return
    image = next(iter(frame.images.values()))
    with Outputs(session.inputs()) as outputs:  # a pipeline's inputs are known once loaded
        outputs.check(out, (".png",), "image")
        outputs.save(out, image)
    n = frame.primitives
    print(f"[{stamp}] rendered {out} ({plural(n, 'primitive')})", flush=True)
