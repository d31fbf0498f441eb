"""A mesh is numpy arrays and how to draw them; nothing here touches GL."""

from __future__ import annotations

import re
from collections.abc import Sequence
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
    radius: float | None = None  # what the camera frames, where the positions do not tell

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
        """The 'position' attribute, (vertex_count, k): one row a vertex, in object space (k is 3
        for the built-in meshes and mesh files)."""
        return self.attributes["position"]

    @property
    def vertex_count(self) -> int:
        """Rows of the position attribute (per-instance attributes aside)."""
        return len(self.positions)

    @property
    def element_count(self) -> int:
        """Vertices a draw walks through: the index count, else the vertex count."""
        return len(self.indices) if self.indices is not None else self.vertex_count

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi): per-axis minimum and maximum of the positions' first three components,
        float64, over every vertex (indexed or not)."""
        p = self.positions[:, :3].astype(np.float64)
        return p.min(axis=0), p.max(axis=0)

    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        """(centre, radius): the centre of bounds() and the largest distance from it to a vertex
        (at least 1e-6; `radius` where the mesh gives one): what the default camera frames."""
        lo, hi = self.bounds()
        center = (lo + hi) / 2
        if self.radius is not None:
            return center, self.radius
        radius = float(np.linalg.norm(self.positions[:, :3] - center, axis=1).max())
        return center, max(radius, 1e-6)

    def describe(self) -> str:
        """One line for a terminal: 'NAME: N vertices, PRIMITIVE; attributes: position (3),
        normal (3) ...' (each with its component count)."""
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


# --patch-order's names for 4-point patches: where each corner of glslkit's order lands
PATCH_ORDERS: dict[str, tuple[int, ...]] = {
    "ccw": (0, 1, 2, 3),  # glslkit's: (x0,y0) (x1,y0) (x1,y1) (x0,y1), around the quad
    "rows": (0, 1, 3, 2),  # row by row: (x0,y0) (x1,y0) (x0,y1) (x1,y1), as a 2x2 grid is listed
}


def reorder_patches(mesh: Mesh, order: str | Sequence[int]) -> Mesh:
    """The mesh with the control points of every patch permuted: new point i of a patch is
    old point order[i]. `order` is a permutation of 0..patch_size-1 (or "0,1,3,2"), or for 4-point patches
    'ccw' (glslkit's order, around the quad) or 'rows' (row-major, what a TES written for
    p00 p10 p01 p11 expects). InputError for a mesh that is not patches or a bad order."""
    if mesh.primitive != "patches":
        raise InputError(
            f"mesh {mesh.name!r} holds {mesh.primitive}, not patches: no patch order to change"
        )
    n = mesh.patch_size
    if isinstance(order, str) and re.fullmatch(r"\s*\d+(\s*,\s*\d+)*\s*", order):
        order = [int(i) for i in order.split(",")]
    if isinstance(order, str):
        if order not in PATCH_ORDERS or n != 4:
            names = f"{', '.join(PATCH_ORDERS)} (4-point patches), or " if n == 4 else ""
            raise InputError(f"patch order {order!r}: use {names}a permutation of 0..{n - 1} "
                             f"(mesh {mesh.name!r} has {n} points a patch)")  # fmt: skip
        order = PATCH_ORDERS[order]
    perm = [int(i) for i in order]
    if sorted(perm) != list(range(n)):
        raise InputError(f"patch order {','.join(map(str, perm))}: not a permutation of 0..{n - 1} "
                         f"(mesh {mesh.name!r} has {n} points a patch)")  # fmt: skip
    indices = _whole_patches(mesh)
    patches = indices.reshape(-1, n)[:, perm]
    return Mesh(mesh.name, dict(mesh.attributes), np.ascontiguousarray(patches.reshape(-1)), "patches",
                n, dict(mesh.divisors))  # fmt: skip


def quads_as_triangles(mesh: Mesh) -> Mesh:
    """A mesh of 4-point patches (corners around each quad, glslkit's order) as two triangles
    a quad, (0, 1, 2) and (0, 2, 3): what a program without tessellation can draw of it."""
    if mesh.primitive != "patches" or mesh.patch_size != 4:
        raise InputError(f"mesh {mesh.name!r} is not made of 4-point patches")
    quads = _whole_patches(mesh).reshape(-1, 4)
    tris = quads[:, [0, 1, 2, 0, 2, 3]].reshape(-1)
    return Mesh(mesh.name, dict(mesh.attributes), np.ascontiguousarray(tris, dtype=np.uint32), "triangles",
                3, dict(mesh.divisors))  # fmt: skip


def _whole_patches(mesh: Mesh) -> np.ndarray:
    indices = (
        mesh.indices if mesh.indices is not None else np.arange(mesh.vertex_count, dtype=np.uint32)
    )
    if len(indices) % mesh.patch_size:
        raise InputError(f"mesh {mesh.name!r}: {len(indices)} control points are not whole patches of "
                         f"{mesh.patch_size}")  # fmt: skip
    return indices
