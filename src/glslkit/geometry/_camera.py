"""An orbit camera that frames a mesh, and the conventional matrices it gives. Pure numpy.

Matrices are math-convention (M @ column vector); glslkit uploads them column-major,
so GLSL's `projMatrix * modelviewMatrix * vec4(p, 1)` means what it says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """OpenGL's perspective projection (gluPerspective): `fov_y_deg` the vertical field of view
    in degrees, `aspect` width / height, `near` and `far` positive distances along the view
    direction (-z); 4x4 float64, math convention, depth to NDC -1..1."""
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """The view matrix of a camera at `eye` looking at `target`, `up` (any length) up."""
    up = np.asarray(up, dtype=np.float64)
    scale = np.abs(up).max()
    if not np.isfinite(scale) or scale == 0:
        raise InputError(f"camera up {tuple(up)}: a finite vector, not zero")
    up = up / scale
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    if np.linalg.norm(s) < 1e-9:  # looking along `up`: pick another
        s = np.cross(
            f, np.array([0.0, 0.0, 1.0]) if abs(up[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        )
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


_FAR = 1e30  # beyond this the matrices leave float32 (a far plane of 10 x distance, squared terms)


@dataclass(frozen=True)
class OrbitCamera:
    """Looks at `target` from `distance`, at `azimuth`/`elevation` degrees around `up`."""

    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    distance: float = 4.0
    azimuth: float = 30.0
    elevation: float = 20.0
    fov_y: float = 45.0
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)

    def __post_init__(self) -> None:
        """InputError for a camera no picture can come from: a field of view outside
        0 < fov_y < 180 degrees, a distance not above 0, an up vector zero or not finite, or a
        target or distance beyond +-1e30 (the matrices would leave float32).
        `up` is kept normalised: [0, 1e-300, 0] is +y."""
        if not (math.isfinite(self.fov_y) and 0 < self.fov_y < 180):
            raise InputError(f"camera fov {self.fov_y:g}: a vertical field of view in degrees, "
                             "more than 0 and less than 180 (45 is usual)")  # fmt: skip
        if not (math.isfinite(self.distance) and 0 < self.distance <= _FAR):
            raise InputError(f"camera distance {self.distance:g}: more than 0 and at most {_FAR:g}")
        target = tuple(float(c) for c in self.target)
        if len(target) != 3 or not all(math.isfinite(c) and abs(c) <= _FAR for c in target):
            raise InputError(f"camera target {self.target}: three numbers within +-{_FAR:g}")
        up = np.asarray(self.up, dtype=np.float64)
        scale = np.abs(up).max() if up.shape == (3,) else 0.0
        if not np.isfinite(scale) or scale == 0:
            raise InputError(f"camera up {tuple(self.up)}: three finite numbers, not all zero")
        up = up / scale
        up /= np.linalg.norm(up)
        object.__setattr__(self, "up", tuple(float(c) for c in up))
        object.__setattr__(self, "target", target)

    @classmethod
    def framing(
        cls,
        center: np.ndarray,
        radius: float,
        *,
        fill: float = 0.8,
        azimuth: float = 30.0,
        elevation: float = 20.0,
        fov_y: float = 45.0,
        up: tuple[float, float, float] = (0.0, 1.0, 0.0),
    ) -> OrbitCamera:
        """A camera whose view of a sphere of `radius` spans `fill` of the image height.
        InputError for a radius not above 0 (or beyond 1e30) and the cases OrbitCamera
        refuses."""
        if not (math.isfinite(radius) and 0 < radius <= _FAR):
            raise InputError(f"camera frame {radius:g}: the radius to frame, more than 0 and at "
                             f"most {_FAR:g}")  # fmt: skip
        if not (math.isfinite(fov_y) and 0 < fov_y < 180):
            raise InputError(f"camera fov {fov_y:g}: a vertical field of view in degrees, "
                             "more than 0 and less than 180 (45 is usual)")  # fmt: skip
        half = math.radians(fov_y) / 2
        # Silhouette of a sphere seen from d: tan(asin(r/d)) = fill * tan(half)
        alpha = math.atan(fill * math.tan(half))
        distance = radius / math.sin(alpha)
        return cls(tuple(float(c) for c in center), distance, azimuth, elevation, fov_y, up)  # type: ignore[arg-type]

    @classmethod
    def framing_box(cls, lo: np.ndarray, hi: np.ndarray, *, fill: float = 0.9,
                    azimuth: float = 30.0, elevation: float = 20.0, fov_y: float = 45.0,
                    up: tuple[float, float, float] = (0.0, 1.0, 0.0)) -> OrbitCamera:  # fmt: skip
        """A camera at the box's centre whose view of the box's 8 corners spans `fill` of the
        square image: tighter than framing() its bounding sphere (a flat box is not a ball)."""
        lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
        centre = (lo + hi) / 2
        corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])  # fmt: skip
        cam = cls.framing(centre, max(float(np.linalg.norm(hi - lo)) / 2, 1e-6), fill=fill,
                          azimuth=azimuth, elevation=elevation, fov_y=fov_y, up=up)  # fmt: skip
        for _ in range(8):  # NDC extent goes about as 1 / distance: a few steps converge
            clip = corners @ (cam.projection(1.0) @ cam.view()).T
            if (clip[:, 3] <= 0).any():
                break
            extent = float(np.abs(clip[:, :2] / clip[:, 3:4]).max())
            if abs(extent - fill) < 1e-3:
                break
            cam = cls(cam.target, cam.distance * extent / fill, azimuth, elevation, fov_y, up)
        return cam

    @property
    def eye(self) -> np.ndarray:
        """The camera's position in world space, (3,) float64: `distance` from `target`,
        `azimuth` degrees around `up` (0 on +z and 90 on +x for the default +y up), `elevation`
        degrees above the plane perpendicular to `up`."""
        az, el = math.radians(self.azimuth), math.radians(self.elevation)
        up = np.array(self.up, dtype=np.float64)
        # A basis around `up`: forward0 and side are perpendicular to it.
        ref = np.array([0.0, 0.0, 1.0]) if abs(up[2]) < 0.9 else np.array([0.0, -1.0, 0.0])
        fwd = ref - up * (ref @ up)
        fwd /= np.linalg.norm(fwd)
        side = np.cross(up, fwd)
        d = math.cos(el) * (math.cos(az) * fwd + math.sin(az) * side) + math.sin(el) * up
        return np.array(self.target) + self.distance * d

    def view(self) -> np.ndarray:
        """The view matrix (world to eye), 4x4 float64, math convention: from `eye` towards
        `target`, `up` up."""
        return look_at(
            self.eye, np.array(self.target, dtype=np.float64), np.array(self.up, dtype=np.float64)
        )

    def projection(self, aspect: float) -> np.ndarray:
        """The perspective projection for `aspect` = width / height: 4x4 float64, math
        convention, `fov_y` degrees vertically, near = distance / 100 (at least 1e-4),
        far = 10 * distance + 10."""
        near = max(self.distance * 0.01, 1e-4)
        far = self.distance * 10 + 10
        return perspective(self.fov_y, aspect, near, far)

    def silhouette_radius(self, radius: float) -> float:
        """Projected radius, in NDC units of the image height, of a sphere at the target."""
        if radius >= self.distance:
            return math.inf
        return math.tan(math.asin(radius / self.distance)) / math.tan(math.radians(self.fov_y) / 2)

    def uniforms(self, aspect: float) -> dict[str, np.ndarray]:
        """projMatrix, modelviewMatrix, normalMatrix, mvp (math convention, float64)."""
        v = self.view()
        p = self.projection(aspect)
        return {
            "projMatrix": p,
            "modelviewMatrix": v,
            "normalMatrix": np.linalg.inv(v[:3, :3]).T,
            "mvp": p @ v,
        }


def projected_radius_px(camera: OrbitCamera, radius: float, height: int) -> float:
    """Pixels from the image centre to the silhouette of a sphere at the camera's target."""
    r = camera.silhouette_radius(radius)
    return r * height / 2 if math.isfinite(r) else math.inf
