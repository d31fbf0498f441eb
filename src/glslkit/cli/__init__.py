"""`glslkit VERB ...`: exit 0 ok, 1 bad shader or input, 2 usage, 3 no usable GL 4 driver."""

from __future__ import annotations

import argparse
import contextlib
import difflib
import importlib
import os
import re
import sys
import warnings
from collections.abc import Sequence
from types import ModuleType
from typing import Any

from .._version import __version__
from ..errors import GlslkitError, UsageError
from ..worker import isolate as run_isolated
from ..worker import isolated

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

    names = [only] if only in VERBS else list(VERBS)
    return {n: importlib.import_module(f"._{n}", __name__) for n in names}


def create_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser; with `only`, just that verb's subparser is built (the others' help text
    imports the demo and benchmark registries, which a render does not need)."""

    verbs = _verbs(only)
    parser = argparse.ArgumentParser(
        prog="glslkit",
        description="The OpenGL 4 programmable pipeline, headless: compile, render, capture, "
        "dispatch and measure GLSL 4.x effects.",
        epilog="Exit codes: 0 ok, 1 shader or input error, 2 usage error, 3 no usable OpenGL 4 driver. "
        "Examples:\n  " + "\n  ".join(m.EXAMPLE for m in verbs.values()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=False,
    )
    parser.add_argument("--version", action="version", version=f"glslkit {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB", required=True)
    for name, mod in verbs.items():
        # no prefixes: `--time 1` must not quietly mean `--timeout 1`
        p = sub.add_parser(name, help=mod.HELP, description=f"{mod.HELP}. Example: {mod.EXAMPLE}",
                           allow_abbrev=False)  # fmt: skip
        p.add_argument("-q", "--quiet", action="store_true",
                       help="no notes, warnings or progress bars: only results and errors")  # fmt: skip
        mod.add_arguments(p)
        p.set_defaults(module=mod)
    return parser


def verb_parser(parser: argparse.ArgumentParser, verb: str) -> argparse.ArgumentParser:
    """The subparser of `verb`."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices[verb]
    raise KeyError(verb)


def _dashed_values(sub: argparse.ArgumentParser, argv: list[str]) -> list[str]:
    """`--orbit -30,20` as `--orbit=-30,20`: argparse takes a value that starts with a dash
    and is no plain number for a flag of its own ('expected one argument')."""
    takes = {o for a in sub._actions if a.option_strings and a.nargs != 0 for o in a.option_strings}
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in takes and i + 1 < len(argv) and re.match(r"-[\d.]", argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
            continue
        out.append(argv[i])
        i += 1
    return out


def given_flags(sub: argparse.ArgumentParser, args: argparse.Namespace) -> frozenset[str]:
    """The options whose value differs from the verb's default: the flags the user gave."""
    return frozenset(a.dest for a in sub._actions if a.option_strings and a.dest != "help"
                     and getattr(args, a.dest, a.default) != a.default)  # fmt: skip


def takers(flag: str) -> list[str]:
    """The verbs whose parser has `flag` (e.g. '--sweep' -> ['render'])."""
    parser = create_parser()
    return [v for v in VERBS if flag in verb_parser(parser, v)._option_string_actions]


def _unknown_flag(verb: str, argv: list[str]) -> str | None:
    """'--stats is not a watch flag; render takes it' for the first flag `verb` lacks."""
    sub = verb_parser(create_parser(verb), verb)
    for arg in argv[1:]:
        if not arg.startswith("--") or arg == "--":
            continue
        flag = arg.split("=", 1)[0]
        known = sub._option_string_actions
        if flag in known:
            continue
        others = [v for v in takers(flag) if v != verb]
        if others:
            return f"glslkit {verb}: error: {flag} is not a {verb} flag; {', '.join(others)} take{'s' * (len(others) == 1)} it"

        close = difflib.get_close_matches(flag, list(known), n=1)
        hint = f"; did you mean {close[0]}?" if close else ""
        return (
            f"glslkit {verb}: error: unknown flag {flag}{hint} (glslkit {verb} --help lists them)"
        )
    return None


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    from ._build import QUIET

    if not QUIET["on"]:
        print(f"warning: {message}", file=sys.stderr)


def report(verb: str, exc: BaseException) -> int:
    """Print an error the way the CLI contract says (GlslkitError.format); its exit code."""
    if isinstance(exc, GlslkitError):
        print(exc.format(f"glslkit {verb}"), file=sys.stderr)
        return exc.exit_code
    raise exc


class _ReaderMayLeave:
    """stdout that outlives its reader: once `| head` has closed the pipe, the rest is dropped
    (the descriptor pointed at /dev/null) and the verb runs on to its own exit status."""

    def __init__(self, stream: Any):
        self._stream = stream

    def write(self, text: str) -> int:
        try:
            return int(self._stream.write(text))
        except BrokenPipeError:
            self._gone()
            return len(text)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._gone()

    def _gone(self) -> None:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), self._stream.fileno())

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _run(args: argparse.Namespace) -> int:
    from ._build import QUIET

    QUIET["on"] = bool(getattr(args, "quiet", False))
    previous = warnings.showwarning
    warnings.showwarning = _show_warning
    stdout = sys.stdout
    if not isinstance(stdout, _ReaderMayLeave):
        sys.stdout = _ReaderMayLeave(stdout)
    try:
        return int(args.module.run(args) or 0)
    except GlslkitError as exc:
        return report(args.verb, exc)
    except KeyboardInterrupt:
        if not isolated():  # in the isolated worker, the parent says why it stopped
            print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `glslkit info | head`: the reader left; that is not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except MemoryError:  # numpy's buffer for a read-back or a picture did not fit
        print(f"glslkit {args.verb}: error: out of memory: a size, count or file too large for "
              "this machine; make it smaller", file=sys.stderr)  # fmt: skip
        return EXIT_INPUT
    except OSError as exc:  # a write to stdout on a full disk, /dev/full ...
        if exc.errno is not None:
            print(f"glslkit {args.verb}: error: {exc.strerror}", file=sys.stderr)
            return EXIT_INPUT
        raise
    finally:
        warnings.showwarning = previous
        sys.stdout = stdout


def main(argv: Sequence[str] | None = None, *, isolate: bool = False) -> int:
    """Parse and run a verb. With `isolate` (the console command), the work runs in a worker
    process that --timeout and Ctrl-C can stop (see glslkit.worker)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    verb = argv[0] if argv and argv[0] in VERBS else None
    if verb is not None:
        wrong = _unknown_flag(verb, argv)
        if wrong is not None:
            print(wrong, file=sys.stderr)
            return EXIT_USAGE
    parser = create_parser(verb)
    if verb is not None:
        argv = _dashed_values(verb_parser(parser, verb), argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help is 0, bad usage is 2
        return int(exc.code or 0)
    args.given = given_flags(verb_parser(parser, args.verb), args)
    timeout = getattr(args, "timeout", 0.0) or 0.0
    if isolate and timeout and args.verb not in ("info", "watch"):
        paths: list[str] = getattr(args.module, "output_paths", lambda a: [])(args)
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
