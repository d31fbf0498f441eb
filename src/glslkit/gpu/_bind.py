"""Matching a mesh's attributes to a program's vertex inputs, and draw modes to stages."""

from __future__ import annotations

import re

from ..errors import InputError
from ..geometry import Mesh

_PREFIXES = ("in_", "a_", "v_", "i_", "attr_", "vertex_", "in", "a", "v", "i", "attr")
_ALIASES = {
    "position": "position", "pos": "position", "vertex": "position", "p": "position", "vert": "position",
    "normal": "normal", "norm": "normal", "n": "normal", "normals": "normal",
    "texcoord": "texcoord", "texcoords": "texcoord", "texcoord0": "texcoord", "uv": "texcoord",
    "st": "texcoord", "tex": "texcoord", "texturecoord": "texcoord", "uv0": "texcoord",
    "color": "color", "colour": "color", "col": "color", "color0": "color", "rgba": "color",
}  # fmt: skip
LOCATION_CONVENTION = {0: "position", 1: "normal", 2: "texcoord", 3: "color"}


def attribute_key(name: str) -> str | None:
    """'in_Position', 'inPosition', 'aPos', 'a_position', 'position' -> 'position'."""
    base = re.sub(r"\[\d*\]$", "", name)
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
    attributes: dict[str, tuple[int, bool]], mesh: Mesh, explicit: set[str], effect_name: str
) -> dict[str, str]:
    """Vertex input name -> mesh attribute key; `attributes` maps name -> (location, _)."""
    out: dict[str, str] = {}
    for name, (location, _) in attributes.items():
        if name.startswith("gl_"):
            continue
        key = attribute_key(name)
        if (key is None or key not in mesh.attributes) and name in explicit:
            key = LOCATION_CONVENTION.get(location, key)
        if key is None or key not in mesh.attributes:
            has = ", ".join(f"{k} ({v.shape[1]})" for k, v in mesh.attributes.items())
            why = f"it reads as '{key}'" if key else "its name matches no mesh attribute"
            raise InputError(
                f"{effect_name}: vertex input '{name}' cannot be fed from mesh '{mesh.name}' ({why}); "
                f"the mesh has: {has}. Name the input after one of them (in_Position, in_Normal, "
                "in_TexCoord, in_Color) or give it layout(location=0..3)"
            )
        out[name] = key
    return out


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
