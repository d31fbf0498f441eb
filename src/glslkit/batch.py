"""Renders past one process: animation frames and parameter sweeps on K worker processes
(each with its own context) or as Ray tasks on a cluster, assembled in order.

    import glslkit as gk
    frames = gk.batch.render_frames("examples/icosphere.glsl", 300, workers=4,
                                    set={"innerTess": 6, "outerTess": 6})
    points = gk.batch.render_sweep("examples/quad.glsl", {"TessLevelInner": [1, 2, 3],
                                   "TessLevelOuter": [1, 4]}, mesh="quad", wireframe=True)

A unit of work is a frame (time = i / fps) or a sweep point (uniform values); a worker compiles
the effect once and renders its share of units. The same draws in fresh contexts give the same
bytes on llvmpipe, so the result does not depend on how the work was split. Workers are spawned
(not forked: a forked GL driver is not safe), and on Ray each task carries the effect's files
(includes, textures, mesh files) and writes them into a temporary folder where it runs.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import json
import math
import os
import socket
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._files import read_bytes
from .errors import GlslkitError, InputError, MissingDependency, UsageError
from .gpu import Context
from .images import opaque, to_uint8
from .scene import Job, Scene
from .worker import Pool


@dataclass(frozen=True)
class Unit:
    """One frame or one sweep point."""

    index: int
    frame: int = 0
    values: tuple[tuple[str, Any], ...] = ()


@dataclass
class Result:
    """A unit's picture (RGBA uint8, top row first) or the error that stopped it."""

    unit: Unit
    image: np.ndarray | None
    primitives: int = 0
    error: str | None = None
    worker: str = ""
    seconds: float = 0.0
    notes: str = ""  # what the worker printed (glslkit's notes), on the first unit of a share

    @property
    def values(self) -> dict[str, Any]:
        """The unit's sweep values as a dict, uniform name -> value (empty for a plain frame)."""
        return dict(self.unit.values)


@dataclass
class Summary:
    """How the work went: units per worker and frames per second."""

    units: int
    seconds: float
    per_worker: dict[str, int] = field(default_factory=dict)
    failed: int = 0
    lost: list[str] = field(default_factory=list)  # units whose worker died and that ran again

    @property
    def per_second(self) -> float:
        """Units done per wall-clock second, failed ones included; inf when no time was measured."""
        return self.units / self.seconds if self.seconds > 0 else math.inf


# -- the job's files, to travel with a remote task -----------------------------------------
def bundle(job: Job) -> dict[str, bytes]:
    """Every file the job reads (Job.files: effects, includes, textures, buffers, attribute
    arrays, a mesh file) by absolute path, to travel with a remote task."""
    paths = dict.fromkeys(os.path.abspath(f) for f in job.files() if os.path.isfile(f))
    return {f: Path(f).read_bytes() for f in paths}


def _unpack(job: Job, files: dict[str, bytes], into: Path) -> Job:
    """The job with its files written under `into` (same layout) and its paths pointing there."""
    if not files:
        return job
    root = os.path.commonpath([os.path.dirname(f) for f in files])
    moved = {}
    for f, data in files.items():
        dest = into / os.path.relpath(f, root)
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_bytes(data)
        moved[f] = str(dest)

    def where(p: str) -> str:
        if p.strip().isdigit():  # a buffer given by its size
            return p
        base, hash_, rest = p.partition("#")
        if os.path.abspath(p) in moved:
            return moved[os.path.abspath(p)]
        return moved.get(os.path.abspath(base), base) + (hash_ + rest if hash_ else "")

    def inside(d: str) -> str:
        a = os.path.abspath(d)
        return str(into / os.path.relpath(a, root)) if a.startswith(root) else d

    ref = dataclasses.replace(job.effect, files=tuple(where(p) for p in job.effect.files),
                              include_path=tuple(inside(d) for d in job.effect.include_path),
                              stages=tuple((where(f), s) for f, s in job.effect.stages))  # fmt: skip
    inputs = dataclasses.replace(
        job.inputs,
        textures=tuple((n, where(p)) for n, p in job.inputs.textures),
        buffers=tuple((n, where(p)) for n, p in job.inputs.buffers),
        attributes=tuple((n, where(p), d) for n, p, d in job.inputs.attributes),
    )
    mesh = where(job.mesh) if job.mesh and Path(job.mesh).suffix else job.mesh
    return dataclasses.replace(job, effect=ref, inputs=inputs, mesh=mesh)


# -- a worker's share --------------------------------------------------------------------------
def render_units(
    job: Job, units: Sequence[Unit], files: dict[str, bytes] | None = None
) -> list[Result]:
    """Render `units` in one context: compile once, draw each. Runs in a worker process or a
    Ray task; an error in one unit is its result, not the end of the others."""

    with tempfile.TemporaryDirectory(prefix="glslkit-batch-") as tmp:
        if not files:
            return _render_units(job, units, f"{socket.gethostname()}:{os.getpid()}")
        job = _unpack(job, files, Path(tmp))
        results = _render_units(job, units, f"{socket.gethostname()}:{os.getpid()}")
    root = os.path.commonpath([os.path.dirname(f) for f in files])
    for r in results:  # messages name the user's files, not this task's copies of them
        r.error = r.error.replace(tmp, root) if r.error else r.error
        r.notes = r.notes.replace(tmp, root) if r.notes else r.notes
    return results


def _render_units(job: Job, units: Sequence[Unit], who: str) -> list[Result]:

    out: list[Result] = []
    try:
        gpu = Context(device=job.device)
    except GlslkitError as exc:
        return [Result(u, None, error=exc.format(), worker=who) for u in units]
    with gpu:
        try:
            scene = Scene(gpu, job)
        except GlslkitError as exc:
            return [Result(u, None, error=exc.format(), worker=who) for u in units]
        with scene:
            for u in units:
                t0 = time.perf_counter()
                try:
                    frame = scene.render(time=job.draw.time_of(u.frame), frame=u.frame,
                                         values=dict(u.values))  # fmt: skip
                    image = to_uint8(frame.color)
                    if job.draw.alpha == "opaque":
                        image = opaque(image)
                    assert frame.stats is not None
                    out.append(Result(u, image, frame.stats.primitives, None, who,
                                      time.perf_counter() - t0))  # fmt: skip
                except GlslkitError as exc:
                    out.append(Result(u, None, 0, exc.format(), who, time.perf_counter() - t0))
            if out:
                out[0].notes = "".join(f"note: {n}\n" for n in scene.notes)
    return out


# -- running: in order, on workers or a cluster --------------------------------------------------
CHUNK_BYTES = 64 << 20  # the pictures one chunk sends back at most (all held until it returns)


def _chunks(units: Sequence[Unit], parts: int, job: Job | None = None) -> list[list[Unit]]:
    """Contiguous runs, a few per worker so a slow one does not hold the end back, and none
    whose pictures (RGBA8 at the job's size) pass CHUNK_BYTES: a 10,000-point sweep at 1024^2
    is 40 GB of pictures, which must arrive a few at a time, not a quarter at once."""
    n = max(1, min(len(units), parts))
    size = max(1, math.ceil(len(units) / n))
    if job is not None:
        w, h = job.draw.pixels
        size = min(size, max(1, CHUNK_BYTES // (w * h * 4)))
    return [list(units[i : i + size]) for i in range(0, len(units), size)]


def run(job: Job, units: Sequence[Unit], *, workers: int = 1, cluster: str | None = None,
        progress: Callable[[], None] | None = None,
        on_result: Callable[[Result], None] | None = None) -> tuple[list[Result], Summary]:  # fmt: skip
    """Every unit rendered; results in unit order, and how it went. `on_result` sees each
    result as it arrives (in any order) and may drop its picture (result.image = a thumbnail)
    so that a long sweep does not hold every picture in memory."""
    t0 = time.perf_counter()
    lost: list[str] = []

    def arrived(part: list[Result]) -> None:
        for r in part:
            if on_result is not None:
                on_result(r)
            progress and progress()

    if cluster:
        results = _run_ray(job, units, cluster, workers, arrived)
    elif workers <= 1:
        results = []
        for chunk in _chunks(units, max(1, len(units) // 8), job):
            part = render_units(job, chunk)
            arrived(part)
            results += part
    else:
        results = _run_pool(job, units, workers, arrived, lost)
    results.sort(key=lambda r: r.unit.index)
    per: dict[str, int] = {}
    for r in results:
        per[r.worker] = per.get(r.worker, 0) + 1
    return results, Summary(len(units), time.perf_counter() - t0, per,
                            sum(r.error is not None for r in results), lost)  # fmt: skip


def _share(args: tuple[Job, list[Unit]]) -> list[Result]:
    return render_units(*args)


def _describe(chunk: Sequence[Unit]) -> str:
    """'frames 4, 5, 6' or 'points innerTess=2, innerTess=3': what a chunk held."""
    if any(u.frame for u in chunk) or not chunk[0].values:
        return "frame" + "s" * (len(chunk) > 1) + " " + ", ".join(str(u.frame) for u in chunk)
    return (
        "point"
        + "s" * (len(chunk) > 1)
        + " "
        + "; ".join(point_name(dict(u.values)) for u in chunk)
    )


def _run_pool(job: Job, units: Sequence[Unit], workers: int,
              arrived: Callable[[list[Result]], None], lost: list[str]) -> list[Result]:  # fmt: skip
    """Chunks of units on K worker processes (glslkit.worker.Pool: started fresh, so this
    works from a REPL, a notebook or a script without the __main__ guard). A chunk whose
    worker dies is tried once more in a fresh one (said in `lost`); lost twice, its units
    carry the reason."""
    chunks = _chunks(units, workers * 4, job)
    chunk_of = {id(c): c for c in chunks}
    results: list[Result] = []
    failed: set[int] = set()  # chunks whose last try failed too

    def done(item: tuple[Job, list[Unit]], part: Any) -> None:
        chunk = chunk_of[id(item[1])]
        if isinstance(part, BaseException):
            failed.add(id(item[1]))
            part = [
                Result(u, None, error=f"{part} while rendering {_describe(chunk)}") for u in chunk
            ]
        results.extend(part)
        arrived(part)

    with Pool(workers) as pool:
        pool.map(_share, [(job, c) for c in chunks], done=done)
        for i, why in pool.retried:
            again = ("tried again in a fresh one, which failed too" if id(chunks[i]) in failed
                     else "they were rendered again in a fresh one")  # fmt: skip
            lost.append(f"the worker rendering {_describe(chunks[i])} died ({why}); {again}")
    return results


def _run_ray(job: Job, units: Sequence[Unit], address: str, workers: int,
             progress: Callable[[list[Result]], None]) -> list[Result]:  # fmt: skip
    try:
        import ray
    except ImportError:
        raise MissingDependency(
            "--cluster needs Ray: pip install 'glslkit[cluster]' (or pip install ray)"
        ) from None
    started = False
    try:
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"ignore_reinit_error": True, "log_to_driver": False,
                                      "logging_level": "ERROR"}  # fmt: skip
            if address not in ("local",):
                kwargs["address"] = address
            started = True  # before init: a stop while Ray starts shuts down what it started
            try:
                ray.init(**kwargs)
            except Exception as exc:
                raise UsageError(f"--cluster {address}: cannot connect to Ray ({exc})") from None
        gpus = ray.cluster_resources().get("GPU", 0)
        files = bundle(job)
        task = ray.remote(num_gpus=1 if gpus else 0, max_retries=1, retry_exceptions=True)(
            render_units
        )
        parts = max(workers, int(ray.cluster_resources().get("CPU", 1))) * 2
        pending = {task.remote(job, c, files): c for c in _chunks(units, parts, job)}  # type: ignore[call-arg]
        results: list[Result] = []
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            ref = done[0]
            chunk = pending.pop(ref)
            try:
                part = ray.get(ref)
            except Exception as exc:
                part = [Result(u, None, error=f"the Ray task failed twice: {exc}") for u in chunk]
            here = os.getcwd().rstrip(os.sep) + os.sep  # the task names absolute paths: as given
            for r in part:
                r.error = r.error.replace(here, "") if r.error else r.error
                r.notes = r.notes.replace(here, "") if r.notes else r.notes
            results += part
            progress(part)
        return results
    finally:
        if started and address == "local":
            ray.shutdown()


# -- sweeps --------------------------------------------------------------------------------------
def sweep_units(
    axes: Sequence[tuple[str, Sequence[Any]]] = (), points: Sequence[Mapping[str, Any]] = ()
) -> list[Unit]:
    """The cross product of the axes, then any listed points; each a Unit of uniform values."""
    units = []
    if axes:
        names = [n for n, _ in axes]
        for i, combo in enumerate(itertools.product(*(v for _, v in axes))):
            units.append(Unit(i, 0, tuple(zip(names, combo, strict=True))))
    for p in points:
        units.append(Unit(len(units), 0, tuple(p.items())))
    return units


def read_points(path: str | os.PathLike, limit: int | None = None) -> list[dict[str, Any]]:
    """Sweep points from a file: JSON (a list of {name: value}) or CSV (a header of names),
    UTF-8 (a byte-order mark allowed). InputError for a bad file; UsageError for more than
    `limit` points, found before the rest is read."""

    p = Path(path)
    if not p.exists():
        raise UsageError(f"--sweep-list {path}: no such file")
    raw = read_bytes(p, "points")  # a regular file within its size limit
    try:
        text = raw.decode("utf-8-sig")  # a BOM (Excel's CSV) is not part of the first name
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start}: {raw[exc.start:exc.start + 1]!r}); "
                         "save it as UTF-8", path=str(p)) from None  # fmt: skip
    if p.suffix.lower() == ".json":
        try:
            data = json.loads(text)
        except (ValueError, RecursionError) as exc:
            raise InputError(f"not JSON: {exc}", path=str(p)) from None
        if not isinstance(data, list) or not all(isinstance(d, dict) for d in data):
            raise InputError(
                'a JSON list of points, e.g. [{"innerTess": 2}, {"innerTess": 4}]', path=str(p)
            )
        if not data or not all(data):
            raise InputError('no points: write at least one {"name": value}', path=str(p))
        _limit(len(data), limit, p)
        for i, point in enumerate(data, 1):
            for k, v in point.items():
                flat = v if isinstance(v, list) else [v]
                if any(isinstance(x, float) and not math.isfinite(x) for x in flat):
                    raise InputError(f"point {i}: {k} = {v}: finite numbers only (JSON's NaN "
                                     "and Infinity are Python's, not JSON)", path=str(p))  # fmt: skip
        return data
    out: list[dict[str, Any]] = []
    rows = csv.DictReader(text.splitlines())
    n = 1
    try:
        for n, row in enumerate(rows, 2):
            _limit(len(out) + 1, limit, p)
            point = {}
            for k, v in row.items():
                if k is None:
                    raise InputError("more values than the header has names", path=str(p), line=n)
                if v is None:
                    raise InputError(f"column {k!r}: no value (the row has fewer values than the "
                                     "header has names)", path=str(p), line=n)  # fmt: skip
                try:
                    values = [float(x) for x in v.split(";")]
                except (ValueError, AttributeError):
                    shown = repr(v) if len(v) <= 40 else repr(v[:37]) + "..."
                    raise InputError(
                        f"column {k!r}: {shown} is not a number", path=str(p), line=n
                    ) from None
                values = [int(x) if x.is_integer() else x for x in values]
                point[k.strip()] = values[0] if len(values) == 1 else values
            out.append(point)
    except csv.Error as exc:
        raise InputError(
            f"not CSV as a points list reads it: {exc}", path=str(p), line=n + 1
        ) from None
    if not out:
        raise InputError(
            "no points (a header line of uniform names, then one row per point)", path=str(p)
        )
    return out


def _limit(count: int, limit: int | None, p: Path) -> None:
    if limit is not None and count > limit:
        raise UsageError(f"--sweep-list {p}: more than {limit:,} points; at most {limit:,} a run "
                         "(split the list over several runs)")  # fmt: skip


def point_name(values: Mapping[str, Any], digits: int = 6) -> str:
    """innerTess=2,outerTess=4: a file name fragment for a sweep point, floats to `digits`
    significant digits (%g)."""

    def fmt(v: Any) -> str:
        if isinstance(v, list | tuple):
            return "_".join(fmt(x) for x in v)
        return f"{v:.{digits}g}" if isinstance(v, float) else str(v)

    return ",".join(f"{k}={fmt(v)}" for k, v in values.items())


# -- the Python API ------------------------------------------------------------------------------
def _job(effect: str | os.PathLike | Sequence[str | os.PathLike] | Job, **options: Any) -> Job:
    if isinstance(effect, Job):
        return effect.replace(**options) if options else effect
    return Job.make(effect, **options)


def render_frames(effect: str | os.PathLike | Sequence[str | os.PathLike] | Job, frames: int, *,
                  fps: float = 30.0, workers: int = 1, cluster: str | None = None,
                  **options: Any) -> list[np.ndarray]:  # fmt: skip
    """Frames 0..frames-1 (time = i / fps) as RGBA uint8 arrays (top row first), rendered by
    `workers` processes or on a Ray cluster ("local", "auto" or "ray://host:port"). `options`
    are render's (Job.make). InputError naming the first frame that failed, with its reason."""
    j = (
        _job(effect, fps=fps, **options)
        if not isinstance(effect, Job)
        else effect.with_draw(fps=fps)
    )
    results, _ = run(j, [Unit(i, i) for i in range(frames)], workers=workers, cluster=cluster)
    bad = [r for r in results if r.error]
    if bad:
        raise InputError(
            f"frame {bad[0].unit.frame} ({len(bad)} of {frames} failed): {bad[0].error}"
        )
    return [r.image for r in results]  # type: ignore[misc]


def render_sweep(effect: str | os.PathLike | Sequence[str | os.PathLike] | Job,
                 sweep: Mapping[str, Sequence[Any]], *, points: Sequence[Mapping[str, Any]] = (),
                 workers: int = 1, cluster: str | None = None, errors: str = "raise",
                 **options: Any) -> list[Result]:  # fmt: skip
    """One render per point of the cross product of `sweep` (and of `points`): Results with
    their values, image and primitives. A point that fails raises InputError with its values
    and reason (errors="keep": it is returned with image None and its error instead)."""
    if errors not in ("raise", "keep"):
        raise UsageError(f"errors={errors!r}: use 'raise' or 'keep'")
    j = _job(effect, **options)
    results, _ = run(j, sweep_units(list(sweep.items()), points), workers=workers, cluster=cluster)
    bad = [r for r in results if r.error]
    if bad and errors == "raise":
        raise InputError(f"sweep point {point_name(bad[0].values)} ({len(bad)} of {len(results)} "
                         f"failed): {bad[0].error}")  # fmt: skip
    return results


__all__ = ["Result", "Summary", "Unit", "bundle", "point_name", "read_points", "render_frames",
           "render_sweep", "run", "sweep_units"]  # fmt: skip
