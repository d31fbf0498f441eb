"""`glslkit compile --spirv`: SPIR-V per stage from glslang, the Khronos reference compiler."""

from __future__ import annotations

import argparse
import functools
import re
import shutil
import sys
import tempfile
from pathlib import Path

from ..errors import EffectError, UsageError
from ..images import Outputs
from ..scene import EffectRef
from ..source import EffectSource, Stage, stage_stem
from . import _flags
from ._build import note, require_files
from ._job import effect_ref

HELP = "SPIR-V for each stage (glslang), for GL_ARB_gl_spirv or Vulkan; errors mapped to your files"
EXAMPLE = "glslkit compile examples/mandelbrot.comp --spirv spv/ --auto-map"


def add_arguments(p: argparse.ArgumentParser) -> None:
    _flags.effect(p)
    p.add_argument(
        "--spirv", required=True, metavar="OUT_DIR", help="folder for NAME.STAGE.spv files"
    )
    p.add_argument(
        "--vulkan", action="store_true", help="Vulkan SPIR-V (-V) instead of OpenGL's (-G)"
    )
    p.add_argument("--auto-map", action="store_true",
                   help="let glslang assign the locations and bindings SPIR-V needs and the source lacks")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    from ..source._reference import glslang, spirv
    from ..source._vulkan import is_vulkan

    require_files(args.effect)
    glslang()
    out = Path(args.spirv)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--spirv {args.spirv}: is a file; SPIR-V goes into a folder")
    ref = effect_ref(args)
    written: list[Path] = []
    diags = []
    with tempfile.TemporaryDirectory(prefix="glslkit-spirv-") as tmp:
        for stem, each in _effects(ref, args):
            source = each.source(vulkan=True)  # Vulkan GLSL to glslang as written
            _spirv_version(source)
            vulkan = args.vulkan or is_vulkan(source)
            if vulkan and not args.vulkan:
                note(f"{source.name}: Vulkan GLSL (sets, push constants or gl_VertexIndex): "
                     "Vulkan SPIR-V (glslang -V), as --vulkan")  # fmt: skip
            auto_map = args.auto_map
            if (
                source.shadertoy and not auto_map
            ):  # Shadertoy's uniforms are glslkit's: no locations
                auto_map = True
                note(f"{source.name}: Shadertoy-style: glslang assigns the locations of the "
                     "uniforms glslkit declares (as --auto-map)")  # fmt: skip
            files, found = spirv(source, Path(tmp), _stems(source, stem), vulkan=vulkan,
                                 auto_map=auto_map)  # fmt: skip
            written += files
            diags += found
        errors = [d for d in diags if d.severity == "error"]
        if not errors:  # every stage compiled: all the files appear together, or none does
            with Outputs() as outputs:
                for f in written:
                    outputs.check(out / f.name, (".spv",), "SPIR-V")
                    outputs.write(out / f.name, functools.partial(shutil.copyfile, f))
    written = [out / f.name for f in written]
    for d in diags:
        print(d.format(), file=sys.stderr)
    if errors:
        if (
            any("location" in d.message or "binding" in d.message for d in errors)
            and not args.auto_map
        ):
            print("note: SPIR-V needs layout(location = N) on every stage input and output and "
                  "layout(binding = N) on uniforms and blocks; add them, or pass --auto-map",
                  file=sys.stderr)  # fmt: skip
        print(f"{out}: nothing written (every stage must compile)", file=sys.stderr)
        return 1
    for f in written:
        print(f"wrote {f} ({f.stat().st_size} bytes)")
    return 0


def _spirv_version(source: EffectSource) -> None:
    """EffectError at the user's #version for GLSL ES below 3.10, which glslang does not turn
    into SPIR-V (it said so of <glslkit>, once a stage)."""
    number, _, profile = source.version.partition(" ")
    if not (profile == "es" or number == "100") or int(number) >= 310:
        return
    path, line = source.first_use("version") or (source.name, None)
    raise EffectError(f"GLSL ES {'1.00' if number == '100' else number[0] + '.' + number[1:]}: glslang "
                      "makes SPIR-V of GLSL ES 3.10 and later or of desktop GLSL only; write #version "
                      "310 es (or a desktop version, 330 core) to compile it to SPIR-V", path=path, line=line)  # fmt: skip


def _effects(ref: EffectRef, args: argparse.Namespace) -> list[tuple[str, EffectRef]]:
    """(file stem, effect) to compile: the effect, or every pass of a pipeline file (named
    PIPELINE.PASS), with the pass's defines and the file's include path."""
    stem = Path(ref.paths[0]).name.split(".", 1)[0]
    if not ref.is_pipeline:
        return [(stem, ref)]
    from ..pipeline import check_spec, load_pipeline

    spec = load_pipeline(ref.paths[0], include_path=ref.include_path)
    check_spec(spec)
    return [
        (f"{stem}.{p.name}",
         EffectRef(tuple(str(f) for f in p.effect), defines=tuple({**p.defines, **dict(args.define)}.items()),
                   include_path=(*map(str, spec.include_path), *args.include_path), one_pass=True))
        for p in spec.passes
    ]  # fmt: skip


def _stems(source: EffectSource, stem: str) -> str | dict[Stage, str]:
    """One stem for an effect file's stages; for stage files, each stage its main file's
    (a.vert b.frag -> a.vert.spv b.frag.spv; a library file beside a main is not named)."""
    if source.style != "files":
        return stem
    out: dict[Stage, str] = {}
    for stage, st in source.stages.items():
        own = [f for f, lines in zip(st.files[1:], st.file_lines[1:], strict=True)
               if re.search(r"\bvoid\s+main(Image)?\s*\(", "\n".join(lines))]  # fmt: skip
        out[stage] = Path(stage_stem(own[-1] if own else st.files[-1])).name
    return out
