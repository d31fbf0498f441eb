"""`glslkit capture`: transform feedback of the last vertex stage to .ply/.obj/.npz."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from .. import geometry, worker
from ..errors import InputError, UsageError
from ..gpu._capture import feedback_varyings
from ..images import Outputs
from ..scene import Scene
from . import _flags
from ._build import context, note, plural
from ._job import job_from_args

HELP = "transform-feedback capture of the last vertex stage to .ply/.obj/.npz"
EXAMPLE = (
    "glslkit capture examples/icosphere.glsl --set innerTess=8 --set outerTess=8 -o sphere.ply"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    _flags.mesh(p)
    _flags.camera(p)
    _flags.inputs(p)
    _flags.size(p, help="the viewport the camera's aspect comes from")
    _flags.output(p, help="output mesh (.ply, .obj, or .npz with every varying)")
    p.add_argument("--varying", action="append", default=None, metavar="NAME",
                   help="capture only these outputs (gl_Position is kept where the stage writes it; "
                        "default: all)")  # fmt: skip
    _flags.device(p)
    _flags.timeout(p)


def output_paths(args: argparse.Namespace) -> list[str]:
    return [args.output]


def run(args: argparse.Namespace) -> int:
    job = job_from_args(args)
    if job.effect.is_pipeline:
        raise UsageError(f"{job.effect.files[0]} is a pipeline file: capture one pass's effect "
                         "(glslkit capture PASS.glsl --mesh MESH with the pass's --set values)")  # fmt: skip
    job.require_files()
    out = job.output
    assert out is not None  # -o is required
    with Outputs(job.files()) as outputs:
        outputs.check(out, geometry.MESH_SUFFIXES, "mesh")
        wanted = feedback_varyings(job.effect.source(), args.varying)
        with context(args) as gpu:
            worker.status("compiling")
            with Scene(gpu, job, varyings=[n for n, _, _ in wanted]) as scene:
                if scene.target is None or scene.mesh is None:
                    raise UsageError(f"{job.effect.name} is a compute shader: nothing to capture "
                                     "(save its buffers with glslkit dispatch --out)")  # fmt: skip
                for text in scene.notes:
                    note(text)
                d = job.draw
                worker.status("capturing")
                cap = scene.target.capture(scene.effect, scene.mesh, mode=d.mode,
                                           instances=d.instances, patch_vertices=d.patch_vertices,
                                           varyings=args.varying, camera=scene.camera)  # fmt: skip
            renderer = gpu.caps.renderer
        for text in cap.notes:
            note(text)
        notes: list[str] = []
        faces = cap.faces()
        try:
            positions = cap.positions()
        except InputError:
            if Path(out).suffix.lower() != ".npz":
                raise
            positions = None  # no position-like output: an .npz keeps the varyings as they are
        if positions is None:
            outputs.write(out, lambda tmp: _varyings_npz(tmp, cap.varyings, faces))
        else:
            outputs.write(out, lambda tmp: geometry.write_mesh(tmp, positions, faces,
                                                                      extra=cap.varyings, notes=notes))  # fmt: skip
    for text in notes:
        note(text)
    where = (f"{cap.position_name()}, {cap.position_space}" if positions is not None
             else "no position-like output: the varyings as written")  # fmt: skip
    print(f"wrote {job.output}: {plural(cap.primitives, cap.primitive.rstrip('s'))}, "
          f"{plural(cap.vertex_count, 'vertex')} ({where}; {renderer})")  # fmt: skip
    print(f"  varyings: {', '.join(f'{k} ({v.shape[1]})' for k, v in cap.varyings.items())}")
    return 0


def _varyings_npz(tmp: Path, varyings: dict[str, np.ndarray], faces: np.ndarray) -> None:
    """Every varying, one row a vertex, and the faces (vertex indices a primitive)."""
    arrays: dict[str, Any] = {
        k if k != "faces" else "varying_faces": v for k, v in varyings.items()
    }
    arrays["faces"] = faces
    with open(tmp, "wb") as f:
        np.savez(f, **arrays)
