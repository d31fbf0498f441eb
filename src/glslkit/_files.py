"""Reading user files safely: regular files only, with a size limit. No GL.

`glslkit check /dev/zero` must not read until the OOM killer fires, and a FIFO must not
block forever: every file glslkit reads on a user's behalf (effects, includes, meshes,
textures, pattern files) comes through here.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import InputError

MiB = 1024 * 1024
LIMITS = {
    "source": 16 * MiB,  # an effect or include file
    "mesh": 512 * MiB,
    "image": 512 * MiB,
    "pattern": 64 * MiB,
    "array": 2048 * MiB,
    "pipeline": 4 * MiB,
    "points": 16 * MiB,  # a --sweep-list file
}


def _limit(kind: str) -> int:
    env = os.environ.get(f"GLSLKIT_MAX_{kind.upper()}_BYTES")
    if env and env.isdigit():
        return int(env)
    return LIMITS[kind]


def check_regular(path: str | os.PathLike, kind: str, error: type[InputError] = InputError) -> int:
    """The size of `path` if it is a regular file within the limit for `kind`, else an error."""
    display = str(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error("file not found", path=display) from None
    except NotADirectoryError:
        raise error("file not found (a part of the path is not a folder)", path=display) from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror}", path=display) from None
    if stat.S_ISDIR(st.st_mode):
        raise error("is a folder, not a file", path=display)
    if not stat.S_ISREG(st.st_mode):
        what = "a FIFO" if stat.S_ISFIFO(st.st_mode) else "a device or socket"
        raise error(
            f"is {what}, not a regular file; glslkit reads regular files only", path=display
        )
    limit = _limit(kind)
    if st.st_size > limit:
        raise error(
            f"is {st.st_size / MiB:.1f} MiB, over the {limit / MiB:.0f} MiB limit for a {kind} file "
            f"(raise it with GLSLKIT_MAX_{kind.upper()}_BYTES)",
            path=display,
        )
    return st.st_size


def read_bytes(path: str | os.PathLike, kind: str, error: type[InputError] = InputError,
               display: str | None = None) -> bytes:  # fmt: skip
    """The bytes of a regular file, refusing folders, devices, FIFOs and files over the limit."""
    shown = display or str(path)
    try:
        check_regular(path, kind, error)
    except InputError as exc:
        raise error(str(exc).removeprefix(f"{path}: "), path=shown) from None
    limit = _limit(kind)
    try:
        with open(path, "rb") as f:
            data = f.read(limit + 1)  # a file that grew after the stat is still bounded
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror}", path=shown) from None
    if len(data) > limit:
        raise error(f"is over the {limit / MiB:.0f} MiB limit for a {kind} file", path=shown)
    return data


def is_regular(path: str | os.PathLike) -> bool:
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except OSError:
        return False


__all__ = ["LIMITS", "check_regular", "is_regular", "read_bytes"]


def display_path(path: Path) -> str:
    """A path as the user would like to read it: relative to the cwd when inside it."""
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return str(path)
    return rel if not rel.startswith("..") else str(path)
