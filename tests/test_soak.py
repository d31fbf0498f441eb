"""Soak: thousands of renders and hundreds of context cycles leave no live objects, and the
process's resident memory settles (the growth is printed; see the closing notes)."""

from __future__ import annotations

import gc

import numpy as np
import pytest

import glslkit as gk

pytestmark = pytest.mark.slow  # `make check` leaves these out; `make test` runs them

FX = """-- Vertex
in vec3 in_Position;
uniform float t;
void main() { gl_Position = vec4(in_Position * 0.5 + vec3(sin(t), 0, 0) * 0.1, 1.0); }
-- Fragment
out vec4 c;
uniform float t;
void main() { c = vec4(fract(t), 0.5, 0.25, 1.0); }
"""


def _rss_kib() -> int:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))


def test_five_thousand_renders_leave_nothing_behind(gpu, capsys):
    mesh = gk.meshes.cube()
    with gpu.effect(source=FX) as fx, gpu.target((32, 32)) as target:
        for i in range(200):  # warm: caches, allocator pools
            target.draw(fx, mesh, uniforms={"t": i * 0.01})
        start = _rss_kib()
        for i in range(5000):
            target.clear()
            stats = target.draw(fx, mesh, uniforms={"t": i * 0.01}, stats=True)
            if i % 500 == 0:
                pixel = target.read()[16, 16]
                assert pixel[3] == 255 and stats.primitives == 12
        gc.collect()
        growth = _rss_kib() - start
    assert not [o for o in gpu.owned() if o[0] != "Mesh"]
    with capsys.disabled():
        print(f"\n  soak: 5000 renders, resident memory {growth:+d} KiB")
    assert growth < 20_000


def test_two_hundred_context_cycles(gpu, capsys):
    def cycle() -> None:
        with gk.Context() as ctx, ctx.effect(source=FX) as fx, ctx.target((8, 8)) as t:
            t.draw(fx, gk.meshes.cube(), uniforms={"t": 0.5})
            assert np.asarray(t.read())[4, 4, 3] == 255

    for _ in range(10):
        cycle()
    gc.collect()
    start = _rss_kib()
    for _ in range(200):
        cycle()
    gc.collect()
    growth = _rss_kib() - start
    gpu._activate()
    assert len(gk.Context._live) == 1  # the session's own
    with capsys.disabled():
        print(
            f"\n  soak: 200 context cycles, resident memory {growth:+d} KiB ({growth / 200:.1f} KiB a cycle)"
        )
    assert growth < 60_000


def _rss_of(pid: int) -> int:
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))


def _threads(pid: int) -> int:
    import os

    return len(os.listdir(f"/proc/{pid}/task"))


def _renderer_of(pid: int) -> int:
    """The live server's renderer process (python -m glslkit.live._renderer, its child)."""
    import os

    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                cmd = f.read()
        except OSError:
            continue
        if ppid == pid and b"glslkit.live._renderer" in cmd:
            return int(entry)
    raise AssertionError("no renderer process")


def test_the_live_server_under_two_clients_1000_commands_and_100_saves(tmp_path, capsys):
    """Issue 26's soak: two clients send 1,000 commands between them, each fetching the frame
    the state names after every command, while the effect is saved 100 times; the server's
    and the renderer's memory stay flat, every frame asked for is served, the saves are
    loaded, and the server's threads come back to what they were."""
    import json
    import threading
    import time

    from tests.test_live_page import CUBE, Watch

    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE)
    w = Watch([str(fx), "--mesh", "cube", "--size", "32", "--set", "objectColor=1,1,1",
               "--serve", "0"], tmp_path)  # fmt: skip
    try:
        pid = w.proc.pid
        time.sleep(1.0)
        renderer = _renderer_of(pid)
        rss0, threads0, drawn0 = _rss_of(pid), _threads(pid), _rss_of(renderer)
        reloads0 = w.state()["reloads"]
        served = [0]
        failures: list[str] = []

        def client(n: int, offset: int) -> None:
            for i in range(n):
                body = json.dumps(
                    {"op": "set", "name": "brightness", "value": ((i + offset) % 20) / 10}
                ).encode()
                code = w.get("/command", {"Content-Type": "application/json"}, "POST", body)[0]
                if code != 204:
                    failures.append(f"command {i}: {code}")
                s = json.loads(w.get("/state")[1])
                name = s["outputs"][0] if s.get("outputs") else "color"
                if s.get("frame"):
                    status, png = w.get(f"/frame/{name}.png?id={s['frame']['id']}")
                    if status != 200 or png[:4] != b"\x89PNG":
                        failures.append(f"frame {s['frame']['id']} not served ({status})")
                    served[0] += 1

        clients = [threading.Thread(target=client, args=(500, k)) for k in range(2)]
        for c in clients:
            c.start()
        for k in range(100):
            fx.write_text(CUBE.replace("0.25 + 0.75 * d", f"0.25 + 0.75 * d + {k % 3} * 0.01"))
            time.sleep(0.05)
        for c in clients:
            c.join(120)
        assert not failures, failures[:5]
        time.sleep(2.0)  # the last commands drawn, the HTTP threads finished
        s = w.state()
        assert s["frame"]["id"] > 10 and s["error"] is None
        growth, drawn = _rss_of(pid) - rss0, _rss_of(renderer) - drawn0
        loads = s["reloads"] - reloads0
        with capsys.disabled():
            print(f"\n  soak (live server): 1000 commands, 100 saves ({loads} loads), "
                  f"{served[0]} frames fetched, server RSS {growth:+d} KiB, renderer RSS "
                  f"{drawn:+d} KiB, threads {threads0} -> {_threads(pid)}")  # fmt: skip
        assert served[0] >= 1000 and loads >= 10  # saves close together load as one
        assert growth < 40_000 and drawn < 80_000
        assert _threads(pid) <= threads0 + 2
    finally:
        w.close()
