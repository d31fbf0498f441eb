"""Transform feedback of the last vertex-processing stage (VS, TES or GS) into numpy arrays.

moderngl cannot capture GL_PATCHES ("Primitive mode not supported: 14"), so the capture
itself is raw GL on moderngl's objects: rasterizer discard, one interleaved buffer,
glBeginTransformFeedback with the primitive the last stage emits.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..geometry import Mesh, OrbitCamera
from ..glsltypes import GLSL_TYPES
from ._query import Queries

if TYPE_CHECKING:
    from ._program import Effect
    from ._target import Target

GL_TRANSFORM_FEEDBACK_BUFFER = 0x8C8E
GL_RASTERIZER_DISCARD = 0x8C89
GL_PATCH_VERTICES = 0x8E72
GL_UNSIGNED_INT = 0x1405
GL_POINTS, GL_LINES, GL_TRIANGLES = 0, 1, 4
MODE_ENUMS = {
    "points": 0, "lines": 1, "line_loop": 2, "line_strip": 3, "triangles": 4, "triangle_strip": 5,
    "triangle_fan": 6, "lines_adjacency": 10, "line_strip_adjacency": 11, "triangles_adjacency": 12,
    "triangle_strip_adjacency": 13, "patches": 14,
}  # fmt: skip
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
        return {"points": 1, "lines": 2, "triangles": 3}[self.primitive]

    @property
    def vertex_count(self) -> int:
        return self.primitives * self.vertices_per_primitive

    def __getitem__(self, name: str) -> np.ndarray:
        return self.varyings[name]

    def faces(self) -> np.ndarray:
        return np.arange(self.vertex_count, dtype=np.uint32).reshape(
            -1, self.vertices_per_primitive
        )

    def position_name(self) -> str:
        """The object-space position varying (tePosition, gPosition, ...), else gl_Position."""
        for name, arr in self.varyings.items():
            if name != "gl_Position" and "pos" in name.lower() and arr.shape[1] in (3, 4):
                return name
        return "gl_Position"

    def positions(self) -> np.ndarray:
        name = self.position_name()
        p = self.varyings[name].astype(np.float64)
        if name == "gl_Position":
            if self.clip_to_object is not None:
                p = p @ self.clip_to_object.T  # back through the camera glslkit supplied
            return p[:, :3] / np.where(p[:, 3:4] == 0, 1, p[:, 3:4])
        return p[:, :3]

    @property
    def position_space(self) -> str:
        if self.position_name() != "gl_Position":
            return "object space"
        return (
            "object space, un-projected from gl_Position"
            if self.clip_to_object is not None
            else "NDC"
        )


def last_stage(effect: Effect) -> str:
    for stage in ("geometry", "tess_eval", "vertex"):
        if stage in effect.source.stages:
            return stage
    raise InputError(f"{effect.source.name} has no vertex-processing stage to capture")


def capture_varyings(effect: Effect) -> list[tuple[str, int, str]]:
    """(name, components, scalar base) of every `out` of the last vertex-processing stage."""
    decls = effect.declarations[last_stage(effect)]
    out = [("gl_Position", 4, "float")]
    for name, (glsl, _loc) in decls.outputs.items():
        t = GLSL_TYPES.get(glsl)
        if t is None or t.base not in _DTYPES:
            continue
        out.append((name, t.components, t.base))
    return out


def feedback_primitive(effect: Effect, mode: str) -> int:
    if "geometry" in effect.source.stages:
        d = effect.declarations["geometry"]
        kind = d.out_has("points", "line_strip", "triangle_strip")
        return {"points": GL_POINTS, "line_strip": GL_LINES}.get(kind or "", GL_TRIANGLES)
    if effect.has_tessellation:
        if effect.tess_point_mode():
            return GL_POINTS
        return GL_LINES if effect.tess_primitive() == "isolines" else GL_TRIANGLES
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
) -> Capture:
    """Run one draw with rasterizer discard and return what the last stage emitted."""
    from ._program import Effect

    wanted = capture_varyings(effect)
    if varyings is not None:
        known = {n for n, _, _ in wanted}
        for v in varyings:
            if v not in known:
                raise InputError(
                    f"{effect.source.name}: '{v}' is not an output of the {last_stage(effect)} shader (outputs: {', '.join(sorted(known))})"
                )
        wanted = [w for w in wanted if w[0] in varyings]
    names = [n for n, _, _ in wanted]
    twin = (
        effect
        if list(effect.varyings) == names
        else Effect(effect.context, effect.source, varyings=names)
    )
    try:
        if twin is not effect:
            for k, v in effect.values.items():
                twin[k] = v
            for block, (buf, _binding) in effect.bound_blocks.items():
                twin.bind_block(block, buf)
        mode, pv = target.prepare(twin, mesh, mode, instances, patch_vertices, uniforms)
        filled = target.conventions(twin, mesh, camera)
        prim = feedback_primitive(twin, mode)
        try:
            result = _run(target, twin, mesh, mode, pv, instances, prim, wanted)
            if "projMatrix" in filled and "modelviewMatrix" in filled:
                cam = twin.values
                result.clip_to_object = np.linalg.inv(
                    np.asarray(cam["projMatrix"]) @ np.asarray(cam["modelviewMatrix"])
                )
            elif "mvp" in filled:
                result.clip_to_object = np.linalg.inv(np.asarray(twin.values["mvp"]))
            _level_notes(twin, result)
            return result
        finally:
            for name in filled:
                twin.values.pop(name, None)
    finally:
        if twin is not effect:
            twin.release()


def _run(target: Target, fx: Effect, mesh: Mesh, mode: str, pv: int | None, instances: int,
         prim: int, wanted: list[tuple[str, int, str]]) -> Capture:  # fmt: skip
    ctx = target.context
    gl, mgl = ctx.gl, ctx.mgl
    stride = sum(n * (8 if base == "double" else 4) for _, n, base in wanted)
    vao, buffers = target.vertex_array(fx, mesh)
    count = mesh.element_count

    def draw() -> None:
        # Program and VAO are bound before glBeginTransformFeedback: glUseProgram is an
        # INVALID_OPERATION while feedback is active.
        if mesh.indices is not None:
            gl.glDrawElementsInstanced(MODE_ENUMS[mode], count, GL_UNSIGNED_INT, None, instances)
        else:
            gl.glDrawArraysInstanced(MODE_ENUMS[mode], 0, count, instances)

    out = None
    previous_pv = mgl.patch_vertices
    try:
        target.fbo.use()
        gl.glUseProgram(fx.program.glo)
        gl.glBindVertexArray(vao.glo)
        if pv is not None:
            gl.glPatchParameteri(GL_PATCH_VERTICES, pv)
        gl.glEnable(GL_RASTERIZER_DISCARD)
        with Queries(gl) as counted:
            draw()
        n = counted.primitives
        size = max(n * VERTICES_PER[prim] * stride, 4)
        out = mgl.buffer(reserve=size)
        gl.glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, out.glo)
        with Queries(gl) as q:
            gl.glBeginTransformFeedback(prim)
            draw()
            gl.glEndTransformFeedback()
        gl.glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0)
        gl.glDisable(GL_RASTERIZER_DISCARD)
        data = out.read()
    finally:
        gl.glDisable(GL_RASTERIZER_DISCARD)
        gl.glBindVertexArray(0)
        gl.glUseProgram(0)
        mgl.patch_vertices = previous_pv
        vao.release()
        for b in buffers:
            b.release()
        if out is not None:
            out.release()
        ctx._scratch.use()
    vertices = q.primitives * VERTICES_PER[prim]
    dtype = np.dtype([(name, _DTYPES[base], (n,)) for name, n, base in wanted])
    records = np.frombuffer(data[: vertices * stride], dtype=dtype, count=vertices)
    result = Capture({name: np.ascontiguousarray(records[name]) for name, _, _ in wanted},
                     PRIMITIVE_NAMES[prim], q.primitives)  # fmt: skip
    if q.primitives == 0 and mode == "patches":
        result.notes.append(
            "no primitives: a patch is discarded when any relevant outer tessellation level is <= 0 "
            "or NaN (the lecture's frustum culling does this on purpose)"
        )
    return result


def _level_notes(fx: Effect, result: Capture) -> None:
    """Say when a uniform that may feed a tessellation level exceeds the driver's maximum."""
    limit = fx.context.caps.limits.get("GL_MAX_TESS_GEN_LEVEL")
    if not limit or not fx.has_tessellation:
        return
    for name, value in fx.values.items():
        v = np.asarray(value)
        if v.dtype.kind in "fiu" and v.size == 1 and float(v) > limit:
            result.notes.append(
                f"uniform {name} = {float(v):g} exceeds GL_MAX_TESS_GEN_LEVEL ({limit}); "
                f"a tessellation level set from it is clamped to {limit}"
            )
