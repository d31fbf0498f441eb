"""`glslkit layout`: every block member's offset, size, alignment and strides, checked against the driver."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from ..errors import InputError, UsageError
from ..gpu import verify_layouts
from ..gpu._introspect import shared_layouts
from ..layout import BlockDecl, block_layouts
from ..source import read_text
from ..source._vulkan import is_vulkan_text
from . import _flags
from ._build import context, require_files

HELP = "offset, size, alignment and strides of every block member (std140/std430)"
EXAMPLE = "glslkit layout examples/blocks.glsl --verify"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", metavar="FILE", nargs="+",
                   help="GLSL or effect files with uniform/buffer blocks (the stage files of a "
                        "program, each reported), or a pipeline .toml (every pass)")  # fmt: skip
    p.add_argument("--block", metavar="NAME", help="only this block")
    std = p.add_mutually_exclusive_group()
    std.add_argument(
        "--std140",
        dest="std",
        action="store_const",
        const="std140",
        help="lay every block out as std140",
    )
    std.add_argument(
        "--std430",
        dest="std",
        action="store_const",
        const="std430",
        help="lay every block out as std430",
    )
    p.add_argument(
        "--verify",
        action="store_true",
        help="compile the blocks on the driver and diff its offsets",
    )
    p.add_argument("--json", action="store_true", help="machine-readable output")
    _flags.include_path(p)
    _flags.device(p)
    _flags.timeout(p)


def _files(path: str, include_path: list[str]) -> list[str]:
    """The file, or every effect file of a pipeline's passes (each once)."""
    if not path.lower().endswith(".toml"):
        return [path]
    from ..pipeline import load_pipeline

    spec = load_pipeline(path, include_path=include_path)
    return list(dict.fromkeys(str(f) for p in spec.passes for f in p.effect))


def run(args: argparse.Namespace) -> int:
    if args.device and not args.verify:
        raise UsageError(
            "--device: layout uses a GPU only to --verify; add --verify, or drop --device"
        )
    require_files(args.files)
    files = list(dict.fromkeys(f for given in args.files for f in _files(given, args.include_path)))
    given = ", ".join(args.files)
    vulkan = [f for f in files if is_vulkan_text(read_text(Path(f), f))]
    args.vulkan = bool(vulkan)  # one program: Vulkan's rules for every file of it
    if args.verify and vulkan:
        raise UsageError(f"{vulkan[0]}: Vulkan GLSL; --verify compares with the GL driver, which "
                         "does not take it as written (the offsets shown follow Vulkan's rules: "
                         "uniform blocks std140, buffer blocks and push constants std430); drop "
                         "--verify")  # fmt: skip
    found = {f: _blocks(args, f) for f in files}
    if args.block and not any(found.values()):
        names = (
            ", ".join(dict.fromkeys(b.name for f in files for b in _blocks(args, f, every=True)))
            or "none"
        )
        raise UsageError(f"no block {args.block!r} in {given} (blocks: {names})")
    if not any(found.values()):
        empty = [f for f in files if not read_text(Path(f), f).strip()]
        if empty:  # as check and render say of it: not a shader at all
            raise InputError("empty, no shader code (only whitespace or comments)", path=empty[0])
        print(f"{given}: no uniform or buffer blocks")
        return 0
    code = 0
    sink: list[Any] = []  # --json of several files: one document, each entry naming its file
    for f, blocks in found.items():
        if blocks:
            if len(files) > 1 and not args.json:
                print(f"== {f}")
            code |= _report(args, f, blocks, sink if len(files) > 1 else None)
    if sink:
        print(json.dumps(sink, indent=2))
    if not any(f.lower().endswith(".toml") for f in args.files):
        for line in _disagreements(found):
            print(f"MISMATCH {line}", file=sys.stderr if args.json else sys.stdout)
            code = 1
    return code


def _disagreements(found: dict[str, list]) -> list[str]:
    """Blocks of one name laid out differently by the stage files of one program (the stages
    would not link): 'Cam: a.vert makes it 80 bytes, b.frag 96; first difference: eye ...'."""
    from ..source import programs

    out = []
    for group in programs(list(found)):
        seen: dict[str, tuple[str, Any]] = {}
        for f in group:
            for b in found.get(f, []):
                if isinstance(b, BlockDecl):
                    continue  # shared/packed: the driver's offsets, nothing to compare here
                key = f"{b.decl.kind} {b.name}"
                if key not in seen:
                    seen[key] = (f, b)
                    continue
                first, a = seen[key]
                mine = [(leaf.name, leaf.offset, leaf.type) for leaf in a.leaves()]
                theirs = [(leaf.name, leaf.offset, leaf.type) for leaf in b.leaves()]
                if a.size == b.size and mine == theirs:
                    continue
                diff = next((f"{x[0]} {x[2]} at {x[1]} in {first}, {y[0]} {y[2]} at {y[1]} in {f}"
                             for x, y in zip(mine, theirs, strict=False) if x != y),
                            "one has more members")  # fmt: skip
                out.append(f"{b.decl.kind} block {b.name}: {first} makes it {a.size} bytes, {f} "
                           f"{b.size}; first difference: {diff} (the stages will not link)")  # fmt: skip
    return out


def _blocks(args: argparse.Namespace, path: str, every: bool = False) -> list:
    """The file's std140/std430 block layouts and the shared/packed block declarations (whose
    offsets only the driver knows), filtered by --block."""
    text = read_text(Path(path), path)
    chosen: list = []
    blocks = block_layouts(text, path, std=args.std, driver_chosen=chosen,
                           vulkan=getattr(args, "vulkan", None))  # fmt: skip
    blocks += chosen
    if args.block and not every:
        blocks = [b for b in blocks if args.block in (b.name, _decl(b).instance)]
    return blocks


def _decl(b: Any) -> Any:
    return b if isinstance(b, BlockDecl) else b.decl


def _report(args: argparse.Namespace, path: str, blocks: list, sink: list | None = None) -> int:
    """Print the blocks' tables (or JSON, into `sink` when given: one document for several
    files); 1 where --verify found differences."""

    text = read_text(Path(path), path)
    mismatches = None
    renderer = ""
    shared = [b for b in blocks if isinstance(b, BlockDecl)]
    blocks = [b for b in blocks if not isinstance(b, BlockDecl)]
    drivers: list = []
    if args.verify:
        with context(args) as gpu:
            renderer = gpu.caps.renderer
            _, mismatches = verify_layouts(gpu, text, path, std=args.std, blocks=blocks)
            if shared:
                wanted = {b.name for b in shared}
                drivers = [b for b in shared_layouts(gpu, text, path) if b.name in wanted]
                for b in shared:
                    if b.name not in {d.name for d in drivers}:
                        mismatches.append(f"{b.name}: the driver reports no such active block")
    elif shared and not args.json:
        for b in shared:
            print(f"{b.kind} block {b.name} (layout {b.layout}): its offsets are the driver's "
                  f"choice; glslkit layout {path} --verify prints the driver's, or declare it std140 "
                  f"({path}:{b.line})")  # fmt: skip
    if args.json:
        out = [
            {"block": b.name, "kind": b.decl.kind, "layout": b.decl.layout if b in drivers else b.std,
             "size": b.size, "memory": sorted(b.decl.memory), "instance": b.decl.instance,
             "instance_dims": list(b.decl.instance_dims),
             "members": [vars(leaf) for leaf in b.leaves(every_element=True)], "offsets": "driver" if b in drivers else "glslkit"}
            for b in [*blocks, *drivers]
        ]  # fmt: skip
        if not args.verify:  # the driver's choice: named, with what gives its offsets
            out += [{"block": b.name, "kind": b.kind, "layout": b.layout, "size": None,
                     "memory": sorted(b.memory), "instance": b.instance,
                     "instance_dims": list(b.instance_dims), "members": None,
                     "offsets": "driver (run with --verify)", "line": b.line}
                    for b in shared]  # fmt: skip
        doc: Any = out if mismatches is None else {"blocks": out, "mismatches": mismatches,
                                                   "renderer": renderer}  # fmt: skip
        if sink is None:
            print(json.dumps(doc, indent=2))
        else:
            sink.append({"file": path, **({"blocks": doc} if isinstance(doc, list) else doc)})
    else:
        for b in blocks:
            print("\n".join(table(b)))
        for b in drivers:
            print("\n".join(table(b)))
            every = (" with every member in use (a program that reads fewer may drop the rest)"
                     if b.decl.layout == "packed" else "")  # fmt: skip
            print(f"  (layout {b.decl.layout}: the offsets {renderer} chose{every}; "
                  "nothing to compare them with)")  # fmt: skip
        if mismatches is not None:
            for line in mismatches:
                print(f"MISMATCH {line}")
            what = f"{len(blocks)} std140/std430 block{'s' * (len(blocks) != 1)} compared"
            if drivers:
                what += f", {len(drivers)} shared/packed read from the driver"
            print(f"verified against {renderer} ({what}): "
                  f"{'no differences' if not mismatches else f'{len(mismatches)} difference(s)'}")  # fmt: skip
    return 1 if mismatches else 0


def table(b) -> list[str]:
    quals = ", ".join(sorted(b.decl.memory))
    inst = (
        f" {b.decl.instance}{''.join(f'[{d}]' for d in b.decl.instance_dims)}"
        if b.decl.instance
        else ""
    )
    lines = [
        f"{b.decl.kind} block {b.name}{inst} ({b.std}{', ' + quals if quals else ''}), {b.size} bytes"
    ]
    lines.append(
        f"  {'offset':>6} {'size':>5} {'align':>5} {'array':>5} {'stride':>6} {'mstride':>7}  member"
    )
    end = 0
    for leaf in sorted(b.leaves(every_element=True), key=lambda lf: lf.offset):  # f[1][0] too
        if leaf.offset > end:
            lines.append(
                f"  {end:>6} {leaf.offset - end:>5} {'':>5} {'':>5} {'':>6} {'':>7}  (padding)"
            )
        count = leaf.array_size if leaf.array_size != 1 else ""
        if leaf.array_size == 0:
            count = "[]"
        lines.append(
            f"  {leaf.offset:>6} {leaf.size:>5} {leaf.align:>5} {count!s:>5} {leaf.array_stride or '':>6} "
            f"{leaf.matrix_stride or '':>7}  {leaf.type} {leaf.name}{' (row_major)' if leaf.row_major else ''}"
        )
        n = max(leaf.array_size, 1)
        end = max(end, leaf.offset + (n - 1) * leaf.array_stride + leaf.size)
    if b.size > end:
        lines.append(
            f"  {end:>6} {b.size - end:>5} {'':>5} {'':>5} {'':>6} {'':>7}  (padding to the block size)"
        )
    return lines
