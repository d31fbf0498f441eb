"""`glslkit VERB ...`: exit 0 ok, 1 bad shader or input, 2 usage, 3 no usable GL 4 driver."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from collections.abc import Sequence
from types import ModuleType

from ..errors import GlslkitError, InputError, ShaderError, UsageError

EXIT_OK, EXIT_INPUT, EXIT_USAGE, EXIT_DRIVER = 0, 1, 2, 3


VERBS = (
    "info",
    "check",
    "compile",
    "render",
    "capture",
    "dispatch",
    "debug",
    "layout",
    "demo",
    "bench",
    "watch",
)


def _verbs(only: str | None = None) -> dict[str, ModuleType]:
    import importlib

    names = [only] if only in VERBS else list(VERBS)
    return {n: importlib.import_module(f"._{n}", __name__) for n in names}


def create_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser; with `only`, just that verb's subparser is built (the others' help text
    imports the demo and benchmark registries, which a render does not need)."""
    from .. import __version__

    verbs = _verbs(only)
    parser = argparse.ArgumentParser(
        prog="glslkit",
        description="The OpenGL 4 programmable pipeline, headless: compile, render, capture, "
        "dispatch and measure GLSL 4.x effects.",
        epilog="Exit codes: 0 ok, 1 shader or input error, 2 usage error, 3 no usable OpenGL 4 driver. "
        "Examples:\n  " + "\n  ".join(m.EXAMPLE for m in verbs.values()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"glslkit {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB", required=True)
    for name, mod in verbs.items():
        p = sub.add_parser(name, help=mod.HELP, description=f"{mod.HELP}. Example: {mod.EXAMPLE}")
        mod.add_arguments(p)
        p.set_defaults(module=mod)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
    print(f"warning: {message}", file=sys.stderr)


def report(verb: str, exc: BaseException) -> int:
    """Print an error the way the CLI contract says; its exit code."""
    if isinstance(exc, ShaderError):
        print(str(exc), file=sys.stderr)
        return EXIT_INPUT
    if isinstance(exc, InputError) and exc.where:
        print(exc.format(), file=sys.stderr)
        return exc.exit_code
    if isinstance(exc, GlslkitError):
        print(f"glslkit {verb}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    raise exc


def _run(args: argparse.Namespace) -> int:
    previous = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        return int(args.module.run(args) or 0)
    except GlslkitError as exc:
        return report(args.verb, exc)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `glslkit info | head`: the reader left; that is not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # a write to stdout on a full disk, /dev/full ...
        if exc.errno is not None:
            print(f"glslkit {args.verb}: error: {exc.strerror}", file=sys.stderr)
            return EXIT_INPUT
        raise
    finally:
        warnings.showwarning = previous


def main(argv: Sequence[str] | None = None, *, isolate: bool = False) -> int:
    """Parse and run a verb. With `isolate` (the console command), the work runs in a worker
    process that --timeout and Ctrl-C can stop (see glslkit.worker)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    verb = argv[0] if argv and argv[0] in VERBS else None
    parser = create_parser(verb)
    try:
        args = parser.parse_args(argv)

    except SystemExit as exc:  # argparse: --help is 0, bad usage is 2
        return int(exc.code or 0)
    timeout = getattr(args, "timeout", 0.0) or 0.0
    if isolate and timeout and args.verb not in ("info", "watch"):
        from ..worker import isolate as run_isolated

        paths = getattr(args.module, "output_paths", lambda a: [])(args)
        return run_isolated(
            lambda: _run(args), timeout=timeout, outputs=paths, label=f"glslkit {args.verb}"
        )
    return _run(args)


def console() -> int:
    """The `glslkit` command. It leaves with os._exit once its output is flushed: every file was
    committed by then, and tearing down numpy and a GL driver costs a cold render 10-30 ms."""
    try:
        code = main(isolate=True)
    except KeyboardInterrupt:
        code = 130
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (BrokenPipeError, OSError):
        pass
    os._exit(code)


__all__ = [
    "EXIT_DRIVER",
    "EXIT_INPUT",
    "EXIT_OK",
    "EXIT_USAGE",
    "UsageError",
    "console",
    "create_parser",
    "main",
]
