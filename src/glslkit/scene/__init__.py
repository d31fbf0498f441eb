"""One model of a render below every front end: a `Job` (a frozen, picklable description:
effect, mesh, inputs, camera, draw, debug, outputs) and the `Scene` that makes it on a
context, owns what it made and renders `Frame`s. The CLI, batch, the live view and pipeline
passes all run jobs."""

from ._draw import RenderResult, RenderSpec, attachments_for, render, render_all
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
    bind_buffer,
    camera_for,
    default_mesh,
    load_effect,
    mesh_for,
    orbit_camera,
    with_attributes,
)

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
    "load_effect",
    "mesh_for",
    "orbit_camera",
    "render",
    "render_all",
    "require_files",
    "with_attributes",
]
