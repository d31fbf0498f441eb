"""EGL devices through ctypes: what is there, before any context is made."""

from __future__ import annotations

import ctypes
import glob
from dataclasses import dataclass

EGL_EXTENSIONS = 0x3055
EGL_VENDOR = 0x3053
EGL_DRM_DEVICE_FILE_EXT = 0x3233
EGL_RENDERER_EXT = 0x335F

EGL_ERRORS = {
    0x3000: "EGL_SUCCESS", 0x3001: "EGL_NOT_INITIALIZED", 0x3002: "EGL_BAD_ACCESS",
    0x3003: "EGL_BAD_ALLOC", 0x3004: "EGL_BAD_ATTRIBUTE", 0x3005: "EGL_BAD_CONFIG",
    0x3006: "EGL_BAD_CONTEXT", 0x3007: "EGL_BAD_CURRENT_SURFACE", 0x3008: "EGL_BAD_DISPLAY",
    0x3009: "EGL_BAD_MATCH", 0x300A: "EGL_BAD_NATIVE_PIXMAP", 0x300B: "EGL_BAD_NATIVE_WINDOW",
    0x300C: "EGL_BAD_PARAMETER", 0x300D: "EGL_BAD_SURFACE", 0x300E: "EGL_CONTEXT_LOST",
}  # fmt: skip

VENDOR_DIRS = ("/usr/share/glvnd/egl_vendor.d", "/etc/glvnd/egl_vendor.d")


@dataclass(frozen=True)
class EglDevice:
    index: int
    extensions: tuple[str, ...]
    drm_file: str | None
    renderer: str | None

    @property
    def is_software(self) -> bool:
        return "EGL_MESA_device_software" in self.extensions

    @property
    def is_nvidia(self) -> bool:
        return "EGL_NV_device_cuda" in self.extensions or "nvidia" in (self.renderer or "").lower()

    @property
    def kind(self) -> str:
        if self.is_software:
            return "software (Mesa llvmpipe)"
        if self.is_nvidia:
            return "NVIDIA"
        return "hardware"

    def describe(self) -> str:
        extra = f", {self.drm_file}" if self.drm_file else ""
        return f"EGL device {self.index}: {self.kind}{extra}"


@dataclass(frozen=True)
class EglProbe:
    library: str | None
    gl_library: str | None
    devices: tuple[EglDevice, ...]
    error: str | None
    vendor_files: tuple[str, ...]


def vendor_files() -> tuple[str, ...]:
    found: list[str] = []
    for d in VENDOR_DIRS:
        found += sorted(glob.glob(f"{d}/*.json"))
    return tuple(found)


def find(name: str) -> str | None:
    """The soname of libNAME: loading libNAME.so.1 directly is a millisecond; find_library
    runs ldconfig in a subprocess, so it is only the fallback."""
    soname = f"lib{name}.so.1"
    try:
        ctypes.CDLL(soname)
        return soname
    except OSError:
        from ctypes import util

        return util.find_library(name)


def probe() -> EglProbe:
    """Find libEGL and list its devices; never raises. Asked once a process (devices do not
    come and go under a running program, and each enumeration costs milliseconds and memory)."""
    if _PROBED:
        return _PROBED[0]
    found = _probe()
    if found.devices:
        _PROBED.append(found)
    return found


_PROBED: list[EglProbe] = []


def _probe() -> EglProbe:
    lib = find("EGL")
    gl = find("GL")
    files = vendor_files()
    if lib is None:
        return EglProbe(None, gl, (), "libEGL.so.1 not found", files)
    try:
        egl = ctypes.CDLL(lib)
    except OSError as exc:
        return EglProbe(lib, gl, (), f"cannot load {lib}: {exc}", files)
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    egl.eglGetError.restype = ctypes.c_int
    query_addr = egl.eglGetProcAddress(b"eglQueryDevicesEXT")
    string_addr = egl.eglGetProcAddress(b"eglQueryDeviceStringEXT")
    if not query_addr or not string_addr:
        return EglProbe(lib, gl, (), "EGL has no EGL_EXT_device_enumeration", files)
    query = ctypes.CFUNCTYPE(
        ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_int)
    )(query_addr)
    string = ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int)(string_addr)
    handles = (ctypes.c_void_p * 32)()
    count = ctypes.c_int(0)
    if not query(32, handles, ctypes.byref(count)):
        code = egl.eglGetError()
        return EglProbe(
            lib, gl, (), f"eglQueryDevicesEXT failed: {EGL_ERRORS.get(code, hex(code))}", files
        )
    devices = []
    for i in range(count.value):
        ext = string(handles[i], EGL_EXTENSIONS) or b""
        drm = string(handles[i], EGL_DRM_DEVICE_FILE_EXT)
        renderer = string(handles[i], EGL_RENDERER_EXT)
        egl.eglGetError()  # clear EGL_BAD_PARAMETER from unsupported queries
        devices.append(
            EglDevice(
                i,
                tuple(ext.decode().split()),
                drm.decode() if drm else None,
                renderer.decode() if renderer else None,
            )
        )
    error = None if devices else "EGL lists no devices (is a vendor ICD installed?)"
    return EglProbe(lib, gl, tuple(devices), error, files)
