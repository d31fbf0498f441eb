"""Effects in Jupyter: the picture, a slider per uniform, errors mapped to the file.

    import glslkit.notebook as gkn
    v = gkn.view("examples/icosphere.glsl", size=320)   # shows itself as the cell's output
    v.set("innerTess", 6)                               # as moving its slider does
    v.reload()                                          # after an edit (the Reload button)

The view draws through the same `LiveSession` as `glslkit watch`: controls come from the
uniforms (ranges from `// [lo, hi]` comments), a failed reload keeps the last good picture and
shows the mapped error under it. It needs ipywidgets (`pip install ipywidgets`); the objects
themselves (Target, Texture, Frame, Pipeline, Capture) show as pictures without it.
"""

from __future__ import annotations

import os
from typing import Any

from ._words import plural
from .errors import InputError, MissingDependency
from .gpu import Context
from .images import png_bytes
from .live import LiveSession
from .scene import Job

__all__ = ["EffectView", "view"]


def _widgets() -> Any:
    try:
        import ipywidgets
    except ImportError:
        raise MissingDependency(
            "the notebook view needs ipywidgets: pip install 'glslkit[notebook]' (or pip install ipywidgets)"
        ) from None
    return ipywidgets


class EffectView:
    """One effect (or pipeline file) drawn in a notebook, with a control per uniform.

    `widget` is the ipywidgets box (picture, controls, Reload, the error); the view shows
    itself when it is a cell's value. Values are set as on the live page: a slider's value
    is the uniform's (degrees are degrees, a colour is RGB 0..1). A context made here is
    released by close(). An effect that never loads is an InputError with the mapped errors
    (UsageError for a missing file); after that a bad reload is shown, not raised."""

    def __init__(self, effect: str | os.PathLike[str], *, gpu: Context | None = None,
                 size: int | tuple[int, int] = 256, **flags: Any):  # fmt: skip
        w = _widgets()
        self._own = gpu is None
        self.gpu = gpu if gpu is not None else Context()
        side = (size, size) if isinstance(size, int) else tuple(size)
        self._closed = False
        self._quiet = False  # a slider moved by set(), not by a person
        try:
            self.session = LiveSession(self.gpu, Job.make(str(effect), size=side, **flags))
            self.session.poll()
            if self.session.program is None and self.session.error:  # it never loaded
                self.session.close()
                raise InputError(self.session.error["text"])
        except BaseException:
            if self._own:
                self.gpu.release()
            raise
        self.image = w.Image(format="png")
        self.error = w.HTML()
        self.info = w.HTML()
        reload = w.Button(description="Reload", tooltip="read the files again")
        reload.on_click(lambda _b: self.reload())
        self.controls: dict[str, Any] = {}
        for c in self.session.state()["controls"]:
            control = self._control(w, c)
            if control is not None:
                self.controls[c["name"]] = control
        self.widget = w.VBox([self.image, self.info, self.error, *self.controls.values(), reload])
        self.refresh()

    def _control(self, w: Any, c: dict[str, Any]) -> Any:
        name, value = c["name"], c["value"]
        if c["kind"] == "toggle":
            box = w.Checkbox(value=bool(value), description=name)
        elif c["components"] == 1:
            cls = w.IntSlider if c["integer"] else w.FloatSlider
            box = cls(value=value[0], min=c["minimum"], max=c["maximum"], step=c["step"],
                      description=name, continuous_update=False)  # fmt: skip
        else:  # a vector: one slider per component
            cls = w.IntSlider if c["integer"] else w.FloatSlider
            parts = [cls(value=v, min=c["minimum"], max=c["maximum"], step=c["step"],
                         description=f"{name}.{'xyzw'[i]}", continuous_update=False)
                     for i, v in enumerate(value)]  # fmt: skip
            box = w.HBox(parts)
            for p in parts:
                p.observe(lambda _ch, n=name, ps=parts: self._moved(n, [q.value for q in ps]),
                          "value")  # fmt: skip
            return box
        box.observe(lambda ch, n=name: self._moved(n, ch["new"]), "value")
        return box

    def _moved(self, name: str, value: Any) -> None:
        if not self._quiet:
            self.set(name, value)

    def set(self, name: str, value: Any) -> None:
        """Set uniform `name` (a number, bool or list of numbers) and draw again; its slider
        follows. InputError after close()."""
        self._alive()
        self.session.apply({"op": "set", "name": name, "value": value})
        box = self.controls.get(name)
        if box is not None and self.session.message is None:
            self._quiet = True
            try:
                parts = list(getattr(box, "children", ())) or [box]
                values = value if isinstance(value, list | tuple) else [value]
                for part, v in zip(parts, values, strict=False):
                    part.value = v
            finally:
                self._quiet = False
        self.refresh()

    def _alive(self) -> None:
        if self._closed:
            raise InputError(
                "this notebook view was closed; make another with glslkit.notebook.view"
            )

    def reload(self) -> None:
        """Read the effect's files again (a bad save shows its error, keeping the picture)."""
        self._alive()
        self.session.message = None  # a refused set's message is from before the reload
        self.session.reload()
        self.refresh()

    def refresh(self) -> None:
        """Draw with the current values and show the picture, counts and any error."""
        import html

        frame = self.session.render()
        state = self.session.state()
        if frame is not None:
            name = next(iter(frame.images))
            self.image.value = png_bytes(frame.images[name][..., :3])
            f = state["frame"]
            self.info.value = html.escape(f"{f['width']}x{f['height']}, "
                                          f"{plural(f['primitives'], 'primitive')}, "
                                          f"{state['renderer']}")  # fmt: skip
        err = state["error"]
        message = state.get("message")
        text = err["text"] if err else (message or "")
        self.error.value = f"<pre style='color:#c33'>{html.escape(text)}</pre>" if text else ""

    @property
    def picture(self) -> bytes:
        """The PNG on show."""
        return bytes(self.image.value)

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        return self.widget._repr_mimebundle_(**kwargs)

    def close(self) -> None:
        """Release the session (and the context, when the view made it); safe twice."""
        if self._closed:
            return
        self._closed = True
        self.session.close()
        if self._own:
            self.gpu.release()
        self.widget.close()

    def __enter__(self) -> EffectView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def view(effect: str | os.PathLike[str], **options: Any) -> EffectView:
    """An EffectView of `effect` (see EffectView for the options: gpu, size, and any
    Job.make flag such as mesh, set, define)."""
    return EffectView(effect, **options)
