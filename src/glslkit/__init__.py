"""glslkit: the OpenGL 4 programmable pipeline from Python, headless."""

from . import geometry as meshes
from .errors import (
    Diagnostic,
    DriverError,
    EffectError,
    GlslkitError,
    InputError,
    LayoutError,
    ShaderError,
    UniformError,
)
from .geometry import Mesh, OrbitCamera
from .gpu import Caps, Context, DrawStats, Effect, GlslkitWarning, Target
from .images import load_image, save_image, save_png
from .source import load_effect, parse_effect

__version__ = "0.1.0"

__all__ = [
    "Caps",
    "Context",
    "Diagnostic",
    "DrawStats",
    "DriverError",
    "Effect",
    "EffectError",
    "GlslkitError",
    "GlslkitWarning",
    "InputError",
    "LayoutError",
    "Mesh",
    "OrbitCamera",
    "ShaderError",
    "Target",
    "UniformError",
    "load_effect",
    "load_image",
    "meshes",
    "parse_effect",
    "save_image",
    "save_png",
]
