"""Everything that talks to OpenGL: context, programs, draw plans, targets, textures, buffers."""

from typing import TYPE_CHECKING, Any

from ._bind import MODES
from ._context import Caps, Context, describe_probe
from ._mesh import GpuMesh
from ._plan import BLENDS, DEPTH_FUNCTIONS, GL_INT_MAX, DrawPlan
from ._program import AttributeInfo, Effect, GlslkitWarning, UniformInfo
from ._query import DrawStats
from ._resource import ReleasedError
from ._target import FORMATS, Target, TargetSpec, format_kind
from ._texture import Buffer, Texture, TextureStack

if TYPE_CHECKING:
    from ._buffer import BlockBuffer
    from ._capture import Capture
    from ._introspect import compare_layout, member_differences, verify_layouts
    from ._transform import Transform

_LAZY = {  # imported on first use: they pull in the layout engine
    "BlockBuffer": "._buffer",
    "Capture": "._capture",
    "compare_layout": "._introspect",
    "member_differences": "._introspect",
    "verify_layouts": "._introspect",
    "Transform": "._transform",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "BLENDS",
    "GL_INT_MAX",
    "DEPTH_FUNCTIONS",
    "FORMATS",
    "format_kind",
    "MODES",
    "AttributeInfo",
    "BlockBuffer",
    "Buffer",
    "Capture",
    "Caps",
    "Context",
    "DrawPlan",
    "DrawStats",
    "Effect",
    "GlslkitWarning",
    "GpuMesh",
    "ReleasedError",
    "Target",
    "TargetSpec",
    "Texture",
    "TextureStack",
    "Transform",
    "UniformInfo",
    "compare_layout",
    "member_differences",
    "describe_probe",
    "verify_layouts",
]
