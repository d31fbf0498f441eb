"""A page control for each active uniform: its kind (slider, colour, toggle) and its range.

A range comes from a comment on the declaration line, in any of the forms people write:

    uniform float radius;      // [0.1, 2.0]
    uniform int   steps = 8;   // range: 1..64 step 1
    uniform float gain;        // min=0 max=4
    uniform vec3  sky;         // color

Without one, a sensible default: tessellation levels and counts 1..64, other scalars 0..1
widened to hold the current value, vectors named like colours get a colour picker.
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_PAIR = re.compile(
    rf"({_NUM})\s*(?:,|\.\.\.?|\bto\b|:)\s*({_NUM})(?:\s*(?:,|\bstep\b\s*[:=]?|;)\s*({_NUM}))?"
)
_MIN = re.compile(rf"\bmin(?:imum)?\s*[:=]?\s*({_NUM})", re.I)
_MAX = re.compile(rf"\bmax(?:imum)?\s*[:=]?\s*({_NUM})", re.I)
_STEP = re.compile(rf"\bstep\s*[:=]?\s*({_NUM})", re.I)
_COLOUR_WORD = re.compile(r"\bcolou?r\b", re.I)
_COLOUR_NAME = re.compile(
    r"colou?r|col$|^col|albedo|tint|diffuse|specular|ambient|emissi|rgb|^k[ads]$|fog|sky|light$",
    re.I,
)
_COUNT_NAME = re.compile(
    r"tess|level|lod|segment|subdiv|division|count|samples|steps|iteration", re.I
)


@dataclass(frozen=True)
class Control:
    name: str
    kind: str  # "slider" | "color" | "toggle"
    glsl_type: str
    components: int
    minimum: float
    maximum: float
    step: float
    value: list[float] | bool
    integer: bool
    annotated: bool  # the range came from a comment

    def as_json(self) -> dict[str, Any]:
        return asdict(self)


def comment_of(text: str | None) -> str:
    """The comment on a declaration line ('//' or '/* */'), or ''."""
    if not text:
        return ""
    if "//" in text:
        return text.split("//", 1)[1].strip()
    m = re.search(r"/\*(.*?)\*/", text)
    return m.group(1).strip() if m else ""


def parse_range(comment: str) -> tuple[float, float, float | None] | None:
    """(min, max, step or None) from a comment, or None when it states no range (or one too
    wide for a slider: its span is not a finite number)."""
    found = _parse_range(comment)
    if found is None:
        return None
    lo, hi, step = found
    if not all(math.isfinite(x) for x in (lo, hi, hi - lo)) or (
        step is not None and not (math.isfinite(step) and step > 0)
    ):
        return None
    return found


def _parse_range(comment: str) -> tuple[float, float, float | None] | None:
    lo, hi = _MIN.search(comment), _MAX.search(comment)
    if lo and hi:
        step = _STEP.search(comment)
        return float(lo.group(1)), float(hi.group(1)), float(step.group(1)) if step else None
    m = _PAIR.search(comment)
    if not m:
        return None
    a, b = float(m.group(1)), float(m.group(2))
    found = _STEP.search(comment)
    stated: str | None = m.group(3) or (found.group(1) if found else None)
    if a == b:
        return None
    return min(a, b), max(a, b), float(stated) if stated else None


def _default_range(name: str, values: np.ndarray, integer: bool) -> tuple[float, float]:
    peak = float(np.max(np.abs(values))) if values.size else 0.0
    if _COUNT_NAME.search(name):
        return 1.0, max(64.0, math.ceil(peak * 2))
    if integer:
        return min(0.0, float(values.min(initial=0))), max(10.0, math.ceil(peak * 2))
    if float(values.min(initial=0)) < 0:
        span = max(1.0, peak * 2)
        return -span, span
    return 0.0, max(1.0, _nice(peak * 2))


def _nice(x: float) -> float:
    """The next 1, 2 or 5 times a power of ten at or above x."""
    if x <= 0:
        return 1.0
    p = 10 ** math.floor(math.log10(x))
    for m in (1, 2, 5, 10):
        if m * p >= x:
            return float(m * p)
    return float(10 * p)


def control_for(name: str, glsl_type: str, base: str, components: int, value: Any,
                comment: str) -> Control | None:  # fmt: skip
    """The control of one uniform, or None for what a page cannot edit (matrices, samplers)."""
    if base in ("sampler", "image") or components > 4:
        return None
    if base == "bool":
        if components != 1:
            return None
        return Control(name, "toggle", glsl_type, 1, 0, 1, 1, bool(np.asarray(value).ravel()[0]),
                       False, False)  # fmt: skip
    integer = base in ("int", "uint")
    values = np.asarray(value, dtype=np.float64).ravel()[:components]
    # a default of NaN or infinity (1e38 * 1e38 in the shader) starts the slider at 0, and a
    # huge one is clamped: a range must be finite to be drawn
    values = np.clip(np.where(np.isfinite(values), values, 0.0), -1e30, 1e30)
    if values.size < components:
        values = np.pad(values, (0, components - values.size))
    stated = parse_range(comment)
    colour = (
        components in (3, 4)
        and not integer
        and (_COLOUR_WORD.search(comment) or (_COLOUR_NAME.search(name) and not stated))
    )
    if colour:
        return Control(name, "color", glsl_type, components, 0, 1, 1 / 255,
                       [float(v) for v in values], False, bool(_COLOUR_WORD.search(comment)))  # fmt: skip
    if stated:
        lo, hi, step = stated
        annotated = True
    else:
        lo, hi = _default_range(name, values, integer)
        step, annotated = None, False
    if base == "uint":
        lo = max(lo, 0.0)
    if step is None:
        step = 1.0 if integer else _nice((hi - lo) / 1000)
    return Control(name, "slider", glsl_type, components, lo, hi, step,
                   [float(v) for v in values], integer, annotated)  # fmt: skip


def starting_value(c: Control) -> list[float] | bool:
    """A value for a uniform nobody set, so the first frame shows something: a light grey for
    colours, 1 (within the range) for numbers, off for toggles."""
    if c.kind == "toggle":
        return False
    if c.kind == "color":
        return [0.8, 0.8, 0.8, 1.0][: c.components]
    one = min(max(1.0, c.minimum), c.maximum)
    return [one] * c.components
