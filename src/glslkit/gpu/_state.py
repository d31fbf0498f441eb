"""The GL state glslkit last set on one context, so a draw sets only what differs.

moderngl keeps no shadow of its own: every `fbo.use()`, `enable_only()` or texture bind is a
driver call. A plan's draw asks for its framebuffer, capabilities, patch size, polygon mode,
blend function and texture units; `GLState` compares with what it set last and calls the
driver only for the differences. Anything that changes GL state behind it (moderngl's own
transform(), a raw GL call) says so with `forget()` (or `unknown(...)` for one part).

Each part is marked unknown before its driver call and recorded after it, so an interrupt
between the two (Ctrl-C, a test's timeout) leaves the shadow unsure, never wrong.
"""

from __future__ import annotations

from typing import Any

DEFAULT_RASTER = ("<", True, 1.0)  # GL's: depth function less, depth writes on, 1-pixel points


class GLState:
    """The shadow of one context's draw state; None means unknown (set it next time)."""

    def __init__(self, mgl: Any, gl: Any = None):
        self.mgl = mgl
        self.gl = gl  # raw GL (glDepthMask: moderngl keeps the mask on framebuffers)
        self.raster: tuple[str, bool, float] | None = (
            None  # depth function, depth writes, point size
        )
        self.fbo: Any = None
        self.token: object = None  # the plan whose state is set now (None: someone else's)
        self.flags: int | None = None
        self.patch: int | None = None
        self.wire: bool | None = None
        self.blend: tuple[int, ...] | None = None
        self.vulkan: bool | None = False  # Vulkan's depth 0..1 (GL's default: no)
        self.gl_cw: bool | None = False  # glFrontFace(GL_CW) (GL's default: GL_CCW)
        # texture unit -> the texture object bound there, compared by identity: GL names are
        # reused once freed (NVIDIA hands out the lowest free one), so a name could match a
        # texture deleted behind the shadow; the object cannot
        self.units: dict[int, Any] = {}

    def forget(self) -> None:
        """Everything unknown: the next draw sets it all."""
        self.fbo = self.flags = self.patch = self.wire = self.blend = self.token = self.raster = (
            None
        )
        self.vulkan = self.gl_cw = None
        self.units.clear()

    def unknown(self, *, fbo: bool = False, flags: bool = False) -> None:
        """The framebuffer binding and/or the enabled capabilities were changed behind us."""
        if fbo:
            self.fbo = None
        if flags:
            self.flags = None
        self.token = None

    def apply(self, fbo: Any, flags: int, patch: int | None, wireframe: bool, blend: tuple[int, ...] | None,
              token: object = None, raster: tuple[str, bool, float] | None = None,
              vulkan: bool = False, clockwise: bool = False) -> None:  # fmt: skip
        """Bind and enable what a draw needs; `token` marks the state as that plan's; `raster`
        is (depth function, depth writes, point size), None for GL's defaults; `vulkan`: a
        Vulkan shader's raster rules (see VULKAN_RASTER); `clockwise`: its front faces wind
        clockwise by the rule of the shader's API."""
        mgl = self.mgl
        self.token = None  # no plan's state until every part below is set (an interrupt)
        if self.fbo is not fbo:
            self.fbo = None  # unknown while the call runs: an interrupt there leaves no lie
            fbo.use()
            self.fbo = fbo
        want = raster or DEFAULT_RASTER
        if want is not self.raster and want != self.raster:
            self._raster(want)
        elif not want[1]:
            self.gl.glDepthMask(0)  # moderngl's fbo.use() and clear() turn depth writes back on
        if self.flags != flags:
            self.flags = None
            mgl.enable_only(flags)
            self.flags = flags
        if patch is not None and self.patch != patch:
            self.patch = None
            mgl.patch_vertices = patch
            self.patch = patch
        if self.wire is not wireframe:
            self.wire = None
            mgl.wireframe = wireframe
            self.wire = wireframe
        if blend is not None and self.blend != blend:
            self.blend = None
            mgl.blend_func = blend
            self.blend = blend
        if self.vulkan is not vulkan:
            self.vulkan = None
            self.gl.glClipControl(0x8CA1, 0x935F if vulkan else 0x935E)  # see VULKAN_RASTER
            self.vulkan = vulkan
        gl_cw = (
            vulkan != clockwise
        )  # Vulkan's counter-clockwise is GL's clockwise: see VULKAN_RASTER
        if self.gl_cw is not gl_cw:
            self.gl_cw = None
            self.gl.glFrontFace(0x0900 if gl_cw else 0x0901)  # GL_CW / GL_CCW
            self.gl_cw = gl_cw
        self.token = token

    def _raster(self, raster: tuple[str, bool, float]) -> None:
        old = self.raster
        self.raster = None
        if old is None or old[0] != raster[0]:
            self.mgl.depth_func = raster[0]
        if old is None or old[1] != raster[1] or not raster[1]:
            self.gl.glDepthMask(1 if raster[1] else 0)
        if old is None or old[2] != raster[2]:
            self.mgl.point_size = raster[2]
        self.raster = raster

    def use_texture(self, unit: int, texture: Any) -> None:
        """Bind a glslkit Texture to `unit` unless it is bound there already."""
        tex = texture.tex
        if self.units.get(unit) is not tex:
            self.units.pop(unit, None)
            tex.use(unit)
            self.units[unit] = tex

    def touched_unit(self, unit: int = 0) -> None:
        """Something bound a texture to `unit` behind the shadow (parameter changes)."""
        self.units.pop(unit, None)


VULKAN_RASTER = """Vulkan's raster rules on a GL context. glslkit keeps a Vulkan draw's rows in
memory as Vulkan does, top row first (clip-space y = -1 at row 0, so gl_FragCoord.y and
texture t count from the top), and turns its pictures upright by not flipping them. Two rules
differ from GL's for the same clip coordinates: Vulkan reckons a polygon's area with the
opposite sign (its framebuffer y points down), so its counter-clockwise front faces are GL's
clockwise ones (glFrontFace, which GLState.apply sets with the draw's own front_face); and its
depth range is z 0..w, not -w..w (glClipControl, GL 4.5 / ARB_clip_control, which every driver
glslkit runs on has)."""
