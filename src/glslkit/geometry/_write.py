"""Captured or built meshes to .ply, .obj and .npz, written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..images import atomic_path

MESH_SUFFIXES = (".ply", ".obj", ".npz")


def write_mesh(
    path: str | os.PathLike,
    positions: np.ndarray,
    faces: np.ndarray,
    *,
    extra: dict[str, np.ndarray] | None = None,
    notes: list[str] | None = None,
) -> Path:
    """Triangles (or lines, two indices a row) to PLY/OBJ; .npz keeps every array in `extra` too
    (one named like the mesh's own `positions` or `faces` is stored as `varying_NAME`)."""
    path = Path(path)
    suffix = path.suffix.lower()
    arrays: dict[str, np.ndarray] = {}
    for name, arr in (extra or {}).items():
        key = name if name not in ("positions", "faces") else f"varying_{name}"
        if key != name and notes is not None:
            notes.append(f"varying '{name}' is stored as '{key}' ('{name}' holds the mesh's own)")
        arrays[key] = arr
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    with atomic_path(path) as tmp:
        if suffix == ".npz":
            with open(tmp, "wb") as f:
                np.savez(f, positions=positions, faces=faces, **arrays)  # type: ignore[arg-type]
        elif suffix == ".ply":
            _ply(tmp, positions, faces)
        elif suffix == ".obj":
            _obj(tmp, positions, faces)
        else:
            raise InputError(
                f"cannot write {suffix or 'a file without suffix'}; use {', '.join(MESH_SUFFIXES)}",
                path=str(path),
            )
    return path


def _ply(path: Path, positions: np.ndarray, faces: np.ndarray) -> None:
    edges = faces.shape[1] == 2
    head = [
        "ply", "format binary_little_endian 1.0", "comment written by glslkit",
        f"element vertex {len(positions)}", "property float x", "property float y", "property float z",
        f"element {'edge' if edges else 'face'} {len(faces)}",
    ]  # fmt: skip
    head += (
        ["property int vertex1", "property int vertex2"]
        if edges
        else ["property list uchar int vertex_indices"]
    )
    with open(path, "wb") as f:
        f.write(("\n".join(head) + "\nend_header\n").encode())
        f.write(positions.astype("<f4").tobytes())
        if edges:
            f.write(faces.astype("<i4").tobytes())
        else:
            rows = np.empty(len(faces), dtype=[("n", "u1"), ("i", "<i4", (faces.shape[1],))])
            rows["n"] = faces.shape[1]
            rows["i"] = faces
            f.write(rows.tobytes())


def _obj(path: Path, positions: np.ndarray, faces: np.ndarray) -> None:
    kind = "l" if faces.shape[1] == 2 else "f"
    with open(path, "w") as f:
        f.write("# written by glslkit\n")
        np.savetxt(f, positions, fmt="v %.7g %.7g %.7g")
        np.savetxt(f, faces + 1, fmt=kind + " %d" * faces.shape[1])
