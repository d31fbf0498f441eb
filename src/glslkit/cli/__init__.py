"""`glslkit VERB ...`: exit 0 ok, 1 bad shader or input, 2 usage, 3 no usable GL 4 driver."""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence

from ..errors import GlslkitError, ShaderError
from . import _args, _verbs

EXIT_OK, EXIT_INPUT, EXIT_USAGE, EXIT_DRIVER = 0, 1, 2, 3


def _common_gl(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--device",
        type=_args.device,
        help="auto (default), llvmpipe, nvidia, or an EGL device index; env GLSLKIT_DEVICE",
    )


def _effect_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "effect",
        nargs="+",
        metavar="EFFECT",
        help="an effect file, or one file per stage (.vert .tesc .tese .geom .frag .comp)",
    )
    p.add_argument(
        "-D",
        "--define",
        type=_args.define,
        action="append",
        default=[],
        metavar="NAME[=VALUE]",
        help="a preprocessor macro for every stage",
    )
    p.add_argument(
        "-I",
        "--include-path",
        action="append",
        default=[],
        metavar="DIR",
        help="another folder to search for #include files",
    )


def _draw_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--mesh",
        default=None,
        metavar="NAME|PATH",
        help="icosahedron, quad, bezier-patch, teapot, cube, sphere, plane, fullscreen, or an .obj/.ply/.gltf file (default: quad for tessellation effects with layout(vertices=4), icosahedron for other tessellation effects, else fullscreen)",
    )
    p.add_argument(
        "--mode",
        default=None,
        help="draw mode (default: patches for tessellation effects, else the mesh's primitive)",
    )
    p.add_argument(
        "--patch-vertices",
        type=_args.positive,
        default=None,
        metavar="N",
        help="vertices per patch (default: the TCS's layout(vertices=N), else the mesh's)",
    )
    p.add_argument("--instances", type=_args.positive, default=1, metavar="N")
    p.add_argument(
        "--size",
        type=_args.size,
        default=(512, 512),
        metavar="WxH",
        help="image size (default 512x512)",
    )
    p.add_argument(
        "--set",
        type=_args.assignment,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a uniform: a number, true/false, or a comma list (vectors; matrices column-major)",
    )
    p.add_argument("--orbit", type=_args.orbit, default=None, metavar="AZ,EL",
                   help="camera azimuth and elevation in degrees (default 30,20)")  # fmt: skip
    p.add_argument("--frame", type=float, default=None, metavar="RADIUS",
                   help="frame a sphere of this radius around the mesh centre (default: the mesh's own; instanced scenes need more)")  # fmt: skip
    p.add_argument(
        "--wireframe", action="store_true", help="draw polygon edges only, to see the tessellation"
    )
    p.add_argument("--cull", action="store_true", help="cull back faces")
    p.add_argument(
        "--background",
        type=_args.color,
        default=(0.0, 0.0, 0.0, 1.0),
        metavar="R,G,B[,A]",
        help="clear color r,g,b[,a] (default 0,0,0,1)",
    )


def create_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="glslkit",
        description="The OpenGL 4 programmable pipeline, headless: compile, render, capture and measure GLSL 4.x effects.",
        epilog="Exit codes: 0 ok, 1 shader or input error, 2 usage error, 3 no usable OpenGL 4 driver.",
    )
    parser.add_argument("--version", action="version", version="glslkit 0.1.0")
    sub = parser.add_subparsers(dest="verb", metavar="VERB", required=True)

    p = sub.add_parser("info", help="renderer, GL/GLSL version, limits, EGL devices")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    _common_gl(p)
    p.set_defaults(run=_verbs.info)

    p = sub.add_parser("check", help="compile and link every stage; errors mapped to your files")
    _effect_args(p)
    _common_gl(p)
    p.set_defaults(run=_verbs.check)

    p = sub.add_parser("render", help="draw an effect to a PNG")
    _effect_args(p)
    _draw_args(p)
    p.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="OUT",
        help="output image (.png, .npy for raw values; .gif/.mp4 with --frames)",
    )
    p.add_argument(
        "--out",
        dest="outputs",
        type=_args.named_path,
        action="append",
        default=[],
        metavar="NAME=PATH",
        help="also save the attachment of fragment output NAME (MRT), or 'depth' as a 16-bit PNG",
    )
    p.add_argument(
        "--texture",
        type=_args.named_path,
        action="append",
        default=[],
        metavar="NAME=PATH",
        help="bind an image file to sampler NAME",
    )
    p.add_argument(
        "--frames",
        type=_args.positive,
        default=1,
        metavar="N",
        help="render N frames with time = i / fps and frame = i",
    )
    p.add_argument(
        "--fps", type=float, default=30.0, help="frames per second of an animation (default 30)"
    )
    p.add_argument("--samples", type=int, default=0, metavar="N",
                   help="multisample anti-aliasing with N samples, resolved before saving")  # fmt: skip
    p.add_argument("--stats", action="store_true", help="print primitives generated and GPU time")
    _common_gl(p)
    p.set_defaults(run=_verbs.render)

    p = sub.add_parser(
        "watch", help="re-render on every save; keeps the last good program, shows mapped errors"
    )
    _effect_args(p)
    _draw_args(p)
    p.add_argument(
        "-o", "--output", required=True, metavar="OUT", help="the image to keep up to date (.png)"
    )
    p.add_argument(
        "--interval", type=float, default=0.25, help="seconds between checks (default 0.25)"
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=None,
        help="stop after this many seconds (default: run until Ctrl-C)",
    )
    p.add_argument(
        "--window",
        action="store_true",
        help="also show the image in a window (needs glfw and a display)",
    )
    _common_gl(p)
    p.set_defaults(run=_verbs.watch)

    p = sub.add_parser(
        "capture", help="transform-feedback capture of the last vertex stage to .ply/.obj/.npz"
    )
    _effect_args(p)
    _draw_args(p)
    p.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="OUT",
        help="output mesh (.ply, .obj, or .npz with every varying)",
    )
    p.add_argument(
        "--varying",
        action="append",
        default=None,
        metavar="NAME",
        help="capture only these outputs (default: all)",
    )
    _common_gl(p)
    p.set_defaults(run=_verbs.capture)

    p = sub.add_parser(
        "layout", help="offset, size, alignment and strides of every block member (std140/std430)"
    )
    p.add_argument("file", metavar="FILE", help="a GLSL or effect file with uniform/buffer blocks")
    p.add_argument("--block", metavar="NAME", help="only this block")
    std = p.add_mutually_exclusive_group()
    std.add_argument(
        "--std140",
        dest="std",
        action="store_const",
        const="std140",
        help="lay every block out as std140",
    )
    std.add_argument(
        "--std430",
        dest="std",
        action="store_const",
        const="std430",
        help="lay every block out as std430",
    )
    p.add_argument(
        "--verify",
        action="store_true",
        help="compile the blocks on the driver and diff its offsets",
    )
    p.add_argument("--json", action="store_true", help="machine-readable output")
    _common_gl(p)
    p.set_defaults(run=_verbs.layout)

    p = sub.add_parser("demo", help="the lecture's case studies, rendered")
    p.add_argument("name", nargs="?", metavar="NAME", help="one demo (default: all); see --list")
    p.add_argument("--list", action="store_true", help="list the demos")
    p.add_argument(
        "-o",
        "--output",
        default="out",
        metavar="DIR",
        help="folder for the pictures (default: out)",
    )
    p.add_argument(
        "--size", type=_args.positive, default=None, metavar="N", help="panel size in pixels"
    )
    p.add_argument(
        "--steps",
        type=_args.positive,
        default=None,
        metavar="S",
        help="life, life3d: generations to run",
    )
    p.add_argument(
        "--variant",
        default=None,
        help="life, life3d: fetch, gather, gather4, compute, packed or numpy",
    )
    p.add_argument(
        "--pattern",
        default=None,
        metavar="NAME|FILE.rle",
        help="life, life3d: soup, glider, pulsar, gosper-glider-gun, r-pentomino, ... or an .rle file",
    )
    _common_gl(p)
    p.set_defaults(run=_verbs.demo)

    p = sub.add_parser(
        "bench", help="throughput figures, with the baseline measured in the same run"
    )
    p.add_argument(
        "name", nargs="?", metavar="NAME", help="one benchmark (default: all); see --list"
    )
    p.add_argument("--list", action="store_true", help="list the benchmarks")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument(
        "--size",
        type=_args.positive,
        default=None,
        metavar="N",
        help="board or image size (default per benchmark)",
    )
    p.add_argument(
        "--steps",
        type=_args.positive,
        default=None,
        metavar="S",
        help="life: generations per variant (default 64)",
    )
    p.add_argument(
        "--variant", action="append", default=None, help="life: only these variants (repeatable)"
    )
    p.add_argument(
        "--plot",
        metavar="PNG",
        help="life: also run 256, 512 and --size, and plot cells/s per variant and size",
    )
    _common_gl(p)
    p.set_defaults(run=_verbs.bench)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
    print(f"warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    parser = create_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help is 0, bad usage is 2
        return int(exc.code or 0)
    previous = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        return int(args.run(args) or 0)
    except _verbs.UsageProblem as exc:
        print(f"glslkit {args.verb}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ShaderError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_INPUT
    except GlslkitError as exc:
        print(f"glslkit {args.verb}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `glslkit info | head`: the reader left; that is not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        warnings.showwarning = previous


__all__ = ["EXIT_DRIVER", "EXIT_INPUT", "EXIT_OK", "EXIT_USAGE", "create_parser", "main"]
