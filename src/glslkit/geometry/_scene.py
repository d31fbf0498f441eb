"""The SSAO scene, described analytically: a floor, a back wall, boxes and spheres resting on
the floor. It gives a mesh to draw and, for tests, exact ray casting in numpy (the
brute-force ambient occlusion that screen-space AO is checked against). Pure numpy."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._mesh import Mesh, make_mesh
from ._shapes import uv_sphere


@dataclass(frozen=True)
class Box:
    centre: tuple[float, float, float]
    half: tuple[float, float, float]
    color: tuple[float, float, float]


@dataclass(frozen=True)
class Sphere:
    centre: tuple[float, float, float]
    radius: float
    color: tuple[float, float, float]


@dataclass(frozen=True)
class Scene:
    """Primitives on the floor y = 0 (|x|, |z| <= floor_half)."""

    boxes: tuple[Box, ...]
    spheres: tuple[Sphere, ...]
    floor_half: float = 3.0
    floor_color: tuple[float, float, float] = (0.8, 0.78, 0.74)

    def mesh(self, sphere_detail: int = 24) -> Mesh:
        """One triangle mesh of the scene, with normals and colours."""
        pos: list[np.ndarray] = []
        nrm: list[np.ndarray] = []
        col: list[np.ndarray] = []
        idx: list[np.ndarray] = []

        def add(p: np.ndarray, n: np.ndarray, c: tuple[float, ...], i: np.ndarray) -> None:
            base = sum(len(x) for x in pos)
            pos.append(p)
            nrm.append(n)
            col.append(np.tile([*c, 1.0], (len(p), 1)))
            idx.append(i.reshape(-1, 3) + base)

        k = 24  # the floor is a grid, so its vertices interpolate well
        t = np.linspace(-self.floor_half, self.floor_half, k + 1)
        x, z = np.meshgrid(t, t)
        fp = np.stack([x, np.zeros_like(x), z], -1).reshape(-1, 3)
        quads = [(j * (k + 1) + i) for j in range(k) for i in range(k)]
        fi = np.array([[q, q + k + 1, q + 1, q + 1, q + k + 1, q + k + 2] for q in quads])
        add(fp, np.tile([0.0, 1.0, 0.0], (len(fp), 1)), self.floor_color, fi)
        for b in self.boxes:
            p, n, i = _box(np.array(b.centre), np.array(b.half))
            add(p, n, b.color, i)
        for s in self.spheres:
            m = uv_sphere(s.radius, sphere_detail // 2, sphere_detail)
            add(
                m.positions.astype(np.float64) + s.centre,
                m.attributes["normal"],
                s.color,
                m.indices if m.indices is not None else np.arange(m.vertex_count),
            )
        return make_mesh("ssao-scene", np.concatenate(pos), normals=np.concatenate(nrm),
                         colors=np.concatenate(col), indices=np.concatenate(idx))  # fmt: skip

    def intersect(
        self, origins: np.ndarray, dirs: np.ndarray, tmax: float = np.inf
    ) -> tuple[np.ndarray, np.ndarray]:
        """(t, normal) of the nearest hit of each ray (t = inf where none within tmax)."""
        o, d = np.asarray(origins, np.float64), np.asarray(dirs, np.float64)
        best = np.full(len(o), np.inf)
        normal = np.zeros_like(o)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -o[:, 1] / d[:, 1]  # the floor
            hit = (t > 1e-6) & (d[:, 1] < 0)
            p = o + d * t[:, None]
            hit &= (np.abs(p[:, 0]) <= self.floor_half) & (np.abs(p[:, 2]) <= self.floor_half)
            _keep(best, normal, np.where(hit, t, np.inf), np.array([0.0, 1.0, 0.0]))
            for b in self.boxes:
                tb, nb = _ray_box(o, d, np.array(b.centre), np.array(b.half))
                _keep(best, normal, tb, nb)
            for s in self.spheres:
                ts = _ray_sphere(o, d, np.array(s.centre), s.radius)
                ns = (o + d * np.where(np.isfinite(ts), ts, 0)[:, None]) - s.centre
                _keep(best, normal, ts, ns / s.radius)
        best[best > tmax] = np.inf
        return best, normal

    def ambient_occlusion(self, points: np.ndarray, normals: np.ndarray, radius: float,
                          rays: int = 256, seed: int = 0) -> np.ndarray:  # fmt: skip
        """Brute force: the fraction of cosine-weighted rays from each point that travel
        `radius` without hitting the scene (1: open, 0: enclosed)."""
        rng = np.random.default_rng(seed)
        out = np.empty(len(points))
        for k, (p, n) in enumerate(zip(points, normals, strict=True)):
            u1, u2 = rng.random(rays), rng.random(rays)
            r, phi = np.sqrt(u1), 2 * np.pi * u2
            local = np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(1 - u1)], -1)
            t = np.cross(n, [0.0, 1.0, 0.0] if abs(n[1]) < 0.9 else [1.0, 0.0, 0.0])
            t /= np.linalg.norm(t)
            b = np.cross(n, t)
            dirs = local[:, :1] * t + local[:, 1:2] * b + local[:, 2:] * n
            origin = np.tile(p + n * 1e-4, (rays, 1))
            hit, _ = self.intersect(origin, dirs, radius)
            out[k] = 1.0 - np.isfinite(hit).mean()
        return out


def _keep(best: np.ndarray, normal: np.ndarray, t: np.ndarray, n: np.ndarray) -> None:
    closer = np.isfinite(t) & (t > 1e-6) & (t < best)
    best[closer] = t[closer]
    normal[closer] = n[closer] if np.ndim(n) == 2 else n


def _ray_sphere(o: np.ndarray, d: np.ndarray, c: np.ndarray, r: float) -> np.ndarray:
    oc = o - c
    b = np.einsum("ij,ij->i", oc, d)
    cc = np.einsum("ij,ij->i", oc, oc) - r * r
    a = np.einsum("ij,ij->i", d, d)
    disc = b * b - a * cc
    sq = np.sqrt(np.maximum(disc, 0))
    t0, t1 = (-b - sq) / a, (-b + sq) / a
    t = np.where(t0 > 1e-6, t0, t1)
    return np.where((disc >= 0) & (t > 1e-6), t, np.inf)


def _ray_box(
    o: np.ndarray, d: np.ndarray, c: np.ndarray, h: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    inv = 1.0 / d
    lo, hi = (c - h - o) * inv, (c + h - o) * inv
    tmin, tmax = np.minimum(lo, hi), np.maximum(lo, hi)
    enter, leave = tmin.max(axis=1), tmax.min(axis=1)
    axis = tmin.argmax(axis=1)
    hit = (enter <= leave) & (enter > 1e-6)
    n = np.zeros_like(o)
    rows = np.arange(len(o))
    n[rows, axis] = -np.sign(d[rows, axis])
    return np.where(hit, enter, np.inf), n


def _box(c: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    pos: list[np.ndarray] = []
    nrm: list[np.ndarray] = []
    idx: list[list[int]] = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            u, v = [a for a in range(3) if a != axis]
            corners = []
            for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = c.copy()
                p[axis] += sign * h[axis]
                p[u] += du * h[u]
                p[v] += dv * h[v]
                corners.append(p)
            base = len(pos)
            pos += corners
            nrm += [n] * 4
            face = [[base, base + 1, base + 2], [base, base + 2, base + 3]]
            # wind counter-clockwise seen from outside
            if np.dot(np.cross(corners[1] - corners[0], corners[2] - corners[0]), n) < 0:
                face = [[a, c_, b] for a, b, c_ in face]
            idx += face
    return np.array(pos), np.array(nrm), np.array(idx)


def ssao_scene() -> Scene:
    """The scene of the SSAO demo: creases, contacts and an inside corner."""
    return Scene(
        boxes=(
            Box((0.0, 1.2, -2.2), (3.0, 1.2, 0.25), (0.7, 0.72, 0.78)),  # the back wall
            Box((-1.25, 0.6, -0.9), (0.6, 0.6, 0.6), (0.85, 0.45, 0.35)),
            Box((1.2, 0.35, -1.3), (0.45, 0.35, 0.6), (0.4, 0.6, 0.85)),
        ),
        spheres=(
            Sphere((0.55, 0.55, 0.45), 0.55, (0.9, 0.85, 0.4)),
            Sphere((-0.45, 0.28, 1.05), 0.28, (0.5, 0.8, 0.5)),
        ),
    )
