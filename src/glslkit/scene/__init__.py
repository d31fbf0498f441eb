"""One model of a render below every front end: a `Job` (a frozen, picklable description:
effect, mesh, inputs, camera, draw, debug, outputs) and the `Scene` that makes it on a
context, owns what it made and renders `Frame`s. The CLI, batch, the live view and pipeline
passes all run jobs."""

from typing import TYPE_CHECKING, Any

from ._job import (
    DEFAULT_SIZE,
    CameraSpec,
    DebugSpec,
    DrawSpec,
    EffectRef,
    Inputs,
    Job,
    require_files,
)
from ._scene import (
    Frame,
    Scene,
    apply_inputs,
    attachments,
    attachments_for,
    bind_buffer,
    camera_for,
    default_mesh,
    drawable_mesh,
    load_effect,
    mesh_for,
    orbit_camera,
    with_attributes,
)

if TYPE_CHECKING:
    from ._draw import RenderResult, RenderSpec, render, render_all


def __getattr__(name: str) -> Any:
    """RenderSpec, render, render_all, RenderResult (one-call renders of an effect already made,
    for demos and tests), loaded on first use: 2 ms off the CLI's cold start."""
    if name in ("RenderResult", "RenderSpec", "render", "render_all"):
        from . import _draw

        return getattr(_draw, name)
    raise AttributeError(f"module 'glslkit.scene' has no attribute {name!r}")


__all__ = [
    "DEFAULT_SIZE",
    "CameraSpec",
    "DebugSpec",
    "DrawSpec",
    "EffectRef",
    "Frame",
    "Inputs",
    "Job",
    "RenderResult",
    "RenderSpec",
    "Scene",
    "apply_inputs",
    "attachments",
    "attachments_for",
    "bind_buffer",
    "camera_for",
    "default_mesh",
    "drawable_mesh",
    "load_effect",
    "mesh_for",
    "orbit_camera",
    "render",
    "render_all",
    "require_files",
    "with_attributes",
]
