"""What the verbs share: the context, the effect, the mesh, the camera and the effect's inputs,
each built from the same flags in one place."""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import geometry
from ..errors import InputError, UsageError
from ..gpu import Context, Effect


def require_files(paths: Sequence[str]) -> None:
    for p in paths:
        base = p.split("#", 1)[0] if "#" in p and not Path(p).exists() else p
        if not Path(base).exists():
            raise UsageError(f"no such file: {p}")


def note(text: str) -> None:
    print(f"note: {text}", file=sys.stderr)


def context(args: argparse.Namespace) -> Context:
    return Context(device=getattr(args, "device", None))


def effect_paths(args: argparse.Namespace) -> list[str]:
    return list(args.effect)


def effect_files(
    args: argparse.Namespace, paths: Sequence[str] | None
) -> tuple[Any, dict[str, Any]]:
    """The file (or files) and the source options the flags give: -D, -I, --stage, --section."""
    paths = list(paths if paths is not None else args.effect)
    require_files(paths)
    stages = dict(getattr(args, "stage", []) or [])
    sections = dict(getattr(args, "section", []) or [])
    if getattr(args, "shadertoy", False) and len(paths) == 1:
        stages.setdefault(paths[0], "fragment")
    options = {"defines": dict(args.define), "include_path": args.include_path,
               "stages": stages or None, "sections": sections or None}  # fmt: skip
    return (paths if len(paths) > 1 else paths[0]), options


def effect_source(args: argparse.Namespace, paths: Sequence[str] | None = None) -> Any:
    """The effect's stages as glslkit assembles them for the driver (printf calls removed),
    without compiling: for other compilers (glslang)."""
    from ..source import load_effect
    from ..source._printf import strip

    files, options = effect_files(args, paths)
    return strip(load_effect(files, **options))


def load(gpu: Context, args: argparse.Namespace, paths: Sequence[str] | None = None,
         **overrides: Any) -> Effect:  # fmt: skip
    """The effect the flags name, with its notes printed; `overrides` go to gpu.effect()
    (overdraw=True, debug=False, ...)."""
    files, options = effect_files(args, paths)
    debugging = bool(getattr(args, "debug", False) or getattr(args, "probe", None))
    options |= {"debug": debugging, "probes": getattr(args, "probe", None) or (),
                "debug_cap": getattr(args, "cap", 1000)}  # fmt: skip
    options |= overrides
    debugging = bool(options["debug"] or options["probes"])
    fx = gpu.effect(files, **options)
    for text in fx.source.notes:
        note(text)
    if debugging:
        fx.debug_select(pixel=args.pixel, vertex=args.vertex, patch=args.patch,
                        invocation=args.invocation)  # fmt: skip
        if not fx._debug.table.calls:
            note(
                f"{fx.source.name}: --debug, but no stage calls printf() (add one, or use --probe FILE:LINE:EXPR)"
            )
    for name, role in getattr(args, "bind", []) or []:
        fx.bindings[name] = role
    return fx


def mesh_for(args: argparse.Namespace, fx: Effect) -> geometry.Mesh:
    """--mesh (a built-in name is a usage error when unknown), else one that suits the effect;
    --attr arrays join it."""
    name = getattr(args, "mesh", None)
    if name:
        if name not in geometry.BUILTIN and Path(name).suffix.lower() not in geometry.FILE_SUFFIXES:
            raise UsageError(
                f"unknown mesh {name!r}: use one of {', '.join(geometry.BUILTIN)}, or a path to a "
                f"{'/'.join(geometry.FILE_SUFFIXES)} file"
            )
        if name not in geometry.BUILTIN and not Path(name).exists():
            raise UsageError(f"no such file: {name}")
        mesh = geometry.mesh(name)
    else:
        mesh = default_mesh(fx)
        if mesh.name != "fullscreen" or "vertex" not in fx.source.supplied:
            note(f"drawing the '{mesh.name}' mesh (choose another with --mesh)")
    attrs = getattr(args, "attr", []) or []
    if attrs:
        mesh = with_attributes(mesh, attrs)
    return mesh


def with_attributes(mesh: geometry.Mesh, attrs: Sequence[tuple[str, str, int]]) -> geometry.Mesh:
    from ..images import load_array

    arrays = dict(mesh.attributes)
    divisors = dict(mesh.divisors)
    for name, path, divisor in attrs:
        require_files([path])
        arr = load_array(path)
        if arr.ndim == 1:
            arr = arr[:, None]
        elif arr.ndim == 3:  # (N, 4, 4) matrices -> 16 columns, column-major as GLSL reads them
            arr = np.swapaxes(arr, 1, 2).reshape(len(arr), -1)
        if arr.ndim != 2:
            raise InputError(f"--attr {name}: an (N, k) array, got shape {arr.shape}", path=path)
        if arr.dtype.kind == "f":
            arr = arr.astype(np.float32)
        elif arr.dtype.kind == "u":
            arr = arr.astype(np.uint32)
        else:
            arr = arr.astype(np.int32)
        if not divisor and len(arr) != mesh.vertex_count:
            raise InputError(
                f"--attr {name}: {len(arr)} rows, but mesh '{mesh.name}' has {mesh.vertex_count} "
                "vertices; per-instance data takes a divisor (NAME=FILE.npy:1)",
                path=path,
            )
        arrays[name] = arr
        divisors[name] = divisor
    return geometry.Mesh(mesh.name, arrays, mesh.indices, mesh.primitive, mesh.patch_size, divisors)


def default_mesh(fx: Effect) -> geometry.Mesh:
    """A mesh that suits the effect when --mesh is not given."""
    if fx.has_tessellation:
        n = fx.tcs_vertices()
        return {4: geometry.quad_patch, 16: geometry.bezier_patch}.get(
            n or 3, geometry.icosahedron
        )()
    from ..geometry._conventions import role_of

    if not fx.attributes:
        return geometry.fullscreen()
    if any(role_of(n, u.type.name) in ("projection", "mvp", "modelview", "view", "viewprojection")
           for n, u in fx.uniforms.items()):  # fmt: skip
        return geometry.uv_sphere()
    return geometry.fullscreen()


def camera_for(args: argparse.Namespace, mesh: geometry.Mesh) -> geometry.OrbitCamera | None:
    """The orbit camera the flags ask for, or None for glslkit's default framing."""
    orbit, frame, up = (
        getattr(args, "orbit", None),
        getattr(args, "frame", None),
        getattr(args, "up", None),
    )
    if orbit is None and frame is None and up is None:
        return None
    centre, radius = mesh.bounding_sphere()
    az, el = orbit or (30.0, 20.0)
    return geometry.OrbitCamera.framing(centre, frame or radius, azimuth=az, elevation=el,
                                        up=up or (0.0, 1.0, 0.0))  # fmt: skip


def apply_inputs(gpu: Context, fx: Effect, args: argparse.Namespace) -> list[Any]:
    """--set, --texture/--channel, --buffer onto the effect; the GL objects made, to release."""
    made: list[Any] = []
    for name, path in list(getattr(args, "texture", []) or []) + [
        (f"iChannel{n}", p) for n, p in getattr(args, "channel", []) or []
    ]:
        if name not in fx.uniforms or fx.uniforms[name].type.base != "sampler":
            samplers = [n for n, u in fx.uniforms.items() if u.type.base == "sampler"]
            flag = "--channel" if name.startswith("iChannel") else "--texture"
            raise UsageError(
                f"{flag} {name}=...: the effect has no active sampler '{name}' "
                f"(samplers: {', '.join(samplers) or 'none'})"
            )
        require_files([path])
        tex = gpu.texture_file(path, filter="linear", wrap="repeat")
        made.append(tex)
        fx[name] = tex
    for name, spec in getattr(args, "buffer", []) or []:
        made.append(bind_buffer(gpu, fx, name, spec))
    for name, value in getattr(args, "set", []) or []:
        fx[name] = value
    return made


def bind_buffer(gpu: Context, fx: Effect, name: str, spec: str) -> Any:
    """--buffer NAME=FILE.npy (contents) or NAME=BYTES (zeros) for a storage block."""
    key = fx.block_name(name)
    if re.fullmatch(r"\d+", spec):
        buf = gpu.buffer(size=max(int(spec), fx.driver_blocks()[key].size, 4))
    else:
        from ..images import load_array

        require_files([spec])
        arr = load_array(spec)
        data = np.ascontiguousarray(arr).tobytes()
        need = fx.driver_blocks()[key].size
        if len(data) < need:
            data += bytes(need - len(data))
        buf = gpu.buffer(data)
    fx.bind_block(key, buf)
    return buf


_PLURALS = {"vertex": "vertices", "index": "indices", "pass": "passes"}


def plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {_PLURALS.get(word, word + 's')}"


def new_images(
    gpu: Context, fx: Effect, specs: Sequence[tuple[str, tuple[int, int], str]]
) -> dict[str, Any]:
    """--image NAME=WxH:FORMAT: a zeroed texture bound to each image uniform, by name."""
    images = {}
    for name, size, fmt in specs:
        if name not in fx.uniforms or fx.uniforms[name].type.base != "image":
            raise UsageError(f"--image {name}=...: the shader has no active image uniform '{name}'")
        images[name] = gpu.texture(size, fmt)
        fx[name] = images[name]
    return images
