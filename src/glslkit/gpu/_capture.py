"""Transform feedback of the last vertex-processing stage (VS, TES or GS) into numpy arrays.

moderngl cannot capture GL_PATCHES ("Primitive mode not supported: 14"), so the capture
itself is raw GL on moderngl's objects: rasterizer discard, one interleaved buffer,
glBeginTransformFeedback with the primitive the last stage emits.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..geometry import Mesh, OrbitCamera
from ..geometry._conventions import role_value
from ..glsltypes import GLSL_TYPES
from ..source import EffectSource, Stage, split_lines
from ..source._decls import EffectDeclarations
from ..source._text import code_lines
from ._plan import auto_blocks
from ._query import Queries

if TYPE_CHECKING:
    from ._program import Effect
    from ._target import Target

GL_TRANSFORM_FEEDBACK_BUFFER = 0x8C8E
GL_RASTERIZER_DISCARD = 0x8C89
GL_PATCH_VERTICES = 0x8E72
GL_UNSIGNED_INT = 0x1405
GL_POINTS, GL_LINES, GL_TRIANGLES = 0, 1, 4
PRIMITIVE_NAMES = {GL_POINTS: "points", GL_LINES: "lines", GL_TRIANGLES: "triangles"}
VERTICES_PER = {GL_POINTS: 1, GL_LINES: 2, GL_TRIANGLES: 3}
_DTYPES = {"float": np.float32, "int": np.int32, "uint": np.uint32, "double": np.float64}


@dataclass
class Capture:
    """Every vertex the last stage emitted, per varying, in emission order."""

    varyings: dict[str, np.ndarray]
    primitive: str  # "triangles" | "lines" | "points"
    primitives: int
    notes: list[str] = field(default_factory=list)
    clip_to_object: np.ndarray | None = (
        None  # inverse of the conventional proj @ modelview, if glslkit set them
    )

    @property
    def vertices_per_primitive(self) -> int:
        """Vertices each captured primitive has: 1 (points), 2 (lines) or 3 (triangles)."""
        return {"points": 1, "lines": 2, "triangles": 3}[self.primitive]

    @property
    def vertex_count(self) -> int:
        """Vertices captured: primitives x vertices_per_primitive (the rows of each varying)."""
        return self.primitives * self.vertices_per_primitive

    def __getitem__(self, name: str) -> np.ndarray:
        """The values of varying `name` ('Block.member' for a block member), (vertex_count,
        components) in emission order. KeyError for a varying not captured."""
        return self.varyings[name]

    def faces(self) -> np.ndarray:
        """(primitives, vertices_per_primitive) uint32 indices into the captured rows: 0 1 2, 3 4 5
        ... (each vertex its own, in emission order), the faces of a mesh file of positions()."""
        return np.arange(self.vertex_count, dtype=np.uint32).reshape(
            -1, self.vertices_per_primitive
        )

    def position_name(self) -> str:
        """The object-space position varying (tePosition, gPosition, out_pos ...), else
        gl_Position, else the first varying of 2 to 4 components. InputError when none is."""
        for name, arr in self.varyings.items():
            if name != "gl_Position" and "pos" in name.lower() and arr.shape[1] in (3, 4):
                return name
        if "gl_Position" in self.varyings:
            return "gl_Position"
        for name, arr in self.varyings.items():
            if "pos" in name.lower() and 2 <= arr.shape[1] <= 4:
                return name
        for name, arr in self.varyings.items():
            if 2 <= arr.shape[1] <= 4:
                return name
        raise InputError(f"no output to use as positions (outputs: {', '.join(self.varyings)}); "
                         "save every varying as .npz")  # fmt: skip

    def _repr_png_(self) -> bytes | None:
        """A notebook shows what was captured: its primitives' edges (or points) seen down the
        -z axis, fitted to 256 px (None when nothing is there to draw)."""
        from PIL import Image, ImageDraw

        from ..images import png_bytes

        try:
            p = self.positions()[:, :2]
        except InputError:
            return None
        if not len(p) or not np.isfinite(p).all():
            return None
        lo, hi = p.min(axis=0), p.max(axis=0)
        scale = 240.0 / max(float((hi - lo).max()), 1e-12)
        xy = (p - lo) * scale + 8.0
        xy[:, 1] = 256.0 - xy[:, 1]  # y up
        img = Image.new("RGB", (256, 256), (16, 16, 20))
        draw = ImageDraw.Draw(img)
        n = self.vertices_per_primitive
        for prim in xy[: len(xy) // n * n].reshape(-1, n, 2)[:20000]:
            pts = [tuple(map(float, v)) for v in prim]
            if n == 1:
                draw.point(pts, fill=(255, 191, 26))
            else:
                draw.line([*pts, pts[0]] if n == 3 else pts, fill=(255, 191, 26))
        return png_bytes(np.asarray(img))

    def positions(self) -> np.ndarray:
        """(N, 3) float64 positions a mesh file gets: the position varying (z = 0 for a vec2),
        or gl_Position un-projected through the camera glslkit supplied (else divided by w)."""
        name = self.position_name()
        p = self.varyings[name].astype(np.float64)
        if name == "gl_Position":
            if self.clip_to_object is not None:
                p = p @ self.clip_to_object.T  # back through the camera glslkit supplied
            return p[:, :3] / np.where(p[:, 3:4] == 0, 1, p[:, 3:4])
        if p.shape[1] == 2:
            return np.concatenate([p, np.zeros((len(p), 1))], axis=1)
        return p[:, :3]

    @property
    def position_space(self) -> str:
        """How to read positions(): 'object space' (a position varying beside gl_Position), 'object
        space, un-projected from gl_Position' (through the camera glslkit supplied), 'NDC'
        (gl_Position divided by w) or 'as the shader wrote it'. InputError as position_name()."""
        if self.position_name() != "gl_Position":
            return (
                "as the shader wrote it" if "gl_Position" not in self.varyings else "object space"
            )
        return (
            "object space, un-projected from gl_Position"
            if self.clip_to_object is not None
            else "NDC"
        )


def last_stage(effect: Effect | EffectSource) -> Stage:
    """The last vertex-processing stage: geometry, tess_eval or vertex."""
    source = effect if isinstance(effect, EffectSource) else effect.source
    stages: tuple[Stage, ...] = ("geometry", "tess_eval", "vertex")
    for stage in stages:
        if stage in source.stages:
            return stage
    raise InputError(f"{source.name} has no vertex-processing stage to capture")


def capture_varyings(effect: Effect | EffectSource,
                     declarations: Mapping[Stage, Any] | None = None) -> list[tuple[str, int, str]]:  # fmt: skip
    """(name, components, scalar base) of every `out` of the last vertex-processing stage,
    members of output blocks as 'Block.member' (the name transform feedback knows them by),
    after gl_Position when that stage writes it (a feedback shader that computes only its own
    outputs has none to capture). Read from the text: no GL."""
    if isinstance(effect, EffectSource):
        source = effect
        decls_all = declarations if declarations is not None else EffectDeclarations.of(source)
    else:
        source, decls_all = effect.source, effect.declarations
    stage = last_stage(source)
    decls = decls_all[stage]
    code = "\n".join(code_lines(split_lines(source.stages[stage].text)))
    out = [("gl_Position", 4, "float")] if re.search(r"\bgl_Position\b", code) else []
    for name, var in decls.outputs.items():
        t = GLSL_TYPES.get(var.glsl_type)
        if t is None or t.base not in _DTYPES or var.dims:
            continue
        out.append((name, t.components, t.base))
    for block in decls.out_blocks:
        if block.name == "gl_PerVertex" or block.instance_dims:
            continue
        for m in block.members:
            t = GLSL_TYPES.get(m.type_name)
            if t is None or t.base not in _DTYPES or m.dims:
                continue
            out.append((f"{block.name}.{m.name}", t.components, t.base))
    if not out:
        raise InputError(f"{source.name}: the {stage.replace('_', ' ')} shader writes no output to "
                         "capture (no gl_Position, no out variables)")  # fmt: skip
    return out


def feedback_varyings(
    source: EffectSource, only: Sequence[str] | None = None
) -> list[tuple[str, int, str]]:
    """The varyings a capture of `source` records: all of capture_varyings, or those named in
    `only` (and gl_Position, where written). InputError naming the outputs for an unknown one."""
    wanted = capture_varyings(source)
    if only is None:
        return wanted
    known = {n for n, _, _ in wanted}
    for v in only:
        if v not in known:
            raise InputError(
                f"{source.name}: '{v}' is not an output of the {last_stage(source).replace('_', ' ')} "
                f"shader (outputs: {', '.join(sorted(known))})"
            )
    return [w for w in wanted if w[0] in only or w[0] == "gl_Position"]


def feedback_primitive(effect: Effect, mode: str) -> int:
    if "geometry" in effect.source.stages:
        d = effect.declarations["geometry"]
        kind = d.out_has("points", "line_strip", "triangle_strip")
        return {"points": GL_POINTS, "line_strip": GL_LINES}.get(kind or "", GL_TRIANGLES)
    if effect.has_tessellation:
        if effect.declarations.tess_point_mode():
            return GL_POINTS
        return GL_LINES if effect.declarations.tess_primitive() == "isolines" else GL_TRIANGLES
    if mode == "points":
        return GL_POINTS
    return GL_LINES if mode.startswith("line") else GL_TRIANGLES


def capture(
    target: Target,
    effect: Effect,
    mesh: Mesh,
    *,
    mode: str | None = None,
    instances: int = 1,
    patch_vertices: int | None = None,
    camera: OrbitCamera | None = None,
    uniforms: Mapping[str, Any] | None = None,
    varyings: Sequence[str] | None = None,
    time: float = 0.0,
    frame: int = 0,
) -> Capture:
    """Run one draw with rasterizer discard and return what the last stage emitted."""
    wanted = (
        feedback_varyings(effect.source, varyings)
        if varyings is not None
        else capture_varyings(effect)
    )
    names = [n for n, _, _ in wanted]
    comps = sum(n for _, n, _ in wanted)
    limit = target.context.caps.limit("GL_MAX_TRANSFORM_FEEDBACK_INTERLEAVED_COMPONENTS")
    if limit and comps > limit:
        raise InputError(
            f"{effect.source.name}: capturing {comps} components a vertex; this driver takes "
            f"{limit} (GL_MAX_TRANSFORM_FEEDBACK_INTERLEAVED_COMPONENTS); pick some with --varying"
        )
    plan = target.plan(effect, mesh, mode=mode, patch_vertices=patch_vertices, varyings=names)
    if uniforms:
        effect.set(uniforms)
    fx = plan.effect
    if fx is not effect:
        effect._share_state(fx)
    plan.check(rasterized=False)

    inputs = plan.inputs(camera, time=time, frame=frame)
    if plan.conventions:
        plan._apply_overlay(fx, inputs)
    auto_blocks(fx, inputs)
    fx._use_blocks()
    prim = feedback_primitive(fx, plan.mode)
    result = _run(target, plan, instances, prim, wanted)
    filled = {role for name, role, _ in plan.conventions if name not in effect.values}
    if inputs.flat:
        pass
    elif (
        "mvp" in filled or {"projection", "modelview"} <= filled or {"projection", "view"} <= filled
    ):
        result.clip_to_object = np.linalg.inv(role_value("mvp", inputs))
    result.notes += plan.notes
    _level_notes(effect, result)
    return result


def _run(target: Target, plan: Any, instances: int, prim: int,
         wanted: list[tuple[str, int, str]]) -> Capture:  # fmt: skip
    ctx = target.context
    gl, mgl = ctx.gl, ctx.mgl
    fx = plan.effect
    stride = sum(n * (8 if base == "double" else 4) for _, n, base in wanted)
    count = plan.count
    mode_enum = plan.mode_enum
    indexed = plan.indexed

    def draw() -> None:
        # Program and VAO are bound before glBeginTransformFeedback: glUseProgram is an
        # INVALID_OPERATION while feedback is active.
        if indexed:
            gl.glDrawElementsInstanced(mode_enum, count, GL_UNSIGNED_INT, None, instances)
        else:
            gl.glDrawArraysInstanced(mode_enum, 0, count, instances)

    out = None
    try:
        ctx.state.apply(target.fbo, 0, plan.patch_vertices, False, None)
        gl.glUseProgram(fx.program.glo)
        gl.glBindVertexArray(plan.vao.glo)
        if plan.patch_vertices is not None:
            gl.glPatchParameteri(GL_PATCH_VERTICES, plan.patch_vertices)
        gl.glEnable(GL_RASTERIZER_DISCARD)
        with Queries(gl) as counted:
            draw()
        n = counted.primitives
        size = max(n * VERTICES_PER[prim] * stride, 4)
        ctx.check_memory(size, f"capturing {n} primitives")
        out = mgl.buffer(reserve=size)
        gl.glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, out.glo)
        with Queries(gl) as q:
            gl.glBeginTransformFeedback(prim)
            draw()
            gl.glEndTransformFeedback()
        gl.glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0)
        gl.glDisable(GL_RASTERIZER_DISCARD)
        ctx.check_gl(f"capturing {fx.source.name}")
        data = out.read()
    finally:
        gl.glDisable(GL_RASTERIZER_DISCARD)
        gl.glBindVertexArray(0)
        gl.glUseProgram(0)
        if out is not None:
            out.release()
    vertices = q.primitives * VERTICES_PER[prim]
    dtype = np.dtype([(name, _DTYPES[base], (n,)) for name, n, base in wanted])
    records = np.frombuffer(data[: vertices * stride], dtype=dtype, count=vertices)
    result = Capture({name: np.ascontiguousarray(records[name]) for name, _, _ in wanted},
                     PRIMITIVE_NAMES[prim], q.primitives)  # fmt: skip
    if q.primitives == 0 and plan.mode == "patches":
        result.notes.append(
            "no primitives: a patch is discarded when any relevant outer tessellation level is <= 0 "
            "or NaN (the lecture's frustum culling does this on purpose)"
        )
    return result


def _level_notes(fx: Effect, result: Capture) -> None:
    """Say when a uniform that may feed a tessellation level exceeds the driver's maximum."""
    limit = fx.context.caps.limit("GL_MAX_TESS_GEN_LEVEL")
    if not limit or not fx.has_tessellation:
        return
    for name, value in fx.values.items():
        v = np.asarray(value)
        if v.dtype.kind in "fiu" and v.size == 1 and float(v) > limit:
            result.notes.append(
                f"uniform {name} = {float(v):g} exceeds GL_MAX_TESS_GEN_LEVEL ({limit}); "
                f"a tessellation level set from it is clamped to {limit}"
            )
