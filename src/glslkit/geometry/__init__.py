"""Built-in meshes, mesh files and the orbit camera. Pure numpy, no GL."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError
from ._camera import OrbitCamera, look_at, perspective, projected_radius_px
from ._files import FILE_SUFFIXES, load_mesh_file
from ._mesh import (
    ATTRIBUTES,
    PATCH_ORDERS,
    Mesh,
    Primitive,
    make_mesh,
    quads_as_triangles,
    reorder_patches,
    smooth_normals,
)
from ._shapes import (
    bezier_patch,
    cube,
    fullscreen,
    icosahedron,
    plane,
    quad_grid,
    quad_patch,
    teapot,
    uv_sphere,
    vertices,
)
from ._write import MESH_SUFFIXES, write_mesh

if TYPE_CHECKING:
    from ._scene import Scene, ssao_scene

sphere = uv_sphere  # the CLI's name for it


def __getattr__(name: str) -> Any:
    """Scene and ssao_scene (the SSAO case study's room), loaded on first use: 3 ms off every
    cold start that does not draw it."""
    if name in ("Scene", "ssao_scene"):
        from . import _scene

        return getattr(_scene, name)
    raise AttributeError(f"module 'glslkit.geometry' has no attribute {name!r}")


BUILTIN: dict[str, Callable[[], Mesh]] = {
    "icosahedron": icosahedron,
    "quad": quad_patch,
    "bezier-patch": bezier_patch,
    "teapot": teapot,
    "quad-grid": quad_grid,
    "cube": cube,
    "sphere": uv_sphere,
    "plane": plane,
    "fullscreen": fullscreen,
}


def builtin(name: str) -> Mesh | None:
    """The built-in mesh `name` (one of BUILTIN, or `vertices:N`: N attribute-less vertices for a
    shader that builds its geometry from gl_VertexID), or None for any other name."""
    if name in BUILTIN:
        return BUILTIN[name]()
    m = re.fullmatch(r"vertices:(\d+)", name)
    return vertices(int(m.group(1))) if m else None


def is_builtin(name: str) -> bool:
    """Whether `name` names a built-in mesh (see builtin), without making it."""
    return name in BUILTIN or re.fullmatch(r"vertices:\d+", name) is not None


BUILTIN_NAMES = ", ".join([*BUILTIN, "vertices:N"])  # for help and messages


def mesh(name_or_path: str | Path) -> Mesh:
    """A built-in mesh by name (see builtin), or a mesh file by path."""
    key = str(name_or_path)
    made = builtin(key)
    if made is not None:
        return made
    if Path(key).suffix.lower() in FILE_SUFFIXES:
        return load_mesh_file(key)
    names = BUILTIN_NAMES
    raise InputError(
        f"unknown mesh {key!r}: use one of {names}, or a path to {'/'.join(FILE_SUFFIXES)}"
    )


__all__ = [
    "ATTRIBUTES",
    "BUILTIN",
    "BUILTIN_NAMES",
    "FILE_SUFFIXES",
    "MESH_SUFFIXES",
    "Mesh",
    "OrbitCamera",
    "PATCH_ORDERS",
    "Primitive",
    "Scene",
    "bezier_patch",
    "builtin",
    "cube",
    "fullscreen",
    "icosahedron",
    "is_builtin",
    "load_mesh_file",
    "look_at",
    "make_mesh",
    "mesh",
    "perspective",
    "plane",
    "projected_radius_px",
    "quad_grid",
    "quad_patch",
    "quads_as_triangles",
    "reorder_patches",
    "smooth_normals",
    "sphere",
    "ssao_scene",
    "teapot",
    "uv_sphere",
    "vertices",
    "write_mesh",
]
