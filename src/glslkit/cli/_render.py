"""`glslkit render`: an effect (or a pipeline file) to a PNG, .npy, GIF or MP4."""

from __future__ import annotations

import argparse
import functools
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import worker
from ..errors import UsageError
from ..images import Animation, Outputs, opaque, write_depth_png
from ..scene import Job, Scene
from . import _flags
from ._build import context, note, plural
from ._common import progress
from ._job import job_from_args

if TYPE_CHECKING:
    from ..gpu import DrawStats

HELP = "draw an effect (or a pipeline .toml) to a PNG, .npy, GIF or MP4"
EXAMPLE = "glslkit render examples/icosphere.glsl --set innerTess=4 --set outerTess=4 -o sphere.png"


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    _flags.mesh(p)
    _flags.camera(p)
    _flags.inputs(p)
    _flags.draw(p)
    _flags.outputs(p)
    _flags.frames(p)
    _flags.stats(p)
    p.add_argument("--show", action="append", default=[], metavar="PASS.OUTPUT[=PATH]|all",
                   help="pipelines: also write an intermediate (repeatable; 'all' for a labelled contact sheet)")  # fmt: skip
    _flags.batch(p)
    _flags.debug(p)
    _flags.device(p)
    _flags.timeout(p)


def output_paths(args: argparse.Namespace) -> list[str]:
    return [args.output, *(p for _, p in args.outputs)]


def check_outputs(job: Job, outputs: Outputs) -> None:
    """Every output is checked before any GL work: suffixes, folders, permissions, aliases."""
    animated = job.draw.frames > 1
    main = (".gif", ".mp4") if animated else (".png", ".npy")
    assert job.output is not None
    if Path(job.output).suffix.lower() not in main:
        raise UsageError(
            f"-o {job.output}: use {' or '.join(main)}"
            + ("" if animated else " (.gif/.mp4 need --frames N of 2 or more)")
        )
    outputs.check(job.output, main, "image")
    for name, path in job.outputs:
        if animated:
            raise UsageError(f"--out {name}=...: with --frames only -o is written (one animation)")
        suffix = Path(path).suffix.lower()
        if name == "depth" and suffix not in (".png", ".npy"):
            raise UsageError(f"--out depth={path}: depth is written as a 16-bit .png or a .npy")
        if suffix not in (".png", ".npy"):
            raise UsageError(f"--out {name}={path}: use .png or .npy")
        outputs.check(path, (".png", ".npy"), f"'{name}' output")
    if job.draw.samples and any(n == "depth" for n, _ in job.outputs):
        raise UsageError("--out depth=... needs a single-sample render (drop --samples)")


def run(args: argparse.Namespace) -> int:
    job = job_from_args(args)
    if job.effect.is_pipeline:
        from ._pipeline import run as run_pipeline

        return run_pipeline(args, job)
    job.require_files()
    if args.sweep or args.sweep_list or args.workers > 1 or args.cluster:
        from ._batch import run as run_batch

        return run_batch(args, job)
    t0 = time.perf_counter()
    with Outputs(job.files()) as outputs:
        check_outputs(job, outputs)
        with context(args) as gpu:
            worker.status("compiling")
            with Scene(gpu, job, draws=True) as scene:
                stats, printed = draw_all(scene, outputs)
            renderer = gpu.caps.renderer
            trusted = gpu.caps.timer_trustworthy
    wall = time.perf_counter() - t0
    d = job.draw
    if printed is not None:
        print(printed.text() or "printf: nothing printed (is the selection outside the picture?)")
    for name, path in job.outputs:
        print(f"wrote {path} ({name})")
    if stats.primitives == 0 and stats.mode == "patches":
        note("no primitives: a patch is discarded when an outer tessellation level is <= 0 or NaN")
    w, h = d.pixels
    what = f"{d.frames} frames at {d.fps:g} fps" if d.frames > 1 else f"{w}x{h}"
    print(f"wrote {job.output} ({what}, {plural(stats.primitives, 'primitive')}, {renderer})")
    if args.stats:
        timer = f"{stats.gpu_ms:.3f} ms GPU" if trusted else "GPU timer n/a on llvmpipe"
        print(f"  mode {stats.mode}, {plural(stats.vertices, 'vertex')} x {plural(stats.instances, 'instance')}"
              + (f", {stats.patch_vertices} per patch" if stats.patch_vertices else ""))  # fmt: skip
        print(f"  {timer}; {wall * 1000:.0f} ms wall, context to file")
    return 0


def png_ready(image: np.ndarray, path: str, alpha: str) -> np.ndarray:
    """What a .png of `image` holds: floats as they are (clamped on write), integers 0..255 as
    they are (clamped), alpha full unless the job keeps it; a .npy keeps the raw values."""
    if Path(path).suffix.lower() == ".png":
        if image.dtype.kind in "iu" and image.dtype != "uint8":
            image = image.clip(0, 255).astype("uint8")
        elif image.dtype != "uint8":
            image = image.astype("float32")
        if alpha == "opaque":
            image = opaque(image)
    return image


def draw_all(scene: Scene, outputs: Outputs) -> tuple[DrawStats, Any]:
    """Every frame of the job drawn and its outputs written into `outputs` (not committed):
    the first frame's counts and what printf wrote."""
    job, d = scene.job, scene.job.draw
    assert job.output is not None
    plan = scene.plan()
    for text in scene.notes:
        note(text)
    if d.frames > 1 and not scene.reads_clock:
        note("the effect reads neither a time nor a frame uniform; every frame is the same")
    want_depth = any(n == "depth" for n, _ in job.outputs)
    if d.frames > 1:
        anim = Animation(job.output, d.fps, outputs)
        try:
            first = None
            with progress(d.frames, f"rendering {Path(job.output).name}") as advance:
                for i in range(d.frames):
                    worker.status(f"drawing frame {i + 1} of {d.frames}")
                    frame = scene.render(time=d.time_of(i), frame=i)
                    first = first or frame
                    anim.add(frame.color)
                    advance()
            worker.status("writing the outputs")
            anim.close()
        except BaseException:
            anim.abort()
            raise
        assert first is not None and first.stats is not None
        return first.stats, first.printed
    del plan
    worker.status("drawing frame 1 of 1")
    frame = scene.render(time=d.time, depth=want_depth)
    worker.status("writing the outputs")
    image = png_ready(frame.color, job.output, d.alpha)
    outputs.save(job.output, image)
    for name, path in job.outputs:
        s = Path(path).suffix.lower()
        if name == "depth":
            assert frame.depth is not None
            if s == ".npy":
                outputs.save(path, frame.depth)
            else:
                outputs.write(path, functools.partial(write_depth_png, frame.depth))
                note(f"{path}: depth as 16-bit grey, the drawn depths stretched from near (black) "
                     "to far (white), the background white; the values: --out depth=FILE.npy")  # fmt: skip
        elif name in frame.images:
            img = png_ready(frame.images[name], path, d.alpha)
            outputs.save(path, img)
        else:  # an image the shader stored into, a storage block, an atomic counter
            data, kind = scene.extra(name), scene.extras()[name]
            if s == ".png" and kind != "image":
                raise UsageError(f"--out {name}={path}: a {kind} is saved as .npy")
            outputs.save(path, png_ready(data, path, "keep") if s == ".png" else data,
                         picture=kind == "image")  # fmt: skip
    if frame.counters:
        note(
            "atomic counters after the draw: "
            + ", ".join(f"{k} = {v}" for k, v in frame.counters.items())
        )
    assert frame.stats is not None
    return frame.stats, frame.printed
