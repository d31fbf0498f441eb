"""Meshes resident on the GPU: one buffer per attribute, the index buffer, and a VAO per program.

The context keeps one GpuMesh per live Mesh object (weakly: when the Mesh is collected its
buffers are released at the context's next use), so a mesh drawn every frame is uploaded once.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from ..errors import InputError
from ..geometry import Mesh
from ._resource import Resource

if TYPE_CHECKING:
    from ._context import Context
    from ._program import Effect

_FORMAT = {"f": "f", "i": "i", "u": "u"}


class GpuMesh(Resource):
    """A Mesh's arrays in GL buffers, with the VAOs that feed them to programs."""

    kind = "Mesh"

    def __init__(self, context: Context, mesh: Mesh):
        self.context = context
        self.name = mesh.name
        self.primitive = mesh.primitive
        self.patch_size = mesh.patch_size
        self.element_count = mesh.element_count
        self.vertex_count = mesh.vertex_count
        self.indexed = mesh.indices is not None
        self.divisors = dict(mesh.divisors)
        self.bounding_sphere = mesh.bounding_sphere()
        self.shapes = {k: v.shape for k, v in mesh.attributes.items()}
        self.kinds = {k: v.dtype.kind for k, v in mesh.attributes.items()}
        self.buffers: dict[str, moderngl.Buffer] = {}
        self.vaos: dict[tuple[Any, ...], moderngl.VertexArray] = {}
        mgl = context.mgl
        try:
            for key, arr in mesh.attributes.items():
                dtype = {"i": np.int32, "u": np.uint32}.get(arr.dtype.kind, np.float32)
                self.buffers[key] = mgl.buffer(np.ascontiguousarray(arr, dtype=dtype).tobytes())
            self.ibo = (
                mgl.buffer(np.ascontiguousarray(mesh.indices, dtype=np.uint32).tobytes())
                if mesh.indices is not None
                else None
            )
        except BaseException:
            for b in self.buffers.values():
                b.release()
            raise
        self._own(context, f"{mesh.name} ({mesh.vertex_count} vertices)", cache=True)

    def vao(self, effect: Effect, binding: dict[str, str]) -> moderngl.VertexArray:
        """A VAO feeding `effect`'s active inputs from this mesh (input -> attribute key), cached."""
        self._alive()
        key = (id(effect), effect.program.glo, tuple(sorted(binding.items())))
        vao = self.vaos.get(key)
        if vao is not None:
            return vao
        content: list[tuple[Any, ...]] = []
        for name, attr in binding.items():
            info = effect.attributes[name]
            rows, cols = self.shapes[attr]
            kind = self.kinds[attr]
            base = info.type.base
            if base in ("int", "uint", "bool"):
                if kind not in "iu":
                    raise InputError(
                        f"vertex input '{name}' is {info.type.name}; its data ({attr}) is float. "
                        "Give an integer array (--attr NAME=FILE.npy holding int32)"
                    )
                fmt = "i" if base == "int" else "u"
            elif base == "double":
                raise InputError(
                    f"vertex input '{name}' is {info.type.name}: double inputs are not fed by glslkit"
                )
            elif base in ("float", "unknown"):
                if kind in "iu":
                    raise InputError(
                        f"vertex input '{name}' is {info.type.name}; its data ({attr}) is integer"
                    )
                fmt = "f"
            else:
                raise InputError(f"vertex input '{name}' is {info.type.name}, which cannot be fed")
            per = info.type.components
            if info.type.is_matrix and cols != per:
                raise InputError(
                    f"vertex input '{name}' is {info.type.name} ({per} floats a vertex); "
                    f"its data has {cols} columns"
                )
            divisor = self.divisors.get(attr, 0)
            spec = f"{cols}{fmt}" + ("/i" if divisor == 1 else "")
            if divisor > 1:
                raise InputError(
                    f"--attr {name}: divisor {divisor}; glslkit feeds per-vertex (0) or per-instance (1) data"
                )
            content.append((self.buffers[attr], spec, name))
        vao = self.context.mgl.vertex_array(
            effect.program, content, index_buffer=self.ibo, index_element_size=4
        )
        self.vaos[key] = vao
        return vao

    def instances_available(self, binding: dict[str, str]) -> int | None:
        """How many instances the per-instance attributes can feed (None: no limit)."""
        counts = [self.shapes[a][0] for a in binding.values() if self.divisors.get(a, 0) > 0]
        return min(counts) if counts else None

    def _forget(self, effect: Effect) -> None:
        for key in [k for k in self.vaos if k[0] == id(effect)]:
            self.vaos.pop(key).release()

    def _free(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()
        for b in self.buffers.values():
            b.release()
        if self.ibo is not None:
            self.ibo.release()
