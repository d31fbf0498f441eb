"""Words for counts, shared by every front end's messages."""

from __future__ import annotations

_PLURALS = {"vertex": "vertices", "index": "indices", "pass": "passes"}


def plural(n: int, word: str) -> str:
    """'1 primitive', '2 primitives', '3 vertices', '1,024 fragments' (thousands grouped)."""
    return f"{n:,} {word}" if n == 1 else f"{n:,} {_PLURALS.get(word, word + 's')}"
