"""glslViewer's multi-buffer fragment files as pipelines, with no pipeline file.

One fragment file holds every pass, told apart by macros: `#ifdef BUFFER_N` renders into the
texture `u_bufferN`, `#ifdef DOUBLE_BUFFER_N` into `u_doubleBufferN`, which reads its own
last frame (ping-pong), and the code outside them is the main pass, drawn last. Passes run
BUFFER_0, 1, ... then DOUBLE_BUFFER_0, 1, ... then main; a pass reading a buffer that has
not run yet this frame (itself included) reads that buffer's previous frame. Textures given
with --texture (u_tex0=img.png, ...) go to every pass that samples them. glslViewer's 3D
scene passes (POSTPROCESSING with u_scene, BACKGROUND, FLOOR) are refused by name.
GLSL Sandbox's `uniform sampler2D backbuffer;` is the main pass's own previous frame (black
at the first), unless --texture backbuffer=FILE gives it.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

from .._files import read_bytes
from ..errors import InputError
from ..scene._textures import TextureSpec
from ..source import GLSLVIEWER_PASS as _PASS_MACRO
from ..source import SANDBOX_BACKBUFFER, is_glslviewer
from ._file import PassSpec, PipelineSpec

__all__ = ["is_glslviewer", "load_glslviewer"]

_SCENE_MACRO = re.compile(
    r"^[ \t]*#[ \t]*(?:ifdef|if|elif)\b[^\n]*?\b(POSTPROCESSING|BACKGROUND|FLOOR)\b", re.M
)
_OUT = re.compile(r"\bout\s+(?:(?:highp|mediump|lowp)\s+)?vec4\s+(\w+)\s*;")


def load_glslviewer(path: str | Path,
                    textures: Sequence[tuple[str, str]] = ()) -> PipelineSpec:  # fmt: skip
    """The pipeline a glslViewer multi-buffer file describes (see the module's docstring);
    `textures` are --texture's NAME=FILE pairs. InputError for a 3D scene pass."""
    path = Path(path)
    text = read_bytes(path, "source").decode("utf-8", errors="replace")
    scene = _SCENE_MACRO.search(text)
    if scene:
        line = text.count("\n", 0, scene.start()) + 1
        raise InputError(f"#ifdef {scene.group(1)}: glslViewer's 3D scene passes (a model, u_scene, "
                         "u_sceneDepth) are not run here; glslkit runs BUFFER_N, DOUBLE_BUFFER_N and "
                         "the main pass", path=str(path), line=line)  # fmt: skip
    found = {(bool(m.group(1)), int(m.group(2))) for m in _PASS_MACRO.finditer(text)}
    singles = sorted(n for double, n in found if not double)
    doubles = sorted(n for double, n in found if double)
    order = [f"buffer{n}" for n in singles] + [f"doubleBuffer{n}" for n in doubles] + ["main"]
    out = _OUT.search(text).group(1) if _OUT.search(text) else "gl_FragColor"  # type: ignore[union-attr]
    files, sampling = {}, {}
    for name, given in textures:
        t = TextureSpec.parse(given, f"--texture {name}")
        files[name] = t.files[0]
        sampling[name] = (t.filter or "linear", t.wrap or "repeat", False)  # as a lone effect
    spec = PipelineSpec(path, None, f"main.{out}", {})
    for name in order:
        defines: dict[str, str | None] = {}
        if name.startswith("buffer"):
            defines[f"BUFFER_{name.removeprefix('buffer')}"] = None
        elif name.startswith("doubleBuffer"):
            defines[f"DOUBLE_BUFFER_{name.removeprefix('doubleBuffer')}"] = None
        inputs = dict(files)
        for other in order[:-1]:
            sampler = f"u_{other}"  # u_buffer0, u_doubleBuffer0
            later = order.index(other) >= order.index(name)
            inputs[sampler] = f"{other}.{out}" + ("@previous" if later else "")
        if name == "main" and "backbuffer" not in files and SANDBOX_BACKBUFFER.search(text):
            inputs["backbuffer"] = f"main.{out}@previous"  # GLSL Sandbox: the last frame shown
        fmt = "rgba8" if name == "main" else "rgba32f"
        spec.passes.append(PassSpec(name, [path], None, {out: fmt}, inputs, "full", {}, defines,
                                    (0.0, 0.0, 0.0, 0.0), False, False, 1, None, 0,
                                    optional_inputs=True, sampling=dict(sampling),
                                    require_samplers=True))  # fmt: skip
    return spec
