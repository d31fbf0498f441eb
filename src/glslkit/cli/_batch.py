"""`render --workers/--cluster/--sweep`: frames and sweep points on many contexts (glslkit.batch)."""

from __future__ import annotations

import argparse
import functools
import json
import math
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .. import batch
from .._words import plural
from ..errors import GlslkitError, UniformError, UsageError
from ..images import Animation, Outputs, contact_sheet
from ..scene import Job
from ._build import QUIET, note
from ._common import progress

MAX_POINTS = 10_000  # a sweep's points a run (each is a file beside -o)
THUMB = 160  # the contact sheet's panels, in pixels on the longer side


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
        count = math.prod(len(v) for _, v in args.sweep) if args.sweep else 0
        if count > MAX_POINTS:
            sizes = " x ".join(f"{len(v)} {n}" for n, v in args.sweep)
            raise UsageError(f"--sweep: {count:,} points ({sizes}); at most {MAX_POINTS:,} a run: "
                             "narrow a range or take a larger :STEP (or list the points you need "
                             "with --sweep-list, which holds as many)")  # fmt: skip
        if len(set(names)) != len(names):
            raise UsageError(
                f"--sweep {names[0]}: each uniform once (the points are the cross product)"
            )
        points = batch.read_points(args.sweep_list, limit=MAX_POINTS) if args.sweep_list else []
        if count + len(points) > MAX_POINTS:
            raise UsageError(f"{count + len(points):,} sweep points: at most {MAX_POINTS:,} a run")
        swept = dict.fromkeys([*names, *(k for p in points for k in p)])
        given = {n for n, _ in job.inputs.values}
        for name in swept:
            if name in given:
                raise UsageError(f"--sweep {name} and --set {name}: the sweep sets it at every point; "
                                 "drop one")  # fmt: skip
        declared_or_refuse(job, list(swept))
        units = batch.sweep_units(args.sweep, points)
        return _sweep(args, job, units)
    units = [batch.Unit(i, i) for i in range(job.draw.frames)]
    return _frames(args, job, units)


def declared_or_refuse(job: Job, names: list[str]) -> None:
    """UsageError for a swept name no stage declares (a uniform, or a block's member by
    Block.member, block[1].member or an anonymous block's member name), with the closest
    name: before any point is rendered, as --set typos are."""
    import difflib

    from ..source import load_effect
    from ..source._decls import EffectDeclarations

    try:
        decls = EffectDeclarations.of(load_effect(job.effect.target(), **job.effect.options()))
    except GlslkitError:
        return  # the effect's own error is reported by the first point
    known = set(decls.declared_uniforms())
    for d in decls.values():
        for b in d.blocks:
            known |= {b.name, *([b.instance] if b.instance else [])}
            if not b.instance:
                known |= {m.name for m in b.members}
    uniforms = decls.declared_uniforms()
    for name in names:
        base = re.split(r"[.\[]", name, maxsplit=1)[0]
        if base not in known:
            close = difflib.get_close_matches(base, sorted(known), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            # a bad uniform, as for --set: exit 1 (the CLI contract), not a usage error
            raise UniformError(f"--sweep {name}: {job.effect.name} declares no uniform {base!r}{hint} "
                               f"(uniforms: {', '.join(sorted(known)) or 'none'})")  # fmt: skip
        if name == base or base not in uniforms:
            continue  # a whole uniform, or a block's member (Block.member): the draw checks it
        decl = next(d.uniforms[base] for d in decls.values() if base in d.uniforms)
        struct = next((d.structs[decl.glsl_type] for d in decls.values()
                       if decl.glsl_type in d.structs), None)  # fmt: skip
        if re.fullmatch(r"\w+(\[\d+\])+", name) and struct is None:
            raise UniformError(f"--sweep {name}: uniform '{base}' is an array; a sweep sets "
                               f"it whole ({base}=...), not one element")  # fmt: skip
        if not decls.declares_path(name):  # a struct member misspelt, an index past the end
            listed = f": {', '.join(m.name for m in struct.members)}" if struct else ""
            raise UniformError(f"--sweep {name}: {job.effect.name} declares no uniform {name!r} "
                               f"({base} is {decl.glsl_type}{decl.array or ''}{listed})")  # fmt: skip


def _notes(results: list) -> None:
    """The notes of the first share (every worker loads the same effect and says the same)."""
    for r in results:
        if r.notes and not QUIET["on"]:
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
    with Outputs(job.files()) as outputs:
        outputs.check(out, (".gif", ".mp4"), "animation")
        with progress(len(units), f"rendering {out.name}") as advance:
            results, summary = batch.run(
                job, units, workers=args.workers, cluster=args.cluster, progress=advance
            )
        _notes(results)
        _lost(summary)
        bad = [r for r in results if r.error]
        if bad:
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
        except BaseException:
            anim.abort()
            raise
    _report(summary, "frames", args)
    print(
        f"wrote {out} ({len(units)} frames at {job.draw.fps:g} fps, {plural(results[0].primitives, 'primitive')} a frame)"
    )
    return 0


def _sweep(args: argparse.Namespace, job: Job, units: list) -> int:

    out = Path(args.output)
    if out.suffix.lower() != ".png":
        raise UsageError(f"-o {args.output}: a sweep writes its contact sheet as a .png")
    inputs = [*job.files(), *([args.sweep_list] if args.sweep_list else [])]
    with Outputs(inputs) as outputs:
        outputs.check(out, (".png",), "contact sheet")
        files = {u.index: out.with_name(f"{out.stem}.{part}.png") for u, part in _file_parts(units)}
        index_path = out.with_suffix(".json")
        for f in files.values():
            outputs.check(f, (".png",), "sweep point")
        outputs.check(index_path, (".json",), "sweep index")

        def written(r: batch.Result) -> None:  # each point to disk as it comes; a thumbnail kept
            if r.image is not None:
                outputs.save(files[r.unit.index], r.image)
                r.image = _thumbnail(r.image)

        with progress(len(units), f"sweeping {len(units)} points") as advance:
            results, summary = batch.run(job, units, workers=args.workers, cluster=args.cluster,
                                         progress=advance, on_result=written)  # fmt: skip
        _notes(results)
        _lost(summary)
        if summary.failed == len(units):  # nothing to show: an earlier sheet stays as it was
            for r in results:
                _say_failed(r)
            print(f"every one of the {len(units)} points failed (their errors are above); "
                  f"{out} is unchanged", file=sys.stderr)  # fmt: skip
            return 1
        code = _sheet(args, job, results, summary, files, out, index_path, outputs)
    _report(summary, "points", args)
    print(
        f"wrote {out} (contact sheet), {len(units) - summary.failed} point files and {index_path}"
    )
    if summary.failed:
        print(f"{summary.failed} of {len(units)} points failed (their errors are above and in the index)",
              file=sys.stderr)  # fmt: skip
    return code


def _file_parts(units: list) -> list[tuple[Any, str]]:
    """Each sweep point's part of its file name: name=value pairs, safe on any file system,
    at most 120 characters, and different for different points: floats get the digits that
    tell them apart (k=0.1 and k=0.1000001), and points still alike (a long name cut short)
    end in their index."""
    from .. import batch

    def part(unit: Any, digits: int) -> str:
        text = re.sub(r"[^\w.,=+-]", "_", batch.point_name(dict(unit.values), digits))
        return text[:120].rstrip(".") or f"point{unit.index}"

    for digits in (6, 9, 12, 17):
        parts = [part(u, digits) for u in units]
        if len(set(parts)) == len(parts):
            return list(zip(units, parts, strict=True))
    seen: dict[str, int] = {}
    for p in parts:
        seen[p] = seen.get(p, 0) + 1
    return [(u, p if seen[p] == 1 else f"{p[:110].rstrip('.')}.{u.index}")
            for u, p in zip(units, parts, strict=True)]  # fmt: skip


def _sheet(args: argparse.Namespace, job: Job, results: list, summary: Any, files: dict,
           out: Path, index_path: Path, outputs: Outputs) -> int:  # fmt: skip
    """The point files, the labelled contact sheet and the JSON index, into `outputs`."""
    from .. import batch

    panels, index = [], []
    shape = next(
        (r.image.shape for r in results if r.image is not None),
        _thumbnail(np.zeros((job.draw.pixels[1], job.draw.pixels[0], 4), np.uint8)).shape,
    )
    for r in results:
        label = batch.point_name(r.values).replace(",", ", ")
        entry = {"values": r.values, "file": None, "primitives": r.primitives, "error": r.error}
        if r.image is not None:
            path = files[r.unit.index]
            entry["file"] = path.name
            panels.append((r.image, f"{label}: {plural(r.primitives, 'primitive')}"))
        else:
            grey = np.full(shape, 60, np.uint8)
            grey[..., 3] = 255
            panels.append((grey, f"{label}: FAILED: {_reason(r.error)}"))
            _say_failed(r)
        index.append(entry)
    columns = max(1, min(len(panels), int(np.ceil(np.sqrt(len(panels))))))
    sheet = contact_sheet(panels, columns, title=f"{' '.join(args.effect)}: {len(results)} points")
    outputs.save(out, sheet)
    data = json.dumps({"effect": args.effect, "points": index}, indent=2, default=str)
    outputs.write(index_path, functools.partial(Path.write_text, data=data))
    return 1 if summary.failed else 0


def _say_failed(r: Any) -> None:
    """A failed point's values and error, on stderr (both cut to a readable length)."""
    from .. import batch

    label = batch.point_name(r.values).replace(",", ", ")
    shown = label if len(label) <= 120 else label[:117] + "..."
    error = str(r.error) if len(str(r.error)) <= 2000 else str(r.error)[:1997] + "..."
    print(f"point {shown}: {error}", file=sys.stderr)


def _thumbnail(image: np.ndarray) -> np.ndarray:
    """The picture at most THUMB pixels on its longer side (nearest: pixels stay pixels)."""
    h, w = image.shape[:2]
    k = max(1, math.ceil(max(h, w) / THUMB))
    return np.ascontiguousarray(image[::k, ::k])


def _lost(summary: Any) -> None:
    for text in summary.lost:
        note(text)


def _reason(error: str | None) -> str:
    """The gist of an error for a tile: its first line, without the location."""
    first = (error or "").strip().splitlines()[0] if error else "unknown"
    first = re.sub(r"^\S*:\d+(:\d+)?: error: ", "", first)
    return first[:90]
