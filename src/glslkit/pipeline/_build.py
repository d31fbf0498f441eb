"""A Pipeline from a pipeline file: checked without GL first, then effects, meshes and input
textures made (and released together if any step fails)."""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import geometry
from ..errors import GlslkitError, InputError, ShaderError, UniformError, UsageError
from ..geometry import OrbitCamera, ssao_scene
from ..gpu import FORMATS
from ..images import flip_rows
from ..scene import (
    CameraSpec,
    DebugSpec,
    EffectRef,
    Inputs,
    Job,
    bind_buffer,
    drawable_mesh,
    load_effect,
)
from ..source._printf import Probe, names_file
from ._file import PipelineSpec, line_of
from ._passes import _SCALES, Pass, Pipeline, parse_ref

if TYPE_CHECKING:
    from ..gpu import Context


NOISE_MAX = 4096


def check_spec(spec: PipelineSpec) -> None:
    """What can be checked with no GL at all: references, formats, sizes."""
    made: dict[str, set[str] | None] = {}

    def fail(p: str, key: str, message: str) -> InputError:
        return InputError(message, path=str(spec.path), line=line_of(spec, p, key))

    names = [p.name for p in spec.passes]
    for p in spec.passes:
        size = p.size
        if not (
            (isinstance(size, str) and size in _SCALES)
            or (
                isinstance(size, list | tuple)
                and len(size) == 2
                and all(isinstance(v, int) and v >= 1 for v in size)
            )
        ):
            raise fail(
                p.name, "size", f"pass {p.name!r}: size = {size!r}: full, half, quarter, or [W, H]"
            )
        for out, fmt in p.outputs.items():
            if out == "depth" and fmt != "depth":
                raise fail(
                    p.name,
                    "outputs",
                    f"pass {p.name!r}: output 'depth' takes the format \"depth\", not {fmt!r}",
                )
            if out != "depth" and fmt not in FORMATS:
                raise fail(p.name, "outputs", f"pass {p.name!r}: output {out!r}: unknown format {fmt!r} "
                           f"(formats: {', '.join(FORMATS)})")  # fmt: skip
        for sampler, ref in p.inputs.items():
            if ref.startswith("noise:"):
                m = re.fullmatch(r"noise:(\d+)x(\d+)(:\d+)?", ref)
                if not m:
                    raise fail(
                        p.name,
                        "inputs",
                        f"pass {p.name!r}: input {sampler} = {ref!r}: write noise:WxH[:SEED]",
                    )
                if not (1 <= int(m.group(1)) <= NOISE_MAX and 1 <= int(m.group(2)) <= NOISE_MAX):
                    raise fail(p.name, "inputs", f"pass {p.name!r}: input {sampler} = {ref!r}: a noise "
                               f"tile is 1..{NOISE_MAX} texels a side (SSAO uses 4x4)")  # fmt: skip
                continue
            if ref.startswith("zeros:"):
                if not re.fullmatch(r"zeros:([1-9]\d{0,3})x([1-9]\d{0,3})", ref):
                    raise fail(p.name, "inputs",
                               f"pass {p.name!r}: input {sampler} = {ref!r}: write zeros:WxH")  # fmt: skip
                continue
            if Path(ref).is_file():
                continue
            if Path(ref).suffix.lower() in (".png", ".jpg", ".jpeg", ".npy", ".bmp", ".tga"):
                raise fail(
                    p.name, "inputs", f"pass {p.name!r}: input {sampler}: no such file {ref}"
                )
            try:
                src, output, previous = parse_ref(ref)
            except InputError as exc:
                raise fail(p.name, "inputs", f"pass {p.name!r}: {exc.message}") from None
            if src not in names:
                raise fail(p.name, "inputs", f"pass {p.name!r}: input {sampler} = {ref!r}: no pass {src!r} "
                           f"(passes: {', '.join(names)})")  # fmt: skip
            if not previous and src not in made:
                raise fail(p.name, "inputs", f"pass {p.name!r}: input {sampler} = {ref!r} reads pass {src!r}, "
                           f"which runs later (a cycle); read an earlier pass, or {src}.OUTPUT@previous for last frame's")  # fmt: skip
            outs = (
                made.get(src)
                if not previous
                else (set(next(q for q in spec.passes if q.name == src).outputs) or None)
            )
            if output is not None and outs is not None and output not in outs:
                raise fail(p.name, "inputs", f"pass {p.name!r}: input {sampler} = {ref!r}: pass {src!r} writes "
                           f"{', '.join(sorted(outs))}, not {output!r}")  # fmt: skip
        made[p.name] = set(p.outputs) or None


def build(gpu: Context, spec: PipelineSpec, *, size: tuple[int, int] | None = None,
          camera: OrbitCamera | None = None, defines: dict[str, str | None] | None = None,
          include_path: list[str] | None = None, camera_spec: CameraSpec | None = None,
          values: Mapping[str, Any] | None = None, notes: list[str] | None = None,
          debug: DebugSpec | None = None) -> tuple[Pipeline, list[Any]]:  # fmt: skip
    """The Pipeline and the objects made for it (effects, textures, buffers), to release after.

    Each pass's effect is made as a job's is (scene.load_effect: defines, include path,
    stage and section picks, --bind roles), its buffers bound as --buffer binds them.
    `camera_spec` (the --orbit/--radius/--up flags) overrides the file's [camera] where given;
    `values` (--set) are checked here against every pass, and given to Pipeline.run() by the
    caller. Every uniform the file or `values` name must be one some pass declares: a typo is
    an error with "did you mean", as it is for one effect. The effects' notes go to `notes`;
    with `debug`, every pass's printf calls and probes are compiled in, with its selection."""

    check_spec(spec)
    made: list[Any] = []
    probed: set[str] = set()
    notes = notes if notes is not None else []
    try:
        pipe = Pipeline(gpu, size or spec.size or (512, 512))
        meshes = {}
        for p in spec.passes:
            effect_ref = EffectRef(tuple(str(f) for f in p.effect),
                            defines=tuple({**p.defines, **(defines or {})}.items()),
                            include_path=(*map(str, spec.include_path), *(include_path or [])),
                            stages=tuple(p.stages.items()), sections=tuple(p.sections.items()),
                            one_pass=True)  # fmt: skip
            pass_debug = debug or DebugSpec()
            if pass_debug.probes:  # a probe goes to the passes that compile its file
                files = effect_ref.included()
                mine = tuple(q for q in pass_debug.probes
                             if any(names_file(str(f), Probe.parse(q).path) for f in files))  # fmt: skip
                probed.update(mine)
                pass_debug = dataclasses.replace(pass_debug, probes=mine)
            try:
                job = Job(effect_ref, inputs=Inputs(bind=tuple(p.bind.items())),
                          debug=pass_debug)  # fmt: skip
                before = len(notes)
                fx = load_effect(gpu, job, notes, size=pipe.size)
                if p.origin:  # a generated pass file: its notes name the export's pass
                    notes[before:] = [
                        n.replace(str(p.effect[0]), p.origin[-1][1]) for n in notes[before:]
                    ]
            except GlslkitError as exc:
                if p.origin:
                    exc = from_origin(exc, p)
                elif isinstance(exc, ShaderError) and len(spec.passes) > 1:  # which pass failed:
                    # a glslViewer file compiles once a pass, with BUFFER_N defined
                    exc = ShaderError(f"{exc.summary} (pass {p.name!r})", exc.diagnostics)
                if isinstance(exc, ShaderError) or exc.exit_code == 2:
                    raise exc from None
                raise InputError(
                    f"pass {p.name!r}: {exc}",
                    path=str(spec.path),
                    line=line_of(spec, p.name, "effect"),
                ) from None
            made.append(fx)
            _check_outputs(spec, p, fx)
            for block, given in p.buffers.items():
                try:
                    made.append(bind_buffer(gpu, fx, block, given))
                except InputError as exc:
                    raise InputError(f"pass {p.name!r}: buffers: {exc.message}", path=str(spec.path),
                                     line=line_of(spec, p.name, "buffers")) from None  # fmt: skip
            mesh = None
            if p.mesh:
                if p.mesh not in meshes:
                    meshes[p.mesh] = _mesh(spec, p.name, p.mesh)
                try:
                    mesh = drawable_mesh(meshes[p.mesh], fx, p.mode, p.patch_order, notes)
                except InputError as exc:
                    raise InputError(f"pass {p.name!r}: {exc.message}", path=str(spec.path),
                                     line=line_of(spec, p.name, "patch_order")) from None  # fmt: skip
            inputs: dict[str, Any] = {}
            sizes: dict[
                str, tuple[int, int]
            ] = {}  # NAMEResolution of a file this pass does not sample
            for sampler, ref in p.inputs.items():
                if sampler.split("[")[0] not in fx.uniforms and p.optional_inputs:
                    if f"{sampler}Resolution" in fx.uniforms and Path(ref).is_file():
                        sizes[f"{sampler}Resolution"] = _image_size(
                            ref
                        )  # glslViewer gives it every pass
                    continue  # a glslViewer pass that does not sample this buffer
                if sampler.split("[")[0] not in fx.uniforms:
                    raise InputError(f"pass {p.name!r}: input {sampler!r} is not an active sampler of "
                                     f"{fx.source.name}", path=str(spec.path), line=line_of(spec, p.name, "inputs"))  # fmt: skip
                if ref.startswith(("noise:", "zeros:")):
                    tex = noise(gpu, ref) if ref.startswith("noise:") else zeros(gpu, ref)
                    made.append(tex)
                    inputs[sampler] = tex
                elif Path(ref).is_file():
                    filt, wrap, flip = p.sampling.get(sampler, (None, None, False))
                    tex = gpu.texture_file(ref, filter=filt or "nearest", wrap=wrap or "repeat")
                    made.append(tex)
                    # the picture's top row at y = 0: Shadertoy's vflip = false, or a Vulkan
                    # shader's rows (whose t = 0 is the top, as Vulkan loaders upload files)
                    if flip != fx.source.vulkan_raster:
                        data = tex.read()
                        tex.write(
                            flip_rows(data)[..., 0] if data.shape[-1] == 1 else flip_rows(data)
                        )
                    # in the rows of the pass that reads it (a vflip = false file is that GL
                    # pass's own choice): the pipeline turns none of it over (Pipeline._rows_for)
                    tex.top_first = fx.source.vulkan_raster
                    inputs[sampler] = tex
                else:
                    inputs[sampler] = ref
            if p.require_samplers:
                named = {k.split("[")[0] for k in inputs}  # an element of a sampler array too
                unbound = [
                    n for n, u in fx.uniforms.items() if u.type.base == "sampler" and n not in named
                ]
                if unbound:
                    raise InputError(f"pass {p.name!r}: {fx.uniforms[unbound[0]].type.name} "
                                     f"{unbound[0]} has nothing bound; give --texture "
                                     f"{unbound[0]}=IMAGE", path=str(spec.path))  # fmt: skip
            buffer_sampling = {s: (f, w) for s, (f, w, _flip) in p.sampling.items()
                               if isinstance(inputs.get(s), str)}  # fmt: skip
            pipe.add(Pass(p.name, fx, mesh, p.outputs, inputs, tuple(p.size) if isinstance(p.size, list) else p.size,
                          {**sizes, **spec.uniforms, **p.uniforms}, p.clear, p.depth_test, p.cull, p.instances, p.blend,
                          mode=p.mode, patch_vertices=p.patch_vertices, wireframe=p.wireframe,
                          depth_write=p.depth_write, point_size=p.point_size, front_face=p.front_face,
                          sampling=buffer_sampling))  # fmt: skip
        if debug is not None and debug.invocation is not None and not any(
                q.effect.is_compute for q in pipe.passes):  # fmt: skip
            raise UsageError(f"--invocation picks a compute invocation; no pass of {spec.path.name} "
                             "is a compute shader (--pixel, --vertex or --patch pick the others)")  # fmt: skip
        unplaced = [q for q in (debug.probes if debug else ()) if q not in probed]
        if unplaced:
            raise UsageError(f"--probe {unplaced[0]}: no pass of {spec.path.name} compiles "
                             f"{Probe.parse(unplaced[0]).path}")  # fmt: skip
        try:
            pipe.validate()
        except InputError as exc:
            raise InputError(exc.message, path=str(spec.path)) from None
        if spec.output is not None:
            try:
                pipe.key(spec.output)
            except InputError as exc:
                why = exc.message.removeprefix(f"{spec.output!r}: ")
                raise InputError(f"output = {spec.output!r}: {why}", path=str(spec.path),
                                 line=line_of(spec, None, "output")) from None  # fmt: skip
        check_uniforms(spec, pipe, values or {})
        pipe.camera = camera or _camera(spec, pipe, camera_spec or CameraSpec())
        return pipe, made
    except BaseException:
        for obj in reversed(made):
            obj.release()
        raise


def _check_outputs(spec: PipelineSpec, p: Any, fx: Any) -> None:
    """Every output a pass names is its effect's: a fragment output (or depth), or for a
    compute pass an image uniform. InputError at the outputs line, with the closest name."""
    if fx.is_compute:
        have = sorted(n for n, u in fx.uniforms.items() if u.type.base == "image")
        kind = "image uniform"
    else:
        d = fx.declarations.get("fragment")
        have = sorted(d.outputs) if d is not None else []
        kind = "fragment output"
    if not have:  # gl_FragColor / gl_FragData (GLSL 1.x, ES 1.00): the outputs are by position
        return
    for out in p.outputs:
        if out == "depth" and not fx.is_compute or out in have or out.startswith("gl_"):
            continue
        close = difflib.get_close_matches(out, have, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise InputError(f"pass {p.name!r}: outputs: {fx.source.name} has no {kind} {out!r}{hint} "
                         f"(its {kind}s: {', '.join(have) or 'none'})", path=str(spec.path),
                         line=line_of(spec, p.name, out, inside="outputs"))  # fmt: skip
    if not fx.is_compute and p.outputs:  # a written output with no texture: say where to add it
        written = sorted((loc, n) for n, loc in fx.fragment_locations().items() if loc >= 0)
        missing = [n for _, n in written if n not in p.outputs]
        if missing:
            raise InputError(f"pass {p.name!r}: outputs: {fx.source.name} also writes {missing[0]!r}; "
                             f"add it (outputs = {{ ..., {missing[0]} = \"rgba16f\" }}): every output a "
                             "pass writes needs a texture", path=str(spec.path),
                             line=line_of(spec, p.name, "outputs"))  # fmt: skip


def _takes(fx: Any, name: str) -> bool:
    return (
        name in fx.uniforms
        or bool(fx._block_member(name))
        or name in fx.declarations.declared_uniforms()  # declared, optimised out: a note
    )


def check_uniforms(spec: PipelineSpec, pipe: Pipeline, values: Mapping[str, Any]) -> None:
    """A pass's `uniforms` must be its effect's; top-level [uniforms] and --set values some
    pass's; each value of the uniform's type (set once here, so a wrong one is refused before
    the first frame) and none a sampler's (a pass binds textures with `inputs`). UniformError
    (file:line for the file's own) with the closest name."""

    everything = sorted({n for q in pipe.passes for n in q.effect.uniforms})

    def hint(name: str, names: list[str]) -> str:
        close = difflib.get_close_matches(name, names, n=1)
        return f"; did you mean {close[0]!r}?" if close else ""

    def try_set(fx: Any, name: str, value: Any, what: str, line: int | None) -> None:
        info = fx.uniforms.get(name)
        if info is not None and info.type.base in ("sampler", "image"):
            raise UniformError(f"{what}: {name!r} is a {info.type.name}: a pass binds it with "
                               f"inputs = {{ {name} = \"pass.output\" or a file }}",
                               path=str(spec.path) if line else None, line=line)  # fmt: skip
        try:
            fx[name] = value
        except GlslkitError as exc:
            raise UniformError(f"{what}: {name} = {value!r}: {exc.message}",
                               path=str(spec.path) if line else None, line=line) from None  # fmt: skip

    for p, q in zip(spec.passes, pipe.passes, strict=True):
        for name, value in p.uniforms.items():
            line = line_of(spec, p.name, name, inside="uniforms")
            if not _takes(q.effect, name):
                own = sorted(q.effect.uniforms)
                raise UniformError(f"pass {p.name!r}: uniforms: {q.effect.source.name} has no uniform "
                                   f"{name!r}{hint(name, own)} (its uniforms: {', '.join(own) or 'none'})",
                                   path=str(spec.path), line=line)  # fmt: skip
            try_set(q.effect, name, value, f"pass {p.name!r}: uniforms", line)
    for name, value in spec.uniforms.items():
        line = line_of(spec, None, name, "uniforms")
        if not any(_takes(q.effect, name) for q in pipe.passes):
            raise UniformError(f"[uniforms] {name!r}: no pass has that uniform{hint(name, everything)}",
                               path=str(spec.path), line=line)  # fmt: skip
        for p, q in zip(spec.passes, pipe.passes, strict=True):
            if _takes(q.effect, name) and name not in p.uniforms:
                try_set(q.effect, name, value, f"[uniforms] (pass {p.name!r})", line)
    for name, value in values.items():
        if not any(_takes(q.effect, name) for q in pipe.passes):
            raise UniformError(f"--set {name}=...: no pass of {spec.path.name} has that uniform"
                               f"{hint(name, everything)} (uniforms: {', '.join(everything) or 'none'})")  # fmt: skip
        for q in pipe.passes:
            if _takes(q.effect, name):
                try_set(q.effect, name, value, f"--set (pass {q.name!r})", None)


def from_origin(exc: GlslkitError, p: Any) -> GlslkitError:
    """`exc` with the places in a generated effect file (p.effect[0]) named as p.origin says:
    'toy.json [Buffer A]:3' for line 3 of that pass's code."""
    generated = str(p.effect[0])

    def place(path: str | None, line: int | None) -> tuple[str | None, int | None]:
        if path is None or line is None or not generated.endswith(Path(path).name):
            return path, line
        first, label = max((o for o in p.origin if o[0] <= line), default=p.origin[0])
        return label, line - first + 1

    if isinstance(exc, ShaderError):
        diags = []
        for d in exc.diagnostics:
            path, line = place(d.path, d.line)
            diags.append(dataclasses.replace(d, path=path, line=line))
        summary = exc.summary.replace(generated, p.origin[-1][1].split(" [")[0])
        return ShaderError(summary, diags)
    if isinstance(exc, InputError) and exc.path:
        path, line = place(exc.path, exc.line)
        return type(exc)(exc.message, path=path, line=line, column=exc.column)
    return exc


def zeros(gpu: Context, ref: str) -> Any:
    """'zeros:256x3': an r8 texture of zeros, nearest, clamped (Shadertoy's keyboard with no
    key pressed)."""
    w, h = (int(v) for v in ref.removeprefix("zeros:").split("x"))
    return gpu.texture((w, h), "r8", np.zeros((h, w), np.uint8), filter="nearest", wrap="clamp")


def noise(gpu: Context, ref: str) -> Any:
    """'noise:4x4[:SEED]': random unit vectors in xy (zw: uniform 0..1), rgba32f, repeat, nearest;
    the tiled rotations SSAO spins its kernel by."""

    dims, _, seed = ref.removeprefix("noise:").partition(":")
    w, h = (int(v) for v in dims.split("x"))
    rng = np.random.default_rng(int(seed or 3))
    a = rng.random((h, w)) * 2 * np.pi
    data = np.stack([np.cos(a), np.sin(a), rng.random((h, w)), rng.random((h, w))], -1).astype(
        np.float32
    )
    return gpu.texture((w, h), "rgba32f", data, filter="nearest", wrap="repeat")


def _image_size(path: str) -> tuple[int, int]:
    """(width, height) of an image file or an (H, W[, C]) .npy, read from its header."""
    if path.lower().endswith(".npy"):
        shape = np.load(path, mmap_mode="r").shape
        return int(shape[1]), int(shape[0])
    from PIL import Image

    with Image.open(path) as img:
        return img.size


def _mesh(spec: PipelineSpec, pass_name: str, name: str) -> Any:

    if geometry.is_builtin(name) or name in SCENES:
        try:
            return SCENES[name]() if name in SCENES else geometry.builtin(name)
        except InputError as exc:  # vertices:0: at the pass's line
            raise InputError(f"pass {pass_name!r}: mesh = {name!r}: {exc.message.split(': ', 1)[-1]}",
                             path=str(spec.path), line=line_of(spec, pass_name, "mesh")) from None  # fmt: skip
    path = Path(name)  # as the file's checks found it: next to the file or in include_path
    if not path.is_file():
        close = difflib.get_close_matches(path.name, [*geometry.BUILTIN, *SCENES], n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise InputError(f"pass {pass_name!r}: mesh {path.name!r}: not a built-in mesh nor a file next to "
                         f"the pipeline; {hint}(built-in: {geometry.BUILTIN_NAMES}, {', '.join(SCENES)})", path=str(spec.path), line=line_of(spec, pass_name, "mesh"))  # fmt: skip
    return geometry.mesh(path)


def _scene() -> Any:

    return ssao_scene().mesh()


SCENES = {"ssao-scene": _scene}


_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
         "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0)}  # fmt: skip


def up_axis(value: Any) -> tuple[float, float, float] | None:
    """'y', '-z' ... or [X, Y, Z] (not all zero) as a vector; None when it is neither."""
    if isinstance(value, str):
        return _AXES.get(value.strip().lower())
    if (
        isinstance(value, list)
        and len(value) == 3
        and all(isinstance(v, int | float) for v in value)
    ):
        v = tuple(float(c) for c in value)
        return v if any(v) and all(map(math.isfinite, v)) else None  # type: ignore[return-value]
    return None


def _camera(spec: PipelineSpec, pipe: Pipeline, flags: CameraSpec) -> OrbitCamera:
    cam = spec.camera
    mesh = next((p.mesh for p in pipe.passes if p.mesh is not None), None)
    centre, radius = mesh.bounding_sphere() if mesh is not None else ((0.0, 0.0, 0.0), 1.0)
    az, el = flags.orbit or cam.get("orbit", (30.0, 20.0))
    up = flags.up or up_axis(cam.get("up", "y")) or (0.0, 1.0, 0.0)
    target = cam.get("target")
    try:
        return _framing(cam, flags, centre, radius, target, az, el, up)
    except InputError as exc:
        word = exc.message.split()[1] if exc.message.startswith("camera ") else ""
        key = {"distance": "frame"}.get(word, word)
        line = line_of(spec, None, key, "camera") if key in cam else None
        raise InputError(exc.message, path=str(spec.path), line=line) from None


def _framing(cam: dict[str, Any], flags: CameraSpec, centre: Any, radius: float, target: Any,
             az: float, el: float, up: Any) -> OrbitCamera:  # fmt: skip
    return OrbitCamera.framing(np.asarray(target if target is not None else centre, float),
                               float(flags.radius or cam.get("frame", radius)),
                               azimuth=float(az), elevation=float(el), up=up,
                               fov_y=float(cam.get("fov", 45.0)))  # fmt: skip
