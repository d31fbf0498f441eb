"""Typed argument values, parsed once and rejected with a clear message (exit 2)."""

from __future__ import annotations

import argparse
import math
import re

import numpy as np

from ..geometry._conventions import ROLES
from ..gpu import BLENDS, DEPTH_FUNCTIONS, FORMATS, GL_INT_MAX
from ..source import STAGE_WORDS

MAX_SIDE = 1 << 15


def size(text: str) -> tuple[int, int]:
    """WIDTHxHEIGHT, or N for a square."""
    m = re.fullmatch(r"\s*(\d+)\s*(?:[xX]\s*(\d+))?\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a size; write WIDTHxHEIGHT (e.g. 512x512) or N for a square"
        )
    w = int(m.group(1))
    h = int(m.group(2)) if m.group(2) else w
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: both sides must be at least 1")
    if w > MAX_SIDE or h > MAX_SIDE:
        raise argparse.ArgumentTypeError(f"{text!r}: at most {MAX_SIDE} on a side")
    return w, h


def side(text: str) -> int:
    """N, or NxN: one side of a square (no cap here: what fits is checked against memory)."""
    m = re.fullmatch(r"\s*(\d+)\s*(?:[xX]\s*(\d+))?\s*", text)
    if not m or int(m.group(1)) < 1 or (m.group(2) and m.group(2) != m.group(1)):
        raise argparse.ArgumentTypeError(f"{text!r}: this takes a square side, N or NxN")
    return int(m.group(1))


def _number(text: str) -> float | int:
    t = text.strip().lower()
    if t in ("true", "on", "yes"):
        return 1
    if t in ("false", "off", "no"):
        return 0
    try:
        return int(t, 0)
    except ValueError:
        pass
    try:
        return float(t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text.strip()!r} is not a number") from None


_NAME = re.compile(r"[A-Za-z_]\w*(\[\d+\])?(\.[A-Za-z_]\w*(\[\d+\])*)*")


def assignment(text: str) -> tuple[str, float | int | list[float | int] | str]:
    """NAME=VALUE with VALUE a number, 'true'/'false', or a comma list (vectors, matrices);
    NAME may be Block.member or block[1].member.  A VALUE ending in .npy or .json is returned
    as the path, read where the value is set (arrays and structs)."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not _NAME.fullmatch(name) or not value.strip():
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME=VALUE, e.g. --set radius=1.5, --set color=1,0,0, "
            "--set Transform.MVP=..., or NAME=FILE.npy / FILE.json for arrays and structs"
        )
    if value.strip().lower().endswith((".npy", ".json")):
        return name, value.strip()  # a file: read where the value is set (scene.apply_inputs)
    parts = [p for p in re.split(r"[,\s]+", value.strip().strip("()[]")) if p]
    values = [_number(p) for p in parts]
    return name, values[0] if len(values) == 1 else values


def define(text: str) -> tuple[str, str | None]:
    name, sep, value = text.partition("=")
    if not re.fullmatch(r"[A-Za-z_]\w*", name.strip()):
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME or NAME=VALUE, e.g. --define SAMPLES=16"
        )
    if sep and (not value.isprintable() or not value.isascii()):
        raise argparse.ArgumentTypeError(f"{text!r}: a macro value is printable ASCII on one line")
    return name.strip(), (value if sep else None)


def _whole(text: str, least: int) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if n < least:
        raise argparse.ArgumentTypeError(
            f"{n}: must be {'at least 1' if least == 1 else '0 or more'}"
        )
    if n > GL_INT_MAX:  # every count reaches GL as a 32-bit GLint/GLsizei: it would wrap
        raise argparse.ArgumentTypeError(f"{n}: at most {GL_INT_MAX} (2^31 - 1, GL's counts)")
    return n


def positive(text: str) -> int:
    """A whole number, 1 or more."""
    return _whole(text, 1)


def count(text: str) -> int:
    """A whole number, 0 or more."""
    return _whole(text, 0)


def samples(text: str) -> int:
    n = count(text)
    if n and n & (n - 1):
        raise argparse.ArgumentTypeError(
            f"{n} samples: use 0 (off) or a power of two (2, 4, 8, 16)"
        )
    return n


def fps(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of frames per second") from None
    if not math.isfinite(v) or not 0.1 <= v <= 1000:
        raise argparse.ArgumentTypeError(f"{text!r}: frames per second must be within 0.1..1000")
    return v


def _seconds(text: str, why: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r}: give a finite number of seconds")
    if v < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: {why}")
    return v


def seconds(text: str) -> float:
    """A time limit in seconds, 0 or more (0: none)."""
    return _seconds(text, "seconds must be 0 or more (0: no limit)")


def clock(text: str) -> float:
    """Seconds on a shader's clock: any finite number, 0 or more."""
    return _seconds(text, "the clock starts at 0 seconds or later")


def device(text: str) -> str:
    t = text.strip().lower()
    if t in ("auto", "llvmpipe", "software", "cpu", "nvidia", "gpu", "hardware") or t.isdigit():
        return t
    raise argparse.ArgumentTypeError(
        f"{text!r}: use auto, llvmpipe, nvidia, gpu or an EGL device index"
    )


def color(text: str) -> tuple[float, float, float, float]:
    try:
        parts = [float(p) for p in text.replace(" ", "").split(",") if p]
    except ValueError:
        parts = []
    if len(parts) not in (3, 4) or not all(math.isfinite(p) for p in parts):
        raise argparse.ArgumentTypeError(f"{text!r}: write R,G,B or R,G,B,A with values in 0..1")
    return (*parts, 1.0)[:4] if len(parts) == 3 else tuple(parts)  # type: ignore[return-value]


def named_path(
    text: str, example: str = "--texture tex=checker.png", indexed: bool = False
) -> tuple[str, str]:
    """NAME=PATH (NAME[i]: an element of a sampler array); with `indexed`, NAME may name an
    element of a block instance array (`B[1]`) and a member path."""
    name, sep, path = text.partition("=")
    form = r"[A-Za-z_]\w*(?:\[\d+\]|\.\w+)*" if indexed else r"[A-Za-z_][\w.]*(?:\[\d+\])?"
    if not sep or not re.fullmatch(form, name.strip()) or not path.strip():
        raise argparse.ArgumentTypeError(f"{text!r}: write NAME=PATH, e.g. {example}")
    return name.strip(), path.strip()


def channel(text: str) -> tuple[str, str]:
    """N=PATH with N in 0..3 (--channel 0=noise.png)."""
    n, sep, path = text.partition("=")
    if not sep or n.strip() not in ("0", "1", "2", "3") or not path.strip():
        raise argparse.ArgumentTypeError(
            f"{text!r}: write N=IMAGE with N 0..3, e.g. --channel 0=noise.png"
        )
    return n.strip(), path.strip()


def file_stage(text: str) -> tuple[str, str]:
    """FILE=STAGE or FILE:STAGE (--stage shader.glsl=tesc)."""

    for sep in ("=", ":"):
        path, found, word = text.rpartition(sep)
        if found and word.strip().lower() in STAGE_WORDS:
            return path.strip(), word.strip().lower()
    raise argparse.ArgumentTypeError(
        f"{text!r}: write FILE=STAGE with STAGE one of vert, tesc, tese, geom, frag, comp"
    )


def section(text: str) -> tuple[str, str]:
    """STAGE=SECTION (--section TessEval=FlatTessEval)."""
    stage, sep, name = text.partition("=")
    if not sep or not stage.strip() or not re.fullmatch(r"[A-Za-z][\w.]*", name.strip()):
        raise argparse.ArgumentTypeError(
            f"{text!r}: write STAGE=SECTION, e.g. --section TessEval=FlatTessEval"
        )
    return stage.strip(), name.strip()


def binding(text: str) -> tuple[str, str]:
    """NAME=ROLE (--bind u_world=model)."""

    name, sep, role = text.partition("=")
    role = role.strip().lower()
    if not sep or not _NAME.fullmatch(name.strip()) or role not in ROLES:
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME=ROLE with ROLE one of {', '.join(ROLES)}"
        )
    return name.strip(), role


def attribute(text: str) -> tuple[str, str, int]:
    """NAME=FILE.npy[:DIVISOR]."""
    name, sep, rest = text.partition("=")
    path, colon, div = rest.rpartition(":")
    if not colon or not div.strip().isdigit():
        path, div = rest, "0"
    if not sep or not re.fullmatch(r"[A-Za-z_]\w*", name.strip()) or not path.strip():
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME=FILE.npy or NAME=FILE.npy:1 (per instance)"
        )
    return name.strip(), path.strip(), int(div)


def output_spec(text: str) -> tuple[str, str]:
    """NAME=PATH for --out (a fragment output, a storage block, an image)."""
    return named_path(text, "--out fragColor=colour.npy or --out Data=result.npy", indexed=True)


def buffer_spec(text: str) -> tuple[str, str]:
    """NAME=FILE.npy or NAME=BYTES (an SSBO's initial contents or size)."""
    from ..scene._job import bad_byte_count

    name, spec = named_path(text, "--buffer Data=values.npy or --buffer Data=1024", indexed=True)
    if bad_byte_count(spec):
        raise argparse.ArgumentTypeError(f"{text!r}: BYTES is a whole number of bytes (--buffer "
                                         f"{name}=1024), or give a .npy file")  # fmt: skip
    return name, spec


def image_spec(text: str) -> tuple[str, tuple[int, ...], str]:
    """NAME=SIZE:FORMAT (--image dst=512x512:rgba32f; WxHxD for image3D/image2DArray, N for an
    imageBuffer or a square image2D; NAME[i] for an element of an array of images)."""

    name, sep, rest = text.partition("=")
    dims, colon, fmt = rest.partition(":")
    fmt = fmt.strip() or "rgba32f"
    parts = dims.strip().lower().split("x")
    if (not sep or not re.fullmatch(r"[A-Za-z_]\w*(\[\d+\])?", name.strip()) or fmt not in FORMATS
            or not 1 <= len(parts) <= 3 or not all(p.isdigit() and int(p) > 0 for p in parts)):  # fmt: skip
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME=WxH:FORMAT (WxHxD for image3D and image2DArray, N for an "
            f"imageBuffer) with FORMAT one of {', '.join(FORMATS)}"
        )
    numbers = tuple(int(p) for p in parts)
    if math.prod(numbers) > 1 << 28:
        raise argparse.ArgumentTypeError(
            f"{text!r}: {math.prod(numbers)} texels is more than glslkit makes"
        )
    return name.strip(), numbers, fmt


def dtype(text: str) -> str:
    """A numeric numpy dtype name (float32, uint32, int16, ...)."""

    try:
        dt = np.dtype(text.strip())
    except TypeError:
        dt = None
    if dt is None or dt.kind not in "biuf" or not re.fullmatch(r"[a-z]+\d*", text.strip()):
        raise argparse.ArgumentTypeError(
            f"{text!r}: a numeric dtype such as float32, float64, int32, uint32, uint8"
        )
    return dt.name


def groups(text: str) -> tuple[int, int, int]:
    parts = [p for p in re.split(r"[,x\s]+", text.strip()) if p]
    try:
        values = [int(p) for p in parts]
    except ValueError:
        values = []
    if not 1 <= len(values) <= 3 or min(values) < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: write X[,Y[,Z]] work groups, each at least 1")
    return (*values, 1, 1)[:3]  # type: ignore[return-value]


def orbit(text: str) -> tuple[float, float]:
    try:
        az, el = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: write AZIMUTH,ELEVATION in degrees, e.g. 30,20"
        ) from None
    if not (math.isfinite(az) and math.isfinite(el)):
        raise argparse.ArgumentTypeError(f"{text!r}: angles must be finite numbers")
    if not -90 <= el <= 90:
        raise argparse.ArgumentTypeError(f"elevation {el:g}: must be within -90..90 degrees")
    return az, el


def radius(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"{text!r}: the radius must be a positive number")
    return v


def up(text: str) -> tuple[float, float, float]:
    t = text.strip().lower()
    axes = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
            "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0)}  # fmt: skip
    if t in axes:
        return axes[t]
    try:
        v = tuple(float(p) for p in t.split(","))
    except ValueError:
        v = ()
    if len(v) != 3 or not all(math.isfinite(c) for c in v) or not any(v):
        raise argparse.ArgumentTypeError(f"{text!r}: write x, y, z, -z ... or a vector X,Y,Z")
    big = max(abs(c) for c in v)  # scaled first: 1e-300 would underflow when squared
    n = math.hypot(*(c / big for c in v))
    return (v[0] / big / n, v[1] / big / n, v[2] / big / n)


def sweep(text: str) -> tuple[str, list[float]]:
    """NAME=A..B[:STEP] or NAME=v1,v2,v3."""
    name, sep, spec = text.partition("=")
    if not sep or not _NAME.fullmatch(name.strip()):
        raise argparse.ArgumentTypeError(f"{text!r}: write NAME=A..B[:STEP] or NAME=V1,V2,...")
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*\.\.\s*([-+0-9.eE]+)\s*(?::\s*([-+0-9.eE]+))?\s*", spec)
    try:
        if m:
            a, b = float(m.group(1)), float(m.group(2))
            step = float(m.group(3)) if m.group(3) else 1.0
            if step <= 0 or not all(map(math.isfinite, (a, b, step))):
                raise ValueError
            n = int(math.floor((b - a) / step + 1e-9)) + 1
            if n > 10_000:  # a run holds at most 10,000 points (cli/_batch.py MAX_POINTS)
                raise argparse.ArgumentTypeError(
                    f"{text!r}: {n:,} values; a sweep holds at most 10,000 points: narrow the "
                    "range or take a larger :STEP"
                )
            if n < 1:
                raise ValueError
            values = [a + i * step for i in range(n)]
        else:
            words = spec.split(",")
            if words and not words[-1].strip():
                words.pop()  # a trailing comma
            values = [float(v) for v in words]  # an empty value between commas: refused
            if not values or not all(map(math.isfinite, values)):
                raise ValueError
            twice = next((v for i, v in enumerate(values) if v in values[:i]), None)
            if twice is not None:  # two points of one name: a file of each, told apart how?
                raise argparse.ArgumentTypeError(
                    f"{text!r}: {int(twice) if twice.is_integer() else twice} is given twice; "
                    "give each value once (these are points of a scalar; to sweep a vector, "
                    f'list its points in --sweep-list FILE.json: [{{"{name.strip()}": [1, 0, 0]}}, ...])'
                )
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME=A..B[:STEP] (A <= B, STEP > 0) or NAME=V1,V2,..."
        ) from None
    values = [int(v) if float(v).is_integer() else v for v in values]
    return name.strip(), values


def ints(n: int, what: str):
    """N whole numbers >= 0, comma separated (a pixel, an invocation)."""

    def parse(text: str) -> tuple[int, ...]:
        try:
            values = tuple(int(v) for v in text.split(","))
        except ValueError:
            values = ()
        if len(values) != n or min(values) < 0:
            raise argparse.ArgumentTypeError(f"{text!r}: write {what}, whole numbers >= 0")
        return values

    return parse


def depth_test(text: str) -> str:
    """--depth-test: off or a depth function name (gpu.DEPTH_FUNCTIONS)."""
    key = text.strip().lower()
    if key in ("off", "none", *DEPTH_FUNCTIONS):
        return "off" if key == "none" else key
    raise argparse.ArgumentTypeError(f"{text!r}: use off, {', '.join(DEPTH_FUNCTIONS)}")


def on_off(text: str) -> bool:
    key = text.strip().lower()
    if key in ("on", "true", "yes", "1"):
        return True
    if key in ("off", "false", "no", "0"):
        return False
    raise argparse.ArgumentTypeError(f"{text!r}: use on or off")


def blend(text: str) -> str | None:
    """--blend: none or a blend mode (gpu.BLENDS)."""
    key = text.strip().lower()
    if key == "none":
        return None
    if key in BLENDS:
        return key
    raise argparse.ArgumentTypeError(
        f"{text!r}: use none, {', '.join(str(b) for b in BLENDS if b)}"
    )


def point_size(text: str) -> float:
    value = _number(text)
    if not 0 < value <= 1024:
        raise argparse.ArgumentTypeError(f"{text!r}: pixels, more than 0 and at most 1024")
    return float(value)


def patch_order(text: str) -> str:
    key = text.strip().lower().replace(" ", "")
    if key in ("ccw", "rows") or re.fullmatch(r"\d+(,\d+)+", key):
        return key
    raise argparse.ArgumentTypeError(f"{text!r}: use ccw, rows, or a permutation like 0,1,3,2")
