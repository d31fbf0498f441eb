"""bench live end to end, small: a real watch process, Chromium, saves and a drag."""

from __future__ import annotations

import pytest

from .test_live_page import chromium

pytestmark = pytest.mark.slow  # `make check` leaves these out; `make test` runs them


def test_bench_live_measures(gpu):
    from glslkit.benchmarks import live

    pytest.importorskip("playwright", reason="playwright is not installed")
    if chromium() is None:
        pytest.skip("no Chromium on this machine (apt-get install chromium)")
    r = live.run(gpu, size=64, saves=2, drag_seconds=0.3)
    assert r["renderer"] == gpu.caps.renderer
    assert len(r["latency_ms"]) == 2 and all(0 < x < 60_000 for x in r["latency_ms"])
    assert r["floor_ms"] > 0 and r["drag_fps"] > 0
    assert "median" in live.table(r)[1]
