"""What every GL-backed object shares: an owner, a label, `release()` (safe twice) and `with`."""

from __future__ import annotations

import contextlib
from typing import TYPE_CHECKING, Any

from ..errors import GlslkitError

if TYPE_CHECKING:
    from typing import Self

    from ._context import Context


class ReleasedError(GlslkitError):
    """An object was used after `release()` (or after its context was released)."""


class Resource:
    """A glslkit object that holds GL objects; the context tracks it until it is released.

    Subclasses call `_own(context, label)` once their GL objects exist, and implement
    `_free()` to release them; nothing relies on `__del__` (the context may not be current).
    """

    kind = "Resource"
    context: Context
    _key: int | None = None
    _released = False

    def _own(self, context: Context, label: str, *, cache: bool = False) -> None:
        """Register with the context; `cache` objects (GPU-resident meshes) are the context's
        own and not counted as a user's leak."""
        self.context = context
        self.label = label
        self._key = context._track(self.kind, label, self, cache)

    def _free(self) -> None:  # pragma: no cover - every subclass has its own
        raise NotImplementedError

    def _alive(self) -> None:
        """Raise a clear error when used after release."""
        if self._released:
            raise ReleasedError(
                f"{self.kind} '{getattr(self, 'label', '?')}' was released; create a new one"
            )
        ctx = getattr(self, "context", None)
        if ctx is not None and ctx.mgl is None:
            raise ReleasedError(
                f"{self.kind} '{getattr(self, 'label', '?')}' belongs to a released Context"
            )

    @property
    def released(self) -> bool:
        """Whether release() has run (on this object, or on all of its context's); a released
        object raises ReleasedError when used."""
        return self._released

    def release(self) -> None:
        """Free the GL objects now; safe to call twice."""
        if self._released:
            return
        self._released = True
        ctx = getattr(self, "context", None)
        if ctx is not None and ctx.mgl is not None:
            ctx._activate()
            self._free()
        if ctx is not None and self._key is not None:
            ctx._untrack(self._key)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def __repr__(self) -> str:
        state = " (released)" if self._released else ""
        return f"<{self.kind} {getattr(self, 'label', '')}{state}>"


def release_all(*objects: Any) -> None:
    """Release what a constructor made before a later step failed (exception-safe builds)."""
    for obj in objects:
        if obj is None:
            continue
        with contextlib.suppress(Exception):  # cleanup must not hide the original error
            obj.release()
