"""What the verbs share besides the job (cli/_job.py): the context, notes, counts in words."""

from __future__ import annotations

import argparse
import sys

from ..gpu import Context
from ..scene import require_files

__all__ = ["context", "note", "plural", "require_files"]


def note(text: str) -> None:
    """A note on stderr, as every verb prints them."""
    print(f"note: {text}", file=sys.stderr)


def context(args: argparse.Namespace) -> Context:
    """The context on the device the flags name (--device, else GLSLKIT_DEVICE, else auto)."""
    return Context(device=getattr(args, "device", None))


_PLURALS = {"vertex": "vertices", "index": "indices", "pass": "passes"}


def plural(n: int, word: str) -> str:
    """'1 primitive', '2 primitives', '3 vertices'."""
    return f"{n} {word}" if n == 1 else f"{n} {_PLURALS.get(word, word + 's')}"
