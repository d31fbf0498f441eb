"""Which of many shader files link together: the programs a list of files holds."""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

from ..errors import GlslkitError
from ._effect import STAGE_WORDS, stage_of_file, stage_stem
from ._stage import STAGES, Stage
from ._text import code_lines, read_text, split_lines

_MAIN = re.compile(r"\bvoid\s+main(Image)?\s*\(")


def programs(
    paths: Sequence[str | os.PathLike[str]], stages: Mapping[str, str] | None = None
) -> list[list[str]]:
    """The programs `paths` hold, each a list of its files in the order given.

    A file that holds several stages (sections, guards) or whose name says no stage is a
    program of its own. Stage files (a.vert, a_fs.glsl, or named by `stages`, file -> stage
    word) are one program, the way `glslkit render` links them, while no stage has two files
    with main(); a stage file without main() is a library of functions linked beside the
    main. When stages have several mains (`glslkit check shaders/*`), each main of those
    stages starts a program, paired by the files' stems (a.vert with a.frag); a program
    missing one of them takes the file whose stem is the longest start of its own
    (`9.ssao_blur.fs` takes `9.ssao.vs`); the file of a stage with one main joins every
    program of its folder (one quad.vert beside many post-processing .frag files; a lone
    fragment shader elsewhere gets glslkit's full-screen vertex stage), or every program where
    its folder has none, and only programs of its language (GLSL ES and desktop GLSL never
    link); libraries join every program.
    Compute files never share a program with other stages: each compute main is a program
    with the compute files that have no main(), wherever they stand.
    A file that cannot be read counts as a main (its error comes when it is loaded).
    """
    forced = {os.fspath(k): v for k, v in (stages or {}).items()}
    alone: list[tuple[int, list[str]]] = []
    staged: list[tuple[int, str, Stage, bool]] = []  # (position, path, stage, has main)
    for i, p in enumerate(os.fspath(x) for x in paths):
        word = forced.get(p)
        stage = STAGE_WORDS.get(word.lower()) if word else stage_of_file(p)
        if stage is None:
            alone.append((i, [p]))
        else:
            staged.append((i, p, stage, _has_main(p)))
    compute = [(i, p, main) for i, p, s, main in staged if s == "compute"]
    if compute and len(compute) < len(staged):  # never in one program with other stages
        staged = [x for x in staged if x[2] != "compute"]
        helpers = [(i, p) for i, p, main in compute if not main]  # function libraries
        compute_mains = [(i, p) for i, p, main in compute if main]
        for i, p in compute_mains or [(i, p) for i, p, _ in compute]:
            group = sorted([(i, p), *(helpers if compute_mains else [])])
            alone.append((i, [q for _, q in group]))
    mains: dict[Stage, list[tuple[int, str]]] = {}
    for i, p, stage, main in staged:
        if main:
            mains.setdefault(stage, []).append((i, p))
    varying = [s for s in STAGES if len(mains.get(s, [])) > 1]
    if not varying:
        together = [(staged[0][0], [p for _, p, _, _ in staged])] if staged else []
        return [group for _, group in sorted(alone + together)]
    shared = [(i, p) for i, p, s, main in staged if not main or s not in varying]
    libraries = {p for _, p, _, main in staged if not main}
    by_stem: dict[str, dict[Stage, tuple[int, str]]] = {}
    for s in varying:
        for i, p in mains[s]:
            by_stem.setdefault(stage_stem(p), {})[s] = (i, p)
    mains_at = {_folder(p) for own in by_stem.values() for _, p in own.values()}
    homeless = {p for _, p in shared if p not in libraries and _folder(p) not in mains_at}
    out = list(alone)
    for stem, own in by_stem.items():
        files = dict(own)
        for s in varying:
            if s not in files:
                donor = _longest_prefix(stem, [(stage_stem(p), (i, p)) for i, p in mains[s]])
                if donor is not None:
                    files[s] = donor
        folders = {_folder(p) for _, p in own.values()}
        families = {_family(p) for _, p in own.values()}
        members = sorted([*files.values(), *(f for f in shared if f[1] in libraries or (
            (_folder(f[1]) in folders or f[1] in homeless) and _family(f[1]) in families))])  # fmt: skip
        out.append((min(i for i, _ in own.values()), [p for _, p in members]))
    return [group for _, group in sorted(out)]


def _family(path: str) -> str:
    """'es' for GLSL ES (`#version 300 es`, or no #version and a precision statement: WebGL),
    else 'desktop': stages of the two never link, so a shared stage joins its own kind."""
    try:
        code = "\n".join(code_lines(split_lines(read_text(Path(path), path))))
    except (GlslkitError, OSError):
        return "desktop"
    m = re.search(r"^\s*#\s*version\s+(\d+)(\s+es)?", code, re.M)
    if m:
        return "es" if m.group(2) or m.group(1) == "100" else "desktop"
    return "es" if re.search(r"\bprecision\s+(lowp|mediump|highp)\s+float\b", code) else "desktop"


def _folder(path: str) -> str:
    return os.path.dirname(os.path.abspath(path))


def _longest_prefix(
    stem: str, candidates: list[tuple[str, tuple[int, str]]]
) -> tuple[int, str] | None:
    best: tuple[int, tuple[int, str]] | None = None
    for other, item in candidates:
        if stem.startswith(other) and other != stem and (best is None or len(other) > best[0]):
            best = (len(other), item)
    return best[1] if best else None


def _has_main(path: str) -> bool:
    try:
        text = read_text(Path(path), path)
    except (GlslkitError, OSError):
        return True
    return bool(_MAIN.search("\n".join(code_lines(split_lines(text)))))
