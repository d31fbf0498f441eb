"""Live preview latency: from saving the effect to the new frame on screen in a real browser
(Chromium through Playwright), and frames per second while dragging the camera.

`glslkit watch --serve` runs as its own process, as a user runs it; each save writes the file
(a comment changes, so the compile is real), and the time is taken from just before the write
to the browser's load of the new frame's image. The baseline, in this process: the same effect
compiled, drawn and read back with no server, page or file watching: the floor of a reload.
"""

from __future__ import annotations

import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from .. import geometry
from .._resources import load_shader
from ..errors import MissingDependency, UsageError
from ..gpu import Context

TITLE = "watch --serve: save-to-frame latency in Chromium (median of 20 saves), fps while dragging"


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        if shutil.which(name):
            return shutil.which(name)  # type: ignore[return-value]
    raise MissingDependency(
        "bench live needs Chromium (apt-get install chromium) and playwright (pip install playwright)"
    )


def run(
    gpu: Context, size: int = 512, saves: int = 20, drag_seconds: float = 2.0
) -> dict[str, Any]:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise MissingDependency("bench live needs playwright: pip install playwright") from None
    exe = _chromium()
    text = Path(load_shader("demos/icosphere.glsl")).read_text()
    uniforms = {"innerTess": 4.0, "outerTess": 4.0}
    # every save is new text, as a person's edit is: no driver shader cache hit
    nonce = f"{time.time_ns():x}"
    # the floor: compile + draw + read in this process
    floor = []
    mesh = geometry.icosahedron()
    with gpu.target((size, size)) as target:
        for i in range(saves):
            t0 = time.perf_counter()
            with gpu.effect(source=text + f"\n// {nonce} {i}\n") as fx:
                target.clear()
                target.draw(fx, mesh, uniforms=uniforms)
                target.read()
            floor.append((time.perf_counter() - t0) * 1e3)
    with tempfile.TemporaryDirectory(prefix="glslkit-live-") as tmp:
        path = Path(tmp) / "icosphere.glsl"
        path.write_text(text)
        device = "llvmpipe" if gpu.caps.is_software else os.environ.get("GLSLKIT_DEVICE", "auto")
        proc = subprocess.Popen(
            [sys.executable, "-m", "glslkit", "watch", str(path), "--set", "innerTess=4",
             "--set", "outerTess=4", "--size", f"{size}x{size}", "--serve", "0",
             "--device", device, "--duration", "600"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
            env=dict(os.environ, PYTHONUNBUFFERED="1"),
        )  # fmt: skip
        try:
            url = None
            for line in proc.stdout:  # type: ignore[union-attr]
                m = re.search(r"serving (http://\S+)", line)
                if m:
                    url = m.group(1)
                    break
            if url is None:
                raise UsageError("glslkit watch --serve printed no URL")
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=exe, args=["--no-sandbox"])
                page = browser.new_page(viewport={"width": size + 420, "height": size + 160})
                page.goto(url)
                page.wait_for_function("() => window.glslkit.frames.length > 0", timeout=60_000)
                renderer = page.evaluate("() => window.glslkit.state.renderer")
                latencies = []
                for i in range(saves):
                    n = page.evaluate("() => window.glslkit.frames.length")
                    time.sleep(0.15)  # a person's pause between saves; the watcher is idle
                    t0 = time.time() * 1e3
                    path.write_text(text + f"\n// {nonce} save {i}\n")
                    page.wait_for_function(
                        "n => window.glslkit.frames.length > n", arg=n, timeout=60_000
                    )
                    shown = page.evaluate("() => window.glslkit.frames.at(-1).shown")
                    latencies.append(shown - t0)
                # dragging: frames the page showed per second while the mouse moves
                box = page.locator("#frame").bounding_box()
                assert box is not None
                x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
                page.mouse.move(x, y)
                page.mouse.down()
                n0 = page.evaluate("() => window.glslkit.frames.length")
                t0 = time.perf_counter()
                k = 0
                while time.perf_counter() - t0 < drag_seconds:  # 60 moves/s, as a mouse sends
                    k += 1
                    page.mouse.move(x + 120 * ((k % 40) / 40 - 0.5), y)
                    lag = t0 + k / 60 - time.perf_counter()
                    if lag > 0:
                        time.sleep(lag)
                elapsed = time.perf_counter() - t0
                n1 = page.evaluate("() => window.glslkit.frames.length")
                page.mouse.up()
                browser.close()
        finally:
            proc.terminate()
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
    return {
        "benchmark": "live", "renderer": renderer, "size": size, "saves": saves,
        "latency_ms": latencies, "median_ms": statistics.median(latencies),
        "p90_ms": sorted(latencies)[int(0.9 * (len(latencies) - 1))],
        "floor_ms": statistics.median(floor), "drag_fps": (n1 - n0) / elapsed,
        "drag_moves_per_s": k / elapsed,
    }  # fmt: skip


def table(r: dict[str, Any]) -> list[str]:
    return [
        f"renderer: {r['renderer']}  (icosphere, {r['size']}x{r['size']}, Chromium via Playwright)",
        f"{'save -> new frame in the browser':<44} median {r['median_ms']:7.1f} ms, p90 {r['p90_ms']:.1f} ms "
        f"({r['saves']} saves; goal < 150 ms)",
        f"{'baseline: compile + draw + read in-process':<44} median {r['floor_ms']:7.1f} ms "
        f"(x{r['median_ms'] / r['floor_ms']:.2f})",
        f"{'dragging the camera':<44} {r['drag_fps']:7.1f} frames/s shown "
        f"({r['drag_moves_per_s']:.0f} mouse moves/s)",
    ]
