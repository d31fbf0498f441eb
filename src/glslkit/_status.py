"""What a worker process tells the process that supervises it (glslkit.worker.isolate): a
line of text a status, through a pipe the supervisor made. Below every layer, so that the
output files (images.Outputs) can say when they are being put in place."""

from __future__ import annotations

import contextlib
import os

STATUS_FD: list[int | None] = [None]  # the pipe's write end, in a worker; None elsewhere

# Outputs.commit() says these around its renames: a deadline that falls while the outputs are
# being renamed (or after) waits for the worker, and no message says "nothing changed" of
# outputs that did change
COMMITTING = "renaming the outputs into place"
COMMITTED = "outputs in place"
INTERRUPTED = "got SIGINT"  # the worker's own word that a Ctrl-C reached it


def status(text: str) -> None:
    """Tell a supervising parent what the worker is doing (shown if it times out); nothing
    where no parent supervises."""
    fd = STATUS_FD[0]
    if fd is None:
        return
    with contextlib.suppress(OSError):
        os.write(fd, (text.replace("\n", " ")[:200] + "\n").encode())
