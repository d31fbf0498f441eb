"""Vulkan GLSL (`layout(set = S, binding = B)`, `layout(push_constant)`, `gl_VertexIndex`) run
on OpenGL: each stage is compiled by glslang to SPIR-V for Vulkan and turned back into GL
GLSL 4.50 by SPIRV-Cross, then compiled by the GL driver as any stage.

One mapping, documented: descriptor set S, binding B becomes GL binding 16 * S + B (B below
16), rewritten in the stage's own text before glslang sees it (so lines stay where they are);
a push-constant block becomes a std140 uniform block of the same name (set its members with
--set Block.member like any block); gl_VertexIndex and gl_InstanceIndex become gl_VertexID
and gl_InstanceID. glslang's errors are mapped to the user's file and line. No GL here.

The translated effect is marked `vulkan_raster`: glslkit then draws it as Vulkan does (rows
top first, depth 0..1, Vulkan's front faces: gpu._state.VULKAN_RASTER) and loads its picture
files top row first, so its pictures come out as on a Vulkan window.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from dataclasses import replace
from pathlib import Path

from ..errors import Diagnostic, EffectError, MissingDependency, ShaderError
from ._reference import EXTENSIONS, glslang, parse
from ._stage import STAGE_TITLES, EffectSource, StageSource

__all__ = [
    "SET_STRIDE",
    "from_vulkan",
    "is_vulkan",
    "is_vulkan_text",
    "push_constant_blocks",
    "spirv_cross",
]

SET_STRIDE = 16  # GL binding = SET_STRIDE * set + binding
_MARKERS = re.compile(
    r"\blayout\s*\([^)]*\b(set\s*=|push_constant|constant_id\s*=)|"
    r"\bgl_(VertexIndex|InstanceIndex)\b|\bsubpassInput"
)
_LAYOUT = re.compile(r"\blayout\s*\(([^)]*)\)")


def is_vulkan(source: EffectSource) -> bool:
    """Whether any stage is written for Vulkan: descriptor sets, push constants or
    gl_VertexIndex / gl_InstanceIndex (which GL GLSL does not have)."""
    return any(is_vulkan_text(st.text) for st in source.stages.values())


def is_vulkan_text(text: str) -> bool:
    """Whether GLSL `text` is written for Vulkan (see is_vulkan), comments aside."""
    return bool(_MARKERS.search(_code(text)))


def push_constant_blocks(text: str) -> set[str]:
    """The block names of `layout(push_constant) uniform NAME { ... }` in `text`."""
    return set(
        re.findall(r"\blayout\s*\([^)]*\bpush_constant\b[^)]*\)\s*uniform\s+(\w+)", _code(text))
    )


def _code(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def spirv_cross() -> str:
    """SPIRV-Cross's path, or MissingDependency saying how to install it."""
    path = shutil.which("spirv-cross")
    if path is None:
        raise MissingDependency("Vulkan GLSL runs through glslang and SPIRV-Cross: sudo apt-get "
                                "install -y glslang-tools spirv-cross")  # fmt: skip
    return path


def _layouts(code: str) -> list[tuple[re.Match[str], dict[str, str]]]:
    """Every layout(...) of `code` with its KEY = VALUE items (bare words like std140 left out)."""
    return [(m, {i.split("=")[0].strip(): i.split("=", 1)[1].strip()
                 for i in m.group(1).split(",") if "=" in i})
            for m in _LAYOUT.finditer(code)]  # fmt: skip


def _sets(st: StageSource) -> list[tuple[int, int, int]]:
    """(set, binding, line) of every layout(set = ..., binding = ...) of the stage's code.
    EffectError for a set or binding that is not a number (a macro: the mapping needs it)."""
    out = []
    code = _code(st.text)
    for m, keys in _layouts(code):
        if "set" not in keys:
            continue
        line = code.count("\n", 0, m.start()) + 1
        try:
            out.append((int(keys["set"], 0), int(keys.get("binding", "0"), 0), line))
        except ValueError:
            path, fline, _ = st.locate(line)
            raise EffectError(f"layout({m.group(1).strip()}): glslkit maps set S, binding B to GL "
                              f"binding {SET_STRIDE} S + B and needs both as numbers, not macros",
                              path=path, line=fline) from None  # fmt: skip
    return out


def _check_sets(source: EffectSource) -> None:
    """EffectError where two (set, binding) pairs would share a GL binding: with a set above 0
    in the effect, every binding is below SET_STRIDE."""
    pairs = [(s, b, line, st) for st in source.stages.values() for s, b, line in _sets(st)]
    if not any(s > 0 for s, _b, _l, _st in pairs):
        return
    for s, b, line, st in pairs:
        if b >= SET_STRIDE:
            path, fline, _ = st.locate(line)
            raise EffectError(f"set = {s}, binding = {b}: glslkit maps set S, binding B to GL binding "
                              f"{SET_STRIDE} S + B, so with sets above 0 every binding is below "
                              f"{SET_STRIDE} (else two would share a GL binding)", path=path,
                              line=fline)  # fmt: skip


def _check_arrays(source: EffectSource) -> None:
    """EffectError where an array of samplers, images or blocks would overlap another binding
    in GL: Vulkan gives an array one binding (a descriptor count), GL one unit an element, so
    set S, binding B of N elements takes GL units 16 S + B .. 16 S + B + N - 1."""
    taken: dict[str, list[tuple[int, int, int, int, int, StageSource]]] = {}
    for st in source.stages.values():
        code = _code(st.text)
        for m, keys in _layouts(code):
            if "binding" not in keys:
                continue
            after = re.match(r"\s*(?:\w+\s+)*?(uniform|buffer)\s+(\w+)\s*(\{[^}]*\}\s*\w+|\w+)?\s*"
                             r"(?:\[\s*(\d+)\s*\])?", code[m.end():])  # fmt: skip
            if after is None:
                continue
            try:
                s, b = int(keys.get("set", "0"), 0), int(keys["binding"], 0)
            except ValueError:
                continue  # _sets says so
            kind = after.group(2)
            cls = ("buffer" if after.group(1) == "buffer" else "texture" if "sampler" in kind
                   else "image" if "image" in kind else "block")  # fmt: skip
            n = int(after.group(4)) if after.group(4) else 1
            line = code.count("\n", 0, m.start()) + 1
            taken.setdefault(cls, []).append((s, b, SET_STRIDE * s + b, n, line, st))
    for items in taken.values():
        sets = any(s > 0 for s, *_ in items)
        for s, b, g, n, line, st in items:
            clash = [o for o in items if o[2] != g and g <= o[2] < g + n]
            if n > 1 and (clash or (sets and b + n > SET_STRIDE)):
                path, fline, _ = st.locate(line)
                hit = (f"set = {clash[0][0]}, binding = {clash[0][1]} is GL binding {clash[0][2]}, "
                       "inside it" if clash else f"it runs past set {s}'s {SET_STRIDE} GL bindings")  # fmt: skip
                raise EffectError(f"set = {s}, binding = {b}: an array of {n} takes GL bindings {g}.."
                                  f"{g + n - 1} (GL gives each element its own; Vulkan one binding "
                                  f"for all); {hit}: move one of them", path=path, line=fline)  # fmt: skip


def _domain_winding(text: str) -> str:
    """A tessellation evaluation stage's winding (cw, ccw) turned over: Vulkan's tessellation
    domain has its origin at the upper left, GL's at the lower left, so the same order of
    output vertices winds the other way in GL (what VK_KHR_maintenance2's domain origin
    setting undoes for GL's ports to Vulkan)."""

    def one(m: re.Match[str]) -> str:
        items = [i.strip() for i in m.group(1).split(",")]
        if "isolines" in items:
            return m.group(0)
        turned = ["ccw" if i == "cw" else "cw" if i == "ccw" else i for i in items]
        if "cw" not in items and "ccw" not in items:
            turned.append("cw")  # GL's default is ccw
        return f"layout({', '.join(turned)}) in;"

    return re.sub(
        r"\blayout\s*\(([^)]*\b(?:triangles|quads|isolines)\b[^)]*)\)\s*in\s*;", one, text
    )


def _flatten_sets(st: StageSource) -> str:
    """The stage's text with every layout(set = S, binding = B) written as layout(binding =
    16 S + B), line for line (checked first by _check_sets)."""

    def one(m: re.Match[str]) -> str:
        items = [i.strip() for i in m.group(1).split(",")]
        keys = {i.split("=")[0].strip(): i.split("=", 1)[1].strip() for i in items if "=" in i}
        if "set" not in keys:
            return m.group(0)
        try:
            s, b = int(keys["set"], 0), int(keys.get("binding", "0"), 0)
        except ValueError:  # in a comment (the code's own were checked)
            return m.group(0)
        rest = [i for i in items if i.split("=")[0].strip() not in ("set", "binding")]
        return f"layout({', '.join([*rest, f'binding = {SET_STRIDE * s + b}'])})"

    return _LAYOUT.sub(one, st.text)


def _cross(st: StageSource, exe: str, cross: str, tmp: Path) -> str:
    src = tmp / f"stage.{EXTENSIONS[st.stage]}"
    src.write_text(_flatten_sets(st))
    spv = tmp / f"stage.{EXTENSIONS[st.stage]}.spv"
    r = subprocess.run([exe, "-V", "--target-env", "vulkan1.0", str(src), "-o", str(spv)],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    if r.returncode != 0:
        diags = [d for d in parse(r.stdout + r.stderr, st) if d.severity == "error"]
        if not diags:
            diags = [Diagnostic("error", (r.stdout + r.stderr).strip()[-400:] or "glslang failed",
                                stage=STAGE_TITLES[st.stage])]  # fmt: skip
        path, _, _ = st.locate(1)
        n = len(diags)
        raise ShaderError(f"{path}: {n} error{'s' * (n != 1)} in the {STAGE_TITLES[st.stage]} "
                          "(glslang, compiling Vulkan GLSL)",
                          [replace(d, message=d.message.replace(" (glslang)", "")) for d in diags])  # fmt: skip
    r = subprocess.run([cross, str(spv), "--version", "450", "--no-es",
                        "--glsl-emit-push-constant-as-ubo"],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    if r.returncode != 0:
        path, line, _ = st.locate(1)
        raise EffectError(f"SPIRV-Cross could not turn the {STAGE_TITLES[st.stage]}'s SPIR-V into GL "
                          f"GLSL: {r.stderr.strip()[-300:]}", path=path, line=line)  # fmt: skip
    return r.stdout


def from_vulkan(source: EffectSource) -> EffectSource:
    """`source` with every stage compiled for Vulkan by glslang and turned back into GL GLSL
    4.50 by SPIRV-Cross (see the module's docstring for the mapping). ShaderError with the
    user's file and line for what glslang refuses; MissingDependency without the tools."""
    for st in source.stages.values():
        m = re.search(r"\bsubpassInput\w*", _code(st.text))
        if m:
            line = _code(st.text).count("\n", 0, m.start()) + 1
            path, fline, _ = st.locate(line)
            raise EffectError(f"{m.group(0)}: a subpass input reads a Vulkan render pass's "
                              "attachment; OpenGL has none (read the previous pass's output as a "
                              "sampler2D in a pipeline)", path=path, line=fline)  # fmt: skip
    _check_sets(source)
    _check_arrays(source)
    exe, cross = glslang(), spirv_cross()
    stages = {}
    with tempfile.TemporaryDirectory(prefix="glslkit-vk-") as tmp:
        for stage, st in source.stages.items():
            if stage in source.supplied:  # glslkit's own full-screen stage is GL GLSL already
                stages[stage] = st
                continue
            text = _cross(st, exe, cross, Path(tmp))
            if stage == "tess_eval":
                text = _domain_winding(text)
            origin, _, _ = st.locate(1)
            name = f"<SPIRV-Cross of {origin}>"
            lines = tuple(text.split("\n"))
            # the user's own files ride along (no line maps into them): where a message about a
            # name should point (EffectSource.first_use), and what a live view watches
            stages[stage] = StageSource(stage=stage, text=text + f"// glslkit: {stage} stage\n",
                                        files=(name, *st.files[1:]), file_lines=(lines, *st.file_lines[1:]),
                                        line_map=tuple((0, i + 1) for i in range(len(lines) + 1)),
                                        defines=st.defines)  # fmt: skip
    note = (f"{source.name}: Vulkan GLSL: each stage compiled by glslang to SPIR-V and back to GL "
            f"GLSL 4.50 by SPIRV-Cross; set S, binding B is GL binding {SET_STRIDE} S + B, push "
            "constants a uniform block of their name")  # fmt: skip
    if "compute" in stages:  # an image's rows: top first, as a Vulkan image's
        note += "; images keep Vulkan's rows (y = 0 is the top of the picture)"
    else:
        note += ("; drawn as Vulkan draws (clip-space y down, gl_FragCoord and texture (0, 0) at "
                 "the top left, depth 0..1, counter-clockwise front faces)")  # fmt: skip
    return replace(source, stages=stages, version="450 core", notes=(*source.notes, note),
                   vulkan_raster=True)  # fmt: skip
