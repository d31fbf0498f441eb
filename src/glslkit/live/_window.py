"""`glslkit watch --window`: the live session in a native window (glfw), where a display exists.

The frame is drawn headless on glslkit's own context, as everywhere else, then shown in the
window through a texture: what the window shows is exactly what `render` would write.

Mouse: drag to orbit (or to move the effect's mouse uniform), wheel to zoom.
Keys:  Tab / Shift-Tab pick a uniform, Up/Down (or ] and [) change it, W wireframe,
       Space play, R reset the view, O next output, S save a PNG, Q or Esc quit.
"""

from __future__ import annotations

import ctypes
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._words import plural
from ..errors import DriverError, GlslkitError, MissingDependency
from ..gpu import Context
from ..images import Outputs
from ._session import LiveOptions, LiveSession

if TYPE_CHECKING:
    from ..scene import Job

KEYS_HELP = ("Tab/Shift-Tab pick a uniform, Up/Down change it, W wireframe, Space play, "
             "R reset view, O next output, S save PNG, Q quit")  # fmt: skip

_u, _i, _f, _p = ctypes.c_uint, ctypes.c_int, ctypes.c_float, ctypes.c_void_p
_up = ctypes.POINTER(ctypes.c_uint)


class _Blit:
    def __getattr__(self, name: str) -> Any:  # the GL functions, set in __init__ (for mypy)
        raise AttributeError(name)

    """The window's few GL calls, through glfw's loader (moderngl cannot adopt a context that
    glfw made with EGL): a texture in a read framebuffer, blitted to the window flipped and
    scaled, nearest filtering, a red band while the last save failed."""

    _SIG = {
        "glGenTextures": (None, [_i, _up]), "glDeleteTextures": (None, [_i, _up]),
        "glBindTexture": (None, [_u, _u]), "glTexParameteri": (None, [_u, _u, _i]),
        "glTexImage2D": (None, [_u, _i, _i, _i, _i, _i, _u, _u, _p]),
        "glGenFramebuffers": (None, [_i, _up]), "glDeleteFramebuffers": (None, [_i, _up]),
        "glBindFramebuffer": (None, [_u, _u]),
        "glFramebufferTexture2D": (None, [_u, _u, _u, _u, _i]),
        "glBlitFramebuffer": (None, [_i, _i, _i, _i, _i, _i, _i, _i, _u, _u]),
        "glViewport": (None, [_i, _i, _i, _i]), "glClearColor": (None, [_f, _f, _f, _f]),
        "glClear": (None, [_u]), "glEnable": (None, [_u]), "glDisable": (None, [_u]),
        "glScissor": (None, [_i, _i, _i, _i]), "glPixelStorei": (None, [_u, _i]),
        "glReadBuffer": (None, [_u]), "glReadPixels": (None, [_i, _i, _i, _i, _u, _u, _p]),
        "glFinish": (None, []),
    }  # fmt: skip

    def __init__(self, glfw: Any):
        for name, (res, argtypes) in self._SIG.items():
            addr = glfw.get_proc_address(name)
            if not addr:
                raise DriverError(f"the window's OpenGL has no {name}; use --serve instead")
            setattr(self, name[2:], ctypes.CFUNCTYPE(res, *argtypes)(addr))  # type: ignore[misc]
        tex, fbo = ctypes.c_uint(), ctypes.c_uint()
        self.GenTextures(1, ctypes.byref(tex))
        self.GenFramebuffers(1, ctypes.byref(fbo))
        self.tex, self.fbo, self.size = tex.value, fbo.value, (0, 0)

    def upload(self, img: np.ndarray) -> None:
        h, w = img.shape[:2]
        data = np.ascontiguousarray(img[..., :4], dtype=np.uint8)
        self.BindTexture(0x0DE1, self.tex)  # GL_TEXTURE_2D
        self.PixelStorei(0x0CF5, 1)  # GL_UNPACK_ALIGNMENT
        self.TexParameteri(0x0DE1, 0x2801, 0x2600)  # MIN_FILTER NEAREST
        self.TexParameteri(0x0DE1, 0x2800, 0x2600)  # MAG_FILTER NEAREST
        self.TexImage2D(0x0DE1, 0, 0x8058, w, h, 0, 0x1908, 0x1401, data.ctypes.data)  # RGBA8
        self.BindFramebuffer(0x8CA8, self.fbo)  # READ_FRAMEBUFFER
        self.FramebufferTexture2D(0x8CA8, 0x8CE0, 0x0DE1, self.tex, 0)
        self.BindFramebuffer(0x8CA8, 0)
        self.size = (w, h)

    def draw(self, fb_w: int, fb_h: int, error: bool) -> None:
        self.BindFramebuffer(0x8D40, 0)  # the window
        self.Viewport(0, 0, fb_w, fb_h)
        self.ClearColor(0.1, 0.1, 0.1, 1.0)
        self.Clear(0x4000)
        w, h = self.size
        if w and h:
            # fit, keep the aspect; rows arrive top first, so the blit flips them
            scale = min(fb_w / w, fb_h / h)
            dw, dh = int(w * scale), int(h * scale)
            x0, y0 = (fb_w - dw) // 2, (fb_h - dh) // 2
            self.BindFramebuffer(0x8CA8, self.fbo)
            self.BlitFramebuffer(0, 0, w, h, x0, y0 + dh, x0 + dw, y0, 0x4000, 0x2600)
            self.BindFramebuffer(0x8CA8, 0)
        if error:
            self.Enable(0x0C11)  # SCISSOR_TEST
            self.Scissor(0, fb_h - max(4, fb_h // 80), fb_w, max(4, fb_h // 80))
            self.ClearColor(0.85, 0.1, 0.1, 1.0)
            self.Clear(0x4000)
            self.Disable(0x0C11)

    def read(self, fb_w: int, fb_h: int) -> np.ndarray:
        out = np.empty((fb_h, fb_w, 3), np.uint8)
        self.BindFramebuffer(0x8CA8, 0)
        self.ReadBuffer(0x0405)  # GL_BACK
        self.PixelStorei(0x0D05, 1)  # PACK_ALIGNMENT
        self.ReadPixels(0, 0, fb_w, fb_h, 0x1907, 0x1401, out.ctypes.data)  # RGB, UNSIGNED_BYTE
        return out[::-1]

    def release(self) -> None:
        self.DeleteTextures(1, ctypes.byref(ctypes.c_uint(self.tex)))
        self.DeleteFramebuffers(1, ctypes.byref(ctypes.c_uint(self.fbo)))


def _glfw() -> Any:
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise DriverError(
            "--window needs a display (no DISPLAY or WAYLAND_DISPLAY here). On a headless or SSH "
            "machine use --serve instead: glslkit watch EFFECT --serve 8000, then open "
            "http://localhost:8000 (through ssh -L 8000:localhost:8000 HOST)"
        )
    try:
        import glfw
    except ImportError:
        raise MissingDependency("--window needs glfw: pip install glfw (or use --serve)") from None
    if not glfw.init():
        raise DriverError(
            f"glfw could not open the display {os.environ.get('DISPLAY') or os.environ.get('WAYLAND_DISPLAY')}; "
            "use --serve instead"
        )
    return glfw


class LiveWindow:
    """A glfw window showing a LiveSession; `step()` handles events and redraws once."""

    def __init__(self, gpu: Any, job: Job, options: LiveOptions | None = None,
                 on_note: Callable[[str], None] | None = None):  # fmt: skip

        self.glfw = glfw = _glfw()
        self.gpu, self.job, self.options = gpu, job, options or LiveOptions()
        self.session = LiveSession(gpu, job, on_note=on_note)
        self.session.poll()
        w, h = job.draw.pixels
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.RESIZABLE, True)
        # EGL, as glslkit's own context: one window-system API on this thread (GLX beside a
        # current EGL context is refused by the X server with BadAccess)
        glfw.window_hint(glfw.CONTEXT_CREATION_API, glfw.EGL_CONTEXT_API)
        self.window = glfw.create_window(w, h, "glslkit", None, None)
        if not self.window:
            glfw.terminate()
            self.session.close()
            raise DriverError(
                "glfw could not create an OpenGL 3.3 window here; use --serve instead"
            )
        glfw.make_context_current(self.window)
        Context._current = None  # glslkit's context is no longer current on this thread
        try:
            glfw.swap_interval(0)
            self.blit = _Blit(glfw)
        finally:
            glfw.make_context_current(None)
        self.output = 0
        self.selected = 0
        self.drag: tuple[float, float, float, float] | None = None
        self.click = (0.0, 0.0)
        self.closed = False
        self.shown = 0
        self.uploaded = (0, "")
        glfw.set_key_callback(self.window, self._key)
        glfw.set_mouse_button_callback(self.window, self._button)
        glfw.set_cursor_pos_callback(self.window, self._cursor)
        glfw.set_scroll_callback(self.window, self._scroll)

    # -- input
    def _controls(self) -> list[Any]:
        p = self.session.program
        return [] if p is None else p.controls

    def _key(self, win: Any, key: int, scancode: int, action: int, mods: int) -> None:
        g = self.glfw
        if action not in (g.PRESS, g.REPEAT):
            return
        s = self.session
        controls = self._controls()
        if key in (g.KEY_ESCAPE, g.KEY_Q):
            self.closed = True
        elif key == g.KEY_TAB and controls:
            self.selected = (self.selected + (-1 if mods & g.MOD_SHIFT else 1)) % len(controls)
            s.version += 1
        elif key in (g.KEY_UP, g.KEY_RIGHT_BRACKET, g.KEY_DOWN, g.KEY_LEFT_BRACKET) and controls:
            sign = 1 if key in (g.KEY_UP, g.KEY_RIGHT_BRACKET) else -1
            self._nudge(controls[self.selected % len(controls)], sign)
        elif key == g.KEY_W:
            s.apply({"op": "wireframe"})
        elif key == g.KEY_SPACE:
            s.apply({"op": "play"})
        elif key == g.KEY_R:
            s.apply({"op": "reset"})
        elif key == g.KEY_O and s.program is not None:
            self.output = (self.output + 1) % len(s.program.outputs)
            self.shown = 0
        elif key == g.KEY_S:
            self.save()

    def _nudge(self, c: Any, sign: int) -> None:
        """Up/Down: a 64th of the range (1 for integers and tessellation levels)."""
        s = self.session
        current = s.view.values.get(c.name, c.value)
        if c.kind == "toggle":
            s.apply({"op": "set", "name": c.name, "value": not bool(current)})
            return
        values = np.atleast_1d(np.asarray(current, dtype=np.float64)).copy()
        span = c.maximum - c.minimum
        step = 1.0 if c.integer or span >= 32 else span / 64
        values = np.clip(values + sign * step, c.minimum, c.maximum)
        if c.integer:
            values = np.round(values)
        value: Any = [float(v) for v in values]
        if c.integer:
            value = [int(v) for v in value]
        s.apply({"op": "set", "name": c.name, "value": value[0] if c.components == 1 else value})

    def _pixel(self, x: float, y: float) -> tuple[float, float]:
        w, h = self.glfw.get_window_size(self.window)
        fw, fh = self.job.draw.pixels
        return x * fw / max(w, 1), (h - y) * fh / max(h, 1)

    def _button(self, win: Any, button: int, action: int, mods: int) -> None:
        g = self.glfw
        if button != g.MOUSE_BUTTON_LEFT:
            return
        x, y = g.get_cursor_pos(self.window)
        s = self.session
        kind = s.program.camera_kind if s.program is not None else "none"
        if action == g.PRESS:
            self.drag = (x, y, s.view.azimuth, s.view.elevation)
            self.click = self._pixel(x, y)
            if kind == "mouse":
                s.apply({"op": "mouse", "value": [*self.click, *self.click]})
        else:
            if kind == "mouse":
                s.apply(
                    {"op": "mouse", "value": [*self._pixel(x, y), -self.click[0], -self.click[1]]}
                )
            self.drag = None

    def _cursor(self, win: Any, x: float, y: float) -> None:
        if self.drag is None:
            return
        s = self.session
        kind = s.program.camera_kind if s.program is not None else "none"
        if kind == "mouse":
            s.apply({"op": "mouse", "value": [*self._pixel(x, y), *self.click]})
            return
        x0, y0, az, el = self.drag
        s.apply({"op": "camera", "azimuth": az - (x - x0) * 0.4, "elevation": el + (y - y0) * 0.4})

    def _scroll(self, win: Any, dx: float, dy: float) -> None:
        s = self.session
        s.apply({"op": "camera", "zoom": s.view.zoom * math.exp(-dy * 0.1)})

    # -- drawing
    def step(self, timeout: float = 0.0) -> bool:
        """Events, file changes, a redraw when needed; False once the window closed."""
        g = self.glfw
        if timeout > 0 and not self.session.view.playing:
            g.wait_events_timeout(timeout)
        else:
            g.poll_events()
        if self.closed or g.window_should_close(self.window):
            return False
        s = self.session
        before = s.version
        s.poll()
        if s.dirty or s.view.playing:
            s.render()
        if s.version != before or self.shown != (s.frame.id if s.frame else 0):
            self._present()
        return True

    def _window_current(self) -> None:

        self.glfw.make_context_current(self.window)
        Context._current = None  # glslkit re-activates its own context on its next call

    def _present(self) -> None:
        s = self.session
        g = self.glfw
        self._window_current()
        try:
            if s.frame is not None and s.program is not None:
                names = s.program.outputs
                name = names[self.output % len(names)]
                img = s.frame.images.get(name)
                if img is not None and self.uploaded != (s.frame.id, name):
                    self.blit.upload(img)
                    self.uploaded = (s.frame.id, name)
                self.shown = s.frame.id
            fw, fh = g.get_framebuffer_size(self.window)
            self.blit.draw(fw, fh, error=bool(s.error))
            g.swap_buffers(self.window)
        finally:
            g.make_context_current(None)
        g.set_window_title(self.window, self.title())

    def title(self) -> str:
        s = self.session
        parts = ["glslkit", self.job.effect.name]
        controls = self._controls()
        if controls:
            c = controls[self.selected % len(controls)]
            v = s.view.values.get(c.name, c.value)
            v = v[0] if isinstance(v, list) and len(v) == 1 else v
            parts.append(f"[{c.name} = {_short(v)}]")
        if s.frame is not None:
            parts.append(plural(s.frame.primitives, "primitive"))
            if s.frame.gpu_ms is not None:
                parts.append(f"{s.frame.gpu_ms:.3f} ms GPU")
        if s.error:
            first = (s.error.get("diagnostics") or [{}])[0]
            where = f"{first.get('path')}:{first.get('line')}" if first.get("path") else ""
            parts.append(f"ERROR {where} (see the terminal)")
        return " · ".join(parts)

    def read_screen(self) -> np.ndarray:
        """What the window shows: drawn again into the back buffer and read, (H, W, 3) uint8,
        top row first."""
        self._window_current()
        try:
            fw, fh = self.glfw.get_framebuffer_size(self.window)
            self.blit.draw(fw, fh, error=bool(self.session.error))
            self.blit.Finish()
            return self.blit.read(fw, fh)
        finally:
            self.glfw.make_context_current(None)

    def save(self) -> Path | None:
        """S: the shown output as a PNG at -o (else glslkit-NAME-FRAME.png); None when nothing
        is drawn yet or the path is refused (an input of the session: said on stderr)."""

        s = self.session
        if s.frame is None or s.program is None:
            return None
        name = s.program.outputs[self.output % len(s.program.outputs)]
        path = Path(self.options.save or f"glslkit-{name}-{s.frame.id}.png")
        try:
            with Outputs(s.inputs()) as outputs:  # never over a file the session reads
                outputs.check(path, (".png",), "image")
                outputs.save(path, s.frame.images[name])
        except GlslkitError as exc:
            print(f"not saved: {exc}", file=sys.stderr, flush=True)
            return None
        print(f"wrote {path} ({name}, frame {s.frame.id})", flush=True)
        return path

    def close(self) -> None:
        g = self.glfw
        if self.window:
            self._window_current()
            self.blit.release()
            g.make_context_current(None)
            g.destroy_window(self.window)
            self.window = None
        g.terminate()
        self.session.close()


def _short(v: Any) -> str:
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(_short(x) for x in v) + ")"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def window(job: Job, options: LiveOptions, *, on_note: Callable[[str], None] | None = None) -> int:
    """Show `job` live in a window until it is closed, Ctrl-C or `options.duration`."""

    _glfw()  # no display: exit 3 before any GL work
    deadline = time.monotonic() + options.duration if options.duration else None
    with Context(device=job.device) as gpu:
        win = LiveWindow(gpu, job, options, on_note)
        print(f"window: {job.effect.name} ({gpu.caps.renderer}); {KEYS_HELP}", flush=True)
        try:
            while deadline is None or time.monotonic() < deadline:
                if not win.step(timeout=options.interval):
                    break
        except KeyboardInterrupt:
            pass
        finally:
            win.close()
    print("window closed", file=sys.stderr)
    return 0
