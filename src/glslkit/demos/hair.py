"""Hair: strands as chains of nodes simulated in a compute shader (Verlet, follow-the-leader
length constraints, collision with the head), drawn as line segments that a geometry shader
widens into camera-facing ribbons a fixed number of pixels wide (the lecture's hair demo)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_png
from ._common import load, outdir

TITLE = (
    "hair: strands simulated as chains (compute), drawn as pixel-wide ribbons by a geometry shader"
)
CHECK = "run"  # proven in tests/test_hair.py; 600 chaotic steps differ by renderer


def roots(strands: int, seed: int = 1, length: float = 1.5, nodes: int = 16) -> np.ndarray:
    """(strands, 4): points on the upper head (a unit sphere) and each strand's segment length."""
    i = np.arange(strands) + 0.5
    y = 1.0 - 0.55 * i / strands  # the scalp: from the crown down to y = 0.45
    phi = i * np.pi * (3.0 - np.sqrt(5.0))  # the golden angle: evenly spread
    r = np.sqrt(1.0 - y * y)
    p = np.stack([r * np.cos(phi), y, r * np.sin(phi)], 1)
    rng = np.random.default_rng(seed)
    seg = length * (0.8 + 0.4 * rng.random(strands)) / (nodes - 1)
    return np.concatenate([p, seg[:, None]], 1).astype(np.float32)


def straight(root: np.ndarray, nodes: int) -> np.ndarray:
    """Each strand grown straight out along its root's normal: (strands * nodes, 4)."""
    p, seg = root[:, :3].astype(np.float64), root[:, 3:4].astype(np.float64)
    k = np.arange(nodes)[None, :, None]
    pts = p[:, None, :] + p[:, None, :] * seg[:, None, :] * k
    out = np.ones((len(p), nodes, 4), np.float32)
    out[..., :3] = pts
    return out.reshape(-1, 4)


class Hair:
    """Strands on the GPU: `nodes` buffer (xyz per node, strand after strand)."""

    def __init__(self, gpu: Context, strands: int, nodes: int = 16, seed: int = 1,
                 root: np.ndarray | None = None, start: np.ndarray | None = None):  # fmt: skip
        self.strands, self.nodes = strands, nodes
        self.root = roots(strands, seed, nodes=nodes) if root is None else root
        start = straight(self.root, nodes) if start is None else start
        self.made: list[Any] = []
        try:
            self.node = gpu.buffer(start)
            self.previous = gpu.buffer(start)
            self.roots = gpu.buffer(self.root)
            self.made += [self.node, self.previous, self.roots]
            self.fx = load(gpu, "hair/step.glsl")
            self.made.append(self.fx)
            for name, buf in (
                ("Nodes", self.node),
                ("Previous", self.previous),
                ("Roots", self.roots),
            ):
                self.fx.bind_block(name, buf)
            self.fx["strands"] = strands
            self.fx["nodes"] = nodes
        except BaseException:
            self.release()
            raise

    def step(self, n: int = 1, wind: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        self.fx["wind"] = wind
        for _ in range(n):
            self.fx.dispatch(-(-self.strands // 64))

    def read(self) -> np.ndarray:
        return self.node.read(np.float32).reshape(self.strands, self.nodes, 4)[..., :3]

    def lines(self) -> geometry.Mesh:
        """Segment pairs within each strand (the vertex shader reads the nodes by index)."""
        base = (np.arange(self.strands) * self.nodes)[:, None]
        seg = np.arange(self.nodes - 1)[None, :]
        pairs = np.stack([base + seg, base + seg + 1], -1).reshape(-1).astype(np.uint32)
        return geometry.Mesh("hair", {"position": np.zeros((self.strands * self.nodes, 3), np.float32)},
                             pairs, "lines")  # fmt: skip

    def release(self) -> None:
        for obj in reversed(self.made):
            obj.release()
        self.made = []


def camera(radius: float = 2.0) -> geometry.OrbitCamera:
    """Framing a sphere of `radius` around the head (grown hair reaches 2.8)."""
    return geometry.OrbitCamera.framing(np.array([0.0, 0.1, 0.0]), radius, azimuth=30.0,
                                        elevation=10.0, fill=0.95)  # fmt: skip


def draw(gpu: Context, hair: Hair, target: Any, fx: Any, head: Any | None, cam: Any,
         width: float) -> Any:  # fmt: skip
    target.clear((0.09, 0.09, 0.12, 1.0))
    if head is not None:
        target.draw(head, geometry.uv_sphere(), camera=cam)
    fx.bind_block("Nodes", hair.node)
    return target.draw(fx, hair.lines(), camera=cam,
                       uniforms={"nodes": hair.nodes, "width": width}, stats=True)  # fmt: skip


def run(gpu: Context, out: Path, size: int = 512, count: int | None = None,
        steps: int | None = None) -> list[Path]:  # fmt: skip
    out = outdir(out)
    strands = count or (3000 if gpu.caps.is_software else 20000)
    steps = steps or 600
    cam = camera()
    panels = []
    hair = Hair(gpu, strands)
    try:
        with load(gpu, "hair/draw.glsl") as fx, load(gpu, "hair/head.glsl") as head, \
                gpu.target((size // 2, size // 2)) as target:  # fmt: skip
            width = max(1.0, size / 512 * 1.5)
            st = draw(gpu, hair, target, fx, head, camera(2.9), width)
            panels.append(
                (target.picture(), f"grown straight: {strands} strands x {hair.nodes} nodes")
            )
            hair.step(steps)
            draw(gpu, hair, target, fx, head, cam, width)
            panels.append((target.picture(), f"after {steps} steps of gravity"))
            hair.step(90, wind=(14.0, 0.0, -4.0))
            draw(gpu, hair, target, fx, head, cam, width)
            panels.append(
                (target.picture(), f"wind: {st.primitives:,} ribbon triangles, {width:g} px wide")
            )
    finally:
        hair.release()
    sheet = contact_sheet(
        panels,
        3,
        title="hair: chains in a compute shader, segments widened into ribbons by a geometry shader",
    )
    return [save_png(sheet, out / "hair.png")]
