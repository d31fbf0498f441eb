"""The live page's GL half, in a process of its own: `watch --serve` keeps the HTTP server in
the process the user started and draws here, so a long frame (a tessellation level of 64 on
20,000 instances, an endless shader loop) never stalls the page, can be stopped at --timeout
by ending this process, and Ctrl-C ends everything at once.

Started as `python -m glslkit.live._renderer` (never re-running the caller's __main__), it
reads (Job, LiveOptions, hold_since, replayed) from stdin (hold_since: the wall-clock time a
frame the last renderer was stopped drawing began, None if none; the first `replayed` commands
are the last good frame's), then commands, and writes messages (length-prefixed pickles) on
stdout:

    ("ready", renderer)                       the context is made, the first load tried
    ("fatal", exit code, message)             the first load was a usage error
    ("note", text)                            a note of a (re)load
    ("busy", commands applied, seconds)       a frame is being drawn
    ("resumed",)                              a file was saved since the stopped frame began
    ("state", state, frame or None, applied)  the state after a frame (and its pictures)
"""

from __future__ import annotations

import contextlib
import os
import signal
import time
from typing import Any

from ..errors import GlslkitError
from ..gpu import Context
from ..worker import _die_with_parent, _receive, _send
from ._session import LiveOptions, LiveSession


def _pump(inp: Any, commands: list[dict[str, Any]], wait: float) -> bool:
    """Read the commands that arrived within `wait` seconds into `commands`; False at EOF."""
    import selectors

    with selectors.DefaultSelector() as sel:
        sel.register(inp, selectors.EVENT_READ)
        deadline = time.monotonic() + wait
        while True:
            left = max(0.0, deadline - time.monotonic())
            if not sel.select(left if not commands else 0):
                return True
            try:
                kind, command = _receive(inp)
            except EOFError:
                return False
            if kind == "command":
                commands.append(command)


def _saved_since(session: LiveSession, since: float) -> bool:
    """Whether a file the session reads was modified after `since` (time.time() seconds)."""
    for path in session.files():
        with contextlib.suppress(OSError):
            if path.stat().st_mtime > since:
                return True
    return False


def main() -> None:
    inp = os.fdopen(os.dup(0), "rb", buffering=0)  # unbuffered: select() sees what is there
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # a stray print goes to the terminal, not into the messages
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the server process decides
    _die_with_parent()
    job, options, hold_since, replayed = _receive(inp)
    assert isinstance(options, LiveOptions)
    try:
        gpu = Context(device=job.device)
    except GlslkitError as exc:
        _send(out, ("fatal", exc.exit_code, exc.format("glslkit watch")))
        return
    with gpu:
        session = LiveSession(gpu, job, on_note=lambda text: _send(out, ("note", text)))
        try:
            session.poll()  # the first load: a usage error ends here, a shader error is shown
        except GlslkitError as exc:
            _send(out, ("fatal", exc.exit_code, exc.format("glslkit watch")))
            return
        _send(out, ("ready", gpu.caps.renderer))
        # hold: the last renderer was stopped drawing this; draw once a file was saved after
        # that frame began (perhaps the fix, read by the load above), or a new command comes
        hold = hold_since is not None and not _saved_since(session, hold_since)
        if hold_since is not None and not hold:
            _send(out, ("resumed",))  # saved since: the stop is old news once this draws
        applied = 0
        published = -1
        commands: list[dict[str, Any]] = []
        while True:
            wait = 1.0 / job.draw.fps if session.view.playing else options.interval
            if not _pump(inp, commands, wait):
                break
            for command in commands:
                session.apply(command)
                applied += 1
                if applied > replayed:  # the replayed commands are the last good frame's
                    hold = False
            commands.clear()
            with contextlib.suppress(OSError):
                if session.poll():
                    hold = False
            if hold:  # the last renderer was stopped drawing this: wait for a save or a change
                if session.version != published:
                    _send(out, ("state", session.state(), None, applied))
                    published = session.version
                continue
            if session.dirty or session.view.playing or session.version != published:
                frame = None
                if session.dirty or session.view.playing:
                    _send(out, ("busy", applied, time.monotonic()))
                    before = session.frame.id if session.frame is not None else 0
                    frame = session.render()
                    if frame is not None and frame.id == before:
                        frame = None  # the draw failed: the state carries its error
                _send(out, ("state", session.state(), frame, applied))
                published = session.version
        session.close()


if __name__ == "__main__":
    main()
