"""The Khronos reference front end (glslang) on the stages exactly as glslkit assembles them.

`glslangValidator` (Debian's glslang-tools) validates each stage by its #version, links the
stages, or writes SPIR-V. Its messages ("ERROR: 0:12: 'x' : undeclared identifier") are
mapped through the same line map as the driver's, so a disagreement between the two names the
stage, file and line. No GL here.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..errors import Diagnostic, MissingDependency
from ._stage import STAGE_TITLES, EffectSource, Stage, StageSource

EXTENSIONS: dict[Stage, str] = {
    "vertex": "vert", "tess_control": "tesc", "tess_eval": "tese", "geometry": "geom",
    "fragment": "frag", "compute": "comp",
}  # fmt: skip
_LINE = re.compile(r"^(ERROR|WARNING):\s+(?:(?:\d+|[^:\s]+):)?(\d+):\s*(.*?)\s*$")
_NOISE = re.compile(r"compilation terminated|\d+ compilation errors|No code generated|"
                    r"SPIR-V is not generated|^\S+\.(vert|tesc|tese|geom|frag|comp)$")  # fmt: skip
UNIMPLEMENTED = "not yet implemented"


def glslang() -> str:
    """The reference compiler's path, or DriverError (exit 3) saying how to install it."""
    for name in ("glslangValidator", "glslang"):
        path = shutil.which(name)
        if path:
            return path
    raise MissingDependency(
        "the Khronos reference compiler is not installed: sudo apt-get install -y glslang-tools "
        "(it provides glslangValidator; `make test` installs it when it runs as root)"
    )


@dataclass(frozen=True)
class Verdict:
    """One stage (or the link) as glslang saw it."""

    ok: bool
    diagnostics: list[Diagnostic]

    @property
    def unimplemented(self) -> bool:
        """glslang refused for want of a feature of its own, not because the spec forbids it."""
        return any(UNIMPLEMENTED in d.message for d in self.diagnostics if d.severity == "error")


_TOKENS = {"LEFT_PAREN": "'('", "RIGHT_PAREN": "')'", "LEFT_BRACKET": "'['",
           "RIGHT_BRACKET": "']'", "LEFT_BRACE": "'{'", "RIGHT_BRACE": "'}'", "COMMA": "','",
           "SEMICOLON": "';'", "DOT": "'.'", "EQUAL": "'='", "COLON": "':'",
           "FLOATCONSTANT": "a float constant", "INTCONSTANT": "an int constant",
           "UINTCONSTANT": "a uint constant", "DOUBLECONSTANT": "a double constant",
           "BOOLCONSTANT": "a bool constant", "IDENTIFIER": "an identifier",
           "TYPE_NAME": "a type name", "end of file": "the end of the file"}  # fmt: skip
_CONSTANT = {"FLOATCONSTANT": r"\d*\.\d+(?:[eE][-+]?\d+)?[fF]?|\d+\.(?:[eE][-+]?\d+)?[fF]?|\d+[eE][-+]?\d+[fF]?",
             "INTCONSTANT": r"\b\d+\b(?![.eEuU])", "UINTCONSTANT": r"\b\d+[uU]\b"}  # fmt: skip


def tidy(message: str, source: str | None) -> tuple[str, int | None]:
    """glslang's message in words ("'' :  syntax error, unexpected FLOATCONSTANT, expecting
    RIGHT_PAREN or COMMA" -> "syntax error: unexpected a float constant, expecting ')' or ','"),
    and the 1-based column of what it names in `source` (its line) where that is one place."""
    m = re.match(r"'(.*?)'\s*:\s*(.*)$", message)
    subject, rest = (m.group(1), m.group(2)) if m else ("", message)
    words = re.sub(
        r"\b[A-Z][A-Z_]+[A-Z]\b|end of file", lambda t: _TOKENS.get(t.group(0), t.group(0)), rest
    )
    words = words.replace("unexpected a", "unexpected: a").replace(
        "unexpected an", "unexpected: an"
    )
    words = words.replace("unexpected '", "unexpected: '").replace(
        "unexpected the", "unexpected: the"
    )
    text = f"'{subject}' : {words}" if subject else words
    column = None
    if source:
        hits: list[int] = []
        if subject and re.fullmatch(r"[A-Za-z_]\w*", subject):
            hits = [h.start() for h in re.finditer(rf"\b{re.escape(subject)}\b", source)]
        else:
            token = re.search(r"unexpected (\w+)", rest)
            pattern = _CONSTANT.get(token.group(1)) if token else None
            if token and token.group(1) in _TOKENS and _TOKENS[token.group(1)].startswith("'"):
                pattern = re.escape(_TOKENS[token.group(1)][1])
            if pattern:
                hits = [h.start() for h in re.finditer(pattern, source)]
        if len(hits) == 1:
            column = hits[0] + 1
    return text, column


def parse(output: str, stage: StageSource | None) -> list[Diagnostic]:
    out = []
    title = STAGE_TITLES[stage.stage] if stage else None
    for raw in output.splitlines():
        text = raw.strip()
        if not text or _NOISE.search(text):
            continue
        m = _LINE.match(text)
        if m and stage is not None:
            severity, line, message = m.group(1).lower(), int(m.group(2)), m.group(3)
            path, fline, source = stage.locate(line)
            message, column = tidy(message, source)
            out.append(Diagnostic(severity, f"{message} (glslang)", path, fline or line, column,
                                  title, source, raw_line=line))  # fmt: skip
        elif text.startswith(("ERROR:", "WARNING:")):
            severity = "error" if text.startswith("ERROR") else "warning"
            out.append(
                Diagnostic(severity, text.split(":", 1)[1].strip() + " (glslang)", stage=title)
            )
    if any(d.severity == "error" and d.line for d in out):  # a failed compile also fails its link
        out = [d for d in out if "Missing entry point" not in d.message]
    return out


def _run(args: list[str]) -> tuple[int, str]:
    r = subprocess.run(args, capture_output=True, text=True, timeout=120)
    return r.returncode, r.stdout + r.stderr


def check_stage(stage: StageSource, exe: str | None = None) -> Verdict:
    exe = exe or glslang()
    with tempfile.TemporaryDirectory(prefix="glslkit-ref-") as tmp:
        f = Path(tmp) / f"stage.{EXTENSIONS[stage.stage]}"
        f.write_text(stage.text)
        code, out = _run([exe, str(f)])
    diags = parse(out, stage)
    return Verdict(code == 0, diags)


def check_link(source: EffectSource, exe: str | None = None) -> Verdict:
    """The stages linked together (interfaces between them, one main each)."""
    exe = exe or glslang()
    with tempfile.TemporaryDirectory(prefix="glslkit-ref-") as tmp:
        files = []
        for st in source.stages.values():
            f = Path(tmp) / f"stage.{EXTENSIONS[st.stage]}"
            f.write_text(st.text)
            files.append(str(f))
        code, out = _run([exe, "-l", *files])
    diags = [d for d in parse(out, None) if "Linking" in d.message or d.path is None]
    return Verdict(code == 0, diags)


def spirv(source: EffectSource, out_dir: Path, stem: str | Mapping[Stage, str], *, vulkan: bool = False,
          auto_map: bool = False, exe: str | None = None) -> tuple[list[Path], list[Diagnostic]]:  # fmt: skip
    """SPIR-V per stage (OpenGL's, or Vulkan's with `vulkan`) as STEM.STAGE.spv, `stem` one for
    every stage or each stage's own, stages glslkit supplied left out: (files written,
    diagnostics)."""
    exe = exe or glslang()
    written, diags = [], []
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="glslkit-spv-") as tmp:
        for st in source.stages.values():
            if st.stage in source.supplied:  # glslkit's own full-screen stage: not the user's
                continue
            ext = EXTENSIONS[st.stage]
            f = Path(tmp) / f"stage.{ext}"
            f.write_text(st.text)
            name = stem if isinstance(stem, str) else stem[st.stage]
            target = out_dir / f"{name}.{ext}.spv"
            tmp_out = Path(tmp) / f"out.{ext}.spv"
            args = [exe, "-V" if vulkan else "-G", "-o", str(tmp_out), str(f)]
            if auto_map:
                args[1:1] = ["--auto-map-locations", "--auto-map-bindings"]
            code, out = _run(args)
            found = parse(out, st)
            diags += found
            if code == 0 and tmp_out.exists():
                tmp_out.replace(target)
                written.append(target)
            elif not any(d.severity == "error" for d in found):
                diags.append(Diagnostic("error", out.strip().splitlines()[-1] if out.strip() else "glslang failed",
                                        stage=STAGE_TITLES[st.stage]))  # fmt: skip
    return written, diags
