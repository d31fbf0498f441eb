"""`glslkit dispatch`: run a compute shader over work groups; buffers and images in and out."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .. import worker
from ..errors import UsageError
from ..images import Outputs, opaque
from ..scene import Scene
from . import _args, _flags
from ._build import context, note
from ._job import job_from_args

HELP = "run a compute shader: --groups X,Y,Z, storage buffers and images in, .npy/.png out"
EXAMPLE = "glslkit dispatch examples/mandelbrot.comp --groups 32,32 --image picture=512x512:rgba8 --out picture=mandelbrot.png"


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    _flags.inputs(p)
    _flags.groups(p)
    p.add_argument("--repeat", type=_args.positive, default=1, metavar="N",
                   help="dispatch N times (ping-pong free)")  # fmt: skip
    _flags.named_outputs(p, help="after the dispatch, save storage block NAME (.npy, in the block's "
                                 "element type) or image NAME (.npy or .png); repeatable")  # fmt: skip
    p.add_argument("-o", "--output", default=None, metavar="NAME=PATH", help=argparse.SUPPRESS)
    p.add_argument("--dtype", type=_args.dtype, default=None,
                   help="save buffers as raw bytes viewed as this numpy dtype (float32, uint32, ...; "
                        "default: the block's element type, else uint8)")  # fmt: skip
    _flags.debug(p)
    _flags.device(p)
    _flags.timeout(p)


def output_paths(args: argparse.Namespace) -> list[str]:
    return [p for _, p in args.outputs]


def run(args: argparse.Namespace) -> int:
    if args.output is not None:
        raise UsageError(f"-o {args.output}: dispatch writes named outputs; write "
                         f"--out {args.output if '=' in args.output else 'NAME=' + args.output}")  # fmt: skip
    if not args.outputs:
        raise UsageError(
            "dispatch needs at least one --out NAME=PATH (a storage block or an image)"
        )
    job = job_from_args(args)
    if job.effect.is_pipeline:
        raise UsageError(
            f"{job.effect.files[0]} is a pipeline file; dispatch takes a compute shader"
        )
    job.require_files()
    with Outputs(job.files()) as outputs:
        for name, path in job.outputs:
            outputs.check(path, (".npy", ".png"), f"'{name}' output")
        with context(args) as gpu:
            worker.status("compiling")
            with Scene(gpu, job, compute=True) as scene:
                fx = scene.effect
                blocks = [
                    n
                    for n, _ in job.outputs
                    if n not in scene.images and n not in fx.counters.names
                ]
                if args.dtype and not blocks:
                    raise UsageError(f"--dtype {args.dtype}: for storage-buffer outputs; every "
                                     "--out here is an image")  # fmt: skip
                for name, path in job.outputs:  # every output named before any work
                    layered = name in scene.images and getattr(scene.images[name], "layers", 1) > 1
                    if layered and Path(path).suffix.lower() == ".png":
                        kind = fx.uniforms[name].type.name
                        raise UsageError(f"--out {name}={path}: {name} is an {kind} of layers; save "
                                         "it as .npy ((layers, H, W, C) in GL order)")  # fmt: skip
                    if name not in scene.images and name not in fx.counters.names:
                        scene.read_block(name, args.dtype)
                        if Path(path).suffix.lower() == ".png":
                            raise UsageError(f"--out {name}={path}: a buffer is saved as .npy")
                worker.status(f"dispatching {args.repeat} time{'s' * (args.repeat != 1)}")
                groups = scene.dispatch(args.groups, args.repeat)
                if fx._debug is not None:
                    print(fx.debug_records().text() or "printf: nothing printed")
                if fx.counters:
                    counted = fx.read_counters()
                    print("atomic counters: " + ", ".join(f"{k} = {v}" for k, v in counted.items()))
                worker.status("reading back")
                extras = scene.extras()
                for name, path in job.outputs:
                    suffix = Path(path).suffix.lower()
                    kind = extras.get(name, "data")
                    if name in scene.images:
                        data = scene.images[name].picture()
                        if suffix == ".png":
                            data = opaque(
                                data.astype("float32") if data.dtype != np.uint8 else data
                            )
                    elif name in fx.counters.names:
                        data = scene.extra(name)
                    else:
                        data = scene.read_block(name, args.dtype)
                    outputs.save(path, data, picture=kind == "image")
                for text in dict.fromkeys(scene.notes):  # the read-backs' notes too, each once
                    note(text)
                local = fx.declarations.local_size()
            renderer = gpu.caps.renderer
    print(f"dispatched {groups[0]}x{groups[1]}x{groups[2]} groups of {local[0]}x{local[1]}x{local[2]} "
          f"x{args.repeat} ({renderer})")  # fmt: skip
    for name, path in job.outputs:
        print(f"wrote {path} ({name})")
    return 0
