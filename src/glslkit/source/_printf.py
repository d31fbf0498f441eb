"""printf and value probes in any GLSL stage: the effect's text rewritten, no GL here.

    printf("n=%v3f d=%.3f i=%d", n, d, i);

Each call becomes, on the same line (line numbers do not move), a guarded write of one record
to a storage buffer glslkit binds: the call's id, where it ran (the pixel, vertex, patch, ...)
and the bits of its arguments, four words a uvec4; slots come from an atomic counter and a cap
keeps a 1080p frame from writing two million records. A call adds a fixed amount of code (a
load, an atomic, a store a uvec4, and the drop count), but llvmpipe turns each storage access
into a loop over its SIMD lanes and LLVM's time grows faster than the shader: see
`compile_note`.
Without debugging, `strip` removes the calls: the shader compiles as if they were not there.

Formats: %d %i %u %x %X %c %f %F %e %E %g %G %% with flags, width and precision, and vector
forms %v2f %v3d %v4u %v3.2f ... (a vecN, ivecN or uvecN argument, printed as (x, y, ...)).
"""

from __future__ import annotations

import dataclasses
import functools
import re
import struct
from dataclasses import dataclass, field
from typing import Any

from ..errors import EffectError, UsageError
from ._decls import _active_lines
from ._preproc import driver_macros
from ._stage import EffectSource, Stage, StageSource
from ._text import code_lines, split_lines

BLOCK = "_glslkit_debug"  # dropped calls, used uvec4s, 2 words of padding, the records
CAPACITY = "_gk_capacity"  # uniform uint: the uvec4s the buffer holds for records
HEADER = 4  # words in front of the records
_SPEC = re.compile(r"%([-+ 0#]*)(v[234])?(\d*)(?:\.(\d+))?(v[234])?([diuxXcfFeEgG%])")
_KIND = {"d": "i", "i": "i", "c": "i", "u": "u", "x": "u", "X": "u"}  # else "f"
_TYPES = {("f", 1): "float", ("i", 1): "int", ("u", 1): "uint"}
for _n in (2, 3, 4):
    _TYPES |= {("f", _n): f"vec{_n}", ("i", _n): f"ivec{_n}", ("u", _n): f"uvec{_n}"}
_BITS = {"f": "floatBitsToUint({})", "i": "uint({})", "u": "{}"}
_ESCAPES = {"n": "\n", "t": "\t", "\\": "\\", '"': '"', "r": "\r", "0": "\0"}
# a value of the wrong shape or kind for its conversion (%f of a vec3, %v3f of a float, %d of
# a float) does not compile: each argument goes through one of these, overloaded for the
# right count and kind only (%f takes float and double; %d and %u any integer or bool)
_BASES = {"f": ("", "d"), "i": ("i", "u", "b"), "u": ("u", "i", "b")}
_SCALARS = {"": "float", "d": "double", "i": "int", "u": "uint", "b": "bool"}
_SOURCES = {
    (kind, n): tuple(_SCALARS[b] if n == 1 else f"{b}vec{n}" for b in bases)
    for kind, bases in _BASES.items()
    for n in (1, 2, 3, 4)
}
_CONVERT = re.compile(r"_gk_([fiu])(\d)\(([^)]*)\)")

# where a record ran: (GLSL expressions written as uint words, names for the decoder)
_WHERE: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "vertex": (("uint(gl_VertexID)", "uint(gl_InstanceID)"), ("vertex", "instance")),
    "tess_control": (("uint(gl_PrimitiveID)", "uint(gl_InvocationID)"), ("patch", "invocation")),
    "tess_eval": (("uint(gl_PrimitiveID)", "floatBitsToUint(gl_TessCoord.x)",
                   "floatBitsToUint(gl_TessCoord.y)", "floatBitsToUint(gl_TessCoord.z)"),
                  ("patch", "u", "v", "w")),
    "geometry": (("uint(gl_PrimitiveIDIn)", "uint(gl_InvocationID)"), ("primitive", "invocation")),
    # the pixel as half-pixel steps, x and y 16 bits each (to 32767.5: every viewport): one
    # word, so a one-value record is one uvec4 (each stored word costs llvmpipe's compile)
    "fragment": (("((uint(gl_FragCoord.x * 2.0) & 0xffffu) | (uint(gl_FragCoord.y * 2.0) << 16u))",
                  "uint(gl_PrimitiveID)"), ("xy", "primitive")),
    "compute": (("gl_GlobalInvocationID.x", "gl_GlobalInvocationID.y", "gl_GlobalInvocationID.z"),
                ("x", "y", "z")),
}  # fmt: skip
_FLOAT_WHERE = {"tess_eval": {"u", "v", "w"}}  # written as float bits
_SELECT = {
    "vertex": "(_gk_vertex < 0 || gl_VertexID == _gk_vertex)",
    "tess_control": "(_gk_patch < 0 || gl_PrimitiveID == _gk_patch)",
    "tess_eval": "(_gk_patch < 0 || gl_PrimitiveID == _gk_patch)",
    "geometry": "(_gk_patch < 0 || gl_PrimitiveIDIn == _gk_patch)",
    "fragment": "(_gk_pixel.x < 0 || ivec2(gl_FragCoord.xy) == _gk_pixel)",
    "compute": "(_gk_invocation.x < 0 || uvec3(_gk_invocation) == gl_GlobalInvocationID)",
}
# probes: one overloaded writer per type, the value's type tag and component count in the record
_PROBE_TYPES = [(f, "f", 1) for f in ("float",)] + [(f"vec{n}", "f", n) for n in (2, 3, 4)]
_PROBE_TYPES += [("int", "i", 1)] + [(f"ivec{n}", "i", n) for n in (2, 3, 4)]
_PROBE_TYPES += [("uint", "u", 1)] + [(f"uvec{n}", "u", n) for n in (2, 3, 4)]
_PROBE_TYPES += [("bool", "b", 1)] + [(f"bvec{n}", "b", n) for n in (2, 3, 4)]
_TAGS = {"f": 0, "i": 1, "u": 2, "b": 3}


@dataclass(frozen=True)
class Spec:
    """One conversion of a format: %[flags][width][.precision][vN]conv."""

    text: str  # as written, e.g. "%v3.2f"
    kind: str  # "f" | "i" | "u"
    count: int  # 1 for a scalar, N for %vN
    python: str  # the same conversion for Python's % operator, e.g. "%.2f"


@dataclass(frozen=True)
class Call:
    """A printf call (or a probe) as compiled: its id, stage and the line it came from."""

    id: int
    stage: Stage
    path: str
    line: int
    format: str  # the literal; for a probe "EXPR = "
    specs: tuple[Spec, ...]
    probe: str | None = None  # the probed expression

    @property
    def words(self) -> int:
        """uint words of one record: id, where, arguments (probes: tag, count, 4 values)."""
        where = len(_WHERE[self.stage][0])
        if self.probe is not None:
            return 1 + where + 2 + 4
        return 1 + where + sum(s.count for s in self.specs)

    @property
    def texels(self) -> int:
        """uvec4s of one record: its words, four a uvec4, the last padded."""
        return -(-self.words // 4)


@dataclass(frozen=True)
class Probe:
    """`--probe FILE:LINE:EXPR`: print EXPR after that line, in every stage that runs it."""

    path: str
    line: int
    expr: str

    @classmethod
    def parse(cls, text: str) -> Probe:
        m = re.fullmatch(r"(.+?):(\d+):(.+)", text.strip())
        if not m or not m.group(3).strip():
            raise UsageError(f"--probe {text!r}: write FILE:LINE:EXPR, e.g. shader.frag:12:normal")
        return cls(m.group(1), int(m.group(2)), m.group(3).strip())


@dataclass
class DebugTable:
    """Every call of an instrumented effect, by id."""

    calls: dict[int, Call] = field(default_factory=dict)
    probes_placed: dict[Probe, list[Stage]] = field(default_factory=dict)


@dataclass(frozen=True)
class Record:
    """What one call printed: where it ran, its values and the formatted text."""

    stage: Stage
    path: str
    line: int
    where: dict[str, Any]
    values: tuple[Any, ...]
    text: str
    probe: str | None = None

    def location(self) -> str:
        w = self.where
        if self.stage == "fragment":
            return f"pixel ({int(w['x'])}, {int(w['y'])})"
        if self.stage == "vertex":
            return f"vertex {w['vertex']}" + (f" instance {w['instance']}" if w["instance"] else "")
        if self.stage == "tess_control":
            return f"patch {w['patch']} invocation {w['invocation']}"
        if self.stage == "tess_eval":
            return f"patch {w['patch']} at ({w['u']:.4g}, {w['v']:.4g}, {w['w']:.4g})"
        if self.stage == "geometry":
            return f"primitive {w['primitive']} invocation {w['invocation']}"
        return f"invocation ({w['x']}, {w['y']}, {w['z']})"


MAX_WIDTH = 64  # a conversion's width or precision: no record prints a megabyte


def parse_format(fmt: str, path: str, line: int) -> tuple[Spec, ...]:
    specs, pos = [], 0
    for m in _SPEC.finditer(fmt):
        if "%" in fmt[pos : m.start()]:
            bad = fmt[pos : m.start()]
            raise EffectError(f"printf format {fmt!r}: cannot read {bad[bad.index('%'):][:6]!r}",
                              path=path, line=line)  # fmt: skip
        pos = m.end()
        flags, vec_first, width, prec, vec_last, conv = m.groups()
        vec = vec_first or vec_last
        if conv == "%":
            continue
        kind = _KIND.get(conv, "f")
        if int(width or 0) > MAX_WIDTH or int(prec or 0) > MAX_WIDTH:
            raise EffectError(f"printf format {fmt!r}: {m.group(0)!r}: a width or precision of at most "
                              f"{MAX_WIDTH} (each record is printed)", path=path, line=line)  # fmt: skip
        python = f"%{flags}{width}{'.' + prec if prec else ''}{conv}"
        specs.append(Spec(m.group(0), kind, int(vec[1]) if vec else 1, python))
    if "%" in fmt[pos:]:
        rest = fmt[pos:][fmt[pos:].index("%") :][:6]
        raise EffectError(f"printf format {fmt!r}: cannot read {rest!r} (conversions: %d %i %u %x "
                          "%X %c %f %F %e %E %g %G %%, with %vNf for vectors)", path=path, line=line)  # fmt: skip
    return tuple(specs)


# -- finding the calls ---------------------------------------------------------------------
def _calls(text: str) -> list[tuple[int, int, str, list[str]]]:
    """(start, end, format, argument texts) of every `printf(...)` outside comments; end is
    after the closing parenthesis (and a `;` if one follows)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            i = n if j < 0 else j + 2
            continue
        if (
            c == "p"
            and text.startswith("printf", i)
            and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_"))
        ):
            j = i + 6
            while j < n and text[j] in " \t\r\n":
                j += 1
            if (
                j < n
                and text[j] == "("
                and not (text[i + 6 : i + 7].isalnum() or text[i + 6 : i + 7] == "_")
            ):
                parsed = _arguments(text, j)
                if parsed is not None:
                    end, args = parsed
                    k = end
                    while k < n and text[k] in " \t":
                        k += 1
                    if k < n and text[k] == ";":
                        end = k + 1
                    fmt = args[0].strip() if args else ""
                    out.append((i, end, fmt, args[1:]))
                    i = end
                    continue
        i += 1
    return out


def _arguments(text: str, open_at: int) -> tuple[int, list[str]] | None:
    """Split `( a, f(b, c), "x,y" )` at top-level commas; (index after ')', parts)."""
    depth, i, start, parts = 0, open_at, open_at + 1, []
    in_string = False
    while i < len(text):
        c = text[i]
        if in_string:
            if c == "\\":
                i += 2
                continue
            if c == '"':
                in_string = False
        elif c == '"':
            in_string = True
        elif c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
            if depth == 0:
                parts.append(text[start:i])
                return i + 1, [p for p in parts if p.strip() or len(parts) > 1]
        elif c == "," and depth == 1:
            parts.append(text[start:i])
            start = i + 1
        i += 1
    return None


_LITERALS = re.compile(r'\s*(?:"(?:[^"\\\n]|\\.)*"\s*)+')


def _literal(fmt: str, path: str, line: int) -> str:
    """The format's text: one string literal, or several side by side joined (as C joins
    them), escapes read; EffectError for anything else."""
    if not _LITERALS.fullmatch(fmt):
        raise EffectError(f'printf needs a string literal first, got {fmt[:30]!r}; write printf("x=%f", x)',
                          path=path, line=line)  # fmt: skip
    pieces = re.findall(r'"((?:[^"\\\n]|\\.)*)"', fmt)
    return "".join(_escaped(p, fmt, path, line) for p in pieces)


def _escaped(text: str, fmt: str, path: str, line: int) -> str:
    """One literal's text with its C escapes read (an unknown one is an EffectError)."""

    def escape(m: re.Match[str]) -> str:
        c = m.group(1)
        if c in _ESCAPES:
            return _ESCAPES[c]
        raise EffectError(f"printf {fmt}: unknown escape '\\{c}' (write \\n, \\t, \\\\ or \\\")",
                          path=path, line=line)  # fmt: skip

    return re.sub(r"\\(.)", escape, text)  # the text stays as written: UTF-8 kept


# -- rewriting -------------------------------------------------------------------------------
def _line_of(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def _keep_lines(original: str, code: str) -> str:
    """`code` followed by the newlines `original` spanned: line numbers stay."""
    return code + "\n" * original.count("\n")


def _where(stage: Stage, text: str) -> tuple[str, ...]:
    """The expressions a record of `stage` writes for where it ran, in this stage's GLSL: a
    geometry shader before 4.00 has no gl_InvocationID (one invocation: 0)."""
    where = _WHERE[stage][0]
    if (
        stage == "geometry"
        and _version_number(text.split("\n", 1)) < 400
        and not re.search(r"#\s*extension\s+GL_ARB_gpu_shader5\b", text)
    ):
        where = tuple("0u" if "gl_InvocationID" in w else w for w in where)
    if (
        stage == "fragment"
        and _is_es(text.split("\n", 1))
        and _version_number(text.split("\n", 1)) < 320
    ):
        where = tuple("0u" if "gl_PrimitiveID" in w else w for w in where)  # ES 3.2's
    return where


def _record(words: list[str], select: str, settled: bool = True) -> str:
    """A record of these uint words (the call id first) in a slot of whole uvec4s from the
    counter; the last uvec4 gets only the words the record has (each stored word costs
    llvmpipe a branch, and its compile time grows with their square).

    `settled` (main found): a failed call sets the invocation's `_gk_full` (no more atomics:
    the counter passes the capacity by at most a record an invocation, never near a wrap)
    and adds to its private `_gk_lost`, which _gk_settle() adds to the drop count where the
    invocation ends: per call one atomic and the stores. Else the old way: the counter read
    before each atomic, a failed call counted by _gk_drop() at once."""
    n = (len(words) + 3) // 4
    puts = []
    for t in range(n):
        w, at = words[4 * t : 4 * t + 4], f"_gk_data[_gk_at{f' + {t}u' if t else ''}]"
        if len(w) == 4:
            puts.append(f"{at} = uvec4({', '.join(w)});")
        elif len(w) == 1:
            puts.append(f"{at}.x = {w[0]};")
        else:
            puts.append(f"{at}.{'xyz'[: len(w)]} = uvec{len(w)}({', '.join(w)});")
    stores = " ".join(puts)
    # `_gk_at <= capacity - n`: no sum to wrap (the capacity holds the longest record)
    if settled:
        return (f"if ({select}) {{ bool _gk_in = false; if (!_gk_full) {{ "
                f"uint _gk_at = atomicAdd(_gk_used, {n}u); _gk_in = _gk_at <= {CAPACITY} - {n}u; "
                f"if (_gk_in) {{ {stores} }} }} if (!_gk_in) {{ _gk_full = true; _gk_lost += _gk_lost < 0xffffffffu ? 1u : 0u; }} }}")  # fmt: skip
    return (f"if ({select}) {{ uint _gk_at = {CAPACITY}; "
            f"if (_gk_used < {CAPACITY}) _gk_at = atomicAdd(_gk_used, {n}u); "
            f"if (_gk_at <= {CAPACITY} - {n}u) {{ {stores} }} else _gk_drop(); }}")  # fmt: skip


def _record_code(call: Call, args: list[str], where: tuple[str, ...], settled: bool) -> str:
    temps, words = [], [f"{call.id}u", *where]
    for a, (spec, arg) in enumerate(zip(call.specs, args, strict=True)):
        t = _TYPES[(spec.kind, spec.count)]
        temps.append(f"{t} _gk_a{a} = _gk_{spec.kind}{spec.count}({arg.strip()});")
        for c in range(spec.count):
            comp = f"_gk_a{a}" + (f"[{c}]" if spec.count > 1 else "")
            words.append(_BITS[spec.kind].format(comp))
    return f"{{ {' '.join(temps)} {_record(words, _SELECT[call.stage], settled)} }}"


SATURATED = 0xF0000000  # the drop count stops here (no wrap: 2^28 of headroom for the
# invocations that pass the check together); the uvec4 count stops near the capacity likewise


def _preamble(stage: Stage, version: int = 430, where: tuple[str, ...] | None = None,
              es: bool = False, settled: bool = True) -> str:  # fmt: skip
    """One line: the record buffer, the selection uniforms, the probe writers and the argument
    checkers of this stage (doubles from GLSL 4.00 on). No uniform initializers (GLSL ES has
    none): the DebugBuffer sets the selection to 'everything'."""
    where = where if where is not None else _WHERE[stage][0]
    parts = [
        f"layout(std430) buffer {BLOCK} {{ uint _gk_dropped; uint _gk_used; uvec2 _gk_pad; "
        "uvec4 _gk_data[]; };",
        f"uniform highp uint {CAPACITY};",
        "uniform highp ivec2 _gk_pixel;", "uniform highp int _gk_vertex;",
        "uniform highp int _gk_patch;", "uniform highp ivec3 _gk_invocation;",
        f"void _gk_drop() {{ if (_gk_dropped < {SATURATED:#x}u) atomicAdd(_gk_dropped, 1u); }}",
        # an invocation's failed calls (saturating), added once where it ends: an add that
        # wraps round (any number of invocations may add at once) puts the count back at the
        # saturation mark, so a count that passed 2^32 reads "at least", never small again
        "bool _gk_full = false; uint _gk_lost = 0u;",
        "void _gk_settle() { if (_gk_lost > 0u) { uint _gk_was = atomicAdd(_gk_dropped, _gk_lost); "
        f"if (_gk_was + _gk_lost < _gk_was) atomicMax(_gk_dropped, {SATURATED:#x}u); _gk_lost = 0u; }} }}",
    ]  # fmt: skip
    if es:  # GLSL ES: precision for what the preamble declares
        parts.insert(0, "precision highp float; precision highp int;")
    for glsl, kind, count in _PROBE_TYPES:
        bits = {"f": "floatBitsToUint(v{})", "i": "uint(v{})", "u": "v{}", "b": "uint(v{})"}[kind]
        vals = [bits.format(f"[{c}]" if count > 1 else "") for c in range(count)]
        words = ["id", *where, f"{_TAGS[kind]}u", f"{count}u", *vals, *["0u"] * (4 - count)]
        parts.append(
            f"void _gk_probe(uint id, {glsl} v) {{ {_record(words, _SELECT[stage], settled)} }}"
        )
    for (kind, count), sources in _SOURCES.items():
        target = _TYPES[(kind, count)]
        for source_type in sources:
            if source_type.startswith("d") and (version < 400 or es):
                continue
            parts.append(f"{target} _gk_{kind}{count}({source_type} v) {{ return {target}(v); }}")
    return " ".join(parts)


_MAIN = re.compile(r"\bvoid\s+main\s*\(\s*(?:void\s*)?\)\s*\{")
_RETURN = re.compile(r"\breturn\s*;")
_ENDS = re.compile(r"\b(discard|demote)\s*;")  # a fragment's end as a writer (after demote
# an invocation is a helper: its stores and atomics do nothing)
_MACRO_EXIT = re.compile(r"[{}]|\b(return|discard|demote)\b")
_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')


def _settle_exits(text: str, stage: Stage, active: list[bool]) -> str | None:
    """The stage with its invocations' drop counts settled where they end: main's start reads
    the counter once (`_gk_full`), _gk_settle() runs before each `return;` of main, each
    `discard;` (and `demote;`) and main's closing brace. None when that cannot be sure:
    the compiled text (comments, strings and untaken branches masked, a branch on a driver
    macro taken both ways) has no single main body, or a #define holds a brace, `return` or
    `discard` (then each call counts its drops itself). Lines stay where they were."""
    lines = _STRING.sub(lambda m: " " * len(m.group()), _mask_comments(text)).split("\n")
    if any(_MACRO_EXIT.search(ln) for ln in _define_bodies(lines)):
        return None
    masked = "\n".join(ln if i >= len(active) or active[i] else " " * len(ln)
                       for i, ln in enumerate(lines))  # fmt: skip
    depth, level = 0, []  # brace depth before each character
    for c in masked:
        level.append(depth)
        depth += (c == "{") - (c == "}")
    mains = [m for m in _MAIN.finditer(masked) if level[m.start()] == 0]
    if len(mains) != 1:
        return None
    open_at = mains[0].end() - 1
    close_at = next((i for i in range(open_at + 1, len(masked))
                     if masked[i] == "}" and level[i] == 1), None)  # fmt: skip
    if close_at is None:
        return None
    edits = [(open_at + 1, open_at + 1, f" _gk_full = _gk_used >= {CAPACITY};")]
    edits += [(m.start(), m.end(), "{ _gk_settle(); return; }")
              for m in _RETURN.finditer(masked, open_at, close_at)]  # fmt: skip
    if stage == "fragment":
        edits += [(m.start(), m.end(), f"{{ _gk_settle(); {m.group(1)}; }}")
                  for m in _ENDS.finditer(masked)]  # fmt: skip
    edits.append((close_at, close_at, "_gk_settle(); "))
    for start, end, new in sorted(edits, reverse=True):
        text = text[:start] + new + "\n" * text.count("\n", start, end) + text[end:]
    return text


def _define_bodies(lines: list[str]) -> list[str]:
    """The #define lines (with their continuation lines), after the macro's name."""
    out, going = [], False
    for ln in lines:
        m = re.match(r"\s*#\s*define\s+\w+(?:\([^)]*\))?", ln)
        if m or going:
            out.append(ln[m.end() :] if m else ln)
        going = (m is not None or going) and ln.rstrip().endswith("\\")
    return out


def _insert_at(stage: StageSource) -> int:
    """The 0-based line index after #version and the #extension lines at the top."""
    lines = stage.text.split("\n")
    at = 1 if lines and lines[0].startswith("#version") else 0
    last_ext = max(
        (i for i, ln in enumerate(lines) if ln.lstrip().startswith("#extension")), default=-1
    )
    return max(at, last_ext + 1)


def _depth_at_end(text: str) -> list[int]:
    """Brace depth at the end of each line, comments skipped: > 0 inside a function."""
    depth, out = 0, []
    in_block = False
    for line in text.split("\n"):
        j = 0
        while j < len(line):
            if in_block:
                e = line.find("*/", j)
                if e < 0:
                    j = len(line)
                    continue
                in_block, j = False, e + 2
                continue
            if line.startswith("//", j):
                break
            if line.startswith("/*", j):
                in_block, j = True, j + 2
                continue
            if line[j] == "{":
                depth += 1
            elif line[j] == "}":
                depth -= 1
            j += 1
        out.append(depth)
    return out


def _with_records(text: str, placed: list[tuple[int, int, Call, list[str]]],
                  where: tuple[str, ...], settled: bool) -> str:  # fmt: skip
    """The text with each placed call (start, end, call, arguments) replaced by its record."""
    pieces, pos = [], 0
    for start, end, call, args in placed:
        pieces += [
            text[pos:start],
            _keep_lines(text[start:end], _record_code(call, args, where, settled)),
        ]
        pos = end
    return "".join(pieces) + text[pos:]


def instrument(
    source: EffectSource, probes: tuple[Probe, ...] = ()
) -> tuple[EffectSource, DebugTable]:
    """Every stage with printf calls (or probes) rewritten to write records; the table of calls."""
    table = DebugTable()
    next_id = 1
    stages: dict[Stage, StageSource] = {}
    for probe in probes:
        table.probes_placed[probe] = []
    for name, st in source.stages.items():
        text = st.text
        found = _calls(text)
        where = _where(name, text)
        line_probes: dict[int, list[Probe]] = {}
        depth = None
        for probe in probes:
            for n in _compiled_lines(st, probe.path, probe.line):
                depth = depth or _depth_at_end(text)
                if depth[n - 1] > 0:
                    line_probes.setdefault(n, []).append(probe)
                    table.probes_placed[probe].append(name)
        if not found and not line_probes:
            stages[name] = st
            continue
        active = _active(text)
        placed: list[tuple[int, int, Call, list[str]]] = []
        for start, end, fmt, args in found:
            line = _line_of(text, start)
            if line - 1 < len(active) and not active[line - 1]:
                continue  # inside #if 0 (or a branch this stage does not take): never compiled
            path, origin, _ = st.locate(line)
            literal = _literal(fmt, path, origin or line)
            specs = parse_format(literal, path, origin or line)
            if len(specs) != len(args):
                raise EffectError(f"printf {fmt}: {len(specs)} conversion(s) but {len(args)} argument(s)",
                                  path=path, line=origin or line)  # fmt: skip
            call = Call(next_id, name, path, origin or line, literal, specs)
            table.calls[next_id] = call
            next_id += 1
            placed.append((start, end, call, args))
        # main's exits found in the code as compiled (the calls' records in); else per call
        code = _settle_exits(_with_records(text, placed, where, True), name, active)
        settled = code is not None
        lines = (code or _with_records(text, placed, where, False)).split("\n")
        for n, ps in line_probes.items():
            for probe in ps:
                path, origin, _ = st.locate(n)
                call = Call(next_id, name, path, origin or n, f"{probe.expr} = ", (), probe.expr)
                table.calls[next_id] = call
                lines[n - 1] += f" _gk_probe({next_id}u, {probe.expr});"
                next_id += 1
        at = _insert_at(st)
        version, es = _version_number(lines), _is_es(lines)
        _check_version(st, name, version, es)
        if es and version == 300:  # no storage buffers in ES 3.00: 3.10 compiles its shaders too
            lines[0] = re.sub(r"\b300\s+es\b", "310 es", lines[0], count=1)
            version = 310
        added = [_preamble(name, version, where, es, settled)]
        if not es:  # storage buffers came in 4.30, float bits in 3.30
            if version < 330:
                added.insert(0, "#extension GL_ARB_shader_bit_encoding : require")
            if version < 430:
                added.insert(0, "#extension GL_ARB_shader_storage_buffer_object : require")
        lines[at:at] = added
        line_map = st.line_map[:at] + ((0, 0),) * len(added) + st.line_map[at:]
        stages[name] = dataclasses.replace(st, text="\n".join(lines), line_map=line_map)
    if any(_is_es(st.text.split("\n", 1)) for st in stages.values()):
        stages = _same_es_version(stages)
    notes = source.notes + compile_note(source.name, table)
    files = {f for st in source.stages.values() for f in st.files if not f.startswith("<")}
    for probe, stages_placed in table.probes_placed.items():
        if not any(names_file(f, probe.path) for f in files):
            raise UsageError(f"--probe {probe.path}:{probe.line}: {probe.path} is not a file of "
                             f"{source.name} (its files: {', '.join(sorted(files))})")  # fmt: skip
        counts = [len(ls) for st in source.stages.values()
                  for f, ls in zip(st.files, st.file_lines, strict=False) if names_file(f, probe.path)]  # fmt: skip
        if counts and probe.line > max(counts):
            raise EffectError(f"--probe {probe.path}:{probe.line}: the file has {max(counts)} "
                              "lines; give a line of it", path=probe.path)  # fmt: skip
        if not stages_placed:
            raise EffectError(
                f"--probe {probe.path}:{probe.line}: no stage runs that line inside a function "
                "(give a line that ends a statement in a function body)",
                path=probe.path, line=probe.line,
            )  # fmt: skip
    return dataclasses.replace(source, stages=stages, notes=notes), table


MANY_CALLS = 64  # from here a stage's calls get a note on compile time


def compile_note(name: str, table: DebugTable) -> tuple[str, ...]:
    """A note for each stage with MANY_CALLS calls or more: what they cost to compile on
    llvmpipe, which turns every storage-buffer access into a loop over its SIMD lanes (and
    LLVM's time grows about with the square of a shader's size), and what to do about it."""
    per_stage: dict[Stage, int] = {}
    for call in table.calls.values():
        per_stage[call.stage] = per_stage.get(call.stage, 0) + 1
    return tuple(
        f"{name}: {n} printf calls and probes in the {stage.replace('_', ' ')} stage; on "
        "llvmpipe (the CPU renderer) compiling them takes about a second a hundred and grows "
        "faster than the count (500: several seconds): put the ones you do not need under "
        "#if 0 (never compiled)"
        for stage, n in per_stage.items()
        if n >= MANY_CALLS
    )


def _check_version(st: StageSource, stage: Stage, version: int, es: bool) -> None:
    """EffectError where the stage's GLSL has no unsigned integers to write records with,
    naming the stage's first line the user wrote (its #version, or the code glslkit gave one)."""
    if (not es or version >= 300) and (es or version >= 130):
        return
    first = next((n for n in range(1, len(st.line_map) + 1)
                  if not st.locate(n)[0].startswith("<glslkit>")), 1)  # fmt: skip
    path, origin, _ = st.locate(first)
    where: dict[str, Any] = {"path": path, "line": origin or 1}
    name = stage.replace("_", " ")
    if es:
        raise EffectError(
            f"printf and probes in the {name} stage need unsigned integers and storage buffers, "
            "which GLSL ES 1.00 (WebGL 1) has not: debug a #version 300 es copy of it", **where
        )  # fmt: skip
    raise EffectError(
        f"printf and probes in the {name} stage need unsigned integers: GLSL 1.30 or later "
        f"(this stage is {version // 100}.{version % 100:02d}); write #version 130 or later to "
        "debug it", **where
    )  # fmt: skip


def _same_es_version(stages: dict[Stage, StageSource]) -> dict[Stage, StageSource]:
    """Every ES 3.00 stage made 3.10 where one became 3.10: ES links one version only."""
    versions = {_version_number(st.text.split("\n", 1)) for st in stages.values()}
    if not (300 in versions and 310 in versions):
        return stages
    out = {}
    for name, st in stages.items():
        head, sep, rest = st.text.partition("\n")
        if _is_es([head]) and _version_number([head]) == 300:
            head = re.sub(r"\b300\s+es\b", "310 es", head, count=1)
            st = dataclasses.replace(st, text=head + sep + rest)
        out[name] = st
    return out


def _compiled_lines(st: StageSource, path: str, line: int) -> list[int]:
    """Compiled line numbers of `path`:`line` in this stage (matched by path or file name)."""
    out = []
    for i, (f, n) in enumerate(st.line_map):
        if n != line:
            continue
        if names_file(st.files[f], path):
            out.append(i + 1)
    return out


def names_file(shown: str, path: str) -> bool:
    """Whether a probe's `path` names the file a stage shows as `shown` (the same path, one
    ending the other, or its file name)."""
    return (shown == path or shown.endswith("/" + path) or path.endswith("/" + shown)
            or shown.rsplit("/", 1)[-1] == path)  # fmt: skip


def strip(source: EffectSource) -> EffectSource:
    """printf calls removed (the lines kept): what compiles when not debugging."""
    stages = {}
    changed = False
    for name, st in source.stages.items():
        if "printf" not in st.text:
            stages[name] = st
            continue
        found = _calls(st.text)
        if not found:
            stages[name] = st
            continue
        pieces, pos = [], 0
        for start, end, _fmt, _args in found:
            # the `;` stays: `if (c) printf(...);` keeps an empty body, not the next statement
            keep = ";" if st.text[start:end].endswith(";") else ""
            pieces += [st.text[pos:start], _keep_lines(st.text[start:end], keep)]
            pos = end
        pieces.append(st.text[pos:])
        stages[name] = dataclasses.replace(st, text="".join(pieces))
        changed = True
    return dataclasses.replace(source, stages=stages) if changed else source


# -- reading the records back ----------------------------------------------------------------
_F = struct.Struct("<f")


def _float(word: int) -> float:
    return float(_F.unpack(struct.pack("<I", word & 0xFFFFFFFF))[0])


def _signed(word: int) -> int:
    return word - (1 << 32) if word & 0x80000000 else word


def _value(kind: str, word: int) -> Any:
    if kind == "f":
        return _float(word)
    if kind == "i":
        return _signed(word)
    if kind == "b":
        return bool(word)
    return word


def _fmt_value(python: str, v: Any) -> str:
    """One value by its C conversion; %c of a value that is no character (negative, past
    U+10FFFF, a surrogate) is U+FFFD, as a decoder shows a bad byte."""
    if (
        python.endswith("c")
        and isinstance(v, int)
        and not (0 <= v <= 0x10FFFF and not 0xD800 <= v <= 0xDFFF)
    ):
        v = 0xFFFD
    try:
        return str(python % v)
    except (TypeError, ValueError, OverflowError):
        return str(v)


def decode(counts: Any, words: Any, capacity: int, table: DebugTable) -> tuple[list[Record], int]:
    """(records in a stable order, calls dropped by the cap) from the debug buffer: `counts`
    its first two words (calls dropped, uvec4s used), `words` the records' words after the
    header, `capacity` uvec4s of them. A drop count of SATURATED or more is a lower bound."""
    dropped, used = int(counts[0]), int(counts[1])
    body = [int(w) for w in words[: 4 * min(used, capacity)]]
    records = []
    i = 0
    while i < len(body):
        call = table.calls.get(body[i])
        if call is None or i + call.words > len(body):
            break  # not a record glslkit wrote: nothing after it can be trusted
        where_names = _WHERE[call.stage][1]
        raw_where = body[i + 1 : i + 1 + len(where_names)]
        where = {
            k: (_float(w) if k in _FLOAT_WHERE.get(call.stage, ()) else w)
            for k, w in zip(where_names, raw_where, strict=True)
        }
        if "xy" in where:  # the fragment's pixel, in half-pixel steps
            xy = int(where.pop("xy"))
            where = {"x": (xy & 0xFFFF) / 2.0, "y": (xy >> 16) / 2.0, **where}
        j = i + 1 + len(where_names)
        if call.probe is not None:
            tag, count = body[j], body[j + 1]
            kind = {v: k for k, v in _TAGS.items()}.get(tag, "u")
            vals = [_value(kind, w) for w in body[j + 2 : j + 2 + count]]
            value = vals[0] if count == 1 else tuple(vals)
            shown = (
                _fmt_value("%g", value)
                if count == 1
                else "(" + ", ".join(_fmt_value("%g", v) for v in vals) + ")"
            )
            records.append(
                Record(
                    call.stage,
                    call.path,
                    call.line,
                    where,
                    (value,),
                    f"{call.probe} = {shown}",
                    call.probe,
                )
            )
        else:
            values = []
            for spec in call.specs:
                ws = body[j : j + spec.count]
                j += spec.count
                vals = [_value(spec.kind, w) for w in ws]
                values.append(vals[0] if spec.count == 1 else tuple(vals))
            pairs = iter(zip(call.specs, values, strict=True))
            text = _SPEC.sub(functools.partial(_sub, it=pairs), call.format)
            records.append(Record(call.stage, call.path, call.line, where, tuple(values), text))
        i += 4 * call.texels
    order = {
        s: k
        for k, s in enumerate(
            ("vertex", "tess_control", "tess_eval", "geometry", "fragment", "compute")
        )
    }
    records.sort(key=lambda r: (order[r.stage], tuple(r.where.values()), r.line))
    return records, dropped


def _sub(m: re.Match[str], it: Any) -> str:
    if m.group(6) == "%":
        return "%"
    spec, value = next(it)
    if spec.count == 1:
        return _fmt_value(spec.python, value)
    return "(" + ", ".join(_fmt_value(spec.python, v) for v in value) + ")"


def _active(text: str) -> list[bool]:
    """Per line: whether the preprocessor keeps it (#if 0 ... #endif and untaken branches not)."""
    lines = split_lines(text)
    version = (
        lines[0].removeprefix("#version ").strip()
        if lines and lines[0].startswith("#version")
        else "400"
    )
    # a #define in kept code holds code too (a printf in a macro is rewritten where it stands)
    keep, _ = _active_lines(code_lines(lines), driver_macros(version, text), defines=True)
    return keep


def _is_es(lines: list[str]) -> bool:
    """Whether the stage's #version line is GLSL ES (100 is ES 1.00, WebGL 1)."""
    return bool(lines) and re.match(r"#version\s+(\d+\s+es|100)\b", lines[0]) is not None


def _version_number(lines: list[str]) -> int:
    m = re.match(r"#version\s+(\d+)", lines[0]) if lines else None
    return int(m.group(1)) if m else 110


# -- overdraw: fragments per pixel -------------------------------------------------------------
OVERDRAW = "_gk_overdraw"
_MAIN = re.compile(r"\bvoid\s+main\s*\(\s*(?:void\s*)?\)\s*\{")


def count_fragments(source: EffectSource) -> EffectSource:
    """The fragment stage adds one to an r32ui image at its pixel first thing in main(): the
    count of fragments rasterized per pixel (an image write turns early depth testing off, so
    the shader runs for every fragment, hidden or not)."""
    st = source.stages.get("fragment")
    if st is None:
        raise EffectError(f"{source.name}: no fragment stage to count fragments of")
    lines = st.text.split("\n")
    masked = _mask_comments(st.text)
    mains = list(_MAIN.finditer(masked))
    m = mains[-1] if mains else None  # the last main(): the stage's own, after included helpers
    if m is None:
        raise EffectError(f"{source.name}: no main() in the fragment stage")
    line = _line_of(masked, m.end())
    col = m.end() - (masked.rfind("\n", 0, m.end()) + 1)
    text_line = lines[line - 1]
    lines[line - 1] = (
        text_line[:col]
        + f" imageAtomicAdd({OVERDRAW}, ivec2(gl_FragCoord.xy), 1u);"
        + text_line[col:]
    )
    at = _insert_at(st)
    added = [f"layout(r32ui) uniform coherent uimage2D {OVERDRAW};"]
    if _version_number(lines) < 420:
        added.insert(0, "#extension GL_ARB_shader_image_load_store : require")
    lines[at:at] = added
    line_map = st.line_map[:at] + ((0, 0),) * len(added) + st.line_map[at:]
    fragment = dataclasses.replace(st, text="\n".join(lines), line_map=line_map)
    return dataclasses.replace(source, stages={**source.stages, "fragment": fragment})


def _mask_comments(text: str) -> str:
    """The text with comments replaced by spaces (newlines kept): positions line up."""
    out = list(text)
    i, n = 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out[i:j] = " " * (j - i)
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out[i:j] = [c if c == "\n" else " " for c in text[i:j]]
            i = j
        else:
            i += 1
    return "".join(out)
