"""What each verb does; argument parsing lives in __init__."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .. import geometry
from ..errors import GlslkitError, ShaderError
from ..gpu import Context, Effect
from ..images import save_image
from ..source import STAGE_TITLES


class UsageProblem(Exception):
    """The invocation is wrong in a way argparse cannot see (a missing file): exit 2."""


def _require_files(paths: list[str]) -> None:
    for p in paths:
        if not Path(p).exists():
            raise UsageProblem(f"no such file: {p}")


def _context(args: argparse.Namespace) -> Context:
    return Context(device=getattr(args, "device", None))


def _load(gpu: Context, args: argparse.Namespace) -> Effect:
    fx = gpu.effect(args.effect if len(args.effect) > 1 else args.effect[0],
                    defines=dict(args.define), include_path=args.include_path)  # fmt: skip
    for note in fx.source.notes:
        print(f"note: {note}", file=sys.stderr)
    return fx


def info(args: argparse.Namespace) -> int:
    from ..gpu import describe_probe

    with _context(args) as gpu:
        caps = gpu.caps
        data = caps.as_dict() | {"egl": describe_probe()}
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    print(f"renderer   {caps.renderer}")
    print(f"vendor     {caps.vendor}")
    print(f"OpenGL     {caps.version_string}")
    print(f"GLSL       {caps.glsl_version}")
    print(f"device     {data['device']}{'  (software rasterizer)' if caps.is_software else ''}")
    print(
        f"timers     {'trustworthy' if caps.timer_trustworthy else 'not meaningful on this renderer (wall clock is used)'}"
    )
    for dev in data["egl"]["devices"]:
        print(f"found      {dev}")
    for note in gpu.notes:
        print(f"note       {note}")
    print("limits")
    for k, v in caps.limits.items():
        print(f"  {k.removeprefix('GL_'):<42} {v}")
    return 0


def check(args: argparse.Namespace) -> int:
    _require_files(args.effect)
    failed = 0
    with _context(args) as gpu:
        groups = [args.effect] if _is_per_stage(args.effect) else [[e] for e in args.effect]
        for group in groups:
            label = " + ".join(group)
            try:
                fx = gpu.effect(group if len(group) > 1 else group[0], defines=dict(args.define),
                                include_path=args.include_path)  # fmt: skip
            except ShaderError as exc:
                failed += 1
                print(str(exc), file=sys.stderr)
                continue
            except GlslkitError as exc:
                failed += 1
                print(f"glslkit check: error: {exc}", file=sys.stderr)
                continue
            for note in fx.source.notes:
                print(f"note: {note}", file=sys.stderr)
            stages = ", ".join(STAGE_TITLES[s].removesuffix(" shader") for s in fx.stages)
            print(
                f"ok  {label}  ({stages}; {len(fx.uniforms)} uniforms, {len(fx.attributes)} inputs)"
            )
            fx.release()
    return 1 if failed else 0


def _is_per_stage(paths: list[str]) -> bool:
    from ..source import EXTENSIONS

    return len(paths) > 1 and all(
        any(s.lower() in EXTENSIONS for s in Path(p).suffixes) for p in paths
    )


def camera_for(args: argparse.Namespace, mesh: geometry.Mesh) -> geometry.OrbitCamera | None:
    """The orbit camera the flags ask for, or None for glslkit's default framing."""
    if getattr(args, "orbit", None) is None and getattr(args, "frame", None) is None:
        return None
    centre, radius = mesh.bounding_sphere()
    az, el = args.orbit or (30.0, 20.0)
    return geometry.OrbitCamera.framing(centre, args.frame or radius, azimuth=az, elevation=el)


def default_mesh(fx: Effect) -> geometry.Mesh:
    """A mesh that suits the effect when --mesh is not given."""
    if fx.has_tessellation:
        n = fx.tcs_vertices()
        return {4: geometry.quad_patch, 16: geometry.bezier_patch}.get(
            n or 3, geometry.icosahedron
        )()
    if any(n in fx.uniforms for n in ("projMatrix", "modelviewMatrix", "mvp")):
        return geometry.uv_sphere()
    return geometry.fullscreen()


def render(args: argparse.Namespace) -> int:
    from ..images import depth_png, save_animation
    from ..pipeline import RenderSpec, attachments_for, render_all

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
            color = attachments_for(fx)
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
                spec = RenderSpec(size=args.size, uniforms=uniforms, mode=args.mode, patch_vertices=args.patch_vertices,
                                  instances=args.instances, background=args.background, wireframe=args.wireframe,
                                  cull=args.cull, color=color, camera=camera_for(args, mesh), samples=args.samples)  # fmt: skip
                frame = render_all(gpu, fx, mesh, spec)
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


def _displayable(image, path: Path):  # noqa: ANN001, ANN202
    """Float attachments go to .npy as they are; to PNG clamped to 0..1."""
    return (
        image
        if path.suffix.lower() == ".npy" or image.dtype == "uint8"
        else image.astype("float32")
    )


class _progress:
    """A rich progress bar for long renders on a terminal; silent otherwise."""

    def __init__(self, total: int, label: str):
        self.total, self.label, self.bar = total, label, None

    def __enter__(self):  # noqa: ANN204
        if self.total > 1 and sys.stderr.isatty():
            from rich.progress import Progress

            self.bar = Progress(transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=self.total)
        return self.advance

    def advance(self) -> None:
        if self.bar is not None:
            self.bar.advance(self.task)

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.stop()


def watch(args: argparse.Namespace) -> int:
    """Poll the effect and its includes; re-render on change, keep the last good program."""
    from ..pipeline import RenderSpec
    from ..pipeline import render as do_render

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
                files = [Path(p) for p in args.effect] + (
                    [Path(f) for st in fx.source.stages.values() for f in st.files[1:]]
                    if fx
                    else []
                )
                stamps = {f: f.stat().st_mtime_ns for f in files if f.exists()}
                if stamps != seen:
                    seen = stamps
                    fx = _watch_once(gpu, args, fx, out, RenderSpec, do_render)
                    if fx is not None:  # includes may have changed: record their stamps too
                        seen = {Path(f): Path(f).stat().st_mtime_ns
                                for f in [*args.effect, *(f for st in fx.source.stages.values() for f in st.files[1:])]
                                if Path(f).exists()}  # fmt: skip
                time.sleep(args.interval)
        except KeyboardInterrupt:
            pass
        if fx is not None:
            fx.release()
    return 0


def _watch_once(
    gpu: Context, args: argparse.Namespace, good: Effect | None, out: Path, RenderSpec, do_render
) -> Effect | None:  # noqa: ANN001, N803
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
        spec = RenderSpec(size=args.size, uniforms=dict(args.set), mode=args.mode, patch_vertices=args.patch_vertices,
                          instances=args.instances, background=args.background, wireframe=args.wireframe, cull=args.cull,
                          camera=camera_for(args, mesh))  # fmt: skip
        image, stats = do_render(gpu, fx, mesh, spec)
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


def demo(args: argparse.Namespace) -> int:
    from ..demos import DEMOS

    if args.list:
        width = max(len(n) for n in DEMOS)
        for name, mod in DEMOS.items():
            print(f"{name:<{width}}  {mod.TITLE}")
        return 0
    if args.name and args.name not in DEMOS:
        raise UsageProblem(f"no demo {args.name!r}; the demos are: {', '.join(DEMOS)}")
    names = [args.name] if args.name else list(DEMOS)
    extra = {
        k: getattr(args, k) for k in ("steps", "variant", "pattern") if getattr(args, k) is not None
    }
    if extra and not args.name:
        raise UsageProblem(f"--{next(iter(extra))} needs a demo name (life or life3d)")
    if extra:
        import inspect

        accepted = inspect.signature(DEMOS[args.name].run).parameters
        wrong = [k for k in extra if k not in accepted]
        if wrong:
            raise UsageProblem(f"demo {args.name} takes no --{wrong[0]}")
    if "variant" in extra:
        from ..life import VARIANTS

        if extra["variant"] not in VARIANTS:
            raise UsageProblem(
                f"--variant {extra['variant']!r}: the variants are {', '.join(VARIANTS)}"
            )
    outdir = Path(args.output)
    with _context(args) as gpu:
        print(f"renderer: {gpu.caps.renderer}")
        for name in names:
            t0 = time.perf_counter()
            kwargs = ({"size": args.size} if args.size else {}) | extra
            written = DEMOS[name].run(gpu, outdir, **kwargs)
            dt = time.perf_counter() - t0
            for path in written:
                print(f"{name}: wrote {path}")
            print(f"{name}: done in {dt:.1f} s")
    return 0


def bench(args: argparse.Namespace) -> int:
    from ..benchmarks import BENCHMARKS

    if args.list:
        for name, mod in BENCHMARKS.items():
            print(f"{name:<8}  {mod.TITLE}")
        return 0
    if args.name and args.name not in BENCHMARKS:
        raise UsageProblem(
            f"no benchmark {args.name!r}; the benchmarks are: {', '.join(BENCHMARKS)}"
        )
    from ..life import VARIANTS

    for v in args.variant or ():
        if v not in VARIANTS:
            raise UsageProblem(f"--variant {v!r}: the variants are {', '.join(VARIANTS)}")
    names = [args.name] if args.name else list(BENCHMARKS)
    results = []
    with _context(args) as gpu:
        for name in names:
            mod = BENCHMARKS[name]
            if not args.json:
                print(f"== {name}: {mod.TITLE}", flush=True)
            kwargs: dict = {"size": args.size} if args.size else {}
            if name == "life":
                if args.steps:
                    kwargs["steps"] = args.steps
                if args.variant:
                    kwargs["variants"] = tuple(args.variant)
            result = mod.run(gpu, **kwargs)
            results.append(result)
            if not args.json:
                print("\n".join(mod.table(result)), flush=True)
            if name == "life" and args.plot:
                sizes = sorted({256, 512, result["size"]})
                runs = [
                    mod.run(gpu, **(kwargs | {"size": n})) if n != result["size"] else result
                    for n in sizes
                ]
                mod.plot(runs, args.plot)
                if not args.json:
                    print(f"plot: {args.plot}")
    if args.json:
        print(json.dumps(results if len(results) > 1 else results[0], indent=2))
    return 0


def layout(args: argparse.Namespace) -> int:
    from ..layout import block_layouts
    from ..source import read_text

    _require_files([args.file])
    text = read_text(Path(args.file), args.file)
    blocks = block_layouts(text, args.file, std=args.std)
    if args.block:
        chosen = [b for b in blocks if b.name == args.block]
        if not chosen:
            names = ", ".join(b.name for b in blocks) or "none"
            raise UsageProblem(f"no block {args.block!r} in {args.file} (blocks: {names})")
        blocks = chosen
    if not blocks:
        print(f"{args.file}: no uniform or buffer blocks")
        return 0
    mismatches = _verify_layout(args, text, blocks) if args.verify else None
    if args.json:
        out = [
            {"block": b.name, "kind": b.decl.kind, "layout": b.std, "size": b.size,
             "members": [vars(leaf) for leaf in b.leaves()]}
            for b in blocks
        ]  # fmt: skip
        print(
            json.dumps(
                out if mismatches is None else {"blocks": out, "mismatches": mismatches}, indent=2
            )
        )
    else:
        for b in blocks:
            print("\n".join(_layout_table(b)))
        if mismatches is not None:
            for line in mismatches:
                print(f"MISMATCH {line}")
            print(
                f"verified against {args.renderer}: {'no differences' if not mismatches else f'{len(mismatches)} difference(s)'}"
            )
    return 1 if mismatches else 0


def _layout_table(b) -> list[str]:  # noqa: ANN001 - BlockLayout
    lines = [f"{b.decl.kind} block {b.name} ({b.std}), {b.size} bytes"]
    lines.append(
        f"  {'offset':>6} {'size':>5} {'align':>5} {'array':>5} {'stride':>6} {'mstride':>7}  member"
    )
    end = 0
    for leaf in sorted(b.leaves(), key=lambda lf: lf.offset):
        if leaf.offset > end:
            lines.append(
                f"  {end:>6} {leaf.offset - end:>5} {'':>5} {'':>5} {'':>6} {'':>7}  (padding)"
            )
        count = leaf.array_size if leaf.array_size != 1 else ""
        lines.append(
            f"  {leaf.offset:>6} {leaf.size:>5} {leaf.align:>5} {count!s:>5} {leaf.array_stride or '':>6} "
            f"{leaf.matrix_stride or '':>7}  {leaf.type} {leaf.name}{' (row_major)' if leaf.row_major else ''}"
        )
        n = max(leaf.array_size, 1)
        end = max(end, leaf.offset + (n - 1) * leaf.array_stride + leaf.size)
    if b.size > end:
        lines.append(
            f"  {end:>6} {b.size - end:>5} {'':>5} {'':>5} {'':>6} {'':>7}  (padding to the block size)"
        )
    return lines


def _verify_layout(args: argparse.Namespace, text: str, blocks: list) -> list[str]:
    """Compile the declarations into a vertex shader that reads one member of each block."""
    import re

    from ..errors import InputError

    version = re.search(r"^\s*#\s*version\s+(\d+)", text, re.M)
    decls = "\n".join(ln for ln in text.splitlines() if not re.match(r"\s*#\s*version|\s*--", ln))
    decls = re.sub(r"\bvoid\s+main\s*\(", "void _glslkit_user_main(", decls)
    uses = []
    for b in blocks:
        leaf = b.leaves()[0]
        name = leaf.name
        if b.decl.instance:
            name = b.decl.instance + name[len(b.name) :]
        uses.append(f"if ({name} != {leaf.type}(0)) k += 1.0;")
    src = (
        f"#version {max(430, int(version.group(1)) if version else 430)} core\n-- Vertex\n{decls}\n"
    )
    src += f"void main() {{ float k = 0.0; {' '.join(uses)} gl_Position = vec4(k); }}\n"
    with _context(args) as gpu:
        args.renderer = gpu.caps.renderer
        try:
            fx = gpu.effect(source=src)
        except ShaderError as exc:
            raise InputError(
                f"the blocks do not compile on the driver:\n{exc}", path=args.file
            ) from None
        driver = fx.driver_blocks()
        fx.release()
    out = []
    for b in blocks:
        db = driver.get(b.name)
        if db is None:
            out.append(f"{b.name}: the driver reports no such active block")
            continue
        if not b.min_size <= db.size <= b.size:
            out.append(f"{b.name}: size {b.min_size}..{b.size}, driver {db.size}")
        ours = {leaf.name: leaf for leaf in b.leaves(every_element=True)}
        for name, dm in db.members.items():
            lf = ours.get(name)
            if lf is None:
                out.append(f"{name}: reported by the driver, not by glslkit")
                continue
            for what, a, c in (("offset", lf.offset, dm.offset), ("array stride", lf.array_stride, dm.array_stride),
                               ("matrix stride", lf.matrix_stride, dm.matrix_stride)):  # fmt: skip
                if a != c:
                    out.append(f"{name}: {what} {a}, driver {c}")
    return out
