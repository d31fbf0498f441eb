"""One-call rendering of an effect already made: effect + mesh + RenderSpec -> image and counts
(the demos and tests draw this way; a Scene does the same from a Job)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..geometry import Mesh, OrbitCamera
from ..gpu import Context, DrawStats, Effect, Target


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
    color: Sequence[str | tuple[str, str]] = ("rgba8",)  # formats, or (output name, format)
    samples: int = 0  # multisampling, resolved on read
    time: float = 0.0
    frame: int = 0
    fps: float = 30.0
    blend: str | None = None


def _draw(target: Target, effect: Effect, mesh: Mesh, spec: RenderSpec) -> DrawStats:
    target.clear(spec.background)
    return target.draw(effect, mesh, mode=spec.mode, instances=spec.instances, patch_vertices=spec.patch_vertices,
                       camera=spec.camera, uniforms=spec.uniforms, wireframe=spec.wireframe, cull=spec.cull,
                       time=spec.time, frame=spec.frame, fps=spec.fps, blend=spec.blend, stats=True)  # fmt: skip


def render(
    gpu: Context, effect: Effect, mesh: Mesh, spec: RenderSpec = RenderSpec()
) -> tuple[np.ndarray, DrawStats]:
    """Draw once into a fresh target; (H, W, 4) uint8 top row first, and the draw's stats."""
    with gpu.target(spec.size, color=spec.color, depth=True, samples=spec.samples) as target:
        stats = _draw(target, effect, mesh, spec)
        return target.picture(0), stats


@dataclass
class RenderResult:
    """Everything render_all() produced: each attachment and the depth buffer as pictures (top
    row first), and the draw's stats."""

    color: list[np.ndarray]
    depth: np.ndarray | None  # None for a multisampled render
    stats: DrawStats


def render_all(
    gpu: Context, effect: Effect, mesh: Mesh, spec: RenderSpec = RenderSpec(), *, depth: bool = True
) -> RenderResult:
    """Like render(), keeping every attachment and (unless multisampled or not asked) the depth."""
    with gpu.target(spec.size, color=spec.color, depth=True, samples=spec.samples) as target:
        stats = _draw(target, effect, mesh, spec)
        z = target.depth_picture() if depth and not spec.samples else None
        return RenderResult([target.picture(i) for i in range(len(spec.color))], z, stats)
