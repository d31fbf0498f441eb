"""Shared by the demos: their .glsl files as package data, and an output folder."""

from __future__ import annotations

from importlib.resources import as_file, files
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..gpu import Context, Effect


def shader_path(name: str) -> Path:
    with as_file(files("glslkit.demos").joinpath(name)) as p:
        return Path(p)


def load(gpu: Context, name: str, **defines: str) -> Effect:
    return gpu.effect(shader_path(name), defines=defines or None)


def outdir(path: Path) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    return path
