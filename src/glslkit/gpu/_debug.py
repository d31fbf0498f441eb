"""printf and probes on the GPU side: the record buffer an instrumented effect writes, and the
records read back (source._printf rewrites the text and decodes the words)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..source._printf import BLOCK, SATURATED, DebugTable, Record, decode

if TYPE_CHECKING:
    from ._program import Effect

DEFAULT_CAP = 1000


@dataclass(frozen=True)
class DebugOutput:
    """What the calls printed since the last read: records, and how many the cap dropped."""

    records: list[Record]
    dropped: int
    cap: int

    def __iter__(self) -> Iterator[Any]:
        return iter(self.records)

    def __len__(self) -> int:
        return len(self.records)

    @property
    def saturated(self) -> bool:
        """The call counter stopped counting (over 4e9 calls): `dropped` is a lower bound."""
        return self.dropped + len(self.records) >= SATURATED

    def text(self) -> str:
        """The records grouped by where they ran, as `glslkit debug` prints them."""
        lines = []
        last = None
        for r in self.records:
            head = f"{r.stage.replace('_', ' ')} {r.location()}"
            if head != last:
                lines.append(head)
                last = head
            lines.append(f"  {r.path}:{r.line}: {r.text}")
        if self.dropped:
            many = f"at least {self.dropped:,}" if self.saturated else str(self.dropped)
            lines.append(
                f"({many} more dropped: the cap is {self.cap} records; narrow it with "
                "--pixel/--vertex/--patch/--invocation or raise --cap)"
            )
        return "\n".join(lines)


class DebugBuffer:
    """The storage buffer of an instrumented effect: 3 counters, then the record words."""

    def __init__(self, effect: Effect, table: DebugTable, cap: int = DEFAULT_CAP):
        self.effect, self.table, self.cap = effect, table, cap
        longest = max((c.words for c in table.calls.values()), default=1)
        self.capacity = cap * longest
        self.buffer = effect.context.buffer(size=4 * (3 + self.capacity))
        self.reset()
        if BLOCK in effect.blocks:
            effect.bind_block(BLOCK, self.buffer)

    def reset(self) -> None:
        self.buffer.write(np.array([0, 0, self.capacity], np.uint32))

    def read(self) -> DebugOutput:
        records, dropped = decode(self.buffer.read(np.uint32), self.table)
        self.reset()
        return DebugOutput(records, dropped, self.cap)

    def release(self) -> None:
        self.buffer.release()
