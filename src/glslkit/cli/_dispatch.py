"""`glslkit dispatch`: run a compute shader over work groups; buffers and images in and out."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .. import worker
from ..errors import UsageError
from ..images import Outputs, opaque, write_image
from . import _args, _flags
from ._build import bind_buffer, context, load, new_images, require_files

HELP = "run a compute shader: --groups X,Y,Z, storage buffers and images in, .npy/.png out"
EXAMPLE = "glslkit dispatch examples/mandelbrot.comp --groups 32,32 --image picture=512x512:rgba8 -o picture=mandelbrot.png"


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    p.add_argument("--groups", type=_args.groups, default=None, metavar="X[,Y,Z]",
                   help="work groups to dispatch (default: enough to cover --image sizes, else 1)")  # fmt: skip
    p.add_argument("--set", type=_args.assignment, action="append", default=[], metavar="NAME=VALUE",
                   help="a uniform (or Block.member of a uniform block)")  # fmt: skip
    p.add_argument("--buffer", type=_args.buffer_spec, action="append", default=[], metavar="NAME=FILE.npy|BYTES",
                   help="storage block NAME from a .npy file's bytes, or zeros of this many bytes")  # fmt: skip
    p.add_argument("--image", type=_args.image_spec, action="append", default=[], metavar="NAME=WxH:FORMAT",
                   help="an image uniform NAME (image2D...) backed by a new texture, zeros")  # fmt: skip
    p.add_argument("--texture", type=_args.named_path, action="append", default=[], metavar="NAME=PATH",
                   help="a sampler or image uniform from an image file or .npy")  # fmt: skip
    p.add_argument(
        "--repeat",
        type=_args.positive,
        default=1,
        metavar="N",
        help="dispatch N times (ping-pong free)",
    )
    p.add_argument("-o", "--output", dest="outputs", type=_args.named_path, action="append", required=True,
                   metavar="NAME=OUT",
                   help="after the dispatch, save block NAME (.npy: as the .npy given for it, else uint32) "
                        "or image NAME (.npy or .png)")  # fmt: skip
    p.add_argument(
        "--dtype",
        default=None,
        help="numpy dtype for saved buffers (default: the input's, else float32)",
    )
    _flags.debug(p)
    _flags.device(p)
    _flags.timeout(p)


def output_paths(args: argparse.Namespace) -> list[str]:
    return [p for _, p in args.outputs]


def run(args: argparse.Namespace) -> int:
    require_files(
        args.effect + [p for _, p in args.texture] + [s for _, s in args.buffer if not s.isdigit()]
    )
    outputs = Outputs()
    for name, path in args.outputs:
        outputs.check(path, (".npy", ".png"), f"'{name}' output")
    with context(args) as gpu:
        worker.status("compiling")
        fx = load(gpu, args)
        if not fx.is_compute:
            raise UsageError(
                f"{fx.source.name} has no compute shader; render it with glslkit render"
            )
        made, dtypes, images = [], {}, {}
        try:
            for name, spec in args.buffer:
                made.append(bind_buffer(gpu, fx, name, spec))
                if not spec.isdigit():
                    from ..images import load_array

                    dtypes[fx.block_name(name)] = load_array(spec).dtype
            made_images = new_images(gpu, fx, args.image)
            made += made_images.values()
            images.update(made_images)
            for name, path in args.texture:
                if name not in fx.uniforms:
                    raise UsageError(
                        f"--texture {name}=...: the shader has no active uniform '{name}'"
                    )
                tex = gpu.texture_file(path)
                made.append(tex)
                fx[name] = tex
                images[name] = tex
            for name, value in args.set:
                fx[name] = value
            groups = args.groups or _cover(fx, images)
            for i in range(args.repeat):
                worker.status(
                    f"dispatch {i + 1} of {args.repeat} ({groups[0]}x{groups[1]}x{groups[2]} groups)"
                )
                fx.dispatch(*groups)
            gpu.finish()
            gpu.check_gl(f"dispatching {fx.source.name}")
            if fx._debug is not None:
                print(fx.debug_records().text() or "printf: nothing printed")
            worker.status("reading back")
            for name, path in args.outputs:
                suffix = Path(path).suffix.lower()
                if name in images:
                    data = images[name].read()
                    if suffix == ".png":
                        data = opaque(data.astype("float32") if data.dtype != np.uint8 else data)
                else:
                    key = fx.block_name(name)
                    buffer = fx.bound_blocks.get(key)
                    if buffer is None:
                        raise UsageError(
                            f"-o {name}=...: block '{key}' has no buffer; give it one with --buffer"
                        )
                    dtype = (
                        np.dtype(args.dtype)
                        if args.dtype
                        else dtypes.get(key, np.dtype(np.float32))
                    )
                    raw = (
                        buffer[0].buffer.read()
                        if hasattr(buffer[0], "buffer")
                        else buffer[0].buf.read()
                    )
                    raw = raw[: len(raw) // dtype.itemsize * dtype.itemsize]
                    data = np.frombuffer(raw, dtype=dtype).copy()
                    if suffix == ".png":
                        raise UsageError(f"-o {name}={path}: a buffer is saved as .npy")
                outputs.write(path, lambda tmp, d=data, s=suffix: write_image(d, tmp, s))
            renderer = gpu.caps.renderer
        finally:
            for obj in made:
                obj.release()
    written = outputs.commit()
    local = fx.local_size()
    print(f"dispatched {groups[0]}x{groups[1]}x{groups[2]} groups of {local[0]}x{local[1]}x{local[2]} "
          f"x{args.repeat} ({renderer})")  # fmt: skip
    for (name, _), path in zip(args.outputs, written, strict=True):
        print(f"wrote {path} ({name})")
    return 0


def _cover(fx, images: dict) -> tuple[int, int, int]:  # noqa: ANN001
    """Enough groups to cover the first image (one invocation a texel), else one group."""
    if not images:
        return (1, 1, 1)
    w, h = next(iter(images.values())).size
    lx, ly, _ = fx.local_size()
    return (-(-w // lx), -(-h // ly), 1)
