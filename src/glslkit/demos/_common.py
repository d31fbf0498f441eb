"""Shared by the demos: their .glsl files as package data, and an output folder."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from .. import worker
from .._resources import load_shader
from ..errors import InputError

if TYPE_CHECKING:
    from ..gpu import Context, Effect


def shader_path(name: str) -> Path:
    return load_shader(f"demos/{name}")


def load(gpu: Context, name: str, **defines: str) -> Effect:
    return gpu.effect(shader_path(name), defines=defines or None)


Reporter = Callable[[str, int, int], None]
_REPORTER: list[Reporter | None] = [None]


def report_to(reporter: Reporter | None) -> None:
    """Where `progress` goes: reporter(what, done, total), set by a front end (None: nowhere)."""
    _REPORTER[0] = reporter


def progress(what: str, done: int, total: int) -> None:
    """A long demo tells its front end how far it is (`done` of `total` units of `what`), and
    a supervising parent what it was doing should it time out."""
    worker.status(f"{what}: {done} of {total}")
    if _REPORTER[0] is not None:
        _REPORTER[0](what, done, total)


def outdir(path: Path) -> Path:
    """The demo's output folder, made (InputError naming it where it cannot be)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            f"cannot make the output folder: {exc.strerror or exc}", path=str(path)
        ) from None
    return path
