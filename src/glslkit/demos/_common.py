"""Shared by the demos: their .glsl files as package data, and an output folder."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from .._resources import load_shader
from ..errors import InputError

if TYPE_CHECKING:
    from ..gpu import Context, Effect


def shader_path(name: str) -> Path:
    return load_shader(f"demos/{name}")


def load(gpu: Context, name: str, **defines: str) -> Effect:
    return gpu.effect(shader_path(name), defines=defines or None)


def outdir(path: Path) -> Path:
    """The demo's output folder, made (InputError naming it where it cannot be)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            f"cannot make the output folder: {exc.strerror or exc}", path=str(path)
        ) from None
    return path
