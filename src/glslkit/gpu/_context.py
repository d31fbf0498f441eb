"""The headless OpenGL 4 context: device choice, capabilities, ownership of GL objects, and the
GL state it last set (so draws only change what differs)."""

from __future__ import annotations

import contextlib
import dataclasses
import os
import re
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import moderngl

from .._memory import available_host_memory
from ..errors import DriverError, GLError, InputError, ShaderError, UsageError
from ..source import load_effect, parse_effect
from ._egl import EglDevice, EglProbe, probe
from ._gl import GL
from ._state import GLState

if TYPE_CHECKING:
    from ..geometry import Mesh
    from ..layout import BlockLayout
    from ._buffer import BlockBuffer
    from ._mesh import GpuMesh
    from ._plan import DrawPlan
    from ._program import Effect
    from ._query import QueryRing
    from ._target import Target, TargetSpec
    from ._texture import Buffer, DepthTexture, Texture, TextureStack
    from ._transform import Transform

MIN_VERSION = 400
INSTALL_HINT = "sudo apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri"
GL_ERRORS = {
    0x0500: "GL_INVALID_ENUM", 0x0501: "GL_INVALID_VALUE", 0x0502: "GL_INVALID_OPERATION",
    0x0503: "GL_STACK_OVERFLOW", 0x0504: "GL_STACK_UNDERFLOW", 0x0505: "GL_OUT_OF_MEMORY",
    0x0506: "GL_INVALID_FRAMEBUFFER_OPERATION",
}  # fmt: skip

LIMITS: dict[str, int] = {
    "GL_MAX_TEXTURE_SIZE": 0x0D33,
    "GL_MAX_3D_TEXTURE_SIZE": 0x8073,
    "GL_MAX_ARRAY_TEXTURE_LAYERS": 0x88FF,
    "GL_MAX_RENDERBUFFER_SIZE": 0x84E8,
    "GL_MAX_COLOR_ATTACHMENTS": 0x8CDF,
    "GL_MAX_DRAW_BUFFERS": 0x8824,
    "GL_MAX_SAMPLES": 0x8D57,
    "GL_MAX_PATCH_VERTICES": 0x8E7D,
    "GL_MAX_TESS_GEN_LEVEL": 0x8E7E,
    "GL_MAX_GEOMETRY_OUTPUT_VERTICES": 0x8DE0,
    "GL_MAX_VERTEX_ATTRIBS": 0x8869,
    "GL_MAX_UNIFORM_BLOCK_SIZE": 0x8A30,
    "GL_MAX_UNIFORM_BUFFER_BINDINGS": 0x8A2F,
    "GL_MAX_VERTEX_UNIFORM_BLOCKS": 0x8A2B,
    "GL_MAX_FRAGMENT_UNIFORM_BLOCKS": 0x8A2D,
    "GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS": 0x8B4D,
    "GL_MAX_IMAGE_UNITS": 0x8F38,
    "GL_MAX_TRANSFORM_FEEDBACK_SEPARATE_ATTRIBS": 0x8C8B,
    "GL_MAX_TRANSFORM_FEEDBACK_INTERLEAVED_COMPONENTS": 0x8C8A,
    "GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS": 0x90EB,
    "GL_MAX_COMPUTE_SHARED_MEMORY_SIZE": 0x8262,
    "GL_MAX_SHADER_STORAGE_BLOCK_SIZE": 0x90DE,
    "GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS": 0x90DD,
}
DEFAULTS = {  # the spec's minimums, for a limit a driver will not answer
    "GL_MAX_TEXTURE_SIZE": 1024, "GL_MAX_SAMPLES": 4, "GL_MAX_COLOR_ATTACHMENTS": 8,
    "GL_MAX_PATCH_VERTICES": 32, "GL_MAX_TESS_GEN_LEVEL": 64, "GL_MAX_GEOMETRY_OUTPUT_VERTICES": 256,
    "GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS": 80, "GL_MAX_COMPUTE_SHARED_MEMORY_SIZE": 32768,
    "GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS": 1024,
}  # fmt: skip


@dataclass(frozen=True)
class Caps:
    """What the driver is and what it allows."""

    version: tuple[int, int]
    version_string: str
    glsl_version: str
    renderer: str
    vendor: str
    device: EglDevice | None
    limits: Mapping[str, Any] = field(default_factory=dict)
    extensions: frozenset[str] = frozenset()

    @property
    def is_software(self) -> bool:
        """Whether the renderer is a software rasterizer (llvmpipe, softpipe or swrast)."""
        r = self.renderer.lower()
        return "llvmpipe" in r or "softpipe" in r or "swrast" in r

    @property
    def timer_trustworthy(self) -> bool:
        """llvmpipe answers timer queries with 0 ns for draws that take 200 ms."""
        return not self.is_software

    def limit(self, name: str) -> int:
        """The driver's value of limit `name` (a key of LIMITS: 'GL_MAX_TEXTURE_SIZE' ...) in its
        own unit (pixels, bytes, components); the spec's minimum when the driver does not answer,
        0 for a limit with neither."""
        value = self.limits.get(name)
        if value is None or value <= 0:
            return DEFAULTS.get(name, 0)
        return int(value)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready, for `glslkit info`: renderer, vendor, version strings, is_software, the
        EGL device, every limit, and how many extensions (not their names)."""
        return {
            "renderer": self.renderer,
            "vendor": self.vendor,
            "version": self.version_string,
            "gl_version": f"{self.version[0]}.{self.version[1]}",
            "glsl_version": self.glsl_version,
            "is_software": self.is_software,
            "device": self.device.describe() if self.device else None,
            "limits": dict(self.limits),
            "extensions": len(self.extensions),
        }


def _choose(request: str | int | None, found: EglProbe) -> tuple[list[EglDevice], list[str]]:
    """Devices to try in order for a request, and notes on the choice."""
    devices = list(found.devices)
    if request is None or request == "" or request == "auto":
        hardware = [d for d in devices if not d.is_software]
        software = [d for d in devices if d.is_software]
        return hardware + software, []
    if isinstance(request, int) or str(request).isdigit():
        index = int(request)
        chosen = [d for d in devices if d.index == index]
        if not chosen:
            raise _driver_error(f"EGL device index {index} does not exist", found, hint=False)
        return chosen, []
    name = str(request).lower()
    if name in ("llvmpipe", "software", "cpu", "mesa"):
        chosen = [d for d in devices if d.is_software]
    elif name in ("nvidia", "gpu", "hardware"):
        chosen = [d for d in devices if (d.is_nvidia if name == "nvidia" else not d.is_software)]
    else:
        raise UsageError(
            f"unknown device {request!r} (from --device or GLSLKIT_DEVICE): use 'auto', "
            "'llvmpipe', 'nvidia', 'gpu', or an EGL device index"
        )
    if not chosen:
        raise _driver_error(
            f"no {name} EGL device found",
            found,
            hint=name in ("llvmpipe", "software", "cpu", "mesa"),
        )
    return chosen, []


def _driver_error(
    what: str, found: EglProbe, tried: Sequence[str] = (), *, hint: bool = True
) -> DriverError:
    lines = [f"no usable OpenGL 4 driver: {what}"]
    lines.append(
        f"  libEGL: {found.library or 'not found'}; libGL: {found.gl_library or 'not found'}"
    )
    lines.append(f"  EGL vendor files: {', '.join(found.vendor_files) or 'none'}")
    if found.devices:
        lines += [f"  {d.describe()}" for d in found.devices]
    elif found.error:
        lines.append(f"  EGL: {found.error}")
    lines += [f"  tried {t}" for t in tried]
    if any("0x3009" in t or "EGL_BAD_MATCH" in t for t in tried):
        lines.append("  the driver has no OpenGL 4.0 core profile (glslkit needs 4.0 or newer)")
    has_software = any(d.is_software for d in found.devices)
    if hint and not has_software:
        lines.append(f"  fix: {INSTALL_HINT}   (Mesa llvmpipe, CPU-only, works everywhere)")
    lines.append(
        "  NVIDIA: point __EGL_VENDOR_LIBRARY_FILENAMES at the driver's 10_nvidia.json (in "
        "/usr/share/glvnd/egl_vendor.d/ or /usr/local/nvidia/share/glvnd/egl_vendor.d/)"
    )
    return DriverError("\n".join(lines))


_FRAGMENT_ONLY = re.compile(r"\b(gl_FragColor|gl_FragData|gl_FragCoord|gl_FragDepth|discard|"
                            r"mainImage|dFdx|dFdy|fwidth)\b")  # fmt: skip


def _capturable(src: Any, path: Any) -> None:
    """A lone fragment file asked for captured outputs is read as a vertex shader (a stage-less
    transform-feedback generator) unless its name or its code says fragment: UsageError."""
    from ..source import stage_of_file

    said = stage_of_file(path) == "fragment" if path is not None else False
    code = "\n".join(st.text for name, st in src.stages.items() if name == "fragment")
    if said or _FRAGMENT_ONLY.search(code):
        raise UsageError(
            f"{src.name} is a fragment shader ({'its name' if said else 'its code'} says so): "
            "capture records what a vertex, tessellation evaluation or geometry stage outputs; "
            "give that shader too (glslkit capture shader.vert shader.frag), or render this one"
        )


class Context:
    """A headless core-profile GL 4 context on one EGL device.

    device: None (prefer hardware, else llvmpipe), "llvmpipe", "nvidia", or an EGL index;
    GLSLKIT_DEVICE sets the default.
    """

    _current: ClassVar[Context | None] = None
    _live: ClassVar[list[Context]] = []

    def __init__(self, device: str | int | None = None):
        if device is None:
            device = os.environ.get("GLSLKIT_DEVICE") or None
        found = probe()
        if found.library is None or found.gl_library is None:
            raise _driver_error("the EGL/GL libraries are missing", found)
        candidates, self.notes = _choose(device, found)
        tried: list[str] = []
        self.mgl: moderngl.Context = None  # type: ignore[assignment]  # set below, None once released
        self.device: EglDevice | None = None
        for dev in [*candidates] or [None]:  # type: ignore[list-item]
            kwargs = {"device_index": dev.index} if dev is not None else {}
            # Mesa answers a 4.0 request with its highest core version; NVIDIA gives exactly
            # what is asked, so hardware devices are asked for 4.6 first.
            versions = (
                (MIN_VERSION,)
                if dev is None or dev.is_software
                else (460, 450, 440, 430, 420, 410, MIN_VERSION)
            )
            for version in versions:
                try:
                    options: dict[str, Any] = {"standalone": True, "backend": "egl",
                                               "require": version, **kwargs}  # fmt: skip
                    self.mgl = moderngl.create_context(**options)
                    break
                except Exception as exc:  # glcontext raises plain Exception with EGL's code
                    if version == MIN_VERSION:
                        tried.append(f"{dev.describe() if dev else 'default EGL display'}: {exc}")
            if self.mgl is not None:
                self.device = dev
                break
        if self.mgl is None:
            raise _driver_error("context creation failed on every device", found, tried)
        if tried:
            self.notes.append("fell back after: " + "; ".join(tried))
        self.gl = _shared_gl()
        self._objects: dict[int, tuple[str, str, Any, bool]] = {}
        self._bindings: dict[tuple[str, str], int] = {}  # (kind, block name) -> binding point
        self._counter = 0
        self._caps: Caps | None = None
        self._meshes: dict[int, tuple[weakref.ref[Mesh], GpuMesh]] = {}
        self._stale: list[GpuMesh] = []
        self._plans: dict[tuple[Any, ...], DrawPlan] = {}
        self.state = GLState(self.mgl, self.gl)  # what glslkit last set, to set only what differs
        self._queries: QueryRing | None = None
        self._plans_epoch = 0  # bumped whenever a plan is dropped (Target.draw's own cache)
        # A standalone EGL context has no default framebuffer; keep one bound so that
        # draws with rasterizer discard (captures) are complete.
        self._scratch = self.mgl.simple_framebuffer((1, 1))
        self._scratch.use()
        Context._live.append(self)
        Context._current = self

    def _activate(self) -> None:
        """Make this context current (several may exist; each call site that draws uses this)."""
        if Context._current is not self:
            if self.mgl is None:
                from ._resource import ReleasedError

                raise ReleasedError("this Context was released")
            Context._current = None  # unknown while the switch runs (an interrupt there)
            self.mgl.__enter__()
            self.state.forget()
            Context._current = self

    # -- capabilities -------------------------------------------------------
    @property
    def caps(self) -> Caps:
        """What the driver is and allows, queried on first use and kept (ReleasedError if that
        first use comes after release())."""
        if self._caps is None:
            self._activate()
            limits = {name: self.gl.get_int(enum) for name, enum in LIMITS.items()}
            self.gl.glGetError()  # a limit this driver does not know leaves GL_INVALID_ENUM
            code = self.mgl.version_code
            self._caps = Caps(
                version=(code // 100, (code // 10) % 10),
                version_string=self.gl.get_string(0x1F02),  # GL_VERSION
                glsl_version=self.gl.get_string(0x8B8C),  # GL_SHADING_LANGUAGE_VERSION
                renderer=self.gl.get_string(0x1F01),
                vendor=self.gl.get_string(0x1F00),
                device=self.device,
                limits=limits,
                extensions=frozenset(self.mgl.extensions),
            )
        return self._caps

    def check_gl(self, what: str) -> None:
        """Raise GLError if the driver flagged an error since the last check."""
        errors = []
        for _ in range(8):
            code = self.gl.glGetError()
            if not code:
                break
            errors.append(GL_ERRORS.get(code, hex(code)))
        if errors:
            raise GLError(
                f"the driver reported {', '.join(errors)} while {what}; the result is not "
                "valid (a texture, target or count beyond the driver's limits, or samplers of "
                "different kinds on one unit)"
            )

    def check_target(self, spec: TargetSpec) -> None:
        """Refuse a target the driver cannot make, naming the limit, before GL sees it."""
        caps = self.caps
        w, h = spec.size
        side = min(
            caps.limit("GL_MAX_TEXTURE_SIZE"), caps.limit("GL_MAX_RENDERBUFFER_SIZE") or 1 << 30
        )
        if max(w, h) > side:
            raise InputError(
                f"a {w}x{h} target: this driver allows at most {side} pixels a side "
                "(GL_MAX_TEXTURE_SIZE / GL_MAX_RENDERBUFFER_SIZE)"
            )
        limit = caps.limit("GL_MAX_COLOR_ATTACHMENTS")
        if len(spec.color) > limit:
            raise InputError(
                f"{len(spec.color)} color attachments; this driver allows {limit} (GL_MAX_COLOR_ATTACHMENTS)"
            )
        if spec.samples:
            max_samples = caps.limit("GL_MAX_SAMPLES")
            if spec.samples > max_samples:
                raise InputError(
                    f"{spec.samples} samples; this driver allows at most {max_samples} (GL_MAX_SAMPLES)"
                )
            if spec.samples & (spec.samples - 1):
                raise InputError(f"{spec.samples} samples: use a power of two (2, 4, 8...)")
        self.check_memory(spec.bytes, f"a {w}x{h} target ({', '.join(f for _, f in spec.color)})")

    def check_memory(self, nbytes: int, what: str) -> None:
        """Refuse an allocation that cannot fit (llvmpipe: free RAM; GPUs: their dedicated memory)."""
        free = available_memory(self)
        if free is not None and nbytes > free:
            raise InputError(
                f"{what} needs {nbytes / 2**30:.1f} GiB; about {free / 2**30:.1f} GiB is free on "
                f"{self.caps.renderer}. Use a smaller size"
            )

    # -- ownership ------------------------------------------------------------
    def _track(self, kind: str, label: str, obj: Any, cache: bool = False) -> int:
        self._counter += 1
        self._objects[self._counter] = (kind, label, obj, cache)
        return self._counter

    def _untrack(self, key: int) -> None:
        self._objects.pop(key, None)

    def owned(self, *, include_cache: bool = False) -> list[tuple[str, str, Any]]:
        """(kind, label, object) of every glslkit object not yet released; the context's own
        caches (GPU-resident meshes) only with include_cache."""
        self._collect()
        return [
            (k, lbl, o) for k, lbl, o, cache in self._objects.values() if include_cache or not cache
        ]

    def _query_ring(self) -> QueryRing:
        """The context's reusable count/timer query pairs (made on the first draw with counts)."""
        if self._queries is None:
            from ._query import QueryRing

            self._queries = QueryRing(self.gl, activate=self._activate)
        return self._queries

    def finish(self) -> None:
        """Wait until the GPU has done everything submitted (for wall-clock timing)."""
        self._activate()
        self.mgl.finish()

    def gl_error(self) -> str | None:
        """The oldest GL error the driver has flagged ('GL_INVALID_OPERATION' ..., hex for a code
        GL does not name), cleared by this read; None when there is none (check_gl() raises
        GLError instead)."""
        self._activate()
        code = self.gl.glGetError()
        return GL_ERRORS.get(code, hex(code)) if code else None

    # -- GPU-resident meshes and draw plans -----------------------------------
    def _resident(self, mesh: Mesh) -> GpuMesh:
        """The mesh's buffers on the GPU, uploaded on first use and kept while the Mesh lives."""
        from ._mesh import GpuMesh

        if self._stale:
            self._collect()
        entry = self._meshes.get(id(mesh))
        if entry is not None and entry[0]() is mesh and not entry[1].released:
            return entry[1]
        self._activate()
        gm = GpuMesh(self, mesh)
        self._meshes[id(mesh)] = (weakref.ref(mesh), gm)
        weakref.finalize(mesh, self._stale.append, gm)
        return gm

    def _forget(self, mesh: Mesh) -> None:
        """Release a mesh's GPU copy now (after changing its arrays in place)."""
        entry = self._meshes.pop(id(mesh), None)
        if entry is not None:
            self._forget_mesh(entry[1])
            entry[1].release()

    def _collect(self) -> None:
        while self._stale:
            gm = self._stale.pop()
            for key in [k for k, (ref, g) in self._meshes.items() if g is gm]:
                del self._meshes[key]
            if self.mgl is not None:
                self._forget_mesh(gm)
                gm.release()

    def plan(self, target: Target, effect: Effect, mesh: Mesh, **options: Any) -> DrawPlan:
        """The cached DrawPlan for this target, effect, mesh and options (see Target.plan)."""
        from ._plan import DrawPlan

        gm = self._resident(mesh)
        # options come from Target.plan in one order: a plain tuple of their values keys them
        key = (id(target), id(effect), id(gm), *(_hashable(v) for v in options.values()),
               *options)  # fmt: skip
        plan = self._plans.get(key)
        if plan is not None and plan.target is target and plan.user is effect and plan.mesh is gm:
            return plan
        self._activate()
        plan = DrawPlan(target, effect, mesh, **options)
        self._plans[key] = plan
        return plan

    def _forget_effect(self, effect: Effect) -> None:
        self._plans_epoch += 1
        for key in [k for k, p in self._plans.items() if p.user is effect or p.effect is effect]:
            del self._plans[key]
        for _ref, gm in self._meshes.values():
            gm._forget(effect)

    def _forget_target(self, target: Target) -> None:
        self._plans_epoch += 1
        for key in [k for k, p in self._plans.items() if p.target is target]:
            del self._plans[key]
        # moderngl re-binds the last framebuffer it bound after a clear(): never leave it a dead one
        self._scratch.use()
        self.state.fbo = self._scratch
        self.state.token = None

    def _forget_mesh(self, gm: GpuMesh) -> None:
        self._plans_epoch += 1
        for key in [k for k, p in self._plans.items() if p.mesh is gm]:
            del self._plans[key]

    # -- factories ------------------------------------------------------------
    def effect(
        self,
        path: str | os.PathLike[str] | Sequence[str | os.PathLike[str]] | None = None,
        *,
        source: str | None = None,
        defines: Mapping[str, str | None] | None = None,
        include_path: Sequence[str | os.PathLike[str]] = (),
        varyings: Sequence[str] = (),
        fragment_outputs: Mapping[str, int] | None = None,
        stages: Mapping[str, str] | None = None,
        sections: Mapping[str, str] | None = None,
        debug: bool = False,
        probes: Sequence[str] = (),
        debug_cap: int = 1000,
        overdraw: bool = False,
    ) -> Effect:
        """Compile and link an effect file (or `source` text; a str with a line break in place
        of `path` is read as source too); mapped errors on failure.

        With `debug`, printf calls in any stage write records (`fx.debug_select(...)`, then
        `fx.debug_records()` after a draw or dispatch); `probes` ("FILE:LINE:EXPR") add one
        each, and imply debug. Otherwise printf calls are removed before compiling."""
        from ._program import Effect

        self._activate()
        if source is None and isinstance(path, str) and "\n" in path:
            source, path = path, None  # GLSL text given where a path goes: no file has a line break
        if source is not None:
            src = parse_effect(
                source, defines=defines, include_path=include_path, sections=sections
            )
            if varyings and src.style == "single" and "fragment" in src.stages and (
                    "vertex" in src.supplied):  # fmt: skip
                # captured outputs come from a vertex-processing stage: read it as one
                _capturable(src, None)
                src = parse_effect(source, defines=defines, include_path=include_path,
                                   sections=sections, stage="vertex")  # fmt: skip
        elif path is not None:
            src = load_effect(path, defines=defines, include_path=include_path, stages=stages,
                              sections=sections)  # fmt: skip
            one = (
                path
                if isinstance(path, str | os.PathLike)
                else (path[0] if len(path) == 1 else None)
            )
            if varyings and one is not None and not stages and src.style == "single" and (
                    "vertex" in src.supplied):  # fmt: skip
                # a stage-less file read as a fragment shader: captured outputs say vertex
                _capturable(src, one)
                src = load_effect(one, defines=defines, include_path=include_path,
                                  stages={os.fspath(one): "vertex"}, sections=sections)  # fmt: skip
        else:
            raise TypeError("effect() needs a path or source=")
        table = None
        if debug or probes or overdraw or any("printf" in st.text for st in src.stages.values()):
            # printf and probes: the text rewritten (imported here: off the cold-start path)
            from ..source._printf import Probe, count_fragments, instrument, strip

            if debug or probes:
                src, table = instrument(
                    src, tuple(p if isinstance(p, Probe) else Probe.parse(p) for p in probes)
                )
            else:
                src = strip(src)
            if overdraw:  # fragments per pixel: see Target.overdraw()
                src = count_fragments(src)
        try:
            fx = Effect(self, src, varyings=varyings, fragment_outputs=fragment_outputs)
        except ShaderError as exc:
            if table is None:
                raise
            raise _probe_errors(exc) from None
        if table is not None:
            from ._debug import DebugBuffer

            try:
                fx._debug = DebugBuffer(fx, table, debug_cap)
            except BaseException:
                fx.release()
                raise
        return fx

    def target(
        self,
        size: tuple[int, int],
        color: Sequence[str | tuple[str, str]] = ("rgba8",),
        depth: bool = True,
        samples: int = 0,
    ) -> Target:
        """An offscreen framebuffer: color attachments by format name, optional depth."""
        from ._target import Target, TargetSpec

        self._activate()
        return Target(self, TargetSpec.make(size, color, depth, samples))

    def target_for(self, *textures: Texture, depth: bool | Texture = False,
                   names: Sequence[str | None] | None = None) -> Target:  # fmt: skip
        """A target that draws into existing Textures (passes, ping-pong); depth=True adds one."""
        from ._target import Target, TargetSpec

        if not textures and not hasattr(depth, "tex"):
            raise InputError("target_for() needs a texture or a depth texture")
        sizes = {t.size for t in textures} or {depth.size}  # type: ignore[union-attr]
        if len(sizes) > 1:
            raise InputError(
                f"target_for(): the textures differ in size ({', '.join(f'{w}x{h}' for w, h in sizes)})"
            )
        self._activate()
        labels = list(names) if names is not None else [None] * len(textures)
        spec = TargetSpec.make(next(iter(sizes)), [(n or "", t.format) for n, t in zip(labels, textures, strict=True)],
                               bool(depth), 0)  # fmt: skip
        return Target(self, spec, list(textures), depth)

    def texture(
        self, size: tuple[int, int], fmt: str = "rgba8", data: Any = None, **sampling: Any
    ) -> Texture:
        """A 2D texture (formats as for targets), optionally filled from an (H, W[, C]) array."""
        from ._texture import Texture

        self._activate()
        return Texture(self, size, fmt, data, **sampling)

    def depth_texture(self, size: tuple[int, int], **sampling: Any) -> DepthTexture:
        """A depth buffer to draw into (target_for(..., depth=it)) and sample in later passes."""
        from ._texture import DepthTexture

        self._activate()
        return DepthTexture(self, size, **sampling)

    def texture_stack(
        self, kind: str, data: Any, fmt: str = "rgba8", **sampling: Any
    ) -> TextureStack:
        """A 2D array ("2d_array"), 3D ("3d") or cube-map ("cube") texture from (layers, H, W, C)."""
        from ._texture import TextureStack

        self._activate()
        return TextureStack(self, kind, data, fmt, **sampling)

    def texture_file(self, path: str | os.PathLike[str], **sampling: Any) -> Texture:
        """A texture from an image file (RGBA8) or a .npy array (its own format)."""
        from ._texture import texture_from_file

        self._activate()
        return texture_from_file(self, path, **sampling)

    def buffer(self, data: Any = None, *, size: int | None = None) -> Buffer:
        """Raw GPU memory for storage buffers, from bytes/an array or of `size` bytes."""
        from ._texture import Buffer

        self._activate()
        return Buffer(self, data, size=size)

    def pipeline_statistics(self) -> Any:
        """`with gpu.pipeline_statistics() as ps: ...` then `ps.counts`: vertex, tessellation,
        geometry, fragment and compute invocations of the draws inside (the driver's query)."""
        from ._query import PipelineStatistics

        self._activate()
        return PipelineStatistics(self)

    def transform(self, effect: Effect, layout: str, attributes: Sequence[str]) -> Transform:
        """Transform feedback buffer to buffer (see `Transform`): the effect's vertex stage over
        records laid out as `layout` ("4f 4f") for vertex inputs `attributes`."""
        from ._transform import Transform

        self._activate()
        return Transform(self, effect, layout, attributes)

    def block_buffer(
        self, layout: BlockLayout, values: Mapping[str, Any] | None = None
    ) -> BlockBuffer:
        """A buffer for one block (a layout.BlockLayout), optionally packed with `values`."""
        from ._buffer import BlockBuffer

        self._activate()
        return BlockBuffer(self, layout, values)

    def _binding_for(
        self,
        kind: str,
        name: str,
        explicit: int | None,
        taken: set[int] | frozenset[int] = frozenset(),
    ) -> int:
        """A block's binding point: its layout(binding=N), else one per block name shared by
        every program, skipping points that this program's own explicit bindings hold."""
        if explicit is not None:
            return explicit
        key = (kind, name)
        binding = self._bindings.get(key)
        if binding is None or binding in taken:
            used = {b for (k, _), b in self._bindings.items() if k == kind} | set(taken)
            binding = next(i for i in range(1, 1 << 16) if i not in used)
            self._bindings.setdefault(key, binding)
        return binding

    # -- lifetime -------------------------------------------------------------
    def release(self) -> None:
        """Release every GL object this context made (effects, targets, textures, buffers, cached
        meshes and plans), then the context; another live context becomes current. Safe to call
        twice; anything used afterwards raises ReleasedError."""
        if self.mgl is None:
            return
        self._activate()
        self._plans.clear()
        self._plans_epoch += 1
        if self._queries is not None:
            self._queries.release()
            self._queries = None
        for _, _, obj, _ in reversed(list(self._objects.values())):
            with contextlib.suppress(Exception):  # release everything we can
                obj.release()
        self._objects.clear()
        self._meshes.clear()
        self._stale.clear()
        self._scratch.release()
        self.mgl.release()
        self.mgl = None  # type: ignore[assignment]  # released: _alive() checks it
        if self in Context._live:
            Context._live.remove(self)
        Context._current = None
        if Context._live:
            Context._live[-1]._activate()

    def __enter__(self) -> Context:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


_GL: list[GL] = []


def _shared_gl() -> GL:
    """One table of GL entry points for the process: with GLVND they dispatch to whichever
    context is current, so every Context shares it."""
    if not _GL:
        _GL.append(GL())
    return _GL[0]


def _hashable(value: Any) -> Any:
    if isinstance(value, list | tuple):
        return tuple(value)
    return value


def available_memory(ctx: Context) -> int | None:
    """Bytes an allocation may take: free RAM on a software renderer, GPU memory otherwise."""
    if ctx.caps.is_software:
        return available_host_memory()

    if "GL_NVX_gpu_memory_info" in ctx.caps.extensions:
        kb = ctx.gl.get_int(0x9049)  # GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX
        ctx.gl.glGetError()
        return kb * 1024 if kb > 0 else None
    return None


def describe_probe() -> dict[str, Any]:
    """What the EGL probe found, JSON-ready (`glslkit info --json`): the EGL and GL libraries
    loaded, the glvnd vendor files, each device described, and the error when none works."""
    found = probe()
    return {
        "libEGL": found.library,
        "libGL": found.gl_library,
        "vendor_files": list(found.vendor_files),
        "devices": [d.describe() for d in found.devices],
        "error": found.error,
    }


_KINDS = {"f": "float", "i": "int", "u": "uint"}


def _printf_argument(d: Any) -> Any:
    """A printf argument of the wrong shape (glslkit's checker `_gk_f1(vec3)` found no
    overload) said in printf's terms."""
    m = re.search(r"_gk_([fiu])(\d)\((\w+)\)", d.message)
    if m is None:
        return d
    kind, n, given = _KINDS[m.group(1)], int(m.group(2)), m.group(3)
    want = kind if n == 1 else f"{n} components of {kind} (%v{n}...)"
    given_n = int(given[-1]) if given[-1].isdigit() and "vec" in given else 1
    given_kind = (
        "float"
        if given.startswith(("float", "double", "vec", "dvec", "mat", "dmat"))
        else "integer"
    )
    if given_n == n and (given_kind == "float") != (kind == "float"):
        fix = ("%d for an int, %u or %x for a uint, %f, %e or %g for a float; or convert the "
               f"value: {kind}(x)")  # fmt: skip
    else:
        fix = "give one conversion per value: %f for a float, %v3f for a vec3"
    return dataclasses.replace(d, detail=(), message=f"printf: this conversion takes {want}, but the "
                               f"argument is {'an' if given.startswith(('int', 'ivec')) else 'a'} {given} ({fix})")  # fmt: skip


def _probe_errors(exc: ShaderError) -> ShaderError:
    """A probe that does not compile: the driver's own error first; the knock-on complaint
    about glslkit's probe writer dropped, or said in the probe's terms."""

    diags = [_printf_argument(d) for d in exc.diagnostics]
    if any(d.message.startswith("printf: ") for d in diags):  # knock-on warnings about the
        diags = [d for d in diags if d.severity == "error" or "_gk_" not in d.message]  # temps
    own = [d for d in diags if "_gk_probe" not in d.message]
    if own and len(own) < len(diags):
        diags = own
    else:
        out = []
        for d in diags:
            m = re.search(r"_gk_probe\(uint, (\w+)\)", d.message)
            if m:
                d = dataclasses.replace(d, detail=(), message=f"cannot probe a {m.group(1)}: probes "
                                        "print float, int, uint, bool and their vectors")  # fmt: skip
            out.append(d)
        diags = out
    n = sum(d.severity == "error" for d in diags)
    summary = re.sub(r"\b\d+ errors?\b", f"{n} error{'s' * (n != 1)}", exc.summary, count=1)
    return ShaderError(summary, diags)
