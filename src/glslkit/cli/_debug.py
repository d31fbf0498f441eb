"""`glslkit debug`: printf and probes from any stage, overdraw, invocation counts."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import worker
from ..errors import UsageError
from ..images import Outputs, heatmap, opaque, write_image, write_png
from . import _args, _flags
from ._build import (
    apply_inputs,
    camera_for,
    context,
    effect_files,
    load,
    mesh_for,
    new_images,
    require_files,
)

HELP = "printf() and probes from any stage, fragments per pixel, invocation counts of one draw"
EXAMPLE = 'glslkit debug examples/icosphere.glsl --set innerTess=2 --set outerTess=2 --patch 3 --probe "icosphere.glsl:52:tePosition"'

_STAT_NAMES = (
    ("vertex_shader_invocations", "vertex shader"), ("tess_control_patches", "tess control (patches)"),
    ("tess_eval_invocations", "tess evaluation"), ("geometry_shader_invocations", "geometry shader"),
    ("geometry_primitives_emitted", "  primitives emitted"), ("fragment_shader_invocations", "fragment shader"),
    ("compute_shader_invocations", "compute shader"),
)  # fmt: skip


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    _flags.mesh(p)
    _flags.camera(p)
    _flags.inputs(p)
    _flags.draw(p)
    p.add_argument("-o", "--output", default=None, metavar="OUT.png", help="also save the picture")
    p.add_argument(
        "--alpha", choices=("opaque", "keep"), default="opaque", help="PNG alpha (as render)"
    )
    p.add_argument("--overdraw", default=None, metavar="PNG",
                   help="write a heatmap of fragments rasterized per pixel, with its scale")  # fmt: skip
    p.add_argument("--groups", type=_args.groups, default=None, metavar="X[,Y,Z]",
                   help="compute effects: work groups to dispatch (default 1)")  # fmt: skip
    p.add_argument("--image", type=_args.image_spec, action="append", default=[], metavar="NAME=WxH:FORMAT",
                   help="compute effects: an image uniform backed by a new texture, zeros")  # fmt: skip
    _flags.debug(p, implied=True)
    _flags.device(p)
    _flags.timeout(p)


def output_paths(args: argparse.Namespace) -> list[str]:
    return [p for p in (args.output, args.overdraw) if p]


def run(args: argparse.Namespace) -> int:
    args.debug = True
    args.frames, args.fps, args.outputs = 1, 30.0, []  # one picture, as render's helpers expect
    require_files(args.effect + [p for _, p in args.texture] + [p for _, p in args.channel])
    outputs = Outputs()
    for path, what in ((args.output, "image"), (args.overdraw, "--overdraw")):
        if path:
            if Path(path).suffix.lower() != ".png":
                raise UsageError(f"{path}: {what} is written as a .png")
            outputs.check(path, (".png",), what)
    try:
        with context(args) as gpu:
            worker.status("compiling")
            fx = load(gpu, args)
            lines: list[str] = []
            try:
                if fx.is_compute:
                    made = apply_inputs(gpu, fx, args)
                    made += new_images(gpu, fx, args.image).values()
                    groups = args.groups or (1, 1, 1)
                    with gpu.pipeline_statistics() as ps:
                        fx.dispatch(*groups)
                    gpu.finish()
                    lines.append(f"dispatched {groups[0]}x{groups[1]}x{groups[2]} groups")
                else:
                    made, ps = _draw(gpu, fx, args, outputs, lines)
                printed = fx.debug_records()
                for obj in made:
                    obj.release()
            finally:
                fx.release()
            if args.overdraw:
                _overdraw(gpu, args, outputs, lines)
            renderer = gpu.caps.renderer
        outputs.commit()
    except BaseException:
        outputs.abort()
        raise
    print(printed.text() or "printf: nothing printed (no call ran for the selection)")
    counts = [f"{label} {ps.counts[key]:,}" for key, label in _STAT_NAMES if ps.counts.get(key)]
    if counts:
        print(
            "invocations (the driver's pipeline statistics): "
            + ", ".join(c.strip() for c in counts)
        )
    elif not ps.supported:
        print(
            "invocations: n/a (the driver has no GL_ARB_pipeline_statistics_query)", file=sys.stderr
        )
    for line in lines:
        print(line)
    print(f"({renderer})")
    return 0


def _draw(gpu, fx, args: argparse.Namespace, outputs: Outputs, lines: list[str]):  # noqa: ANN001, ANN202
    from ._render import attachments

    mesh = mesh_for(args, fx)
    made = apply_inputs(gpu, fx, args)
    with gpu.target(
        args.size, color=attachments(fx, args), depth=True, samples=args.samples
    ) as target:
        plan = target.plan(fx, mesh, mode=args.mode, patch_vertices=args.patch_vertices,
                           wireframe=args.wireframe, cull=args.cull)  # fmt: skip
        target.clear(args.background)
        with gpu.pipeline_statistics() as ps:
            stats = plan.draw(camera=camera_for(args, mesh), instances=args.instances, stats=True)
        lines.append(f"drew {stats.primitives:,} primitives ({stats.mode})")
        if args.output:
            image = target.read(0)
            image = opaque(image) if args.alpha == "opaque" else image
            outputs.write(args.output, lambda tmp: write_image(image, tmp, ".png"))
            lines.append(f"wrote {args.output}")
    return made, ps


def _overdraw(gpu, args: argparse.Namespace, outputs: Outputs, lines: list[str]) -> None:  # noqa: ANN001
    from ._render import attachments

    files, options = effect_files(args, None)
    fx = gpu.effect(files, **options, overdraw=True)  # no printf: it counts fragments only
    try:
        mesh = mesh_for(args, fx)
        made = apply_inputs(gpu, fx, args)
        with gpu.target(args.size, color=attachments(fx, args), depth=True) as target:
            target.clear(args.background)
            counts, _ = target.overdraw(fx, mesh, mode=args.mode, patch_vertices=args.patch_vertices,
                                        cull=args.cull, camera=camera_for(args, mesh),
                                        instances=args.instances)  # fmt: skip
        for obj in made:
            obj.release()
    finally:
        fx.release()
    picture = heatmap(counts)
    outputs.write(args.overdraw, lambda tmp: write_png(picture, tmp))
    covered = counts[counts > 0]
    mean = covered.mean() if covered.size else 0.0
    lines.append(f"overdraw: max {int(counts.max())} fragments per pixel, mean {mean:.2f} over "
                 f"{covered.size} covered pixels; wrote {args.overdraw}")  # fmt: skip
