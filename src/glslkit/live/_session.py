"""One live effect or pipeline file: reloaded on every save, the last good program kept, drawn
with the page's (or the window's) uniform values, camera, wireframe and clock.

All GL work happens here, on the thread that made the context; the server and the window only
call `apply`, `poll` and `render` from that thread and read the results.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import GlslkitError, UniformError, UsageError
from ..geometry._conventions import role_of
from ..gpu import Context
from ..images import display, opaque, to_uint8
from ..scene import Job, Scene, orbit_camera
from ._controls import Control, comment_of, control_for, starting_value

# Convention roles the page drives itself (camera, clock, mouse) rather than with a control.
_DRIVEN = {
    "projection", "view", "model", "modelview", "mvp", "viewprojection", "normal",
    "projection_inverse", "view_inverse", "modelview_inverse", "mvp_inverse", "identity",
    "camera_position", "time", "time_delta", "frame", "frame_rate", "resolution", "mouse",
    "date", "sample_rate", "channel_time", "channel_resolution",
}  # fmt: skip
_CAMERA = {"projection", "view", "model", "modelview", "mvp", "viewprojection", "normal",
           "camera_position", "view_inverse", "modelview_inverse", "mvp_inverse"}  # fmt: skip


@dataclass(frozen=True)
class LiveOptions:
    """How a live view runs: seconds between looks at the files, when to stop (None: at
    Ctrl-C), where to serve ("[HOST:]PORT") and whether a non-loopback address is allowed,
    and the PNG a window's S key writes (None: a name per frame)."""

    interval: float = 0.02
    duration: float | None = None
    serve: str | None = None
    allow_remote: str | None = None  # None: loopback only; "": this machine's names; "a,b": those
    save: str | None = None
    timeout: float = 0.0  # --serve: a frame longer than this (seconds; 0: no limit) is stopped


@dataclass
class Frame:
    """What one render produced: 8-bit RGBA pictures by output name, and its counts."""

    id: int
    images: dict[str, np.ndarray]
    primitives: int
    gpu_ms: float | None
    render_ms: float
    time: float


@dataclass
class View:
    """What the viewer changes without a recompile."""

    azimuth: float = 30.0
    elevation: float = 20.0
    zoom: float = 1.0
    wireframe: bool = False
    playing: bool = False
    time: float = 0.0
    mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    values: dict[str, Any] = field(default_factory=dict)  # uniform name -> value


def error_json(exc: BaseException) -> dict[str, Any]:
    """A load or draw error for the page: GlslkitError.to_json(), or the same shape for an
    error glslkit did not raise itself (a driver's OSError, a GL failure)."""
    if isinstance(exc, GlslkitError):
        return exc.to_json()
    return GlslkitError(f"{type(exc).__name__}: {exc}").to_json()


class _Program:
    """A loaded effect (or pipeline) and what draws it; released as a whole on reload."""

    outputs: list[str]
    controls: list[Control]
    files: list[str]
    camera_kind: str  # "orbit" | "mouse" | "none"
    shown: dict[str, str] = {}  # output -> how it is stretched (a new dict each draw)
    notes: list[str]
    printed: str | None = None  # with --debug: what printf wrote in the last frame
    defaulted: list[str]  # uniforms nobody gave a value, started from starting_value()

    def set(self, name: str, value: Any) -> None:
        """A viewer's value for uniform `name` (UniformError where nothing takes it)."""
        raise NotImplementedError

    def draw(
        self, view: View, frame: int, fps: float
    ) -> tuple[dict[str, np.ndarray], int, float | None]:
        """(8-bit RGBA pictures by output name, primitives, GPU ms or None) of one frame."""
        raise NotImplementedError

    def release(self) -> None:
        raise NotImplementedError


class _EffectProgram(_Program):
    def __init__(self, gpu: Context, job: Job, view: View):

        self.gpu, self.job = gpu, job
        self.scene = scene = Scene(gpu, job)
        try:
            fx = self.effect = scene.effect
            for name, value in list(view.values.items()):  # the viewer's values outlive a reload
                if name in fx.uniforms:
                    try:
                        fx[name] = value
                    except GlslkitError:
                        del view.values[name]
            roles = {
                n: fx.bindings.get(n) or role_of(n, u.type.name) for n, u in fx.uniforms.items()
            }
            used = {r for r in roles.values() if r}
            self.camera_kind = "orbit" if used & _CAMERA else "mouse" if "mouse" in used else "none"
            self.controls = []
            self.defaulted: list[str] = []
            unset = {u.name for u in fx.unset_uniforms()}
            for name, info in fx.uniforms.items():
                if roles.get(name) in _DRIVEN or info.array_length > 1 or info.type.is_matrix:
                    continue
                if name.startswith("_gk_"):  # printf's capacity and selection: glslkit's own
                    continue
                if info.type.base in ("sampler", "image"):
                    continue
                value = view.values.get(name, fx[name])
                c = control_for(name, info.type.name, info.type.base, info.type.components, value,
                                comment_of(_declaration_line(fx, name)))  # fmt: skip
                if c is None:
                    continue
                if name in unset and name not in view.values:  # a value to start from, said so
                    c = dataclasses.replace(c, value=starting_value(c))
                    start: Any = c.value
                    fx[name] = start if c.components > 1 or c.kind == "toggle" else start[0]
                    self.defaulted.append(name)
                self.controls.append(c)
            scene.plan(view.wireframe)
        except BaseException:
            self.release()
            raise
        self.notes = list(scene.notes)
        self.outputs = list(scene.names) + ([] if job.draw.samples else ["depth"])
        self.files = [*job.effect.paths, *fx.source.paths]
        self.base_camera = orbit_camera(job.camera, scene.mesh)

    def set(self, name: str, value: Any) -> None:
        self.effect[name] = value

    def draw(
        self, view: View, frame: int, fps: float
    ) -> tuple[dict[str, np.ndarray], int, float | None]:
        cam = dataclasses.replace(self.base_camera, azimuth=view.azimuth, elevation=view.elevation,
                                  distance=self.base_camera.distance * view.zoom)  # fmt: skip
        result = self.scene.render(time=view.time, frame=frame, camera=cam,
                                   wireframe=view.wireframe, mouse=view.mouse,
                                   depth="depth" in self.outputs)  # fmt: skip
        images = {}
        keep = self.job.draw.alpha != "opaque"
        self.shown = {}
        for name, img in result.images.items():
            if img.dtype == np.uint8:
                rgba = _rgba(img)
                images[name] = rgba if keep else opaque(rgba)
            else:
                images[name] = _shown(img, name, self.shown)
        if result.depth is not None:
            images["depth"] = _shown(result.depth, "depth", self.shown)
        trusted = self.gpu.caps.timer_trustworthy
        self.printed = result.printed.text() if result.printed is not None else None
        stats = result.stats
        assert stats is not None
        return images, stats.primitives, (stats.gpu_ms if trusted else None)

    def release(self) -> None:
        self.scene.release()


class _PipelineProgram(_Program):
    def __init__(self, gpu: Context, job: Job, view: View):
        from ..pipeline import build, check_spec, load_pipeline

        self.gpu, self.job = gpu, job
        self.spec = spec = load_pipeline(
            job.effect.files[0], job.inputs.textures, job.effect.include_path
        )
        check_spec(spec)
        notes: list[str] = []
        self.pipe, self.made = build(gpu, spec, size=job.draw.size or spec.size,
                                     defines=dict(job.effect.defines),
                                     include_path=list(job.effect.include_path),
                                     camera_spec=job.camera, values=dict(job.inputs.values),
                                     notes=notes)  # fmt: skip
        self.made.insert(0, self.pipe)
        self.defaulted = []
        self.notes = notes
        try:
            for name, value in list(view.values.items()):  # the viewer's values outlive a
                try:  # reload where they still fit
                    self.set(name, value)
                except GlslkitError:
                    del view.values[name]
            self.pipe.run(time=view.time, frame=0, uniforms=self._uniforms(view))
        except BaseException:
            self.release()
            raise
        final = self.pipe.key(spec.output or self.pipe.passes[-1].name)
        self.outputs = [final] + [k for k in self.pipe.textures if k != final]
        self.files = [str(spec.path)]
        for p in self.pipe.passes:
            self.files += list(p.effect.source.paths)
        self.camera_kind = "orbit" if any(p.mesh is not None for p in self.pipe.passes) else "none"
        self.base_camera = self.pipe.camera or self.pipe._default_camera()
        self.controls, seen = [], set()

        given: dict[str, set[str]] = {}  # a uniform the file sets per pass, to different values,
        for p in self.pipe.passes:  # is that pass's own (a blur's direction): no page control
            for name, value in p.uniforms.items():
                given.setdefault(name, set()).add(repr(value))
        seen |= {n for n, values in given.items() if len(values) > 1}
        for p in self.pipe.passes:
            fx = p.effect
            for name, info in fx.uniforms.items():
                role = fx.bindings.get(name) or role_of(name, info.type.name)
                if name in seen or name in p.inputs or role in _DRIVEN or info.type.is_matrix:
                    continue
                if name.startswith("_gk_"):  # printf's capacity and selection: glslkit's own
                    continue
                if info.array_length > 1 or info.type.base in ("sampler", "image"):
                    continue
                seen.add(name)
                value = view.values.get(name, p.uniforms.get(name, fx[name]))
                c = control_for(name, info.type.name, info.type.base, info.type.components,
                                value, comment_of(_declaration_line(fx, name)))  # fmt: skip
                if c is not None:
                    self.controls.append(c)

    def _uniforms(self, view: View) -> dict[str, Any]:
        return {**dict(self.job.inputs.values), **view.values}

    def set(self, name: str, value: Any) -> None:
        """The value on every pass that has the uniform: UniformError where none has it or it
        does not fit (then the page's value is refused, never kept to fail each frame)."""
        takers = [p.effect for p in self.pipe.passes
                  if name in p.effect.uniforms or p.effect._block_member(name)]  # fmt: skip
        if not takers:
            raise UniformError(f"no pass of {self.spec.path} has a uniform {name!r}")
        for fx in takers:
            fx[name] = value

    def draw(
        self, view: View, frame: int, fps: float
    ) -> tuple[dict[str, np.ndarray], int, float | None]:
        self.pipe.camera = dataclasses.replace(
            self.base_camera, azimuth=view.azimuth, elevation=view.elevation,
            distance=self.base_camera.distance * view.zoom,
        )  # fmt: skip
        self.pipe.run(time=view.time, frame=frame, fps=fps, uniforms=self._uniforms(view),
                      timed=True)  # a sync a pass: the page shows the frame's primitives  # fmt: skip
        self.shown = {}
        images = {k: _shown(self.pipe.read(k), k, self.shown) for k in self.outputs}
        gpu_ms = sum(self.pipe.timings.values()) * 1e3 if self.gpu.caps.timer_trustworthy else None
        return images, sum(self.pipe.primitives.values()), gpu_ms

    def release(self) -> None:
        for obj in reversed(self.made):
            obj.release()
        self.made = []


def _shown(data: np.ndarray, name: str, how: dict[str, str]) -> np.ndarray:
    """An output as the page shows it (8-bit RGBA, opaque), stretched as images.display says;
    the mapping recorded in `how` by name."""
    rgb, how[name] = display(data, name)
    return opaque(_rgba(to_uint8(rgb)))


def _rgba(img: np.ndarray) -> np.ndarray:
    """(H, W, 1..4) uint8 as (H, W, 4): grey spread to RGB, alpha full where absent."""
    c = img.shape[-1] if img.ndim == 3 else 1
    if img.ndim == 2:
        img = img[..., None]
    if c == 4:
        return img
    out = np.full((*img.shape[:2], 4), 255, np.uint8)
    if c == 1:
        out[..., :3] = img
    else:
        out[..., :c] = img[..., :c]
    return out


def _declaration_line(fx: Any, name: str) -> str | None:
    """The source line that declares uniform `name`, from the first stage that declares it."""
    for stage, decls in fx.declarations.items():
        d = decls.uniforms.get(name)
        if d is None:
            continue
        src = fx.source.stages[stage]
        if d.path in src.files:
            lines = src.file_lines[src.files.index(d.path)]
            if 1 <= d.line <= len(lines):
                return lines[d.line - 1]
    return None


def stamps(paths: list[Path]) -> dict[Path, int]:
    """Modification times of the files that exist now (an editor may delete and recreate one)."""
    out: dict[Path, int] = {}
    for f in paths:
        try:
            out[f] = f.stat().st_mtime_ns
        except OSError:
            out[f] = -1
    return out


class LiveSession:
    """The job's effect (or pipeline file), live: reloaded when a file changes (`poll`),
    changed by viewers' commands (`apply`), drawn on demand (`render`). `on_note` receives
    each note of a (re)load: the terminal prints it, a page could show it."""

    def __init__(self, gpu: Context, job: Job, *, on_note: Callable[[str], None] | None = None):
        self.gpu, self.job = gpu, job
        self.on_note = on_note
        self.is_pipeline = job.effect.is_pipeline
        az, el = job.camera.orbit or (30.0, 20.0)
        self.view = View(azimuth=az, elevation=el, wireframe=job.draw.wireframe)
        self.program: _Program | None = None
        self.error: dict[str, Any] | None = None  # the last load error, over the last good frame
        self.message: str | None = None  # the last control error
        self.frame: Frame | None = None
        self.frame_index = 0
        self.version = 0  # bumps on anything a viewer shows
        self.dirty = True
        self.reloads = 0
        self._seen: dict[Path, int] = {}
        self._failed: set[Path] = set()
        self._said: set[str] = set()
        self._draw_failed = False
        self.view.time = job.draw.time  # --time: where the clock starts
        self._clock = time.monotonic() - self.view.time

    # -- files
    def files(self) -> list[Path]:
        """The files watched for changes: the effect or pipeline file, every file the loaded
        program read (includes, the passes' effects), and those a failed load's errors name."""
        names = list(self.job.effect.paths)
        if self.program is not None:
            names += self.program.files
        return list(dict.fromkeys(Path(n) for n in [*names, *map(str, self._failed)]))

    def inputs(self) -> list[str]:
        """Every file the session reads (the job's inputs, the watched files, a pipeline's
        passes' images and buffers): what its output may never be."""
        out = [*self.job.files(), *map(str, self.files())]
        spec = getattr(self.program, "spec", None)
        if spec is not None:
            out += spec.files()
        return out

    def _stamps(self) -> dict[Path, int]:
        return stamps(self.files())

    def poll(self) -> bool:
        """Reload when any watched file changed since the last look; True when it did."""
        now = self._stamps()
        if now == self._seen:
            return False
        self.reload()
        self._seen = self._stamps()
        return True

    def reload(self) -> None:
        """Load the effect (or pipeline) again now. A failure keeps the last good program, prints
        the error to stderr and keeps it in `error` (as JSON); only a UsageError on the first
        load, with nothing loaded yet, is raised."""
        kind = _PipelineProgram if self.is_pipeline else _EffectProgram
        stamp = time.strftime("%H:%M:%S")
        try:
            program = kind(self.gpu, self.job, self.view)
        except Exception as exc:  # whatever a save breaks, the session lives
            if isinstance(exc, UsageError) and self.program is None and self.reloads == 0:
                raise
            self._draw_failed = False
            self.error = error_json(exc)
            paths = [d["path"] for d in self.error["diagnostics"]]
            self._failed = {Path(p) for p in paths if p and Path(p).exists()}
            kept = ("kept the last good program" if self.program is not None
                    else "nothing good has loaded yet; waiting for the next save")  # fmt: skip
            print(f"[{stamp}] {self.error['text']}\n[{stamp}] {kept}", file=sys.stderr,
                  flush=True)  # fmt: skip
            self.version += 1
            return
        self._failed = set()
        for text in program.notes:  # each note once a session, not on every save
            if self.on_note is not None and text not in self._said:
                self.on_note(text)
            self._said.add(text)
        if self.program is not None:
            self.program.release()
        self.program = program
        self.error = None
        self.reloads += 1
        self.dirty = True
        self.version += 1

    # -- the viewer's changes
    def apply(self, command: dict[str, Any]) -> None:
        """One change from a viewer: set, camera, mouse, wireframe, play, time, reset."""
        op = command.get("op")
        v = self.view
        self.message = None
        try:
            why = command_error(command)
            if why is not None:
                raise ValueError(why)
            if op == "set":
                name, value = str(command["name"]), _finite_value(command["value"])
                if self.program is not None:
                    self.program.set(name, value)
                v.values[name] = value
            elif op == "camera":
                v.azimuth = _number(command.get("azimuth", v.azimuth))
                v.elevation = max(-89.9, min(89.9, _number(command.get("elevation", v.elevation))))
                v.zoom = max(0.05, min(20.0, _number(command.get("zoom", v.zoom))))
            elif op == "mouse":
                values = command["value"]
                if not isinstance(values, list) or not 2 <= len(values) <= 4:
                    raise ValueError("a mouse value is [x, y] .. [x, y, click x, click y]")
                v.mouse = tuple([*(_number(x) for x in values), 0.0, 0.0][:4])  # type: ignore[assignment]
            elif op == "wireframe":
                v.wireframe = command.get("value", not v.wireframe) is True
            elif op == "play":
                v.playing = command.get("value", not v.playing) is True
                self._clock = time.monotonic() - v.time
            elif op == "time":  # seconds, at most what keeps the frame number an int32
                latest = min(1e9, (2**31 - 1) / max(self.job.draw.fps, 1e-9) - 1.0)
                v.time = min(max(0.0, _number(command["value"])), latest)
                self._clock = time.monotonic() - v.time
            elif op == "reset":
                az, el = self.job.camera.orbit or (30.0, 20.0)
                v.azimuth, v.elevation, v.zoom = az, el, 1.0
            else:
                raise UsageError(f"unknown command {op!r}")
        except Exception as exc:  # a bad command is refused; the session lives
            self.message = f"{op}: {exc}"
        self.dirty = True
        self.version += 1

    # -- drawing
    def render(self) -> Frame | None:
        """Draw with the current view; None while nothing good has loaded yet."""
        if self.program is None:
            self.dirty = False
            return None
        v = self.view
        fps = self.job.draw.fps
        if v.playing:
            v.time = time.monotonic() - self._clock
            if self.job.draw.frames > 1:
                period = self.job.draw.frames / fps
                v.time %= period
        frame = int(v.time * fps)
        t0 = time.perf_counter()
        try:
            images, prims, gpu_ms = self.program.draw(v, frame, fps)
        except Exception as exc:
            self.error = error_json(exc)
            self._draw_failed = True
            self.dirty = False
            self.version += 1
            return self.frame
        if self._draw_failed:  # a good frame clears a draw's error (a load error stays)
            self.error = None
            self._draw_failed = False
        self.frame_index += 1
        self.frame = Frame(self.frame_index, images, prims, gpu_ms,
                           (time.perf_counter() - t0) * 1e3, v.time)  # fmt: skip
        self.dirty = False
        self.version += 1
        return self.frame

    def state(self) -> dict[str, Any]:
        """Everything a viewer shows, as JSON-ready values."""
        p, f, v = self.program, self.frame, self.view
        return {
            "effect": " ".join(self.job.effect.files),
            "renderer": self.gpu.caps.renderer,
            "version": self.version,
            "frame": None if f is None else {
                "id": f.id, "primitives": f.primitives, "gpu_ms": f.gpu_ms,
                "render_ms": round(f.render_ms, 3), "time": f.time,
                "width": next(iter(f.images.values())).shape[1],
                "height": next(iter(f.images.values())).shape[0],
            },
            "outputs": [] if p is None else p.outputs,
            "shown": {} if p is None else dict(p.shown),  # how each non-8-bit output is mapped
            "controls": [] if p is None else [
                c.as_json() | {"value": _jsonable(v.values.get(c.name, c.value))} for c in p.controls
            ],
            "camera": {"kind": "none" if p is None else p.camera_kind, "azimuth": v.azimuth,
                       "elevation": v.elevation, "zoom": v.zoom},
            "wireframe": v.wireframe, "playing": v.playing, "time": v.time,
            "error": self.error, "message": self.message,
            "defaulted": [] if p is None else p.defaulted,
            "printed": None if p is None else p.printed,
            "files": [str(x) for x in self.files()],
            "reloads": self.reloads,  # loads that succeeded, the first included
        }  # fmt: skip

    def close(self) -> None:
        """Release the loaded program (the Context stays the caller's)."""
        if self.program is not None:
            self.program.release()
            self.program = None


COMMANDS = ("set", "camera", "mouse", "wireframe", "play", "time", "reset")
_BIGGEST = 1e15  # a command's number (pixels, degrees, seconds) is at most this in size


def command_error(command: Any) -> str | None:
    """Why a viewer's command is malformed (the server answers 400 with it), or None. Only its
    shape: a value the program refuses (a vec3 for a float) is said on the page instead."""
    if not isinstance(command, dict) or not isinstance(command.get("op"), str):
        return 'a command is {"op": ..., ...}'
    op = command["op"]
    if op not in COMMANDS:
        return f"unknown command {op!r} (commands: {', '.join(COMMANDS)})"

    def number(key: str, required: bool = False) -> str | None:
        if key not in command:
            return f"{op} needs {key!r}" if required else None
        value = command[key]
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"{op}: {key} is a number, not {_brief(value)}"
        if not math.isfinite(float(value)) or abs(value) > _BIGGEST:
            return f"{op}: {key} = {_brief(value)}: a finite number up to 1e15 in size, please"
        return None

    if op == "set":
        if not isinstance(command.get("name"), str) or not command["name"]:
            return 'set needs "name", a uniform\'s name'
        if "value" not in command:
            return 'set needs "value"'
        try:
            _finite_value(command["value"])
        except ValueError as exc:
            return f"set {command['name']}: {exc}"
    elif op == "camera":
        return number("azimuth") or number("elevation") or number("zoom")
    elif op == "mouse":
        values = command.get("value")
        if not isinstance(values, list) or not 2 <= len(values) <= 4:
            return "mouse: value is [x, y] .. [x, y, click x, click y]"
        for x in values:
            if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x) \
                    or abs(x) > _BIGGEST:  # fmt: skip
                return f"mouse: {_brief(x)} is not a finite number up to 1e15 in size"
    elif op in ("wireframe", "play"):
        if "value" in command and not isinstance(command["value"], bool):
            return f"{op}: value is true or false (JSON), not {_brief(command['value'])}"
    elif op == "time":
        return number("value", required=True)
    return None


def _brief(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) else str(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _number(value: Any) -> float:
    """A finite number from a command, else ValueError (NaN and infinities are refused)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{value!r} is not a number")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{value!r}: a finite number, please")
    return v


def _finite_value(value: Any) -> Any:
    """A uniform value from a command: a number, a bool or a list of them, all finite."""
    if isinstance(value, bool):
        return value
    if isinstance(value, list):
        if not value or len(value) > 16:
            raise ValueError("a value is a number or a list of 1..16 numbers")
        return [_finite_value(x) for x in value]
    n = _number(value)
    return int(n) if isinstance(value, int) else n


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (tuple, list)):
        return [_jsonable(x) for x in value]
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    return value
