"""Meshes from files (.obj, .ply, .stl, .gltf/.glb, .off) through trimesh."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ._mesh import Mesh, make_mesh

FILE_SUFFIXES = (".obj", ".ply", ".stl", ".gltf", ".glb", ".off")


def load_mesh_file(path: str | Path) -> Mesh:
    path = Path(path)
    if not path.is_file():
        raise InputError("mesh file not found", path=str(path))
    try:
        import trimesh
    except ImportError:
        raise InputError(
            "reading mesh files needs trimesh: pip install 'glslkit[mesh]'", path=str(path)
        ) from None
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds; all mean "bad file"
        raise InputError(f"cannot read mesh: {exc}", path=str(path)) from None
    if not hasattr(loaded, "faces") or len(loaded.vertices) == 0:
        raise InputError("the file holds no triangle mesh", path=str(path))
    uv = None
    visual = getattr(loaded, "visual", None)
    if (
        visual is not None
        and getattr(visual, "uv", None) is not None
        and len(visual.uv) == len(loaded.vertices)
    ):
        uv = np.asarray(visual.uv)
    return make_mesh(
        path.stem,
        np.asarray(loaded.vertices),
        normals=np.asarray(loaded.vertex_normals),
        texcoords=uv,
        indices=np.asarray(loaded.faces),
    )
