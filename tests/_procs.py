"""Processes by what they inherited: a test tags a run's environment, then finds what it left."""

from __future__ import annotations

import os


def tagged(tag: str, command: bytes = b"") -> list[int]:
    """Live (not zombie) processes whose environment carries `tag` and whose command line
    holds `command`: every process a run started inherits its environment."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/environ", "rb") as f:
                env = f.read()
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                cmd = f.read()
            with open(f"/proc/{entry}/stat") as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if tag.encode() in env and command in cmd and state != "Z":
            out.append(int(entry))
    return out
