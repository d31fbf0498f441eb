"""Matching a mesh's attributes to a program's vertex inputs, and draw modes to stages."""

from __future__ import annotations

import re

from ..errors import InputError
from ..geometry import Mesh

_PREFIXES = (
    "in_",
    "a_",
    "v_",
    "i_",
    "attr_",
    "vertex_",
    "vs_",
    "in",
    "a",
    "v",
    "i",
    "attr",
    "vertex",
)
_ALIASES = {
    "position": "position", "pos": "position", "vertex": "position", "p": "position", "vert": "position",
    "positions": "position", "xyz": "position", "coord": "position", "coords": "position",
    "normal": "normal", "norm": "normal", "n": "normal", "normals": "normal", "nrm": "normal",
    "texcoord": "texcoord", "texcoords": "texcoord", "uv": "texcoord", "st": "texcoord",
    "tex": "texcoord", "texturecoord": "texcoord", "texturecoords": "texcoord", "texcoordinate": "texcoord",
    "texturecoordinate": "texcoord", "tc": "texcoord", "uvs": "texcoord",
    "color": "color", "colour": "color", "col": "color", "rgba": "color", "colors": "color",
    "colours": "color", "rgb": "color", "vertexcolor": "color",
}  # fmt: skip


def attribute_key(name: str) -> str | None:
    """'in_Position', 'inPosition', 'aPos', 'a_position', 'in_texcoord_0', 'Texcoord' -> a mesh key."""
    base = re.sub(r"\[\d*\]$", "", name)
    base = re.sub(r"_?\d+$", "", base) or base  # in_texcoord_0, uv0, Color0
    candidates = [base]
    for prefix in _PREFIXES:
        if base.startswith(prefix) and len(base) > len(prefix):
            rest = base[len(prefix) :]
            if prefix.endswith("_") or rest[0].isupper() or rest[0] == "_":
                candidates.append(rest.lstrip("_"))
    for c in candidates:
        key = _ALIASES.get(c.lower())
        if key:
            return key
    return None


def match_attributes(
    attributes: dict[str, int], mesh: Mesh, effect_name: str
) -> tuple[dict[str, str], list[str]]:
    """(vertex input name -> mesh attribute key, notes); `attributes` maps name -> location.

    An input is fed by its own name (custom --attr arrays), else by what its name means
    (in_Position, aPos, Texcoord...). A name that means nothing is fed the position only at
    location 0; anywhere else it is an error rather than a guess (a tutorial's `aOffset` at
    location 2 is not a texcoord).
    """
    out: dict[str, str] = {}
    notes: list[str] = []
    for name, location in attributes.items():
        if name.startswith("gl_"):
            continue
        if name in mesh.attributes:
            out[name] = name
            continue
        key = attribute_key(name)
        if key is None and location == 0:
            key = "position"
            if not name.startswith("_gk_"):  # glslkit's own input needs no word
                notes.append(f"vertex input '{name}' at location 0 is fed the mesh's positions")
        has = ", ".join(f"{k} ({v.shape[1]})" for k, v in mesh.attributes.items())
        if key is None:
            raise InputError(
                f"{effect_name}: vertex input '{name}' (location {location}) matches no attribute "
                f"of mesh '{mesh.name}' (it has: {has}). Give it an array with "
                f"--attr {name}=FILE.npy[:DIVISOR] (per instance with a divisor), or name it after "
                "one of position, normal, texcoord, color (in_Position, aNormal, ...)"
            )
        if key not in mesh.attributes:
            raise InputError(
                f"{effect_name}: vertex input '{name}' reads as the mesh's {key}, and mesh "
                f"'{mesh.name}' has none (it has: {has}); use a mesh with {key}s or --attr {name}=FILE.npy"
            )
        out[name] = key
    return out, notes


MODES = (
    "points", "lines", "line_strip", "line_loop", "lines_adjacency", "line_strip_adjacency",
    "triangles", "triangle_strip", "triangle_fan", "triangles_adjacency",
    "triangle_strip_adjacency", "patches",
)  # fmt: skip


def assembled_primitive(mode: str) -> str:
    """The primitive a geometry shader would receive from a draw of `mode`."""
    if mode == "points":
        return "points"
    if mode in ("lines_adjacency", "line_strip_adjacency"):
        return "lines_adjacency"
    if mode in ("triangles_adjacency", "triangle_strip_adjacency"):
        return "triangles_adjacency"
    if mode.startswith("line"):
        return "lines"
    return "triangles"
