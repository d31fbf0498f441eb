"""`render --workers/--cluster/--sweep`: frames and sweep points on many contexts (glslkit.batch)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from .. import batch
from ..errors import UsageError
from ..images import Animation, Outputs, contact_sheet
from ..scene import Job
from ._common import progress


def run(args: argparse.Namespace, job: Job) -> int:

    if job.debug.active:
        raise UsageError(
            "--debug and --probe print from one process: drop --workers/--cluster/--sweep"
        )
    if job.outputs:
        raise UsageError(
            "--out NAME=... is for a single render; with --workers/--sweep only -o is written"
        )
    sweeping = bool(args.sweep or args.sweep_list)
    if sweeping and job.draw.frames > 1:
        raise UsageError("--sweep renders one picture per point: drop --frames")
    if not sweeping and job.draw.frames == 1:
        raise UsageError(
            "--workers/--cluster share out --frames N or --sweep points; there is one frame here"
        )
    if sweeping:
        names = [n for n, _ in args.sweep]
        if len(set(names)) != len(names):
            raise UsageError(
                f"--sweep {names[0]}: each uniform once (the points are the cross product)"
            )
        points = batch.read_points(args.sweep_list) if args.sweep_list else []
        units = batch.sweep_units(args.sweep, points)
        return _sweep(args, job, units)
    units = [batch.Unit(i, i) for i in range(job.draw.frames)]
    return _frames(args, job, units)


def _notes(results: list) -> None:
    """The notes of the first share (every worker loads the same effect and says the same)."""
    for r in results:
        if r.notes:
            sys.stderr.write(r.notes)
            return


def _where(args: argparse.Namespace) -> str:
    return (
        f"Ray at {args.cluster}"
        if args.cluster
        else f"{args.workers} worker{'s' * (args.workers != 1)}"
    )


def _report(summary, what: str, args: argparse.Namespace) -> None:
    per = ", ".join(f"{w or 'main'} {n}" for w, n in sorted(summary.per_worker.items()))
    print(f"{summary.units} {what} in {summary.seconds:.2f} s ({summary.per_second:.1f}/s) on {_where(args)}"
          + (f": {per}" if per else ""))  # fmt: skip


def _frames(args: argparse.Namespace, job: Job, units: list) -> int:

    out = Path(args.output)
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise UsageError(f"-o {args.output}: frames go to a .gif or .mp4")
    outputs = Outputs()
    outputs.check(out, (".gif", ".mp4"), "animation")
    with progress(len(units), f"rendering {out.name}") as advance:
        results, summary = batch.run(
            job, units, workers=args.workers, cluster=args.cluster, progress=advance
        )
    _notes(results)
    bad = [r for r in results if r.error]
    if bad:
        outputs.abort()
        r = bad[0]
        print(f"frame {r.unit.frame}: {r.error}", file=sys.stderr)
        print(f"{len(bad)} of {len(units)} frames failed; {out} is unchanged", file=sys.stderr)
        return 1
    anim = Animation(out, job.draw.fps, outputs)
    try:
        for r in results:
            assert r.image is not None  # every frame succeeded (checked above)
            anim.add(r.image)
        anim.close()
        outputs.commit()
    except BaseException:
        anim.abort()
        outputs.abort()
        raise
    _report(summary, "frames", args)
    print(
        f"wrote {out} ({len(units)} frames at {job.draw.fps:g} fps, {results[0].primitives} primitives a frame)"
    )
    return 0


def _sweep(args: argparse.Namespace, job: Job, units: list) -> int:

    out = Path(args.output)
    if out.suffix.lower() != ".png":
        raise UsageError(f"-o {args.output}: a sweep writes its contact sheet as a .png")
    outputs = Outputs()
    outputs.check(out, (".png",), "contact sheet")
    files = {
        u.index: out.with_name(f"{out.stem}.{batch.point_name(dict(u.values))}.png") for u in units
    }
    index_path = out.with_suffix(".json")
    for f in files.values():
        outputs.check(f, (".png",), "sweep point")
    outputs.check(index_path, (".json",), "sweep index")
    with progress(len(units), f"sweeping {len(units)} points") as advance:
        results, summary = batch.run(
            job, units, workers=args.workers, cluster=args.cluster, progress=advance
        )
    _notes(results)
    panels, index = [], []
    shape = next(
        (r.image.shape for r in results if r.image is not None),
        (job.draw.pixels[1], job.draw.pixels[0], 4),
    )
    for r in results:
        label = batch.point_name(r.values).replace(",", ", ")
        entry = {"values": r.values, "file": None, "primitives": r.primitives, "error": r.error}
        if r.image is not None:
            path = files[r.unit.index]
            outputs.save(path, r.image)
            entry["file"] = path.name
            panels.append((r.image, f"{label}: {r.primitives} primitives"))
        else:
            grey = np.full(shape, 60, np.uint8)
            grey[..., 3] = 255
            panels.append((grey, f"{label}: FAILED"))
            print(f"point {label}: {r.error}", file=sys.stderr)
        index.append(entry)
    columns = max(1, min(len(panels), int(np.ceil(np.sqrt(len(panels))))))
    sheet = contact_sheet(panels, columns, title=f"{' '.join(args.effect)}: {len(units)} points")
    outputs.save(out, sheet)
    data = json.dumps({"effect": args.effect, "points": index}, indent=2, default=str)
    outputs.write(index_path, lambda tmp: tmp.write_text(data))
    outputs.commit()
    _report(summary, "points", args)
    print(
        f"wrote {out} (contact sheet), {len(units) - summary.failed} point files and {index_path}"
    )
    if summary.failed:
        print(f"{summary.failed} of {len(units)} points failed (their errors are above and in the index)",
              file=sys.stderr)  # fmt: skip
        return 1
    return 0
