"""Uniform values checked and written: a fast path for plain numbers, numpy for the rest;
the value a uniform of each GLSL type takes (shape, kind, range) and the message when it is
wrong."""

from __future__ import annotations

import functools
import math
import struct
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from .._words import plural
from ..errors import UniformError

if TYPE_CHECKING:
    from ._program import UniformInfo

_LIMITS = {
    "float": (-3.4028234663852886e38, 3.4028234663852886e38),
    "int": (-(2**31), 2**31 - 1),
    "uint": (0, 2**32 - 1),
    "bool": (0, 1),
}


def _value_setter(uniform: Any, info: UniformInfo, declared: int | None) -> Callable[[Any], None]:
    """A checked writer for one uniform: a fast path for plain numbers, numpy for the rest."""
    t = info.type
    scalar = t.components == 1 and info.array_length == 1 and not declared
    lo, hi = _LIMITS.get(t.base, (None, None))
    if scalar and t.base in ("float", "int", "uint", "bool"):
        integer = t.base != "float"
        # moderngl's own uniform writer, past the Python property that re-derives the format
        pack = struct.Struct({"float": "f", "int": "i", "uint": "I", "bool": "i"}[t.base]).pack
        write = functools.partial(uniform.ctx._write_uniform, uniform.program_obj, uniform.location,
                                  uniform.gl_type, 1, uniform.element_size)  # fmt: skip

        def set_scalar(value: Any) -> None:
            kind = type(value)
            if kind is float and not integer and lo <= value <= hi:  # the hot path
                write(pack(value))
                return
            if kind in (float, int):
                v = value
            elif (
                isinstance(value, np.generic) and value.size == 1 and not isinstance(value, np.str_)
            ):
                v = value.item()
            else:
                uniform.write(coerce(info, value, declared).tobytes())
                return
            if integer:
                if isinstance(v, float) and not v.is_integer():
                    raise UniformError(f"uniform '{info.name}' is {t.name}; got non-integer {v!r}")
                if not lo <= v <= hi:
                    raise UniformError(
                        f"uniform '{info.name}' is {t.name}; {v!r} is outside {lo}..{hi}"
                    )
                write(pack(int(v)))
            else:
                if not math.isnan(v) and not lo <= v <= hi:
                    raise UniformError(
                        f"uniform '{info.name}' is {t.name}; {v!r} overflows a 32-bit float"
                    )
                write(pack(float(v)))

        return set_scalar

    def set_array(value: Any) -> None:
        uniform.write(coerce(info, value, declared).tobytes())

    return set_array


_DTYPES = {
    "float": np.float32,
    "double": np.float64,
    "int": np.int32,
    "uint": np.uint32,
    "bool": np.int32,
}


def coerce(info: UniformInfo, value: Any, declared_length: int | None = None) -> np.ndarray:
    """A user value as the flat, column-major array the uniform takes, or a UniformError."""
    t = info.type
    label = f"uniform '{info.name}' is {t.name}" + (
        f"[{declared_length or info.array_length}]"
        if info.array_length > 1 or declared_length
        else ""
    )
    if isinstance(value, str | bytes) or value is None:
        raise UniformError(f"{label}; cannot set it to {_short(value)} ({type(value).__name__})")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError):
        raise UniformError(f"{label}; cannot read {_short(value)} as numbers") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise UniformError(f"{label}; cannot set it to {_short(value)}")
    per = t.components
    count = info.array_length
    if t.is_matrix and arr.ndim >= 2 and arr.shape[-2:] == (t.rows, t.columns):
        arr = np.swapaxes(arr, -1, -2)  # math convention (rows, columns) -> column-major
    flat = arr.reshape(-1)
    lengths = {per * count}
    if declared_length:
        lengths.add(per * declared_length)
    if flat.size not in lengths:
        want = " or ".join(str(n) for n in sorted(lengths))
        shape = f"a {t.rows}x{t.columns} matrix" if t.is_matrix else plural(per, "component")
        got = plural(flat.size, "value")
        hint = "; write them comma-separated (1,0,0)" if flat.size == 1 and per > 1 else ""
        raise UniformError(f"{label} ({shape}); got {got} ({_short(value)}), expected {want}{hint}")
    flat = flat[: per * count]
    lo, hi = _LIMITS.get(t.base, (None, None))
    if t.base in ("int", "uint", "bool"):
        if np.issubdtype(flat.dtype, np.floating) and not np.all(np.mod(flat, 1) == 0):
            raise UniformError(f"{label}; got non-integer {_short(value)}")
        if np.any(flat < lo) or np.any(flat > hi):
            raise UniformError(f"{label}; a value of {_short(value)} is outside {lo}..{hi}")
    elif t.base == "float" and np.issubdtype(flat.dtype, np.number):
        finite = flat[np.isfinite(flat)] if np.issubdtype(flat.dtype, np.floating) else flat
        if finite.size and np.max(np.abs(finite.astype(np.float64))) > hi:
            raise UniformError(f"{label}; {_short(value)} overflows a 32-bit float")
    return flat.astype(_DTYPES.get(t.base, np.float32))


def _short(value: Any) -> str:
    if isinstance(value, np.ndarray) and value.size > 8:
        return f"(an array of shape {value.shape}, {value.dtype})"
    text = repr(value)
    return text if len(text) < 60 else text[:57] + "..."
