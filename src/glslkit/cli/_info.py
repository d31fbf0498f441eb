"""`glslkit info`: the renderer, versions, limits and EGL devices."""

from __future__ import annotations

import argparse
import json

from ..gpu import describe_probe
from . import _flags
from ._build import context

HELP = "renderer, GL/GLSL version, limits, EGL devices"
EXAMPLE = "glslkit info --json"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="machine-readable output")
    _flags.device(p)


def run(args: argparse.Namespace) -> int:

    with context(args) as gpu:
        caps = gpu.caps
        data = caps.as_dict() | {"egl": describe_probe()}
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
    for dev in data["egl"]["devices"]:
        print(f"found      {dev}")
    for note in notes:
        print(f"note       {note}")
    print("limits")
    for k, v in caps.limits.items():
        print(f"  {k.removeprefix('GL_'):<48} {v}")
    return 0
