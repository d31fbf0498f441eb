"""GPU particles: "calculations on points, but draw something else".

A fountain of N particles is simulated on the GPU, either by a compute shader stepping one
storage buffer in place, or by transform feedback, the lecture-era way: a vertex shader reads
each particle from one buffer and writes it to the other, the two taking turns. Both run the
same step (`particles/update.glsl`), mirrored here in numpy (`step_numpy`) as the reference.
The particles are drawn as points; a geometry shader turns each into a camera-facing quad
(4 vertices, 2 triangles), and additive blending sums their glow.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .. import geometry
from ..errors import InputError
from ..gpu import Context
from ..images import Animation, contact_sheet, save_png, video_available
from ._common import load, outdir, progress, shader_path

TITLE = (
    "particles: compute or transform-feedback simulation, drawn as geometry-shader quads, additive"
)
CHECK = (
    "run"  # proven in tests/test_particles.py; the noise of additive sprites differs by renderer
)
RECORD = 8  # floats a particle: position (xyz, time left), velocity (xyz, respawns)
LAYOUT = "4f 4f"
DEFAULTS = {"dt": 1 / 60, "gravity": (0.0, -9.8, 0.0), "drag": 0.4, "restitution": 0.55,
            "emitter": (0.0, 0.05, 0.0), "seed": 1}  # fmt: skip


# -- the reference: the shader's step in numpy, float32 and uint32 as on the GPU
def _hash(x: np.ndarray) -> np.ndarray:
    x = x.astype(np.uint32)
    with np.errstate(over="ignore"):
        x ^= x >> np.uint32(16)
        x *= np.uint32(0x7FEB352D)
        x ^= x >> np.uint32(15)
        x *= np.uint32(0x846CA68B)
        x ^= x >> np.uint32(16)
    return x


def _spawn(ids: np.ndarray, respawns: np.ndarray, u: dict[str, Any]) -> np.ndarray:
    with np.errstate(over="ignore"):
        s = _hash(ids.astype(np.uint32) ^ _hash(respawns.astype(np.uint32) * np.uint32(0x9E3779B9)
                                                ^ np.uint32(u["seed"])))  # fmt: skip
    draws = []
    for _ in range(4):
        s = _hash(s)
        draws.append((s >> np.uint32(8)).astype(np.float32) * np.float32(1 / 16777216))
    angle, spread, speed, life = draws
    angle = np.float32(6.2831853) * angle
    spread = np.float32(0.35) * spread
    speed = np.float32(5.0) + np.float32(2.5) * speed
    life = np.float32(1.5) + np.float32(2.0) * life
    d = np.stack([spread * np.cos(angle), np.ones_like(angle), spread * np.sin(angle)], 1)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    out = np.empty((len(ids), RECORD), np.float32)
    out[:, 0:3] = np.asarray(u["emitter"], np.float32)
    out[:, 3] = life
    out[:, 4:7] = d * speed[:, None]
    out[:, 7] = respawns
    return out


def initial_state(count: int, seed: int = 1) -> np.ndarray:
    """Every particle spawned once, with its time left spread out so the fountain starts
    flowing rather than all at once: (count, 8) float32."""
    u = DEFAULTS | {"seed": seed}
    state = _spawn(np.arange(count), np.zeros(count, np.float32), u)
    rng = np.random.default_rng(seed)
    state[:, 3] *= rng.random(count, dtype=np.float32)
    return state


def step_numpy(state: np.ndarray, steps: int, **uniforms: Any) -> np.ndarray:
    """`steps` steps of update.glsl's advance() on a (N, 8) float32 state."""
    u: dict[str, Any] = DEFAULTS | uniforms
    s = state.astype(np.float32).copy()
    ids = np.arange(len(s))
    dt = np.float32(u["dt"])
    g = np.asarray(u["gravity"], np.float32)
    keep = np.float32(1.0) - np.float32(u["drag"]) * dt
    for _ in range(steps):
        s[:, 4:7] += g * dt
        s[:, 4:7] *= keep
        s[:, 0:3] += s[:, 4:7] * dt
        low = s[:, 1] < 0
        s[low, 1] = -s[low, 1]
        s[low, 5] = -s[low, 5] * np.float32(u["restitution"])
        s[:, 3] -= dt
        dead = s[:, 3] <= 0
        if dead.any():
            s[dead] = _spawn(ids[dead], s[dead, 7] + 1, u)
    return s


class Simulation:
    """N particles on the GPU, stepped by "compute" or "feedback"; `buffer` holds the current
    state, laid out as the shaders' `Particle { vec4 position; vec4 velocity; }`."""

    def __init__(self, gpu: Context, count: int, method: str = "compute", seed: int = 1):
        if method not in ("compute", "feedback"):
            raise InputError(f"particle method {method!r}: compute or feedback")
        self.gpu, self.count, self.method = gpu, count, method
        self.made: list[Any] = []
        try:
            state = initial_state(count, seed)
            self.buffers = [gpu.buffer(state), gpu.buffer(size=state.nbytes)]
            self.made += self.buffers
            if method == "compute":
                self.fx = load(gpu, "particles/step.glsl")
                self.made.append(self.fx)
                self.fx["count"] = count
            else:
                self.fx = gpu.effect(shader_path("particles/feedback.glsl"),
                                     varyings=["outPosition", "outVelocity"])  # fmt: skip
                self.made.append(self.fx)
                self.transform = gpu.transform(self.fx, LAYOUT, ["inPosition", "inVelocity"])
                self.made.append(self.transform)
            self.fx["seed"] = seed
            self.current = 0
        except BaseException:
            self.release()
            raise

    @property
    def buffer(self) -> Any:
        return self.buffers[self.current]

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            if self.method == "compute":
                self.fx.bind_block("Particles", self.buffer)
                self.fx.dispatch(-(-self.count // 256))
            else:
                src, dst = self.buffers[self.current], self.buffers[1 - self.current]
                self.transform.run(src, dst, self.count)
                self.current = 1 - self.current

    def read(self) -> np.ndarray:
        return self.buffer.read(np.float32).reshape(-1, RECORD)[: self.count]

    def release(self) -> None:
        for obj in reversed(self.made):
            obj.release()
        self.made = []


class Renderer:
    """Draws a Simulation's buffer: N points, a quad each from the geometry shader, added up."""

    def __init__(self, gpu: Context, count: int, size: tuple[int, int]):
        self.fx = load(gpu, "particles/draw.glsl")
        try:
            self.target = gpu.target(size, depth=False)
        except BaseException:
            self.fx.release()
            raise
        self.points = geometry.make_mesh("particles", np.zeros((count, 3), np.float32),
                                         primitive="points")  # fmt: skip
        self.plan = self.target.plan(self.fx, self.points, depth_test=False, blend="add")
        self.camera = geometry.OrbitCamera(target=(0.0, 1.5, 0.0), distance=6.5, azimuth=25.0,
                                           elevation=12.0, fov_y=45.0)  # fmt: skip

    def draw(self, sim: Simulation, stats: bool = False) -> Any:
        self.fx.bind_block("Particles", sim.buffer)
        self.target.clear((0.015, 0.015, 0.03, 1.0))
        return self.plan.draw(camera=self.camera, stats=stats)

    def read(self) -> np.ndarray:
        return self.target.picture()

    def release(self) -> None:
        self.target.release()
        self.fx.release()


def run(gpu: Context, out: Path, size: int = 512, count: int | None = None,
        steps: int | None = None, frames: int | None = None) -> list[Path]:  # fmt: skip
    out = outdir(out)
    count = count or (100_000 if gpu.caps.is_software else 1_000_000)
    steps = steps or 150
    frames = frames or (90 if size > 128 else 12)
    panels = []
    renderer = Renderer(gpu, count, (size, size))
    written = []
    try:
        for method in ("compute", "feedback"):
            sim = Simulation(gpu, count, method)
            try:
                progress(f"{method} steps", 0, steps)
                sim.step(steps)
                progress(f"{method} steps", steps, steps)
                st = renderer.draw(sim, stats=True)
                label = "compute shader" if method == "compute" else "transform feedback"
                panels.append(
                    (renderer.read(), f"{label}: {count:,} particles, {st.primitives:,} triangles")
                )
                if method == "compute":
                    suffix = ".mp4" if video_available() else ".gif"
                    anim = Animation(out / f"particles{suffix}", 30.0)
                    try:
                        for i in range(frames):
                            sim.step()
                            renderer.draw(sim)
                            anim.add(renderer.read())
                            progress("animation frames", i + 1, frames)
                        anim.close()
                    except BaseException:
                        anim.abort()
                        raise
                    written.append(anim.path)
            finally:
                sim.release()
    finally:
        renderer.release()
    sheet = contact_sheet(panels, 2, title=f"particles after {steps} steps: the same step two ways, "
                                          "each point a geometry-shader quad, additive blending")  # fmt: skip
    return [save_png(sheet, out / "particles.png"), *written]
