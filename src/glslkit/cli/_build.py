"""What the verbs share besides the job (cli/_job.py): the context, notes, counts in words."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .._words import plural
from ..gpu import Context
from ..scene import require_files

__all__ = ["context", "note", "pipeline_files", "plural", "require_files"]


QUIET = {"on": False}  # -q: set once by the CLI's entry for the verb it runs


def note(text: str) -> None:
    """A note on stderr, as every verb prints them; none with -q."""
    if not QUIET["on"]:
        print(f"note: {text}", file=sys.stderr)


def context(args: argparse.Namespace) -> Context:
    """The context on the device the flags name (--device, else GLSLKIT_DEVICE, else auto)."""
    return Context(device=getattr(args, "device", None))


def pipeline_files(spec: Any) -> list[str]:
    """A pipeline file and every file its passes read (effects, input images, buffers)."""
    return spec.files()
