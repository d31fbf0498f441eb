"""glslkit: the OpenGL 4 programmable pipeline from Python, headless.

    import glslkit as gk

    with gk.Context() as gpu:                          # llvmpipe, or an NVIDIA GPU
        fx = gpu.effect("icosphere.glsl")              # every stage; mapped errors
        fx["innerTess"] = fx["outerTess"] = 4.0
        with gpu.target((512, 512)) as target:
            stats = target.draw(fx, gk.meshes.icosahedron(), stats=True)
            gk.save_png(target.picture(), "sphere.png")

Submodules: `gk.meshes` (that is `glslkit.geometry`: built-in meshes, files, the orbit camera), `gk.life` (the Game of
Life variants), `gk.layout` (std140/std430 layouts), `gk.pipeline` (multi-pass renders),
`gk.worker` (GL work in a process that can be stopped), `gk.testing` (the pytest plugin),
`gk.scene` (a render as a Job, run by a Scene: what the CLI, batch and the live view share),
`gk.batch` (frames and sweeps over worker processes or Ray).
Worked examples: `glslkit.recipes` (compute + storage buffer readback, two passes into one
target, geometry-shader normals, ping-pong, a shader test).
"""

from typing import TYPE_CHECKING, Any

from . import geometry as meshes
from ._version import __version__ as __version__
from .errors import (
    Diagnostic,
    DriverError,
    EffectError,
    GLError,
    GlslkitError,
    GpuTimeout,
    InputError,
    LayoutError,
    MissingDependency,
    ShaderError,
    UniformError,
    UsageError,
)
from .geometry import Mesh, OrbitCamera
from .gpu import (
    Buffer,
    Caps,
    Context,
    DrawPlan,
    DrawStats,
    Effect,
    GlslkitWarning,
    ReleasedError,
    Target,
    Texture,
    TextureStack,
)
from .images import load_image, save_image, save_png
from .source import load_effect, parse_effect

if TYPE_CHECKING:
    from . import (
        batch,
        errors,
        geometry,
        gpu,
        images,
        layout,
        life,
        live,
        notebook,
        pipeline,
        recipes,
        scene,
        testing,
        worker,
    )
    from .gpu import BlockBuffer, Capture


_SUBMODULES = ("life", "layout", "pipeline", "worker", "testing", "batch", "scene", "errors",
               "geometry", "gpu", "images", "live", "notebook", "recipes")  # fmt: skip


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    if name in ("BlockBuffer", "Capture"):
        from . import gpu

        return getattr(gpu, name)
    raise AttributeError(f"module 'glslkit' has no attribute {name!r}")


__all__ = [
    "BlockBuffer",
    "Buffer",
    "Capture",
    "Caps",
    "Context",
    "Diagnostic",
    "DrawPlan",
    "DrawStats",
    "DriverError",
    "Effect",
    "EffectError",
    "GLError",
    "GlslkitError",
    "GlslkitWarning",
    "GpuTimeout",
    "InputError",
    "LayoutError",
    "MissingDependency",
    "Mesh",
    "OrbitCamera",
    "ReleasedError",
    "ShaderError",
    "Target",
    "Texture",
    "TextureStack",
    "batch",
    "errors",
    "geometry",
    "gpu",
    "images",
    "live",
    "notebook",
    "recipes",
    "UniformError",
    "UsageError",
    "layout",
    "life",
    "load_effect",
    "load_image",
    "meshes",
    "parse_effect",
    "pipeline",
    "save_image",
    "save_png",
    "scene",
    "testing",
    "worker",
]
