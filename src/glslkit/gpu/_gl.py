"""The few raw GL entry points moderngl does not expose, loaded through eglGetProcAddress.

Used for per-stage compile logs, block member offsets and program interface queries.
Only valid while a glslkit Context is current.
"""

from __future__ import annotations

import ctypes
from typing import Any

GL_COMPILE_STATUS = 0x8B81
GL_INFO_LOG_LENGTH = 0x8B84
GL_SHADER_TYPES = {
    "vertex": 0x8B31,
    "tess_control": 0x8E88,
    "tess_eval": 0x8E87,
    "geometry": 0x8DD9,
    "fragment": 0x8B30,
    "compute": 0x91B9,
}

REAP_WINDOW = 32  # names after a failed build's first that may be its leftovers

_u = ctypes.c_uint
_i = ctypes.c_int
_p = ctypes.c_void_p
_ip = ctypes.POINTER(ctypes.c_int)
_up = ctypes.POINTER(ctypes.c_uint)

_SIGNATURES: dict[str, tuple[object, list[object]]] = {
    "glGetError": (_u, []),
    "glGetString": (ctypes.c_char_p, [_u]),
    "glCreateShader": (_u, [_u]),
    "glShaderSource": (None, [_u, _i, ctypes.POINTER(ctypes.c_char_p), _ip]),
    "glCompileShader": (None, [_u]),
    "glGetShaderiv": (None, [_u, _u, _ip]),
    "glGetShaderInfoLog": (None, [_u, _i, _ip, ctypes.c_char_p]),
    "glDeleteShader": (None, [_u]),
    "glGetIntegerv": (None, [_u, _ip]),
    "glGetUniformIndices": (None, [_u, _i, ctypes.POINTER(ctypes.c_char_p), _up]),
    "glGetActiveUniformsiv": (None, [_u, _i, _up, _u, _ip]),
    "glGetProgramResourceIndex": (_u, [_u, _u, ctypes.c_char_p]),
    "glGetProgramResourceiv": (None, [_u, _u, _u, _i, _up, _i, _ip, _ip]),
    "glGetProgramInterfaceiv": (None, [_u, _u, _u, _ip]),
    "glGetProgramResourceName": (None, [_u, _u, _u, _i, _ip, ctypes.c_char_p]),
    "glUseProgram": (None, [_u]),
    "glBindVertexArray": (None, [_u]),
    "glBindBufferBase": (None, [_u, _u, _u]),
    "glBindBufferRange": (None, [_u, _u, _u, ctypes.c_ssize_t, ctypes.c_ssize_t]),
    "glBeginTransformFeedback": (None, [_u]),
    "glEndTransformFeedback": (None, []),
    "glPatchParameteri": (None, [_u, _i]),
    "glDrawArraysInstanced": (None, [_u, _i, _i, _i]),
    "glDrawElementsInstanced": (None, [_u, _i, _u, _p, _i]),
    "glGenQueries": (None, [_i, _up]),
    "glDeleteQueries": (None, [_i, _up]),
    "glBeginQuery": (None, [_u, _u]),
    "glEndQuery": (None, [_u]),
    "glGetQueryObjectui64v": (None, [_u, _u, ctypes.POINTER(ctypes.c_uint64)]),
    "glEnable": (None, [_u]),
    "glDepthMask": (None, [ctypes.c_ubyte]),
    "glFrontFace": (None, [_u]),
    "glClearBufferiv": (None, [_u, _i, _ip]),
    "glClearBufferuiv": (None, [_u, _i, _up]),
    "glClipControl": (None, [_u, _u]),
    "glTexParameteri": (None, [_u, _u, _i]),
    "glTexParameterfv": (None, [_u, _u, _p]),
    "glMemoryBarrier": (None, [_u]),
    "glGetFragDataLocation": (_i, [_u, ctypes.c_char_p]),
    "glBindFramebuffer": (None, [_u, _u]),
    "glReadBuffer": (None, [_u]),
    "glBlitFramebuffer": (None, [_i, _i, _i, _i, _i, _i, _i, _i, _u, _u]),
    "glTexParameterf": (None, [_u, _u, ctypes.c_float]),
    "glDisable": (None, [_u]),
    "glClear": (None, [_u]),
    "glUniformBlockBinding": (None, [_u, _u, _u]),
    "glShaderStorageBlockBinding": (None, [_u, _u, _u]),
    "glGenTextures": (None, [_i, _up]),
    "glDeleteTextures": (None, [_i, _up]),
    "glBindTexture": (None, [_u, _u]),
    "glTexBuffer": (None, [_u, _u, _u]),
    "glActiveTexture": (None, [_u]),
    "glProgramUniform1iv": (None, [_u, _i, _i, _ip]),
    "glBindImageTexture": (None, [_u, _u, _i, ctypes.c_ubyte, _i, _u, _u]),
    "glGetProgramiv": (None, [_u, _u, _ip]),
    "glGetActiveAtomicCounterBufferiv": (None, [_u, _u, _u, _ip]),
    "glClearTexImage": (None, [_u, _i, _u, _u, _p]),
    "glCreateProgram": (_u, []),
    "glDeleteProgram": (None, [_u]),
    "glIsProgram": (ctypes.c_ubyte, [_u]),
    "glIsShader": (ctypes.c_ubyte, [_u]),
    "glBindBuffer": (None, [_u, _u]),
    "glClearBufferData": (None, [_u, _u, _u, _u, _p]),
}


class GL:
    """Lazily resolved GL functions; each attribute is a ctypes function."""

    def __init__(self) -> None:
        from ._egl import find

        lib = find("EGL")

        self._egl = ctypes.CDLL(lib or "libEGL.so.1")
        self._egl.eglGetProcAddress.restype = ctypes.c_void_p
        self._egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]

    def __getattr__(self, name: str) -> Any:  # a ctypes function
        if name not in _SIGNATURES:
            raise AttributeError(name)
        restype, argtypes = _SIGNATURES[name]
        addr = self._egl.eglGetProcAddress(name.encode())
        if not addr:
            raise RuntimeError(f"the driver has no {name}")
        fn = ctypes.CFUNCTYPE(restype, *argtypes)(addr)  # type: ignore[arg-type]
        setattr(self, name, fn)
        return fn

    def compile_log(self, stage: str, text: str) -> tuple[bool, str]:
        """Compile one stage on its own: (ok, info log). Leaves no object behind."""
        shader = self.glCreateShader(GL_SHADER_TYPES[stage])
        src = ctypes.c_char_p(text.encode())
        self.glShaderSource(shader, 1, ctypes.byref(src), None)
        self.glCompileShader(shader)
        status = ctypes.c_int(0)
        self.glGetShaderiv(shader, GL_COMPILE_STATUS, ctypes.byref(status))
        length = ctypes.c_int(0)
        self.glGetShaderiv(shader, GL_INFO_LOG_LENGTH, ctypes.byref(length))
        buf = ctypes.create_string_buffer(max(length.value, 1))
        self.glGetShaderInfoLog(shader, len(buf), None, buf)
        self.glDeleteShader(shader)
        return bool(status.value), buf.value.decode(errors="replace")

    def names_from(self) -> tuple[int, set[int]]:
        """Where the next program or shader name will come from, and which names of the
        window after it are in use now: see reap()."""
        first = self.glCreateProgram()  # the next name (programs and shaders share names)
        self.glDeleteProgram(first)
        return first, {n for n in range(first, first + REAP_WINDOW)
                       if self.glIsProgram(n) or self.glIsShader(n)}  # fmt: skip

    def reap(self, mark: tuple[int, set[int]]) -> int:
        """Delete the programs and shaders a failed build left behind (moderngl keeps them on
        a compile error): the names of the window from `mark` in use now and not then.
        Returns how many."""
        first, before = mark
        n = 0
        for name in range(first, first + REAP_WINDOW):
            if name in before:
                continue
            if self.glIsProgram(name):
                self.glDeleteProgram(name)
                n += 1
            elif self.glIsShader(name):
                self.glDeleteShader(name)
                n += 1
        return n

    def get_string(self, pname: int) -> str:
        value = self.glGetString(pname)
        return value.decode(errors="replace") if value else ""

    def get_int(self, pname: int) -> int:
        v = ctypes.c_int(0)
        self.glGetIntegerv(pname, ctypes.byref(v))
        return v.value
