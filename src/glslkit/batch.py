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

import argparse
import itertools
import math
import os
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import GlslkitError, InputError, UsageError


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
        return dict(self.unit.values)


@dataclass
class Summary:
    """How the work went: units per worker and frames per second."""

    units: int
    seconds: float
    per_worker: dict[str, int] = field(default_factory=dict)
    failed: int = 0

    @property
    def per_second(self) -> float:
        return self.units / self.seconds if self.seconds > 0 else math.inf


# -- the job: render's own arguments, without the parts that do not pickle ------------------
def job_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """What a worker needs of the render flags (the argparse namespace, minus the module)."""
    skip = {"module", "workers", "cluster", "sweep", "sweep_list"}
    return {k: v for k, v in vars(args).items() if k not in skip}


def job(effect: str | os.PathLike | Sequence[str | os.PathLike], **options: Any) -> dict[str, Any]:
    """A job from Python: `render`'s defaults, then `options` by flag name (mesh="quad",
    size=(256, 256), set={"innerTess": 4}, texture={"tex": "a.png"}, wireframe=True, ...)."""
    from .cli import create_parser

    effects = (
        [os.fspath(effect)]
        if isinstance(effect, str | os.PathLike)
        else [os.fspath(e) for e in effect]
    )
    args = create_parser("render").parse_args(["render", *effects, "-o", "unused.png"])
    out = job_from_args(args)
    for key, value in options.items():
        key = key.replace("-", "_")
        if key not in out:
            raise UsageError(f"batch: no render option {key!r} (options: {', '.join(sorted(out))})")
        if key in ("set", "texture", "bind", "channel", "buffer", "define") and isinstance(
            value, Mapping
        ):
            value = list(value.items())
        if key == "size" and isinstance(value, int):
            value = (value, value)
        out[key] = value
    return out


def _files_of(job: dict[str, Any]) -> list[str]:
    """Every file the job reads: effects, their includes, textures, channels, a mesh file."""
    from .source import load_effect

    files = [p.split("#", 1)[0] for p in job["effect"]]
    try:
        src = load_effect(files if len(files) > 1 else files[0], defines=dict(job["define"]),
                          include_path=job["include_path"], stages=dict(job.get("stage") or []) or None)  # fmt: skip
        files += list(src.paths)
    except GlslkitError:
        pass  # the worker reports the error itself
    files += [p for _, p in job.get("texture") or []] + [p for _, p in job.get("channel") or []]
    mesh = job.get("mesh")
    if mesh and Path(mesh).suffix:
        files.append(mesh)
    return list(dict.fromkeys(os.path.abspath(f) for f in files if os.path.exists(f)))


def bundle(job: dict[str, Any]) -> dict[str, bytes]:
    """The job's files by absolute path, to travel with a remote task."""
    return {f: Path(f).read_bytes() for f in _files_of(job)}


def _unpack(job: dict[str, Any], files: dict[str, bytes], into: Path) -> dict[str, Any]:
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
        base, hash_, rest = p.partition("#")
        return moved.get(os.path.abspath(base), base) + (hash_ + rest if hash_ else "")

    out = dict(job)
    out["effect"] = [where(p) for p in job["effect"]]
    out["texture"] = [(n, where(p)) for n, p in job.get("texture") or []]
    out["channel"] = [(n, where(p)) for n, p in job.get("channel") or []]
    if job.get("mesh") and Path(job["mesh"]).suffix:
        out["mesh"] = where(job["mesh"])
    out["include_path"] = [str(into / os.path.relpath(os.path.abspath(d), root)) if os.path.abspath(d).startswith(root)
                           else d for d in job.get("include_path") or []]  # fmt: skip
    return out


# -- a worker's share --------------------------------------------------------------------------
def render_units(
    job: dict[str, Any], units: Sequence[Unit], files: dict[str, bytes] | None = None
) -> list[Result]:
    """Render `units` in one context: compile once, draw each. Runs in a worker process or a
    Ray task; an error in one unit is its result, not the end of the others."""
    import contextlib
    import io
    import socket

    with tempfile.TemporaryDirectory(prefix="glslkit-batch-") as tmp:
        if files:
            job = _unpack(job, files, Path(tmp))
        said = io.StringIO()
        with contextlib.redirect_stderr(said):  # notes once, from the caller, not from every worker
            results = _render_units(job, units, f"{socket.gethostname()}:{os.getpid()}")
        if results:
            results[0].notes = said.getvalue()
        return results


def _render_units(job: dict[str, Any], units: Sequence[Unit], who: str) -> list[Result]:
    from .cli._build import apply_inputs, camera_for, load, mesh_for
    from .cli._render import attachments
    from .gpu import Context
    from .images import opaque

    args = argparse.Namespace(**job)
    out: list[Result] = []
    try:
        gpu = Context(device=args.device)
    except GlslkitError as exc:
        return [
            Result(u, None, error=exc.format() if hasattr(exc, "format") else str(exc), worker=who)
            for u in units
        ]
    with gpu:
        try:
            fx = load(gpu, args)
        except GlslkitError as exc:
            msg = (
                str(exc)
                if getattr(exc, "diagnostics", None)
                else (exc.format() if hasattr(exc, "format") else str(exc))
            )
            return [Result(u, None, error=msg, worker=who) for u in units]
        made: list[Any] = []
        try:
            mesh = mesh_for(args, fx)
            made += apply_inputs(gpu, fx, args)
            base = dict(fx.values)
            with gpu.target(
                args.size, color=attachments(fx, args), depth=True, samples=args.samples
            ) as target:
                camera = camera_for(args, mesh)
                plan = None
                for u in units:
                    t0 = time.perf_counter()
                    try:
                        for name, value in u.values:
                            fx[name] = value
                        if plan is None:
                            plan = target.plan(fx, mesh, mode=args.mode, patch_vertices=args.patch_vertices,
                                               wireframe=args.wireframe, cull=args.cull)  # fmt: skip
                        target.clear(args.background)
                        stats = plan.draw(camera=camera, instances=args.instances, time=u.frame / args.fps,
                                          frame=u.frame, fps=args.fps, stats=True)  # fmt: skip
                        image = target.read(0)
                        if image.dtype != np.uint8:
                            from .images import to_uint8

                            image = to_uint8(image)
                        if args.alpha == "opaque":
                            image = opaque(image)
                        out.append(
                            Result(u, image, stats.primitives, None, who, time.perf_counter() - t0)
                        )
                    except GlslkitError as exc:
                        text = exc.format() if hasattr(exc, "format") else str(exc)
                        out.append(Result(u, None, 0, text, who, time.perf_counter() - t0))
                    finally:
                        for name, _ in u.values:  # the next point starts from the job's own values
                            if name in base:
                                fx[name] = base[name]
        except GlslkitError as exc:
            done = {r.unit.index for r in out}
            text = exc.format() if hasattr(exc, "format") else str(exc)
            out += [Result(u, None, error=text, worker=who) for u in units if u.index not in done]
        finally:
            for obj in made:
                obj.release()
            fx.release()
    return out


# -- running: in order, on workers or a cluster --------------------------------------------------
def _chunks(units: Sequence[Unit], parts: int) -> list[list[Unit]]:
    """Contiguous runs, a few per worker so a slow one does not hold the end back."""
    n = max(1, min(len(units), parts))
    size = max(1, math.ceil(len(units) / n))
    return [list(units[i : i + size]) for i in range(0, len(units), size)]


def run(job: dict[str, Any], units: Sequence[Unit], *, workers: int = 1, cluster: str | None = None,
        progress: Callable[[], None] | None = None) -> tuple[list[Result], Summary]:  # fmt: skip
    """Every unit rendered; results in unit order, and how it went."""
    t0 = time.perf_counter()
    if cluster:
        results = _run_ray(job, units, cluster, workers, progress)
    elif workers <= 1:
        results = []
        for chunk in _chunks(units, max(1, len(units) // 8)):
            results += render_units(job, chunk)
            for _ in chunk:
                progress and progress()
    else:
        results = _run_pool(job, units, workers, progress)
    results.sort(key=lambda r: r.unit.index)
    per: dict[str, int] = {}
    for r in results:
        per[r.worker] = per.get(r.worker, 0) + 1
    return results, Summary(
        len(units), time.perf_counter() - t0, per, sum(r.error is not None for r in results)
    )


def _run_pool(job: dict[str, Any], units: Sequence[Unit], workers: int,
              progress: Callable[[], None] | None) -> list[Result]:  # fmt: skip
    import concurrent.futures
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")  # a forked GL driver is not safe
    chunks = _chunks(units, workers * 4)
    results: list[Result] = []
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=ctx) as pool:
        futures = [pool.submit(render_units, job, c) for c in chunks]
        for f in concurrent.futures.as_completed(futures):
            part = f.result()
            results += part
            for _ in part:
                progress and progress()
    return results


def _run_ray(job: dict[str, Any], units: Sequence[Unit], address: str, workers: int,
             progress: Callable[[], None] | None) -> list[Result]:  # fmt: skip
    try:
        import ray
    except ImportError:
        raise UsageError(
            "--cluster needs Ray: pip install 'glslkit[cluster]' (or pip install ray)"
        ) from None
    started = False
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"ignore_reinit_error": True, "log_to_driver": False}
        if address not in ("local",):
            kwargs["address"] = address
        try:
            ray.init(**kwargs)
        except Exception as exc:  # noqa: BLE001 - Ray raises many kinds; say what failed
            raise UsageError(f"--cluster {address}: cannot connect to Ray ({exc})") from None
        started = True
    try:
        gpus = ray.cluster_resources().get("GPU", 0)
        files = bundle(job)
        task = ray.remote(num_gpus=1 if gpus else 0, max_retries=1, retry_exceptions=True)(
            render_units
        )
        parts = max(workers, int(ray.cluster_resources().get("CPU", 1))) * 2
        pending = {task.remote(job, c, files): c for c in _chunks(units, parts)}
        results: list[Result] = []
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            ref = done[0]
            chunk = pending.pop(ref)
            try:
                part = ray.get(ref)
            except Exception as exc:  # noqa: BLE001 - a task that failed twice
                part = [Result(u, None, error=f"the Ray task failed twice: {exc}") for u in chunk]
            results += part
            for _ in part:
                progress and progress()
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


def read_points(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Sweep points from a file: JSON (a list of {name: value}) or CSV (a header of names)."""
    import csv
    import json

    p = Path(path)
    if not p.is_file():
        raise UsageError(f"--sweep-list {path}: no such file")
    if p.suffix.lower() == ".json":
        try:
            data = json.loads(p.read_text())
        except ValueError as exc:
            raise InputError(f"not JSON: {exc}", path=str(p)) from None
        if not isinstance(data, list) or not all(isinstance(d, dict) for d in data):
            raise InputError(
                'a JSON list of points, e.g. [{"innerTess": 2}, {"innerTess": 4}]', path=str(p)
            )
        return data
    rows = list(csv.DictReader(p.read_text().splitlines()))
    out = []
    for n, row in enumerate(rows, 2):
        point = {}
        for k, v in row.items():
            try:
                values = [float(x) for x in v.split(";")]
            except (ValueError, AttributeError):
                raise InputError(
                    f"column {k!r}: {v!r} is not a number", path=str(p), line=n
                ) from None
            values = [int(x) if x.is_integer() else x for x in values]
            point[k.strip()] = values[0] if len(values) == 1 else values
        out.append(point)
    if not out:
        raise InputError(
            "no points (a header line of uniform names, then one row per point)", path=str(p)
        )
    return out


def point_name(values: Mapping[str, Any]) -> str:
    """innerTess=2,outerTess=4: a file name fragment for a sweep point."""

    def fmt(v: Any) -> str:
        if isinstance(v, list | tuple):
            return "_".join(fmt(x) for x in v)
        return f"{v:g}" if isinstance(v, float) else str(v)

    return ",".join(f"{k}={fmt(v)}" for k, v in values.items())


# -- the Python API ------------------------------------------------------------------------------
def render_frames(effect: str | os.PathLike | Sequence[str | os.PathLike], frames: int, *, fps: float = 30.0,
                  workers: int = 1, cluster: str | None = None, **options: Any) -> list[np.ndarray]:  # fmt: skip
    """Frames 0..frames-1 (time = i / fps) as RGBA arrays, rendered by `workers` processes or
    on a Ray cluster ("local", "auto" or "ray://host:port")."""
    j = job(effect, fps=fps, **options)
    results, _ = run(j, [Unit(i, i) for i in range(frames)], workers=workers, cluster=cluster)
    bad = [r for r in results if r.error]
    if bad:
        raise InputError(f"frame {bad[0].unit.frame}: {bad[0].error}")
    return [r.image for r in results]  # type: ignore[misc]


def render_sweep(effect: str | os.PathLike | Sequence[str | os.PathLike], sweep: Mapping[str, Sequence[Any]], *,
                 points: Sequence[Mapping[str, Any]] = (), workers: int = 1, cluster: str | None = None,
                 **options: Any) -> list[Result]:  # fmt: skip
    """One render per point of the cross product of `sweep` (and of `points`): Results with
    their values, image (None where it failed) and error."""
    j = job(effect, **options)
    results, _ = run(j, sweep_units(list(sweep.items()), points), workers=workers, cluster=cluster)
    return results


__all__ = ["Result", "Summary", "Unit", "point_name", "read_points", "render_frames", "render_sweep",
           "run", "sweep_units"]  # fmt: skip
