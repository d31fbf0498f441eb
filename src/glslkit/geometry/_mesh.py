"""A mesh is numpy arrays and how to draw them; nothing here touches GL."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..errors import InputError

Primitive = Literal["points", "lines", "triangles", "patches"]
ATTRIBUTES = ("position", "normal", "texcoord", "color")


@dataclass(frozen=True, eq=False)
class Mesh:
    """Vertex attributes (one row a vertex), optional indices, a primitive.

    Attributes are float32 (or int32/uint32 for integer inputs). An attribute with a divisor
    in `divisors` advances per instance (glVertexAttribDivisor) and may have any row count.
    glslkit keeps a mesh's buffers on the GPU between draws: treat its arrays as read-only.
    """

    name: str
    attributes: dict[str, np.ndarray]
    indices: np.ndarray | None = None
    primitive: Primitive = "triangles"
    patch_size: int = 3  # vertices per primitive when drawn as patches
    divisors: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if "position" not in self.attributes:
            raise InputError(f"mesh {self.name!r} has no 'position' attribute")
        n = len(self.attributes["position"])
        for key, arr in self.attributes.items():
            per_instance = self.divisors.get(key, 0) > 0
            if arr.ndim != 2 or (len(arr) != n and not per_instance):
                raise InputError(
                    f"mesh {self.name!r}: attribute {key!r} has shape {arr.shape}, expected ({n}, k)"
                )
            if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
                raise InputError(f"mesh {self.name!r}: attribute {key!r} holds NaN or infinity")
        if (
            self.indices is not None
            and len(self.indices)
            and (int(self.indices.min()) < 0 or int(self.indices.max()) >= n)
        ):
            raise InputError(
                f"mesh {self.name!r}: index {int(self.indices.max())} is outside its {n} vertices"
            )

    @property
    def positions(self) -> np.ndarray:
        return self.attributes["position"]

    @property
    def vertex_count(self) -> int:
        return len(self.positions)

    @property
    def element_count(self) -> int:
        """Vertices a draw walks through: the index count, else the vertex count."""
        return len(self.indices) if self.indices is not None else self.vertex_count

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.positions[:, :3].astype(np.float64)
        return p.min(axis=0), p.max(axis=0)

    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        lo, hi = self.bounds()
        center = (lo + hi) / 2
        radius = float(np.linalg.norm(self.positions[:, :3] - center, axis=1).max())
        return center, max(radius, 1e-6)

    def describe(self) -> str:
        attrs = ", ".join(f"{k} ({v.shape[1]})" for k, v in self.attributes.items())
        return f"{self.name}: {self.vertex_count} vertices, {self.primitive}; attributes: {attrs}"


def make_mesh(
    name: str,
    positions: np.ndarray,
    *,
    normals: np.ndarray | None = None,
    texcoords: np.ndarray | None = None,
    colors: np.ndarray | str | None = None,
    indices: np.ndarray | None = None,
    primitive: Primitive = "triangles",
    patch_size: int = 3,
) -> Mesh:
    """A mesh from arrays; colors="auto" gives each vertex 0.5 + 0.5 * its normal (or position)."""
    attrs = {"position": np.ascontiguousarray(positions, dtype=np.float32)}
    if isinstance(colors, str):
        basis = normals if normals is not None else attrs["position"][:, :3]
        basis = np.asarray(basis, dtype=np.float64)
        if normals is None:
            span = np.ptp(basis, axis=0)
            basis = (basis - basis.min(axis=0)) / np.where(span > 0, span, 1) * 2 - 1
        colors = np.concatenate([0.5 + 0.5 * basis[:, :3], np.ones((len(basis), 1))], axis=1)
    for key, arr in (("normal", normals), ("texcoord", texcoords), ("color", colors)):
        if arr is not None:
            attrs[key] = np.ascontiguousarray(arr, dtype=np.float32)
    idx = None if indices is None else np.ascontiguousarray(indices, dtype=np.uint32).reshape(-1)
    return Mesh(name, attrs, idx, primitive, patch_size)


def smooth_normals(mesh: Mesh, *, tolerance: float = 1e-6) -> Mesh:
    """The mesh welded (vertices at one position become one) with each vertex's normal the
    angle-weighted average of its faces' normals: what PN triangles and smooth shading need.
    A cube's 24 vertices become 8 with normals along its diagonals. Triangles only."""
    if mesh.primitive not in ("triangles", "patches") or (
        mesh.primitive == "patches" and mesh.patch_size != 3
    ):
        raise InputError(f"mesh {mesh.name!r}: smooth normals need triangles")
    p = mesh.positions[:, :3].astype(np.float64)
    idx = mesh.indices if mesh.indices is not None else np.arange(len(p))
    tri = np.asarray(idx, dtype=np.int64).reshape(-1, 3)
    keys = np.round(p / tolerance).astype(np.int64)
    _, first, weld = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    weld = weld.ravel()
    wp = p[first]
    faces = weld[tri]
    normals = np.zeros_like(wp)
    a, b, c = wp[faces[:, 0]], wp[faces[:, 1]], wp[faces[:, 2]]
    fn = np.cross(b - a, c - a)
    length = np.linalg.norm(fn, axis=1, keepdims=True)
    fn = fn / np.where(length == 0, 1, length)
    for k, (u, v) in enumerate(((b - a, c - a), (c - b, a - b), (a - c, b - c))):
        cos = np.einsum("ij,ij->i", u, v) / np.maximum(
            np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1), 1e-30
        )
        angle = np.arccos(np.clip(cos, -1, 1))
        np.add.at(normals, faces[:, k], fn * angle[:, None])
    n = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = normals / np.where(n == 0, 1, n)
    attrs = {"position": wp.astype(np.float32), "normal": normals.astype(np.float32)}
    return Mesh(f"{mesh.name} (smooth normals)", attrs, faces.ravel().astype(np.uint32),
                mesh.primitive, mesh.patch_size)  # fmt: skip
