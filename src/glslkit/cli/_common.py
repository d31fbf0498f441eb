"""Shared by the verbs: a progress bar for long work on a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any


class progress:
    """A rich progress bar for long renders on a terminal; silent otherwise."""

    def __init__(self, total: int, label: str):
        self.total, self.label = total, label
        self.bar: Any = None

    def __enter__(self) -> Callable[[], None]:
        from ._build import QUIET

        if self.total > 1 and sys.stderr.isatty() and not QUIET["on"]:
            from rich.progress import Progress

            self.bar = Progress(transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=self.total)
        return self.advance

    def advance(self) -> None:
        if self.bar is not None:
            self.bar.advance(self.task)

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.stop()
