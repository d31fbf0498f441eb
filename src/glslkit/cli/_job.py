"""Flags -> a Job: the only code below argparse that reads draw flags, and the one place that
refuses a flag the input cannot honour (a pipeline file names its own meshes and textures)."""

from __future__ import annotations

import argparse
import os
from typing import Any

from ..errors import UsageError
from ..scene import CameraSpec, DebugSpec, DrawSpec, EffectRef, Inputs, Job

# Flags a pipeline file cannot take (its passes name their meshes, textures and states), with
# what to do instead. Every other job flag is honoured for pipelines.
PIPELINE_REFUSES = {
    "mesh": 'each [[pass]] names its mesh (mesh = "teapot")',
    "mode": "a pass's mode comes from its effect and mesh",
    "patch_vertices": "a pass's patch size comes from its effect (layout(vertices = N))",
    "instances": "set instances = N in the [[pass]]",
    "attr": "a pass's vertex inputs come from its mesh",
    "bind": "a pass's uniforms are filled by their names",
    "texture": 'name textures in a pass\'s inputs = { sampler = "file.png" }',
    "channel": 'name textures in a pass\'s inputs = { iChannel0 = "file.png" }',
    "buffer": "storage buffers are not part of pipeline files yet",
    "image": "a compute pass writes its outputs as images",
    "wireframe": "pipeline passes draw filled",
    "wireframe_own": "pipeline passes draw filled",
    "cull": "set cull = true in the [[pass]]",
    "front_face": 'set front_face = "cw" in the [[pass]]',
    "depth_test": 'set depth_test = "lequal" (or false) in the [[pass]]',
    "depth_write": "set depth_write = false in the [[pass]]",
    "blend": 'set blend = "add" in the [[pass]]',
    "point_size": "set point_size = 4 in the [[pass]]",
    "patch_order": 'set patch_order = "rows" in the [[pass]]',
    "samples": "pipeline passes are single-sampled",
    "background": "set clear = [R, G, B, A] in the [[pass]]",
    "shadertoy": "a pass's effect is read as it is",
    "stage": 'give a pass its stage files as a list: effect = ["a.vert", "a.frag"]',
    "section": 'pick a section per pass: effect = "file.glsl#Variant"',
    "outputs": "name what to write with --show PASS.OUTPUT=PATH",
    "alpha": "a pipeline's -o is written opaque",
    "debug": "debug a pass's effect on its own: glslkit debug PASS.glsl",
    "probe": "debug a pass's effect on its own: glslkit debug PASS.glsl",
    "workers": "a pipeline renders in one process",
    "cluster": "a pipeline renders in one process",
    "sweep": "a pipeline renders in one process; sweep a pass's effect on its own",
    "sweep_list": "a pipeline renders in one process; sweep a pass's effect on its own",
    "stats": "pipeline passes are timed with glslkit bench",
}
EFFECT_REFUSES = {"show": "--show PASS.OUTPUT is for pipeline files; use --out NAME=PATH"}


def flag_name(dest: str) -> str:
    return "--" + dest.replace("_", "-")


def given(args: argparse.Namespace) -> frozenset[str]:
    """The flags given on the command line (set by cli.main; empty when called otherwise)."""
    return getattr(args, "given", frozenset())


def refuse(args: argparse.Namespace, refused: dict[str, str], why: str) -> None:
    """UsageError for the first given flag in `refused`, with the reason and what to do."""
    for dest in given(args):
        if dest in refused:
            raise UsageError(f"{flag_name(dest)}: {why}; {refused[dest]}")


def effect_ref(args: argparse.Namespace, paths: list[str] | None = None) -> EffectRef:
    """The effect the flags name (-D, -I, --stage, --section, --shadertoy)."""
    files = tuple(paths if paths is not None else args.effect)
    stages = tuple(getattr(args, "stage", ()) or ())
    if paths is not None:  # one program of several (check): the --stage flags for its files
        mine = {os.path.realpath(f) for f in files}
        stages = tuple((k, v) for k, v in stages if os.path.realpath(k) in mine)
    return EffectRef(files, defines=tuple(getattr(args, "define", ()) or ()),
                     include_path=tuple(getattr(args, "include_path", ()) or ()),
                     stages=stages,
                     sections=tuple(getattr(args, "section", ()) or ()),
                     shadertoy=bool(getattr(args, "shadertoy", False)))  # fmt: skip


def job_from_args(args: argparse.Namespace, paths: list[str] | None = None, *,
                  pipeline_takes: frozenset[str] = frozenset()) -> Job:  # fmt: skip
    """The Job the flags describe; a verb that lacks a flag gets its default. For a pipeline
    file, the flags of PIPELINE_REFUSES are refused, but those in `pipeline_takes` (a verb
    that honours them for pipelines: debug's printf flags)."""
    ref = effect_ref(args, paths)
    if ref.is_pipeline:
        takes = set(pipeline_takes) | ({"texture"} if ref.is_glslviewer else set())
        refused = {k: v for k, v in PIPELINE_REFUSES.items() if k not in takes}
        what = "a pipeline file"
        if ref.is_glslviewer:  # one fragment file whose passes (or backbuffer) make it one
            what = (
                "a pipeline in one file (glslViewer's BUFFER_N passes or GLSL Sandbox's backbuffer)"
            )
        if ref.files[0].lower().endswith(".json"):  # a Shadertoy export says its own inputs
            what = "a Shadertoy export"
            toy = ("a channel is an input of its pass in the export: a texture input whose file "
                   "lies beside the JSON, under the name the site gave it")  # fmt: skip
            refused |= {"texture": toy, "channel": toy}
        refuse(args, refused, f"{ref.files[0]} is {what}")
    else:
        refuse(args, EFFECT_REFUSES, f"{ref.files[0]} is not a pipeline file")

    def get(name: str, default: Any = None) -> Any:
        value = getattr(args, name, default)
        return default if value is None else value

    textures = [*get("texture", []), *((f"iChannel{n}", p) for n, p in get("channel", []))]
    inputs = Inputs(values=tuple(get("set", [])), bind=tuple(get("bind", [])),
                    textures=tuple(textures), buffers=tuple(get("buffer", [])),
                    attributes=tuple(get("attr", [])), images=tuple(get("image", [])))  # fmt: skip
    camera = CameraSpec(get("orbit"), get("radius"), get("up"))
    size = get("size")
    draw = DrawSpec(size=tuple(size) if size else None, mode=get("mode"),
                    patch_vertices=get("patch_vertices"), instances=get("instances", 1),
                    wireframe=bool(get("wireframe", False) or get("wireframe_own", False)),
                    wireframe_own=bool(get("wireframe_own", False)), cull=bool(get("cull", False)),
                    front_face=get("front_face", "ccw"),
                    background=_background(get("background"), get("alpha")),
                    samples=get("samples", 0), alpha=get("alpha", "opaque"),
                    frames=get("frames", 1), fps=get("fps", 30.0), time=get("time", 0.0),
                    depth_test=get("depth_test", "less"), depth_write=get("depth_write", True),
                    blend=get("blend"), point_size=get("point_size"),
                    patch_order=get("patch_order"))  # fmt: skip
    probes = tuple(get("probe", []))
    debug = DebugSpec(enabled=bool(get("debug", False)) or bool(probes), probes=probes,
                      pixel=get("pixel"), vertex=get("vertex"), patch=get("patch"),
                      invocation=get("invocation"), cap=get("cap", 1000))  # fmt: skip
    return Job(ref, mesh=get("mesh"), inputs=inputs, camera=camera, draw=draw, debug=debug,
               output=get("output"), outputs=tuple(get("outputs", [])),
               device=get("device"))  # fmt: skip


def _background(given: Any, alpha: str | None) -> tuple[float, float, float, float]:
    """The clear colour: --background's; without it opaque black, or with --alpha keep
    transparent black (what nothing drew, a discarded fragment included, is transparent, as on
    a WebGL canvas)."""
    if given is not None:
        r, g, b, a = given  # _args.color gives four
        return (float(r), float(g), float(b), float(a))
    return (0.0, 0.0, 0.0, 0.0 if alpha == "keep" else 1.0)
