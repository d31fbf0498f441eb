"""Which device a test that times frames runs its subprocess on."""

from __future__ import annotations

import functools

import pytest

import glslkit as gk


@functools.cache
def _llvmpipe() -> str | None:
    """Why llvmpipe cannot be had here, or None when it can."""
    try:
        with gk.Context(device="llvmpipe"):
            return None
    except gk.DriverError as exc:
        return str(exc).splitlines()[0]
    finally:  # whatever the attempt made current, the suite's context is made current again
        gk.Context._current = None


def slow_frames() -> str:
    """The device for a test that needs a frame of seconds: llvmpipe draws a heavily
    tessellated, instanced icosphere in seconds, a GPU in milliseconds. Skips the test where
    llvmpipe is missing (a GPU machine without Mesa)."""
    why = _llvmpipe()
    if why:
        pytest.skip(f"times frames llvmpipe draws in seconds; no llvmpipe here ({why})")
    return "llvmpipe"
