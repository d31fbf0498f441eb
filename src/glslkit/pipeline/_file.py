"""Pipeline files: passes, their outputs and inputs, and uniforms, in TOML.

    size = [960, 540]                    # optional; --size overrides
    output = "composite.color"           # what -o writes (default: the last pass's first output)
    [camera]
    orbit = [30, 20]                     # azimuth, elevation (degrees)
    frame = 2.0                          # radius to frame (default: the first mesh's)
    up = "y"

    [[pass]]
    name = "gbuffer"
    effect = "gbuffer.glsl"              # relative to this file
    mesh = "teapot"                      # a built-in name or a mesh file; none: full screen
    outputs = { normal = "rgba16f", albedo = "rgba8", depth = "depth" }
    uniforms = { roughness = 0.4 }

    [[pass]]
    name = "ao"
    effect = "ssao.glsl"
    size = "half"                        # full, half, quarter, or [W, H]
    inputs = { gNormal = "gbuffer.normal", gDepth = "gbuffer.depth", noise = "noise.npy" }
    outputs = { ao = "r16f" }

Errors name the file, the line and the key; everything is checked before any GL work.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._files import read_bytes
from ..errors import InputError

PASS_KEYS = {"name", "effect", "mesh", "outputs", "inputs", "size", "uniforms", "defines", "clear",
             "depth_test", "cull", "instances", "blend", "stage", "section"}  # fmt: skip
TOP_KEYS = {"size", "output", "camera", "pass", "uniforms", "include_path"}


@dataclass
class PassSpec:
    name: str
    effect: list[Path]
    mesh: str | None
    outputs: dict[str, str]
    inputs: dict[str, str]  # sampler -> "pass.output[@previous]" or a file path
    size: Any
    uniforms: dict[str, Any]
    defines: dict[str, str | None]
    clear: tuple[float, float, float, float] | None
    depth_test: bool
    cull: bool
    instances: int
    blend: str | None
    line: int


@dataclass
class PipelineSpec:
    path: Path
    size: tuple[int, int] | None
    output: str | None
    camera: dict[str, Any]
    passes: list[PassSpec] = field(default_factory=list)
    uniforms: dict[str, Any] = field(default_factory=dict)
    include_path: list[Path] = field(default_factory=list)


class _Lines:
    """Where each [[pass]] and key is in the file, for messages (tomllib keeps no positions)."""

    def __init__(self, text: str):
        self.lines = re.split(r"\r\n|\r|\n", text)
        self.passes = [
            i + 1 for i, ln in enumerate(self.lines) if re.match(r"\s*\[\[\s*pass\s*\]\]", ln)
        ]

    def key(self, key: str, index: int | None = None) -> int | None:
        start = self.passes[index] if index is not None and index < len(self.passes) else 1
        end = (
            self.passes[index + 1]
            if index is not None and index + 1 < len(self.passes)
            else len(self.lines) + 1
        )
        if index is None and self.passes:
            end = self.passes[0]
        pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
        for n in range(start, end):
            if pattern.match(self.lines[n - 1]):
                return n
        return start if index is not None else None


def load_pipeline(path: str | Path) -> PipelineSpec:
    """A pipeline file read and checked (names, keys, types, that files exist)."""
    path = Path(path)
    text = read_bytes(path, "pipeline").decode("utf-8", errors="replace")
    where = _Lines(text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise InputError(
            f"not valid TOML: {exc}", path=str(path), line=int(m.group(1)) if m else None
        ) from None

    def fail(message: str, key: str | None = None, index: int | None = None) -> InputError:
        line = (
            where.key(key, index)
            if key
            else (where.passes[index] if index is not None and index < len(where.passes) else None)
        )
        return InputError(message, path=str(path), line=line)

    for key in data:
        if key not in TOP_KEYS:
            raise fail(
                f"unknown key {key!r}; a pipeline file has {', '.join(sorted(TOP_KEYS))}", key
            )
    size = data.get("size")
    if size is not None:
        if not (
            isinstance(size, list)
            and len(size) == 2
            and all(isinstance(v, int) and v >= 1 for v in size)
        ):
            raise fail(
                f"size = {size!r}: write size = [WIDTH, HEIGHT] with whole numbers >= 1", "size"
            )
        size = (size[0], size[1])
    passes = data.get("pass")
    if not isinstance(passes, list) or not passes:
        raise fail("no passes: add at least one [[pass]] with name and effect")
    spec = PipelineSpec(path, size, data.get("output"), dict(data.get("camera", {})),
                        uniforms=dict(data.get("uniforms", {})),
                        include_path=[path.parent / p for p in data.get("include_path", [])])  # fmt: skip
    names: set[str] = set()
    for i, raw in enumerate(passes):
        if not isinstance(raw, dict):
            raise fail("each [[pass]] is a table", None, i)
        for key in raw:
            if key not in PASS_KEYS:
                raise fail(
                    f"pass {raw.get('name', i + 1)!r}: unknown key {key!r} (keys: {', '.join(sorted(PASS_KEYS))})",
                    key,
                    i,
                )
        name = raw.get("name")
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_][\w-]*", name):
            raise fail(
                f"pass {i + 1}: name = {name!r}: give each pass a name (letters, digits, _ and -)",
                "name",
                i,
            )
        if name in names:
            raise fail(f"a second pass named {name!r}", "name", i)
        names.add(name)
        effect = raw.get("effect")
        files = effect if isinstance(effect, list) else [effect]
        if not files or not all(isinstance(f, str) for f in files):
            raise fail(
                f"pass {name!r}: effect = {effect!r}: the effect file (or a list of stage files)",
                "effect",
                i,
            )
        effect_paths = [path.parent / str(f) for f in files]
        for f in effect_paths:
            if not f.exists():
                raise fail(
                    f"pass {name!r}: effect {f.name!r} does not exist (paths are relative to the pipeline file)",
                    "effect",
                    i,
                )
        for key in ("outputs", "inputs", "uniforms", "defines"):
            if key in raw and not isinstance(raw[key], dict):
                raise fail(
                    f"pass {name!r}: {key} is a table, e.g. {key} = {{ name = ... }}", key, i
                )
        outputs = {str(k): str(v) for k, v in raw.get("outputs", {}).items()}
        inputs = {}
        for sampler, ref in raw.get("inputs", {}).items():
            if not isinstance(ref, str):
                raise fail(
                    f"pass {name!r}: input {sampler} = {ref!r}: a pass output or a file",
                    "inputs",
                    i,
                )
            if not ref.startswith("noise:") and (path.parent / ref).is_file():
                ref = str(path.parent / ref)  # a file next to the pipeline
            inputs[str(sampler)] = ref
        clear = raw.get("clear", [0, 0, 0, 0])
        if clear is not False and not (isinstance(clear, list) and len(clear) in (3, 4)):
            raise fail(
                f"pass {name!r}: clear = {clear!r}: [R, G, B, A], or false to keep the last frame",
                "clear",
                i,
            )
        instances = raw.get("instances", 1)
        if not isinstance(instances, int) or instances < 1:
            raise fail(
                f"pass {name!r}: instances = {instances!r}: a whole number >= 1", "instances", i
            )
        spec.passes.append(PassSpec(
            name, effect_paths, raw.get("mesh"), outputs, inputs, raw.get("size", "full"),
            dict(raw.get("uniforms", {})), {str(k): (None if v is True else str(v)) for k, v in raw.get("defines", {}).items()},
            None if clear is False else tuple((list(clear) + [1.0])[:4]), bool(raw.get("depth_test", True)),
            bool(raw.get("cull", False)), instances, raw.get("blend"), where.passes[i] if i < len(where.passes) else 0,
        ))  # fmt: skip
    return spec


def line_of(spec: PipelineSpec, pass_name: str, key: str) -> int | None:
    """The line of `key` in pass `pass_name`, for errors found later."""
    text = spec.path.read_text(errors="replace")
    where = _Lines(text)
    index = next((i for i, p in enumerate(spec.passes) if p.name == pass_name), None)
    return where.key(key, index) if index is not None else None
