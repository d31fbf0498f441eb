"""`glslkit check`: compile and link every program the files hold (source.programs groups them)."""

from __future__ import annotations

import argparse
import functools
import os
import re
import sys
from typing import TYPE_CHECKING, Any

from ..errors import GlslkitError, InputError, ShaderError, UsageError
from ..scene import EffectRef, Job, load_effect
from ..source import STAGE_TITLES, parse_log, programs
from ..source import load_effect as assemble_effect
from . import _flags
from ._build import context, note, plural, require_files
from ._job import effect_ref

if TYPE_CHECKING:
    from ..gpu import Context

HELP = "compile and link every stage; errors mapped to your files"
EXAMPLE = "glslkit check examples/icosphere.glsl examples/quad.glsl"


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    p.add_argument("--reference", action="store_true",
                   help="also run the Khronos reference compiler (glslang) on every stage as glslkit "
                        "assembles it, and report where it and the driver disagree")  # fmt: skip
    _flags.device(p)
    _flags.timeout(p)


def run(args: argparse.Namespace) -> int:
    require_files(args.effect)
    given = {os.path.realpath(f) for f in args.effect}
    for key, word in args.stage:
        if os.path.realpath(key) not in given:
            raise UsageError(f"--stage {key}={word}: {key} is not one of the files given")
    failed = 0
    if args.reference:
        from ..source._reference import glslang

        glslang()  # not installed: exit 3 with the install line, before any work
    with context(args) as gpu:
        for group in programs(args.effect, dict(args.stage)):
            label = " + ".join(group)
            if len(group) == 1 and EffectRef((group[0],)).is_pipeline:  # .toml, .json, glslViewer
                failed += _pipeline(gpu, args, group[0])
                continue
            ref = effect_ref(args, group)
            if args.reference:
                failed += _reference(gpu, ref, label)
                continue
            failed += _check(gpu, ref, label)
    return 1 if failed else 0


def _check(gpu: Context, ref: EffectRef, label: str, prefix: str = "",
           remap: Any = None, seen: set[str] | None = None) -> int:  # fmt: skip
    """Compile and link one effect; 1 when it fails (printed). `remap` turns an error's places
    into the user's (a generated pass of a Shadertoy export); errors already in `seen` (those
    of a file every pass shares: a Common tab, an include) are not printed again."""
    notes: list[str] = []
    try:
        try:
            only_declarations(ref)
            fx = load_effect(gpu, Job(ref), notes)
        except GlslkitError as exc:
            raise (remap(exc) if remap else exc) from None
    except GlslkitError as exc:
        if exc.exit_code == 2 and not isinstance(exc, ShaderError):
            raise
        text = str(exc) if isinstance(exc, ShaderError) else exc.format()
        if seen is not None and text in seen:
            print(
                f"{prefix}{label}: the same errors as above (a file the passes share)",
                file=sys.stderr,
            )
            return 1
        if seen is not None:
            seen.add(text)
        print(text, file=sys.stderr)
        return 1
    for text in notes:
        note(text.replace(ref.paths[0], label) if remap else text)  # a generated file: its pass
    stages = ", ".join(
        STAGE_TITLES[s].removesuffix(" shader") + (" (supplied)" if s in fx.source.supplied else "")
        for s in fx.stages
    )
    blocks = f"{plural(len(fx.blocks), 'block')}, " if fx.blocks else ""  # push constants too
    print(f"ok  {prefix}{label}  ({stages}; {plural(len(fx.uniforms), 'uniform')}, {blocks}"
          f"{plural(len(fx.attributes), 'input')})")  # fmt: skip
    fx.release()
    return 0


def only_declarations(ref: EffectRef) -> None:
    """InputError for a file with block or uniform declarations and no main() in any stage:
    a layout file, not an effect (glslkit layout reads it)."""

    src = assemble_effect(ref.target(), **ref.options())
    own = [st for stage, st in src.stages.items() if stage not in src.supplied]
    if any(re.search(r"\bmain\s*\(", st.text) for st in own):
        return
    first = ref.paths[0]
    if re.search(r"\b(uniform|buffer)\b", "\n".join(st.text for st in own)):
        raise InputError("only declarations, no main(): a layout file, not an effect; see its "
                         f"blocks with glslkit layout {first}", path=first)  # fmt: skip
    raise InputError("no main() in any stage: nothing to compile (an effect needs at least a "
                     "fragment or compute main())", path=first)  # fmt: skip


def _pipeline(gpu: Context, args: argparse.Namespace, path: str) -> int:
    """Every pass of a pipeline file, with the pass's own defines and the file's include path."""
    from ..pipeline import check_spec, load_pipeline
    from ..pipeline._build import from_origin

    try:
        spec = load_pipeline(path, include_path=args.include_path)
        check_spec(spec)
    except GlslkitError as exc:
        if exc.exit_code == 2:
            raise
        print(exc.format(), file=sys.stderr)
        return 1
    failed, seen = 0, set[str]()
    for p in spec.passes:
        ref = EffectRef(tuple(str(f) for f in p.effect),
                        defines=tuple({**p.defines, **dict(args.define)}.items()),
                        include_path=(*map(str, spec.include_path), *args.include_path),
                        one_pass=True)  # fmt: skip
        label = p.origin[-1][1] if p.origin else " + ".join(str(f) for f in p.effect)
        remap = functools.partial(from_origin, p=p) if p.origin else None
        prefix = "" if p.origin else f"{path} pass {p.name}: "  # 'toy.json [Buffer A]' says both
        failed += (_reference(gpu, ref, label) if args.reference
                   else _check(gpu, ref, label, prefix=prefix, remap=remap, seen=seen))  # fmt: skip
    return min(failed, 1)


def _reference(gpu: Context, effect: EffectRef, label: str) -> int:
    """The driver and glslang on the same stages; 1 when either rejects or they disagree."""
    from ..source._reference import check_link, check_stage

    try:
        src = effect.source()
    except GlslkitError as exc:
        if exc.exit_code == 2:
            raise
        print(exc.format(), file=sys.stderr)
        return 1

    findings: list[str] = []
    driver_all, ref_all = True, True
    for stage, st in src.stages.items():
        title = STAGE_TITLES[stage]
        ok, log = gpu.gl.compile_log(stage, st.text)
        driver = [d for d in parse_log(log, st) if d.severity == "error"] if not ok else []
        ref = check_stage(st)
        driver_all &= ok
        ref_all &= ref.ok
        if ok and not ref.ok:
            kind = ("glslang does not implement it (not a portability problem)" if ref.unimplemented
                    else "the driver accepts what the spec forbids: other drivers may reject it")  # fmt: skip
            findings.append(f"{title}: the driver accepts it, glslang rejects it; {kind}")
            findings += [d.format() for d in ref.diagnostics if d.severity == "error"]
        elif not ok and ref.ok:
            findings.append(f"{title}: glslang accepts it, the driver rejects it (a driver limit or a "
                            "driver bug; the spec allows it)")  # fmt: skip
            findings += [d.format() for d in driver]
        elif not ok:
            findings.append(f"{title}: both reject it")
            findings += [d.format() for d in driver]
    if driver_all and ref_all:
        link = check_link(src)
        try:
            gpu.effect(effect.target(), **effect.options()).release()
            driver_link, driver_msg = True, ""
        except ShaderError as exc:
            driver_link, driver_msg = False, str(exc)
        if driver_link and not link.ok:
            findings.append("link: the driver links the stages, glslang does not")
            findings += [d.format() for d in link.diagnostics]
        elif link.ok and not driver_link:
            findings.append("link: glslang links the stages, the driver does not (a driver limit: "
                            "uniform storage, varyings, ...)")  # fmt: skip
            findings.append(driver_msg)
        elif not link.ok:
            findings.append("link: both fail")
            findings.append(driver_msg)
    if not findings:
        print(f"ok  {label}  (the driver and glslang, the Khronos reference front end, agree: "
              f"{', '.join(STAGE_TITLES[s].removesuffix(' shader') for s in src.stages)})")  # fmt: skip
        return 0
    print(
        f"{label}: the driver ({gpu.caps.renderer}) and glslang disagree or reject it:",
        file=sys.stderr,
    )
    for f in findings:
        print("  " + f.replace("\n", "\n  "), file=sys.stderr)
    return 1
