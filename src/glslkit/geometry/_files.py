"""Meshes from files, with the normals, texcoords and colours the file has (computed normals
only where it has none): .obj read here (every face of any size keeps its texcoords), .ply,
.stl, .gltf/.glb and .off through trimesh."""

from __future__ import annotations

import io
import logging
from pathlib import Path
from typing import Any

import numpy as np

from .._files import read_bytes
from ..errors import InputError, MissingDependency
from ._mesh import Mesh, make_mesh

FILE_SUFFIXES = (".obj", ".ply", ".stl", ".gltf", ".glb", ".off")
_TEXT = (".obj", ".off")


def load_mesh_file(path: str | Path) -> Mesh:
    """A mesh file as a Mesh named after its stem: .obj read here, .ply, .stl, .gltf/.glb and
    .off through trimesh (a scene's meshes combined, in world space). MissingDependency without
    trimesh; InputError for a missing, unreadable or malformed file, or one with no triangle
    mesh."""
    path = Path(path)
    data = read_bytes(path, "mesh")
    suffix = path.suffix.lower()
    if suffix in _TEXT:
        try:
            data.decode("utf-8")
        except UnicodeDecodeError:
            raise InputError(f"is not a text {suffix[1:].upper()} file (bytes that are not UTF-8)",
                             path=str(path)) from None  # fmt: skip
    if suffix == ".obj":
        return read_obj(data.decode("utf-8"), path.stem, str(path))
    try:
        import trimesh
    except ImportError:
        raise MissingDependency(
            "reading mesh files needs trimesh: pip install 'glslkit[mesh]'", path=str(path)
        ) from None
    if suffix == ".gltf":
        data = data.removeprefix(b"\xef\xbb\xbf")  # a BOM (some exporters write one)
        _check_gltf(data, path)
    logging.getLogger("trimesh").setLevel(logging.CRITICAL)  # its fallbacks print tracebacks
    kind = {".gltf": "glTF", ".glb": "GLB"}.get(suffix, suffix[1:].upper())
    try:
        resolver = trimesh.resolvers.FilePathResolver(str(path.parent.resolve()) + "/")
        loaded = trimesh.load(io.BytesIO(data), file_type=suffix[1:], process=False,
                              maintain_order=True, resolver=resolver)  # fmt: skip
        meshes = _meshes(trimesh, loaded)
    except Exception as exc:  # trimesh raises many kinds; all mean "bad file"
        # its own ValueErrors say what is wrong; a TypeError or KeyError is its code tripping
        # on a file it did not expect, which says nothing to the user
        why = f" ({exc})" if type(exc) in (ValueError, OSError) and str(exc) else ""
        raise InputError(f"cannot read mesh: not a {kind} file trimesh can read{why}; export "
                         "it again, or try .obj/.ply", path=str(path)) from None  # fmt: skip
    if not meshes:
        raise InputError("the file holds no triangle mesh", path=str(path))
    return _combine(path.stem, meshes)


def _check_gltf(data: bytes, path: Path) -> None:
    """What a .gltf must be before trimesh reads it: a JSON object with an asset, whose buffers'
    files exist next to it. InputError naming what is wrong (the line for bad JSON)."""
    import json

    try:
        doc = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError("not a glTF file: a .gltf is JSON text (a binary one is .glb)",
                         path=str(path)) from None  # fmt: skip
    except ValueError as exc:
        line = getattr(exc, "lineno", None)
        raise InputError(f"not a glTF file: not valid JSON ({getattr(exc, 'msg', exc)})",
                         path=str(path), line=line) from None  # fmt: skip
    if not isinstance(doc, dict) or not isinstance(doc.get("asset"), dict):
        raise InputError('not a glTF file: no "asset" object (a glTF 2.0 file starts '
                         '{"asset": {"version": "2.0"}, ...})', path=str(path))  # fmt: skip
    buffers = doc.get("buffers", [])
    for i, buf in enumerate(buffers if isinstance(buffers, list) else []):
        uri = buf.get("uri") if isinstance(buf, dict) else None
        if isinstance(uri, str) and not uri.startswith("data:"):
            from urllib.parse import unquote

            file = path.parent / unquote(uri)
            if not file.is_file():
                raise InputError(f"buffer {i}: its file {uri!r} is not next to the .gltf (looked "
                                 f"for {file}); copy it there, or export a .glb", path=str(path))  # fmt: skip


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
    return _face_normals(v, np.asarray(m.faces))


def _face_normals(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Area-weighted face normals at each vertex, (0, 0, 1) where they cancel."""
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


def read_obj(text: str, name: str, display: str = "<obj>") -> Mesh:
    """A Wavefront OBJ's v/vt/vn/f records as one mesh: each distinct v/vt/vn corner one
    vertex, polygons fanned into triangles (corners in file order), indices from 1 or
    negative (from the end). Vertex colours (v x y z r g b) are kept; o/g/s/usemtl/mtllib are
    read past. InputError naming the line for a face that refers to a missing record."""
    pos: list[list[float]] = []
    uv: list[list[float]] = []
    nrm: list[list[float]] = []
    rgb: list[list[float]] = []
    corners: dict[tuple[int, ...], int] = {}
    keys: list[tuple[int, ...]] = []
    tris: list[int] = []
    lines: list[int] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        parts = raw.split("#", 1)[0].split()
        if not parts:
            continue
        tag, args = parts[0], parts[1:]
        try:
            if tag == "v":
                values = [float(a) for a in args]
                if len(values) < 3:
                    raise ValueError
                pos.append(values[:3])
                if len(values) >= 6:
                    rgb.append(values[3:6])
            elif tag == "vt":
                uv.append([float(a) for a in args[:2]] + [0.0] * (2 - len(args[:2])))
            elif tag == "vn":
                values = [float(a) for a in args]
                if len(values) < 3:
                    raise ValueError
                nrm.append(values[:3])
            elif tag in ("f", "l"):
                ids = []
                for corner in args:
                    fields = (corner.split("/") + ["", ""])[:3]
                    key = tuple(_obj_index(f, n, lineno, display)
                                for f, n in zip(fields, (len(pos), len(uv), len(nrm)), strict=True))  # fmt: skip
                    if key[0] < 0:
                        raise ValueError
                    if key not in corners:
                        corners[key] = len(keys)
                        keys.append(key)
                    ids.append(corners[key])
                if tag == "f":
                    if len(ids) < 3:
                        raise ValueError
                    for j in range(1, len(ids) - 1):
                        tris += [ids[0], ids[j], ids[j + 1]]
                else:
                    lines += [i for a, b in zip(ids, ids[1:], strict=False) for i in (a, b)]
        except ValueError:
            raise InputError(f"malformed {tag!r} record: {raw.strip()[:80]!r}", path=display,
                             line=lineno) from None  # fmt: skip
    if not tris:
        raise InputError(
            "the file holds no faces (f records)" + (", only lines" if lines else ""), path=display
        )
    k = np.array(keys, dtype=np.int64)
    positions = np.array(pos, dtype=np.float64)[k[:, 0]]
    texcoords = np.array(uv, dtype=np.float64)[k[:, 1]] if uv and (k[:, 1] >= 0).all() else None
    normals = np.array(nrm, dtype=np.float64)[k[:, 2]] if nrm and (k[:, 2] >= 0).all() else None
    faces = np.array(tris, dtype=np.int64).reshape(-1, 3)
    if normals is None or not np.all(np.isfinite(normals)):
        normals = _face_normals(positions, faces)
    colors: Any = "auto"
    if len(rgb) == len(pos):
        c = np.array(rgb, dtype=np.float64)[k[:, 0]]
        colors = np.concatenate(
            [c / (255.0 if c.max() > 1.0 else 1.0), np.ones((len(c), 1))], axis=1
        )
    return make_mesh(name, positions, normals=normals, texcoords=texcoords, colors=colors,
                     indices=faces.reshape(-1))  # fmt: skip


def _obj_index(field: str, count: int, lineno: int, display: str) -> int:
    """0-based index of an OBJ reference ('' -> -1: none); InputError when it is out of range."""
    if not field:
        return -1
    i = int(field)
    j = i - 1 if i > 0 else count + i
    if i == 0 or not 0 <= j < count:
        raise InputError(f"face refers to record {i}, but only {count} of that kind come before it",
                         path=display, line=lineno)  # fmt: skip
    return j
