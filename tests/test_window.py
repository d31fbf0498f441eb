"""watch --window under Xvfb: a real X server, a real glfw window, key presses sent by xdotool
through the X server (XTEST), the window's pixels read back from its own framebuffer."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

import glslkit as gk
from glslkit.cli import create_parser, main

pytestmark = pytest.mark.slow  # `make check` leaves these out; `make test` runs them

ROOT = Path(__file__).resolve().parents[1]
ICOSPHERE = str(ROOT / "examples" / "icosphere.glsl")


@pytest.fixture(scope="module")
def display():
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("no Xvfb on this machine (apt-get install xvfb; make test installs it as root)")
    pytest.importorskip("glfw", reason="glfw is not installed (pip install glfw)")
    # -displayfd: the server picks a free display and says which (parallel test workers
    # each get their own)
    read, write = os.pipe()
    proc = subprocess.Popen([xvfb, "-displayfd", str(write), "-screen", "0", "800x600x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, pass_fds=(write,))  # fmt: skip
    os.close(write)
    text = b""
    deadline = time.monotonic() + 20
    while not text.endswith(b"\n"):
        if proc.poll() is not None or time.monotonic() > deadline:
            pytest.fail("Xvfb did not start")
        chunk = os.read(read, 16)
        if not chunk:
            break
        text += chunk
    os.close(read)
    n = int(text.strip())
    old = os.environ.get("DISPLAY")
    os.environ["DISPLAY"] = f":{n}"
    yield f":{n}"
    if old is None:
        os.environ.pop("DISPLAY", None)
    else:
        os.environ["DISPLAY"] = old
    proc.terminate()
    proc.wait(10)


def xdotool(*args: str) -> None:
    if shutil.which("xdotool") is None:
        pytest.skip("no xdotool to send key presses (apt-get install xdotool)")
    subprocess.run(["xdotool", *args], check=True, timeout=20, capture_output=True)


@pytest.fixture
def window(display):
    from glslkit.live._window import LiveWindow

    made = []

    def open_window(*argv: str) -> LiveWindow:
        from glslkit.cli._job import job_from_args

        args = create_parser("watch").parse_args(["watch", *argv, "--window"])
        gpu = gk.Context(device="llvmpipe")
        win = LiveWindow(gpu, job_from_args(args))
        made.append((win, gpu))
        for _ in range(3):
            win.step()
        return win

    yield open_window
    for win, gpu in made:
        win.close()
        gpu.release()


def press(win, key: str, until) -> None:
    """A key press through the X server to the window, then events until `until()` holds."""
    wid = subprocess.run(["xdotool", "search", "--name", "^glslkit"], capture_output=True,
                         text=True, timeout=20).stdout.split()  # fmt: skip
    assert wid, "the window is not on the X server"
    xdotool("windowfocus", "--sync", wid[-1], "key", key)
    deadline = time.monotonic() + 20
    while not until():
        assert time.monotonic() < deadline, f"{key}: nothing changed"
        win.step(0.02)


def driver_primitives(inner: float, outer: float) -> int:
    with gk.Context(device="llvmpipe") as gpu, gpu.effect(ICOSPHERE) as fx:
        fx["innerTess"], fx["outerTess"] = inner, outer
        with gpu.target((64, 64)) as t:
            return t.draw(fx, gk.meshes.icosahedron(), stats=True).primitives


def test_window_shows_the_headless_render(window, tmp_path):
    win = window(ICOSPHERE, "--set", "innerTess=4", "--set", "outerTess=4", "--size", "200x150")
    shown = win.read_screen()
    out = tmp_path / "ref.png"
    assert main(["render", ICOSPHERE, "--set", "innerTess=4", "--set", "outerTess=4",
                 "--size", "200x150", "-o", str(out), "--device", "llvmpipe"]) == 0  # fmt: skip
    from PIL import Image

    ref = np.asarray(Image.open(out).convert("RGB"))
    assert shown.shape == ref.shape == (150, 200, 3)
    assert np.abs(shown.astype(int) - ref.astype(int)).max() <= 1
    assert "480 primitives" in win.title()


def test_key_presses_change_the_tessellation(window):
    win = window(ICOSPHERE, "--set", "innerTess=4", "--set", "outerTess=4", "--size", "160x120")
    s = win.session
    assert s.frame.primitives == driver_primitives(4, 4) == 480
    names = [c.name for c in s.program.controls]
    assert names[win.selected] == "innerTess"
    press(win, "Up", lambda: s.frame.primitives != 480)
    assert s.view.values["innerTess"] == 5.0
    assert s.frame.primitives == driver_primitives(5, 4)
    before = win.read_screen()
    press(win, "Tab", lambda: names[win.selected] == "outerTess")
    press(
        win,
        "Up",
        lambda: (
            s.view.values.get("outerTess") == 5.0 and s.frame.primitives == driver_primitives(5, 5)
        ),
    )
    press(win, "w", lambda: s.view.wireframe)
    win.step()
    after = win.read_screen()
    from glslkit.source import WIRE_COLOUR

    def lines(img: np.ndarray) -> np.ndarray:
        return (np.abs(img.astype(int) - np.round(np.asarray(WIRE_COLOUR[:3]) * 255)) <= 2).all(-1)

    amber = lines(after)
    assert amber.sum() > 200 and lines(before).sum() == 0  # the overlay's edges, in its colour
    assert (after[~amber] == before[~amber]).mean() > 0.9  # over the same shaded picture


def test_no_display_exits_3_and_says_serve(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["watch", ICOSPHERE, "--window"]) == 3
    err = capsys.readouterr().err
    assert "--serve" in err and "display" in err
