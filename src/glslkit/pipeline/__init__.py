"""Renders on top of gpu/: one-call single passes, and multi-pass pipelines (files in TOML)."""

from ._single import Frame, RenderSpec, attachments_for, render, render_all

__all__ = ["Frame", "RenderSpec", "attachments_for", "render", "render_all"]
