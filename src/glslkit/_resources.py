"""Package data: the product's .glsl files, loaded with importlib.resources."""

from __future__ import annotations

from importlib.resources import as_file, files
from pathlib import Path


def load_shader(relative: str) -> Path:
    """Path of a .glsl file shipped in the package, e.g. 'life/fetch.glsl'."""

    with as_file(files("glslkit").joinpath(relative)) as p:
        return Path(p)


def read_shader(relative: str) -> str:
    """Text of a .glsl file shipped in the package."""

    return files("glslkit").joinpath(relative).read_text(encoding="utf-8")
