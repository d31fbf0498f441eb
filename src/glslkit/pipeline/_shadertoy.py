"""A Shadertoy export (the site's JSON: a `renderpass` list) as a pipeline.

Each pass's code (Common prepended) is written to a file of its own in a cache folder and
compiled with glslkit's Shadertoy wrapper; `inputs` become pass inputs with Shadertoy's
order: the passes run Buffer A, B, C, D, then Image, and a pass reading itself or a buffer
that runs after it reads that buffer's previous frame. Texture inputs are read from a file
of the same name beside the JSON; the keyboard is a texture of no key pressed. Sound, music,
video, webcam, microphone and cube-map buffer inputs (and sound and cube-map passes) are
refused by name.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .._files import read_bytes
from ..errors import InputError
from ._file import PassSpec, PipelineSpec, load_toml
from ._glslviewer import is_glslviewer, load_glslviewer

__all__ = ["load_pipeline", "load_shadertoy"]

# the site's ids of Buffer A..D: numbers in the API, short hashes in exports
_BUFFER_IDS = {"257": "A", "258": "B", "259": "C", "260": "D", "4dXGR8": "A", "XsXGR8": "B",
               "4sXGR8": "C", "XdfGR8": "D"}  # fmt: skip
OUT = "glslkit_FragColor"  # the output glslkit's Shadertoy main() writes
_REFUSED = {"music": "a music track", "musicstream": "a SoundCloud stream", "mic": "the microphone",
            "video": "a video", "webcam": "the webcam", "volume": "a 3D volume texture",
            "cubemap": "a cube map"}  # fmt: skip


def _passes(data: Any, path: Path) -> list[Any]:
    """The shader's renderpass list from any of the export shapes: {"Shader": {...}}, a list
    of shaders (the first), or the shader object itself."""
    if isinstance(data, list) and data:
        data = data[0]
    if isinstance(data, dict) and isinstance(data.get("Shader"), dict):
        data = data["Shader"]
    if not isinstance(data, dict) or not isinstance(data.get("renderpass"), list):
        raise InputError("not a Shadertoy export: no 'renderpass' list (export the shader as "
                         "JSON from the site or its API)", path=str(path))  # fmt: skip
    return list(data["renderpass"])


def _kind(rp: dict[str, Any]) -> str:
    kind = str(rp.get("type", "")).lower()
    if not kind:
        name = str(rp.get("name", "")).lower()
        kind = "image" if name == "image" else "common" if name == "common" else "buffer"
    return kind


def _buffer_letter(rp: dict[str, Any]) -> str | None:
    for out in rp.get("outputs") or []:
        letter = _BUFFER_IDS.get(str(out.get("id")))
        if letter:
            return letter
    m = re.fullmatch(r"buf(?:fer)?\s*([a-d])", str(rp.get("name", "")).strip().lower())
    return m.group(1).upper() if m else None


def _sampling(inp: dict[str, Any], kind: str) -> tuple[str | None, str | None, bool]:
    """(filter, wrap, flip the file's rows) from an input's `sampler`: Shadertoy's 'mipmap'
    and 'linear' filter linearly, 'nearest' does not; wrap 'repeat' or 'clamp'; vflip false
    keeps a picture's top row at y = 0 (glslkit's files, as vflip true, put it at the top)."""
    given = inp.get("sampler")
    s: dict[str, Any] = given if isinstance(given, dict) else {}
    f = str(s.get("filter", "")).lower()
    filt = "nearest" if f == "nearest" else "linear" if f in ("linear", "mipmap") else None
    if filt is None:
        filt = "linear"  # the site's default: mipmap for textures, linear for buffers
    w = str(s.get("wrap", "")).lower()
    wrap = w if w in ("repeat", "clamp") else ("repeat" if kind == "texture" else "clamp")
    flip = str(s.get("vflip", "true")).lower() == "false" and kind == "texture"
    return filt, wrap, flip


def _input_kind(inp: dict[str, Any]) -> str:
    return str(inp.get("ctype") or inp.get("type") or "").lower()


def load_pipeline(path: str | Path, textures: Sequence[tuple[str, str]] = (),
                  include_path: Sequence[str | Path] = ()) -> PipelineSpec:  # fmt: skip
    """A pipeline: a TOML pipeline file checked against its schema (InputError with file:line:
    key; its paths stay inside its folder, its include_path and `include_path`, the user's -I
    folders), a Shadertoy JSON export (a .json file; see load_shadertoy), or a glslViewer
    fragment file with BUFFER_N passes (see load_glslviewer; `textures`: --texture's NAME=FILE
    pairs)."""
    if Path(path).suffix.lower() == ".json":
        return load_shadertoy(path)
    if is_glslviewer(path):
        return load_glslviewer(path, textures)
    return load_toml(path, include_path)


STALE_S = 7 * 24 * 3600  # a pass-code folder unused this long is removed


def _prune(root: Path, keep: Path) -> None:
    """Remove the pass-code folders of exports not loaded for a week (each load touches its
    own), so /tmp does not fill with them; errors (another user's, one in use) are ignored."""
    now = time.time()
    with contextlib.suppress(OSError):
        for d in root.iterdir():
            with contextlib.suppress(OSError):
                if d != keep and d.is_dir() and now - d.stat().st_mtime > STALE_S:
                    shutil.rmtree(d, ignore_errors=True)


def load_shadertoy(path: str | Path) -> PipelineSpec:
    """The pipeline a Shadertoy JSON export describes (see the module's docstring). InputError
    naming the pass and channel for what glslkit cannot run."""
    path = Path(path)
    raw = read_bytes(path, "pipeline")
    try:
        data = json.loads(raw.decode("utf-8", errors="replace"))
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc}", path=str(path), line=exc.lineno) from None
    renderpass = _passes(data, path)
    for i, rp in enumerate(renderpass):
        if not isinstance(rp, dict):
            raise InputError(f"renderpass[{i}] is {type(rp).__name__}, not an object with name, "
                             "type, code, inputs and outputs", path=str(path))  # fmt: skip
        if not isinstance(rp.get("code", ""), str):
            raise InputError(f"renderpass[{i}] ({rp.get('name', '?')}): 'code' is not text",
                             path=str(path))  # fmt: skip
        for inp in rp.get("inputs") or []:
            ch = inp.get("channel", 0) if isinstance(inp, dict) else None
            if not isinstance(ch, int) or isinstance(ch, bool) or not 0 <= ch <= 3:
                raise InputError(f"renderpass[{i}] ({rp.get('name', '?')}): an input's channel is "
                                 f"{ch!r}; Shadertoy's channels are 0..3", path=str(path))  # fmt: skip
    common = "\n".join(str(rp.get("code", "")) for rp in renderpass if _kind(rp) == "common")
    buffers: dict[str, dict[str, Any]] = {}
    image = None
    for rp in renderpass:
        kind = _kind(rp)
        label = rp.get("name") or kind
        if kind == "common":
            continue
        if kind in ("sound", "cubemap"):
            raise InputError(f"pass {label!r} is a {kind} pass: glslkit renders image and buffer "
                             "passes only", path=str(path))  # fmt: skip
        if kind == "image":
            image = rp
        elif kind == "buffer":
            letter = _buffer_letter(rp)
            if letter is None:
                raise InputError(f"pass {label!r}: a buffer with no Buffer A..D output id",
                                 path=str(path))  # fmt: skip
            buffers[letter] = rp
        else:
            raise InputError(f"pass {label!r}: unknown pass type {kind!r}", path=str(path))
    if image is None:
        raise InputError("no Image pass in the export", path=str(path))
    order = [f"Buffer{k}" for k in sorted(buffers)] + ["Image"]
    root = Path(tempfile.gettempdir()) / "glslkit-shadertoy"
    cache = root / hashlib.sha1(raw).hexdigest()[:16]
    cache.mkdir(parents=True, exist_ok=True)
    os.utime(cache)  # in use: the pruning below keeps it
    _prune(root, keep=cache)
    spec = PipelineSpec(path, None, f"Image.{OUT}", {})
    for pass_name in order:
        rp = image if pass_name == "Image" else buffers[pass_name[-1]]
        code = (common + "\n" if common else "") + str(rp.get("code", ""))
        label = f"{path.name} [{rp.get('name') or pass_name}]"
        origin = ((1, f"{path.name} [Common]"), (common.count("\n") + 2, label)) if common else (
            (1, label),)  # fmt: skip
        effect = cache / f"{path.stem}.{pass_name}.glsl"
        if not effect.exists() or effect.read_text() != code:
            effect.write_text(code)
        inputs: dict[str, str] = {}
        sampling: dict[str, tuple[str | None, str | None, bool]] = {}
        for inp in rp.get("inputs") or []:
            channel = int(inp.get("channel", 0))
            sampler = f"iChannel{channel}"
            kind = _input_kind(inp)
            sampling[sampler] = _sampling(inp, kind)
            where = f"pass {rp.get('name') or pass_name!r}, iChannel{channel}"
            if kind in _REFUSED:
                raise InputError(f"{where} is {_REFUSED[kind]}: glslkit has no such input; remove "
                                 "it from the export, or make it a texture input whose file lies "
                                 "beside the JSON", path=str(path))  # fmt: skip
            if kind == "buffer":
                letter = _BUFFER_IDS.get(str(inp.get("id")))
                if letter is None or letter not in buffers:
                    raise InputError(f"{where} reads a buffer the export has no pass for",
                                     path=str(path))  # fmt: skip
                src = f"Buffer{letter}"
                later = order.index(src) >= order.index(pass_name)  # itself, or not run yet
                inputs[sampler] = f"{src}.{OUT}" + ("@previous" if later else "")
            elif kind == "keyboard":
                inputs[sampler] = "zeros:256x3"
            elif kind == "texture":
                src = inp.get("src") or inp.get("filepath")
                if not src:
                    raise InputError(f"{where} is a texture with no 'src' (the site's file name)",
                                     path=str(path))  # fmt: skip
                file = path.parent / Path(str(src)).name
                if not file.is_file():
                    raise InputError(f"{where} is the site's texture {str(src)!r}: save it "
                                     f"beside the JSON as {file.name}", path=str(path))  # fmt: skip
                inputs[sampler] = str(file)
            else:
                raise InputError(f"{where}: unknown input type {kind!r}", path=str(path))
        fmt = "rgba8" if pass_name == "Image" else "rgba32f"
        spec.passes.append(PassSpec(pass_name, [effect], None, {OUT: fmt}, inputs, "full", {},
                                    {}, (0.0, 0.0, 0.0, 0.0), False, False, 1, None, 0,
                                    optional_inputs=True, sampling=sampling, origin=origin))  # fmt: skip
    return spec
