"""Built-in meshes, pure numpy: the lecture's icosahedron and quad patch, and the usual shapes."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from ._mesh import Mesh, make_mesh


def icosahedron() -> Mesh:
    """12 vertices on the unit sphere, 20 faces wound counter-clockwise seen from outside."""
    t = (1 + 5**0.5) / 2
    v = np.array(
        [
            [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
            [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
            [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1],
        ],
        dtype=np.float64,
    )  # fmt: skip
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    faces = np.array(
        [
            [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
            [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
            [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
            [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
        ]
    )  # fmt: skip
    return make_mesh(
        "icosahedron",
        v,
        normals=v,
        indices=faces,
        primitive="triangles",
        patch_size=3,
        colors="auto",
    )


def quad_patch(size: float = 2.0) -> Mesh:
    """The lecture's quad: 4 control points of one patch, in the z = 0 plane."""
    h = size / 2
    p = np.array([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    return make_mesh(
        "quad", p, normals=n, texcoords=uv, colors="auto", primitive="patches", patch_size=4
    )


def cube(size: float = 2.0) -> Mesh:
    """24 vertices (flat normals per face), 12 triangles wound outward."""
    h = size / 2
    faces = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            w = np.cross(n, u)
            corners = [n + a * u + b * w for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            faces.append((np.array(corners) * h, n))
    pos = np.concatenate([c for c, _ in faces])
    nrm = np.concatenate([np.tile(n, (4, 1)) for _, n in faces])
    uv = np.tile([[0, 0], [1, 0], [1, 1], [0, 1]], (6, 1))
    idx = np.concatenate([np.array([0, 1, 2, 0, 2, 3]) + 4 * i for i in range(6)])
    return make_mesh("cube", pos, normals=nrm, texcoords=uv, colors="auto", indices=idx)


def _grid_indices(rows: int, cols: int) -> np.ndarray:
    """Two triangles per cell of a (rows+1) x (cols+1) vertex grid, row-major."""
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a = (i * (cols + 1) + j).reshape(-1)
    b = a + cols + 1
    return np.stack([a, b, a + 1, a + 1, b, b + 1], axis=1).reshape(-1)


def uv_sphere(radius: float = 1.0, stacks: int = 32, slices: int = 64) -> Mesh:
    """A sphere of `radius` at the origin, poles on +-y: (stacks + 1) x (slices + 1) vertices
    (the seam doubled) with normals, texcoords (u = 0 at +x, v = 1 at +y) and colours; indexed
    triangles. `sphere` is its other name."""
    phi = np.linspace(0, np.pi, stacks + 1)
    theta = np.linspace(0, 2 * np.pi, slices + 1)
    th, ph = np.meshgrid(theta, phi)
    n = np.stack([np.sin(ph) * np.cos(th), np.cos(ph), -np.sin(ph) * np.sin(th)], axis=-1).reshape(
        -1, 3
    )
    uv = np.stack([th / (2 * np.pi), 1 - ph / np.pi], axis=-1).reshape(-1, 2)
    return make_mesh(
        "sphere",
        n * radius,
        normals=n,
        texcoords=uv,
        colors="auto",
        indices=_grid_indices(stacks, slices),
    )


def plane(size: float = 2.0, divisions: int = 1) -> Mesh:
    """A grid in the xz plane facing +y, (divisions+1)^2 vertices."""
    t = np.linspace(-size / 2, size / 2, divisions + 1)
    x, z = np.meshgrid(t, t)
    pos = np.stack([x, np.zeros_like(x), z], axis=-1).reshape(-1, 3)
    uv = np.stack([(x / size + 0.5), (z / size + 0.5)], axis=-1).reshape(-1, 2)
    nrm = np.tile([0.0, 1.0, 0.0], (len(pos), 1))
    return make_mesh(
        "plane",
        pos,
        normals=nrm,
        texcoords=uv,
        colors="auto",
        indices=_grid_indices(divisions, divisions),
    )


def vertices(count: int) -> Mesh:
    """`count` vertices with no attribute a shader reads (positions all zero): for a vertex
    shader that makes its geometry from gl_VertexID (gl_VertexIndex), drawn as triangles unless
    a mode says otherwise. InputError for a count below 1 or past 2^24 (16,777,216: their
    zeros are a buffer of 12 bytes each; instance a draw for more)."""
    if not 1 <= count <= 1 << 24:
        raise InputError(f"vertices:{count}: give a count of 1 to 16777216 vertices (--instances "
                         "draws them again)")  # fmt: skip
    mesh = make_mesh(f"vertices:{count}", np.zeros((count, 3), np.float32))
    # the shader's own geometry: the camera frames a unit sphere (as a cube's), not a point
    return dataclasses.replace(mesh, radius=1.0)


def fullscreen() -> Mesh:
    """One triangle that covers clip space; texcoords run 0..1 over the screen."""
    pos = np.array([[-1, -1, 0], [3, -1, 0], [-1, 3, 0]])
    uv = np.array([[0, 0], [2, 0], [0, 2]])
    return make_mesh("fullscreen", pos, texcoords=uv)


def teapot() -> Mesh:
    """The Utah teapot: 32 bicubic Bezier patches of 16 control points, z up."""

    import json  # json and importlib.resources: 4 ms on every cold start, for the teapot alone
    from importlib.resources import files

    data = json.loads(files("glslkit").joinpath("data/teapot.json").read_text())
    verts = np.array(data["vertices"], dtype=np.float64)
    patches = np.array(data["patches"], dtype=np.int64)
    if patches.min() == 1:  # the circulating listing counts from 1
        patches = patches - 1
    return make_mesh("teapot", verts, indices=patches, primitive="patches", patch_size=16)


def bezier_patch() -> Mesh:
    """One bicubic Bezier patch (16 control points) over [-1, 1]^2 with a bump in the middle."""
    t = np.linspace(-1, 1, 4)
    x, y = np.meshgrid(t, t)
    z = np.zeros_like(x)
    z[1:3, 1:3] = 1.0
    pos = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    return make_mesh("bezier-patch", pos, primitive="patches", patch_size=16)


def quad_grid(n: int = 8, size: float = 2.0) -> Mesh:
    """n x n quad patches (4 control points each, shared corners) in the xz plane, y up.

    Patch k = j * n + i covers cell (i, j); its corners run (x0,z0) (x1,z0) (x1,z1) (x0,z1), so
    a bilinear TES mix(mix(p0, p1, u), mix(p3, p2, u), v) has u along +x and v along +z.
    """
    t = np.linspace(-size / 2, size / 2, n + 1)
    x, z = np.meshgrid(t, t)
    pos = np.stack([x, np.zeros_like(x), z], axis=-1).reshape(-1, 3)
    j, i = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (j * (n + 1) + i).reshape(-1)
    idx = np.stack([a, a + 1, a + n + 2, a + n + 1], axis=1).reshape(-1)
    uv = np.stack([(x / size + 0.5), (z / size + 0.5)], axis=-1).reshape(-1, 2)
    return make_mesh("quad-grid", pos, texcoords=uv, indices=idx, primitive="patches", patch_size=4)
