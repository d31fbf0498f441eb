"""Shared by the verbs: usage problems, the context, effects, the camera and mesh defaults."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import geometry
from ..gpu import Context, Effect


class UsageProblem(Exception):
    """The invocation is wrong in a way argparse cannot see (a missing file): exit 2."""


def _require_files(paths: list[str]) -> None:
    for p in paths:
        if not Path(p).exists():
            raise UsageProblem(f"no such file: {p}")


def _context(args: argparse.Namespace) -> Context:
    return Context(device=getattr(args, "device", None))


def _load(gpu: Context, args: argparse.Namespace) -> Effect:
    fx = gpu.effect(args.effect if len(args.effect) > 1 else args.effect[0],
                    defines=dict(args.define), include_path=args.include_path)  # fmt: skip
    for note in fx.source.notes:
        print(f"note: {note}", file=sys.stderr)
    return fx


def camera_for(args: argparse.Namespace, mesh: geometry.Mesh) -> geometry.OrbitCamera | None:
    """The orbit camera the flags ask for, or None for glslkit's default framing."""
    if getattr(args, "orbit", None) is None and getattr(args, "frame", None) is None:
        return None
    centre, radius = mesh.bounding_sphere()
    az, el = args.orbit or (30.0, 20.0)
    return geometry.OrbitCamera.framing(centre, args.frame or radius, azimuth=az, elevation=el)


def default_mesh(fx: Effect) -> geometry.Mesh:
    """A mesh that suits the effect when --mesh is not given."""
    if fx.has_tessellation:
        n = fx.tcs_vertices()
        return {4: geometry.quad_patch, 16: geometry.bezier_patch}.get(
            n or 3, geometry.icosahedron
        )()
    if any(n in fx.uniforms for n in ("projMatrix", "modelviewMatrix", "mvp")):
        return geometry.uv_sphere()
    return geometry.fullscreen()


def _displayable(image, path: Path):  # noqa: ANN001, ANN202
    """Float attachments go to .npy as they are; to PNG clamped to 0..1."""
    return (
        image
        if path.suffix.lower() == ".npy" or image.dtype == "uint8"
        else image.astype("float32")
    )


class _progress:
    """A rich progress bar for long renders on a terminal; silent otherwise."""

    def __init__(self, total: int, label: str):
        self.total, self.label, self.bar = total, label, None

    def __enter__(self):  # noqa: ANN204
        if self.total > 1 and sys.stderr.isatty():
            from rich.progress import Progress

            self.bar = Progress(transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=self.total)
        return self.advance

    def advance(self) -> None:
        if self.bar is not None:
            self.bar.advance(self.task)

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.stop()
