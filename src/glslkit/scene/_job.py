"""A job: a frozen, picklable description of one render, the same for every front end.

The CLI turns flags into a Job in one place (`cli/_job.py`), Python callers build one with
`Job.make(effect, **options)` (option names as the flags, `set={"innerTess": 4}`), and batch
workers, the live session, the window and pipeline passes run jobs. Nothing here touches GL.
"""

from __future__ import annotations

import dataclasses
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from ..errors import GlslkitError, UsageError
from ..source import load_effect

Pairs = tuple[tuple[str, Any], ...]
Alpha = Literal["opaque", "keep"]
DEFAULT_SIZE = (512, 512)


def _pairs(
    value: Mapping[str, Any] | Sequence[Sequence[Any]] | None,
) -> tuple[tuple[Any, ...], ...]:
    if value is None:
        return ()
    if isinstance(value, Mapping):
        return tuple(value.items())
    return tuple(tuple(v) for v in value)


def _base(path: str) -> str:
    """A path without its '#Variant' section pick (kept when the file name has a '#')."""
    if "#" in path and not Path(path).exists():
        return path.split("#", 1)[0]
    return path


@dataclass(frozen=True)
class EffectRef:
    """Which effect and how its source is assembled: the files (one effect file, one file per
    stage, or one pipeline .toml), -D macros, -I folders, --stage and --section picks, and
    whether a lone fragment file is Shadertoy code."""

    files: tuple[str, ...]
    defines: tuple[tuple[str, str | None], ...] = ()
    include_path: tuple[str, ...] = ()
    stages: tuple[tuple[str, str], ...] = ()  # file -> stage word (vert, frag, ...)
    sections: tuple[tuple[str, str], ...] = ()  # stage -> section name
    shadertoy: bool = False
    one_pass: bool = False  # a glslViewer file compiled as one of its passes (by its defines)

    @property
    def is_pipeline(self) -> bool:
        """True for a pipeline file (.toml), a Shadertoy export (.json) or a glslViewer file
        of BUFFER_N passes: its passes name (or are) their own effects."""
        if not self.files:
            return False
        if self.files[0].lower().endswith((".toml", ".json")):
            return True
        return len(self.files) == 1 and not self.one_pass and self.is_glslviewer

    @property
    def is_glslviewer(self) -> bool:
        """True for one glslViewer fragment file with BUFFER_N / DOUBLE_BUFFER_N passes."""
        from ..source import is_glslviewer

        return bool(self.files) and is_glslviewer(self.files[0])

    @property
    def paths(self) -> list[str]:
        """The files as they are on disk (a '#Variant' suffix removed)."""
        return [_base(f) for f in self.files]

    @property
    def name(self) -> str:
        """What messages call the effect: its file names."""
        return " + ".join(self.files)

    def target(self) -> str | list[str]:
        """What `load_effect` / `Context.effect` take: one path, or the stage files."""
        return list(self.files) if len(self.files) > 1 else self.files[0]

    def options(self) -> dict[str, Any]:
        """The source options for `Context.effect` / `source.load_effect`."""
        stages = dict(self.stages)
        if self.shadertoy and len(self.files) == 1:
            stages.setdefault(self.files[0], "fragment")
        return {"defines": dict(self.defines), "include_path": list(self.include_path),
                "stages": stages or None, "sections": dict(self.sections) or None}  # fmt: skip

    def require(self) -> None:
        """UsageError (exit 2) for a file that does not exist."""
        require_files(self.files)

    def source(self, vulkan: bool = False) -> Any:
        """The stages as glslkit assembles them for the driver (printf calls removed), without
        compiling: for other compilers (glslang); with `vulkan`, Vulkan GLSL as written (not
        translated to GL). EffectError on a bad file."""
        from ..source._printf import strip

        self.require()
        return strip(load_effect(self.target(), **self.options(), vulkan=vulkan))

    def included(self) -> list[str]:
        """Every file the effect reads (its own files, then its includes); [] where the source
        cannot be assembled (the error is reported where the effect is loaded)."""
        if self.is_pipeline:
            return self.paths

        try:
            src = load_effect(self.target(), **self.options())
        except (GlslkitError, OSError):
            return self.paths
        return [*self.paths, *src.paths]


@dataclass(frozen=True)
class Inputs:
    """Values for the effect: uniforms and block members (`values`, in the order given),
    convention roles (`bind`), sampler files (`textures`, Shadertoy channels as iChannelN),
    storage buffers (a .npy file or a byte count), extra vertex attributes (.npy, divisor)
    and image uniforms backed by new textures (WxH, format)."""

    values: Pairs = ()
    bind: tuple[tuple[str, str], ...] = ()
    textures: tuple[tuple[str, str], ...] = ()
    buffers: tuple[tuple[str, str], ...] = ()
    attributes: tuple[tuple[str, str, int], ...] = ()
    images: tuple[tuple[str, tuple[int, ...], str], ...] = ()  # name, (W, H[, D]) or (N,), format

    def files(self) -> list[str]:
        """Every file these inputs read (a texture's several layers or faces each)."""
        from ._textures import TextureSpec

        out = []
        for name, spec in self.textures:
            try:
                out += list(TextureSpec.parse(spec, f"--texture {name}").files)
            except UsageError:  # reported where the texture is made; its files checked here
                head = [f.strip() for f in spec.rpartition(":")[0].split(",") if f.strip()]
                out += head or [spec]
        out += [p for _, p, _ in self.attributes]
        out += [v for _, v in self.values if isinstance(v, str)]  # --set NAME=FILE
        out += [s for _, s in self.buffers if not is_byte_count(s)]
        return out


@dataclass(frozen=True)
class CameraSpec:
    """The orbit camera: azimuth/elevation in degrees, the radius to frame around the mesh's
    centre (default: the mesh's bounding sphere), and the world's up axis (default +Y)."""

    orbit: tuple[float, float] | None = None
    radius: float | None = None
    up: tuple[float, float, float] | None = None

    @property
    def given(self) -> bool:
        """Whether any of the camera was given (else the mesh is framed)."""
        return self.orbit is not None or self.radius is not None or self.up is not None


@dataclass(frozen=True)
class DrawSpec:
    """How the draw is made: the target size in pixels (None: 512x512, or a pipeline file's own),
    mode, patch size, instances, state, clear colour, MSAA samples, PNG alpha, and the clock of
    an animation (frames at fps, the first at `time` seconds).

    State: depth_test 'less' (default), 'off', 'lequal', 'always' ... (gpu DEPTH_FUNCTIONS);
    depth_write False leaves the depth buffer unwritten; blend None, 'add', 'alpha',
    'premultiplied' or 'multiply'; point_size in pixels for points the program does not size;
    patch_order 'ccw', 'rows' or a permutation "0,1,3,2" of each patch's control points.
    wireframe: the polygon edges in glslkit's one colour over the shaded picture (RenderDoc's
    overlay), or with wireframe_own the edges alone, coloured by the effect's own fragments."""

    size: tuple[int, int] | None = None
    mode: str | None = None
    patch_vertices: int | None = None
    instances: int = 1
    wireframe: bool = False
    wireframe_own: bool = False
    cull: bool = False
    front_face: Literal["ccw", "cw"] = (
        "ccw"  # the winding of front faces, by the shader's API's rule
    )
    depth_test: str = "less"
    depth_write: bool = True
    blend: str | None = None
    point_size: float | None = None
    patch_order: str | None = None
    background: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    samples: int = 0
    alpha: Alpha = "opaque"
    frames: int = 1
    fps: float = 30.0
    time: float = 0.0  # seconds on the clock at the first frame

    def __post_init__(self) -> None:
        if self.wireframe_own and not self.wireframe:  # the effect's own lines are a wireframe
            object.__setattr__(self, "wireframe", True)

    def time_of(self, frame: int) -> float:
        """The clock at frame `frame`, in seconds: time + frame / fps."""
        return self.time + frame / self.fps

    @property
    def pixels(self) -> tuple[int, int]:
        """The size, or the default 512x512."""
        return self.size or DEFAULT_SIZE


@dataclass(frozen=True)
class DebugSpec:
    """printf and probes: on or off, "FILE:LINE:EXPR" probes, which invocation prints (a pixel
    from the bottom-left, gl_VertexID, gl_PrimitiveID, a compute invocation), the record cap."""

    enabled: bool = False
    probes: tuple[str, ...] = ()
    pixel: tuple[int, int] | None = None
    vertex: int | None = None
    patch: int | None = None
    invocation: tuple[int, int, int] | None = None
    cap: int = 1000

    @property
    def active(self) -> bool:
        """Whether printf debugging is on: `enabled`, or any probe given (a probe turns it on)."""
        return self.enabled or bool(self.probes)


@dataclass(frozen=True)
class Job:
    """One render: the effect, the mesh (a built-in name, a mesh file, or None for one that
    suits the effect), its inputs, the camera, the draw, printf debugging, the outputs wanted
    (fragment output name or "depth" -> path; `output` is the main picture), and the device."""

    effect: EffectRef
    mesh: str | None = None
    inputs: Inputs = field(default_factory=Inputs)
    camera: CameraSpec = field(default_factory=CameraSpec)
    draw: DrawSpec = field(default_factory=DrawSpec)
    debug: DebugSpec = field(default_factory=DebugSpec)
    output: str | None = None
    outputs: tuple[tuple[str, str], ...] = ()
    device: str | None = None

    def files(self) -> list[str]:
        """Every file the job reads: effects and their includes, textures, buffers, attribute
        arrays, a mesh file; each once, as given."""
        out = [*self.effect.included(), *self.inputs.files()]
        if self.mesh and Path(self.mesh).suffix:
            out.append(self.mesh)
        return list(dict.fromkeys(out))

    def require_files(self) -> None:
        """UsageError (exit 2) naming the first file of the job that does not exist."""
        require_files([*self.effect.files, *self.inputs.files()])

    def replace(self, **changes: Any) -> Job:
        """A copy with top-level fields changed (dataclasses.replace)."""
        return dataclasses.replace(self, **changes)

    def with_draw(self, **changes: Any) -> Job:
        """A copy with DrawSpec fields changed."""
        return dataclasses.replace(self, draw=dataclasses.replace(self.draw, **changes))

    @classmethod
    def make(
        cls, effect: str | os.PathLike[str] | Sequence[str | os.PathLike[str]], **options: Any
    ) -> Job:
        """A job from Python, with the CLI's option names and defaults: mesh="quad",
        size=(256, 256) or 256, set={"innerTess": 4}, texture={"tex": "a.png"},
        channel={0: "noise.png"}, wireframe=True, orbit=(30, 20), define={"N": "4"}, ...
        UsageError for an unknown option (the message lists them)."""
        files = ((os.fspath(effect),) if isinstance(effect, str | os.PathLike)
                 else tuple(os.fspath(e) for e in effect))  # fmt: skip
        sections: dict[str, dict[str, Any]] = {"effect": {}, "inputs": {}, "camera": {},
                                               "draw": {}, "debug": {}, "job": {}}  # fmt: skip
        textures: list[tuple[str, str]] = []
        for key, value in options.items():
            key = key.replace("-", "_")
            where = _OPTION.get(key)
            if where is None:
                raise UsageError(
                    f"no render option {key!r} (options: {', '.join(sorted(_OPTION))})"
                )
            section, name = where
            if key == "size" and isinstance(value, int):
                value = (value, value)
            if key in ("texture", "channel"):
                pairs = _pairs(value)
                textures += [
                    (f"iChannel{n}" if key == "channel" else str(n), os.fspath(p)) for n, p in pairs
                ]
                continue
            if key in _PAIRED:
                value = _pairs(value)
            if key in ("include_path", "probe"):
                value = tuple(os.fspath(v) for v in value)
            sections[section][name] = value
        if textures:
            sections["inputs"]["textures"] = tuple(textures)
        return cls(
            EffectRef(files, **sections["effect"]),
            inputs=Inputs(**sections["inputs"]),
            camera=CameraSpec(**sections["camera"]),
            draw=DrawSpec(**sections["draw"]),
            debug=DebugSpec(**sections["debug"]),
            **sections["job"],
        )


# option (flag) name -> (part of the job, field)
_OPTION: dict[str, tuple[str, str]] = {
    "define": ("effect", "defines"), "include_path": ("effect", "include_path"),
    "stage": ("effect", "stages"), "section": ("effect", "sections"),
    "shadertoy": ("effect", "shadertoy"),
    "set": ("inputs", "values"), "bind": ("inputs", "bind"), "texture": ("inputs", "textures"),
    "channel": ("inputs", "textures"), "buffer": ("inputs", "buffers"),
    "attr": ("inputs", "attributes"), "image": ("inputs", "images"),
    "orbit": ("camera", "orbit"), "radius": ("camera", "radius"), "up": ("camera", "up"),
    "size": ("draw", "size"), "mode": ("draw", "mode"), "patch_vertices": ("draw", "patch_vertices"),
    "instances": ("draw", "instances"), "wireframe": ("draw", "wireframe"), "cull": ("draw", "cull"),
    "front_face": ("draw", "front_face"),
    "wireframe_own": ("draw", "wireframe_own"),
    "background": ("draw", "background"), "samples": ("draw", "samples"), "alpha": ("draw", "alpha"),
    "frames": ("draw", "frames"), "fps": ("draw", "fps"), "time": ("draw", "time"), "depth_test": ("draw", "depth_test"),
    "depth_write": ("draw", "depth_write"), "blend": ("draw", "blend"),
    "point_size": ("draw", "point_size"), "patch_order": ("draw", "patch_order"),
    "debug": ("debug", "enabled"), "probe": ("debug", "probes"), "pixel": ("debug", "pixel"),
    "vertex": ("debug", "vertex"), "patch": ("debug", "patch"), "invocation": ("debug", "invocation"),
    "cap": ("debug", "cap"),
    "mesh": ("job", "mesh"), "output": ("job", "output"), "outputs": ("job", "outputs"),
    "device": ("job", "device"),
}  # fmt: skip
_PAIRED = {"define", "stage", "section", "set", "bind", "buffer", "attr", "image", "outputs"}


def is_byte_count(spec: str) -> bool:
    """Whether a --buffer value is BYTES (a number), not a file."""
    return spec.strip().isdigit()


def bad_byte_count(spec: str) -> bool:
    """Whether a --buffer value looks like a number but is no count of bytes (-4, 1e3, 0x10,
    2.5) and names no file: a mistake to name as such, not a file that is missing."""
    numeric = re.fullmatch(
        r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|[-+]?0[xX][0-9a-fA-F]+", spec.strip()
    )
    return numeric is not None and not is_byte_count(spec) and not Path(spec).exists()


def require_files(paths: Sequence[str]) -> None:
    """UsageError (exit 2) naming the first path that does not exist or is a folder
    ('#Variant' ignored)."""
    for p in paths:
        base = Path(_base(p))
        if not base.exists():
            raise UsageError(f"no such file: {p}")
        if base.is_dir():
            raise UsageError(f"{p}: is a folder; give the files in it")
