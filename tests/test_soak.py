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
