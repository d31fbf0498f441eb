"""Typed argument values, parsed once and rejected with a clear message."""

from __future__ import annotations

import argparse
import re


def size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a size; write WIDTHxHEIGHT, e.g. 512x512"
        )
    w, h = int(m.group(1)), int(m.group(2))
    if w > 16384 or h > 16384:
        raise argparse.ArgumentTypeError(f"{text!r}: at most 16384 on a side")
    return w, h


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


def assignment(text: str) -> tuple[str, float | int | list[float | int]]:
    """NAME=VALUE with VALUE a number, 'true'/'false', or a comma list (vectors, matrices)."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not re.fullmatch(r"[A-Za-z_][\w.\[\]]*", name) or not value.strip():
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME=VALUE, e.g. --set radius=1.5 or --set color=1,0,0"
        )
    parts = [p for p in re.split(r"[,\s]+", value.strip().strip("()[]")) if p]
    values = [_number(p) for p in parts]
    return name, values[0] if len(values) == 1 else values


def define(text: str) -> tuple[str, str | None]:
    name, sep, value = text.partition("=")
    if not re.fullmatch(r"[A-Za-z_]\w*", name.strip()):
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME or NAME=VALUE, e.g. --define SAMPLES=16"
        )
    return name.strip(), (value if sep else None)


def positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{n}: must be at least 1")
    return n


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
    if len(parts) not in (3, 4):
        raise argparse.ArgumentTypeError(f"{text!r}: write R,G,B or R,G,B,A with values in 0..1")
    return (*parts, 1.0)[:4] if len(parts) == 3 else tuple(parts)  # type: ignore[return-value]


def named_path(text: str) -> tuple[str, str]:
    name, sep, path = text.partition("=")
    if not sep or not re.fullmatch(r"[A-Za-z_]\w*", name.strip()) or not path.strip():
        raise argparse.ArgumentTypeError(
            f"{text!r}: write NAME=PATH, e.g. --texture tex=checker.png"
        )
    return name.strip(), path.strip()


def orbit(text: str) -> tuple[float, float]:
    try:
        az, el = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: write AZIMUTH,ELEVATION in degrees, e.g. 30,20"
        ) from None
    if not -90 <= el <= 90:
        raise argparse.ArgumentTypeError(f"elevation {el:g}: must be within -90..90 degrees")
    return az, el
