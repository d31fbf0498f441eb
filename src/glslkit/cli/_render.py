"""`glslkit render`: an effect (or a pipeline file) to a PNG, .npy, GIF or MP4."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .. import worker
from ..errors import UsageError
from ..images import Animation, Outputs, opaque, write_depth_png, write_image
from . import _args, _flags
from ._build import apply_inputs, camera_for, context, load, mesh_for, plural, require_files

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
    p.add_argument("--show", action="append", default=[], metavar="PASS.OUTPUT|all",
                   help="pipelines: also write an intermediate (repeatable; 'all' for a labelled contact sheet)")  # fmt: skip
    p.add_argument("--sweep", type=_args.sweep, action="append", default=[], metavar="NAME=A..B[:STEP]",
                   help="render once per value (NAME=V1,V2,... also); repeat for the cross product. "
                        "-o is the labelled contact sheet; each point is also written beside it, "
                        "with a JSON index")  # fmt: skip
    p.add_argument("--sweep-list", default=None, metavar="FILE",
                   help="sweep points from a .json list of {name: value} or a .csv with a header of names")  # fmt: skip
    p.add_argument("--workers", type=_args.positive, default=1, metavar="K",
                   help="render frames or sweep points in K processes, each with its own context")  # fmt: skip
    p.add_argument("--cluster", default=None, metavar="ray://HOST:PORT|auto|local",
                   help="render frames or sweep points as Ray tasks (pip install 'glslkit[cluster]')")  # fmt: skip
    _flags.debug(p)
    _flags.device(p)
    _flags.timeout(p)


def output_paths(args: argparse.Namespace) -> list[str]:
    return [args.output, *(p for _, p in args.outputs)]


def check_outputs(args: argparse.Namespace, outputs: Outputs) -> None:
    """Every output is checked before any GL work: suffixes, folders, permissions."""
    animated = args.frames > 1
    main = (".gif", ".mp4") if animated else (".png", ".npy")
    if Path(args.output).suffix.lower() not in main:
        raise UsageError(
            f"-o {args.output}: use {' or '.join(main)}"
            + ("" if animated else " (.gif/.mp4 need --frames N)")
        )
    outputs.check(args.output, main, "image")
    for name, path in args.outputs:
        if animated:
            raise UsageError(f"--out {name}=...: with --frames only -o is written (one animation)")
        if (
            name == "depth"
            and Path(path).suffix.lower() != ".png"
            and Path(path).suffix.lower() != ".npy"
        ):
            raise UsageError(f"--out depth={path}: depth is written as a 16-bit .png or a .npy")
        suffix = Path(path).suffix.lower()
        if suffix not in (".png", ".npy"):
            raise UsageError(f"--out {name}={path}: use .png or .npy")
        outputs.check(path, (".png", ".npy"), f"'{name}' output")
    if args.samples and any(n == "depth" for n, _ in args.outputs):
        raise UsageError("--out depth=... needs a single-sample render (drop --samples)")


def run(args: argparse.Namespace) -> int:
    if args.effect[0].lower().endswith(".toml"):
        from ._pipeline import run as run_pipeline

        return run_pipeline(args)
    require_files(args.effect + [p for _, p in args.texture] + [p for _, p in args.channel])
    if args.sweep or args.sweep_list or args.workers > 1 or args.cluster:
        from ._batch import run as run_batch

        return run_batch(args)
    outputs = Outputs()
    check_outputs(args, outputs)
    t0 = time.perf_counter()
    try:
        with context(args) as gpu:
            worker.status("compiling")
            fx = load(gpu, args)
            result = _draw_all(gpu, fx, args, outputs)
            printed = fx.debug_records() if fx._debug is not None else None
            renderer = gpu.caps.renderer
            trusted = gpu.caps.timer_trustworthy
        written = outputs.commit()
    except BaseException:
        outputs.abort()
        raise
    stats, names = result
    wall = time.perf_counter() - t0
    if printed is not None:
        print(printed.text() or "printf: nothing printed (is the selection outside the picture?)")
    for name, path in args.outputs:
        print(f"wrote {path} ({name})")
    if stats.primitives == 0 and stats.mode == "patches":
        print("note: no primitives: a patch is discarded when an outer tessellation level is <= 0 or NaN",
              file=sys.stderr)  # fmt: skip
    what = (
        f"{args.frames} frames at {args.fps:g} fps"
        if args.frames > 1
        else f"{args.size[0]}x{args.size[1]}"
    )
    print(f"wrote {args.output} ({what}, {plural(stats.primitives, 'primitive')}, {renderer})")
    if args.stats:
        timer = f"{stats.gpu_ms:.3f} ms GPU" if trusted else "GPU timer n/a on llvmpipe"
        print(f"  mode {stats.mode}, {plural(stats.vertices, 'vertex')} x {plural(stats.instances, 'instance')}"
              + (f", {stats.patch_vertices} per patch" if stats.patch_vertices else ""))  # fmt: skip
        print(f"  {timer}; {wall * 1000:.0f} ms wall, context to file")
    del written, names
    return 0


def attachments(fx, args: argparse.Namespace) -> list:  # noqa: ANN001 - Effect
    """rgba8 for one output (what a screen shows); every declared output by name for MRT."""
    from ..pipeline import attachments_for

    wanted = {n for n, _ in args.outputs if n != "depth"}
    declared = fx.declarations.get("fragment")
    outs = declared.outputs if declared else {}
    if not wanted and len(outs) <= 1:
        return ["rgba8"]
    color = attachments_for(fx)
    names = {n for n, _ in color}
    if wanted - names:
        raise UsageError(
            f"--out {sorted(wanted - names)[0]}=...: no fragment output of that name "
            f"(outputs: {', '.join(sorted(names))})"
        )
    unsaved = sorted(names - wanted - {color[0][0]})
    if unsaved:
        print(f"note: -o saves output '{color[0][0]}'; {', '.join(unsaved)} not saved "
              f"(save them with --out {unsaved[0]}=PATH)", file=sys.stderr)  # fmt: skip
    return color


def _png_ready(image, path: str, alpha: str):  # noqa: ANN001, ANN202
    if Path(path).suffix.lower() == ".png":
        if image.dtype != "uint8":
            image = image.astype("float32")
        if alpha == "opaque":
            image = opaque(image)
    return image


def _draw_all(gpu, fx, args: argparse.Namespace, outputs: Outputs):  # noqa: ANN001, ANN202
    mesh = mesh_for(args, fx)
    made = apply_inputs(gpu, fx, args)
    color = attachments(fx, args)
    names = [c[0] if isinstance(c, tuple) else "" for c in color]
    want_depth = any(n == "depth" for n, _ in args.outputs)
    animated = args.frames > 1
    anim = Animation(args.output, args.fps, outputs) if animated else None
    first = None
    try:
        with gpu.target(args.size, color=color, depth=True, samples=args.samples) as target:
            plan = target.plan(fx, mesh, mode=args.mode, patch_vertices=args.patch_vertices,
                               wireframe=args.wireframe, cull=args.cull)  # fmt: skip
            for text in plan.notes:
                print(f"note: {text}", file=sys.stderr)
            if animated and not ({"time", "frame", "time_delta"} & {r for _, r, _ in plan.conventions}
                                 or {"time", "frame"} & {n for n, _ in args.set}):  # fmt: skip
                print("note: the effect reads neither a time nor a frame uniform; every frame is the same",
                      file=sys.stderr)  # fmt: skip
            camera = camera_for(args, mesh)
            from ._common import progress

            with progress(args.frames, f"rendering {Path(args.output).name}") as advance:
                for i in range(args.frames):
                    worker.status(f"drawing frame {i + 1} of {args.frames}")
                    target.clear(args.background)
                    stats = plan.draw(camera=camera, instances=args.instances, time=i / args.fps,
                                      frame=i, fps=args.fps, stats=True)  # fmt: skip
                    first = first or stats
                    if anim is not None:
                        anim.add(target.read(0))
                    advance()
            worker.status("writing the outputs")
            if anim is not None:
                anim.close()
            else:
                image = _png_ready(target.read(0), args.output, args.alpha)
                suffix = Path(args.output).suffix.lower()
                outputs.write(args.output, lambda tmp: write_image(image, tmp, suffix))
                depth = target.read_depth() if want_depth else None
                for name, path in args.outputs:
                    s = Path(path).suffix.lower()
                    if name == "depth":
                        if s == ".npy":
                            outputs.write(path, lambda tmp, d=depth: write_image(d, tmp, ".npy"))
                        else:
                            outputs.write(path, lambda tmp, d=depth: write_depth_png(d, tmp))
                    else:
                        img = _png_ready(target.read(names.index(name)), path, args.alpha)
                        outputs.write(path, lambda tmp, img=img, s=s: write_image(img, tmp, s))
    except BaseException:
        if anim is not None:
            anim.abort()
        raise
    finally:
        for obj in made:
            obj.release()
    return first, names
