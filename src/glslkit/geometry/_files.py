"""Meshes from files (.obj, .ply, .stl, .gltf/.glb, .off) through trimesh, with the normals,
texcoords and colours the file has (computed normals only where it has none)."""

from __future__ import annotations

import io
import logging
from pathlib import Path
from typing import Any

import numpy as np

from .._files import read_bytes
from ..errors import InputError
from ._mesh import Mesh, make_mesh

FILE_SUFFIXES = (".obj", ".ply", ".stl", ".gltf", ".glb", ".off")
_TEXT = (".obj", ".off")


def load_mesh_file(path: str | Path) -> Mesh:
    path = Path(path)
    data = read_bytes(path, "mesh")
    suffix = path.suffix.lower()
    if suffix in _TEXT:
        try:
            data.decode("utf-8")
        except UnicodeDecodeError:
            raise InputError(f"is not a text {suffix[1:].upper()} file (bytes that are not UTF-8)",
                             path=str(path)) from None  # fmt: skip
    try:
        import trimesh
    except ImportError:
        raise InputError(
            "reading mesh files needs trimesh: pip install 'glslkit[mesh]'", path=str(path)
        ) from None
    logging.getLogger("trimesh").setLevel(logging.CRITICAL)  # its fallbacks print tracebacks
    try:
        loaded = trimesh.load(
            io.BytesIO(data), file_type=suffix[1:], process=False, maintain_order=True
        )
        meshes = _meshes(trimesh, loaded)
    except KeyError as exc:
        raise InputError(f"malformed {suffix[1:].upper()}: missing {exc}", path=str(path)) from None
    except Exception as exc:  # trimesh raises many kinds; all mean "bad file"
        kind = suffix[1:].upper()
        raise InputError(f"cannot read mesh: not a valid {kind} file ({type(exc).__name__}: {exc}); "
                         f"export it again, or try .obj/.ply", path=str(path)) from None  # fmt: skip
    if not meshes:
        raise InputError("the file holds no triangle mesh", path=str(path))
    return _combine(path.stem, meshes)


def _meshes(trimesh, loaded) -> list:
    """The triangle meshes of a file, in world space (a scene's transforms applied)."""
    if isinstance(loaded, trimesh.Scene):
        return [g for g in loaded.dump(concatenate=False) if hasattr(g, "faces") and len(g.faces)]
    if hasattr(loaded, "faces") and len(loaded.faces):
        return [loaded]
    return []


def _normals(m) -> np.ndarray:
    """The file's vertex normals if it has them, else area-weighted face normals (numpy)."""
    try:
        cached = "vertex_normals" in m._cache
    except Exception:
        cached = False
    v = np.asarray(m.vertices, dtype=np.float64)
    if cached:
        n = np.asarray(m.vertex_normals, dtype=np.float64)
        if n.shape == v.shape and np.all(np.isfinite(n)):
            return n
    f = np.asarray(m.faces)
    face = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])  # length = 2 x area
    out = np.zeros_like(v)
    for k in range(3):
        np.add.at(out, f[:, k], face)
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return np.where(length > 0, out / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])


def _combine(name: str, meshes: list[Any]) -> Mesh:
    positions: list[Any] = []
    normals: list[Any] = []
    uvs: list[Any] = []
    colors: list[Any] = []
    faces: list[Any] = []
    offset = 0
    has_uv = all(_uv(m) is not None for m in meshes)
    has_color = all(_colors(m) is not None for m in meshes)
    for m in meshes:
        v = np.asarray(m.vertices, dtype=np.float64)
        positions.append(v)
        normals.append(_normals(m))
        if has_uv:
            uvs.append(_uv(m))
        if has_color:
            colors.append(_colors(m))
        faces.append(np.asarray(m.faces, dtype=np.int64) + offset)
        offset += len(v)
    return make_mesh(
        name,
        np.concatenate(positions),
        normals=np.concatenate(normals),
        texcoords=np.concatenate(uvs) if has_uv else None,
        colors=np.concatenate(colors) if has_color else "auto",
        indices=np.concatenate(faces),
    )


def _uv(m) -> np.ndarray | None:
    uv = getattr(getattr(m, "visual", None), "uv", None)
    if uv is None or len(uv) != len(m.vertices):
        return None
    return np.asarray(uv, dtype=np.float64)


def _colors(m) -> np.ndarray | None:
    visual = getattr(m, "visual", None)
    if visual is None or getattr(visual, "kind", None) != "vertex":
        return None
    c = np.asarray(visual.vertex_colors)
    if c.shape != (len(m.vertices), 4):
        return None
    return c.astype(np.float64) / 255.0
