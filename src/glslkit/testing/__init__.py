"""Shader testing for users: golden images, one-call renders and captures, and a pytest plugin.

The plugin (registered as `glslkit` through the pytest11 entry point) gives a `gl` fixture
(one context per session; a test that leaves a GL error or a live glslkit object fails),
the markers `requires_gl(4, 3)` and `requires_extension("GL_ARB_...")`, and
`pytest --glslkit-bless` to (re)write golden images.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..geometry import Mesh
from ..geometry import mesh as _mesh
from ..gpu import Capture, Context, Effect
from ..scene import Job
from ._images import BLESS_ENV, ImageMismatch, assert_image_close


def _effect(gl: Context, effect: Effect | str) -> tuple[Effect, bool]:
    if isinstance(effect, Effect):
        return effect, False
    if "\n" in effect:
        return gl.effect(source=effect), True
    return gl.effect(effect), True


def render(
    gl: Context,
    effect: Effect | str | Job,
    mesh: Mesh | str = "fullscreen",
    size: tuple[int, int] = (128, 128),
    uniforms: Mapping[str, Any] | None = None,
    **draw: Any,
) -> np.ndarray:
    """Draw once and return (H, W, 4) uint8, top row first. `effect`: an Effect, a path,
    source text, or a scene Job (which names its own mesh, size and values: the other
    arguments are then not used)."""
    from ..scene import RenderSpec, Scene
    from ..scene import render as _render

    if isinstance(effect, Job):
        with Scene(gl, effect) as scene:
            return scene.render().color

    fx, owned = _effect(gl, effect)
    try:
        m = _mesh(mesh) if isinstance(mesh, str) else mesh
        image, _ = _render(gl, fx, m, RenderSpec(size, dict(uniforms or {}), **draw))
        return image
    finally:
        if owned:
            fx.release()


def capture(
    gl: Context,
    effect: Effect | str,
    mesh: Mesh | str,
    uniforms: Mapping[str, Any] | None = None,
    **draw: Any,
) -> Capture:
    """Every vertex the last vertex stage emitted (transform feedback), per varying."""
    fx, owned = _effect(gl, effect)
    try:
        m = _mesh(mesh) if isinstance(mesh, str) else mesh
        with gl.target((16, 16)) as t:
            return t.capture(fx, m, uniforms=uniforms, **draw)
    finally:
        if owned:
            fx.release()


__all__ = ["BLESS_ENV", "ImageMismatch", "assert_image_close", "capture", "render"]
