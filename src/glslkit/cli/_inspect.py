"""Verbs that look at an effect or the driver: info, check, layout."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import GlslkitError, ShaderError
from ..source import STAGE_TITLES
from ._common import UsageProblem, _context, _require_files


def info(args: argparse.Namespace) -> int:
    from ..gpu import describe_probe

    with _context(args) as gpu:
        caps = gpu.caps
        data = caps.as_dict() | {"egl": describe_probe()}
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    print(f"renderer   {caps.renderer}")
    print(f"vendor     {caps.vendor}")
    print(f"OpenGL     {caps.version_string}")
    print(f"GLSL       {caps.glsl_version}")
    print(f"device     {data['device']}{'  (software rasterizer)' if caps.is_software else ''}")
    print(
        f"timers     {'trustworthy' if caps.timer_trustworthy else 'not meaningful on this renderer (wall clock is used)'}"
    )
    for dev in data["egl"]["devices"]:
        print(f"found      {dev}")
    for note in gpu.notes:
        print(f"note       {note}")
    print("limits")
    for k, v in caps.limits.items():
        print(f"  {k.removeprefix('GL_'):<42} {v}")
    return 0


def check(args: argparse.Namespace) -> int:
    _require_files(args.effect)
    failed = 0
    with _context(args) as gpu:
        groups = [args.effect] if _is_per_stage(args.effect) else [[e] for e in args.effect]
        for group in groups:
            label = " + ".join(group)
            try:
                fx = gpu.effect(group if len(group) > 1 else group[0], defines=dict(args.define),
                                include_path=args.include_path)  # fmt: skip
            except ShaderError as exc:
                failed += 1
                print(str(exc), file=sys.stderr)
                continue
            except GlslkitError as exc:
                failed += 1
                print(f"glslkit check: error: {exc}", file=sys.stderr)
                continue
            for note in fx.source.notes:
                print(f"note: {note}", file=sys.stderr)
            stages = ", ".join(STAGE_TITLES[s].removesuffix(" shader") for s in fx.stages)
            print(
                f"ok  {label}  ({stages}; {len(fx.uniforms)} uniforms, {len(fx.attributes)} inputs)"
            )
            fx.release()
    return 1 if failed else 0


def _is_per_stage(paths: list[str]) -> bool:
    from ..source import EXTENSIONS

    return len(paths) > 1 and all(
        any(s.lower() in EXTENSIONS for s in Path(p).suffixes) for p in paths
    )


def layout(args: argparse.Namespace) -> int:
    from ..layout import block_layouts
    from ..source import read_text

    _require_files([args.file])
    text = read_text(Path(args.file), args.file)
    blocks = block_layouts(text, args.file, std=args.std)
    if args.block:
        chosen = [b for b in blocks if b.name == args.block]
        if not chosen:
            names = ", ".join(b.name for b in blocks) or "none"
            raise UsageProblem(f"no block {args.block!r} in {args.file} (blocks: {names})")
        blocks = chosen
    if not blocks:
        print(f"{args.file}: no uniform or buffer blocks")
        return 0
    mismatches = _verify_layout(args, text, blocks) if args.verify else None
    if args.json:
        out = [
            {"block": b.name, "kind": b.decl.kind, "layout": b.std, "size": b.size,
             "members": [vars(leaf) for leaf in b.leaves()]}
            for b in blocks
        ]  # fmt: skip
        print(
            json.dumps(
                out if mismatches is None else {"blocks": out, "mismatches": mismatches}, indent=2
            )
        )
    else:
        for b in blocks:
            print("\n".join(_layout_table(b)))
        if mismatches is not None:
            for line in mismatches:
                print(f"MISMATCH {line}")
            print(
                f"verified against {args.renderer}: {'no differences' if not mismatches else f'{len(mismatches)} difference(s)'}"
            )
    return 1 if mismatches else 0


def _layout_table(b) -> list[str]:  # noqa: ANN001 - BlockLayout
    lines = [f"{b.decl.kind} block {b.name} ({b.std}), {b.size} bytes"]
    lines.append(
        f"  {'offset':>6} {'size':>5} {'align':>5} {'array':>5} {'stride':>6} {'mstride':>7}  member"
    )
    end = 0
    for leaf in sorted(b.leaves(), key=lambda lf: lf.offset):
        if leaf.offset > end:
            lines.append(
                f"  {end:>6} {leaf.offset - end:>5} {'':>5} {'':>5} {'':>6} {'':>7}  (padding)"
            )
        count = leaf.array_size if leaf.array_size != 1 else ""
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


def _verify_layout(args: argparse.Namespace, text: str, blocks: list) -> list[str]:
    """Compile the declarations into a vertex shader that reads one member of each block."""
    import re

    from ..errors import InputError

    version = re.search(r"^\s*#\s*version\s+(\d+)", text, re.M)
    decls = "\n".join(ln for ln in text.splitlines() if not re.match(r"\s*#\s*version|\s*--", ln))
    decls = re.sub(r"\bvoid\s+main\s*\(", "void _glslkit_user_main(", decls)
    uses = []
    for b in blocks:
        leaf = b.leaves()[0]
        name = leaf.name
        if b.decl.instance:
            name = b.decl.instance + name[len(b.name) :]
        uses.append(f"if ({name} != {leaf.type}(0)) k += 1.0;")
    src = (
        f"#version {max(430, int(version.group(1)) if version else 430)} core\n-- Vertex\n{decls}\n"
    )
    src += f"void main() {{ float k = 0.0; {' '.join(uses)} gl_Position = vec4(k); }}\n"
    with _context(args) as gpu:
        args.renderer = gpu.caps.renderer
        try:
            fx = gpu.effect(source=src)
        except ShaderError as exc:
            raise InputError(
                f"the blocks do not compile on the driver:\n{exc}", path=args.file
            ) from None
        driver = fx.driver_blocks()
        fx.release()
    out = []
    for b in blocks:
        db = driver.get(b.name)
        if db is None:
            out.append(f"{b.name}: the driver reports no such active block")
            continue
        if not b.min_size <= db.size <= b.size:
            out.append(f"{b.name}: size {b.min_size}..{b.size}, driver {db.size}")
        ours = {leaf.name: leaf for leaf in b.leaves(every_element=True)}
        for name, dm in db.members.items():
            lf = ours.get(name)
            if lf is None:
                out.append(f"{name}: reported by the driver, not by glslkit")
                continue
            for what, a, c in (("offset", lf.offset, dm.offset), ("array stride", lf.array_stride, dm.array_stride),
                               ("matrix stride", lf.matrix_stride, dm.matrix_stride)):  # fmt: skip
                if a != c:
                    out.append(f"{name}: {what} {a}, driver {c}")
    return out
