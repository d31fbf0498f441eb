"""Renders on top of gpu/: one-call single passes, and multi-pass pipelines (files in TOML)."""

from ..scene._draw import RenderResult, RenderSpec, render, render_all
from ..scene._scene import attachments_for
from ._build import build, check_spec
from ._file import PipelineSpec
from ._passes import Pass, Pipeline, parse_ref
from ._shadertoy import load_pipeline, load_shadertoy

__all__ = [
    "RenderResult",
    "Pass",
    "Pipeline",
    "PipelineSpec",
    "RenderSpec",
    "attachments_for",
    "build",
    "check_spec",
    "load_pipeline",
    "load_shadertoy",
    "parse_ref",
    "render",
    "render_all",
]
