"""Every CLI flag, defined once; verbs take the groups they use. Help comes from the registries."""

from __future__ import annotations

import argparse

from ..geometry import BUILTIN_NAMES, FILE_SUFFIXES
from ..geometry._conventions import ROLES
from ..gpu import MODES
from . import _args

DEFAULT_TIMEOUT = 600.0


def device(p: argparse.ArgumentParser) -> None:
    p.add_argument("--device", type=_args.device,
                   help="auto (default), llvmpipe, nvidia, gpu, or an EGL device index; env GLSLKIT_DEVICE")  # fmt: skip


def timeout(p: argparse.ArgumentParser, help_more: str = "") -> None:
    p.add_argument("--timeout", type=_args.seconds, default=DEFAULT_TIMEOUT, metavar="SECONDS",
                   help=f"stop GPU work that runs longer (default {DEFAULT_TIMEOUT:g}, every verb; 0: no "
                        "limit). The work runs in a worker process that is killed on timeout or Ctrl-C"
                        + help_more)  # fmt: skip


def effect(p: argparse.ArgumentParser, *, many: bool = True) -> None:
    p.add_argument("effect", nargs="+" if many else 1, metavar="EFFECT",
                   help="an effect file (sections, guards, or one stage), one file per stage "
                        "(.vert .tesc/.cont .tese/.eval .geom .frag .comp, name_vs.glsl ...), "
                        "FILE#Variant to pick a section variant, or a pipeline .toml")  # fmt: skip
    p.add_argument("-D", "--define", type=_args.define, action="append", default=[],
                   metavar="NAME[=VALUE]", help="a preprocessor macro for every stage")  # fmt: skip
    include_path(p)
    p.add_argument("--stage", type=_args.file_stage, action="append", default=[], metavar="FILE=STAGE",
                   help="say which stage a file is (vert, tesc, tese, geom, frag, comp)")  # fmt: skip
    p.add_argument("--section", type=_args.section, action="append", default=[], metavar="STAGE=NAME",
                   help="use section '-- NAME' for STAGE, e.g. TessEval=FlatTessEval")  # fmt: skip


def include_path(p: argparse.ArgumentParser) -> None:
    p.add_argument("-I", "--include-path", action="append", default=[], metavar="DIR",
                   help="another folder to search for #include files (and, for a pipeline "
                        "file, one its paths may lead to)")  # fmt: skip


def mesh(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mesh", default=None, metavar="NAME|PATH",
                   help=f"{BUILTIN_NAMES}, or a {'/'.join(s.lstrip('.') for s in FILE_SUFFIXES)} file "
                        "(default: one that suits the effect; a full-screen triangle for fragment-only effects). "
                        "Patches: quad (XY), quad-grid (XZ), bezier-patch, teapot; plane lies in XZ")  # fmt: skip
    p.add_argument("--mode", default=None, choices=MODES, metavar="MODE",
                   help=f"draw mode: {', '.join(MODES)} (default: patches for tessellation effects, else the mesh's)")  # fmt: skip
    p.add_argument("--patch-order", type=_args.patch_order, default=None, metavar="ORDER",
                   help="the order of each patch's control points: ccw (glslkit's quads: corners "
                        "around), rows (p00 p10 p01 p11, as LearnOpenGL's terrain TES reads "
                        "them), or a permutation like 0,1,3,2")  # fmt: skip
    p.add_argument("--patch-vertices", type=_args.positive, default=None, metavar="N",
                   help="vertices per patch (default: the TCS's layout(vertices=N), else the mesh's)")  # fmt: skip
    p.add_argument(
        "--instances",
        type=_args.positive,
        default=1,
        metavar="N",
        help="instanced draw of N copies",
    )
    p.add_argument("--attr", type=_args.attribute, action="append", default=[], metavar="NAME=FILE.npy[:DIV]",
                   help="feed vertex input NAME from an (N, k) array; :1 advances it per instance "
                        "(float or integer; a mat4 input takes 16 columns)")  # fmt: skip


def camera(p: argparse.ArgumentParser) -> None:
    p.add_argument("--orbit", type=_args.orbit, default=None, metavar="AZ,EL",
                   help="camera azimuth and elevation in degrees (default 30,20)")  # fmt: skip
    p.add_argument("--radius", type=_args.radius, default=None, metavar="R",
                   help="frame a sphere of this radius around the mesh centre (default: the mesh's own)")  # fmt: skip
    p.add_argument("--up", type=_args.up, default=None, metavar="AXIS",
                   help="the world's up axis: y (default), z (Z-up models), -y, or X,Y,Z")  # fmt: skip


def inputs(p: argparse.ArgumentParser) -> None:
    """Values for the effect: uniforms, block members, roles, textures, channels, buffers, images."""

    p.add_argument("--set", type=_args.assignment, action="append", default=[], metavar="NAME=VALUE",
                   help="a uniform or block member (Block.member, block[1].member): a number, true/false, "
                        "a comma list (vectors; matrices column-major), or FILE.npy / FILE.json for "
                        "arrays and structs")  # fmt: skip
    p.add_argument("--bind", type=_args.binding, action="append", default=[], metavar="NAME=ROLE",
                   help=f"fill uniform NAME by convention: {', '.join(ROLES)}")  # fmt: skip
    p.add_argument("--texture", type=_args.named_path, action="append", default=[], metavar="NAME=PATH",
                   help="bind an image file (or a .npy array in GL order, row 0 the bottom; floats kept) to sampler NAME (NAME[i]: an element of an array of samplers)")  # fmt: skip
    p.add_argument("--buffer", type=_args.buffer_spec, action="append", default=[], metavar="NAME=FILE.npy|BYTES",
                   help="a storage buffer for block NAME: its contents from a .npy file, or a size in bytes")  # fmt: skip
    p.add_argument("--image", type=_args.image_spec, action="append", default=[], metavar="NAME=WxH:FORMAT",
                   help="an image uniform NAME (image2D ...; NAME[i] for an element of an array) backed by a new texture of zeros")  # fmt: skip
    p.add_argument("--channel", type=_args.channel, action="append", default=[], metavar="N=IMAGE",
                   help="Shadertoy: bind an image (or .npy) to iChannelN")  # fmt: skip


def size(p: argparse.ArgumentParser, help: str = "image size") -> None:
    p.add_argument("--size", type=_args.size, default=None, metavar="WxH",
                   help=f"{help} (default 512x512, or a pipeline file's own; N for a square)")  # fmt: skip


def draw(p: argparse.ArgumentParser) -> None:
    size(p)
    p.add_argument("--wireframe", action="store_true",
                   help="the polygon edges in one colour over the shaded picture, to see the tessellation")  # fmt: skip
    p.add_argument("--wireframe-own", action="store_true",
                   help="the polygon edges alone, coloured by the effect's own fragment shader")  # fmt: skip
    p.add_argument("--cull", action="store_true", help="cull back faces")
    p.add_argument("--front-face", choices=("ccw", "cw"), default="ccw",
                   help="which winding faces the viewer: ccw (default, GL's and Vulkan's), or cw "
                        "(as glFrontFace(GL_CW) or VK_FRONT_FACE_CLOCKWISE)")  # fmt: skip
    p.add_argument("--depth-test", type=_args.depth_test, default="less", metavar="FUNC",
                   help="off, or the depth comparison: less (default), lequal, equal, gequal, "
                        "greater, notequal, always, never")  # fmt: skip
    p.add_argument("--depth-write", type=_args.on_off, default=True, metavar="on|off",
                   help="off: test against the depth buffer without writing it (default on)")  # fmt: skip
    p.add_argument("--blend", type=_args.blend, default=None, metavar="MODE",
                   help="blend each fragment with the target: none (default), add, alpha, "
                        "premultiplied, multiply")  # fmt: skip
    p.add_argument("--point-size", type=_args.point_size, default=None, metavar="PX",
                   help="pixels a point covers where the program does not write gl_PointSize "
                        "(a program that writes it is obeyed)")  # fmt: skip
    p.add_argument("--background", type=_args.color, default=None, metavar="R,G,B[,A]",
                   help="clear color r,g,b[,a] (default 0,0,0,1; 0,0,0,0 with --alpha keep)")  # fmt: skip
    p.add_argument("--samples", type=_args.samples, default=0, metavar="N",
                   help="multisample anti-aliasing with N samples, resolved before saving")  # fmt: skip
    p.add_argument("--shadertoy", action="store_true",
                   help="treat a fragment file as Shadertoy code even without mainImage() detection")  # fmt: skip


def output(p: argparse.ArgumentParser, *, required: bool = True,
           help: str = "output image (.png, .npy for raw values; .gif/.mp4 with --frames)") -> None:  # fmt: skip
    """-o: the verb's one main output."""
    p.add_argument("-o", "--output", required=required, metavar="OUT", help=help)


def named_outputs(p: argparse.ArgumentParser, help: str | None = None) -> None:
    """--out NAME=PATH: the named outputs beside -o (attachments, images, buffers)."""
    p.add_argument("--out", dest="outputs", type=_args.output_spec, action="append", default=[],
                   metavar="NAME=PATH",
                   help=help or "also save the attachment of fragment output NAME (MRT, .png/.npy), "
                                "or 'depth' as a 16-bit PNG")  # fmt: skip


def alpha(p: argparse.ArgumentParser) -> None:
    p.add_argument("--alpha", choices=("opaque", "keep"), default="opaque",
                   help="PNG alpha: opaque (default: what the screen shows; a vec3 colour or alpha 0 "
                        "is not invisible) or keep the shader's alpha (the background then clears to "
                        "alpha 0 unless --background says otherwise)")  # fmt: skip


def outputs(p: argparse.ArgumentParser) -> None:
    output(p)
    named_outputs(p)
    alpha(p)


def frames(p: argparse.ArgumentParser, help: str | None = None) -> None:
    p.add_argument("--frames", type=_args.positive, default=1, metavar="N",
                   help=help or "render N frames with time = i / fps and frame = i (a .gif or .mp4)")  # fmt: skip
    p.add_argument(
        "--fps", type=_args.fps, default=30.0, help="frames per second of an animation (default 30)"
    )
    p.add_argument("--time", type=_args.clock, default=0.0, metavar="SECONDS",
                   help="the time uniforms' value at the first frame (iTime, u_time, time ...; "
                        "default 0): a still at t = 2.5 s, or an animation from there")  # fmt: skip


def stats(p: argparse.ArgumentParser) -> None:
    p.add_argument("--stats", action="store_true", help="print primitives generated and GPU time")


def groups(p: argparse.ArgumentParser) -> None:
    p.add_argument("--groups", type=_args.groups, default=None, metavar="X[,Y,Z]",
                   help="compute: work groups to dispatch (default: one invocation a texel of the "
                        "first --image, else 1)")  # fmt: skip


def batch(p: argparse.ArgumentParser) -> None:
    """Frames and sweep points over many contexts (glslkit.batch)."""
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


def debug(p: argparse.ArgumentParser, *, implied: bool = False) -> None:
    """printf and probes: which invocations print, and the cap."""
    if not implied:
        p.add_argument("--debug", action="store_true",
                       help="compile printf() calls in the shaders and print what they wrote")  # fmt: skip
    p.add_argument("--pixel", type=_args.ints(2, "X,Y"), default=None, metavar="X,Y",
                   help="debug: only this pixel's fragments print (gl_FragCoord counting, from the bottom-left)")  # fmt: skip
    p.add_argument("--vertex", type=_args.count, default=None, metavar="N",
                   help="debug: only vertex gl_VertexID = N prints")  # fmt: skip
    p.add_argument("--patch", type=_args.count, default=None, metavar="N",
                   help="debug: only patch (primitive) gl_PrimitiveID = N prints in TCS/TES/GS")  # fmt: skip
    p.add_argument("--invocation", type=_args.ints(3, "X,Y,Z"), default=None, metavar="X,Y,Z",
                   help="debug: only this compute invocation (gl_GlobalInvocationID) prints")  # fmt: skip
    p.add_argument("--probe", action="append", default=[], metavar="FILE:LINE:EXPR",
                   help="print EXPR after that line, without editing the file (repeatable; implies --debug)")  # fmt: skip
    p.add_argument("--cap", type=_args.positive, default=1000, metavar="N",
                   help="debug: keep at most N records (default 1000); the rest are counted")  # fmt: skip
