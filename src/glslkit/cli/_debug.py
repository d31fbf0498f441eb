"""`glslkit debug`: printf and probes from any stage, overdraw, invocation counts."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from .. import worker
from .._words import plural
from ..errors import UsageError
from ..images import Outputs, flip_rows, heatmap
from ..scene import Job, Scene
from . import _flags
from ._build import context, note, pipeline_files
from ._job import job_from_args
from ._render import png_ready

if TYPE_CHECKING:
    from ..gpu import Context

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
    _flags.output(p, required=False, help="also save the picture (.png)")
    _flags.alpha(p)
    p.add_argument("--overdraw", default=None, metavar="PNG",
                   help="write a heatmap of fragments rasterized per pixel, with its scale")  # fmt: skip
    _flags.groups(p)
    _flags.debug(p, implied=True)
    _flags.device(p)
    _flags.timeout(p)


def output_paths(args: argparse.Namespace) -> list[str]:
    return [p for p in (args.output, args.overdraw) if p]


def run(args: argparse.Namespace) -> int:
    args.debug = True
    job = job_from_args(args, pipeline_takes=frozenset({"debug", "probe"}))
    if job.effect.is_pipeline:
        return _pipeline(args, job)
    job.require_files()
    lines: list[str] = []
    with Outputs(job.files()) as outputs:
        for path, what in ((job.output, "image"), (args.overdraw, "--overdraw")):
            if path:
                if Path(path).suffix.lower() != ".png":
                    raise UsageError(f"{path}: {what} is written as a .png")
                outputs.check(path, (".png",), what)
        with context(args) as gpu:
            worker.status("compiling")
            with Scene(gpu, job) as scene:
                for text in scene.notes:
                    note(text)
                if scene.effect.is_compute:
                    if job.output:
                        raise UsageError("-o: a compute effect draws no picture; save its images "
                                         "with glslkit dispatch --out NAME=PATH")  # fmt: skip
                    with gpu.pipeline_statistics() as ps:
                        groups = scene.dispatch(args.groups)
                    lines.append(f"dispatched {groups[0]}x{groups[1]}x{groups[2]} groups")
                    printed = scene.effect.debug_records()
                else:
                    if args.groups:
                        raise UsageError("--groups: for compute effects; this one draws")
                    with gpu.pipeline_statistics() as ps:
                        frame = scene.render()
                    assert frame.stats is not None
                    lines.append(
                        f"drew {plural(frame.stats.primitives, 'primitive')} ({frame.stats.mode})"
                    )
                    printed = frame.printed
                    if job.output:
                        image = png_ready(frame.color, job.output, job.draw.alpha)
                        outputs.save(job.output, image)
                        lines.append(f"wrote {job.output}")
            if args.overdraw:
                _overdraw(gpu, job, args.overdraw, outputs, lines)
            renderer = gpu.caps.renderer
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


def _overdraw(gpu: Context, job: Job, path: str, outputs: Outputs, lines: list[str]) -> None:
    """Fragments per pixel, from the effect compiled to count them (no printf)."""
    with Scene(gpu, job, overdraw=True) as scene:
        if scene.target is None or scene.mesh is None:
            raise UsageError("--overdraw: a compute effect rasterizes nothing")
        d = job.draw
        scene.target.clear(d.background)
        counts, _ = scene.target.overdraw(scene.effect, scene.mesh, mode=d.mode,
                                          patch_vertices=d.patch_vertices, cull=d.cull, front_face=d.front_face,
                                          camera=scene.camera, instances=d.instances)  # fmt: skip
    counts = (
        counts if scene.target.top_first else flip_rows(counts)
    )  # a Vulkan draw's rows: top first
    picture = heatmap(counts)
    outputs.save(path, picture)
    covered = counts[counts > 0]
    mean = covered.mean() if covered.size else 0.0
    lines.append(f"overdraw: max {int(counts.max())} fragments per pixel, mean {mean:.2f} over "
                 f"{covered.size} covered pixels; wrote {path}")  # fmt: skip


def _pipeline(args: argparse.Namespace, job: Job) -> int:
    """printf and probes from every pass of one frame, by pass, with the frame's invocation
    counts; -o writes the pipeline's output."""
    from ..images import opaque, picture
    from ..pipeline import build, check_spec, load_pipeline

    if args.overdraw:
        raise UsageError(
            "--overdraw: count one pass's fragments with glslkit debug PASS.glsl --overdraw"
        )
    if args.groups:
        raise UsageError("--groups: a pipeline's compute passes cover their own outputs")
    job.effect.require()
    spec = load_pipeline(job.effect.files[0], job.inputs.textures, job.effect.include_path)
    check_spec(spec)
    said: list[str] = []
    with Outputs(pipeline_files(spec)) as outputs:
        if job.output:
            if Path(job.output).suffix.lower() != ".png":
                raise UsageError(f"{job.output}: the picture is written as a .png")
            outputs.check(job.output, (".png",), "image")
        with context(args) as gpu:
            worker.status("compiling the passes with printf")
            pipe, made = build(gpu, spec, size=job.draw.size or spec.size,
                               defines=dict(job.effect.defines), include_path=list(job.effect.include_path),
                               camera_spec=job.camera, values=dict(job.inputs.values), notes=said,
                               debug=job.debug)  # fmt: skip
            try:
                for text in dict.fromkeys(said):
                    note(text)
                with gpu.pipeline_statistics() as ps:
                    pipe.run(uniforms=dict(job.inputs.values))
                printed = [(p.name, p.effect.debug_records()) for p in pipe.passes]
                if job.output:
                    final = pipe.key(spec.output or pipe.passes[-1].name)
                    outputs.save(job.output, opaque(picture(pipe.read(final))))
                renderer = gpu.caps.renderer
            finally:
                pipe.release()
                for obj in reversed(made):
                    obj.release()
    anything = False
    for name, out in printed:
        text = out.text()
        if text:
            anything = True
            print(f"== pass {name}")
            print(text)
    if not anything:
        print("printf: nothing printed in any pass (no call ran for the selection)")
    counts = [
        f"{label.strip()} {ps.counts[key]:,}" for key, label in _STAT_NAMES if ps.counts.get(key)
    ]
    if counts:
        print(
            "invocations, the whole frame (the driver's pipeline statistics): " + ", ".join(counts)
        )
    print(f"({len(pipe.passes)} passes; {renderer})")
    return 0
