"""The GL spec's tessellation primitive counts (GL 4.5 section 11.2.2), as an independent reference."""

from __future__ import annotations

import math


def effective_level(level: float, spacing: str) -> int:
    """The integer segment count a level gives under a spacing (after clamping to >= 1)."""
    level = max(level, 1.0)
    n = math.ceil(level)
    if spacing == "fractional_odd":
        return n if n % 2 else n + 1
    if spacing == "fractional_even":
        return n if n % 2 == 0 else n + 1
    return n


def triangles(inner: float, outer: float, spacing: str) -> int:
    """Triangles for one triangle patch with all three outer levels equal."""
    o = effective_level(outer, spacing)
    i_raw = inner
    if i_raw <= 1 and o == 1 and spacing != "fractional_even":
        return 1
    # inner 1 with an outer > 1 tessellates as 1 + epsilon, i.e. the next allowed count
    i = effective_level(
        max(i_raw, 1.0 + 1e-6) if o > 1 or spacing == "fractional_even" else i_raw, spacing
    )
    if i == 1:
        return 1
    total = 3 * o + 3 * (i - 2)  # the outer ring: outer edges against the first inner ring
    n = i - 2
    while n >= 2:
        total += 6 * n - 6  # between a ring of n segments per edge and the next of n - 2
        n -= 2
    return total + (1 if n == 1 else 0)


def quads(inner: float, outer: float, spacing: str) -> int:
    """Triangles for one quad patch with both inner and all four outer levels equal."""
    o = effective_level(outer, spacing)
    if inner <= 1 and o == 1 and spacing != "fractional_even":
        return 2
    i = effective_level(
        max(inner, 1.0 + 1e-6) if o > 1 or spacing == "fractional_even" else inner, spacing
    )
    if i == 1:
        return 2
    return 2 * (i - 2) ** 2 + 4 * (o + i - 2)


def isolines(lines: float, segments: float, spacing: str) -> int:
    """Line segments: outer[0] lines (always integer spacing), outer[1] segments each."""
    return effective_level(lines, "equal") * effective_level(segments, spacing)
