"""How much memory a piece of work may take, checked before it is allocated. No GL."""

from __future__ import annotations

from .errors import InputError


def available_host_memory() -> int | None:
    """Bytes the kernel says can be allocated without swapping (MemAvailable), or None."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        return None
    return None


def check_host(nbytes: int, what: str) -> None:
    """Refuse work that needs more host memory than is free, with both figures."""
    free = available_host_memory()
    if free is not None and nbytes > free:
        raise InputError(
            f"{what} needs about {nbytes / 2**30:.1f} GiB of memory; {free / 2**30:.1f} GiB is "
            "free. Use a smaller size"
        )
