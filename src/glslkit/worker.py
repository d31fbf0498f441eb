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
import select
import signal
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

from .errors import GlslkitError, GpuTimeout

_STATUS_FD: list[int | None] = [None]
_PR_SET_PDEATHSIG = 1


def status(text: str) -> None:
    """Tell a supervising parent what the worker is doing (shown if it times out)."""
    fd = _STATUS_FD[0]
    if fd is None:
        return
    with contextlib.suppress(OSError):
        os.write(fd, (text.replace("\n", " ")[:200] + "\n").encode())


def _die_with_parent() -> None:
    with contextlib.suppress(Exception):
        libc = ctypes.CDLL(None)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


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


def _kill(pid: int) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(ChildProcessError):
        os.waitpid(pid, 0)


def _last_status(fd: int) -> str:
    text = b""
    with contextlib.suppress(OSError):
        while True:
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            text += chunk
    lines = [ln for ln in text.decode(errors="replace").splitlines() if ln.strip()]
    return lines[-1] if lines else ""


def isolate(work: Callable[[], int], *, timeout: float | None, outputs: Sequence[str] = (),
            label: str = "glslkit") -> int:  # fmt: skip
    """Run `work` (which returns an exit code) in a forked child; the parent enforces the
    deadline and Ctrl-C. Call it before this process makes a GL context."""
    from .images import remove_orphans

    sys.stdout.flush()
    sys.stderr.flush()
    read_fd, write_fd = os.pipe()
    os.set_blocking(read_fd, False)
    pid = os.fork()
    if pid == 0:  # the worker
        os.close(read_fd)
        _die_with_parent()
        _STATUS_FD[0] = write_fd
        code = 1
        try:
            code = int(work() or 0)
        except KeyboardInterrupt:
            code = 130
        except SystemExit as exc:
            code = int(exc.code or 0) if isinstance(exc.code, int) else 1
        except BaseException:  # noqa: BLE001 - report and leave: the parent must not hang
            import traceback

            traceback.print_exc()
            code = 70
        finally:
            with contextlib.suppress(Exception):
                sys.stdout.flush()
                sys.stderr.flush()
            os._exit(code)
    os.close(write_fd)
    try:
        code = _wait(pid, timeout)
    except KeyboardInterrupt:
        # The worker got the same SIGINT; a long draw cannot see it, so it is given a moment
        code = _wait(pid, 1.0)
        if code is None:
            _kill(pid)
        remove_orphans(list(outputs), pid)
        print(f"{label}: interrupted", file=sys.stderr)
        return 130
    if code is None:
        doing = _last_status(read_fd)
        _kill(pid)
        remove_orphans(list(outputs), pid)
        os.close(read_fd)
        what = f" (it was {doing})" if doing else ""
        print(
            f"{label}: error: GPU work did not finish in {timeout:g} s{what}; it was stopped and "
            "no output was changed. Raise the limit with --timeout SECONDS (0: none)",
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


def _spawned(fn: Callable[..., Any], args: tuple, kwargs: dict, conn: Any) -> None:
    try:
        conn.send(("ok", fn(*args, **kwargs)))
    except GlslkitError as exc:
        conn.send(("error", exc))
    except BaseException as exc:  # noqa: BLE001 - sent back to the caller
        conn.send(("error", GlslkitError(f"{type(exc).__name__}: {exc}")))
    finally:
        conn.close()


def call(fn: Callable[..., Any], *args: Any, timeout: float | None = None, **kwargs: Any) -> Any:
    """fn(*args, **kwargs) in a fresh process with its own GL context; its result, or
    GpuTimeout if it does not return in `timeout` seconds (the process is then killed)."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_spawned, args=(fn, args, kwargs, child), daemon=True)
    proc.start()
    child.close()
    try:
        if not parent.poll(timeout):
            proc.kill()
            proc.join()
            raise GpuTimeout(f"GPU work did not finish in {timeout:g} s; the worker was stopped")
        kind, value = parent.recv()
    except EOFError:
        proc.join()
        raise GlslkitError(
            f"the worker exited with code {proc.exitcode} before answering"
        ) from None
    finally:
        parent.close()
    proc.join()
    if kind == "error":
        raise value
    return value


__all__ = ["call", "isolate", "status"]
