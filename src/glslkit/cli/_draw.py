"""Verbs that draw: render, watch, capture."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .. import geometry, pipeline
from ..errors import GlslkitError
from ..gpu import Context, Effect
from ..images import save_image
from ._common import (
    UsageProblem,
    _context,
    _displayable,
    _load,
    _progress,
    _require_files,
    camera_for,
    default_mesh,
)


def render(args: argparse.Namespace) -> int:
    from ..images import depth_png, save_animation

    _require_files(args.effect + [p for _, p in args.texture])
    out = Path(args.output)
    animated = args.frames > 1
    allowed = (".gif", ".mp4") if animated else (".png", ".npy")
    if out.suffix.lower() not in allowed:
        raise UsageProblem(
            f"-o {args.output}: use {' or '.join(allowed)}"
            + ("" if animated else " (.gif/.mp4 need --frames N)")
        )
    if args.samples and any(n == "depth" for n, _ in args.outputs):
        raise UsageProblem("--out depth=... needs a single-sample render (drop --samples)")
    if args.samples < 0:
        raise UsageProblem(f"--samples {args.samples}: must be 0 or more")
    t0 = time.perf_counter()
    with _context(args) as gpu:
        fx = _load(gpu, args)
        mesh = geometry.mesh(args.mesh) if args.mesh else default_mesh(fx)
        if not args.mesh:
            print(
                f"note: drawing the '{mesh.name}' mesh (choose another with --mesh)",
                file=sys.stderr,
            )
        for name, path in args.texture:
            if name not in fx.uniforms or fx.uniforms[name].type.base != "sampler":
                raise UsageProblem(
                    f"--texture {name}=...: the effect has no active sampler '{name}'"
                )
            fx[name] = gpu.texture_file(path, filter="linear")
        color: list = ["rgba8"]
        wanted = {n for n, _ in args.outputs if n != "depth"}
        if wanted:
            color = pipeline.attachments_for(fx)
            names = {n for n, _ in color}
            if wanted - names:
                raise UsageProblem(
                    f"--out {sorted(wanted - names)[0]}=...: no fragment output of that name (outputs: {', '.join(sorted(names))})"
                )
        if animated and not ({"time", "frame"} & set(fx.uniforms)):
            print(
                "note: the effect reads neither `time` nor `frame`; every frame is the same",
                file=sys.stderr,
            )
        frames, first = [], None
        with _progress(args.frames, f"rendering {out.name}") as advance:
            for i in range(args.frames):
                uniforms = dict(args.set)
                if animated:
                    uniforms = {"time": i / args.fps, "frame": i} | uniforms
                    uniforms = {
                        k: v for k, v in uniforms.items() if k in fx.uniforms or k in dict(args.set)
                    }
                spec = pipeline.RenderSpec(size=args.size, uniforms=uniforms, mode=args.mode, patch_vertices=args.patch_vertices,
                                  instances=args.instances, background=args.background, wireframe=args.wireframe,
                                  cull=args.cull, color=color, camera=camera_for(args, mesh), samples=args.samples)  # fmt: skip
                frame = pipeline.render_all(
                    gpu, fx, mesh, spec, depth=any(n == "depth" for n, _ in args.outputs)
                )
                first = first or frame
                frames.append(frame.color[0])
                advance()
        stats = first.stats
        if animated:
            save_animation(frames, out, args.fps)
        else:
            save_image(_displayable(first.color[0], out), out)
        names = [c[0] if isinstance(c, tuple) else "" for c in color]
        for name, path in args.outputs:
            if name == "depth":
                depth_png(first.depth, path)
            else:
                save_image(_displayable(first.color[names.index(name)], Path(path)), path)
            print(f"wrote {path} ({name})")
        renderer = gpu.caps.renderer
        timer = (
            f"{stats.gpu_ms:.3f} ms GPU"
            if gpu.caps.timer_trustworthy
            else "GPU timer n/a on llvmpipe"
        )
    wall = time.perf_counter() - t0
    if stats.primitives == 0 and stats.mode == "patches":
        print("note: no primitives: a patch is discarded when an outer tessellation level is <= 0 or NaN",
              file=sys.stderr)  # fmt: skip
    what = (
        f"{args.frames} frames at {args.fps:g} fps"
        if animated
        else f"{args.size[0]}x{args.size[1]}"
    )
    print(f"wrote {out} ({what}, {stats.primitives} primitives, {renderer})")
    if args.stats:
        print(f"  mode {stats.mode}, {stats.vertices} vertices x {stats.instances} instance(s)"
              + (f", {stats.patch_vertices} per patch" if stats.patch_vertices else ""))  # fmt: skip
        print(f"  {timer}; {wall * 1000:.0f} ms wall, context to file")
    return 0


def watch(args: argparse.Namespace) -> int:
    """Poll the effect and its includes; re-render on change, keep the last good program."""
    _require_files(args.effect)
    if args.window:
        raise UsageProblem(
            "--window needs glfw and a display, which this build does not have; watch the PNG instead"
        )
    out = Path(args.output)
    if out.suffix.lower() != ".png":
        raise UsageProblem(f"-o {args.output}: watch writes a .png")
    deadline = time.monotonic() + args.timeout if args.timeout else None
    with _context(args) as gpu:
        fx = None
        seen: dict[Path, float] = {}
        print(
            f"watching {', '.join(args.effect)} -> {out} ({gpu.caps.renderer}); Ctrl-C to stop",
            flush=True,
        )
        try:
            while deadline is None or time.monotonic() < deadline:
                if _stamps(args, fx) != seen:
                    fx = _watch_once(gpu, args, fx, out)
                    seen = _stamps(args, fx)  # the new program may include other files
                time.sleep(args.interval)
        except KeyboardInterrupt:
            pass
        if fx is not None:
            fx.release()
    return 0


def _stamps(args: argparse.Namespace, fx: Effect | None) -> dict[Path, int]:
    """Modification times of the effect files and, once compiled, everything they include."""
    files = [Path(p) for p in args.effect]
    if fx is not None:
        files += [Path(f) for st in fx.source.stages.values() for f in st.files[1:]]
    return {f: f.stat().st_mtime_ns for f in files if f.exists()}


def _watch_once(
    gpu: Context, args: argparse.Namespace, good: Effect | None, out: Path
) -> Effect | None:
    stamp = time.strftime("%H:%M:%S")
    try:
        fx = gpu.effect(args.effect if len(args.effect) > 1 else args.effect[0], defines=dict(args.define),
                        include_path=args.include_path)  # fmt: skip
    except GlslkitError as exc:
        print(
            f"[{stamp}] {exc}\n[{stamp}] kept the last good program; {out} is unchanged",
            file=sys.stderr,
            flush=True,
        )
        return good
    try:
        mesh = geometry.mesh(args.mesh) if args.mesh else default_mesh(fx)
        spec = pipeline.RenderSpec(size=args.size, uniforms=dict(args.set), mode=args.mode, patch_vertices=args.patch_vertices,
                          instances=args.instances, background=args.background, wireframe=args.wireframe, cull=args.cull,
                          camera=camera_for(args, mesh))  # fmt: skip
        image, stats = pipeline.render(gpu, fx, mesh, spec)
        save_image(image, out)
    except GlslkitError as exc:
        print(f"[{stamp}] {exc}", file=sys.stderr, flush=True)
        fx.release()
        return good
    if good is not None:
        good.release()
    print(f"[{stamp}] rendered {out} ({stats.primitives} primitives)", flush=True)
    return fx


def capture(args: argparse.Namespace) -> int:
    _require_files(args.effect)
    out = Path(args.output)
    if out.suffix.lower() not in geometry.MESH_SUFFIXES:
        raise UsageProblem(f"-o {args.output}: use one of {', '.join(geometry.MESH_SUFFIXES)}")
    with _context(args) as gpu:
        fx = _load(gpu, args)
        mesh = geometry.mesh(args.mesh) if args.mesh else default_mesh(fx)
        with gpu.target(args.size) as target:
            cap = target.capture(fx, mesh, mode=args.mode, instances=args.instances, patch_vertices=args.patch_vertices,
                                 uniforms=dict(args.set), varyings=args.varying, camera=camera_for(args, mesh))  # fmt: skip
        renderer = gpu.caps.renderer
    for note in cap.notes:
        print(f"note: {note}", file=sys.stderr)
    name = cap.position_name()
    geometry.write_mesh(out, cap.positions(), cap.faces(), extra=cap.varyings)
    space = cap.position_space
    print(
        f"wrote {out}: {cap.primitives} {cap.primitive}, {cap.vertex_count} vertices ({name}, {space}; {renderer})"
    )
    print(f"  varyings: {', '.join(f'{k} ({v.shape[1]})' for k, v in cap.varyings.items())}")
    return 0
