"""Effect: a linked program with its source map, introspection and checked uniforms."""

from __future__ import annotations

import builtins
import ctypes
import difflib
import re
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from ..errors import Diagnostic, GlslkitWarning, InputError, ShaderError, UniformError
from ..glsltypes import GlslType, glsl_type
from ..source import STAGE_TITLES, Declarations, EffectSource, Stage, parse_log
from ..source._decls import EffectDeclarations
from ..source._lint import endless_loops, interface_mismatches
from ..source._log import parse_link_log
from ._blocks import BlockBinding
from ._counters import Counters
from ._resource import Resource, release_all
from ._target import format_kind
from ._uniforms import _short, _value_setter

if TYPE_CHECKING:
    from ..layout import BlockLayout
    from ._context import Context
    from ._introspect import DriverBlock

_MGL_STAGE_ARGS: dict[Stage, str] = {
    "vertex": "vertex_shader",
    "tess_control": "tess_control_shader",
    "tess_eval": "tess_evaluation_shader",
    "geometry": "geometry_shader",
    "fragment": "fragment_shader",
}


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
    array_length: int = 1


def _same_context(effect: Any, obj: Any, what: str) -> None:
    """UniformError for an object of another Context: GL names are per context, so it would
    read whatever that name means here."""
    other = getattr(obj, "context", None)
    if other is not None and other is not effect.context:
        kind = getattr(obj, "kind", type(obj).__name__)
        raise UniformError(f"{effect.source.name}: {what}: this {kind} belongs to another "
                           "Context; make it in the effect's own")  # fmt: skip


def _check_shape_and_format(info: UniformInfo, texture: Any, declarations: Any) -> None:
    """UniformError where a texture is not the shape its sampler or image takes (a sampler2D
    given an array texture reads nothing), or not the format an image's layout() names (GL
    leaves a mismatched image undefined)."""
    m = re.fullmatch(r"[iu]?(?:sampler|image)(2DArray|2D|3D|Cube|Buffer)(Shadow)?", info.type.name)
    has = getattr(texture, "shape", None)
    if m and has and m.group(1) != has:
        what = {"2D": "gpu.texture", "2DArray": "gpu.texture_stack('2d_array', ...)",
                "3D": "gpu.texture_stack('3d', ...)", "Cube": "gpu.texture_stack('cube', ...)",
                "Buffer": "a texture buffer"}[m.group(1)]  # fmt: skip
        raise UniformError(f"uniform '{info.name}' is {info.type.name}; this texture is {has}: "
                           f"give it {what}")  # fmt: skip
    if info.type.base != "image":
        return
    fmt = str(getattr(texture, "format", ""))
    declared = declarations.image_format(info.name)
    if declared and fmt and declared != fmt:
        raise UniformError(f"uniform '{info.name}' is layout({declared}); this texture is {fmt}: "
                           f"make it {declared} (GL leaves an image of another format undefined)")  # fmt: skip


def _check_kind(info: UniformInfo, texture: Any) -> None:
    """UniformError where a texture's values are not the kind its sampler reads (an isampler
    given floats reads their bits as integers: garbage, not an error, in GL)."""
    fmt = str(getattr(texture, "format", ""))
    if fmt in ("", "depth"):
        return
    has = format_kind(fmt)
    name = info.type.name
    wants = "u" if name.startswith(("usampler", "uimage")) else (
        "i" if name.startswith(("isampler", "iimage")) else "f")  # fmt: skip
    if has != wants:
        kinds = {
            "f": "floats (or normalized 8/16-bit)",
            "i": "signed integers",
            "u": "unsigned integers",
        }
        raise UniformError(f"uniform '{info.name}' is {name}, which reads {kinds[wants]}; the "
                           f"texture is {fmt} ({kinds[has]}): make it "
                           f"{ {'f': 'rgba32f/r8/...', 'i': 'r32i/rgba32i', 'u': 'r32ui/rgba32ui'}[wants] }")  # fmt: skip


class Bindings(dict[str, str]):
    """An effect's `bindings`: uniform (or block member) name -> convention role, as --bind
    gives them. A role glslkit does not have, or a name the effect does not declare, is a
    UniformError naming the roles (or with "did you mean"); a change drops
    the effect's cached draw plans, so the next draw fills the uniform by its new role."""

    def __init__(self, effect: Effect):
        super().__init__()
        self._effect = effect

    def __setitem__(self, name: str, role: str) -> None:
        from ..geometry._conventions import ROLES

        if role not in ROLES:
            close = difflib.get_close_matches(str(role), ROLES, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise UniformError(f"bindings[{name!r}] = {role!r}: no such role{hint} (roles: "
                               f"{', '.join(ROLES)})")  # fmt: skip
        fx = self._effect
        known = (name in fx.uniforms or fx._block_member(name)
                 or fx._anonymous_member(name) is not None
                 or name in fx.declarations.declared_uniforms())  # fmt: skip
        if not known:  # a typo would leave the uniform unfilled, silently
            error = fx._unknown_error(name)
            raise UniformError(f"bindings[{name!r}] = {role!r}: {error.message}",
                               path=error.path, line=error.line)  # fmt: skip
        super().__setitem__(name, role)
        self._changed()

    def __delitem__(self, name: str) -> None:
        super().__delitem__(name)
        self._changed()

    def update(self, *args: Any, **kwargs: Any) -> None:
        """Set several bindings, each checked as one."""
        for k, v in dict(*args, **kwargs).items():
            self[k] = v

    def _changed(self) -> None:
        fx = self._effect
        if not fx._released and getattr(fx, "context", None) is not None:
            fx.context._forget_effect(fx)


class Effect(BlockBinding, Resource):
    """All stages of one effect, linked. Set uniforms with `fx["name"] = value`."""

    kind = "Effect"

    def __init__(self, context: Context, source: EffectSource, *, varyings: Sequence[str] = (),
                 fragment_outputs: Mapping[str, int] | None = None,
                 declarations: Mapping[Stage, Declarations] | None = None):  # fmt: skip
        self.context = context
        self.source = source
        self.declarations: EffectDeclarations = (
            EffectDeclarations(declarations) if declarations is not None
            else EffectDeclarations.of(source)
        )  # fmt: skip
        self.varyings = tuple(varyings)
        self.program = self._link(fragment_outputs)
        self._driver_blocks: dict[str, DriverBlock] | None = None
        try:
            self._lint()
            self._introspect()
        except BaseException:
            self.program.release()
            raise
        self.values: dict[str, Any] = {}
        self.block_values: dict[str, dict[str, Any]] = {}  # block -> member path -> value
        self.bound_blocks: dict[str, tuple[Any, int]] = {}
        self.textures: dict[
            str, tuple[Any, int, str]
        ] = {}  # sampler/image -> (Texture, unit, kind)
        self.bindings: dict[str, str] = Bindings(self)  # uniform or member -> role (--bind)
        self._warned: builtins.set[str] = builtins.set()  # names warned about once
        self._twins: dict[tuple[Any, ...], Effect] = {}
        self._layouts: dict[str, BlockLayout] = {}
        self._overlay: dict[str, object] = {}  # uniform -> the overlay bytes it holds now
        self._auto: dict[str, Any] = {}  # block -> the buffer glslkit made for it
        self._auto_key: dict[str, object] = {}
        self._auto_names: dict[str, frozenset[str]] = {}  # the paths auto_blocks last checked
        self.version = 0  # bumped on every user write: relinked twins copy values when it moves
        self.keys_version = 0  # bumped when a uniform gets its first value: draw plans re-check
        self._epoch = 0  # bumped on anything a draw plan's fast path depends on
        self._debug: Any = None  # a DebugBuffer when compiled with debug=True
        self._own(context, source.name)

    # -- printf and probes ----------------------------------------------------
    def debug_select(
        self,
        *,
        pixel: Sequence[int] | None = None,
        vertex: int | None = None,
        patch: int | None = None,
        invocation: Sequence[int] | None = None,
    ) -> None:
        """Which invocations write printf records (None: all): a pixel as gl_FragCoord counts
        (x, y from the bottom-left), a vertex id, a patch (gl_PrimitiveID), a compute
        invocation. No recompile: they are uniforms."""
        if self._debug is None:
            raise UniformError(f"{self.source.name} was not compiled with debug=True")
        for name, value in (("_gk_pixel", pixel), ("_gk_vertex", vertex), ("_gk_patch", patch),
                            ("_gk_invocation", invocation)):  # fmt: skip
            if name in self.uniforms:
                if value is None:
                    value = {"_gk_pixel": (-1, -1), "_gk_invocation": (-1, -1, -1)}.get(name, -1)
                self[name] = value

    def debug_records(self) -> Any:
        """What printf calls and probes wrote since the last call (a DebugOutput); clears them."""
        if self._debug is None:
            raise UniformError(f"{self.source.name} was not compiled with debug=True")
        return self._debug.read()

    # -- compiling ------------------------------------------------------------
    def _link(
        self, fragment_outputs: Mapping[str, int] | None
    ) -> moderngl.Program | moderngl.ComputeShader:
        mgl = self.context.mgl
        stages = self.source.stages
        self.context._activate()
        mark = self.context.gl.names_from()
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
            self.context.gl.reap(mark)  # moderngl leaves the failed program and its shaders
            raise self._diagnose(str(exc)) from None
        except KeyError as exc:  # moderngl's own #include handling, should a line reach it
            raise ShaderError(f"{self.source.name}: {exc.args[0]}", []) from None

    def _diagnose(self, message: str) -> ShaderError:
        """Compile every stage alone to collect every error, then fall back to the link log;
        the source's notes on #version come after (they often explain the errors)."""
        error = self._diagnose_stages(message)
        notes = []
        for text in self.source.notes:
            if "#version" in text:
                path, _, rest = text.partition(": ")
                notes.append(Diagnostic("note", rest, path) if rest else Diagnostic("note", text))
        if not notes:
            return error
        return ShaderError(error.summary, [*error._diagnostics, *notes])

    def _diagnose_stages(self, message: str) -> ShaderError:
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
            files = list(
                dict.fromkeys(d.path for d in diagnostics if d.path and d.severity == "error")
            )
            where = ", ".join(files) or self.source.name
            return ShaderError(
                f"{where}: {n} error{'s' * (n != 1)} in the {', '.join(failed)}", diagnostics
            )

        log = message.split("GLSL Linker failed", 1)[-1]
        found = parse_link_log(log, self.source.stages, self.declarations)
        files = [st.files[1] for s, st in self.source.stages.items()
                 if s not in self.source.supplied and len(st.files) > 1]  # fmt: skip
        linked = " + ".join(dict.fromkeys(files)) or self.source.name
        return ShaderError(f"{linked}: linking failed", found)

    def _lint(self) -> None:
        """What a driver accepts but cannot run: an endless loop, stages whose interfaces
        disagree (see source._lint)."""

        found = [d for st in self.source.stages.values() for d in endless_loops(st)]
        if found:
            where = ", ".join(dict.fromkeys(d.path for d in found if d.path)) or self.source.name
            raise ShaderError(f"{where}: {len(found)} endless loop{'s' * (len(found) > 1)}", found)
        found = interface_mismatches(self.source, self.declarations)
        if found:
            where = ", ".join(dict.fromkeys(d.path for d in found if d.path)) or self.source.name
            raise ShaderError(
                f"{where}: linking failed: the stages' interfaces do not match", found
            )

    def _introspect(self) -> None:

        self.uniforms: dict[str, UniformInfo] = {}
        self.attributes: dict[str, AttributeInfo] = {}
        self.blocks: dict[str, Any] = {}
        for name in self.program:
            member = self.program[name]
            if isinstance(member, moderngl.Uniform):
                gl_type: int = member.gl_type  # type: ignore[attr-defined]  # not in moderngl's stubs
                self.uniforms[name] = UniformInfo(
                    name, glsl_type(gl_type), member.array_length, member.location
                )
            elif isinstance(member, moderngl.Attribute) and not name.startswith("gl_"):
                gl_type = member.gl_type  # type: ignore[attr-defined]
                self.attributes[name] = AttributeInfo(
                    name, glsl_type(gl_type), member.location, member.array_length
                )
            elif isinstance(member, moderngl.UniformBlock | moderngl.StorageBlock):
                self.blocks[name] = member
        if self.blocks:  # moderngl lists an array of blocks once; the driver names each element
            self.blocks = dict(self.driver_blocks())
        self._setters: dict[str, Callable[[Any], None]] = {}
        self.units: dict[str, int] = {}
        self._assign_units()
        self.counters = Counters(self)  # atomic counters: buffers bound at every draw

    def _assign_units(self) -> None:
        """Each sampler (and image) its own unit, so two samplers of different kinds never share
        unit 0 (GL_INVALID_OPERATION at the draw); layout(binding = N) is kept."""
        limit = self.context.caps.limit("GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS")
        gl = self.context.gl
        for base in ("sampler", "image"):
            names = [n for n, u in self.uniforms.items() if u.type.base == base]
            explicit = {n: b for n in names if (b := self._explicit_binding(n)) is not None}
            taken = {
                b + k for n, b in explicit.items() for k in range(self.uniforms[n].array_length)
            }
            unit = 0
            for n in names:
                if n in explicit:
                    self.units[n] = explicit[n]
                    continue
                while any(unit + k in taken for k in range(self.uniforms[n].array_length)):
                    unit += 1
                count = self.uniforms[n].array_length
                if base == "sampler" and unit + count > limit:
                    raise InputError(
                        f"{self.source.name}: more samplers than the driver's "
                        f"GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS ({limit})"
                    )
                self.units[n] = unit
                # raw GL: moderngl writes wrong values for the image types it does not know
                # (imageBuffer, uimage*...)
                units = (ctypes.c_int * count)(*range(unit, unit + count))
                gl.glProgramUniform1iv(self.program.glo, self.uniforms[n].location, count, units)
                taken |= set(range(unit, unit + count))
                unit += count

    def _explicit_binding(self, name: str) -> int | None:
        for d in self.declarations.values():
            u = d.uniforms.get(name)
            if u is not None and u.binding is not None:
                return u.binding
        return None

    # -- what the effect declares -------------------------------------------
    @property
    def stages(self) -> tuple[Stage, ...]:
        """The effect's stages in pipeline order: 'vertex', 'tess_control', 'tess_eval',
        'geometry', 'fragment' (those it has), or 'compute'."""
        return tuple(self.source.stages)

    @property
    def has_tessellation(self) -> bool:
        """Whether the effect has a tessellation evaluation stage (its draws are then patches)."""
        return "tess_eval" in self.source.stages

    @property
    def is_compute(self) -> bool:
        """Whether the effect is a compute shader: run it with dispatch(); drawing it is an
        InputError."""
        return self.source.is_compute

    @property
    def writes_point_size(self) -> bool:
        """Whether a stage before the rasterizer writes gl_PointSize (glslkit then enables
        GL_PROGRAM_POINT_SIZE; without it, core GL ignores the write)."""
        return any(
            re.search(r"\bgl_PointSize\s*=", st.text)
            for stage, st in self.source.stages.items()
            if stage not in ("fragment", "compute")
        )

    # -- uniforms -------------------------------------------------------------
    def __contains__(self, name: str) -> bool:
        return name in self.uniforms

    def __getitem__(self, name: str) -> Any:
        """The value GL holds for uniform `name`, read back with glGetUniform: a float, int or
        bool (a float uniform set to 1 reads 1.0), a tuple for vectors and matrices (matrices
        flat, column-major), a list for arrays. A sampler or image gives the Texture bound to
        it; a block member (`Block.x`) or struct member gives the value set (blocks live in
        buffers: read them with BlockBuffer.read). UniformError for a name the effect does not
        have."""
        self._alive()
        info = self.uniforms.get(name)
        if info is not None and info.type.base not in ("sampler", "image"):
            ctx = self.context
            if ctx._current is not ctx:
                ctx._activate()
            try:
                return self.program[name].value
            except (KeyError, moderngl.Error, NotImplementedError, ValueError):
                pass  # a type moderngl cannot read back: the value given
        if name in self.values:
            return self.values[name]
        if name in self.uniforms:
            return self.program[name].value
        if name in self.declarations.declared_uniforms():
            raise UniformError(f"{self.source.name}: uniform '{name}' is declared but the driver "
                               "optimised it out (no stage reads it): it has no value to read")  # fmt: skip
        raise self._unknown_error(name)

    def __setitem__(self, name: str, value: Any) -> None:
        """fx[name] = value: a uniform (a number, sequence or array of its type; a matrix as
        (rows, columns) in math convention or flat column-major), a Texture or texture unit (int)
        for a sampler or image, `Block.member` for a block member, a dict (a list of them, a
        structured array) for a struct. A uniform the driver optimised out: GlslkitWarning, no
        effect. UniformError for an unknown name or a value of the wrong type, shape or range."""
        if self._released:
            self._alive()
        setter = self._setters.get(name)
        if setter is None and name not in self.uniforms and self._struct_members(name):
            self._set_struct(name, value)
            return
        if setter is None:
            setter = self._setter(name)
            if setter is None:
                return
        ctx = self.context
        if ctx._current is not ctx:
            ctx._activate()
        setter(value)
        if name not in self.values:
            self.keys_version += 1
            self._epoch += 1
        self.values[name] = value
        if self._overlay:
            self._overlay.pop(name, None)
        self.version += 1

    def set(self, values: Mapping[str, Any]) -> None:
        """Several uniforms (or block members) at once: fx[name] = value for each."""
        for k, v in values.items():
            self[k] = v

    def unset(self, name: str) -> None:
        """Forget the value given for `name`: a draw needs it set again (or filled by a
        convention). The GL uniform keeps its bits until then; a no-op for a name never set."""
        if self.values.pop(name, None) is not None or name in self._overlay:
            self._overlay.pop(name, None)
            self.keys_version += 1
            self._epoch += 1
            self.version += 1

    def _setter(self, name: str) -> Callable[[Any], None] | None:
        info = self.uniforms.get(name)
        if info is None:
            if self._block_member(name):
                return self._block_setter(name)
            block = self._anonymous_member(name)  # a member of a block without an instance
            if block is not None:
                return self._block_setter(f"{block}.{name}")
            struct = self._struct_members(name)
            if struct:
                raise UniformError(
                    f"{self.source.name}: uniform '{name}' is a struct; set its members: "
                    + ", ".join(f"{m}=..." for m in struct)
                )
            whole = re.sub(r"\[\d+\]$", "", name)  # aa[1][2] -> aa[1], the driver's name
            info = self.uniforms.get(whole)
            declared = self._declared_length(whole)
            if whole != name and info is not None and info.type.base in ("sampler", "image"):
                index = int(name[len(whole) + 1 : -1])
                length = declared or info.array_length  # the driver drops the unused tail
                if not 0 <= index < length:
                    path, line = self._declared_in_users_file(whole)
                    raise UniformError(f"'{name}': {info.type.name} {whole} holds {length} "
                                       f"(elements 0..{length - 1})",
                                       path=path or self.source.name, line=line)  # fmt: skip
                if index >= info.array_length:  # declared, never read: the driver dropped it
                    self._warn_inactive(name)
                    return None
                return self._texture_setter(info, index)
            if whole != name and info is not None and (declared or info.array_length > 1):
                path, line = self._declared_in_users_file(whole)
                raise UniformError(f"uniform '{whole}' is an array "
                                   f"({info.type.name}[{declared or info.array_length}]); set it "
                                   f"whole ({whole}=...), not '{name}'",
                                   path=path or self.source.name, line=line)  # fmt: skip
            if self.declarations.declares_path(name):  # declared, and the driver dropped it
                self._warn_inactive(name)
                return None
            raise self._unknown_error(name)
        if info.type.base in ("sampler", "image"):
            setter = self._texture_setter(info)
        else:
            setter = _value_setter(self.program[name], info, self._declared_length(name))
        self._setters[name] = setter
        return setter

    def _texture_setter(self, info: UniformInfo, index: int | None = None) -> Callable[[Any], None]:
        """Binds a Texture (or, for a whole sampler, a texture unit) to sampler `info`, or to
        its element `index` of an array of samplers (each element has its own unit: the
        array's first unit + index). A whole array also takes a list of Textures, one each."""
        # an array's elements are bound by their own names ('shadows[1]'); a Texture given to
        # the array's name goes to its element 0
        key = info.name if info.array_length == 1 else f"{info.name}[{index or 0}]"

        def set_texture(value: Any) -> None:
            unit = self.units[info.name] + (index or 0)
            if (index is None and info.array_length > 1 and isinstance(value, list | tuple)
                    and all(hasattr(v, "tex") for v in value)):  # fmt: skip
                if len(value) > info.array_length:
                    raise UniformError(f"uniform '{info.name}' holds {info.array_length} "
                                       f"{info.type.name}s; {len(value)} textures were given")  # fmt: skip
                for i, v in enumerate(value):
                    self[f"{info.name}[{i}]"] = v
                return
            if hasattr(value, "tex"):  # a Texture: it goes to this sampler's own unit
                value._alive()
                _same_context(self, value, f"uniform '{key}'")
                _check_kind(info, value)
                _check_shape_and_format(info, value, self.declarations)
                self.textures[key] = (value, unit, info.type.base)
                self._epoch += 1
                return
            if index is not None:
                raise UniformError(f"uniform '{key}': set an element of a sampler array to a Texture, "
                                   f"not {_short(value)}")  # fmt: skip
            if not isinstance(value, int | np.integer) or isinstance(value, bool):
                raise UniformError(
                    f"uniform '{info.name}' is {info.type.name}; set it to a Texture or a texture "
                    f"unit (int), not {_short(value)}"
                )
            limit = self.context.caps.limit("GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS")
            if not 0 <= int(value) < limit:
                raise UniformError(
                    f"uniform '{info.name}': texture unit {int(value)} is outside 0..{limit - 1} "
                    "(GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS)"
                )
            self.textures.pop(info.name, None)
            for k in [k for k in self.textures if k.startswith(f"{info.name}[")]:
                del self.textures[k]  # an array's elements: the unit given is the caller's now
            self._epoch += 1
            self.units[info.name] = int(value)
            self.program[info.name].value = int(value)

        return set_texture

    def unbound_samplers(self, names: Iterable[str] | None = None) -> list[str]:
        """The active sampler and image uniforms (of `names`, default all) with nothing bound:
        no Texture and no unit given; an array of them by each element not bound ('maps[1]'),
        or by its name where no element is."""
        out: list[str] = []
        for n in self.uniforms if names is None else names:
            u = self.uniforms[n]
            given = self.values.get(n)
            if u.type.base not in ("sampler", "image") or isinstance(given, int | np.integer):
                continue  # a texture unit given: what is bound there is the caller's
            if u.array_length == 1:
                out += [] if n in self.textures else [n]
                continue
            free = [f"{n}[{i}]" for i in range(u.array_length) if f"{n}[{i}]" not in self.textures]
            out += [n] if len(free) == u.array_length else free
        return out

    def _set_struct(self, name: str, value: Any) -> None:
        """A struct (or an array of structs) from a dict, a list of dicts, or a structured
        numpy array: each member set by its path ('lights[1].color'). UniformError naming the
        array length when there are more elements than the array holds."""
        if isinstance(value, np.ndarray) and value.dtype.names:
            value = [{k: row[k] for k in value.dtype.names} for row in np.atleast_1d(value)]
        if isinstance(value, dict):
            for member, v in value.items():
                self[f"{name}.{member}"] = v
            return
        if isinstance(value, list | tuple) and all(isinstance(v, dict) for v in value):
            length = self._declared_length(name)
            if length is not None and len(value) > length:
                raise UniformError(f"{self.source.name}: uniform '{name}' holds {length} elements; "
                                   f"{len(value)} were given")  # fmt: skip
            for i, element in enumerate(value):
                self._set_struct(f"{name}[{i}]", element)
            return
        raise UniformError(
            f"{self.source.name}: uniform '{name}' is a struct; give its members by name "
            '({"member": value}, a list of those for an array, a structured .npy or a .json file), '
            "or set them one by one: "
            + ", ".join(f"{m}=..." for m in self._struct_members(name)[:4])
        )

    def _struct_members(self, name: str) -> list[str]:
        prefix = name + "."
        direct = [n for n in self.uniforms if n.startswith(prefix) or n.startswith(name + "[")]
        return direct

    def _warn_inactive(self, name: str) -> None:
        if name not in self._warned:
            self._warned.add(name)
            warnings.warn(
                f"{self.source.name}: uniform '{name}' is declared in source but inactive "
                "(the driver optimised it out); setting it has no effect",
                GlslkitWarning,
                stacklevel=4,
            )

    def _declared_in_users_file(self, name: str) -> tuple[str | None, int | None]:
        """(file, line) declaring `name` when that is one of the user's files (not glslkit's
        own text: the Shadertoy prelude, a supplied stage); (None, None) otherwise."""
        path, line = self.declarations.declared_at(name)
        if path is None or path.startswith("<glslkit"):
            return None, None
        return path, line

    def _unknown_error(self, name: str) -> UniformError:
        """ "no uniform NAME; did you mean ...?", at the file and line declaring the name it
        suggests (the effect's first file is not always the one: lights.vs + lights.fs)."""
        bare = {m.name for d in self.declarations.values() for b in d.blocks
                if b.kind in ("uniform", "buffer") and not b.instance for m in b.members}  # fmt: skip
        names = sorted(set(self.uniforms) | set(self.declarations.declared_uniforms()) | bare)
        close = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        known = ", ".join(names) or "none"
        message = f"no uniform '{name}'{hint} (uniforms: {known})"
        path, line = self._declared_in_users_file(close[0]) if close else (None, None)
        return UniformError(message, path=path or self.source.name, line=line)

    def _declared_length(self, name: str) -> int | None:
        for d in self.declarations.values():
            u = d.uniforms.get(name)
            if u and u.dims and isinstance(u.dims[0], int):
                return u.dims[0]
        return None

    def unset_uniforms(self) -> list[UniformInfo]:
        """Active uniforms with no value: not set, no initializer in source."""
        return [
            u
            for n, u in self.uniforms.items()
            if n not in self.values and not self.declarations.has_initializer(n)
        ]

    # -- relinked twins -------------------------------------------------------
    def _twin(self, *, fragment_outputs: Mapping[str, int] | None = None,
             varyings: Sequence[str] | None = None, tag: str = "",
             source: EffectSource | None = None) -> Effect:  # fmt: skip
        """This effect linked again (outputs bound by name, other varyings, or a tag of its own;
        with `source`, other stage texts under that tag), cached, with this one's uniforms,
        textures and blocks."""
        key = (tuple(sorted((fragment_outputs or {}).items())),
               tuple(self.varyings if varyings is None else varyings), tag)  # fmt: skip
        twin = self._twins.get(key)
        if twin is None or twin.released:
            twin = Effect(self.context, source or self.source,
                          varyings=self.varyings if varyings is None else varyings,
                          fragment_outputs=fragment_outputs, declarations=self.declarations)  # fmt: skip
            twin.bindings = self.bindings
            twin.counters.release()  # the twin counts into this effect's counters
            twin.counters, twin._counters_shared = self.counters, True
            self._twins[key] = twin
        return self._share_state(twin)

    def _wire(self) -> Effect:
        """This effect with glslkit's one-colour fragment stage: its own geometry drawn as the
        wireframe overlay (cached, sharing this one's state)."""
        from ..source import wire_source

        return self._twin(tag="wire", source=wire_source(self.source))

    def _with_outputs(self, mapping: Mapping[str, int]) -> Effect:
        """This effect linked with fragment outputs bound by name (setFragDataLocation), cached."""
        return self._twin(fragment_outputs=mapping)

    def _share_state(self, twin: Effect) -> Effect:
        """Give a relinked twin this effect's uniforms, textures and blocks (when changed)."""
        if twin._synced == self.version and twin is not self:
            return twin
        for name, value in self.values.items():
            if name in twin.uniforms:
                twin[name] = value
            elif twin._block_member(name):
                try:  # a block the twin's stages do not use (a fragment-only block: the overlay)
                    twin[name] = value
                except UniformError:
                    continue
        for name, (texture, _unit, _kind) in self.textures.items():
            if name.split("[")[0] in twin.uniforms:  # an element of a sampler array too
                twin[name] = texture
        for name, (buffer, _binding) in self.bound_blocks.items():
            if name in twin.blocks:
                twin.bind_block(name, buffer)
        twin.block_values = self.block_values
        twin._synced = self.version
        return twin

    _synced = -1
    _counters_shared = False  # a twin counts into its effect's buffers

    # -- lifetime -------------------------------------------------------------
    def read_counters(self) -> dict[str, int | list[int]]:
        """Every atomic counter's value now, by name (an array of counters as a list); {}
        for an effect without counters. They count from 0 until reset_counters()."""
        self._alive()
        self.context._activate()
        return self.counters.read() if self.counters else {}

    def reset_counters(self) -> None:
        """Every atomic counter back to 0."""
        self._alive()
        self.context._activate()
        self.counters.reset()

    def _free(self) -> None:
        self._epoch += 1
        if self._debug is not None:
            self._debug.release()
        if not self._counters_shared:
            self.counters.release()
        release_all(*self._twins.values(), *self._auto.values())
        self._auto.clear()
        self._twins.clear()
        self.context._forget_effect(self)
        self.program.release()
