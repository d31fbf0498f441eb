"""Built-in meshes, mesh files and the orbit camera. Pure numpy, no GL."""

from __future__ import annotations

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


def mesh(name_or_path: str | Path) -> Mesh:
    """A built-in mesh by name, or a mesh file by path."""
    key = str(name_or_path)
    if key in BUILTIN:
        return BUILTIN[key]()
    if Path(key).suffix.lower() in FILE_SUFFIXES:
        return load_mesh_file(key)
    names = ", ".join(BUILTIN)
    raise InputError(
        f"unknown mesh {key!r}: use one of {names}, or a path to {'/'.join(FILE_SUFFIXES)}"
    )


__all__ = [
    "ATTRIBUTES",
    "BUILTIN",
    "FILE_SUFFIXES",
    "MESH_SUFFIXES",
    "Mesh",
    "OrbitCamera",
    "PATCH_ORDERS",
    "Primitive",
    "Scene",
    "bezier_patch",
    "cube",
    "fullscreen",
    "icosahedron",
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
    "write_mesh",
]
