"""Effect files: stages, #include, #version, #line source maps, driver-log rewriting. No GL."""

from ._decls import Declarations, UniformDecl, scan
from ._effect import (
    EXTENSIONS,
    GUARDS,
    INJECTED,
    STAGE_TITLES,
    STAGES,
    EffectSource,
    Stage,
    StageSource,
    load_effect,
    parse_effect,
)
from ._log import parse_log
from ._text import read_text

__all__ = [
    "EXTENSIONS",
    "GUARDS",
    "INJECTED",
    "STAGES",
    "STAGE_TITLES",
    "Declarations",
    "EffectSource",
    "Stage",
    "StageSource",
    "UniformDecl",
    "load_effect",
    "parse_effect",
    "parse_log",
    "read_text",
    "scan",
]
