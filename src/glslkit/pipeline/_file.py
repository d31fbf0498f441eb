"""Pipeline files: passes, their outputs and inputs, and uniforms, in TOML.

    size = [960, 540]                    # optional; --size overrides
    output = "composite.color"           # what -o writes (default: the last pass's first output)
    include_path = ["shaders"]           # where effects and #includes are also looked for
    [camera]
    orbit = [30, 20]                     # azimuth, elevation (degrees)
    frame = 2.0                          # radius to frame (default: the first mesh's)
    up = "y"                             # x, y, z, -x, -y, -z or [X, Y, Z]
    target = [0, 0, 0]                   # the point looked at (default: the mesh's centre)
    fov = 45                             # vertical field of view, degrees

    [[pass]]
    name = "gbuffer"
    effect = "gbuffer.glsl"              # relative to this file (or an include_path folder);
                                         # a list of stage files; "file.glsl#Variant" picks a section
    mesh = "teapot"                      # a built-in name or a mesh file; none: full screen
    outputs = { normal = "rgba16f", albedo = "rgba8", depth = "depth" }
    uniforms = { roughness = 0.4 }

    [[pass]]
    name = "ao"
    effect = "ssao.glsl"
    size = "half"                        # full, half, quarter, or [W, H]
    inputs = { gNormal = "gbuffer.normal", gDepth = "gbuffer.depth", noise = "noise.npy" }
    outputs = { ao = "r16f" }

A pass also takes the keys a render does, with the same meaning as the flags: `defines`,
`section` ({ TessEval = "Flat" }), `stage` ({ "a.txt" = "frag" }), `mode`, `patch_vertices`,
`instances`, `wireframe`, `cull`, `front_face` ("ccw" or "cw"), `depth_test` (true, false or
"lequal", "always" ...),
`depth_write`, `blend`, `point_size`, `patch_order`, `clear` ([R, G, B, A] or false),
`bind` ({ u_world = "model" }) and `buffers` ({ Block = "data.npy" or a byte count }).

The file is checked against this schema before any GL work: every key's type, unknown keys
(with "did you mean"), and paths, which stay inside the file's folder, its include_path
folders and the -I folders, as written and through links, as #include paths do; include_path
itself lies below the file's folder, its git work tree or the current folder (a file cannot
widen what it may read).
Every error names the file, the line and the key.
"""

from __future__ import annotations

import difflib
import math
import os
import re
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._files import read_bytes
from ..errors import InputError
from ..geometry import PATCH_ORDERS, is_builtin
from ..geometry._conventions import ROLES
from ..gpu import BLENDS, DEPTH_FUNCTIONS, GL_INT_MAX, MODES


@dataclass
class PassSpec:
    """One [[pass]] as the file gives it, checked; `line` is where it starts."""

    name: str
    effect: list[Path]
    mesh: str | None
    outputs: dict[str, str]
    inputs: dict[str, str]  # sampler -> "pass.output[@previous]", a file path or noise:WxH
    size: Any
    uniforms: dict[str, Any]
    defines: dict[str, str | None]
    clear: tuple[float, float, float, float] | None
    depth_test: bool | str
    cull: bool
    instances: int
    blend: str | None
    line: int
    sections: dict[str, str] = field(default_factory=dict)
    stages: dict[str, str] = field(default_factory=dict)
    mode: str | None = None
    patch_vertices: int | None = None
    wireframe: bool = False
    bind: dict[str, str] = field(default_factory=dict)
    buffers: dict[str, str] = field(default_factory=dict)
    depth_write: bool = True
    point_size: float | None = None
    patch_order: str | None = None
    front_face: str = "ccw"
    optional_inputs: bool = False  # inputs the pass's effect does not sample are skipped
    sampling: dict[str, tuple[str | None, str | None, bool]] = field(default_factory=dict)
    # sampler -> (filter, wrap, flip a file's rows: Shadertoy's vflip false)
    require_samplers: bool = False  # an active sampler with no input is an error (glslViewer)
    origin: tuple[tuple[int, str], ...] = ()  # a generated effect file's parts: (first line,
    # what to call them), so its errors name the user's file and line (a Shadertoy export)


@dataclass
class PipelineSpec:
    """A pipeline file read and checked; `uniforms` apply to every pass that declares them."""

    path: Path
    size: tuple[int, int] | None
    output: str | None
    camera: dict[str, Any]
    passes: list[PassSpec] = field(default_factory=list)
    uniforms: dict[str, Any] = field(default_factory=dict)
    include_path: list[Path] = field(default_factory=list)

    def files(self) -> list[str]:
        """The pipeline file and every file its passes read (effects, input images, buffers),
        as given: what no output of a command that runs it may be."""
        out = [str(self.path)]
        for p in self.passes:
            out += [str(f) for f in p.effect]
            out += [r for r in p.inputs.values() if Path(r).is_file()]
            out += [b for b in p.buffers.values() if not b.isdigit()]
        return out


class _Lines:
    """Where each [[pass]], [table] and key is in the file (tomllib keeps no positions)."""

    def __init__(self, text: str):
        self.lines = re.split(r"\r\n|\r|\n", text)
        self.passes = [
            i + 1 for i, ln in enumerate(self.lines) if re.match(r"\s*\[\[\s*pass\s*\]\]", ln)
        ]

    def key(self, key: str, index: int | None = None, table: str | None = None,
            inside: str | None = None) -> int | None:  # fmt: skip
        """The line of `key` in pass `index` (None: the top level) or in its [table], and
        within its `inside` table (uniforms = { key = ... }) when given; None if not found at
        the top level, the pass's first line in a pass."""
        start = self.passes[index] if index is not None and index < len(self.passes) else 1
        end = (
            self.passes[index + 1]
            if index is not None and index + 1 < len(self.passes)
            else len(self.lines) + 1
        )
        if index is None and self.passes:
            end = self.passes[0]
        if table is not None:
            head = re.compile(rf"^\s*\[\s*{re.escape(table)}\s*\]")
            found = next((n for n in range(start, end) if head.match(self.lines[n - 1])), None)
            if found is not None:
                start = found
        if inside is not None:
            sub = re.compile(
                rf"^\s*{re.escape(inside)}\s*=|^\s*\[\s*(pass\s*\.\s*)?{re.escape(inside)}\s*\]"
            )
            start = next((n for n in range(start, end) if sub.search(self.lines[n - 1])), start)
        pattern = re.compile(rf"^\s*{re.escape(key)}\s*=|[{{,]\s*{re.escape(key)}\s*=")
        for n in range(start, end):
            if pattern.search(self.lines[n - 1]):
                return n
        return start if index is not None else None


class _Bad(Exception):
    """A value of the wrong shape: the message says what the key takes."""


# -- value checks: each returns the value as glslkit uses it, or raises _Bad -------------------
def _str(v: Any) -> str:
    if not isinstance(v, str) or not v.strip():
        raise _Bad("a string")
    return v


def _bool(v: Any) -> bool:
    if not isinstance(v, bool):
        raise _Bad("true or false (without quotes)")
    return v


def _whole(least: int) -> Callable[[Any], int]:
    def check(v: Any) -> int:
        if isinstance(v, bool) or not isinstance(v, int) or not least <= v <= GL_INT_MAX:
            raise _Bad(f"a whole number from {least} to {GL_INT_MAX} (GL's counts are 32-bit)")
        return v

    return check


def _number(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise _Bad("a finite number")
    return float(v)


def _numbers(n: int | tuple[int, ...]) -> Callable[[Any], list[float]]:
    counts = (n,) if isinstance(n, int) else n

    def check(v: Any) -> list[float]:
        what = f"a list of {' or '.join(map(str, counts))} numbers"
        if not isinstance(v, list) or len(v) not in counts:
            raise _Bad(what)
        try:
            return [_number(x) for x in v]
        except _Bad:
            raise _Bad(what) from None

    return check


def _table(value: Callable[[Any], Any]) -> Callable[[Any], dict[str, Any]]:
    def check(v: Any) -> dict[str, Any]:
        if not isinstance(v, dict):
            raise _Bad("a table, e.g. { name = ... }")
        return {str(k): value(x) for k, x in v.items()}

    return check


def _strings(v: Any) -> list[str]:
    if not isinstance(v, list) or not all(isinstance(x, str) and x.strip() for x in v):
        raise _Bad('a list of strings, e.g. ["shaders"]')
    return list(v)


def _uniform_value(v: Any) -> Any:
    """A number, a bool, or a (nested) list of them: what --set takes."""
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, int | float):
        if not math.isfinite(v):
            raise _Bad("a finite number")
        return v
    if isinstance(v, list) and v:
        return [_uniform_value(x) for x in v]
    raise _Bad("a number, true/false, or a list of numbers")


def _define(v: Any) -> str | None:
    if v is True:
        return None
    if isinstance(v, str | int | float) and not isinstance(v, bool):
        text = str(v)
        if "\n" in text:
            raise _Bad("a macro value on one line")
        return text
    raise _Bad('a value ("16", 16) or true for a bare #define')


def _wxh(v: Any) -> tuple[int, int] | None:
    """[W, H] or "WxH" with whole numbers >= 1; None for anything else."""
    if isinstance(v, str) and (m := re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", v)):
        v = [int(m.group(1)), int(m.group(2))]
    if (
        isinstance(v, list)
        and len(v) == 2
        and all(isinstance(x, int) and not isinstance(x, bool) and x >= 1 for x in v)
    ):
        return (v[0], v[1])
    return None


def _size(v: Any) -> Any:
    """A pass's size: full, half, quarter (of the pipeline's), [W, H] or "WxH"."""
    if v in ("full", "half", "quarter"):
        return v
    if (wh := _wxh(v)) is not None:
        return wh
    raise _Bad('"full", "half", "quarter", [WIDTH, HEIGHT] or "WxH", with whole numbers >= 1')


def _pipeline_size(v: Any) -> tuple[int, int]:
    """The pipeline's own size: [W, H] or "WxH" (full, half and quarter are a pass's)."""
    if (wh := _wxh(v)) is not None:
        return wh
    hint = " (full, half and quarter are sizes of a pass, relative to this one)" if v in (
        "full", "half", "quarter") else ""  # fmt: skip
    raise _Bad(f'[WIDTH, HEIGHT] or "WxH", with whole numbers >= 1{hint}')


def _clear(v: Any) -> tuple[float, float, float, float] | None:
    if v is False:
        return None
    try:
        rgba = _numbers((3, 4))(v)
    except _Bad:
        raise _Bad("[R, G, B] or [R, G, B, A] numbers, or false to keep the last frame") from None
    return tuple((rgba + [1.0])[:4])  # type: ignore[return-value]


def _up(v: Any) -> Any:
    axes = ("x", "y", "z", "-x", "-y", "-z")
    if isinstance(v, str) and v.strip().lower() in axes:
        return v.strip().lower()
    vec = _numbers(3)(v) if isinstance(v, list) else None
    if vec is None or not any(vec):
        raise _Bad(f"one of {', '.join(axes)}, or [X, Y, Z] (not all zero)")
    return vec


def _choice(options: tuple[str, ...]) -> Callable[[Any], str]:
    def check(v: Any) -> str:
        if v not in options:
            close = difflib.get_close_matches(str(v), options, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise _Bad(f"one of {', '.join(options)}{hint}")
        return str(v)

    return check


def _modes() -> tuple[str, ...]:

    return tuple(MODES)


def _mode(v: Any) -> str:
    return _choice(_modes())(v)


def _blend(v: Any) -> str:
    return _choice(tuple(str(b) for b in BLENDS if b))(v)


def _depth_test(v: Any) -> bool | str:
    if isinstance(v, bool):
        return v
    return _choice(("off", *DEPTH_FUNCTIONS))(v)


def _point_size(v: Any) -> float:
    size = _number(v)
    if not 0 < size <= 1024:
        raise _Bad("a point size in pixels, more than 0 and at most 1024")
    return size


def _patch_order(v: Any) -> str:
    if isinstance(v, list) and all(isinstance(i, int) and not isinstance(i, bool) for i in v):
        return ",".join(map(str, v))
    if isinstance(v, str) and (
        v in PATCH_ORDERS or re.fullmatch(r"\d+(,\d+)*", v.replace(" ", ""))
    ):
        return v.replace(" ", "")
    raise _Bad(f"{' or '.join(map(repr, PATCH_ORDERS))}, or a permutation: [0, 1, 3, 2]")


def _role(v: Any) -> str:

    return _choice(tuple(ROLES))(v)


def _buffer(v: Any) -> str:
    if isinstance(v, int) and not isinstance(v, bool) and v >= 0:
        return str(v)
    if isinstance(v, str) and v.strip():
        return v
    raise _Bad("a .npy file or a size in bytes")


def _effect(v: Any) -> list[str]:
    files = v if isinstance(v, list) else [v]
    if not files or not all(isinstance(f, str) and f.strip() for f in files):
        raise _Bad('the effect file, or a list of stage files: effect = ["a.vert", "a.frag"]')
    return files


def _between(low: float, high: float, what: str) -> Callable[[Any], float]:
    """A finite number with low < v < high (open at both ends)."""

    def check(v: Any) -> float:
        x = _number(v)
        if not low < x < high:
            raise _Bad(what)
        return x

    return check


def _target(v: Any) -> list[float]:
    xyz = _numbers(3)(v)
    if any(abs(c) > 1e30 for c in xyz):
        raise _Bad("[X, Y, Z] within +-1e30 (further out the matrices leave float32)")
    return xyz


CAMERA: dict[str, Callable[[Any], Any]] = {
    "orbit": _numbers(2), "frame": _between(0, 1e30, "the radius to frame, more than 0 and at most 1e30"),
    "up": _up, "target": _target,
    "fov": _between(0, 180, "a vertical field of view in degrees, more than 0 and less than 180"),
}  # fmt: skip
TOP: dict[str, Callable[[Any], Any]] = {
    "size": _pipeline_size, "output": _str, "camera": _table(lambda v: v), "pass": lambda v: v,
    "uniforms": _table(_uniform_value), "include_path": _strings,
}  # fmt: skip
PASS: dict[str, Callable[[Any], Any]] = {
    "name": _str, "effect": _effect, "mesh": _str, "outputs": _table(_str), "inputs": _table(_str),
    "size": _size, "uniforms": _table(_uniform_value), "defines": _table(_define), "clear": _clear,
    "depth_test": _depth_test, "depth_write": _bool, "point_size": _point_size,
    "patch_order": _patch_order, "cull": _bool, "front_face": _choice(("ccw", "cw")),
    "instances": _whole(1), "blend": _blend,
    "section": _table(_str), "stage": _table(_str), "mode": _mode, "patch_vertices": _whole(1),
    "wireframe": _bool, "bind": _table(_role), "buffers": _table(_buffer),
}  # fmt: skip
HELP = {
    "size": "size = [WIDTH, HEIGHT]", "output": 'output = "pass.output"',
    "include_path": 'include_path = ["folder"]', "uniforms": "uniforms = { name = 1.0 }",
    "camera": "[camera] with orbit, frame, up, target, fov",
}  # fmt: skip


class _Reader:
    """Checks a parsed file key by key; every error with the file, the line and the key."""

    def __init__(self, path: Path, text: str, extra: list[Path]):
        self.path = path
        self.where = _Lines(text)
        self.extra = extra  # folders given on the command line (-I): the user's own
        self.trusted: list[Path] = []  # where a link may lead: the file's folder and repository, -I

    def fail(self, message: str, key: str | None = None, index: int | None = None,
             table: str | None = None) -> InputError:  # fmt: skip
        if key:
            line = self.where.key(key, index, table)
        else:
            line = (
                self.where.passes[index]
                if index is not None and index < len(self.where.passes)
                else None
            )
        return InputError(message, path=str(self.path), line=line)

    def keys(self, data: dict[str, Any], schema: dict[str, Any], what: str,
             index: int | None = None, table: str | None = None) -> None:  # fmt: skip
        for key in data:
            if key not in schema:
                close = difflib.get_close_matches(key, list(schema), n=1)
                hint = f"did you mean {close[0]!r}? " if close else ""
                raise self.fail(f"{what}: unknown key {key!r}; {hint}(keys: {', '.join(sorted(schema))})",
                                key, index, table)  # fmt: skip

    def value(self, data: dict[str, Any], key: str, schema: dict[str, Any], what: str,
              index: int | None = None, table: str | None = None) -> Any:  # fmt: skip
        try:
            return schema[key](data[key])
        except _Bad as exc:
            raise self.fail(
                f"{what}: {key} = {_show(data[key])}: write {exc}", key, index, table
            ) from None

    def inside(self, relative: str, roots: list[Path], key: str, index: int, what: str) -> Path:
        """`relative` found next to the file, in an include_path folder or a -I folder, and
        inside one of them as written and through links (as #include paths are): the first
        that exists, else the path next to the file."""
        base = (
            relative.split("#", 1)[0]
            if "#" in relative and not (self.path.parent / relative).exists()
            else relative
        )
        if os.path.isabs(base):
            raise self.fail(f"{what}: {base!r} is an absolute path; paths in a pipeline file are relative "
                            "to its folder (or an include_path folder)", key, index)  # fmt: skip
        candidates = [self.path.parent, *roots, *self.extra]
        allowed = []
        for root in candidates:
            p = Path(os.path.normpath(root / base))
            if any(_within(p, r) for r in candidates):
                allowed.append(p)
                if p.exists():
                    real = os.path.realpath(p)
                    roots_real = [Path(os.path.realpath(r)) for r in candidates] + self.trusted
                    if not any(_within(Path(real), r) for r in roots_real):
                        raise self.fail(f"{what}: {relative!r} resolves to {real}, outside the pipeline's "
                                        "folder and its include_path folders (add its folder with -I "
                                        "if it is meant to be read)", key, index)  # fmt: skip
                    return Path(str(p) + relative[len(base) :])
        if not allowed:
            raise self.fail(f"{what}: {relative!r} leaves the pipeline's folder and its include_path "
                            "folders (give its folder on the command line, -I DIR, to allow it)", key, index)  # fmt: skip
        return Path(str(allowed[0]) + relative[len(base) :])


def _repository(folder: Path) -> list[Path]:
    """The git work tree `folder` lies in (the nearest folder above with a .git), if any: a
    project's pipelines may name its shaders folder beside theirs ("../shaders")."""
    home = Path(os.path.realpath(Path.home()))
    for up in (folder, *folder.parents):
        if (up / ".git").exists():  # a dotfiles repository at ~ (or /) would trust it all
            return [up] if up != up.parent and up != home else []
    return []


def _within(p: Path, root: Path) -> bool:
    """Whether `p` lies in `root`, compared as written (normalised, not through links)."""
    a, b = os.path.normpath(os.path.abspath(p)), os.path.normpath(os.path.abspath(root))
    return a == b or a.startswith(b.rstrip(os.sep) + os.sep)


def _show(v: Any) -> str:
    text = repr(v)
    return text if len(text) < 60 else text[:57] + "..."


def load_toml(path: str | Path, include_path: Sequence[str | Path] = ()) -> PipelineSpec:
    """A pipeline file read and checked against the schema (types, unknown keys, names, that
    files exist and stay inside the allowed folders: the file's own, its include_path folders,
    which lie inside it, its git work tree or the current folder, and `include_path`, the -I
    folders the user gave; through links too). InputError with file:line: key."""
    path = Path(path)
    text = read_bytes(path, "pipeline").decode("utf-8", errors="replace")
    extra = [Path(os.path.normpath(os.path.abspath(p))) for p in include_path]
    r = _Reader(path, text, extra)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise InputError(
            f"not valid TOML: {exc}", path=str(path), line=int(m.group(1)) if m else None
        ) from None
    r.keys(data, TOP, "a pipeline file")
    top = {k: r.value(data, k, TOP, "pipeline") for k in data}
    camera = top.get("camera", {})
    r.keys(camera, CAMERA, "[camera]", table="camera")
    camera = {k: r.value(camera, k, CAMERA, "[camera]", table="camera") for k in camera}
    roots = [Path(os.path.normpath(path.parent / p)) for p in top.get("include_path", [])]
    folder = Path(os.path.realpath(path.parent))
    r.trusted = [folder, *(Path(os.path.realpath(p)) for p in extra), *_repository(folder)]
    trusted = [*r.trusted, Path(os.path.realpath(Path.cwd()))]  # include_path may be in the cwd;
    # a link may not lead there
    for root, given in zip(roots, top.get("include_path", []), strict=True):
        if not root.is_dir():
            raise r.fail(f"include_path {given!r}: no such folder (paths are relative to the pipeline file)",
                         "include_path")  # fmt: skip
        if not any(_within(Path(os.path.realpath(root)), t) for t in trusted):
            raise r.fail(f"include_path {given!r}: outside the pipeline's folder, its repository "
                         "and the current folder; a pipeline file reads only below those, so name a "
                         f"folder elsewhere on the command line instead (-I {os.path.relpath(root)})",
                         "include_path")  # fmt: skip
    passes = data.get("pass")
    if not isinstance(passes, list) or not passes or not all(isinstance(p, dict) for p in passes):
        if isinstance(passes, dict):  # [pass]: one table, where the format has an array of them
            line = next((i for i, ln in enumerate(r.where.lines, 1)
                         if re.match(r"\s*\[\s*pass\s*\]", ln)), None)  # fmt: skip
            raise InputError("[pass] is one table; a pass is written [[pass]] (double brackets: "
                             "each one adds a pass)", path=str(path), line=line)  # fmt: skip
        raise r.fail("no passes: add at least one [[pass]] with name and effect")
    output = top.get("output")
    spec = PipelineSpec(path, top.get("size"), output, camera, uniforms=top.get("uniforms", {}),
                        include_path=roots)  # fmt: skip
    names: set[str] = set()
    for i, raw in enumerate(passes):
        spec.passes.append(_pass(r, raw, i, roots, names))
    if output is not None:
        src = output.split(".", 1)[0]
        if src not in names:
            raise r.fail(
                f"output = {output!r}: no pass {src!r} (passes: {', '.join(sorted(names))})",
                "output",
            )
    return spec


def _pass(r: _Reader, raw: dict[str, Any], i: int, roots: list[Path], names: set[str]) -> PassSpec:
    label = (
        f"pass {raw.get('name', i + 1)!r}" if isinstance(raw.get("name"), str) else f"pass {i + 1}"
    )
    r.keys(raw, PASS, label, i)
    if "name" not in raw or "effect" not in raw:
        missing = "name" if "name" not in raw else "effect"
        raise r.fail(f"{label}: no {missing}; every [[pass]] has name = \"...\" and effect = \"file.glsl\"",
                     None, i)  # fmt: skip
    v = {k: r.value(raw, k, PASS, label, i) for k in raw}
    name = v["name"]
    if not re.fullmatch(r"[A-Za-z_][\w-]*", name):
        raise r.fail(
            f"pass {i + 1}: name = {name!r}: letters, digits, _ and - (a letter first)", "name", i
        )
    if name in names:
        raise r.fail(f"a second pass named {name!r}", "name", i)
    names.add(name)
    label = f"pass {name!r}"
    effect = [r.inside(f, roots, "effect", i, label) for f in v["effect"]]
    for f in effect:
        on_disk = Path(str(f).split("#", 1)[0]) if "#" in str(f) and not f.exists() else f
        if not on_disk.exists():
            raise r.fail(f"{label}: effect {on_disk.name!r} does not exist (paths are relative to the pipeline "
                         "file, then its include_path folders)", "effect", i)  # fmt: skip
    inputs = {}
    for sampler, ref in v.get("inputs", {}).items():
        if not ref.startswith("noise:"):
            found = r.inside(ref, roots, "inputs", i, f"{label}: input {sampler}")
            if found.is_file():
                ref = str(found)  # a file; otherwise a pass output (checked later)
        inputs[sampler] = ref
    buffers = {}
    for block, spec in v.get("buffers", {}).items():
        buffers[block] = (
            spec
            if spec.isdigit()
            else str(r.inside(spec, roots, "buffers", i, f"{label}: buffer {block}"))
        )
    mesh = v.get("mesh")
    if mesh is not None and not is_builtin(mesh) and mesh != "ssao-scene":
        mesh = str(r.inside(mesh, roots, "mesh", i, f"{label}: mesh"))
    stages = {}
    for f, word in v.get("stage", {}).items():
        stages[str(r.inside(f, roots, "stage", i, label))] = word
    return PassSpec(
        name, effect, mesh, dict(v.get("outputs", {})), inputs, v.get("size", "full"),
        dict(v.get("uniforms", {})), dict(v.get("defines", {})), v.get("clear", (0.0, 0.0, 0.0, 0.0)),
        v.get("depth_test", True), v.get("cull", False), v.get("instances", 1), v.get("blend"),
        r.where.passes[i] if i < len(r.where.passes) else 0, sections=dict(v.get("section", {})),
        stages=stages, mode=v.get("mode"), patch_vertices=v.get("patch_vertices"),
        wireframe=v.get("wireframe", False), bind=dict(v.get("bind", {})), buffers=buffers,
        depth_write=v.get("depth_write", True), point_size=v.get("point_size"),
        patch_order=v.get("patch_order"), front_face=v.get("front_face", "ccw"),
    )  # fmt: skip


def line_of(spec: PipelineSpec, pass_name: str | None, key: str, table: str | None = None,
            inside: str | None = None) -> int | None:  # fmt: skip
    """The line of `key` in pass `pass_name` (None: the top level), for errors found later;
    None for a pipeline that is not a TOML file (a Shadertoy export)."""
    if spec.path.suffix.lower() != ".toml":
        return None
    text = spec.path.read_text(errors="replace")
    where = _Lines(text)
    if pass_name is None:
        return where.key(key, None, table, inside)
    index = next((i for i, p in enumerate(spec.passes) if p.name == pass_name), None)
    return where.key(key, index, None, inside) if index is not None else None
