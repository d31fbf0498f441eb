"""Uniform names that mean something: camera matrices, time, resolution, Shadertoy's inputs.

Real shader code names its camera `projection`/`view`/`model`, `MVP`, `u_mvp`, `m_proj`,
`Modelview`, ... (see CONVENTIONS.md in the project notes). A uniform (or block member)
whose name and GLSL type match a role here is filled by glslkit when the user did not set
it; `--bind NAME=ROLE` gives any other name a role. Pure numpy, no GL.
"""

from __future__ import annotations

import re
import time as _time
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ._camera import OrbitCamera

Role = Literal[
    "projection", "view", "model", "modelview", "mvp", "viewprojection", "normal",
    "projection_inverse", "view_inverse", "modelview_inverse", "mvp_inverse", "camera_position",
    "time", "time_delta", "frame", "frame_rate", "resolution", "mouse", "date", "sample_rate",
    "channel_time", "channel_resolution", "identity",
]  # fmt: skip
ROLES: tuple[str, ...] = Role.__args__  # type: ignore[attr-defined]
MATRIX_ROLES = {
    "projection", "view", "model", "modelview", "mvp", "viewprojection", "normal",
    "projection_inverse", "view_inverse", "modelview_inverse", "mvp_inverse", "identity",
}  # fmt: skip

# Names, compared after dropping a u_/u/m_ prefix and case (see _key); the survey's names
# first. Single letters (P, V, M) are left out: too often something else.
_TABLE: dict[str, tuple[str, ...]] = {
    "projection": ("projmatrix", "projection", "projectionmatrix", "proj", "projmat", "p_matrix",
                   "cameraprojection", "projectionmat"),
    "view": ("view", "viewmatrix", "camera", "viewmat", "cameramatrix", "v_matrix", "cam",
             "worldtoview", "worldtocamera"),
    "model": ("model", "modelmatrix", "world", "worldmatrix", "modelmat", "m_matrix", "objecttoworld",
              "transform", "modeltoworld"),
    "modelview": ("modelviewmatrix", "modelview", "mv", "mvmatrix", "worldview", "mv_matrix",
                  "modelviewmat"),
    "mvp": ("mvp", "modelviewprojection", "modelviewprojectionmatrix", "mvpmatrix", "worldviewprojection",
            "worldviewproj", "mvp_matrix", "pvm", "projectionmodelview", "modelviewproj"),
    "viewprojection": ("viewprojection", "viewproj", "vp", "viewprojectionmatrix", "projview",
                       "cameraviewprojection"),
    "normal": ("normalmatrix", "normal", "normalmat", "n_matrix", "normal_matrix"),
    "projection_inverse": ("projection_inverse", "projinverse", "inverseprojection", "invprojection",
                           "proj_inverse", "invproj"),
    "view_inverse": ("view_inverse", "inverseview", "invview", "camera_inverse", "cam_inverse",
                     "viewinverse"),
    "modelview_inverse": ("modelview_inverse", "mv_inverse", "inversemodelview", "invmodelview"),
    "mvp_inverse": ("mvp_inverse", "inversemvp", "invmvp"),
    "camera_position": ("cameraposition", "campos", "eye", "eyepos", "viewpos", "camerapos",
                        "eyeposition", "viewposition", "cameraworldposition"),
    "time": ("time", "itime", "globaltime", "iglobaltime", "ftime", "elapsedtime", "seconds"),
    "time_delta": ("itimedelta", "deltatime", "timedelta", "frametime", "delta"),
    "frame": ("frame", "iframe", "framecount", "framenumber", "frameindex"),
    "frame_rate": ("iframerate", "framerate", "fps"),
    "resolution": ("resolution", "iresolution", "screensize", "viewportsize", "screenresolution",
                   "viewport_size", "framebuffersize", "rendersize"),
    "mouse": ("mouse", "imouse"),
    "date": ("idate", "date"),
    "sample_rate": ("isamplerate", "samplerate"),
    "channel_time": ("ichanneltime",),
    "channel_resolution": ("ichannelresolution",),
}  # fmt: skip
_BY_KEY = {name: role for role, names in _TABLE.items() for name in names}
# a name that means another role at another type: glslViewer's vec3 u_camera is the eye
_ALSO = {"camera": "camera_position", "cam": "camera_position"}
_TYPES: dict[str, tuple[str, ...]] = {
    "normal": ("mat3", "mat4"),
    "camera_position": ("vec3", "vec4"),
    "time": ("float", "double"),
    "time_delta": ("float", "double"),
    "frame": ("int", "uint", "float"),
    "frame_rate": ("float",),
    "resolution": ("vec2", "vec3", "vec4", "ivec2", "uvec2"),
    "mouse": ("vec2", "vec4"),
    "date": ("vec4",),
    "sample_rate": ("float",),
    "channel_time": ("float",),
    "channel_resolution": ("vec3",),
}


def role_types(role: str) -> tuple[str, ...]:
    """The GLSL types a uniform of `role` may have (a matrix role: mat4; normal: mat3 or mat4)."""
    return _TYPES.get(role, ("mat4",))


def _key(name: str) -> list[str]:
    """Spellings to look up: 'u_ModelViewProjection' -> ['u_modelviewprojection', 'modelviewprojection']; the
    prefixes are u_ m_ g_ c_ (uniforms, members, globals, constants), v_ f_ s_ (the stage)."""
    low = name.lower()
    keys = [low]
    for prefix in ("u_", "m_", "g_", "c_", "v_", "f_", "s_"):
        if low.startswith(prefix) and len(low) > len(prefix) + 1:
            keys.append(low[len(prefix) :])
    if len(name) > 2 and name[0] == "u" and name[1].isupper():  # uModelViewProjection
        keys.append(low[1:])
    return keys


def role_of(name: str, glsl_type: str) -> str | None:
    """The role of a uniform or block member by its name and type, or None."""
    base = re.sub(r"\[\d*\]$", "", name.split(".")[-1])
    for key in _key(base):
        role = _BY_KEY.get(key) or _BY_KEY.get(key.replace("_", ""))
        if role is None:
            continue
        allowed = role_types(role)
        if glsl_type in allowed:
            return role
        if role == "mvp" and glsl_type == "mat4":
            return role
        other = _ALSO.get(key)
        if other is not None and glsl_type in role_types(other):
            return other
    return None


@dataclass(frozen=True)
class FrameInputs:
    """What the conventional uniforms of one draw are computed from."""

    camera: OrbitCamera
    size: tuple[int, int]
    time: float = 0.0
    frame: int = 0
    fps: float = 30.0
    model: np.ndarray | None = None  # object to world; identity by default
    mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    channel_sizes: tuple[tuple[int, int], ...] = ()
    flat: bool = False  # a full-screen pass: identity matrices (no camera)


def role_value(role: str, inputs: FrameInputs) -> Any:
    """The value of one role, math convention (matrices are rows x columns, float64)."""
    w, h = inputs.size
    if role in MATRIX_ROLES:
        return _matrices(inputs)[role]
    if role == "camera_position":
        return np.asarray(inputs.camera.eye, dtype=np.float64)
    if role == "time":
        return np.float64(inputs.time)
    if role == "time_delta":
        return np.float64(1.0 / inputs.fps if inputs.frame else 0.0)
    if role == "frame":
        return np.int64(inputs.frame)
    if role == "frame_rate":
        return np.float64(inputs.fps)
    if role == "resolution":
        return np.array([w, h, 1.0, 0.0])
    if role == "mouse":
        return np.array(inputs.mouse, dtype=np.float64)
    if role == "date":
        t = _time.localtime()
        return np.array(
            [t.tm_year, t.tm_mon - 1, t.tm_mday, t.tm_hour * 3600 + t.tm_min * 60 + t.tm_sec]
        )
    if role == "sample_rate":
        return np.float64(44100.0)
    if role == "channel_time":
        return np.full(4, inputs.time)
    if role == "channel_resolution":
        sizes = list(inputs.channel_sizes)[:4] + [(0, 0)] * (4 - len(inputs.channel_sizes[:4]))
        return np.array([[cw, ch, 1.0 if cw else 0.0] for cw, ch in sizes])
    raise KeyError(role)


def _matrices(inputs: FrameInputs) -> dict[str, np.ndarray]:
    if inputs.flat:
        eye = np.eye(4)
        return {r: eye for r in MATRIX_ROLES} | {"normal": np.eye(3)}
    cam = inputs.camera
    w, h = inputs.size
    p = cam.projection(w / h)
    v = cam.view()
    m = np.eye(4) if inputs.model is None else np.asarray(inputs.model, dtype=np.float64)
    mv = v @ m
    mvp = p @ mv
    return {
        "projection": p,
        "view": v,
        "model": m,
        "modelview": mv,
        "mvp": mvp,
        "viewprojection": p @ v,
        "normal": np.linalg.inv(mv[:3, :3]).T,
        "projection_inverse": np.linalg.inv(p),
        "view_inverse": np.linalg.inv(v),
        "modelview_inverse": np.linalg.inv(mv),
        "mvp_inverse": np.linalg.inv(mvp),
        "identity": np.eye(4),
    }


def fit(value: np.ndarray, glsl_type: str, rows: int, columns: int, components: int) -> np.ndarray:
    """A role's value shaped for a uniform: a mat3 from a 4x4, a vec2 from the resolution..."""
    v = np.asarray(value, dtype=np.float64)
    if columns > 1:  # a matrix uniform
        out = np.eye(max(rows, columns, *v.shape))[:rows, :columns]
        r, c = min(rows, v.shape[0]), min(columns, v.shape[1])
        out[:r, :c] = v[:r, :c]
        return out
    flat = v.reshape(-1)
    if flat.size >= components:
        return flat[:components]
    return np.concatenate([flat, np.zeros(components - flat.size)])
