"""Live preview: `glslkit watch --serve` (a browser page) and `--window` (a native window).

Both draw through one `LiveSession`: the effect or pipeline file reloaded on every save, the
last good program kept, with the viewer's uniforms, camera, wireframe and clock."""

from ._session import Frame, LiveOptions, LiveSession, View

__all__ = ["Frame", "LiveOptions", "LiveSession", "View"]
