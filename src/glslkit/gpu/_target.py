"""Offscreen render targets and the draw call: mesh + effect -> pixels and counts."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from ..errors import InputError, UniformError
from ..geometry import Mesh, OrbitCamera
from ._bind import MODES, assembled_primitive, match_attributes
from ._query import DrawStats, Queries

if TYPE_CHECKING:
    from ._context import Context
    from ._program import Effect

# name -> (components, moderngl dtype, numpy dtype)
FORMATS: dict[str, tuple[int, str, str]] = {
    "r8": (1, "f1", "u1"), "rg8": (2, "f1", "u1"), "rgb8": (3, "f1", "u1"), "rgba8": (4, "f1", "u1"),
    "r16f": (1, "f2", "f2"), "rg16f": (2, "f2", "f2"), "rgb16f": (3, "f2", "f2"), "rgba16f": (4, "f2", "f2"),
    "r32f": (1, "f4", "f4"), "rg32f": (2, "f4", "f4"), "rgb32f": (3, "f4", "f4"), "rgba32f": (4, "f4", "f4"),
    "r8ui": (1, "u1", "u1"), "rgba8ui": (4, "u1", "u1"), "r32ui": (1, "u4", "u4"), "rg32ui": (2, "u4", "u4"),
    "rgba32ui": (4, "u4", "u4"), "r32i": (1, "i4", "i4"), "rgba32i": (4, "i4", "i4"),
    "r16ui": (1, "u2", "u2"), "rgba16ui": (4, "u2", "u2"),
}  # fmt: skip

MATRIX_CONVENTIONS = ("projMatrix", "modelviewMatrix", "normalMatrix", "mvp")
CONVENTIONS = (*MATRIX_CONVENTIONS, "time", "resolution", "frame")


@dataclass(frozen=True)
class TargetSpec:
    """What a target holds: size, named color attachments, depth, samples."""

    size: tuple[int, int]
    color: tuple[tuple[str | None, str], ...]  # (output name or None, format)
    depth: bool = True
    samples: int = 0

    @classmethod
    def make(
        cls,
        size: tuple[int, int],
        color: Sequence[str | tuple[str, str]],
        depth: bool,
        samples: int,
    ) -> TargetSpec:
        w, h = (int(size[0]), int(size[1]))
        if w < 1 or h < 1:
            raise InputError(f"target size {w}x{h}: both sides must be at least 1")
        pairs: list[tuple[str | None, str]] = []
        for c in color:
            name, fmt = (None, c) if isinstance(c, str) else (c[0], c[1])
            if fmt not in FORMATS:
                raise InputError(f"unknown color format {fmt!r}; use one of {', '.join(FORMATS)}")
            pairs.append((name, fmt))
        return cls((w, h), tuple(pairs), depth, samples)


class Target:
    """A framebuffer with color attachments (and depth) that effects draw into."""

    def __init__(self, context: Context, spec: TargetSpec, textures: Sequence[Any] | None = None):
        self.context = context
        self.spec = spec
        mgl = context.mgl
        if textures is not None:  # draw into existing Textures (ping-pong passes)
            self.textures = [t.tex for t in textures]
            self.depth = None
            self.fbo = mgl.framebuffer(self.textures)
            self._owns = False
            self._resolved = []
            self._key = context._track("Target", f"{spec.size[0]}x{spec.size[1]} (textures)", self)
            return
        self._owns = True
        if spec.samples:
            limit = context.caps.limits.get("GL_MAX_SAMPLES", 4)
            if spec.samples > limit:
                raise InputError(f"{spec.samples} samples; this driver allows at most {limit}")
        limit = context.caps.limits.get("GL_MAX_COLOR_ATTACHMENTS", 8)
        if len(spec.color) > limit:
            raise InputError(f"{len(spec.color)} color attachments; this driver allows {limit}")
        self.textures = [
            mgl.texture(spec.size, FORMATS[fmt][0], dtype=FORMATS[fmt][1], samples=spec.samples)
            for _, fmt in spec.color
        ]
        self.depth = mgl.depth_texture(spec.size, samples=spec.samples) if spec.depth else None
        self.fbo = mgl.framebuffer(self.textures, self.depth)
        self.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)  # new GL storage is undefined; start clean
        self._resolved: list[
            Any
        ] = []  # single-sample copies of a multisampled target, per attachment
        if spec.samples:
            for _, fmt in spec.color:
                tex = mgl.texture(spec.size, FORMATS[fmt][0], dtype=FORMATS[fmt][1])
                self._resolved.append((tex, mgl.framebuffer([tex])))
        context._scratch.use()
        self._key = context._track("Target", f"{spec.size[0]}x{spec.size[1]}", self)

    @property
    def size(self) -> tuple[int, int]:
        return self.spec.size

    @property
    def aspect(self) -> float:
        return self.spec.size[0] / self.spec.size[1]

    def clear(self, color: Sequence[float] = (0.0, 0.0, 0.0, 1.0), depth: float = 1.0) -> None:
        self.context.activate()
        self.fbo.clear(*color, depth=depth)

    # -- drawing ----------------------------------------------------------------
    def draw(
        self,
        effect: Effect,
        mesh: Mesh,
        *,
        mode: str | None = None,
        instances: int = 1,
        patch_vertices: int | None = None,
        camera: OrbitCamera | None = None,
        uniforms: Mapping[str, Any] | None = None,
        cull: bool = False,
        depth_test: bool = True,
        wireframe: bool = False,
    ) -> DrawStats:
        """Draw `mesh` with `effect`; returns the primitives generated and GPU time."""
        mode, pv = self.prepare(effect, mesh, mode, instances, patch_vertices, uniforms)
        filled = self.conventions(effect, mesh, camera)
        try:
            return self._submit(effect, mesh, mode, pv, instances, cull, depth_test, wireframe)
        finally:
            for name in filled:
                effect.values.pop(name, None)

    def prepare(
        self,
        effect: Effect,
        mesh: Mesh,
        mode: str | None,
        instances: int,
        patch_vertices: int | None,
        uniforms: Mapping[str, Any] | None,
    ) -> tuple[str, int | None]:
        """Validate a draw before anything is submitted: (draw mode, vertices per patch)."""
        self.context.activate()
        if effect.is_compute:
            raise InputError(
                f"{effect.source.name} is a compute shader; run it with dispatch, not draw"
            )
        if uniforms:
            effect.set(uniforms)
        mode = self._resolve_mode(effect, mesh, mode)
        pv = self._resolve_patch(effect, mesh, mode, patch_vertices)
        self._check_geometry_input(effect, mode)
        if instances < 1:
            raise InputError(f"instances must be at least 1, got {instances}")
        return mode, pv

    def conventions(self, effect: Effect, mesh: Mesh, camera: OrbitCamera | None) -> list[str]:
        """Fill the conventional uniforms the effect declares and the user left unset."""
        filled = self._fill_conventions(effect, mesh, camera)
        self._check_unset(effect)
        effect.use_blocks()
        return filled

    def _resolve_mode(self, effect: Effect, mesh: Mesh, mode: str | None) -> str:
        if mode is None:
            mode = "patches" if effect.has_tessellation else mesh.primitive
            if mode == "patches" and not effect.has_tessellation:
                mode = {1: "points", 2: "lines", 3: "triangles"}.get(mesh.patch_size, "points")
        if mode not in MODES:
            raise InputError(f"unknown draw mode {mode!r}; use one of {', '.join(MODES)}")
        if effect.has_tessellation and mode != "patches":
            raise InputError(
                f"{effect.source.name} has tessellation stages, which only take patches; "
                f"draw with mode 'patches', not {mode!r}"
            )
        if mode == "patches" and not effect.has_tessellation:
            raise InputError(
                f"mode 'patches' needs tessellation stages (-- TessControl / -- TessEval) "
                f"and {effect.source.name} has none"
            )
        return mode

    def _resolve_patch(
        self, effect: Effect, mesh: Mesh, mode: str, explicit: int | None
    ) -> int | None:
        if mode != "patches":
            return None
        tcs = effect.tcs_vertices()
        if explicit is not None:
            pv = explicit
        elif mesh.primitive == "patches" and tcs is not None and tcs != mesh.patch_size:
            raise InputError(
                f"mesh '{mesh.name}' has patches of {mesh.patch_size} control points, but the "
                f"tessellation control shader declares layout(vertices = {tcs}) out; "
                f"pass patch_vertices (--patch-vertices {mesh.patch_size}) to draw it anyway"
            )
        else:
            pv = tcs or mesh.patch_size
        limit = self.context.caps.limits.get("GL_MAX_PATCH_VERTICES", 32)
        if not 1 <= pv <= limit:
            raise InputError(f"patch vertices {pv}: this driver takes 1..{limit}")
        if mesh.element_count % pv:
            raise InputError(
                f"mesh '{mesh.name}' has {mesh.element_count} {'indices' if mesh.indices is not None else 'vertices'}, "
                f"not a multiple of {pv} vertices per patch ({mesh.element_count % pv} left over)"
            )
        return pv

    def _check_geometry_input(self, effect: Effect, mode: str) -> None:
        wants = effect.geometry_input()
        if wants is None:
            return
        if effect.has_tessellation:
            prim = effect.tess_primitive()
            gets = (
                "points"
                if effect.tess_point_mode()
                else {"isolines": "lines"}.get(prim or "", "triangles")
            )
            origin = f"the tessellator's {prim or 'triangles'} output"
        else:
            gets = assembled_primitive(mode)
            origin = f"draw mode '{mode}'"
        if gets != wants:
            raise InputError(
                f"{effect.source.name}: the geometry shader takes layout({wants}) in, but {origin} "
                f"gives it {gets}"
            )

    def _fill_conventions(
        self, effect: Effect, mesh: Mesh, camera: OrbitCamera | None
    ) -> list[str]:
        wanted = [n for n in CONVENTIONS if n in effect.uniforms and n not in effect.values]
        if not wanted:
            return []
        values: dict[str, Any] = {"time": 0.0, "frame": 0, "resolution": self.size}
        if any(n in MATRIX_CONVENTIONS for n in wanted):
            if mesh.name == "fullscreen" and camera is None:
                values.update({n: np.eye(4) for n in MATRIX_CONVENTIONS})
            else:
                cam = camera or OrbitCamera.framing(*mesh.bounding_sphere())
                values.update(cam.uniforms(self.aspect))
        for name in wanted:
            info = effect.uniforms[name]
            value = values[name]
            if info.type.is_matrix:
                value = _fit_matrix(
                    np.asarray(value, dtype=np.float64), info.type.rows, info.type.columns
                )
            effect[name] = value
        return wanted

    def _check_unset(self, effect: Effect) -> None:
        unset = [u for u in effect.unset_uniforms() if u.type.base not in ("sampler", "image")]
        if unset:
            listed = ", ".join(f"{u.type.name} {u.name}" for u in unset)
            first = unset[0].name
            raise UniformError(
                f"{effect.source.name}: uniform{'s' * (len(unset) > 1)} not set: {listed}. "
                f"Set {'them' if len(unset) > 1 else 'it'} (--set {first}=VALUE, or fx['{first}'] = ...) "
                "or give a default in the shader (uniform float x = 1.0;)"
            )

    def _submit(
        self,
        effect: Effect,
        mesh: Mesh,
        mode: str,
        pv: int | None,
        instances: int,
        cull: bool,
        depth_test: bool,
        wireframe: bool,
    ) -> DrawStats:
        mgl = self.context.mgl
        effect = self.bind_outputs(effect)
        if wireframe and effect.has_tessellation and self.context.caps.is_software:
            effect = effect.wireframe_twin()  # see Effect.wireframe_twin: an llvmpipe heap bug
        vao, buffers = self.vertex_array(effect, mesh)
        previous_pv = mgl.patch_vertices
        try:
            self.fbo.use()
            flags = (moderngl.DEPTH_TEST if depth_test and self.depth is not None else 0) | (
                moderngl.CULL_FACE if cull else 0
            )
            mgl.enable_only(flags)
            if pv is not None:
                mgl.patch_vertices = pv
            mgl.wireframe = wireframe
            with Queries(self.context.gl) as q:
                vao.render(
                    getattr(moderngl, mode.upper()),
                    vertices=mesh.element_count,
                    instances=instances,
                )
        finally:
            mgl.patch_vertices = previous_pv
            mgl.wireframe = False
            vao.release()
            for b in buffers:
                b.release()
            self.context._scratch.use()
        return DrawStats(q.primitives, q.elapsed_ns, mode, mesh.element_count, instances, pv)

    def bind_outputs(self, effect: Effect) -> Effect:
        """Match fragment outputs to attachments: by name where the target names them, else by
        location; an output with no attachment, or an attachment no output writes, is an error."""
        names = [n for n, _ in self.spec.color]
        locations = effect.fragment_locations()
        if any(names):
            wanted = {n: i for i, n in enumerate(names) if n}
            for n in wanted:
                if n not in locations:
                    raise InputError(
                        f"{effect.source.name}: attachment '{n}' has no fragment output of that name "
                        f"(outputs: {', '.join(locations) or 'none'})"
                    )
            explicit = {
                n: loc
                for n, (_t, loc) in effect.declarations["fragment"].outputs.items()
                if loc is not None
            }
            for n, loc in explicit.items():
                if n in wanted and wanted[n] != loc:
                    raise InputError(
                        f"{effect.source.name}: output '{n}' has layout(location = {loc}) but the target puts "
                        f"'{n}' at attachment {wanted[n]}; drop one of the two"
                    )
            if any(locations.get(n) != i for n, i in wanted.items()):
                effect = effect.with_outputs(wanted)
                locations = effect.fragment_locations()
        active = {n: loc for n, loc in locations.items() if loc >= 0}
        for n, loc in active.items():
            if loc >= len(self.textures):
                raise InputError(
                    f"{effect.source.name}: fragment output '{n}' (location {loc}) has no attachment; "
                    f"the target has {len(self.textures)} ({', '.join(f for _, f in self.spec.color)})"
                )
        written = set(active.values())
        for i, (name, fmt) in enumerate(self.spec.color):
            if active and i not in written:
                label = f"'{name}'" if name else str(i)
                raise InputError(
                    f"{effect.source.name}: attachment {label} ({fmt}) receives no fragment output"
                )
        return effect

    def fullscreen(self, effect: Effect) -> None:
        """One pass over every pixel: the vertex shader makes a covering triangle from gl_VertexID."""
        self.context.activate()
        vao = effect.fullscreen_vao()
        effect.use_blocks()
        self.fbo.use()
        self.context.mgl.enable_only(0)
        vao.render(moderngl.TRIANGLES, vertices=3)
        self.context._scratch.use()

    def vertex_array(
        self, effect: Effect, mesh: Mesh
    ) -> tuple[moderngl.VertexArray, list[moderngl.Buffer]]:
        """A VAO feeding the effect's active inputs from the mesh; the caller releases both."""
        mgl = self.context.mgl
        explicit = {
            n
            for d in effect.declarations.values()
            for n, (_, loc) in d.inputs.items()
            if loc is not None
        }
        binding = match_attributes(
            {n: (a.location, True) for n, a in effect.attributes.items()},
            mesh,
            explicit,
            effect.source.name,
        )
        buffers = []
        content = []
        for name, key in binding.items():
            data = mesh.attributes[key]
            info = effect.attributes[name]
            if info.type.base not in ("float", "unknown"):
                raise InputError(
                    f"vertex input '{name}' is {info.type.name}; mesh attributes are floats"
                )
            buf = mgl.buffer(np.ascontiguousarray(data, dtype=np.float32).tobytes())
            buffers.append(buf)
            content.append((buf, f"{data.shape[1]}f", name))
        ibo = None
        if mesh.indices is not None:
            ibo = mgl.buffer(np.ascontiguousarray(mesh.indices, dtype=np.uint32).tobytes())
            buffers.append(ibo)
        vao = mgl.vertex_array(effect.program, content, index_buffer=ibo, index_element_size=4)
        return vao, buffers

    def capture(self, effect: Effect, mesh: Mesh, **kwargs: Any) -> Any:
        """Transform feedback of the last vertex stage: a Capture of every `out` (see gpu.capture)."""
        from ._capture import capture

        return capture(self, effect, mesh, **kwargs)

    # -- reading ----------------------------------------------------------------
    def read(self, attachment: int = 0) -> np.ndarray:
        """Pixels of one attachment, (H, W, C), top row first, in the attachment's dtype."""
        self.context.activate()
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
            self.context._scratch.use()
            index = 0
        data = fbo.read(components=comps, attachment=index, alignment=1, dtype=mdtype)
        return np.frombuffer(data, dtype=ndtype).reshape(h, w, comps)[::-1].copy()

    def read_depth(self) -> np.ndarray:
        """Depth in [0, 1], (H, W) float32, top row first."""
        if self.depth is None:
            raise InputError("this target has no depth attachment")
        if self.spec.samples:
            raise InputError(
                "the depth of a multisampled target cannot be read; render with samples=0 for depth"
            )
        w, h = self.size
        data = self.depth.read(alignment=1)
        return np.frombuffer(data, dtype=np.float32).reshape(h, w)[::-1].copy()

    def release(self) -> None:
        if self.fbo is None:
            return
        self.fbo.release()
        for tex, fbo in self._resolved:
            fbo.release()
            tex.release()
        if self._owns:
            for t in self.textures:
                t.release()
        if self.depth is not None:
            self.depth.release()
        self.fbo = None  # type: ignore[assignment]
        self.context._untrack(self._key)

    def __enter__(self) -> Target:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _fit_matrix(m: np.ndarray, rows: int, cols: int) -> np.ndarray:
    out = np.eye(max(rows, cols, *m.shape))[:rows, :cols]
    r, c = min(rows, m.shape[0]), min(cols, m.shape[1])
    out[:r, :c] = m[:r, :c]
    return out


def projected_radius_px(camera: OrbitCamera, radius: float, height: int) -> float:
    """Pixels from the image centre to the silhouette of a sphere at the camera's target."""
    r = camera.silhouette_radius(radius)
    return r * height / 2 if math.isfinite(r) else math.inf
