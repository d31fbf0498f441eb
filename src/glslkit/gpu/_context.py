"""The headless OpenGL 4 context: device choice, capabilities, ownership of GL objects."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import moderngl

from ..errors import DriverError
from ._egl import EglDevice, EglProbe, probe
from ._gl import GL

if TYPE_CHECKING:
    from ._program import Effect
    from ._target import Target

MIN_VERSION = 400
_LIVE: list[Context] = []  # contexts not yet released, most recent last
_CURRENT: list[Context | None] = [None]
INSTALL_HINT = "sudo apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri"

LIMIT_NAMES = (
    "GL_MAX_TEXTURE_SIZE",
    "GL_MAX_COLOR_ATTACHMENTS",
    "GL_MAX_DRAW_BUFFERS",
    "GL_MAX_SAMPLES",
    "GL_MAX_PATCH_VERTICES",
    "GL_MAX_TESS_GEN_LEVEL",
    "GL_MAX_GEOMETRY_OUTPUT_VERTICES",
    "GL_MAX_VERTEX_ATTRIBS",
    "GL_MAX_UNIFORM_BLOCK_SIZE",
    "GL_MAX_UNIFORM_BUFFER_BINDINGS",
    "GL_MAX_VERTEX_UNIFORM_BLOCKS",
    "GL_MAX_FRAGMENT_UNIFORM_BLOCKS",
    "GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS",
    "GL_MAX_TRANSFORM_FEEDBACK_SEPARATE_ATTRIBS",
    "GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS",
    "GL_MAX_COMPUTE_SHARED_MEMORY_SIZE",
    "GL_MAX_SHADER_STORAGE_BLOCK_SIZE",
)
_RAW_LIMITS = {"GL_MAX_PATCH_VERTICES": 0x8E7D, "GL_MAX_TESS_GEN_LEVEL": 0x8E7E}


@dataclass(frozen=True)
class Caps:
    """What the driver is and what it allows."""

    version: tuple[int, int]
    version_string: str
    glsl_version: str
    renderer: str
    vendor: str
    device: EglDevice | None
    limits: Mapping[str, Any] = field(default_factory=dict)
    extensions: frozenset[str] = frozenset()

    @property
    def is_software(self) -> bool:
        r = self.renderer.lower()
        return "llvmpipe" in r or "softpipe" in r or "swrast" in r

    @property
    def timer_trustworthy(self) -> bool:
        """llvmpipe answers timer queries with 0 ns for draws that take 200 ms."""
        return not self.is_software

    def limit(self, name: str) -> int:
        return int(self.limits[name])

    def as_dict(self) -> dict[str, Any]:
        return {
            "renderer": self.renderer,
            "vendor": self.vendor,
            "version": self.version_string,
            "gl_version": f"{self.version[0]}.{self.version[1]}",
            "glsl_version": self.glsl_version,
            "is_software": self.is_software,
            "device": self.device.describe() if self.device else None,
            "limits": dict(self.limits),
            "extensions": len(self.extensions),
        }


def _choose(request: str | int | None, found: EglProbe) -> tuple[list[EglDevice], list[str]]:
    """Devices to try in order for a request, and notes on the choice."""
    devices = list(found.devices)
    if request is None or request == "" or request == "auto":
        hardware = [d for d in devices if not d.is_software]
        software = [d for d in devices if d.is_software]
        return hardware + software, []
    if isinstance(request, int) or str(request).isdigit():
        index = int(request)
        chosen = [d for d in devices if d.index == index]
        if not chosen:
            raise _driver_error(f"EGL device index {index} does not exist", found)
        return chosen, []
    name = str(request).lower()
    if name in ("llvmpipe", "software", "cpu", "mesa"):
        chosen = [d for d in devices if d.is_software]
    elif name in ("nvidia", "gpu", "hardware"):
        chosen = [d for d in devices if (d.is_nvidia if name == "nvidia" else not d.is_software)]
    else:
        raise DriverError(
            f"unknown device {request!r}: use 'llvmpipe', 'nvidia', 'gpu', or an EGL device index"
        )
    if not chosen:
        raise _driver_error(f"no {name} EGL device found", found)
    return chosen, []


def _driver_error(what: str, found: EglProbe, tried: Sequence[str] = ()) -> DriverError:
    lines = [f"no usable OpenGL 4 driver: {what}"]
    lines.append(
        f"  libEGL: {found.library or 'not found'}; libGL: {found.gl_library or 'not found'}"
    )
    lines.append(f"  EGL vendor files: {', '.join(found.vendor_files) or 'none'}")
    if found.devices:
        lines += [f"  {d.describe()}" for d in found.devices]
    elif found.error:
        lines.append(f"  EGL: {found.error}")
    lines += [f"  tried {t}" for t in tried]
    lines.append(f"  fix: {INSTALL_HINT}   (Mesa llvmpipe, CPU-only, works everywhere)")
    lines.append(
        "  NVIDIA: point __EGL_VENDOR_LIBRARY_FILENAMES at the driver's 10_nvidia.json (in "
        "/usr/share/glvnd/egl_vendor.d/ or /usr/local/nvidia/share/glvnd/egl_vendor.d/)"
    )
    return DriverError("\n".join(lines))


class Context:
    """A headless core-profile GL 4 context on one EGL device.

    device: None (prefer hardware, else llvmpipe), "llvmpipe", "nvidia", or an EGL index;
    GLSLKIT_DEVICE sets the default.
    """

    def __init__(self, device: str | int | None = None):
        if device is None:
            device = os.environ.get("GLSLKIT_DEVICE") or None
        found = probe()
        if found.library is None or found.gl_library is None:
            raise _driver_error("the EGL/GL libraries are missing", found)
        candidates, self.notes = _choose(device, found)
        tried: list[str] = []
        self.mgl: moderngl.Context | None = None
        for dev in candidates or [None]:
            kwargs = {"device_index": dev.index} if dev is not None else {}
            # Mesa answers a 4.0 request with its highest core version; NVIDIA gives exactly
            # what is asked, so hardware devices are asked for 4.6 first.
            versions = (
                (MIN_VERSION,)
                if dev is None or dev.is_software
                else (460, 450, 440, 430, 420, 410, MIN_VERSION)
            )
            for version in versions:
                try:
                    self.mgl = moderngl.create_context(
                        standalone=True, backend="egl", require=version, **kwargs
                    )
                    break
                except Exception as exc:  # glcontext raises plain Exception with EGL's code
                    if version == MIN_VERSION:
                        tried.append(f"{dev.describe() if dev else 'default EGL display'}: {exc}")
            if self.mgl is not None:
                self.device = dev
                break
        if self.mgl is None:
            raise _driver_error("context creation failed on every device", found, tried)
        if tried:
            self.notes.append("fell back after: " + "; ".join(tried))
        self.gl = GL()
        self._objects: dict[int, tuple[str, str, Any]] = {}
        self._bindings: dict[tuple[str, str], int] = {}  # (kind, block name) -> binding point
        self._counter = 0
        self._caps: Caps | None = None
        # A standalone EGL context has no default framebuffer; keep one bound so that
        # draws with rasterizer discard (captures) are complete.
        self._scratch = self.mgl.simple_framebuffer((1, 1))
        self._scratch.use()
        _LIVE.append(self)
        _CURRENT[0] = self

    def activate(self) -> None:
        """Make this context current (several may exist; each call site that draws uses this)."""
        if _CURRENT[0] is not self and self.mgl is not None:
            self.mgl.__enter__()
            _CURRENT[0] = self

    # -- capabilities -------------------------------------------------------
    @property
    def caps(self) -> Caps:
        if self._caps is None:
            info = self.mgl.info
            limits = {k: info[k] for k in LIMIT_NAMES if k in info}
            for name, enum in _RAW_LIMITS.items():
                limits[name] = self.gl.get_int(enum)
            code = self.mgl.version_code
            self._caps = Caps(
                version=(code // 100, (code // 10) % 10),
                version_string=info["GL_VERSION"],
                glsl_version=self.gl.get_string(0x8B8C),  # GL_SHADING_LANGUAGE_VERSION
                renderer=info["GL_RENDERER"],
                vendor=info["GL_VENDOR"],
                device=self.device,
                limits=limits,
                extensions=frozenset(self.mgl.extensions),
            )
        return self._caps

    # -- ownership ------------------------------------------------------------
    def _track(self, kind: str, label: str, obj: Any) -> int:
        self._counter += 1
        self._objects[self._counter] = (kind, label, obj)
        return self._counter

    def _untrack(self, key: int) -> None:
        self._objects.pop(key, None)

    def owned(self) -> list[tuple[str, str, Any]]:
        """(kind, label, object) of every glslkit object not yet released."""
        return list(self._objects.values())

    def live_objects(self) -> list[tuple[str, str]]:
        """(kind, label) of every glslkit object not yet released."""
        return [(kind, label) for kind, label, _ in self._objects.values()]

    def finish(self) -> None:
        """Wait until the GPU has done everything submitted (for wall-clock timing)."""
        self.activate()
        self.mgl.finish()

    def gl_error(self) -> str | None:
        err = self.mgl.error
        return None if err == "GL_NO_ERROR" else err

    # -- factories ------------------------------------------------------------
    def effect(
        self,
        path: str | os.PathLike | Sequence[str | os.PathLike] | None = None,
        *,
        source: str | None = None,
        defines: Mapping[str, str | None] | None = None,
        include_path: Sequence[str | os.PathLike] = (),
        varyings: Sequence[str] = (),
        fragment_outputs: Mapping[str, int] | None = None,
    ) -> Effect:
        """Compile and link an effect file (or `source` text); mapped errors on failure."""
        from ..source import load_effect, parse_effect
        from ._program import Effect

        self.activate()
        if source is not None:
            src = parse_effect(source, defines=defines, include_path=include_path)
        elif path is not None:
            src = load_effect(path, defines=defines, include_path=include_path)
        else:
            raise TypeError("effect() needs a path or source=")
        return Effect(self, src, varyings=varyings, fragment_outputs=fragment_outputs)

    def target(
        self,
        size: tuple[int, int],
        color: Sequence[str | tuple[str, str]] = ("rgba8",),
        depth: bool = True,
        samples: int = 0,
    ) -> Target:
        """An offscreen framebuffer: color attachments by format name, optional depth."""
        from ._target import Target, TargetSpec

        self.activate()
        return Target(self, TargetSpec.make(size, color, depth, samples))

    def target_for(self, *textures: Any) -> Target:
        """A target that draws into existing Textures (no depth): ping-pong passes."""
        from ._target import Target, TargetSpec

        self.activate()
        return Target(
            self,
            TargetSpec.make(textures[0].size, [t.format for t in textures], False, 0),
            list(textures),
        )

    def texture(
        self, size: tuple[int, int], fmt: str = "rgba8", data: Any = None, **sampling: Any
    ) -> Any:
        """A 2D texture (formats as for targets), optionally filled from an (H, W[, C]) array."""
        from ._texture import Texture

        self.activate()
        return Texture(self, size, fmt, data, **sampling)

    def texture_stack(self, kind: str, data: Any, fmt: str = "rgba8", **sampling: Any) -> Any:
        """A 2D array ("2d_array"), 3D ("3d") or cube-map ("cube") texture from (layers, H, W, C)."""
        from ._texture import TextureStack

        self.activate()
        return TextureStack(self, kind, data, fmt, **sampling)

    def texture_file(self, path: str, **sampling: Any) -> Any:
        """An RGBA8 texture from an image file."""
        from ._texture import texture_from_file

        self.activate()
        return texture_from_file(self, path, **sampling)

    def buffer(self, data: Any = None, *, size: int | None = None) -> Any:
        """Raw GPU memory for storage buffers, from bytes/an array or of `size` bytes."""
        from ._texture import Buffer

        self.activate()
        return Buffer(self, data, size=size)

    def block_buffer(self, layout: Any, values: Mapping[str, Any] | None = None) -> Any:
        """A buffer for one block (a layout.BlockLayout), optionally packed with `values`."""
        from ._buffer import BlockBuffer

        self.activate()
        return BlockBuffer(self, layout, values)

    def binding_for(
        self, kind: str, name: str, explicit: int | None, taken: set[int] = frozenset()
    ) -> int:  # type: ignore[assignment]
        """A block's binding point: its layout(binding=N), else one per block name shared by
        every program, skipping points that this program's own explicit bindings hold."""
        if explicit is not None:
            return explicit
        key = (kind, name)
        binding = self._bindings.get(key)
        if binding is None or binding in taken:
            used = {b for (k, _), b in self._bindings.items() if k == kind} | set(taken)
            binding = next(i for i in range(1, 1 << 16) if i not in used)
            self._bindings.setdefault(key, binding)
        return binding

    # -- lifetime -------------------------------------------------------------
    def release(self) -> None:
        if self.mgl is None:
            return
        self.activate()
        for _, _, obj in list(self._objects.values()):
            obj.release()
        self._scratch.release()
        self.mgl.release()
        self.mgl = None
        if self in _LIVE:
            _LIVE.remove(self)
        _CURRENT[0] = None
        if _LIVE:
            _LIVE[-1].activate()

    def __enter__(self) -> Context:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def describe_probe() -> dict[str, Any]:
    found = probe()
    return {
        "libEGL": found.library,
        "libGL": found.gl_library,
        "vendor_files": list(found.vendor_files),
        "devices": [d.describe() for d in found.devices],
        "error": found.error,
    }
