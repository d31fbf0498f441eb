"""printf and probes on the GPU side: the storage buffer an instrumented effect writes its
records to, and the records read back (source._printf rewrites the text and decodes the words)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..source._printf import BLOCK, CAPACITY, HEADER, SATURATED, DebugTable, Record, decode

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
        """The drop counter stopped counting (over 4e9 calls): `dropped` is a lower bound."""
        return self.dropped >= SATURATED

    def text(self) -> str:
        """The records grouped by where they ran, as `glslkit debug` prints them."""
        lines = []
        last = None
        for r in self.records:
            stage, where = r.stage.replace("_", " "), r.location()
            head = where if where.startswith(stage) else f"{stage} {where}"  # not "vertex vertex 1"
            if head != last:
                lines.append(head)
                last = head
            lines.append(f"  {r.path}:{r.line}: {r.text}")
        seen, again = set(), False
        for r in self.records:
            if r.stage == "fragment":
                key = (r.path, r.line, r.location())
                again = again or key in seen
                seen.add(key)
        if again:  # two triangles over one pixel (a sphere's front and back): say which shows
            lines.append("(a call printed more than once at one pixel: every fragment there runs "
                         "it, hidden ones too, or a loop does; the depth test keeps the nearest)")  # fmt: skip
        if self.dropped:
            many = f"at least {self.dropped:,}" if self.saturated else str(self.dropped)
            lines.append(
                f"({many} more dropped: the cap is {self.cap} records; narrow it with "
                "--pixel/--vertex/--patch/--invocation or raise --cap)"
            )
        return "\n".join(lines)


class DebugBuffer:
    """The storage buffer of an instrumented effect: calls dropped, uvec4s used, two words of
    padding, then room for `cap` of its longest record (`capacity` uvec4s)."""

    def __init__(self, effect: Effect, table: DebugTable, cap: int = DEFAULT_CAP):
        self.effect, self.table, self.cap = effect, table, cap
        longest = max((c.texels for c in table.calls.values()), default=1)
        self.capacity = cap * longest  # uvec4s
        self.buffer = effect.context.buffer(size=4 * (HEADER + 4 * self.capacity))
        self.reset()
        if BLOCK in effect.blocks:
            effect.bind_block(BLOCK, self.buffer)
        if CAPACITY in effect.uniforms:
            effect[CAPACITY] = self.capacity
        for name, everything in (("_gk_pixel", (-1, -1)), ("_gk_vertex", -1),
                                 ("_gk_patch", -1), ("_gk_invocation", (-1, -1, -1))):  # fmt: skip
            if name in effect.uniforms:  # every invocation prints until told otherwise
                effect[name] = everything

    def reset(self) -> None:
        self.buffer.write(np.zeros(HEADER, np.uint32))

    def read(self) -> DebugOutput:
        words = self.buffer.read(np.uint32)
        records, dropped = decode(words[:2], words[HEADER:], self.capacity, self.table)
        self.reset()
        return DebugOutput(records, dropped, self.cap)

    def release(self) -> None:
        self.buffer.release()
