"""The README's picture of `glslkit watch --serve`: the icosphere page, a slider moved, then a
broken save showing its error over the last good frame. Run: .venv/bin/python tools/screenshot_live.py"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from PIL import Image
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "img" / "watch_serve.png"


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        fx = Path(tmp) / "icosphere.glsl"
        text = (ROOT / "examples" / "icosphere.glsl").read_text()
        fx.write_text(text)
        proc = subprocess.Popen([sys.executable, "-m", "glslkit", "watch", fx.name, "--set", "innerTess=3",
                                 "--set", "outerTess=3", "--size", "420x420", "--serve", "0", "--duration", "120"],
                                stdout=subprocess.PIPE, text=True, cwd=tmp)  # fmt: skip
        url = None
        for line in proc.stdout:
            m = re.search(r"serving (http://\S+)", line)
            if m:
                url = m.group(1)
                break
        try:
            with sync_playwright() as pw:
                exe = shutil.which("chromium") or shutil.which("chromium-browser")
                b = pw.chromium.launch(executable_path=exe, args=["--no-sandbox"])
                page = b.new_page(viewport={"width": 820, "height": 520})
                page.goto(url)
                page.wait_for_function("() => window.glslkit.frames.length > 0")
                page.fill('.control[data-name="innerTess"] input[type=range]', "6")
                page.wait_for_function("() => window.glslkit.frames.length > 1")
                broken = text.replace("normalize(", "normalise(", 1)
                fx.write_text(broken)
                page.wait_for_selector("#error:not([hidden])")
                time.sleep(0.3)
                page.screenshot(path=str(OUT))
                b.close()
        finally:
            proc.terminate()
    img = Image.open(OUT).convert("RGB")
    img.save(OUT, optimize=True)
    print(f"wrote {OUT} {img.size}")


if __name__ == "__main__":
    main()
