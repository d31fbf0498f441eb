"""watch --serve in a real browser (the system's Chromium driven by Playwright) and its security.

Each test starts `glslkit watch --serve 0` as a process, as a user would, on a copy of an effect
in tmp_path, and looks at the page: the frame the browser shows (its pixels read back from the
page), errors after a broken save, the fix, a slider, a drag.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from http.server import BaseHTTPRequestHandler, HTTPServer
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glslkit.cli import main

from ._devices import slow_frames

pytestmark = pytest.mark.slow  # `make check` leaves these out; `make test` runs them

ROOT = Path(__file__).resolve().parents[1]

# LearnOpenGL's naming: aPos/aNormal, model/view/projection, FragColor
CUBE = """\
#version 410 core
-- Vertex
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;
out vec3 Normal;
void main() {
    Normal = mat3(model) * aNormal;
    gl_Position = projection * view * model * vec4(aPos, 1.0);
}
-- Fragment
in vec3 Normal;
out vec4 FragColor;
uniform vec3 objectColor; // color
uniform float brightness; // [0, 2]
void main() {
    float d = max(dot(normalize(Normal), normalize(vec3(0.3, 1.0, 0.5))), 0.0);
    FragColor = vec4(objectColor * (0.25 + 0.75 * d) * brightness, 1.0);
}
"""

BROKEN_LINE = 20  # the line of the fragment's FragColor statement, which the broken save breaks


def chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("playwright is not installed (pip install playwright; make test installs it)")
    exe = chromium()
    if exe is None:
        pytest.skip(
            "no Chromium on this machine (apt-get install chromium; make test installs it as root)"
        )
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=exe, args=["--no-sandbox", "--disable-gpu"])
        yield b
        b.close()


class Watch:
    """A `glslkit watch --serve` process and its URL, on the suite's device (GLSLKIT_DEVICE)
    or the one given."""

    def __init__(self, args: list[str], cwd: Path, device: str | None = None):
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        if device:
            env["GLSLKIT_DEVICE"] = device
        self.proc = subprocess.Popen([sys.executable, "-m", "glslkit", "watch", *args, "--duration", "300"],
                                     cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)  # fmt: skip
        self.lines: list[str] = []
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            self.lines.append(line)
            m = re.search(r"serving (http://\S+)", line)
            if m:
                self.url = m.group(1).replace("//0.0.0.0:", "//127.0.0.1:")
                page = self.get("/", token=False)[1].decode()
                self.token = re.search(r'name="glslkit-token" content="([^"]+)"', page).group(1)
                return
        self.proc.kill()
        raise AssertionError(f"no URL printed: {self.lines} {self.proc.stderr.read()}")

    def get(self, path: str, headers: dict | None = None, method: str = "GET",
            data: bytes | None = None, token: bool = True):  # fmt: skip
        """A request as the page makes it (with the session token unless token=False)."""
        headers = dict(headers or {})
        if token and getattr(self, "token", None):
            headers.setdefault("X-Glslkit-Token", self.token)
        req = urllib.request.Request(
            self.url.rstrip("/") + path, headers=headers, method=method, data=data
        )
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as e:
            return e.code, e.read()

    def state(self) -> dict:
        return json.loads(self.get("/state")[1])

    def close(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


@pytest.fixture
def watch(tmp_path):
    started = []

    def start(*args: str) -> Watch:
        w = Watch(list(args), tmp_path)
        started.append(w)
        return w

    yield start
    for w in started:
        w.close()


def shown_pixels(page) -> np.ndarray:
    """The frame as the page shows it: the <img> drawn into a canvas and read back."""
    data = page.evaluate("""() => {
        const img = document.getElementById('frame');
        const c = document.createElement('canvas');
        c.width = img.naturalWidth; c.height = img.naturalHeight;
        c.getContext('2d').drawImage(img, 0, 0);
        return c.toDataURL('image/png');
    }""")
    return np.asarray(
        Image.open(io.BytesIO(base64.b64decode(data.split(",", 1)[1]))).convert("RGB")
    )


def frame_id(page) -> int:
    return int(page.get_attribute("#frame", "data-frame") or 0)


def wait_new_frame(page, after: int, timeout: float = 30_000) -> int:
    page.wait_for_function("n => Number(document.getElementById('frame').dataset.frame || 0) > n",
                           arg=after, timeout=timeout)  # fmt: skip
    return frame_id(page)


def headless(effect: Path, out: Path, *args: str) -> np.ndarray:
    assert main(["render", str(effect), "-o", str(out), "--device", "llvmpipe", *args]) == 0
    return np.asarray(Image.open(out).convert("RGB"))


def test_page_frame_error_fix_slider_drag(browser, watch, tmp_path):
    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE)
    w = watch(str(fx), "--mesh", "cube", "--size", "160x120", "--set", "objectColor=1,0.5,0.25",
              "--set", "brightness=1", "--serve", "0")  # fmt: skip
    page = browser.new_page()
    page.goto(w.url)
    first = wait_new_frame(page, 0)
    # the frame the browser shows is glslkit's headless render of the same effect
    ref = headless(fx, tmp_path / "ref.png", "--mesh", "cube", "--size", "160x120",
                   "--set", "objectColor=1,0.5,0.25", "--set", "brightness=1")  # fmt: skip
    seen = shown_pixels(page)
    assert seen.shape == ref.shape == (120, 160, 3)
    assert np.abs(seen.astype(int) - ref.astype(int)).max() <= 1
    assert "12 primitives" in page.inner_text("#stats")
    names = page.eval_on_selector_all(
        ".control", "els => els.map(e => [e.dataset.name, e.dataset.kind])"
    )
    assert ["objectColor", "color"] in names and ["brightness", "slider"] in names
    assert page.get_attribute('.control[data-name="brightness"] input[type=range]', "max") == "2"

    # a broken save: the error with file:line over the last good frame
    fx.write_text(CUBE.replace("FragColor = vec4(", "FragColor = vec4(undefinedThing * "))
    page.wait_for_selector("#error:not([hidden])", timeout=30_000)
    text = page.inner_text("#error")
    assert f"cube.glsl:{BROKEN_LINE}" in text and "undefinedThing" in text
    assert frame_id(page) == first  # the last good frame stays
    assert (shown_pixels(page) == seen).all()

    # the fix: a new frame, the error gone; blue now
    fx.write_text(CUBE.replace("objectColor * (", "objectColor.bgr * ("))
    after_fix = wait_new_frame(page, first)
    page.wait_for_selector("#error", state="hidden")
    fixed = shown_pixels(page)
    lit = ref.sum(-1) > 30
    assert (
        fixed[lit][:, 2].mean() > fixed[lit][:, 0].mean() + 40
    )  # blue over red, was red over blue
    assert ref[lit][:, 0].mean() > ref[lit][:, 2].mean() + 40

    # a slider: brightness 1 -> 0.5 halves the picture, no recompile
    page.fill('.control[data-name="brightness"] input[type=range]', "0.5")
    dimmed_id = wait_new_frame(page, after_fix)
    page.wait_for_function(
        "() => window.glslkit.state.controls.find(c => c.name == 'brightness').value == 0.5"
    )
    dimmed_id = wait_new_frame(page, dimmed_id - 1)
    dimmed = shown_pixels(page)
    ratio = dimmed[lit].astype(float).sum() / fixed[lit].astype(float).sum()
    assert 0.45 < ratio < 0.56
    assert w.state()["controls"][1]["value"] in (0.5, [0.5]) or any(
        c["name"] == "brightness" and c["value"] == 0.5 for c in w.state()["controls"]
    )

    # drag to orbit: the azimuth follows the mouse and the picture turns
    box = page.locator("#frame").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for i in range(1, 11):
        page.mouse.move(x + 10 * i, y)
    page.mouse.up()
    page.wait_for_function("() => Math.abs(window.glslkit.state.camera.azimuth - (30 - 40)) < 0.01")
    before = frame_id(page)
    wait_new_frame(page, before - 1)
    page.wait_for_function(
        "n => Number(document.getElementById('frame').dataset.frame) >= n",
        arg=w.state()["frame"]["id"],
    )
    turned = shown_pixels(page)
    ref_turned = headless(tmp_path / "cube.glsl", tmp_path / "turned.png", "--mesh", "cube",
                          "--size", "160x120", "--set", "objectColor=1,0.5,0.25", "--set",
                          "brightness=0.5", "--orbit=-10,20")  # fmt: skip
    assert np.abs(turned.astype(int) - ref_turned.astype(int)).max() <= 1
    assert np.abs(turned.astype(int) - dimmed.astype(int)).max() > 20
    page.close()


def test_two_tabs_and_outputs(browser, watch, tmp_path):
    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE)
    w = watch(
        str(fx), "--mesh", "cube", "--size", "64", "--set", "objectColor=1,1,1", "--serve", "0"
    )
    a, b = browser.new_page(), browser.new_page()
    a.goto(w.url)
    b.goto(w.url)
    fa, fb = wait_new_frame(a, 0), wait_new_frame(b, 0)
    assert "brightness" in a.inner_text("#defaulted")  # no value given: said so, started from 1
    fx.write_text(CUBE.replace("0.25 + 0.75 * d", "0.5 + 0.5 * d"))
    wait_new_frame(a, fa)
    wait_new_frame(b, fb)
    assert a.eval_on_selector_all("#output option", "os => os.map(o => o.value)") == [
        "color",
        "depth",
    ]
    a.select_option("#output", "depth")
    a.wait_for_function("() => document.getElementById('frame').dataset.output == 'depth'")
    depth = shown_pixels(a)
    assert depth[0, 0, 0] == 255 and depth[32, 32, 0] < 255  # the far plane, the cube nearer
    a.close()
    b.close()


def test_cross_origin_refused_in_the_browser(browser, watch, tmp_path):
    """A page from another origin can neither read the frames nor change a uniform."""
    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE)
    w = watch(str(fx), "--mesh", "cube", "--size", "64", "--set", "objectColor=1,1,1", "--set",
              "brightness=1", "--serve", "0")  # fmt: skip

    class Evil(BaseHTTPRequestHandler):
        def do_GET(self):
            body = b"<!doctype html><title>elsewhere</title>"
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *a):
            pass

    evil = HTTPServer(("127.0.0.1", 0), Evil)
    threading.Thread(target=evil.serve_forever, daemon=True).start()
    try:
        page = browser.new_page()
        page.goto(f"http://localhost:{evil.server_address[1]}/")
        result = page.evaluate(
            """async (url) => {
                const out = {};
                try { const r = await fetch(url + 'state'); out.read = r.status; }
                catch (e) { out.read = 'blocked'; }
                // a 'simple' cross-origin POST needs no preflight: the server itself must refuse it
                const r = await fetch(url + 'command', {method: 'POST', mode: 'no-cors',
                    headers: {'Content-Type': 'text/plain'},
                    body: JSON.stringify({op: 'set', name: 'brightness', value: 0})});
                return out;
            }""",
            w.url,
        )
        assert result["read"] == "blocked"
        time.sleep(0.5)
        assert all(c["value"] != 0 for c in w.state()["controls"] if c["name"] == "brightness")
        page.close()
    finally:
        evil.shutdown()


def test_server_security(watch, tmp_path):
    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE)
    (tmp_path / "secret.txt").write_text("not for the page")
    w = watch(
        str(fx), "--mesh", "cube", "--size", "32", "--set", "objectColor=1,1,1", "--serve", "0"
    )
    port = w.url.rsplit(":", 1)[1].strip("/")
    assert w.get("/state")[0] == 200
    assert w.get("/state", {"Origin": "http://evil.example"})[0] == 403
    assert w.get("/state", {"Host": f"evil.example:{port}"})[0] == 403  # DNS rebinding
    assert w.get("/state", {"Sec-Fetch-Site": "cross-site", "Sec-Fetch-Mode": "cors"})[0] == 403
    ok = w.get("/", {"Sec-Fetch-Site": "cross-site", "Sec-Fetch-Mode": "navigate"})
    assert ok[0] == 200  # following a link to the page is fine; reading it from elsewhere is not
    post = {"Content-Type": "application/json"}
    body = json.dumps({"op": "set", "name": "brightness", "value": 0.25}).encode()
    assert w.get("/command", post | {"Origin": "http://evil.example"}, "POST", body)[0] == 403
    assert w.get("/command", {"Content-Type": "text/plain"}, "POST", body)[0] == 415
    assert w.get("/command", post, "OPTIONS")[0] == 403
    # without the session token (which only the served page holds) the API answers nothing
    for path in ("/state", "/events", "/frame/FragColor.png"):
        assert w.get(path, token=False)[0] == 403, path
    assert w.get("/command", post, "POST", body, token=False)[0] == 403
    assert w.get("/state", {"X-Glslkit-Token": "guess"}, token=False)[0] == 403
    # no path reaches the file system, however it is spelled
    import http.client

    for path in ("/../secret.txt", "/frame/../../secret.txt", "/%2e%2e/secret.txt",
                 "/frame/..%2f..%2fsecret.txt.png", "/static/page.js", "/cube.glsl",
                 "/frame/%2e%2e%2fcube.glsl.png", "//etc/passwd"):  # fmt: skip
        conn = http.client.HTTPConnection("127.0.0.1", int(port), timeout=5)
        conn.request("GET", path, headers={"X-Glslkit-Token": w.token})  # sent as written
        r = conn.getresponse()
        text = r.read()
        assert r.status == 404, (path, r.status)
        assert b"not for the page" not in text and b"#version" not in text
        conn.close()
    # a command with a bad value is an error on the page, not a dead server
    assert (
        w.get(
            "/command", post, "POST", json.dumps({"op": "set", "name": "nope", "value": 1}).encode()
        )[0]
        == 204
    )
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not w.state()["message"]:
        time.sleep(0.05)
    assert "nope" in w.state()["message"]
    assert w.get("/command", post, "POST", b"{not json")[0] == 400


def test_binding_elsewhere_needs_the_flag(tmp_path, capsys):
    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE)
    assert main(["watch", str(fx), "--serve", "0.0.0.0:0"]) == 2
    err = capsys.readouterr().err
    assert "--allow-remote" in err and "ssh -L" in err
    assert main(["watch", str(fx), "--serve", "nonsense:port"]) == 2
    assert main(["watch", str(fx)]) == 2  # neither -o, --serve nor --window
    assert main(["watch", str(fx), "--serve", "0", "--window"]) == 2


def test_allow_remote_warns(tmp_path):
    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE)
    r = subprocess.run([sys.executable, "-m", "glslkit", "watch", str(fx), "--mesh", "cube", "--set",
                        "objectColor=1,1,1", "--serve", "0.0.0.0:0", "--allow-remote", "--duration", "0.5"],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "warning: serving on 0.0.0.0" in r.stderr
    assert "serving http://0.0.0.0:" in r.stdout


def test_pipeline_file_is_served_with_every_pass(watch, tmp_path):
    toml = ROOT / "examples" / "ssao.toml"
    w = watch(str(toml), "--size", "96x72", "--serve", "0")
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (w.state().get("frame") or {}).get("id"):
        time.sleep(0.1)
    s = w.state()
    assert (
        s["outputs"][0] == "composite.color"
        and "ao.ao" in s["outputs"]
        and "gbuffer.depth" in s["outputs"]
    )
    from glslkit.geometry import ssao_scene

    triangles = (
        len(ssao_scene().mesh().indices) // 3
    )  # the gbuffer's mesh, then 4 full-screen passes
    assert s["frame"]["primitives"] == triangles + 4  # was always 0 for a pipeline
    names = [c["name"] for c in s["controls"]]
    assert "samples" in names and "radius" in names
    assert "direction" not in names  # set per pass by the file (blurX, blurY): not one control
    status, png = w.get("/frame/ao.ao.png")
    assert status == 200 and png[:8] == b"\x89PNG\r\n\x1a\n"


def test_debug_records_reach_the_page_state(watch, tmp_path):
    fx = tmp_path / "p.glsl"
    fx.write_text(
        CUBE.replace("    FragColor = vec4(", '    printf("d=%.3f", d);\n    FragColor = vec4(', 1)
    )
    w = watch(str(fx), "--mesh", "cube", "--size", "32", "--set", "objectColor=1,1,1", "--set", "brightness=1",
              "--debug", "--pixel", "16,16", "--serve", "0")  # fmt: skip
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (w.state().get("frame") or {}).get("id"):
        time.sleep(0.1)
    printed = w.state()["printed"]
    assert (
        "fragment pixel (16, 16)" in printed and "p.glsl:20: d=" in printed
    )  # front and back faces both shade it


def test_allow_remote_answers_only_to_the_names_it_was_given(tmp_path):
    """After DNS rebinding a page from attacker.example is 'same-origin' by name: the server
    must refuse the name (item 1 of issue 26), and still want the token."""
    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE)
    w = Watch([str(fx), "--mesh", "cube", "--size", "16", "--set", "objectColor=1,1,1",
               "--serve", "0.0.0.0:0", "--allow-remote", "gpu-box.example"], tmp_path)  # fmt: skip
    try:
        port = w.url.rsplit(":", 1)[1].strip("/")
        evil = {"Host": f"attacker.example:{port}", "Origin": f"http://attacker.example:{port}"}
        assert w.get("/state", evil)[0] == 403
        assert w.get("/", evil, token=False)[0] == 403
        body = json.dumps({"op": "set", "name": "brightness", "value": 0.9}).encode()
        assert (
            w.get("/command", evil | {"Content-Type": "application/json"}, "POST", body)[0] == 403
        )
        named = {"Host": f"gpu-box.example:{port}"}
        assert w.get("/state", named)[0] == 200  # the name it was given, with the token
        assert w.get("/state", named, token=False)[0] == 403
    finally:
        w.close()


def _post(w: Watch, command: object, raw: bytes | None = None) -> int:
    body = raw if raw is not None else json.dumps(command).encode()
    return w.get("/command", {"Content-Type": "application/json"}, "POST", body)[0]


def test_the_server_lives_through_bad_commands_and_bad_saves(tmp_path):
    """Item 7 and 8 of issue 26: NaN, infinities, deep nesting, a huge range comment and a
    broken save each leave the session running; a draw's error goes with the next good frame."""
    fx = tmp_path / "cube.glsl"
    fx.write_text(CUBE.replace("uniform float brightness; // [0, 2]",
                               "uniform float brightness; // [-1e308, 1e308]"))  # fmt: skip
    w = Watch([str(fx), "--mesh", "cube", "--size", "16", "--set", "objectColor=1,1,1",
               "--serve", "0"], tmp_path)  # fmt: skip
    try:
        assert w.state()["controls"]  # the huge range did not end the start
        raw = [b'{"op": "camera", "azimuth": NaN}', b'{"op": "time", "value": 1e999}',
               b'{"op": "set", "name": "brightness", "value": NaN}',
               b'{"op": "mouse", "value": [Infinity, 0]}']  # fmt: skip
        for body in raw:  # refused with 400 and why, before the session sees them
            status, why = w.get("/command", {"Content-Type": "application/json"}, "POST", body)
            assert status == 400 and b"finite" in why, (body, why)
        for command in ({"op": "play", "value": "false"}, {"op": "wireframe", "value": {"x": 1}},
                        {"op": "bogus"}, {"op": "set", "value": 1}, {"op": "mouse", "value": [1e300, 0]}):  # fmt: skip
            status, why = w.get("/command", {"Content-Type": "application/json"}, "POST",
                                json.dumps(command).encode())  # fmt: skip
            assert status == 400 and why.startswith(b"400 Bad Request: "), (command, why)
        assert _post(w, {"op": "time", "value": 1e9}) == 204  # kept where iFrame is an int32
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and w.state()["time"] == 0:
            time.sleep(0.05)
        assert 0 < w.state()["time"] * 30 < 2**31 and not w.state()["playing"]  # 30 fps
        assert _post(w, {"op": "set", "name": "brightness", "value": [1.0, 2.0]}) == 204
        deadline = time.monotonic() + 10  # the right shape is the program's to judge: on the page
        while time.monotonic() < deadline and not w.state()["message"]:
            time.sleep(0.05)
        assert "brightness" in w.state()["message"]
        assert _post(w, None, b"[" * 60000) == 400  # refused by depth, no traceback
        assert w.proc.poll() is None
        fx.write_text(CUBE.replace("FragColor = vec4(", "FragColor = vec4(undefined_thing, "))
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and not w.state()["error"]:
            time.sleep(0.05)
        assert w.state()["error"] and w.proc.poll() is None  # a broken save is shown, not fatal
        fx.write_text(CUBE)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and w.state()["error"]:
            time.sleep(0.05)
        assert w.state()["error"] is None
    finally:
        w.close()
    assert "Traceback" not in w.proc.stderr.read()


def test_a_long_frame_neither_freezes_the_page_nor_outlives_the_timeout(tmp_path):
    """Item 10 of issue 26: the page answers while a frame takes seconds, the frame is
    stopped at --timeout (the change undone, said on the page), and Ctrl-C ends it at once."""
    import signal

    ico = str(ROOT / "examples" / "icosphere.glsl")
    w = Watch([ico, "--size", "32", "--instances", "20000", "--set", "innerTess=1", "--set",
               "outerTess=1", "--serve", "0", "--timeout", "4"], tmp_path, slow_frames())  # fmt: skip
    try:
        first = w.state()["frame"]["id"]
        for name in ("outerTess", "innerTess"):
            assert _post(w, {"op": "set", "name": name, "value": 64}) == 204
        time.sleep(1.0)  # the renderer is deep in the long frame now
        for path in ("/state", "/", "/frame/color.png"):
            assert w.get(path)[0] == 200, path
            # answered while the frame is drawn: before its stop at --timeout is on the page
            assert w.state()["error"] is None, path
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not (w.state().get("error") or {}).get("text"):
            time.sleep(0.1)
        text = w.state()["error"]["text"]
        assert "longer than 4 s" in text and "undone" in text and "outerTess = 64" in text
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and w.state()["frame"]["id"] <= first:
            time.sleep(0.1)
        assert w.state()["frame"]["id"] > first  # a fresh renderer draws the level-1 picture
        w.proc.send_signal(signal.SIGINT)
        assert w.proc.wait(10) is not None  # ends (a hang would be TimeoutExpired)
    finally:
        w.close()


def _until(w: Watch, ok, timeout: float = 30.0) -> dict:
    """The page's state once ok(state) holds (or the last one after `timeout` seconds)."""
    deadline = time.monotonic() + timeout
    s = w.state()
    while time.monotonic() < deadline and not ok(s):
        time.sleep(0.1)
        s = w.state()
    return s


PASS_FX = """#version 330
uniform float gain;
out vec4 colour;
void main() { colour = vec4(gain * 0.5, 0.5, BLUE, 1.0); }
"""
PASS_TOML = """size = [8, 8]
[[pass]]
name = "p"
effect = "p.frag"
outputs = { colour = "rgba8" }
uniforms = { gain = 1.0 }
"""


def _blue(w: Watch) -> int:
    from io import BytesIO

    return int(np.asarray(Image.open(BytesIO(w.get("/frame/p.colour.png")[1])))[4, 4, 2])


def test_a_served_pipeline_refuses_bad_values_and_outlives_bad_saves(tmp_path):
    """Items 7 and 8 of issue 26 on a pipeline file: a value of the wrong type was kept and
    failed every frame (its error stayed after good ones, and the next save never loaded); a
    saved pipeline file with an unknown key must be shown, not end the session."""
    fx, toml = tmp_path / "p.frag", tmp_path / "p.toml"
    fx.write_text(PASS_FX.replace("BLUE", "0.25"))
    toml.write_text(PASS_TOML)
    w = Watch([str(toml), "--serve", "0"], tmp_path)
    try:
        s = _until(w, lambda s: (s.get("frame") or {}).get("id"))
        assert s["error"] is None and abs(_blue(w) - 64) <= 1
        assert _post(w, {"op": "set", "name": "gain", "value": [1, 2, 3]}) == 204
        s = _until(w, lambda s: s["message"])
        assert "gain" in s["message"] and "expected 1" in s["message"] and s["error"] is None
        fx.write_text(PASS_FX.replace("BLUE", "0.75"))  # the next save loads and draws
        s = _until(w, lambda s: abs(_blue(w) - 191) <= 1)
        assert abs(_blue(w) - 191) <= 1 and s["error"] is None
        toml.write_text(PASS_TOML.replace("outputs =", "outptus ="))
        s = _until(w, lambda s: s["error"])
        assert "did you mean 'outputs'" in s["error"]["text"] and w.proc.poll() is None
        toml.write_text(PASS_TOML)
        assert _until(w, lambda s: s["error"] is None)["error"] is None
    finally:
        w.close()
    assert "Traceback" not in w.proc.stderr.read()


ICO = ROOT / "examples" / "icosphere.glsl"


def _slowed(ico: str) -> str:
    """The icosphere at tessellation 64 whatever the page sets: seconds a frame on llvmpipe."""
    return ico.replace("= innerTess;", "= 64.0;").replace("= outerTess;", "= 64.0;")


def _ico_watch(
    tmp_path: Path, text: str, instances: str = "20000", timeout: str = "3"
) -> tuple[Path, Watch]:
    """`watch --serve` of the icosphere file `text` at 32x32, tessellation 1 from the page."""
    fx = tmp_path / "ico.glsl"
    fx.write_text(text)
    w = Watch([str(fx), "--size", "32", "--instances", instances, "--set", "innerTess=1",
               "--set", "outerTess=1", "--serve", "0", "--timeout", timeout], tmp_path,
              slow_frames())  # fmt: skip
    return fx, w


def test_a_save_that_draws_too_long_is_stopped_and_the_next_save_loads(tmp_path):
    """Item 10 of issue 26: a frame made long by a save (not by a page command) was stopped
    once, then the fresh renderer drew it again with no timeout: the page never heard, and
    neither the fix nor any command reached it."""
    ico = ICO.read_text()
    fx, w = _ico_watch(tmp_path, ico)
    try:
        first = _until(w, lambda s: (s.get("frame") or {}).get("id"))["frame"]["id"]
        slow = _slowed(ico)
        assert slow != ico
        fx.write_text(slow)
        s = _until(w, lambda s: "longer than 3 s" in ((s.get("error") or {}).get("text") or ""))
        assert "no change undone" in s["error"]["text"] and w.proc.poll() is None
        time.sleep(4)  # the fresh renderer waits for a save: no frame, no second stop
        assert "longer than 3 s" in (w.state().get("error") or {}).get("text", "")
        fx.write_text(ico)
        s = _until(w, lambda s: s["error"] is None and (s.get("frame") or {}).get("id", 0) > first)
        assert s["error"] is None and s["frame"]["id"] > first
        assert _post(w, {"op": "set", "name": "innerTess", "value": 2}) == 204  # commands flow
        _until(w, lambda s: s["frame"]["id"] > first + 1)
        assert w.state()["frame"]["id"] > first + 1
    finally:
        w.close()
    err = w.proc.stderr.read()
    assert err.count("longer than 3 s") == 1, err  # stopped once, not in a loop


def test_a_default_of_infinity_or_nan_still_gets_a_slider(gpu, tmp_path):
    """Found beside item 7: `uniform float big = 1.0e38 * 1.0e38;` never loaded in watch (an
    OverflowError drawing its slider's range) though render draws it."""
    fx = tmp_path / "inf.frag"
    # NVIDIA refuses a NaN initializer ("non constant expression", C1059); Mesa takes it
    nan = "0.0 / 0.0" if "nvidia" not in gpu.caps.vendor.lower() else "0.0"
    fx.write_text(f"#version 330\nuniform float big = 1.0e38 * 1.0e38;\nuniform float nn = {nan};\n"
                  "out vec4 c;\nvoid main() { c = vec4(min(big, 1.0), nn * 0.0, 0.0, 1.0); }\n")  # fmt: skip
    w = Watch([str(fx), "--size", "8", "--serve", "0"], tmp_path)
    try:
        s = _until(w, lambda s: (s.get("frame") or {}).get("id"))
        assert s["error"] is None and s["frame"]["id"]
        names = {c["name"] for c in s["controls"]}
        assert "big" in names
    finally:
        w.close()


def test_a_first_frame_too_long_still_serves_the_page(tmp_path):
    """Item 10 at start: a file whose first frame runs past --timeout never printed the URL
    (the server waited on that frame with no limit); now the page comes up with the stop on
    it, and the next save draws."""
    ico = ICO.read_text()
    fx, w = _ico_watch(tmp_path, _slowed(ico))
    try:
        s = _until(w, lambda s: "longer than 3 s" in ((s.get("error") or {}).get("text") or ""))
        assert "longer than 3 s" in s["error"]["text"] and w.proc.poll() is None
        fx.write_text(ico)
        s = _until(w, lambda s: s["error"] is None and (s.get("frame") or {}).get("id"))
        assert s["error"] is None and s["frame"]["id"]
    finally:
        w.close()


def test_a_stop_after_a_page_change_neither_loops_nor_misses_the_fix(tmp_path):
    """From the review of item 10's fix: the fresh renderer replayed the page's earlier change
    and took it for a new one (the slow file drawn again: a stop every --timeout), and a fix
    saved while the slow frame still ran was read at its first load but never drawn."""
    ico = ICO.read_text()
    fx, w = _ico_watch(tmp_path, ico)
    try:
        first = _until(w, lambda s: (s.get("frame") or {}).get("id"))["frame"]["id"]
        assert _post(w, {"op": "set", "name": "innerTess", "value": 2}) == 204
        changed = _until(w, lambda s: s["frame"]["id"] > first)["frame"]["id"]
        assert changed > first
        fx.write_text(_slowed(ico))
        _until(w, lambda s: "longer than 3 s" in ((s.get("error") or {}).get("text") or ""))
        time.sleep(8)  # two more --timeouts: a loop would stop it twice more
        s = w.state()
        assert "longer than 3 s" in (s["error"] or {}).get("text", ""), s
        assert s["frame"]["id"] == changed, s
        slow_again = ico.replace("= outerTess;", "= 64.0;").replace("= innerTess;", "= 64.0;")
        fx.write_text(slow_again + "\n")  # a second slow save; the fix comes while it draws
        time.sleep(1.0)
        fx.write_text(ico)
        s = _until(w, lambda s: s["error"] is None and s["frame"]["id"] > changed, timeout=40)
        assert s["error"] is None and s["frame"]["id"] > changed
    finally:
        w.close()
    assert w.proc.stderr.read().count("longer than 3 s") == 2  # once for each slow save


def test_a_slow_first_frame_does_not_hold_the_page_back(tmp_path):
    """From the verification pass (item 10): the URL came only once the first frame was
    drawn or --timeout (600 s by default) passed; now the page is served after a few seconds,
    saying the first frame is being drawn, and the frame (or its stop) follows."""
    from glslkit.live._server import FIRST_WAIT

    began = time.monotonic()
    _, w = _ico_watch(tmp_path, _slowed(ICO.read_text()), "60000", str(FIRST_WAIT + 20))
    try:
        s = w.state()
        assert time.monotonic() - began < FIRST_WAIT + 15  # long before the frame's stop
        if s.get("starting"):  # as on this 2-core box: the frame takes longer than FIRST_WAIT
            assert s["error"] is None and "first frame" in s["message"]
        else:  # a machine fast enough to draw it first
            assert s["frame"] and s["frame"]["render_ms"] < FIRST_WAIT * 1000
        page = w.get("/")[1].decode()
        assert "glslkit-token" in page
        s = _until(w, lambda s: not s.get("starting"), 60)
        assert s.get("frame") or "longer than" in (s["error"] or {}).get("text", "")
    finally:
        w.close()
