"""Everything that talks to OpenGL: context, programs, draw plans, targets, textures, buffers."""

from ._bind import MODES
from ._buffer import BlockBuffer
from ._capture import Capture
from ._context import Caps, Context, describe_probe
from ._introspect import compare_layout, verify_layouts
from ._mesh import GpuMesh
from ._plan import DrawPlan
from ._program import AttributeInfo, Effect, GlslkitWarning, UniformInfo
from ._query import DrawStats
from ._resource import ReleasedError
from ._target import FORMATS, Target, TargetSpec
from ._texture import Buffer, Texture, TextureStack

__all__ = [
    "FORMATS",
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
    "UniformInfo",
    "compare_layout",
    "describe_probe",
    "verify_layouts",
]
