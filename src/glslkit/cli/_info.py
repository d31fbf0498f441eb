"""`glslkit info`: the renderer, versions, limits and EGL devices."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..gpu import describe_probe
from . import _flags
from ._build import context

HELP = "renderer, GL/GLSL version, limits, EGL devices"
EXAMPLE = "glslkit info --json"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="machine-readable output")
    _flags.device(p)


def languages(caps: Any) -> dict[str, Any]:
    """Which shader languages beyond desktop GLSL run here: each GLSL ES version (its
    compatibility extension), and the Vulkan GLSL path (glslang and SPIRV-Cross found)."""
    import shutil

    from ..source._effect import ES_VERSIONS

    missing = [t for t, exe in (("glslang-tools", "glslangValidator"), ("spirv-cross", "spirv-cross"))
               if shutil.which(exe) is None]  # fmt: skip
    return {
        "glsl_es": {v: ext in caps.extensions for v, ext in ES_VERSIONS.items()},
        "vulkan_glsl": {"available": not missing, "missing": missing,
                        "gl_spirv": "GL_ARB_gl_spirv" in caps.extensions},
    }  # fmt: skip


def run(args: argparse.Namespace) -> int:

    with context(args) as gpu:
        caps = gpu.caps
        data = caps.as_dict() | {"egl": describe_probe(), "languages": languages(caps)}
        notes = list(gpu.notes)
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    print(f"renderer   {caps.renderer}")
    print(f"vendor     {caps.vendor}")
    print(f"OpenGL     {caps.version_string}")
    print(f"GLSL       {caps.glsl_version}")
    print(f"device     {data['device']}{'  (software rasterizer)' if caps.is_software else ''}")
    timers = (
        "trustworthy"
        if caps.timer_trustworthy
        else "not meaningful on this renderer (wall clock is used)"
    )
    print(f"timers     {timers}")
    lang = data["languages"]
    es = ", ".join(v for v, ok in lang["glsl_es"].items() if ok) or "none"
    print(f"GLSL ES    {es} (compiled as they are, through GL_ARB_ES*_compatibility)")
    vk = lang["vulkan_glsl"]
    tools = (
        "glslang + SPIRV-Cross to GL GLSL 4.50"
        if vk["available"]
        else f"missing {', '.join(vk['missing'])}"
    )
    print(f"Vulkan     {tools}; GL_ARB_gl_spirv {'yes' if vk['gl_spirv'] else 'no'} (not used)")
    for dev in data["egl"]["devices"]:
        print(f"found      {dev}")
    for note in notes:
        print(f"note       {note}")
    print("limits")
    for k, v in caps.limits.items():
        print(f"  {k.removeprefix('GL_'):<48} {v}")
    return 0
