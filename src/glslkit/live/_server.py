"""`glslkit watch --serve`: the live page, served from the machine that renders.

The GL thread (the caller's) owns the session and publishes each frame's state and PNGs to a
`Hub`; HTTP threads only read the hub and queue the page's commands. The page gets updates by
server-sent events and sends changes as JSON POSTs. Only the page's own files and the latest
frames are served: no path reaches the file system.

Security: bound to loopback unless --allow-remote; every request must name one of the hosts the
server answers to (loopback names, or with --allow-remote the names given, by default this
machine's own names and addresses), so a DNS-rebinding page cannot reach it by another name; a
request that carries an Origin must carry one of those hosts; Fetch metadata must say
same-origin (a navigation to the page itself may come from anywhere); every API request (state,
events, frames, commands) carries the session's token, which is written into the served page
only (no cookie: another origin can neither read nor send it); a command is a JSON POST.
"""

from __future__ import annotations

import contextlib
import functools
import hmac
import ipaddress
import json
import math
import os
import queue
import secrets
import socket
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any
from urllib.parse import parse_qs, unquote, urlsplit

from ..errors import DriverError, GlslkitError, UsageError
from ..images import png_bytes
from ._session import LiveOptions, command_error

if TYPE_CHECKING:
    from ..scene import Job

_STATIC = {
    "/": ("page.html", "text/html; charset=utf-8"),
    "/page.js": ("page.js", "text/javascript; charset=utf-8"),
    "/page.css": ("page.css", "text/css; charset=utf-8"),
}
_CSP = (
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob:; "
    "connect-src 'self'; form-action 'none'; frame-ancestors 'none'; base-uri 'none'"
)
MAX_BODY = 64 * 1024


class Hub:
    """The state and frames the GL thread published, and the commands waiting for it."""

    def __init__(self) -> None:
        self.cond = threading.Condition()
        self.version = 0
        self.state = b"{}"
        self.images: dict[str, Any] = {}  # the latest frame's pictures, by output
        self.frame = 0
        self._pngs: dict[str, tuple[int, bytes]] = {}  # encoded on first request, per frame
        self.commands: queue.Queue[dict[str, Any]] = queue.Queue()
        self.closed = False

    def png(self, name: str) -> bytes | None:
        """The latest frame's output as PNG, encoded by the first viewer to ask (off the GL
        thread: the outputs nobody looks at cost nothing)."""
        with self.cond:
            frame, image = self.frame, self.images.get(name)
            cached = self._pngs.get(name)
        if image is None:
            return None
        if cached is not None and cached[0] == frame:
            return cached[1]
        data = encode_png(image)
        with self.cond:
            if self.frame == frame:
                self._pngs[name] = (frame, data)
        return data

    def publish(self, state: dict[str, Any], frame: Any = None) -> None:
        data = json.dumps(
            _finite(state), separators=(",", ":"), allow_nan=False, default=str
        ).encode()
        with self.cond:
            if frame is not None:
                self.images, self.frame = frame.images, frame.id
            self.state = data
            self.version += 1
            self.cond.notify_all()

    def take(self, timeout: float) -> list[dict[str, Any]]:
        """The commands queued now, waiting up to `timeout` for the first."""
        try:
            out = [self.commands.get(timeout=timeout)]
        except queue.Empty:
            return []
        while True:
            try:
                out.append(self.commands.get_nowait())
            except queue.Empty:
                return out

    def close(self) -> None:
        with self.cond:
            self.closed = True
            self.cond.notify_all()


def is_loopback(host: str) -> bool:
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def bind_address(text: str, allow_remote: str | bool | None) -> tuple[str, int]:
    """[HOST:]PORT as given to --serve; a non-loopback host needs --allow-remote (any value
    but None/False: "" for this machine's own names, or "HOST,HOST")."""
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host, port_text = "127.0.0.1", text
    host = host.strip("[]") or "127.0.0.1"
    try:
        port = int(port_text)
    except ValueError:
        raise UsageError(
            f"--serve {text}: write [HOST:]PORT, e.g. 8000 or 127.0.0.1:8000"
        ) from None
    if not 0 <= port <= 65535:
        raise UsageError(f"--serve {text}: the port must be 0..65535 (0: any free port)")
    if not is_loopback(host) and (allow_remote is None or allow_remote is False):
        raise UsageError(
            f"--serve {text}: binding to {host} lets other machines see your frames and change "
            "uniforms. Keep it on this machine and tunnel (ssh -L 8000:localhost:8000 HOST, then "
            "--serve 8000), or pass --allow-remote to bind there anyway"
        )
    return host, port


def own_names(bound: str) -> set[str]:
    """The names and addresses this machine answers to (and the address bound, unless it is
    a wildcard): what --allow-remote accepts in a Host header by default."""
    names = {"localhost", "127.0.0.1", "::1"}
    if bound not in ("0.0.0.0", "::", ""):
        names.add(bound)
    for name in {socket.gethostname(), socket.getfqdn()}:
        if name:
            names.add(name)
            try:
                for info in socket.getaddrinfo(name, None):
                    names.add(str(info[4][0]))
            except OSError:
                pass
    names |= _interface_addresses()
    return {n.lower() for n in names if n}


def _interface_addresses() -> set[str]:
    """The addresses of this machine's network interfaces (Linux): IPv4 by SIOCGIFADDR, IPv6
    from /proc/net/if_inet6; a hostname that resolves only to 127.0.0.1 misses them."""
    out: set[str] = set()
    try:
        import fcntl
        import struct

        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            for _, name in socket.if_nameindex():
                try:
                    packed = fcntl.ioctl(probe.fileno(), 0x8915,  # SIOCGIFADDR
                                         struct.pack("256s", name[:15].encode()))  # fmt: skip
                    out.add(socket.inet_ntoa(packed[20:24]))
                except OSError:
                    continue  # an interface without an IPv4 address
    except (OSError, ImportError):
        pass
    try:
        for line in Path("/proc/net/if_inet6").read_text().splitlines():
            word = line.split()[0] if line.split() else ""
            if len(word) == 32:
                out.add(str(ipaddress.IPv6Address(bytes.fromhex(word))))
    except (OSError, ValueError):
        pass
    return out


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, address: tuple[str, int], hub: Hub, remote: bool,
                 hosts: set[str] | None = None):  # fmt: skip
        if ":" in address[0]:
            self.address_family = socket.AF_INET6
        super().__init__(address, _Handler)
        self.hub = hub
        self.remote = remote
        self.token = secrets.token_urlsafe(24)  # in the served page only: see the module
        port = self.server_address[1]
        host = address[0]
        if hosts is None:
            hosts = {host, "localhost", "127.0.0.1", "::1"} if is_loopback(host) else {host}
        names = set()
        for n in hosts:
            n = n.strip().strip("[]").lower()
            names.add(f"[{n}]" if ":" in n else n)
        self.hosts = {f"{n}:{port}" for n in names}


class _Handler(BaseHTTPRequestHandler):
    server: _Server
    protocol_version = "HTTP/1.1"
    server_version = "glslkit"

    def log_message(self, format: str, *args: Any) -> None:
        pass  # the terminal shows what the session does, not every request

    # -- checks
    def _refuse(self, status: HTTPStatus, why: str) -> None:
        body = f"{status.value} {status.phrase}: {why}\n".encode()
        self.send_response(status)
        self.send_header("Content-Type", "text/plain; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def _allowed(self, navigation_ok: bool = False, api: bool = True) -> bool:
        host = (self.headers.get("Host") or "").lower()
        if host not in self.server.hosts:
            self._refuse(HTTPStatus.FORBIDDEN, f"unexpected Host {host!r} (this server answers to "
                         f"{', '.join(sorted(self.server.hosts))}; --allow-remote HOST[,HOST] adds names)")  # fmt: skip
            return False
        origin = self.headers.get("Origin")
        if origin is not None and origin.lower().removeprefix("http://") not in self.server.hosts:
            self._refuse(HTTPStatus.FORBIDDEN, f"cross-origin request from {origin}")
            return False
        site = self.headers.get("Sec-Fetch-Site")
        navigating = self.headers.get("Sec-Fetch-Mode") == "navigate"
        if site not in (None, "same-origin", "none") and not (navigation_ok and navigating):
            self._refuse(HTTPStatus.FORBIDDEN, f"cross-site request ({site})")
            return False
        if api:
            given = self.headers.get("X-Glslkit-Token") or (
                parse_qs(urlsplit(self.path).query).get("token") or [""])[0]  # fmt: skip
            if not hmac.compare_digest(given.encode(), self.server.token.encode()):
                self._refuse(
                    HTTPStatus.FORBIDDEN, "no session token (load the page from this server)"
                )
                return False
        return True

    def _send(self, body: bytes, ctype: str, extra: dict[str, str] | None = None) -> None:
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Content-Security-Policy", _CSP)
        self.send_header("Referrer-Policy", "no-referrer")
        for k, v in (extra or {}).items():
            self.send_header(k, v)
        self.end_headers()
        self.wfile.write(body)

    # -- routes
    def do_GET(self) -> None:
        url = urlsplit(self.path)
        path = url.path
        if path in _STATIC:
            if not self._allowed(navigation_ok=path == "/", api=False):
                return
            name, ctype = _STATIC[path]
            body = resources.files(__package__).joinpath("static", name).read_bytes()
            if name == "page.html":
                body = body.replace(b"<!--glslkit-token-->",
                                    f'<meta name="glslkit-token" content="{self.server.token}">'.encode())  # fmt: skip
            self._send(body, ctype)
        elif path == "/events":
            if self._allowed():
                self._events()
        elif path == "/state":
            if self._allowed():
                with self.server.hub.cond:
                    data = self.server.hub.state
                self._send(data, "application/json")
        elif path.startswith("/frame/") and path.endswith(".png"):
            if not self._allowed():
                return
            name = unquote(path[len("/frame/") : -len(".png")])
            png = self.server.hub.png(name)
            if png is None:
                self._refuse(HTTPStatus.NOT_FOUND, f"no output {name!r}")
                return
            extra = {}
            if "download" in parse_qs(url.query):
                safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
                extra["Content-Disposition"] = f'attachment; filename="glslkit-{safe}.png"'
            self._send(png, "image/png", extra)
        else:
            self._refuse(HTTPStatus.NOT_FOUND, "not here")

    def do_POST(self) -> None:
        if urlsplit(self.path).path != "/command":
            self._refuse(HTTPStatus.NOT_FOUND, "not here")
            return
        if not self._allowed():
            return
        ctype = (self.headers.get("Content-Type") or "").split(";")[0].strip().lower()
        if ctype != "application/json":
            self._refuse(HTTPStatus.UNSUPPORTED_MEDIA_TYPE, "commands are application/json")
            return
        try:
            n = int(self.headers.get("Content-Length") or "0")
        except ValueError:
            n = -1
        if not 0 < n <= MAX_BODY:
            self._refuse(HTTPStatus.BAD_REQUEST, f"a command is 1..{MAX_BODY} bytes")
            return
        body = self.rfile.read(n)
        if _depth(body) > 16:
            self._refuse(HTTPStatus.BAD_REQUEST, "a command nests at most 16 deep")
            return
        try:
            command = json.loads(body)
        except (ValueError, UnicodeDecodeError, RecursionError):
            self._refuse(HTTPStatus.BAD_REQUEST, "not JSON")
            return
        why = command_error(command)
        if why is not None:  # malformed: refused here, the page's session untouched
            self._refuse(HTTPStatus.BAD_REQUEST, why)
            return
        self.server.hub.commands.put(command)
        self.send_response(HTTPStatus.NO_CONTENT)
        self.send_header("Content-Length", "0")
        self.end_headers()

    def do_OPTIONS(self) -> None:
        self._refuse(HTTPStatus.FORBIDDEN, "no cross-origin access")

    def _events(self) -> None:
        hub = self.server.hub
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        last = -1
        try:
            while True:
                with hub.cond:
                    hub.cond.wait_for(functools.partial(_moved, hub, last), timeout=15)
                    if hub.closed:
                        return
                    version, data = hub.version, hub.state
                if version == last:
                    self.wfile.write(b": still here\n\n")
                else:
                    self.wfile.write(b"event: state\ndata: " + data + b"\n\n")
                self.wfile.flush()
                last = version
        except (BrokenPipeError, ConnectionResetError, OSError):
            return


def _finite(value: Any) -> Any:
    """JSON-ready state: a NaN or an infinity (from a shader's own default, say) as a string."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _depth(body: bytes) -> int:
    """How deep brackets nest in `body` (strings not skipped: a bound, not a parse)."""
    depth = deepest = 0
    for c in body:
        if c in (0x5B, 0x7B):  # [ {
            depth += 1
            deepest = max(deepest, depth)
        elif c in (0x5D, 0x7D):
            depth -= 1
    return deepest


def _moved(hub: Hub, seen: int) -> bool:
    return hub.version != seen or hub.closed


def encode_png(image: Any) -> bytes:
    """An 8-bit picture as PNG bytes, quickly (the page asks every frame)."""
    return png_bytes(image, fast=True)


def serve(job: Job, options: LiveOptions, *, on_note: Callable[[str], None] | None = None) -> int:
    """Serve the live page of `job` until Ctrl-C or `options.duration`; the exit code. The
    frames are drawn by a renderer process (live/_renderer.py): the page stays responsive
    through any frame, a frame longer than `options.timeout` seconds is stopped (that
    renderer ended, a fresh one started with the changes before it) and shown as an error."""
    assert options.serve is not None
    host, port = bind_address(options.serve, options.allow_remote)
    hosts = None
    if not is_loopback(host):
        given = [h for h in (options.allow_remote or "").split(",") if h.strip()]
        hosts = (
            {h.strip().lower() for h in given} | {"localhost", "127.0.0.1", "::1"}
            if given
            else own_names(host)
        )
        print(f"warning: serving on {host}: anyone who can reach it sees the frames and can "
              f"change uniforms (no password); it answers to {', '.join(sorted(hosts))}",
              file=sys.stderr)  # fmt: skip
    deadline = time.monotonic() + options.duration if options.duration else None
    hub = Hub()
    renderer = _Renderer(job, options, hub, on_note)
    try:
        first = renderer.start()
        with hub.cond:
            starting = hub.state == b"{}"
        if starting:  # a slow first frame: the page is served meanwhile, and says so
            hub.publish(_starting_state(job.effect.name, first))
        try:
            server = _Server((host, port), hub, remote=not is_loopback(host), hosts=hosts)
        except OSError as exc:
            raise UsageError(
                f"--serve {options.serve}: cannot listen there ({exc.strerror or exc})"
            ) from None
        shown = host if ":" not in host else f"[{host}]"
        url = f"http://{shown}:{server.server_address[1]}/"
        print(f"serving {url}  ({job.effect.name}, {first}); Ctrl-C to stop", flush=True)
        thread = threading.Thread(target=server.serve_forever, name="glslkit-serve", daemon=True)
        thread.start()
        try:
            renderer.supervise(deadline)
        except KeyboardInterrupt:
            pass
        finally:
            hub.close()
            server.shutdown()
            server.server_close()
    finally:
        renderer.stop()
    return 0


FIRST_WAIT = 5.0  # seconds serve() waits for the first frame before it serves the page anyway


def _starting_state(effect: str, renderer: str) -> dict[str, Any]:
    """The page's state while the first frame is drawn: every key a state has, nothing yet."""
    return {"starting": True, "effect": effect, "renderer": renderer, "version": 0, "frame": None,
            "outputs": [], "shown": {}, "controls": [], "wireframe": False, "playing": False,
            "camera": {"kind": "none", "azimuth": 0.0, "elevation": 0.0, "zoom": 1.0},
            "time": 0.0, "error": None, "message": "drawing the first frame...", "defaulted": [],
            "printed": None, "files": [], "reloads": 0}  # fmt: skip


@dataclass
class _Born:
    """What one renderer process said as it started: its renderer string, or its fatal error."""

    ready: threading.Event = field(default_factory=threading.Event)
    first: threading.Event = field(default_factory=threading.Event)  # its first state is in
    renderer: str = ""
    fatal: GlslkitError | None = None


class _Renderer:
    """The renderer process and what the server knows of it: the commands it was sent (to
    replay into a fresh one), the frames it sent (renumbered across restarts), and whether a
    frame is being drawn, since when."""

    def __init__(self, job: Job, options: LiveOptions, hub: Hub,
                 on_note: Callable[[str], None] | None):  # fmt: skip
        self.job, self.options, self.hub, self.on_note = job, options, hub, on_note
        self.proc: Any = None
        self.sent: list[dict[str, Any]] = []  # every command since the start, in order
        self.good = 0  # of those, how many the last good frame had applied
        self.busy: tuple[int, float] | None = None  # (commands applied, since) while drawing
        self.frame_id = 0
        self.version = 0
        self.problem: dict[str, Any] | None = None  # a stopped frame's error, until a good one
        self.problem_until = 0  # ... drawn with a change made after the stop
        self.last_frame: dict[str, Any] | None = None  # what the page shows, across restarts
        self.lock = threading.Lock()

    # -- the process
    def start(self, replay: int = 0, hold_since: float | None = None) -> str:
        """Start a renderer (replaying the first `replay` commands; with `hold_since`, the
        wall-clock start of a frame that was just stopped, it draws only once a file is saved
        after that or a new command comes); its renderer string, once its first frame is there
        or --timeout has passed (the supervisor stops that frame then). UsageError/DriverError
        where the first load or the context fails."""
        import subprocess

        from ..worker import _send

        env = dict(os.environ)
        here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        env["PYTHONPATH"] = os.pathsep.join([here, *filter(None, [env.get("PYTHONPATH")])])
        self.proc = subprocess.Popen([sys.executable, "-m", "glslkit.live._renderer"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)  # fmt: skip
        _send(self.proc.stdin, (self.job, self.options, hold_since, replay))
        for command in self.sent[:replay]:
            _send(self.proc.stdin, ("command", command))
        born = _Born()
        self.reader = threading.Thread(target=self._read, args=(self.proc, born), daemon=True,
                                       name="glslkit-renderer")  # fmt: skip
        self.reader.start()
        born.ready.wait()  # the context made and the first load tried (or the process gone)
        if born.fatal is None and hold_since is None:  # the first state before the URL is printed,
            born.first.wait(min(self.options.timeout or FIRST_WAIT, FIRST_WAIT))  # if it comes soon
        if born.fatal is not None:
            self.proc.wait()
            raise born.fatal
        return born.renderer

    def stop(self) -> None:
        if self.proc is not None:
            with contextlib.suppress(Exception):
                self.proc.kill()
            with contextlib.suppress(Exception):
                self.proc.wait(5)
            for f in (self.proc.stdin, self.proc.stdout):
                with contextlib.suppress(Exception):
                    f.close()
            self.proc = None

    def _read(self, proc: Any, born: _Born) -> None:
        """The renderer's messages into the hub (a thread; ends when the process does)."""
        from ..worker import _receive

        try:
            while True:
                try:
                    message = _receive(proc.stdout)
                except (EOFError, OSError, ValueError):
                    if not born.ready.is_set():
                        code = proc.wait()
                        born.fatal = DriverError(
                            f"the renderer process ended before its first frame (exit {code})"
                        )
                    return
                self._handle(message, born)
        finally:  # whatever ended the reading, start() does not wait on it
            born.ready.set()
            born.first.set()

    def _handle(self, message: tuple[Any, ...], born: _Born) -> None:
        kind = message[0]
        if kind == "fatal":
            _, code, text = message
            error = UsageError if code == 2 else DriverError if code == 3 else GlslkitError
            born.fatal = error(text.split(": error: ", 1)[-1])
            born.ready.set()
            born.first.set()
        elif kind == "ready":
            born.renderer = str(message[1])
            born.ready.set()
        elif kind == "note":
            if self.on_note:
                self.on_note(message[1])
        elif kind == "busy":
            with self.lock:
                self.busy = (message[1], time.monotonic())
        elif kind == "resumed":  # the file changed since the stop: the next good frame clears it
            with self.lock:
                self.problem_until = -1
        elif kind == "state":
            _, state, frame, applied = message
            with self.lock:
                self.busy = None
                if frame is not None:
                    self.frame_id += 1
                    frame.id = self.frame_id
                    self.good = applied
                    if applied > self.problem_until or state.get("reloads", 0) > 1:
                        self.problem = None  # a new change or a save drew: the stop is old news
                self._publish(state, frame)
            born.first.set()

    def _publish(self, state: dict[str, Any], frame: Any) -> None:
        self.version += 1
        state = dict(state, version=self.version)
        if state.get("frame"):
            state["frame"] = self.last_frame = dict(state["frame"], id=self.frame_id)
        elif self.last_frame is not None:  # a fresh renderer holding: the last picture stands
            state["frame"] = self.last_frame
        if self.problem is not None:
            state["error"] = self.problem
        self.hub.publish(state, frame)

    # -- the server's side
    def supervise(self, deadline: float | None) -> None:
        """Commands to the renderer; a frame over the timeout stopped, until the deadline."""
        from ..worker import _send

        limit = self.options.timeout
        while deadline is None or time.monotonic() < deadline:
            for command in self.hub.take(0.02):
                with self.lock:
                    self.sent.append(command)
                with contextlib.suppress(OSError):  # it died: the check below restarts it
                    _send(self.proc.stdin, ("command", command))
            with self.lock:
                busy = self.busy
            dead = self.proc.poll() is not None
            if dead or (limit and busy is not None and time.monotonic() - busy[1] > limit):
                self._restart(busy, dead)

    def _restart(self, busy: tuple[int, float] | None, dead: bool) -> None:
        undone = self.sent[self.good :]  # the one that took too long, and any queued behind it
        what = (f"{len(undone)} change{'s' * (len(undone) != 1)} since the last good frame "
                f"({', '.join(_short(c) for c in undone[-3:])}) undone") if undone else "no change undone"  # fmt: skip
        why = ("the renderer process ended" if dead else
               f"a frame took longer than {self.options.timeout:g} s (--timeout) and was stopped")  # fmt: skip
        text = f"{why}; {what}. Change it back, or raise --timeout"
        print(f"[{time.strftime('%H:%M:%S')}] {text}", file=sys.stderr, flush=True)
        self.stop()
        with self.lock:
            self.sent = self.sent[: self.good]  # the suspects go
            self.busy = None
            self.problem = GlslkitError(text).to_json()
            self.problem_until = self.good
        began = time.time() - (time.monotonic() - busy[1]) if busy is not None else time.time()
        try:  # the file drew too long (no change to undo): wait for its next save
            self.start(replay=self.good, hold_since=None if undone else began)
        except GlslkitError as exc:
            self.problem = exc.to_json()
        with self.lock:  # one section: a state the new renderer sends meanwhile is not undone
            with self.hub.cond:
                state = json.loads(self.hub.state or b"{}")
            self._publish(state, None)


def _short(command: dict[str, Any]) -> str:
    op = command.get("op")
    if op == "set":
        return f"{command.get('name')} = {command.get('value')}"
    return str(op)
