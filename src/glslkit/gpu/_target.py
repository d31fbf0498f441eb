"""Offscreen render targets: a framebuffer with named attachments, drawing through plans, readback."""

from __future__ import annotations

import ctypes
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, overload

import moderngl
import numpy as np

from ..errors import GLError, InputError
from ..geometry import Mesh, OrbitCamera
from ..images import flip_rows
from ._query import DrawStats
from ._resource import Resource, release_all

if TYPE_CHECKING:
    from ._capture import Capture
    from ._context import Context
    from ._plan import DrawPlan
    from ._program import Effect
    from ._texture import Texture

# name -> (components, moderngl dtype, numpy dtype)
FORMATS: dict[str, tuple[int, str, str]] = {
    "r8": (1, "f1", "u1"), "rg8": (2, "f1", "u1"), "rgb8": (3, "f1", "u1"), "rgba8": (4, "f1", "u1"),
    "r16f": (1, "f2", "f2"), "rg16f": (2, "f2", "f2"), "rgb16f": (3, "f2", "f2"), "rgba16f": (4, "f2", "f2"),
    "r32f": (1, "f4", "f4"), "rg32f": (2, "f4", "f4"), "rgb32f": (3, "f4", "f4"), "rgba32f": (4, "f4", "f4"),
    "r8ui": (1, "u1", "u1"), "rgba8ui": (4, "u1", "u1"), "r32ui": (1, "u4", "u4"), "rg32ui": (2, "u4", "u4"),
    "rgba32ui": (4, "u4", "u4"), "r32i": (1, "i4", "i4"), "rg32i": (2, "i4", "i4"), "rgba32i": (4, "i4", "i4"),
    "r16ui": (1, "u2", "u2"), "rgba16ui": (4, "u2", "u2"),
}  # fmt: skip


def format_kind(fmt: str) -> str:
    """'u' for an unsigned integer format (r32ui, rgba8ui), 'i' for a signed one (r32i), 'f'
    for a float or normalized one (and for a name not in FORMATS)."""
    return "u" if fmt.endswith("ui") else "i" if fmt.endswith("i") else "f"


BYTES = {"u1": 1, "f1": 1, "f2": 2, "u2": 2, "f4": 4, "u4": 4, "i4": 4}


@dataclass(frozen=True)
class TargetSpec:
    """What a target holds: size, named color attachments, depth, samples."""

    size: tuple[int, int]
    color: tuple[tuple[str | None, str], ...]  # (output name or None, format)
    depth: bool = True
    samples: int = 0

    @classmethod
    def make(cls, size: tuple[int, int], color: Sequence[str | tuple[str, str]], depth: bool,
             samples: int) -> TargetSpec:  # fmt: skip
        """A checked spec: size (width, height) in pixels, colour attachments as formats or
        (output name, format) pairs, depth on or off, MSAA samples (0: none). InputError for
        a size under 1x1, an unknown format or negative samples."""
        try:
            w, h = (int(size[0]), int(size[1]))
        except (TypeError, ValueError, IndexError):
            raise InputError(f"target size {size!r}: give (width, height)") from None
        if w < 1 or h < 1:
            raise InputError(f"target size {w}x{h}: both sides must be at least 1")
        pairs: list[tuple[str | None, str]] = []
        for c in color:
            name, fmt = (None, c) if isinstance(c, str) else (c[0] or None, c[1])
            if fmt not in FORMATS:
                raise InputError(f"unknown color format {fmt!r}; use one of {', '.join(FORMATS)}")
            pairs.append((name, fmt))
        if samples < 0:
            raise InputError(f"samples {samples}: 0 (no multisampling) or more")
        return cls((w, h), tuple(pairs), depth, int(samples))

    @property
    def bytes(self) -> int:
        """GPU memory the attachments take (multisampled ones and their resolves included)."""
        w, h = self.size
        per = sum(FORMATS[f][0] * BYTES[FORMATS[f][1]] for _, f in self.color) + 4 * self.depth
        n = max(self.samples, 1) + (1 if self.samples else 0)
        return w * h * per * n


class Target(Resource):
    """A framebuffer with color attachments (and depth) that effects draw into."""

    kind = "Target"

    def __init__(self, context: Context, spec: TargetSpec, textures: Sequence[Texture] | None = None,
                 depth: Texture | bool | None = None):  # fmt: skip
        self.context = context
        self.spec = spec
        mgl = context.mgl
        self.top_first = False
        """Whether row 0 is the top of the picture: the last draw was a Vulkan shader's (see
        gpu._state.VULKAN_RASTER); GL's row 0 is the bottom. picture() honours it."""
        self._depth_texture: Texture | None = None
        self._resolved: list[tuple[Any, Any]] = []
        made: list[Any] = []
        try:
            if textures is not None:  # draw into existing Textures (passes, ping-pong)
                for t in textures:
                    t._alive()
                self._owns = False
                self.attachments = list(textures)
                self.textures = [t.tex for t in textures]
                self.depth = None
                if depth is True:
                    self.depth = mgl.depth_texture(spec.size)
                    made.append(self.depth)
                    self._owns_depth = True
                elif depth:
                    self.depth = depth.tex
                    self._depth_texture = depth
                    self._owns_depth = False
                else:
                    self._owns_depth = False
                self.fbo = mgl.framebuffer(self.textures, self.depth)
                made.append(self.fbo)
                label = f"{spec.size[0]}x{spec.size[1]} (textures)"
            else:
                context.check_target(spec)
                self._owns = True
                self._owns_depth = True
                self.attachments = []
                for _, fmt in spec.color:
                    tex = mgl.texture(spec.size, FORMATS[fmt][0], dtype=FORMATS[fmt][1],
                                      samples=spec.samples)  # fmt: skip
                    made.append(tex)
                self.textures = list(made)
                self.depth = (
                    mgl.depth_texture(spec.size, samples=spec.samples) if spec.depth else None
                )
                if self.depth is not None:
                    made.append(self.depth)
                self.fbo = mgl.framebuffer(self.textures, self.depth)
                made.append(self.fbo)
                if spec.samples:
                    for _, fmt in spec.color:
                        tex = mgl.texture(spec.size, FORMATS[fmt][0], dtype=FORMATS[fmt][1])
                        made.append(tex)
                        fbo = mgl.framebuffer([tex])
                        made.append(fbo)
                        self._resolved.append((tex, fbo))
                label = f"{spec.size[0]}x{spec.size[1]}"
            context.state.unknown(fbo=True)
            if self._owns:  # new GL storage is undefined; start clean (not the user's textures)
                self.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
            elif self.depth is not None and self._owns_depth:
                self.fbo.depth_mask = True
                context.mgl.enable_only(moderngl.DEPTH_TEST)
                self.fbo.use()
                context.gl.glClear(0x100)  # GL_DEPTH_BUFFER_BIT only
                context.state.unknown(flags=True)
            context.check_gl(f"creating a {label} target")
        except BaseException as exc:
            release_all(*reversed(made))
            context.state.unknown(fbo=True)
            if isinstance(exc, moderngl.Error):  # the driver refused (memory, its own limits)
                w, h = spec.size
                many = f" with {spec.samples} samples" if spec.samples else ""
                raise GLError(f"the driver could not make a {w}x{h} target{many} ({exc}); "
                              "try a smaller size or fewer samples") from None  # fmt: skip
            raise
        self._own(context, label)

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in pixels."""
        return self.spec.size

    @property
    def aspect(self) -> float:
        """width / height, what a projection matrix for this target takes."""
        return self.spec.size[0] / self.spec.size[1]

    def clear(self, color: Sequence[float] = (0.0, 0.0, 0.0, 1.0), depth: float = 1.0) -> None:
        """Fill every colour attachment with `color` (RGBA 0..1; RGB gets alpha 1.0) and the
        depth buffer with `depth` (1.0: the far plane). InputError for a colour not 3 or 4
        long; ReleasedError for a released target."""
        if len(color) not in (3, 4):
            raise InputError(f"a clear colour is RGB or RGBA (0..1), got {len(color)} values")
        self._alive()
        self.context._activate()
        r, g, b, a = (tuple(color) + (1.0,))[:4] if len(color) == 3 else tuple(color)
        self.fbo.clear(r, g, b, a, depth=depth)
        integer = [
            (i, fmt) for i, (_, fmt) in enumerate(self.spec.color) if format_kind(fmt) != "f"
        ]
        if integer:  # glClear leaves an integer attachment undefined (a float's bits): as integers
            gl = self.context.gl
            gl.glBindFramebuffer(0x8CA9, self.fbo.glo)  # GL_DRAW_FRAMEBUFFER
            values = [int(round(v)) for v in (r, g, b, a)]  # the colour's 0 and 1 as 0 and 1
            for i, fmt in integer:
                if format_kind(fmt) == "u":
                    gl.glClearBufferuiv(
                        0x1800, i, (ctypes.c_uint * 4)(*(max(v, 0) for v in values))
                    )
                else:
                    gl.glClearBufferiv(0x1800, i, (ctypes.c_int * 4)(*values))  # GL_COLOR
            self.context.state.unknown(fbo=True)

    # -- drawing ----------------------------------------------------------------
    def plan(self, effect: Effect, mesh: Mesh, *, mode: str | None = None,
             patch_vertices: int | None = None, cull: bool = False, front_face: str = "ccw", depth_test: bool | str = True,
             wireframe: bool | str = False, varyings: Sequence[str] | None = None,
             blend: str | None = None, depth_write: bool = True,
             point_size: float | None = None) -> DrawPlan:  # fmt: skip
        """The checked, GPU-resident draw of `effect` and `mesh` here; cached, call `.draw()`.

        front_face: 'ccw' (default) or 'cw', the winding of front faces (what cull removes
        the others of, what gl_FrontFacing says) by the rule of the shader's API (a Vulkan
        shader's by Vulkan's);
        depth_test: True ('less'), False/'off', or 'lequal', 'always', ... (DEPTH_FUNCTIONS);
        depth_write: False keeps the depth buffer as it is; point_size: pixels of a point the
        program does not size with gl_PointSize (a program that writes it gets
        GL_PROGRAM_POINT_SIZE); blend: None, 'add', 'alpha', 'premultiplied', 'multiply';
        wireframe: True draws the effect's own fragments on polygon edges, 'overlay' the edges
        alone in glslkit's one colour (source.WIRE_COLOUR; the target's first attachment).
        InputError for a mode, blend or depth test glslkit does not know, and for a patch mesh
        of more than 3 points a patch drawn without tessellation stages, and for an effect of
        another Context."""
        if effect.context is not self.context:
            raise InputError(f"{effect.source.name}: the effect and the target belong to different "
                             "Contexts; make both in one")  # fmt: skip
        return self.context.plan(self, effect, mesh, mode=mode, patch_vertices=patch_vertices, cull=cull, front_face=front_face,
                                 depth_test=depth_test, wireframe=wireframe, varyings=varyings,
                                 blend=blend, depth_write=depth_write,
                                 point_size=point_size)  # fmt: skip

    @overload
    def draw(self, effect: Effect, mesh: Mesh, *, mode: str | None = ..., instances: int = ...,
             patch_vertices: int | None = ..., camera: OrbitCamera | None = ...,
             uniforms: Mapping[str, Any] | None = ..., cull: bool = ..., front_face: str = ..., depth_test: bool | str = ...,
             wireframe: bool | str = ..., blend: str | None = ..., depth_write: bool = ...,
             point_size: float | None = ..., time: float = ..., frame: int = ...,
             fps: float = ..., mouse: Sequence[float] = ..., model: np.ndarray | None = ...,
             stats: Literal[True]) -> DrawStats: ...  # fmt: skip

    @overload
    def draw(self, effect: Effect, mesh: Mesh, *, mode: str | None = ..., instances: int = ...,
             patch_vertices: int | None = ..., camera: OrbitCamera | None = ...,
             uniforms: Mapping[str, Any] | None = ..., cull: bool = ..., front_face: str = ..., depth_test: bool | str = ...,
             wireframe: bool | str = ..., blend: str | None = ..., depth_write: bool = ...,
             point_size: float | None = ..., time: float = ..., frame: int = ...,
             fps: float = ..., mouse: Sequence[float] = ..., model: np.ndarray | None = ...,
             stats: bool = ...) -> DrawStats | None: ...  # fmt: skip

    def draw(self, effect: Effect, mesh: Mesh, *, mode: str | None = None, instances: int = 1,
             patch_vertices: int | None = None, camera: OrbitCamera | None = None,
             uniforms: Mapping[str, Any] | None = None, cull: bool = False, front_face: str = "ccw", depth_test: bool | str = True,
             wireframe: bool | str = False, blend: str | None = None, depth_write: bool = True,
             point_size: float | None = None, time: float = 0.0,
             frame: int = 0, fps: float = 30.0, mouse: Sequence[float] = (0, 0, 0, 0),
             model: np.ndarray | None = None, stats: bool = False) -> DrawStats | None:  # fmt: skip
        """Draw `mesh` with `effect` (the plan is made once and cached). With `stats`, returns
        the primitives generated and GPU time (DrawStats); without, nothing, and the draw costs
        what moderngl's own does (counting asks the GPU with a query around each draw, which
        on llvmpipe flushes the rasterizer: ~4x a plain draw there)."""
        options = (
            mode,
            patch_vertices,
            cull,
            front_face,
            depth_test,
            wireframe,
            blend,
            depth_write,
            point_size,
        )
        last, ctx = self._last, self.context
        if (last is not None and last[0] is effect and last[1] is mesh and last[2] == options
                and last[4] == ctx._plans_epoch):  # fmt: skip
            plan: DrawPlan = last[3]  # the same draw as last time, no plan dropped since: no lookup
        else:
            plan = self.plan(effect, mesh, mode=mode, patch_vertices=patch_vertices, cull=cull, front_face=front_face,
                             depth_test=depth_test, wireframe=wireframe, blend=blend,
                             depth_write=depth_write, point_size=point_size)  # fmt: skip
            self._last = (effect, mesh, options, plan, ctx._plans_epoch)
        return plan.draw(uniforms, camera=camera, instances=instances, time=time, frame=frame,
                         fps=fps, mouse=mouse, model=model, stats=stats)  # fmt: skip

    _last: tuple[Any, ...] | None = None  # (effect, mesh, options, plan, epoch) of the last draw()

    def overdraw(self, effect: Effect, mesh: Mesh, **draw: Any) -> tuple[np.ndarray, DrawStats]:
        """Fragments rasterized at each pixel by one draw ((H, W) uint32 in GL order) and its
        stats. The effect must come from `gpu.effect(..., overdraw=True)`; the target is not
        cleared (draw into a cleared one to count this draw alone)."""
        from ..source._printf import OVERDRAW

        if OVERDRAW not in effect.uniforms:
            raise InputError(
                f"{effect.source.name}: compile it with gpu.effect(..., overdraw=True) to count fragments"
            )
        with self.context.texture(self.size, "r32ui") as counts:
            effect[OVERDRAW] = counts
            stats = self.draw(effect, mesh, **draw, stats=True)
            self.context.mgl.memory_barrier()
            return counts.read()[..., 0].astype(np.uint32), stats

    def fullscreen(self, effect: Effect, uniforms: Mapping[str, Any] | None = None) -> None:
        """One pass over every pixel: a covering triangle (the effect's vertex shader or glslkit's)."""
        from ._plan import FULLSCREEN

        self.plan(effect, FULLSCREEN, depth_test=False).draw(uniforms)

    def bind_outputs(self, effect: Effect) -> Effect:
        """Match fragment outputs to attachments: by name where the target names them, else by
        location; an output with no attachment, or an attachment no output writes, is an error.
        A target of one attachment named 'gl_FragColor' takes a shader that writes gl_FragColor."""
        names = [n for n, _ in self.spec.color]
        locations = effect.fragment_locations()
        if names == ["gl_FragColor"] and not locations:  # GLSL 1.10 / ES 1.00: draw buffer 0
            names = [""]
        if any(names):
            wanted = {n: i for i, n in enumerate(names) if n}
            for n in wanted:
                if n not in locations:
                    raise InputError(
                        f"{effect.source.name}: attachment '{n}' has no fragment output of that name "
                        f"(outputs: {', '.join(locations) or 'none'})"
                    )
            explicit = {
                n: v.location
                for n, v in effect.declarations["fragment"].outputs.items()
                if v.location is not None
            }
            for n, loc in explicit.items():
                if n in wanted and wanted[n] != loc:
                    raise InputError(
                        f"{effect.source.name}: output '{n}' has layout(location = {loc}) but the target puts "
                        f"'{n}' at attachment {wanted[n]}; drop one of the two"
                    )
            if any(locations.get(n) != i for n, i in wanted.items()):
                effect = effect._with_outputs(wanted)
                locations = effect.fragment_locations()
        active = {n: loc for n, loc in locations.items() if loc >= 0}
        for n, loc in active.items():
            if loc >= len(self.textures):
                more = (
                    f"; save it with --out {n}=PATH"
                    if len(self.textures) == 1 and len(active) > 1
                    else ""
                )
                raise InputError(
                    f"{effect.source.name}: fragment output '{n}' (location {loc}) has no attachment; "
                    f"the target has {len(self.textures)} ({', '.join(f for _, f in self.spec.color)}){more}"
                )
        written = set(active.values())
        for i, (name, fmt) in enumerate(self.spec.color):
            if active and i not in written:
                label = f"'{name}'" if name else str(i)
                raise InputError(
                    f"{effect.source.name}: attachment {label} ({fmt}) receives no fragment output"
                )
        declared = (
            effect.declarations["fragment"].outputs if "fragment" in effect.declarations else {}
        )
        for n, loc in active.items():
            glsl = declared[n].glsl_type if n in declared else "vec4"
            fmt = self.spec.color[loc][1]
            wants = (
                "u"
                if glsl.startswith(("uint", "uvec"))
                else "i"
                if glsl.startswith(("int", "ivec"))
                else "f"
            )
            has = format_kind(fmt)
            if wants != has:  # GL leaves the values undefined: zeros or another type's bits
                fit = {"f": "a float or normalized format (rgba8, rgba16f, rgba32f)", "i": "a signed "
                       "integer format (r32i, rg32i, rgba32i)", "u": "an unsigned integer format (r32ui, "
                       "rg32ui, rgba32ui, rgba8ui)"}[wants]  # fmt: skip
                raise InputError(f"{effect.source.name}: fragment output '{n}' is {glsl}, but its "
                                 f"attachment is {fmt}; give it {fit}")  # fmt: skip
        return effect

    def capture(self, effect: Effect, mesh: Mesh, **kwargs: Any) -> Capture:
        """Transform feedback of the last vertex stage: a Capture of every `out` (see gpu.capture)."""
        from ._capture import capture

        return capture(self, effect, mesh, **kwargs)

    # -- reading ----------------------------------------------------------------
    def read(self, attachment: int | str = 0) -> np.ndarray:
        """Pixels of one attachment (by index or output name), (H, W, C) in GL order:
        `read()[y, x]` is the pixel whose gl_FragCoord.xy is (x + 0.5, y + 0.5), as moderngl
        reads; `picture()` gives them top row first. InputError for an unknown attachment."""
        self._alive()
        self.context._activate()
        if isinstance(attachment, str):
            names = [n for n, _ in self.spec.color]
            if attachment not in names:
                raise InputError(
                    f"no attachment '{attachment}' (attachments: {', '.join(str(n) for n in names)})"
                )
            attachment = names.index(attachment)
        if not 0 <= attachment < len(self.textures):
            raise InputError(f"attachment {attachment}: this target has {len(self.textures)}")
        comps, mdtype, ndtype = FORMATS[self.spec.color[attachment][1]]
        w, h = self.size
        fbo, index = self.fbo, attachment
        if self._resolved:  # resolve the samples of this attachment into its single-sample copy
            gl = self.context.gl
            tex, fbo = self._resolved[attachment]
            gl.glBindFramebuffer(0x8CA8, self.fbo.glo)  # GL_READ_FRAMEBUFFER
            gl.glReadBuffer(0x8CE0 + attachment)  # GL_COLOR_ATTACHMENT0 + i
            gl.glBindFramebuffer(0x8CA9, fbo.glo)  # GL_DRAW_FRAMEBUFFER
            gl.glBlitFramebuffer(
                0, 0, w, h, 0, 0, w, h, 0x4000, 0x2600
            )  # COLOR_BUFFER_BIT, NEAREST
            gl.glBindFramebuffer(0x8D40, 0)
            self.context.state.unknown(fbo=True)
            index = 0
        data = fbo.read(components=comps, attachment=index, alignment=1, dtype=mdtype)
        self.context.check_gl("reading the target")
        return np.frombuffer(data, dtype=ndtype).reshape(h, w, comps).copy()

    def picture(self, attachment: int | str = 0) -> np.ndarray:
        """read(attachment) top row first, as image files and screens hold pictures (rows a
        Vulkan shader drew are top first already: see `top_first`)."""
        data = self.read(attachment)
        return data if self.top_first else flip_rows(data)

    def depth_picture(self) -> np.ndarray:
        """read_depth() top row first, as picture() turns the colour."""
        z = self.read_depth()
        return z if self.top_first else flip_rows(z)

    def rows_from(self, top: bool) -> None:
        """Say where the rows of what is drawn next begin (True: the top, as a Vulkan shader
        draws), for this target and the textures it draws into."""
        self.top_first = top
        for t in [*self.attachments, *([self._depth_texture] if self._depth_texture else [])]:
            t.top_first = top

    def _repr_png_(self) -> bytes:
        """A notebook shows the first attachment as a picture (floats stretched, images.display)."""
        from ..images import notebook_png

        return notebook_png(self.picture(0), str(self.spec.color[0][0]))

    def read_depth(self) -> np.ndarray:
        """Depth in [0, 1], (H, W) float32 in GL order (row 0 is y = 0). InputError without a
        depth attachment or on a multisampled target."""
        self._alive()
        if self.depth is None:
            raise InputError("this target has no depth attachment")
        if self.spec.samples:
            raise InputError(
                "the depth of a multisampled target cannot be read; render with samples=0 for depth"
            )
        self.context._activate()
        w, h = self.size
        data = self.depth.read(alignment=1)
        return np.frombuffer(data, dtype=np.float32).reshape(h, w).copy()

    def _free(self) -> None:
        self._last = None
        self.context._forget_target(self)
        self.fbo.release()
        for tex, fbo in self._resolved:
            fbo.release()
            tex.release()
        if self._owns:
            for t in self.textures:
                t.release()
        if self.depth is not None and self._owns_depth:
            self.depth.release()
