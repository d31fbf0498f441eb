"""`glslkit capture`: transform feedback of the last vertex stage to .ply/.obj/.npz."""

from __future__ import annotations

import argparse
import sys

from .. import geometry, worker
from ..images import Outputs
from . import _flags
from ._build import apply_inputs, camera_for, context, load, mesh_for, plural

HELP = "transform-feedback capture of the last vertex stage to .ply/.obj/.npz"
EXAMPLE = (
    "glslkit capture examples/icosphere.glsl --set innerTess=8 --set outerTess=8 -o sphere.ply"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    _flags.mesh(p)
    _flags.camera(p)
    _flags.inputs(p)
    p.add_argument("--size", type=_flags._args.size, default=(512, 512), metavar="WxH",
                   help="the viewport the camera's aspect comes from (default 512x512)")  # fmt: skip
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="output mesh (.ply, .obj, or .npz with every varying)")  # fmt: skip
    p.add_argument("--varying", action="append", default=None, metavar="NAME",
                   help="capture only these outputs (gl_Position is always kept; default: all)")  # fmt: skip
    _flags.device(p)
    _flags.timeout(p)


def output_paths(args: argparse.Namespace) -> list[str]:
    return [args.output]


def run(args: argparse.Namespace) -> int:
    outputs = Outputs()
    outputs.check(args.output, geometry.MESH_SUFFIXES, "mesh")
    with context(args) as gpu:
        worker.status("compiling")
        fx = load(gpu, args)
        mesh = mesh_for(args, fx)
        made = apply_inputs(gpu, fx, args)
        try:
            with gpu.target(args.size) as target:
                worker.status("capturing")
                cap = target.capture(fx, mesh, mode=args.mode, instances=args.instances,
                                     patch_vertices=args.patch_vertices, varyings=args.varying,
                                     camera=camera_for(args, mesh))  # fmt: skip
        finally:
            for obj in made:
                obj.release()
        renderer = gpu.caps.renderer
    for note in cap.notes:
        print(f"note: {note}", file=sys.stderr)
    name = cap.position_name()
    notes: list[str] = []
    geometry.write_mesh(args.output, cap.positions(), cap.faces(), extra=cap.varyings, notes=notes)
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    print(f"wrote {args.output}: {plural(cap.primitives, cap.primitive.rstrip('s'))}, "
          f"{plural(cap.vertex_count, 'vertex')} ({name}, {cap.position_space}; {renderer})")  # fmt: skip
    print(f"  varyings: {', '.join(f'{k} ({v.shape[1]})' for k, v in cap.varyings.items())}")
    return 0
