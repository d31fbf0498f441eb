"""Everything that talks to OpenGL: context, programs, targets, queries."""

from ..glsltypes import GlslType, glsl_type
from ._bind import MODES, attribute_key
from ._capture import Capture
from ._context import Caps, Context, describe_probe
from ._egl import EglDevice, probe
from ._program import AttributeInfo, Effect, GlslkitWarning, UniformInfo
from ._query import DrawStats
from ._target import FORMATS, Target, TargetSpec, projected_radius_px

__all__ = [
    "FORMATS",
    "MODES",
    "AttributeInfo",
    "Capture",
    "Caps",
    "Context",
    "DrawStats",
    "Effect",
    "EglDevice",
    "GlslType",
    "GlslkitWarning",
    "Target",
    "TargetSpec",
    "UniformInfo",
    "attribute_key",
    "describe_probe",
    "glsl_type",
    "probe",
    "projected_radius_px",
]
