"""The draw plan: everything a draw needs, resolved and checked once per (effect, mesh, target).

Making a plan decides the draw mode and patch size, checks the geometry shader's input
against what reaches it, binds fragment outputs to attachments, matches vertex inputs to the
mesh's GPU-resident buffers (one VAO, cached), and finds which uniforms glslkit fills by
convention (camera matrices, time, resolution, Shadertoy's inputs). `DrawPlan.draw()` then
only writes what changed and submits: per-draw values are an overlay, never written into the
effect's own values.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from .. import geometry
from ..errors import GlslkitWarning, InputError, LayoutError, UniformError
from ..geometry import Mesh, OrbitCamera
from ..geometry._conventions import FrameInputs, fit, role_of, role_types, role_value
from ..glsltypes import GLSL_TYPES
from ._bind import MODES, assembled_primitive, match_attributes
from ._context import Context
from ._query import DrawStats
from ._state import DEFAULT_RASTER

if TYPE_CHECKING:
    from ._program import Effect
    from ._target import Target

MODE_ENUMS = {
    "points": 0, "lines": 1, "line_loop": 2, "line_strip": 3, "triangles": 4, "triangle_strip": 5,
    "triangle_fan": 6, "lines_adjacency": 10, "line_strip_adjacency": 11, "triangles_adjacency": 12,
    "triangle_strip_adjacency": 13, "patches": 14,
}  # fmt: skip
GL_INT_MAX = 2**31 - 1  # GLint/GLsizei: a count past it wraps round (instances, sizes)

BLENDS = {
    None: None,
    "add": (moderngl.ONE, moderngl.ONE),
    "alpha": (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA),
    "premultiplied": (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA),
    "multiply": (moderngl.DST_COLOR, moderngl.ZERO),
}
# --depth-test's names and moderngl's spellings of glDepthFunc
DEPTH_FUNCTIONS = {"less": "<", "lequal": "<=", "equal": "==", "gequal": ">=", "greater": ">",
                   "notequal": "!=", "never": "0", "always": "1"}  # fmt: skip


def depth_function(test: bool | str) -> str | None:
    """moderngl's depth function for a depth test: True is 'less', False or 'off' none; the
    names of DEPTH_FUNCTIONS or their symbols ('<='). InputError for anything else."""
    if test is True or test is False:
        return "<" if test else None
    key = str(test).strip().lower()
    if key in ("off", "none", "false", "no"):
        return None
    if key in ("on", "true", "yes"):
        return "<"
    if key in DEPTH_FUNCTIONS:
        return DEPTH_FUNCTIONS[key]
    if key in DEPTH_FUNCTIONS.values():
        return key
    raise InputError(f"depth test {test!r}: use off or one of {', '.join(DEPTH_FUNCTIONS)}")


FULLSCREEN = geometry.fullscreen()  # kept alive here, so it stays resident


def _es_or_110(version: str) -> bool:
    """GLSL ES, or desktop GLSL 1.10: no `uniform float x = 1.0;` initializers."""
    from ..source._effect import is_es

    return is_es(version) or version.split()[:1] == ["110"]


class DrawPlan:
    """A validated draw of one effect and mesh into one target; `draw()` submits it."""

    def __init__(self, target: Target, effect: Effect, mesh: Mesh, *, mode: str | None = None,
                 patch_vertices: int | None = None, cull: bool = False, front_face: str = "ccw",
                 depth_test: bool | str = True, wireframe: bool | str = False,
                 varyings: Sequence[str] | None = None, blend: str | None = None,
                 depth_write: bool = True, point_size: float | None = None):  # fmt: skip
        effect._alive()
        if front_face not in ("ccw", "cw"):
            raise InputError(f"front_face {front_face!r}: 'ccw' or 'cw'")
        self.clockwise = front_face == "cw"
        """@private internal"""
        if wireframe not in (False, True, "overlay"):
            raise InputError(f"wireframe {wireframe!r}: True, False or 'overlay'")
        target._alive()
        self.target = target
        self.context = ctx = target.context
        self.user = effect
        """@private internal"""
        self.notes: list[str] = []
        if effect.is_compute:
            raise InputError(
                f"{effect.source.name} is a compute shader; run it with dispatch, not draw"
            )
        if blend not in BLENDS:
            raise InputError(f"blend {blend!r}: use one of {', '.join(b for b in BLENDS if b)}")
        func = depth_function(depth_test)
        if point_size is not None and not (0 < point_size <= 1024):
            raise InputError(
                f"point size {point_size}: give pixels, more than 0 (and at most 1024)"
            )
        self.mesh = ctx._resident(mesh)
        self.mode = self._resolve_mode(effect, mesh, mode)
        self.patch_vertices = self._resolve_patch(effect, mesh, self.mode, patch_vertices)
        self._check_geometry_input(effect, self.mode)
        self.mode_enum = MODE_ENUMS[self.mode]
        """@private internal"""
        overlay = wireframe == "overlay"  # the lines in glslkit's one colour, not the effect's
        program = effect._wire() if overlay else target.bind_outputs(effect)
        if varyings is not None:
            program = (
                program._twin(varyings=varyings)
                if list(program.varyings) != list(varyings)
                else program
            )
        if wireframe is True and effect.has_tessellation and ctx.caps.is_software:
            program = program._twin(
                tag="wireframe"
            )  # llvmpipe (Mesa 22.3) corrupts its heap when one tessellation program is drawn with LINE after FILL: a program kept for line mode alone is stable
        self.effect = program
        binding, notes = match_attributes(
            {n: a.location for n, a in program.attributes.items()}, mesh, effect.source.name
        )
        self.notes += notes
        self.binding = binding
        """@private internal"""
        # points of an indexed mesh: each vertex once, not once per index
        self.indexed = self.mesh.indexed and not (
            self.mode == "points" and mesh.primitive != "points"
        )
        """@private internal"""
        self.count = self.mesh.element_count if self.indexed else self.mesh.vertex_count
        """@private internal"""
        self.vao = self.mesh.vao(program, binding) if self.indexed or not self.mesh.indexed else (
            self._unindexed_vao(program, binding))  # fmt: skip
        """@private internal"""
        self.max_instances = self.mesh.instances_available(binding)
        self._render = self.vao.mglo.render
        self.flags = (
            (moderngl.DEPTH_TEST if func is not None and target.depth is not None else 0)
            | (moderngl.CULL_FACE if cull else 0)
            | (moderngl.BLEND if blend else 0)
            | (moderngl.PROGRAM_POINT_SIZE if program.writes_point_size else 0)
        )
        """@private internal"""
        self.raster = (func or "<", bool(depth_write), float(point_size or 1.0))
        if self.raster == DEFAULT_RASTER:
            self.raster = DEFAULT_RASTER  # the shared tuple: state compares by identity first
        """@private internal"""
        self.blend = BLENDS[blend]
        """@private internal"""
        self.wireframe = bool(wireframe)
        self.flat = mesh is FULLSCREEN or mesh.name == "fullscreen"
        """@private internal"""
        self.camera = OrbitCamera.framing(*self.mesh.bounding_sphere)
        self.conventions, self.required = self._conventions(program)
        self._checked = -1
        self._fast = False
        self._epoch = -1
        self._fbo = target.fbo
        self._simple = not (self.conventions or program.blocks or program.counters or program is not effect
                            or self.patch_vertices is not None or self.blend is not None
                            or self.raster is not DEFAULT_RASTER)  # fmt: skip
        self._overlay_key: tuple[Any, ...] | None = None
        self._overlay_bytes: dict[str, bytes] = {}
        self._warn_unset_samplers(program)

    # -- resolving ------------------------------------------------------------
    def _resolve_mode(self, effect: Effect, mesh: Mesh, mode: str | None) -> str:
        if mode is None:
            mode = "patches" if effect.has_tessellation else mesh.primitive
            if mode == "patches" and not effect.has_tessellation:
                mode = {2: "lines", 3: "triangles"}.get(mesh.patch_size, "")
                if not mode:
                    quads = (", or geometry.quads_as_triangles(mesh) for its quads as two "
                             "triangles each" if mesh.patch_size == 4 else "")  # fmt: skip
                    raise InputError(
                        f"mesh '{mesh.name}' holds patches of {mesh.patch_size} control points and "
                        f"{effect.source.name} has no tessellation stages to make surfaces of them: "
                        "draw a triangle mesh (sphere, cube, plane, a mesh file), mode 'points' to "
                        f"see the control points{quads}"
                    )
            wants = effect.declarations.geometry_input()
            if (
                wants == "points"
                and not effect.has_tessellation
                and assembled_primitive(mode) != "points"
            ):
                mode = "points"  # a geometry shader of points (sprites, billboards): the vertices
                self.notes.append(f"{effect.source.name}: the geometry shader takes points: the "
                                  f"mesh's vertices drawn as points (give a mode to change it)")  # fmt: skip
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
        tcs = effect.declarations.tcs_vertices()
        if explicit is not None:
            pv = explicit
        elif mesh.primitive == "patches" and tcs is not None and tcs != mesh.patch_size:
            raise InputError(
                f"mesh '{mesh.name}' has patches of {mesh.patch_size} control points, but the "
                f"tessellation control shader declares layout(vertices = {tcs}) out; "
                f"pass patch_vertices (--patch-vertices {mesh.patch_size}) to draw it anyway"
            )
        else:
            pv = mesh.patch_size if mesh.primitive == "patches" or tcs is None else tcs
            if (
                mesh.primitive != "patches"
                and tcs is not None
                and tcs != {"triangles": 3, "lines": 2}.get(mesh.primitive)
            ):
                self.notes.append(f"mesh '{mesh.name}' holds {mesh.primitive}; drawn as patches of "
                                  f"{pv} vertices, as the control shader's layout(vertices = {tcs}) "
                                  "says (--patch-vertices to choose another)")  # fmt: skip
        limit = self.context.caps.limit("GL_MAX_PATCH_VERTICES")
        if not 1 <= pv <= limit:
            raise InputError(
                f"patch vertices {pv}: this driver takes 1..{limit} (GL_MAX_PATCH_VERTICES)"
            )
        if mesh.element_count % pv:
            raise InputError(
                f"mesh '{mesh.name}' has {mesh.element_count} "
                f"{'indices' if mesh.indices is not None else 'vertices'}, not a multiple of "
                f"{pv} vertices per patch ({mesh.element_count % pv} left over)"
            )
        return pv

    def _check_geometry_input(self, effect: Effect, mode: str) -> None:
        wants = effect.declarations.geometry_input()
        if wants is None:
            return
        if effect.has_tessellation:
            prim = effect.declarations.tess_primitive()
            gets = (
                "points"
                if effect.declarations.tess_point_mode()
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
                + ("" if effect.has_tessellation else f"; draw with --mode {wants}")  # fmt: skip
            )
        limit = self.context.caps.limit("GL_MAX_GEOMETRY_OUTPUT_VERTICES")
        declared = effect.declarations["geometry"].layout_out("max_vertices")
        if declared and declared.isdigit() and int(declared) > limit:
            raise InputError(
                f"{effect.source.name}: the geometry shader declares max_vertices = {declared}; "
                f"this driver allows {limit} (GL_MAX_GEOMETRY_OUTPUT_VERTICES)"
            )

    def _unindexed_vao(self, program: Effect, binding: dict[str, str]) -> moderngl.VertexArray:
        key = (id(program), program.program.glo, tuple(sorted(binding.items())), "unindexed")
        vao = self.mesh.vaos.get(key)
        if vao is None:
            ibo, self.mesh.ibo = self.mesh.ibo, None
            try:
                vao = self.mesh.vao(program, binding)
            finally:
                self.mesh.ibo = ibo
            self.mesh.vaos.pop(next(k for k, v in self.mesh.vaos.items() if v is vao))
            self.mesh.vaos[key] = vao
        return vao

    def _conventions(self, fx: Effect) -> tuple[list[tuple[str, str, Any]], tuple[str, ...]]:
        """(uniform, role, uniform object) filled by convention; names that need a value."""
        conventions, required = [], []
        for name, info in fx.uniforms.items():
            if info.type.base in ("sampler", "image"):
                continue
            bound = fx.bindings.get(name)
            if bound is not None:
                _check_role_type(fx, name, bound, info.type.name)
            role = bound or role_of(name, info.type.name) or _size_of(fx, name, info)
            if role is not None:
                conventions.append((name, role, info))
            elif not fx.declarations.has_initializer(name):
                required.append(name)
        return conventions, tuple(required)

    def _warn_unset_samplers(self, fx: Effect) -> None:
        samplers = [n for n, u in fx.uniforms.items() if u.type.base == "sampler"]
        unset = [n for n in self.user.unbound_samplers(samplers) if n.split("[")[0] in fx.uniforms]
        if unset:
            warnings.warn(
                f"{fx.source.name}: sampler{'s' * (len(unset) > 1)} {', '.join(unset)} "
                f"ha{'ve' if len(unset) > 1 else 's'} no texture: {'each reads' if len(unset) > 1 else 'it reads'} "
                f"whatever its texture unit holds from earlier draws (zeros if nothing); bind one with "
                f"--texture {unset[0]}=IMAGE (or fx['{unset[0]}'] = texture)",
                _SamplerWarning,
                stacklevel=_user_level(),
            )

    # -- drawing ----------------------------------------------------------------
    def check(self, *, rasterized: bool = True) -> None:
        """Every uniform without a convention or a default has a value (for a capture, which
        discards the rasterizer, only those the vertex-processing stages read)."""
        fx = self.user
        if rasterized and self._checked == fx.keys_version:
            return
        missing = [n for n in self.required if n not in fx.values]
        if not rasterized:
            missing = [n for n in missing if fx.declarations.uniform_stages(n) != {"fragment"}
                       and n not in fx.fragment_only]  # fmt: skip

        if missing:
            infos = [fx.uniforms[n] for n in missing]
            listed = ", ".join(f"{u.type.name} {u.name}" for u in infos)
            first = missing[0]
            them = "them" if len(missing) > 1 else "it"
            # GLSL ES has no uniform initializers; desktop GLSL from 1.20 does
            default = "" if _es_or_110(fx.source.version) else (
                ", or a default in the shader (uniform float x = 1.0;)")  # fmt: skip
            path, line = fx.declarations.declared_at(first)
            raise UniformError(
                f"uniform{'s' * (len(missing) > 1)} not set: {listed}. "
                f"Set {them} (--set {first}=VALUE, or fx['{first}'] = ...)"
                f"{',' if default else ' or'} give {them} a meaning "
                f"(--bind {first}=mvp|model|time|...){default}",
                path=path or fx.source.name,
                line=line,
            )
        if rasterized:
            self._checked = fx.keys_version

    def inputs(self, camera: OrbitCamera | None = None, *, time: float = 0.0, frame: int = 0,
               fps: float = 30.0, mouse: Sequence[float] = (0, 0, 0, 0),
               model: np.ndarray | None = None) -> FrameInputs:  # fmt: skip
        """internal (draw() and capture call it): what the conventional uniforms of one draw are
        computed from: `camera` (default: the plan's framing of the mesh), the target's size in
        pixels, `time` in seconds, `frame`, `fps`, `mouse` (iMouse, pixels) and `model` (4x4
        object to world, math convention; None: identity)."""
        sizes = tuple(
            self.effect.textures[f"iChannel{i}"][0].size
            if f"iChannel{i}" in self.effect.textures
            else (0, 0)
            for i in range(4)
        )
        return FrameInputs(camera or self.camera, self.target.size, time, frame, fps, model,
                           tuple(mouse), sizes, flat=self.flat and camera is None)  # type: ignore[arg-type]  # fmt: skip

    def _apply_overlay(self, fx: Effect, inputs: FrameInputs) -> None:
        key = (inputs.camera, inputs.size, inputs.time, inputs.frame, inputs.fps, inputs.mouse,
               None if inputs.model is None else inputs.model.tobytes(), inputs.flat,
               inputs.channel_sizes)  # fmt: skip
        if key != self._overlay_key:
            self._overlay_bytes = {}
            self._overlay_key = key
        values = self.user.values
        for name, role, info in self.conventions:
            if name in values:
                continue
            if role.startswith(SIZE_OF):  # a texture's size: whatever is bound at this draw
                bound = self.user.textures.get(role.removeprefix(SIZE_OF))
                w, h = bound[0].size if bound is not None else (0, 0)
                v = np.array([w, h, 1.0, 1.0][: info.type.components], np.float32)
                size = (v.astype(np.int32) if info.type.base == "int" else v).tobytes()
                if fx._overlay.get(name) != size:
                    fx.program[name].write(size)
                    fx._overlay[name] = size
                continue
            data = self._overlay_bytes.get(name)
            if data is None:
                t = info.type
                v = fit(role_value(role, inputs), t.name, t.rows, t.columns, t.components)
                if info.array_length > 1:
                    v = np.resize(
                        np.asarray(role_value(role, inputs)).reshape(-1),
                        t.components * info.array_length,
                    )
                if t.is_matrix:
                    v = v.T  # column-major
                dtype = {
                    "int": np.int32,
                    "uint": np.uint32,
                    "bool": np.int32,
                    "double": np.float64,
                }.get(t.base, np.float32)
                data = np.ascontiguousarray(v, dtype=dtype).tobytes()
                self._overlay_bytes[name] = data
            if fx._overlay.get(name) is not data:
                fx.program[name].write(data)
                fx._overlay[name] = data

    def draw(self, uniforms: Mapping[str, Any] | None = None, *, camera: OrbitCamera | None = None,
             instances: int = 1, time: float = 0.0, frame: int = 0, fps: float = 30.0,
             mouse: Sequence[float] = (0, 0, 0, 0), model: np.ndarray | None = None,
             stats: bool = False) -> DrawStats | None:  # fmt: skip
        """Submit the draw; with `stats` the primitives generated and GPU time (a sync point)."""
        ctx = self.context
        fx = self.user
        if uniforms:
            fx.set(uniforms)
        # The common case - same context, nothing to fill or bind, the state as this plan left
        # it, no new uniform since the last check - is a few comparisons and moderngl's render
        if (
            self._fast
            and instances == 1
            and not stats
            and ctx.state.token is self
            and self._epoch == fx._epoch
            and Context._current is ctx
        ):
            self._render(self.mode_enum, self.count, 0, -1)
            return None
        return self._draw(None, camera, instances, time, frame, fps, mouse, model, stats)

    def _draw(self, uniforms: Mapping[str, Any] | None, camera: OrbitCamera | None, instances: int,
              time: float, frame: int, fps: float, mouse: Sequence[float], model: np.ndarray | None,
              stats: bool) -> DrawStats | None:  # fmt: skip
        ctx = self.context
        if Context._current is not ctx:
            ctx._activate()
        fx = self.user
        if fx._released or self.target._released:
            self.target._alive()
            fx._alive()
        if uniforms:
            fx.set(uniforms)
        program = self.effect
        if program is not fx and program._synced != fx.version:
            fx._share_state(program)
        if self._checked != fx.keys_version:
            self.check()
        if instances != 1:
            if not 1 <= instances <= GL_INT_MAX:
                raise InputError(f"instances must be 1..{GL_INT_MAX}, got {instances}")
            if self.max_instances is not None and instances > self.max_instances:
                raise InputError(
                    f"{instances} instances, but the per-instance attributes hold {self.max_instances} rows"
                )
        if self.conventions or program.blocks:
            inputs = self.inputs(camera, time=time, frame=frame, fps=fps, mouse=mouse, model=model)
            if self.conventions:
                self._apply_overlay(program, inputs)
            if program.blocks:
                auto_blocks(program, inputs)
        if program.textures and not self.target._owns:  # drawing into textures the caller made
            for name, (tex, _unit, kind) in program.textures.items():
                depth = (
                    self.target.depth is not None and getattr(tex, "tex", None) is self.target.depth
                )
                if kind != "image" and (any(tex is a for a in self.target.attachments)
                                        or depth and self.raster[1]):  # fmt: skip
                    raise InputError(f"{fx.source.name}: '{name}' samples a texture this draw writes "
                                     "(a feedback loop GL leaves undefined); read last frame's from a "
                                     "second texture and swap them (ping-pong)")  # fmt: skip
        if program.blocks or program.textures or program.counters:
            program._use_blocks()
        vulkan = fx.source.vulkan_raster
        ctx.state.apply(
            self._fbo,
            self.flags,
            self.patch_vertices,
            self.wireframe,
            self.blend,
            self,
            self.raster,
            vulkan,
            self.clockwise,
        )
        if self.target.top_first is not vulkan:  # where the rows it draws begin: see Target.picture
            self.target.rows_from(vulkan)
        self._fast = self._simple and not program.textures
        self._epoch = fx._epoch
        # moderngl's own object, past its Python wrapper; -1 instances: a plain (not instanced)
        # draw, which llvmpipe runs faster for a single copy
        if not stats:
            self._render(self.mode_enum, self.count, 0, instances if instances != 1 else -1)
            return None
        ring = ctx._query_ring()
        slot = ring.begin()
        self._render(self.mode_enum, self.count, 0, instances if instances != 1 else -1)
        out = DrawStats(0, 0, self.mode, self.count, instances, self.patch_vertices,
                        tuple(self.notes), pending=(ring, slot))  # fmt: skip
        ring.end(slot, out)
        ctx.check_gl(f"drawing {fx.source.name}")
        return out

    __call__ = draw


def _check_role_type(fx: Effect, name: str, role: str, glsl_type: str) -> None:
    """UniformError for a role given to a uniform of a type the role's value cannot fill
    (--bind level=mvp on a float)."""
    allowed = role_types(role)
    if glsl_type not in allowed and role != "identity":
        raise UniformError(f"{fx.source.name}: --bind {name}={role}: {role} is a "
                           f"{'/'.join(allowed)}; {name} is a {glsl_type}")  # fmt: skip


SIZE_OF = "size_of:"  # the role of glslViewer's u_tex0Resolution: the size of sampler u_tex0
_SIZE_NAME = re.compile(r"(\w+?)_?(Resolution|resolution|Size|size)")


def _size_of(fx: Effect, name: str, info: Any) -> str | None:
    """'size_of:u_tex0' for a vec2/vec3 uniform named after a sampler and Resolution or Size
    (u_tex0Resolution, texSize): the bound texture's size in texels at each draw."""
    m = _SIZE_NAME.fullmatch(name)
    if m is None or info.type.name not in ("vec2", "vec3", "ivec2"):
        return None
    sampler = fx.uniforms.get(m.group(1))
    return SIZE_OF + m.group(1) if sampler is not None and sampler.type.base == "sampler" else None


class _SamplerWarning(GlslkitWarning):
    """A sampler with no texture bound (it reads zeros)."""


def _user_level() -> int:
    """The stacklevel of the first caller outside glslkit, for warnings that point at the
    user's line."""
    import sys

    level, frame = 1, sys._getframe(1)
    while frame is not None and frame.f_globals.get("__name__", "").startswith("glslkit."):
        level += 1
        frame = frame.f_back  # type: ignore[assignment]
    return level


def _fill_roles(
    layout: Any, inputs: FrameInputs | None, bindings: Mapping[str, str]
) -> dict[str, Any]:
    """Block members with a camera or time role -> values, by their path inside the block."""
    if inputs is None:
        return {}
    out: dict[str, Any] = {}
    prefix = f"{layout.decl.name}."
    for leaf in layout.leaves(every_element=True):
        path = leaf.name.removeprefix(prefix)
        if leaf.array_size > 1 or "[" in path.split(".")[-1]:
            continue
        role = (
            bindings.get(path)
            or bindings.get(f"{layout.decl.name}.{path}")
            or role_of(path, leaf.type)
        )
        if role is None:
            continue

        t = GLSL_TYPES[leaf.type]
        out[path] = fit(role_value(role, inputs), t.name, t.rows, t.columns, t.components)
    return out


class _AutoBuffer:
    """A buffer glslkit made for a block whose members were set by name; owned by the effect."""

    def __init__(self, effect: Effect, size: int):
        self.buffer = effect.context.mgl.buffer(reserve=max(size, 16))
        self.kind = "buffer"

    @property
    def size(self) -> int:
        return self.buffer.size

    def bind(self, binding: int, kind: str | None = None) -> None:
        """Bind at the block's binding point, as its kind (the same as `kind`)."""
        if self.kind == "buffer":
            self.buffer.bind_to_storage_buffer(binding)
        else:
            self.buffer.bind_to_uniform_block(binding)

    def release(self) -> None:
        self.buffer.release()


def _unset_elements(layout: Any, given: Mapping[str, Any]) -> list[str]:
    """The block's basic members (by path; a basic array's elements) that no given path sets:
    neither the member itself nor a struct or array element that holds it. Linear in the
    members and the paths given (a block of 1000 structs set element by element: ~ms)."""
    prefix = f"{layout.decl.name}." if layout.decl.instance else ""
    set_at = set(given)
    out = []
    for leaf in layout.leaves(every_element=True):
        path = leaf.name[len(prefix) :] if leaf.name.startswith(prefix) else leaf.name
        paths = [path]
        if leaf.array_size > 1 and path.endswith("[0]"):  # a basic array: each element
            paths = [f"{path[:-3]}[{i}]" for i in range(leaf.array_size)]
        for p in paths:
            if not _covered(p, set_at):
                out.append(p)
    return out


def _covered(path: str, set_at: set[str]) -> bool:
    """Whether `path` ('a[1].b[2]') or a struct or array holding it ('a[1]', 'a') was set."""
    return path in set_at or any(
        path[i] in ".[" and path[:i] in set_at for i in range(len(path) - 1, 0, -1)
    )


def auto_blocks(effect: Effect, inputs: FrameInputs | None = None) -> None:
    """Make, fill and bind a buffer for every active block the user did not bind but whose
    members were set by name (`--set Block.member=...`) or have a camera/time role."""
    for name in effect.blocks:
        bound = effect.bound_blocks.get(name)
        auto = effect._auto.get(name)
        if bound is not None and (auto is None or bound[0] is not auto):
            continue  # bound by the user
        layout = effect.block_layout(name)
        if layout.decl.kind == "buffer" and not effect.block_values.get(name):
            continue
        roles = _fill_roles(layout, inputs, effect.bindings)
        values = dict(effect.block_values.get(name, {}))
        if not values and not roles:
            continue
        key = (repr(sorted(values.items(), key=lambda kv: kv[0]))[:4096], id(inputs and inputs.camera),
               None if inputs is None else (inputs.size, inputs.time, inputs.frame, inputs.camera))  # fmt: skip
        if effect._auto_key.get(name) == key and auto is not None:
            continue
        given = {**roles, **values}
        tops = {p.split(".")[0].split("[")[0] for p in given}
        missing = [
            f.name for f in layout.fields if f.name not in tops and f.name not in layout.dropped
        ]
        if missing:
            raise UniformError(
                f"{effect.source.name}: block '{name}' has no value for "
                f"{', '.join(missing)}; set {'them' if len(missing) > 1 else 'it'} with "
                f"--set {name}.{missing[0]}=VALUE (or fx['{name}.{missing[0]}'] = ...)"
            )
        names = frozenset(given)  # the check reads the paths alone: once, not every frame
        unset = [] if effect._auto_names.get(name) == names else _unset_elements(layout, given)
        if unset:  # `waves[0].dir` set, `waves[1]` not: it would be zeros, silently
            more = f" (and {len(unset) - 1} more)" if len(unset) > 1 else ""
            raise UniformError(
                f"{effect.source.name}: block '{name}' has no value for {unset[0]}{more}; set "
                f"it with --set {name}.{unset[0]}=VALUE (or fx['{name}.{unset[0]}'] = ...), or "
                f"the whole array at once (--set {name}.{unset[0].split('[')[0]}=FILE.json)"
            )
        try:
            data = layout.pack_paths(given)
        except LayoutError as exc:  # a member's value of the wrong shape: say whose
            raise UniformError(f"{effect.source.name}: block '{name}': {exc}") from None
        if auto is None or auto.size < len(data):
            if auto is not None:
                auto.release()
            auto = _AutoBuffer(effect, len(data))
            auto.kind = layout.decl.kind
            effect._auto[name] = auto
        auto.buffer.write(data)
        effect.bind_block(name, auto)
        effect._auto_key[name] = key
        effect._auto_names[name] = names
