"""One-call rendering on top of gpu/: effect + mesh + uniforms -> image and draw stats."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .geometry import Mesh, OrbitCamera
from .gpu import Context, DrawStats, Effect


@dataclass(frozen=True)
class RenderSpec:
    """Everything a single-pass render needs besides the effect and the mesh."""

    size: tuple[int, int] = (512, 512)
    uniforms: Mapping[str, Any] = field(default_factory=dict)
    mode: str | None = None
    patch_vertices: int | None = None
    instances: int = 1
    camera: OrbitCamera | None = None
    background: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    wireframe: bool = False
    cull: bool = False
    color: Sequence[str] = ("rgba8",)


def render(gpu: Context, effect: Effect, mesh: Mesh, spec: RenderSpec = RenderSpec()) -> tuple[np.ndarray, DrawStats]:
    """Draw once into a fresh target; (H, W, 4) uint8 top row first, and the draw's stats."""
    with gpu.target(spec.size, color=spec.color, depth=True) as target:
        target.clear(spec.background)
        stats = target.draw(
            effect,
            mesh,
            mode=spec.mode,
            instances=spec.instances,
            patch_vertices=spec.patch_vertices,
            camera=spec.camera,
            uniforms=spec.uniforms,
            wireframe=spec.wireframe,
            cull=spec.cull,
        )
        return target.read(0), stats
