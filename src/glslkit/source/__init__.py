"""Effect files: stages, #include, #version, line maps, driver-log rewriting, declarations. No GL."""

from ._decls import (
    BlockDecl,
    Declarations,
    MemberDecl,
    StructDecl,
    UniformDecl,
    VarDecl,
    read_declarations,
    scan,
)
from ._effect import (
    EXTENSIONS,
    GLSLVIEWER_PASS,
    GUARDS,
    SANDBOX_BACKBUFFER,
    STAGE_WORDS,
    WIRE_COLOUR,
    guess_stage,
    is_glslviewer,
    load_effect,
    parse_effect,
    stage_of_file,
    stage_stem,
    wire_source,
)
from ._log import parse_log
from ._programs import programs
from ._stage import INJECTED, STAGE_TITLES, STAGES, EffectSource, Stage, StageSource
from ._text import read_text, split_lines

__all__ = [
    "GLSLVIEWER_PASS",
    "SANDBOX_BACKBUFFER",
    "is_glslviewer",
    "wire_source",
    "EXTENSIONS",
    "GUARDS",
    "INJECTED",
    "STAGES",
    "STAGE_TITLES",
    "STAGE_WORDS",
    "WIRE_COLOUR",
    "BlockDecl",
    "Declarations",
    "EffectSource",
    "MemberDecl",
    "Stage",
    "StageSource",
    "StructDecl",
    "UniformDecl",
    "VarDecl",
    "guess_stage",
    "load_effect",
    "parse_effect",
    "parse_log",
    "programs",
    "read_declarations",
    "read_text",
    "scan",
    "split_lines",
    "stage_of_file",
    "stage_stem",
]
