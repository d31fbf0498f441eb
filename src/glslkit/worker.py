"""GL work in a worker process that can be stopped: timeouts, Ctrl-C, and a crash that does
not take the caller with it.

OpenGL offers no way to cancel a draw that is running (an endless shader loop, a hundred
million instances): the only sure stop is to end the process that owns the context. So the
CLI forks before it makes any context, the child does the work, and the parent waits with a
deadline; on timeout or Ctrl-C it kills the child and removes the temporary files the child
was writing (finished outputs are only ever renamed into place, so none is half-written).

From Python, `call(fn, ...)` runs a picklable function in a fresh process (spawned, so it
is safe even when this process already holds a context) and returns its result.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import pickle
import select
import selectors
import signal
import struct
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

from ._status import COMMITTED, COMMITTING, INTERRUPTED, STATUS_FD, status
from .errors import GlslkitError, GpuTimeout
from .images import remove_orphans

_PR_SET_PDEATHSIG = 1


def _interrupted(signum: int, frame: object) -> None:
    status(INTERRUPTED)
    raise KeyboardInterrupt


def _die_with_parent() -> None:
    with contextlib.suppress(Exception):
        libc = ctypes.CDLL(None)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


_PR_SET_CHILD_SUBREAPER = 36


def _subreaper(on: bool) -> None:
    """Whether this process adopts its descendants' orphans (Linux) instead of init: a local
    Ray cluster's agents outlive the raylet, and are found as this process's children then."""
    with contextlib.suppress(Exception):
        ctypes.CDLL(None).prctl(_PR_SET_CHILD_SUBREAPER, int(on))


def _children(pid: int) -> set[int]:
    return {p for p, pp in _parents().items() if pp == pid}


def _parents() -> dict[int, int]:
    """pid -> parent pid for every process this user can see."""
    out: dict[int, int] = {}
    try:
        entries = [int(e) for e in os.listdir("/proc") if e.isdigit()]
    except OSError:
        return out
    for pid in entries:
        try:
            with open(f"/proc/{pid}/stat", "rb") as f:
                stat = f.read()
            out[pid] = int(stat[stat.rindex(b")") + 2 :].split()[1])
        except (OSError, ValueError, IndexError):
            continue
    return out


def _wait(pid: int, timeout: float | None) -> int | None:
    """The child's exit status, or None if it is still running at the deadline."""
    deadline = None if not timeout else time.monotonic() + timeout
    pidfd = None
    with contextlib.suppress(OSError, AttributeError):
        pidfd = os.pidfd_open(pid)
    try:
        while True:
            left = None if deadline is None else max(0.0, deadline - time.monotonic())
            if pidfd is not None:
                ready, _, _ = select.select([pidfd], [], [], left)
                if not ready and left is not None and left <= 0:
                    return None
            else:
                time.sleep(min(0.02, left) if left is not None else 0.02)
            done, code = os.waitpid(pid, os.WNOHANG)
            if done:
                return os.waitstatus_to_exitcode(code)
            if deadline is not None and time.monotonic() >= deadline:
                return None
    finally:
        if pidfd is not None:
            os.close(pidfd)


def isolated() -> bool:
    """Whether this process is the child isolate() forked: its parent says how it ended."""
    return STATUS_FD[0] is not None


GRACE = 3.0  # seconds a stopped worker has to run its `finally`s before SIGKILL


def _terminated(signum: int, frame: object) -> None:
    raise SystemExit(143)


def _stop(pid: int, *, grace: float, term: bool = False) -> None:
    """End the worker: a SIGINT (with `term`; Python's KeyboardInterrupt runs the `finally`s,
    and Ray's driver does not dump a stack for it as it does for SIGTERM) or the one it already
    had, `grace` seconds to clean up, then SIGKILL; reaped either way."""
    if term:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGINT)
    if _wait(pid, grace) is None:
        _kill(pid)


def _kill(pid: int) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(ChildProcessError):
        os.waitpid(pid, 0)


RUN_TAG = "GLSLKIT_RUN"  # in the environment of everything an isolated run starts


def _end_tagged(tag: str, known: frozenset[int] = frozenset()) -> list[int]:
    """SIGKILL every process of this user whose environment carries RUN_TAG=tag, every
    descendant of one, and every child of this process not in `known` (its children before the
    run) with theirs: what the run started and left behind (a pool's workers; a local Ray
    cluster's agents, which retitle themselves over their environment and, once the raylet
    is gone, are adopted by this process as a subreaper). Looked for again until a look finds
    nothing new (a process that was starting during a look). The pids ended (and reaped)."""
    mark = f"{RUN_TAG}={tag}".encode() + b"\0"
    me = os.getpid()
    ended: list[int] = []
    for _ in range(5):
        parent = _parents()
        roots = {p for p in parent if p != me and _has(p, mark)}
        roots |= {p for p, pp in parent.items() if pp == me and p not in known}
        found, grew = set(roots), True
        while grew:
            more = {p for p, pp in parent.items() if pp in found and p not in found and p != me}
            grew, found = bool(more), found | more
        found -= set(ended)
        if not found:
            break
        for pid in sorted(found):
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, signal.SIGKILL)
                ended.append(pid)
        time.sleep(0.05)
    for pid in ended:  # those adopted are this process's to reap
        with contextlib.suppress(ChildProcessError, OSError):
            os.waitpid(pid, os.WNOHANG)
    return ended


def _has(pid: int, mark: bytes) -> bool:
    try:
        with open(f"/proc/{pid}/environ", "rb") as f:
            return mark in f.read() + b"\0"
    except OSError:
        return False


def _statuses(fd: int) -> list[str]:
    """Every status line the worker has sent since the last read."""
    text = b""
    with contextlib.suppress(OSError):
        while True:
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            text += chunk
    return [ln for ln in text.decode(errors="replace").splitlines() if ln.strip()]


def isolate(work: Callable[[], int], *, timeout: float | None, outputs: Sequence[str] = (),
            label: str = "glslkit") -> int:  # fmt: skip
    """Run `work` (which returns an exit code) in a forked child; the parent enforces the
    deadline and Ctrl-C. Call it before this process makes a GL context."""

    sys.stdout.flush()
    sys.stderr.flush()
    read_fd, write_fd = os.pipe()
    os.set_blocking(read_fd, False)
    tag = f"{os.getpid()}.{time.monotonic_ns()}"
    known = frozenset(_children(os.getpid()))
    _subreaper(True)
    pid = os.fork()
    if pid == 0:  # the worker
        os.close(read_fd)
        os.environ[RUN_TAG] = tag  # inherited by all it starts: found and ended after the run
        _die_with_parent()
        signal.signal(signal.SIGTERM, _terminated)  # a stop runs the `finally`s (Ray's shutdown)
        signal.signal(signal.SIGINT, _interrupted)
        STATUS_FD[0] = write_fd
        status_code = 1
        try:
            status_code = int(work() or 0)
        except KeyboardInterrupt:
            status_code = 130
        except SystemExit as exc:
            status_code = int(exc.code or 0) if isinstance(exc.code, int) else 1
        except BaseException:
            import traceback

            traceback.print_exc()
            status_code = 70
        finally:
            with contextlib.suppress(Exception):
                sys.stdout.flush()
                sys.stderr.flush()
            os._exit(status_code)
    os.close(write_fd)
    try:
        return _supervise(pid, read_fd, timeout=timeout, outputs=outputs, label=label)
    finally:
        _end_tagged(tag, known)
        _subreaper(False)


def _supervise(pid: int, read_fd: int, *, timeout: float | None, outputs: Sequence[str],
               label: str) -> int:  # fmt: skip
    """isolate()'s parent half: the worker's exit code, its deadline and Ctrl-C enforced."""
    code: int | None
    previous = signal.signal(signal.SIGTERM, _terminated)  # `kill PID` stops the worker too
    try:
        code = _wait(pid, timeout)
    except (KeyboardInterrupt, SystemExit) as exc:
        # The worker got the same SIGINT (or is told now); a long draw cannot see it, so it
        # is given a moment to clean up (a local Ray cluster's shutdown) before it is killed
        ended = None if isinstance(exc, SystemExit) else _wait(pid, 0.1)
        said = [] if isinstance(exc, SystemExit) else _statuses(read_fd)
        if ended is None:
            if isinstance(exc, SystemExit) or INTERRUPTED not in said:
                with contextlib.suppress(ProcessLookupError):  # a SIGINT to this process alone
                    os.kill(pid, signal.SIGINT)  # (`kill -INT PID`), not the terminal's group
            _stop(pid, grace=GRACE)
        remove_orphans(list(outputs), pid)
        said += _statuses(read_fd)
        after = (" after its outputs were put in place" if COMMITTED in said
                 else " while its outputs were put in place" if COMMITTING in said else "")  # fmt: skip
        print(f"{label}: {'interrupted' if isinstance(exc, KeyboardInterrupt) else 'stopped'}{after}",
              file=sys.stderr)  # fmt: skip
        return 130 if isinstance(exc, KeyboardInterrupt) else 143
    finally:
        signal.signal(signal.SIGTERM, previous)
    if code is None:
        said = _statuses(read_fd)
        if said and said[-1] in (COMMITTING, COMMITTED):  # the work is done: let it finish
            code = _wait(pid, GRACE + 10.0)
            if code is not None:
                os.close(read_fd)
                print(f"{label}: note: the work ended past the {timeout:g} s deadline, while its "
                      "outputs were being put in place; they are written", file=sys.stderr)  # fmt: skip
                return code
            said += _statuses(read_fd)
        doing = next((s for s in reversed(said) if s not in (COMMITTING, COMMITTED)), "")
        _stop(pid, grace=GRACE, term=True)
        remove_orphans(list(outputs), pid)
        os.close(read_fd)
        what = f" (it was {doing})" if doing else ""
        kept = ("outputs it had put in place before are kept, the rest were not written"
                if COMMITTED in said or COMMITTING in said else "no output was changed")  # fmt: skip
        print(
            f"{label}: error: GPU work did not finish in {timeout:g} s{what}; it was stopped and "
            f"{kept}. Raise the limit with --timeout SECONDS (0: none)",
            file=sys.stderr,
        )
        return 1
    os.close(read_fd)
    if code < 0 or code == 70:
        remove_orphans(list(outputs), pid)
        if code < 0:
            print(f"{label}: error: the worker died from signal {-code} (a driver crash?); "
                  "no output was changed", file=sys.stderr)  # fmt: skip
            return 1
    return code


# -- worker processes serving pickled calls ---------------------------------------------------
# Started as `python -m glslkit.worker`, so a worker never re-runs the caller's __main__ (a REPL,
# a notebook, stdin, a script without the `if __name__ == "__main__"` guard all work), ignores
# Ctrl-C (the caller decides), and dies with the process that started it.


class WorkerDied(GlslkitError):
    """A worker process ended while it held a call (a crash, the OOM killer, a signal)."""


def _send(stream: Any, obj: Any) -> None:

    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(struct.pack("<Q", len(data)) + data)
    stream.flush()


def _receive(stream: Any) -> Any:
    """The next object, or EOFError where the stream ended (mid-object too)."""

    head = _exactly(stream, 8)
    (n,) = struct.unpack("<Q", head)
    return pickle.loads(_exactly(stream, n))


def _exactly(stream: Any, n: int) -> bytes:
    """n bytes from `stream` (a pipe may hand them over in pieces); EOFError if it ends."""
    data = b""
    while len(data) < n:
        chunk = stream.read(n - len(data))
        if not chunk:
            raise EOFError
        data += chunk
    return data


def _serve() -> None:
    """A worker's loop: (function, args) in on stdin, ("ok", result) or ("error", exc) out."""
    inp = sys.stdin.buffer
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # a stray print goes to stderr, not into the results
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
    while True:
        try:
            fn, args, kwargs = _receive(inp)
        except EOFError:
            return
        try:
            reply: tuple[str, Any] = ("ok", fn(*args, **kwargs))
        except GlslkitError as exc:
            reply = ("error", exc)
        except BaseException as exc:
            reply = ("error", GlslkitError(f"{type(exc).__name__}: {exc}"))
        try:
            _send(out, reply)
        except Exception as exc:
            _send(out, ("error", GlslkitError(f"the worker's result cannot be sent back: {exc}")))


class _Proc:
    def __init__(self) -> None:

        env = dict(os.environ)
        here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        env["PYTHONPATH"] = os.pathsep.join([here, *filter(None, [env.get("PYTHONPATH")])])
        self.popen = subprocess.Popen([sys.executable, "-m", "glslkit.worker"],
                                      stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)  # fmt: skip
        self.task: Any = None

    def died(self) -> str:
        code = self.popen.wait()
        return f"signal {-code}" if code < 0 else f"exit code {code}"

    def kill(self) -> None:
        with contextlib.suppress(Exception):
            self.popen.kill()
        with contextlib.suppress(Exception):
            self.popen.wait(5)
        for f in (self.popen.stdin, self.popen.stdout):
            with contextlib.suppress(Exception):
                f.close()  # type: ignore[union-attr]


class Pool:
    """K worker processes, each serving calls one at a time; `map()` runs a function over
    items on whichever worker is free. A worker that dies is replaced and its item tried once
    more in the fresh one; an item that loses its worker twice comes back as WorkerDied.
    `close()` (or `with`) ends every worker; none outlives the caller."""

    def __init__(self, workers: int):
        self.size = max(1, int(workers))
        self.procs: list[_Proc] = []
        self.retried: list[tuple[int, str]] = []  # (item index, why its worker died), per map()

    def map(self, fn: Callable[..., Any], items: Sequence[Any], *, retries: int = 1,
            done: Callable[[Any, Any], None] | None = None) -> list[Any]:  # fmt: skip
        """fn(item) for every item, results (or the exception each raised) in item order;
        `done(item, result)` is called as each arrives."""

        results: list[Any] = [None] * len(items)
        self.retried = []
        pending = list(range(len(items)))[::-1]
        tries = [0] * len(items)
        sel = selectors.DefaultSelector()
        for proc in self.procs:  # workers kept from an earlier map()
            sel.register(proc.popen.stdout, selectors.EVENT_READ, proc)  # type: ignore[arg-type]
        try:
            while pending or any(p.task is not None for p in self.procs):
                while pending and (
                    len(self.procs) < self.size or any(p.task is None for p in self.procs)
                ):
                    idle = next((p for p in self.procs if p.task is None), None)
                    proc = idle if idle is not None else _Proc()
                    if idle is None:
                        self.procs.append(proc)
                        sel.register(proc.popen.stdout, selectors.EVENT_READ, proc)  # type: ignore[arg-type]
                    i = pending.pop()
                    proc.task = i
                    with contextlib.suppress(OSError):  # it died already: its stdout says so below
                        _send(proc.popen.stdin, (fn, (items[i],), {}))
                for key, _ in sel.select(timeout=1.0):
                    proc = key.data
                    i = proc.task
                    try:
                        _, value = _receive(proc.popen.stdout)  # ("ok" | "error", value)
                    except EOFError:
                        why = proc.died()
                        sel.unregister(proc.popen.stdout)
                        proc.kill()
                        self.procs.remove(proc)
                        if i is None:
                            continue
                        tries[i] += 1
                        if tries[i] <= retries:
                            self.retried.append((i, why))
                            pending.append(i)
                            continue
                        value = WorkerDied(f"the worker died ({why}) {tries[i]} times")
                    proc.task = None
                    results[i] = value
                    if done is not None:
                        done(items[i], value)
        except BaseException:
            self.close()
            raise
        finally:
            sel.close()
        return results

    def close(self) -> None:
        for p in self.procs:
            p.kill()
        self.procs.clear()

    def __enter__(self) -> Pool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def call(fn: Callable[..., Any], *args: Any, timeout: float | None = None, **kwargs: Any) -> Any:
    """fn(*args, **kwargs) in a fresh worker process (its own GL context, the caller's
    __main__ never re-run); its result, the GlslkitError it raised, or GpuTimeout if it does
    not return in `timeout` seconds (the process is then killed)."""

    proc = _Proc()
    try:
        _send(proc.popen.stdin, (fn, args, kwargs))
        with selectors.DefaultSelector() as sel:
            sel.register(proc.popen.stdout, selectors.EVENT_READ)  # type: ignore[arg-type]
            if not sel.select(timeout):
                raise GpuTimeout(
                    f"GPU work did not finish in {timeout:g} s; the worker was stopped"
                )
        try:
            kind, value = _receive(proc.popen.stdout)
        except EOFError:
            raise WorkerDied(f"the worker died ({proc.died()}) before answering") from None
    finally:
        proc.kill()
    if kind == "error":
        raise value
    return value


__all__ = ["Pool", "WorkerDied", "call", "isolate", "status"]

if __name__ == "__main__":
    _serve()
