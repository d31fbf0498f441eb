"""Multi-pass rendering: passes run in order, each an effect drawing a mesh (or a full-screen
triangle) into named outputs at its own size; later passes sample earlier outputs by name,
a pass may read its own previous frame, and one camera serves the whole frame.

    pipe = Pipeline(gpu, (960, 540))
    pipe.add(Pass("gbuffer", gbuffer_fx, mesh, outputs={"normal": "rgba16f", "depth": "depth"}))
    pipe.add(Pass("ao", ssao_fx, inputs={"gNormal": "gbuffer.normal", "gDepth": "gbuffer.depth"},
                  outputs={"ao": "r16f"}, size="half"))
    pipe.run()                        # textures and targets are made on the first run, reused
    ao = pipe.read("ao.ao")           # (H, W, C) numpy, top row first

Everything is checked before any GL work: names, references to outputs no earlier pass
makes, formats, sizes.
"""

from __future__ import annotations

import re
import time as _clock
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..geometry import Mesh, OrbitCamera
from ..geometry._conventions import FrameInputs, fit, role_of, role_value
from ..gpu import FORMATS, format_kind
from ..gpu._plan import FULLSCREEN
from ..gpu._query import Queries
from ..scene._scene import attachments_for

if TYPE_CHECKING:
    from ..gpu import Context, Effect

Size = str | tuple[int, int]  # "full", "half", "quarter", or (w, h)
_SCALES = {"full": 1, "half": 2, "quarter": 4}
_REF = re.compile(r"^([A-Za-z_][\w-]*)(?:\.([A-Za-z_]\w*))?(@previous)?$")


@dataclass
class Pass:
    """One pass: an effect, what it draws, where it writes and what it reads.

    outputs: fragment output name -> format ("rgba16f", "r32f"...), or "depth" -> "depth"
    for the depth buffer (sampleable by later passes); empty: every declared output.
    inputs: sampler name -> "pass.output", "pass" (its first output), "pass.output@previous"
    (last frame's, for feedback), or a Texture.
    """

    name: str
    effect: Effect
    mesh: Mesh | None = None  # None: a full-screen triangle
    outputs: Mapping[str, str] = field(default_factory=dict)
    inputs: Mapping[str, Any] = field(default_factory=dict)
    size: Size = "full"
    uniforms: Mapping[str, Any] = field(default_factory=dict)
    clear: tuple[float, float, float, float] | None = (0.0, 0.0, 0.0, 0.0)
    depth_test: bool | str = True  # True ('less'), False, or a DEPTH_FUNCTIONS name
    cull: bool = False
    instances: int = 1
    blend: str | None = None
    mode: str | None = None  # the draw mode (default: patches for tessellation, else the mesh's)
    patch_vertices: int | None = None
    wireframe: bool = False
    depth_write: bool = True
    point_size: float | None = None  # pixels, for points the program does not size
    front_face: str = "ccw"  # 'ccw' or 'cw': the winding of front faces (Target.plan)
    sampling: Mapping[str, tuple[str | None, str | None]] = field(default_factory=dict)
    # sampler -> (filter 'nearest'|'linear', wrap 'repeat'|'clamp'|...), set on the texture it
    # reads before this pass draws (a pass output is sampled linear, clamped, otherwise)


def parse_ref(ref: str) -> tuple[str, str | None, bool]:
    """'gbuffer.normal@previous' -> ('gbuffer', 'normal', True)."""
    m = _REF.match(ref.strip())
    if not m:
        raise InputError(f"input {ref!r}: write PASS.OUTPUT, PASS, or PASS.OUTPUT@previous")
    return m.group(1), m.group(2), bool(m.group(3))


class Pipeline:
    """Passes in order, with their textures made once and reused frame after frame."""

    def __init__(self, gpu: Context, size: tuple[int, int], *, camera: OrbitCamera | None = None):
        self.gpu = gpu
        self.size = (int(size[0]), int(size[1]))
        if min(self.size) < 1:
            raise InputError(f"pipeline size {self.size[0]}x{self.size[1]}: both sides at least 1")
        self.camera = camera
        self.passes: list[Pass] = []
        self.textures: dict[str, Any] = {}  # "pass.output" -> Texture (current frame)
        self._previous: dict[str, Any] = {}  # "pass.output" -> last frame's Texture
        self._targets: dict[
            str, list[Any]
        ] = {}  # pass -> [(textures, depth, target)], 2 for feedback
        self._made = False
        self.frame = 0
        self._turned: dict[int, Any] = {}  # id(texture) -> its rows the other way (see _rows_for)

    # -- describing ---------------------------------------------------------
    def add(self, p: Pass) -> Pass:
        """Append pass `p` and return it. InputError for a second pass of its name, a name of
        other than letters, digits, '_' and '-', or a pass added after the first run()."""
        if self._made:
            raise InputError(f"pass {p.name!r} added after the pipeline ran: add every pass "
                             "before the first run() (or build a new Pipeline)")  # fmt: skip
        if any(q.name == p.name for q in self.passes):
            raise InputError(f"a second pass named {p.name!r}")
        if not re.fullmatch(r"[A-Za-z_][\w-]*", p.name):
            raise InputError(f"pass name {p.name!r}: letters, digits, '_' and '-'")
        self.passes.append(p)
        return p

    def pass_size(self, p: Pass) -> tuple[int, int]:
        """The pass's (width, height) in pixels: 'full', 'half' or 'quarter' of the pipeline's
        size (at least 1 a side), or its own (W, H). InputError for any other size."""
        if isinstance(p.size, str):
            if p.size not in _SCALES:
                raise InputError(
                    f"pass {p.name!r}: size {p.size!r}; use full, half, quarter or [W, H]"
                )
            k = _SCALES[p.size]
            return max(1, self.size[0] // k), max(1, self.size[1] // k)
        try:
            w, h = (int(p.size[0]), int(p.size[1]))
        except (TypeError, ValueError, IndexError):
            raise InputError(
                f"pass {p.name!r}: size {p.size!r}; use full, half, quarter or [W, H]"
            ) from None
        if w < 1 or h < 1:
            raise InputError(f"pass {p.name!r}: size {w}x{h}: both sides at least 1")
        return w, h

    def outputs_of(self, p: Pass) -> dict[str, str]:
        """The pass's outputs: as given, or every fragment output it declares (float formats)."""
        if p.outputs:
            return dict(p.outputs)

        return dict(attachments_for(p.effect))

    def validate(self) -> None:
        """Every name and reference resolves, formats exist, sizes are sizes: before any GL work."""
        made: dict[str, set[str]] = {}
        first: dict[str, str] = {}
        for p in self.passes:
            self.pass_size(p)
            outs = self.outputs_of(p)
            if not outs:
                raise InputError(
                    f"pass {p.name!r} writes nothing (its effect has no fragment output)"
                )
            for out, fmt in outs.items():
                if out == "depth":
                    if fmt != "depth":
                        raise InputError(
                            f"pass {p.name!r}: output 'depth' takes the format 'depth', not {fmt!r}"
                        )
                elif fmt not in FORMATS:
                    raise InputError(
                        f"pass {p.name!r}: output {out!r} has unknown format {fmt!r}; use one of "
                        f"{', '.join(FORMATS)}"
                    )
            for sampler, ref in p.inputs.items():
                if not isinstance(ref, str):
                    continue
                src, output, previous = parse_ref(ref)
                if previous:
                    later = [q.name for q in self.passes]
                    if src not in later:
                        raise InputError(
                            f"pass {p.name!r}: input {sampler} = {ref!r}: no pass {src!r}"
                        )
                    continue
                if src not in made:
                    where = "a later" if any(q.name == src for q in self.passes) else "no"
                    raise InputError(
                        f"pass {p.name!r}: input {sampler} = {ref!r} reads {where} pass {src!r}; a pass "
                        f"samples only what an earlier one wrote (or its last frame, {src}.OUTPUT@previous)"
                    )
                if output is not None and output not in made[src]:
                    raise InputError(
                        f"pass {p.name!r}: input {sampler} = {ref!r}: pass {src!r} writes "
                        f"{', '.join(sorted(made[src]))}, not {output!r}"
                    )
            made[p.name] = set(outs)
            first[p.name] = next(iter(outs))
        for p in self.passes:  # a feedback input's output must exist
            for sampler, ref in p.inputs.items():
                if isinstance(ref, str):
                    src, output, previous = parse_ref(ref)
                    if previous and output is not None and output not in made[src]:
                        raise InputError(
                            f"pass {p.name!r}: input {sampler} = {ref!r}: pass {src!r} has no output {output!r}"
                        )
        self._first = first

    def key(self, ref: str) -> str:
        """'gbuffer' -> 'gbuffer.normal' (its first output); InputError for a pass or an
        output the pipeline does not have."""
        head, dot, tail = ref.partition(".")
        if " " in head.strip():  # Shadertoy's 'Buffer A' is the pass BufferA: names have no spaces
            ref = head.replace(" ", "") + dot + tail
        src, out, _ = parse_ref(ref)
        if not hasattr(self, "_first"):
            self.validate()
        if src not in self._first:
            raise InputError(f"{ref!r}: no pass {src!r} (passes: {', '.join(self._first)})")
        outs = [k.split(".", 1)[1] for k in self._keys() if k.startswith(src + ".")]
        if out is not None and outs and out not in outs:
            raise InputError(f"{ref!r}: pass {src!r} writes {', '.join(outs)}, not {out!r}")
        return f"{src}.{out or self._first[src]}"

    def _keys(self) -> list[str]:
        return [f"{p.name}.{n}" for p in self.passes for n in self.outputs_of(p)]

    # -- making and running -------------------------------------------------
    def _make(self) -> None:
        self.validate()
        gpu = self.gpu
        feedback = {self.key(ref.split("@")[0]) for p in self.passes for ref in p.inputs.values()
                    if isinstance(ref, str) and ref.endswith("@previous")}  # fmt: skip
        try:
            for p in self.passes:
                w, h = self.pass_size(p)
                outs = self.outputs_of(p)
                color = [(n, f) for n, f in outs.items() if n != "depth"]
                wants_depth = ("depth" in outs or p.mesh is not None) and not p.effect.is_compute
                sets: list[tuple[Any, Any, Any]] = []
                for _ in range(2 if any(f"{p.name}.{n}" in feedback for n in outs) else 1):
                    # integer formats cannot be filtered (GL calls them incomplete: zeros)
                    texs = [gpu.texture((w, h), f, filter="nearest" if _integer(f) else "linear",
                                        wrap="clamp") for _, f in color]  # fmt: skip
                    if p.effect.is_compute:  # images the compute shader writes, no framebuffer
                        for t in texs:  # a Vulkan shader's image: its row 0 is the top
                            t.top_first = p.effect.source.vulkan_raster
                        sets.append((texs, None, None))
                        continue
                    depth = gpu.depth_texture((w, h)) if wants_depth else None
                    target = gpu.target_for(*texs, depth=depth if depth is not None else False,
                                            names=[n for n, _ in color])  # fmt: skip
                    sets.append((texs, depth, target))
                self._targets[p.name] = sets
                texs, depth, _ = sets[0]
                for (n, _), t in zip(color, texs, strict=True):
                    self.textures[f"{p.name}.{n}"] = t
                if "depth" in outs:
                    self.textures[f"{p.name}.depth"] = depth
                if len(sets) > 1:
                    for (n, _), t in zip(color, sets[1][0], strict=True):
                        self._previous[f"{p.name}.{n}"] = t
                    if "depth" in outs:
                        self._previous[f"{p.name}.depth"] = sets[1][1]
        except BaseException:
            self.release()
            raise
        self._made = True

    def run(self, *, time: float = 0.0, frame: int | None = None, fps: float = 30.0,
            uniforms: Mapping[str, Any] | None = None, timed: bool = False) -> dict[str, Any]:  # fmt: skip
        """Draw every pass once; the current textures by 'pass.output'. With `timed`, each
        pass's seconds go to `self.timings` (GPU timer where trustworthy, else wall clock
        with finish(): a sync per pass, for benchmarks and the live page) and its primitives
        (GL_PRIMITIVES_GENERATED) to `self.primitives`."""
        if not self._made:
            self._make()
        frame = self.frame if frame is None else frame
        for p in self.passes:  # every pass's current and previous set for this frame, first:
            # a pass that reads a later pass's @previous gets what it wrote last frame
            self._current(p, self._targets[p.name], frame)
        camera = self.camera or self._default_camera()
        self.timings: dict[str, float] = {}
        self.primitives: dict[str, int] = {}
        for p in self.passes:
            if timed:
                self.gpu.finish()
                t0 = _clock.perf_counter()
                with Queries(self.gpu.gl) as q:
                    self._run_pass(p, frame, camera, time, fps, uniforms)
                self.gpu.finish()
                wall = _clock.perf_counter() - t0
                trusted = self.gpu.caps.timer_trustworthy and q.elapsed_ns
                self.timings[p.name] = q.elapsed_ns / 1e9 if trusted else wall
                self.primitives[p.name] = q.primitives
            else:
                self._run_pass(p, frame, camera, time, fps, uniforms)
        self.frame = frame + 1
        return dict(self.textures)

    def _run_pass(self, p: Pass, frame: int, camera: OrbitCamera, time: float, fps: float,
                  uniforms: Mapping[str, Any] | None) -> None:  # fmt: skip
        sets = self._targets[p.name]
        texs, _depth, target = sets[frame % len(sets)] if len(sets) > 1 else sets[0]
        fx = p.effect
        for sampler, ref in p.inputs.items():
            tex = self._rows_for(self._input(ref), fx)
            filt, wrap = p.sampling.get(sampler, (None, None))
            if (
                filt
                and hasattr(tex, "set_filter")
                and not (filt == "linear" and _integer(getattr(tex, "format", "")))
            ):
                tex.set_filter(
                    filt
                )  # an integer texture stays unfiltered: GL reads zeros otherwise
            if wrap and hasattr(tex, "set_wrap"):
                tex.set_wrap(wrap)
            fx[sampler] = tex
        for name, value in {**p.uniforms, **(uniforms or {})}.items():  # --set and the page win
            if name in fx.uniforms or fx._block_member(name):
                fx[name] = value
        if fx.is_compute:
            self._dispatch(p, texs, camera, time, frame, fps)
            return
        if p.clear is not None:
            target.clear(p.clear)
        mesh = p.mesh
        if mesh is None:
            mesh = FULLSCREEN
        plan = target.plan(fx, mesh, depth_test=p.depth_test if p.mesh is not None else False,
                           cull=p.cull, blend=p.blend, mode=p.mode, patch_vertices=p.patch_vertices,
                           wireframe=p.wireframe, depth_write=p.depth_write,
                           point_size=p.point_size, front_face=p.front_face)  # fmt: skip
        plan.draw(camera=camera, time=time, frame=frame, fps=fps, instances=p.instances)

    def _dispatch(
        self, p: Pass, images: list, camera: OrbitCamera, time: float, frame: int, fps: float
    ) -> None:
        """A compute pass: its outputs bound as images by name, one invocation a texel."""

        fx = p.effect
        outs = [n for n in self.outputs_of(p) if n != "depth"]
        for name, tex in zip(outs, images, strict=True):
            if name not in fx.uniforms:
                raise InputError(
                    f"pass {p.name!r}: output {name!r} is not an image uniform of {fx.source.name}"
                )
            fx[name] = tex
        w, h = self.pass_size(p)
        inputs = FrameInputs(camera, (w, h), time, frame, fps)
        for (
            name,
            info,
        ) in fx.uniforms.items():  # camera matrices and time, as a draw would fill them
            role = fx.bindings.get(name) or role_of(name, info.type.name)
            if (
                role is not None
                and name not in fx.values
                and info.type.base not in ("sampler", "image")
            ):
                t = info.type
                v = fit(role_value(role, inputs), t.name, t.rows, t.columns, t.components)
                fx.program[name].write(
                    np.ascontiguousarray(v.T if t.is_matrix else v, dtype=np.float32).tobytes()
                )
        lx, ly, _ = fx.declarations.local_size()
        fx.dispatch(-(-w // lx), -(-h // ly))

    def _current(self, p: Pass, sets: list, frame: int) -> None:
        """With two sets (feedback), this frame writes one and 'previous' is the other."""
        if len(sets) < 2:
            return
        now, before = sets[frame % 2], sets[(frame + 1) % 2]
        outs = [n for n in self.outputs_of(p) if n != "depth"]
        for n, t, b in zip(outs, now[0], before[0], strict=True):
            self.textures[f"{p.name}.{n}"] = t
            self._previous[f"{p.name}.{n}"] = b
        if "depth" in self.outputs_of(p):
            self.textures[f"{p.name}.depth"] = now[1]
            self._previous[f"{p.name}.depth"] = before[1]

    def _input(self, ref: Any) -> Any:
        if not isinstance(ref, str):
            return ref  # a Texture the caller made
        src, _out, previous = parse_ref(ref)
        key = self.key(ref.split("@")[0])
        return (self._previous if previous else self.textures)[key]

    def _default_camera(self) -> OrbitCamera:
        mesh = next((p.mesh for p in self.passes if p.mesh is not None), None)
        if mesh is None:
            return OrbitCamera()
        return OrbitCamera.framing(*mesh.bounding_sphere())

    def read(self, ref: str) -> np.ndarray:
        """An output of the last run as a picture, (H, W, C) top row first (depth: (H, W, 1) in
        0..1). InputError for an unknown output."""
        key = self.key(ref)
        tex = self.textures.get(key)
        if tex is None:
            raise InputError(f"no output {ref!r} (outputs: {', '.join(self.textures)})")
        return tex.picture()

    def _repr_png_(self) -> bytes | None:
        """A notebook shows the last pass's first output after a run (None before any)."""
        from ..images import notebook_png

        if not self.textures:
            return None
        key = next((k for k in self.textures if k.startswith(f"{self.passes[-1].name}.")),
                   next(iter(self.textures)))  # fmt: skip
        return notebook_png(self.read(key), key)

    def _rows_for(self, tex: Any, fx: Effect) -> Any:
        """`tex` as `fx` samples it: a 2D texture whose rows run the other way from the pass's
        API (a Vulkan pass's output, top row first, read by a GL pass, or the reverse) is copied
        with its rows turned over, so the picture stays upright from pass to pass (a copy
        through the CPU each run: pipelines that mix the two APIs are rare)."""
        from ..gpu._texture import Texture
        from ..images import flip_rows

        if type(tex) is not Texture or bool(tex.top_first) == fx.source.vulkan_raster:
            return tex
        turned = self._turned.get(id(tex))
        if (
            turned is None
            or turned.released
            or turned.size != tex.size
            or turned.format != tex.format
        ):
            turned = self._turned[id(tex)] = self.gpu.texture(tex.size, tex.format)
            turned.tex.filter = tex.tex.filter  # sampled as the texture it stands for
            turned.tex.repeat_x, turned.tex.repeat_y = tex.tex.repeat_x, tex.tex.repeat_y
        data = flip_rows(tex.read())
        turned.write(data[..., 0] if data.shape[-1] == 1 else data)
        turned.top_first = not tex.top_first
        return turned

    def release(self) -> None:
        """Release the textures and targets the runs made (the passes' effects and meshes are the
        caller's); the next run() makes them again."""
        for t in self._turned.values():
            t.release()
        self._turned.clear()
        for sets in self._targets.values():
            for texs, depth, target in sets:
                if target is not None:
                    target.release()
                for t in texs:
                    t.release()
                if depth is not None:
                    depth.release()
        self._targets.clear()
        self.textures.clear()
        self._previous.clear()
        self._made = False

    def __enter__(self) -> Pipeline:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _integer(fmt: str) -> bool:
    """Whether `fmt` holds integers (r32ui, rgba8ui, r32i ...): sampled unfiltered only."""
    return fmt in FORMATS and format_kind(fmt) != "f"
