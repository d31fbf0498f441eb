"""Effect: a linked program with its source map, introspection and checked uniforms."""

from __future__ import annotations

import difflib
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from ..errors import ShaderError, UniformError
from ..glsltypes import GlslType, glsl_type
from ..source import STAGE_TITLES, Declarations, EffectSource, Stage, parse_log, scan

if TYPE_CHECKING:
    from ._context import Context

_MGL_STAGE_ARGS: dict[Stage, str] = {
    "vertex": "vertex_shader",
    "tess_control": "tess_control_shader",
    "tess_eval": "tess_evaluation_shader",
    "geometry": "geometry_shader",
    "fragment": "fragment_shader",
}


class GlslkitWarning(UserWarning):
    """Something the user probably did not mean, that still works."""


@dataclass(frozen=True)
class UniformInfo:
    name: str
    type: GlslType
    array_length: int  # active elements (the driver may trim a declared array)
    location: int


@dataclass(frozen=True)
class AttributeInfo:
    name: str
    type: GlslType
    location: int


class Effect:
    """All stages of one effect, linked. Set uniforms with `fx["name"] = value`."""

    def __init__(
        self,
        context: Context,
        source: EffectSource,
        *,
        varyings: Sequence[str] = (),
        fragment_outputs: Mapping[str, int] | None = None,
    ):
        self.context = context
        self.source = source
        self.declarations: dict[Stage, Declarations] = {
            s: scan(st) for s, st in source.stages.items()
        }
        self.varyings = tuple(varyings)
        self.program = self._link(fragment_outputs)
        self.uniforms: dict[str, UniformInfo] = {}
        self.attributes: dict[str, AttributeInfo] = {}
        self.blocks: dict[str, Any] = {}
        for name in self.program:
            member = self.program[name]
            if isinstance(member, moderngl.Uniform):
                self.uniforms[name] = UniformInfo(
                    name, glsl_type(member.gl_type), member.array_length, member.location
                )
            elif isinstance(member, moderngl.Attribute) and not name.startswith("gl_"):
                self.attributes[name] = AttributeInfo(
                    name, glsl_type(member.gl_type), member.location
                )
            elif isinstance(member, moderngl.UniformBlock | moderngl.StorageBlock):
                self.blocks[name] = member
        self.values: dict[str, Any] = {}
        self.bound_blocks: dict[str, Any] = {}
        self.textures: dict[
            str, tuple[Any, int, str]
        ] = {}  # sampler/image -> (Texture, unit, kind)
        self._warned: set[str] = set()
        self._twin: Effect | None = None
        self._output_twins: dict[tuple[tuple[str, int], ...], Effect] = {}
        self._vao: moderngl.VertexArray | None = None
        self._driver_blocks: dict[str, Any] | None = None
        self._explicit: dict[tuple[str, str], int] | None = None
        self._key = context._track("Effect", source.name, self)

    # -- compiling ------------------------------------------------------------
    def _link(
        self, fragment_outputs: Mapping[str, int] | None
    ) -> moderngl.Program | moderngl.ComputeShader:
        mgl = self.context.mgl
        stages = self.source.stages
        try:
            if "compute" in stages:
                return mgl.compute_shader(stages["compute"].text)
            kwargs: dict[str, Any] = {_MGL_STAGE_ARGS[s]: st.text for s, st in stages.items()}
            if self.varyings:
                kwargs["varyings"] = list(self.varyings)
            if fragment_outputs:
                kwargs["fragment_outputs"] = dict(fragment_outputs)
            return mgl.program(**kwargs)
        except moderngl.Error as exc:
            raise self._diagnose(str(exc)) from None

    def _diagnose(self, message: str) -> ShaderError:
        """Compile every stage alone to collect every error, then fall back to the link log."""
        diagnostics = []
        failed = []
        for stage, st in self.source.stages.items():
            ok, log = self.context.gl.compile_log(stage, st.text)
            if not ok:
                failed.append(STAGE_TITLES[stage])
                found = parse_log(log, st)
                diagnostics += found or [parse_log("error: compilation failed", st)[0]]
        if diagnostics:
            n = sum(d.severity == "error" for d in diagnostics)
            return ShaderError(
                f"{self.source.name}: {n} error{'s' * (n != 1)} in the {', '.join(failed)}",
                diagnostics,
            )
        log = message.split("GLSL Linker failed", 1)[-1].strip()
        found = parse_log(log, None)
        return ShaderError(f"{self.source.name}: linking failed", found)

    # -- what the effect declares -------------------------------------------
    @property
    def stages(self) -> tuple[Stage, ...]:
        return tuple(self.source.stages)

    @property
    def has_tessellation(self) -> bool:
        return "tess_eval" in self.source.stages

    @property
    def is_compute(self) -> bool:
        return self.source.is_compute

    def declared_uniforms(self) -> dict[str, str]:
        """Every uniform written in any stage: name -> GLSL type."""
        out: dict[str, str] = {}
        for d in self.declarations.values():
            out.update({n: u.glsl_type for n, u in d.uniforms.items()})
        return out

    def has_initializer(self, name: str) -> bool:
        return any(
            name in d.uniforms and d.uniforms[name].has_initializer
            for d in self.declarations.values()
        )

    def tcs_vertices(self) -> int | None:
        d = self.declarations.get("tess_control")
        v = d.layout_out("vertices") if d else None
        return int(v) if v and v.isdigit() else None

    def tess_primitive(self) -> str | None:
        """'triangles' | 'quads' | 'isolines' from the TES's layout(...) in."""
        d = self.declarations.get("tess_eval")
        return d.in_has("triangles", "quads", "isolines") if d else None

    def tess_point_mode(self) -> bool:
        d = self.declarations.get("tess_eval")
        return bool(d and d.in_has("point_mode"))

    def geometry_input(self) -> str | None:
        d = self.declarations.get("geometry")
        if not d:
            return None
        return d.in_has("points", "lines_adjacency", "lines", "triangles_adjacency", "triangles")

    # -- uniforms -------------------------------------------------------------
    def __contains__(self, name: str) -> bool:
        return name in self.uniforms

    def __getitem__(self, name: str) -> Any:
        if name in self.values:
            return self.values[name]
        if name in self.uniforms:
            return self.program[name].value
        raise UniformError(self._unknown(name))

    def __setitem__(self, name: str, value: Any) -> None:
        self.context.activate()
        info = self.uniforms.get(name)
        if info is None:
            if name in self.declared_uniforms():
                self._warn_inactive(name)
                return
            raise UniformError(self._unknown(name))
        self._write(info, value)
        self.values[name] = value

    def set(self, values: Mapping[str, Any]) -> None:
        for k, v in values.items():
            self[k] = v

    def _warn_inactive(self, name: str) -> None:
        if name not in self._warned:
            self._warned.add(name)
            warnings.warn(
                f"{self.source.name}: uniform '{name}' is declared in source but inactive "
                "(the driver optimised it out); setting it has no effect",
                GlslkitWarning,
                stacklevel=3,
            )

    def _unknown(self, name: str) -> str:
        names = sorted(set(self.uniforms) | set(self.declared_uniforms()))
        close = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        known = ", ".join(names) or "none"
        return f"{self.source.name}: no uniform '{name}'{hint} (uniforms: {known})"

    def _write(self, info: UniformInfo, value: Any) -> None:
        t = info.type
        if t.base in ("sampler", "image"):
            if hasattr(value, "tex"):  # a Texture: give each sampler its own unit
                units = [n for n, u in self.uniforms.items() if u.type.base == t.base]
                unit = units.index(info.name)
                self.textures[info.name] = (value, unit, t.base)
                self.program[info.name].value = unit
                return
            if not isinstance(value, int | np.integer) or isinstance(value, bool):
                raise UniformError(
                    f"uniform '{info.name}' is {t.name}; set it to a Texture or a texture unit (int), "
                    f"not {value!r}"
                )
            self.textures.pop(info.name, None)
            self.program[info.name].value = int(value)
            return
        self.program[info.name].write(
            coerce(info, value, self.declared_length(info.name)).tobytes()
        )

    def declared_length(self, name: str) -> int | None:
        for d in self.declarations.values():
            u = d.uniforms.get(name)
            if u and u.array:
                inner = u.array.strip("[] ")
                return int(inner) if inner.isdigit() else None
        return None

    def unset_uniforms(self) -> list[UniformInfo]:
        """Active uniforms with no value: not set, no initializer in source."""
        return [
            u
            for n, u in self.uniforms.items()
            if n not in self.values and not self.has_initializer(n)
        ]

    # -- blocks ---------------------------------------------------------------
    def block_layout(self, name: str) -> Any:
        """The layout of block `name`: glslkit's own for std140/std430, the driver's offsets for
        shared and packed blocks (on the same member tree, so pack/unpack work the same)."""
        from dataclasses import replace

        from ..layout import driver_layout as _driver_layout
        from ..layout import layout_block, parse_declarations

        if name not in self.blocks:
            close = difflib.get_close_matches(name, list(self.blocks), n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise UniformError(f"{self.source.name}: no active block '{name}'{hint}")
        for stage in self.source.stages.values():
            decls = parse_declarations(stage.text, self.source.name)
            for decl in decls.blocks:
                if decl.name != name:
                    continue
                if decl.layout in ("std140", "std430"):
                    return layout_block(decls, decl)
                structure = layout_block(decls, replace(decl, layout="std140"), "std140")
                info = self.driver_blocks()[name]
                return _driver_layout(replace(structure, decl=decl), info.members, info.size)
        raise UniformError(
            f"{self.source.name}: block '{name}' is active but glslkit could not read its declaration"
        )

    def bind_block(self, name: str, buffer: Any) -> None:
        """Attach a BlockBuffer (or a raw Buffer) to the block `name` at its shared binding point."""
        self.context.activate()
        if name not in self.blocks:
            close = difflib.get_close_matches(name, list(self.blocks), n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise UniformError(
                f"{self.source.name}: no active block '{name}'{hint} (blocks: {', '.join(self.blocks) or 'none'})"
            )
        info = self.driver_blocks()[name]
        if buffer.size < info.size:
            raise UniformError(
                f"block '{name}' needs {info.size} bytes; the buffer has {buffer.size}"
            )
        explicit = self.explicit_bindings()
        taken = {b for (k, n), b in explicit.items() if k == info.kind and n != name}
        taken |= {
            b
            for n, (_, b) in self.bound_blocks.items()
            if n != name and self.driver_blocks()[n].kind == info.kind
        }
        binding = self.context.binding_for(info.kind, name, explicit.get((info.kind, name)), taken)
        self.blocks[name].binding = binding
        self.bound_blocks[name] = (buffer, binding)

    def explicit_bindings(self) -> dict[tuple[str, str], int]:
        """(kind, block name) -> N for every block the source declares with layout(binding = N)."""
        import re

        if self._explicit is not None:
            return self._explicit
        found: dict[tuple[str, str], int] = {}
        pattern = re.compile(r"layout\s*\(([^)]*)\)\s*(uniform|buffer)\s+(\w+)\s*\{")
        for stage in self.source.stages.values():
            for m in pattern.finditer(stage.text):
                b = re.search(r"\bbinding\s*=\s*(\d+)", m.group(1))
                if b:
                    found[(m.group(2), m.group(3))] = int(b.group(1))
        self._explicit = found
        return found

    def swap_block(self, name: str, buffer: Any) -> None:
        """Put another buffer of the same size at a bound block's binding (ping-pong), without checks."""
        _old, binding = self.bound_blocks[name]
        self.bound_blocks[name] = (buffer, binding)

    def unbind_block(self, name: str) -> None:
        self.bound_blocks.pop(name, None)

    def use_blocks(self) -> None:
        """Before a draw: every active block has a buffer, and each buffer is at its binding."""
        missing = [n for n in self.blocks if n not in self.bound_blocks]
        if missing:
            raise UniformError(
                f"{self.source.name}: block{'s' * (len(missing) > 1)} {', '.join(missing)} "
                "ha{} no buffer bound; create one with gpu.block_buffer(layout, values) and "
                "fx.bind_block(name, buffer)".format("ve" if len(missing) > 1 else "s")
            )
        for buffer, binding in self.bound_blocks.values():
            buffer.bind(binding)
        for texture, unit, kind in self.textures.values():
            if kind == "image":
                texture.bind_image(unit)
            else:
                texture.use(unit)

    def dispatch(self, x: int, y: int = 1, z: int = 1, *, barrier: bool = True) -> None:
        """Run a compute effect over x * y * z work groups, with its textures and blocks bound."""
        if not self.is_compute:
            raise UniformError(f"{self.source.name} is not a compute shader; draw it into a target")
        self.context.activate()
        self.use_blocks()
        self.program.run(x, y, z)
        if barrier:
            self.context.gl.glMemoryBarrier(0xFFFFFFFF)  # GL_ALL_BARRIER_BITS

    def driver_blocks(self) -> dict[str, Any]:
        """Every active block with the driver's size and member offsets (any layout)."""
        from ._introspect import driver_blocks

        if self._driver_blocks is None:
            self.context.activate()
            self._driver_blocks = driver_blocks(self.context.gl, self.program.glo)
        return self._driver_blocks

    def fullscreen_vao(self) -> moderngl.VertexArray:
        """A VAO with no attributes, kept for full-screen passes."""
        if self._vao is None:
            self._vao = self.context.mgl.vertex_array(self.program, [])
        return self._vao

    def fragment_locations(self) -> dict[str, int]:
        """Each declared fragment output's location in the linked program (-1 if inactive)."""
        d = self.declarations.get("fragment")
        if d is None or self.is_compute:
            return {}
        gl = self.context.gl
        return {
            name: gl.glGetFragDataLocation(self.program.glo, name.encode()) for name in d.outputs
        }

    def with_outputs(self, mapping: Mapping[str, int]) -> Effect:
        """This effect linked with fragment outputs bound by name (setFragDataLocation), cached."""
        key = tuple(sorted(mapping.items()))
        twin = self._output_twins.get(key)
        if twin is None:
            twin = Effect(
                self.context, self.source, varyings=self.varyings, fragment_outputs=dict(mapping)
            )
            self._output_twins[key] = twin
        return self._share_state(twin)

    def _share_state(self, twin: Effect) -> Effect:
        """Give a relinked twin this effect's uniforms, textures and blocks."""
        for name, value in self.values.items():
            twin[name] = value
        for name, (texture, _unit, _kind) in self.textures.items():
            twin[name] = texture
        for name, (buffer, _binding) in self.bound_blocks.items():
            twin.bind_block(name, buffer)
        return twin

    def wireframe_twin(self) -> Effect:
        """The same effect linked a second time, with this one's uniforms and blocks.

        llvmpipe (Mesa 22.3) corrupts its heap when one tessellation program is drawn with
        polygon mode LINE after FILL (or the reverse): "realloc(): invalid next size", or a
        blank image. A program kept for line mode alone is stable, so software renderers draw
        wireframes with this twin.
        """
        if self._twin is None:
            self._twin = Effect(self.context, self.source, varyings=self.varyings)
        return self._share_state(self._twin)

    # -- lifetime -------------------------------------------------------------
    def release(self) -> None:
        if self._vao is not None:
            self._vao.release()
            self._vao = None
        if self._twin is not None:
            self._twin.release()
            self._twin = None
        for twin in self._output_twins.values():
            twin.release()
        self._output_twins.clear()
        if self.program is not None:
            self.program.release()
            self.program = None  # type: ignore[assignment]
            self.context._untrack(self._key)

    def __enter__(self) -> Effect:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


_DTYPES = {
    "float": np.float32,
    "double": np.float64,
    "int": np.int32,
    "uint": np.uint32,
    "bool": np.int32,
}


def coerce(info: UniformInfo, value: Any, declared_length: int | None = None) -> np.ndarray:
    """A user value as the flat, column-major array the uniform takes, or a UniformError."""
    t = info.type
    label = f"uniform '{info.name}' is {t.name}" + (
        f"[{declared_length or info.array_length}]"
        if info.array_length > 1 or declared_length
        else ""
    )
    if isinstance(value, str | bytes) or value is None:
        raise UniformError(f"{label}; cannot set it to {value!r} ({type(value).__name__})")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError):
        raise UniformError(f"{label}; cannot read {value!r} as numbers") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise UniformError(f"{label}; cannot set it to {value!r}")
    per = t.components
    count = info.array_length
    if t.is_matrix and arr.ndim >= 2 and arr.shape[-2:] == (t.rows, t.columns):
        arr = np.swapaxes(arr, -1, -2)  # math convention (rows, columns) -> column-major
    flat = arr.reshape(-1)
    lengths = {per * count}
    if declared_length:
        lengths.add(per * declared_length)
    if flat.size not in lengths:
        want = " or ".join(str(n) for n in sorted(lengths))
        shape = f"{t.rows}x{t.columns} matrix" if t.is_matrix else f"{per} component(s)"
        raise UniformError(
            f"{label} ({shape}); got {flat.size} value(s) {_short(value)}, expected {want}"
        )
    flat = flat[: per * count]
    if t.base in ("int", "uint", "bool"):
        if np.issubdtype(flat.dtype, np.floating) and not np.all(np.mod(flat, 1) == 0):
            raise UniformError(f"{label}; got non-integer {_short(value)}")
        if t.base == "uint" and np.any(flat < 0):
            raise UniformError(f"{label}; got a negative value {_short(value)}")
    return flat.astype(_DTYPES.get(t.base, np.float32))


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) < 60 else text[:57] + "..."
