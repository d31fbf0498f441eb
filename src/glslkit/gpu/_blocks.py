"""Uniform and storage blocks of an Effect: found by name, laid out (glslkit's std140/std430,
the driver's offsets for shared/packed), bound to buffers at binding points, members set by
path (`fx["Light.color"] = ...`)."""

from __future__ import annotations

import difflib
import re
import warnings
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from ..errors import GlslkitWarning, InputError, UniformError

if TYPE_CHECKING:
    from ..layout import BlockLayout
    from ..source import Declarations, EffectSource
    from ..source._decls import EffectDeclarations
    from ._context import Context
    from ._counters import Counters
    from ._introspect import DriverBlock


class BlockBinding:
    """The block half of Effect (a mixin: the attributes are the Effect's own)."""

    context: Context
    source: EffectSource
    program: Any  # moderngl.Program | moderngl.ComputeShader
    declarations: EffectDeclarations
    blocks: dict[str, Any]  # driver name -> block info (Effect._introspect)
    bound_blocks: dict[str, tuple[Any, int]]
    block_values: dict[str, dict[str, Any]]
    textures: dict[str, tuple[Any, int, str]]
    uniforms: dict[str, Any]
    _layouts: dict[str, BlockLayout]
    _driver_blocks: dict[str, DriverBlock] | None
    _epoch: int
    counters: Counters

    if TYPE_CHECKING:  # the Effect's own (declared here for the type checker only)

        @property
        def is_compute(self) -> bool: ...

        def _alive(self) -> None: ...

    def block_decl(self, name: str) -> tuple[Declarations, Any] | None:
        """(declarations, BlockDecl) of block `name` ('Transform', 'Transform[1]', or the
        instance name)."""
        base = re.sub(r"\[\d+\]$", "", name)
        for decls in self.declarations.values():
            for b in decls.blocks:
                if base in (b.name, b.instance):
                    return decls, b
        return None

    def block_name(self, name: str) -> str:
        """The driver's name for a block given by its name, its instance name or an element."""
        if name in self.blocks:
            return name
        found = self.block_decl(name)
        if found is not None:
            decl = found[1]
            index = re.search(r"\[\d+\]$", name)
            candidate = decl.name + (index.group(0) if index else "")
            if candidate in self.blocks:
                return str(candidate)
            if not index and f"{decl.name}[0]" in self.blocks:
                elements = sorted(n for n in self.blocks if n.startswith(decl.name + "["))
                raise UniformError(
                    f"{self.source.name}: block '{name}' is an array; name an element "
                    f"({', '.join(elements)})"
                )
        close = difflib.get_close_matches(name, list(self.blocks), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise UniformError(
            f"{self.source.name}: no active block '{name}'{hint} "
            f"(blocks: {', '.join(self.blocks) or 'none'})"
        )

    def block_layout(self, name: str) -> BlockLayout:
        """The layout of block `name`: glslkit's own for std140/std430, the driver's offsets for
        shared and packed blocks (on the same member tree, so pack/unpack work the same).

        A std140/std430 block the driver places otherwise than the rules (NVIDIA 580 puts the
        member after an array of dmat3 or dmat4 16 bytes early in std140) takes the driver's
        offsets, with a GlslkitWarning naming the first member moved: the shader reads what
        is set here, and other drivers place it by the rules."""

        key = self.block_name(name)
        if key in self._layouts:
            return self._layouts[key]
        found = self.block_decl(key)
        if found is None:
            raise UniformError(
                f"{self.source.name}: block '{key}' is active but glslkit could not read its declaration"
            )
        decls, decl = found
        from ..layout import driver_layout, layout_block  # 3.4 ms: only effects with blocks

        if decl.layout in ("std140", "std430"):
            layout = self._as_the_driver_places(layout_block(decls, decl))
        else:
            structure = layout_block(decls, replace(decl, layout="std140"), "std140")
            blocks = self.driver_blocks()
            info = blocks[key]
            members = info.members
            if not members and "[" in key:  # an instance array: the driver lists the members
                base = key.split("[")[0]  # ("B.u") once, under one element; all share them
                members = next((b.members for n, b in blocks.items()
                                if n.split("[")[0] == base and b.members), members)  # fmt: skip
            layout = driver_layout(replace(structure, decl=decl), members, info.size)
        self._layouts[key] = layout
        return layout

    def _as_the_driver_places(self, layout: BlockLayout) -> BlockLayout:
        """`layout` (by the rules), or the driver's offsets on its member tree where the driver
        puts a member elsewhere; warns once then."""
        from ..layout import driver_layout
        from ._introspect import member_differences

        info = self.driver_blocks().get(layout.name)
        placed = ("offset", "array stride", "matrix stride", "row_major")
        moved = [d for d in member_differences(layout, info) if d[1] in placed] if info else []
        if not moved or info is None:
            return layout
        member, what, ours, theirs = moved[0]
        more = f" (and {len(moved) - 1} more)" if len(moved) > 1 else ""
        warnings.warn(
            f"{self.source.name}: block '{layout.name}': this driver ({self.context.caps.renderer}) "
            f"puts {member} at {what} {theirs}, where {layout.std} puts it at {ours}{more}. "
            "glslkit packs the block at the driver's offsets, so the shader reads what is set; "
            "other drivers follow the rules (`glslkit layout --verify FILE` lists every difference)",
            GlslkitWarning,
            stacklevel=4,
        )
        # members the driver does not list (unused ones) stay where the rules put them
        placed_at: dict[str, Any] = {leaf.name: leaf for leaf in layout.leaves(every_element=True)}
        placed_at.update(info.members)
        return driver_layout(layout, placed_at, max(info.size, layout.size))

    def bind_block(self, name: str, buffer: Any) -> None:
        """Attach a BlockBuffer (or a raw Buffer) to the block `name` at its binding point;
        UniformError for anything else or one of another Context."""
        self._alive()
        self.context._activate()
        key = self.block_name(name)
        if not hasattr(buffer, "bind") or not hasattr(buffer, "size"):
            raise UniformError(f"{self.source.name}: block '{key}' takes a BlockBuffer or a Buffer "
                               f"(gpu.buffer(data)), not {type(buffer).__name__}")  # fmt: skip
        other = getattr(buffer, "context", None)
        if other is not None and other is not self.context:
            raise UniformError(f"{self.source.name}: block '{key}': this buffer belongs to another "
                               "Context; make it in the effect's own")  # fmt: skip
        info = self.driver_blocks()[key]
        need, per = self._bytes_needed(key, info)
        if buffer.size < need:
            more = f" plus {per} bytes per element of its runtime-sized array" if per else ""
            raise UniformError(
                f"block '{key}' needs {need} bytes{more}; the buffer has {buffer.size}"
            )
        explicit = self._explicit_bindings()
        taken = {b for (k, n), b in explicit.items() if k == info.kind and n != key}
        taken |= {
            b
            for n, (_, b) in self.bound_blocks.items()
            if n != key and self.driver_blocks()[n].kind == info.kind
        }
        binding = self.context._binding_for(info.kind, key, explicit.get((info.kind, key)), taken)
        gl = self.context.gl
        if info.kind == "uniform":
            gl.glUniformBlockBinding(self.program.glo, info.index, binding)
        else:
            gl.glShaderStorageBlockBinding(self.program.glo, info.index, binding)

        self.bound_blocks[key] = (buffer, binding)
        self._epoch += 1

    def _bytes_needed(self, key: str, info: Any) -> tuple[int, int]:
        """(least bytes, bytes per element of a runtime-sized last member or 0) of a block: a
        buffer block ending in `T v[]` takes any whole number of elements after its fixed part
        (none included: v.length() is then 0), so its driver size (one element) is not a floor."""
        if info.kind != "buffer":
            return info.size, 0
        try:
            layout = self.block_layout(key)
        except (UniformError, InputError):  # no readable declaration: the driver's size it is
            return info.size, 0
        last = layout.fields[-1] if layout.fields else None
        if last is None or not last.dims or last.dims[0] is not None:
            return info.size, 0
        return last.offset, last.strides[0]

    def _explicit_bindings(self) -> dict[tuple[str, str], int]:
        """(kind, block name) -> N for every block the source declares with layout(binding = N)."""
        out: dict[tuple[str, str], int] = {}
        for d in self.declarations.values():
            for (kind, name), binding in d.bindings().items():
                out[(kind, name)] = binding
                for n in self.blocks:  # arrays of blocks take consecutive points
                    m = re.fullmatch(re.escape(name) + r"\[(\d+)\]", n)
                    if m:
                        out[(kind, n)] = binding + int(m.group(1))
        return out

    def swap_block(self, name: str, buffer: Any) -> None:
        """Put another buffer of the same size at a bound block's binding (ping-pong), without checks."""
        if name not in self.bound_blocks:  # an instance name, or a block never bound
            name = self.block_name(name)
            if name not in self.bound_blocks:
                raise UniformError(f"block '{name}' is not bound: bind_block it before swapping")
        _old, binding = self.bound_blocks[name]
        self.bound_blocks[name] = (buffer, binding)

    def unbind_block(self, name: str) -> None:
        """Forget the buffer bind_block attached to block `name` (or its instance name): later
        draws use the buffer glslkit fills from the members set by name. A no-op for a block
        not bound."""
        try:
            name = self.block_name(name)
        except UniformError:
            return
        self.bound_blocks.pop(name, None)
        self._epoch += 1

    def _block_member(self, name: str) -> bool:
        head = re.split(r"[.\[]", name, maxsplit=1)[0]
        return "." in name and self.block_decl(head) is not None

    def _anonymous_member(self, name: str) -> str | None:
        """The block whose member `name` is ('exposure', 'lights[1].position'), where that
        block has no instance name (GLSL then names its members bare) and it is the only one
        with a member of that name; else None."""
        head = re.split(r"[.\[]", name, maxsplit=1)[0]
        found = {b.name for d in self.declarations.values() for b in d.blocks
                 if b.kind in ("uniform", "buffer") and not b.instance
                 and any(m.name == head for m in b.members)}  # fmt: skip
        if len(found) != 1:
            return None
        block = found.pop()
        return block if block in self.blocks else None

    def _block_setter(self, name: str) -> Callable[[Any], None]:
        """`Block.member`, `instance.member` or `block[1].member`: stored for the block's buffer,
        which the draw plan makes and binds when no buffer was bound by hand."""
        m = re.match(r"([A-Za-z_]\w*)(\[\d+\])?\.(.+)$", name)
        if not m:
            raise UniformError(f"{self.source.name}: cannot read '{name}' as BLOCK.MEMBER")
        key = self.block_name(m.group(1) + (m.group(2) or ""))
        found = self.block_decl(m.group(1))
        head = re.split(r"[.\[]", m.group(3), maxsplit=1)[0]
        members = [mm.name for mm in found[1].members] if found is not None else []
        if members and head not in members:  # a typo found now, not at the draw
            close = difflib.get_close_matches(head, members, n=1)
            hint = f"; did you mean '{m.group(1)}.{close[0]}'?" if close else ""
            raise UniformError(f"{self.source.name}: block '{m.group(1)}' has no member '{head}'"
                               f"{hint} (members: {', '.join(members)})")  # fmt: skip

        def set_member(value: Any) -> None:
            self.block_values.setdefault(key, {})[m.group(3)] = value

        return set_member

    def _use_blocks(self) -> None:
        """Before a draw or dispatch: every active block has a buffer at its binding, every
        texture is on its unit."""
        missing = [n for n in self.blocks if n not in self.bound_blocks]
        if missing:
            first = missing[0]
            block = self.blocks[first]
            storage = getattr(block, "kind", None) == "buffer" or isinstance(
                block, moderngl.StorageBlock
            )
            many = len(missing) > 1
            whose = "each one's" if many else "its"
            how = (f"give {'each' if many else 'it'} data (--buffer {first}=FILE.npy, or a size in "
                   f"bytes: --buffer {first}=1024; fx.bind_block('{first}', buffer))" if storage else
                   f"set {whose} members (--set {first}.MEMBER=VALUE, or "
                   f"fx['{first}.member'] = ...) or bind one with fx.bind_block('{first}', buffer)")  # fmt: skip
            kind = "storage block" if storage else "uniform block"
            path, line = self.declarations.declared_at(first)
            if path is None or path.startswith("<"):  # SPIRV-Cross's text of a Vulkan shader
                path, line = self.source.first_use(first) or (path, line)
            raise UniformError(
                f"{kind}{'s' * (len(missing) > 1)} {', '.join(missing)} "
                f"ha{'ve' if len(missing) > 1 else 's'} no buffer bound; {how}",
                path=path or self.source.name,
                line=line,
            )
        ctx = self.context
        blocks = self.driver_blocks()
        for name, (buffer, binding) in self.bound_blocks.items():
            buffer.bind(binding, blocks[name].kind)
        for name, (texture, unit, kind) in self.textures.items():
            if getattr(texture, "released", False):
                from ._resource import ReleasedError

                raise ReleasedError(f"{self.source.name}: the texture bound to '{name}' was "
                                    "released; bind another before drawing")  # fmt: skip
            if kind == "image":
                texture.bind_image(unit)
            else:
                ctx.state.use_texture(unit, texture)
        if self.counters:
            self.counters.bind()

    def dispatch(self, x: int, y: int = 1, z: int = 1, *, barrier: bool = True) -> None:
        """Run a compute effect over x * y * z work groups (0 along any axis runs nothing), with
        its textures and blocks bound. InputError for a count that is not a whole number, is
        negative or is past GL_MAX_COMPUTE_WORK_GROUP_COUNT on its axis."""
        self._alive()
        if not self.is_compute:
            raise InputError(
                f"{self.source.name} has no compute shader; draw it into a target instead"
            )
        self.context._activate()
        groups = check_groups(self.context, (x, y, z))
        if 0 in groups:
            return
        from ._plan import auto_blocks

        auto_blocks(self)  # type: ignore[arg-type]  # self is an Effect
        self._use_blocks()
        self.program.run(*groups)
        if barrier:
            self.context.gl.glMemoryBarrier(0xFFFFFFFF)  # GL_ALL_BARRIER_BITS

    @property
    def fragment_only(self) -> frozenset[str]:
        """Uniforms only the fragment shader reads (the driver's GL_REFERENCED_BY_*), which a
        capture never needs."""
        from ._introspect import fragment_only

        if self._fragment_only is None:
            self.context._activate()
            self._fragment_only = fragment_only(self.context.gl, self.program.glo)
        return self._fragment_only

    _fragment_only: frozenset[str] | None = None

    def driver_blocks(self) -> dict[str, DriverBlock]:
        """Every active block with the driver's size and member offsets (any layout)."""
        from ._introspect import driver_blocks

        if self._driver_blocks is None:
            self.context._activate()
            self._driver_blocks = driver_blocks(self.context.gl, self.program.glo)
        return self._driver_blocks

    def fragment_locations(self) -> dict[str, int]:
        """Each declared fragment output's location in the linked program (-1 if inactive)."""
        d = self.declarations.get("fragment")
        if d is None or self.is_compute:
            return {}
        gl = self.context.gl
        return {
            name: gl.glGetFragDataLocation(self.program.glo, name.encode()) for name in d.outputs
        }


def check_groups(context: Any, groups: Any) -> tuple[int, int, int]:
    """(x, y, z) work-group counts as ints: whole, 0 or more, within the driver's
    GL_MAX_COMPUTE_WORK_GROUP_COUNT on each axis; InputError naming the one that is not."""
    x, y, z = groups
    if any(isinstance(n, bool) or not isinstance(n, int | np.integer) for n in (x, y, z)):
        raise InputError(f"dispatch({x!r}, {y!r}, {z!r}): work-group counts are whole numbers")
    out = (int(x), int(y), int(z))
    if min(out) < 0:
        raise InputError(f"dispatch {x}x{y}x{z}: a work-group count cannot be negative")
    limit = tuple(context.mgl.info.get("GL_MAX_COMPUTE_WORK_GROUP_COUNT") or (65535,) * 3)
    for axis, (n, most) in enumerate(zip(out, limit, strict=False)):
        if n > most:
            raise InputError(f"{n} work groups along {'xyz'[axis]}: this driver runs at most {most} "
                             "(GL_MAX_COMPUTE_WORK_GROUP_COUNT); raise the shader's local_size, or "
                             "spread the groups over the other axes")  # fmt: skip
    return out
