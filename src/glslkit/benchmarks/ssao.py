"""SSAO cost per pass at 1080p: G-buffer, AO (fragment or compute) at N samples, the two blur
passes and the composite, each timed on its own (GPU timer where trustworthy, wall clock with
finish() around each pass otherwise).

The baseline, in the same pipeline and run: a full-screen pass that reads the depth buffer once
and writes one r16f value, the floor any screen-space pass pays at this size. AO's cost over it
is what the samples cost.
"""

from __future__ import annotations

import statistics
from typing import Any

from ..demos import ssao
from ..gpu import Context
from ..pipeline import Pass

TITLE = "SSAO at 1920x1080 (--size H for 16:9 at H rows): ms per pass, N = 8, 16, 32, 64 samples, fragment vs compute AO"
SAMPLES = (8, 16, 32, 64)

_FLOOR = """
-- Fragment
uniform sampler2D gDepth;
out float v;
void main() { v = texelFetch(gDepth, ivec2(gl_FragCoord.xy), 0).r; }
"""


def run(gpu: Context, size: int = 1080, samples: tuple[int, ...] = SAMPLES,
        repeats: int = 5) -> dict[str, Any]:  # fmt: skip

    shape = (round(size * 16 / 9), size)
    rows = []
    with gpu.effect(source=_FLOOR) as floor:
        for compute in (False, True):
            for n in samples:
                pipe, made = ssao.pipeline(gpu, shape, samples=n, compute=compute)
                try:
                    pipe.add(Pass("floor", floor, None, {"v": "r16f"}, {"gDepth": "gbuffer.depth"}))
                    pipe.run(timed=True)  # warm-up: programs linked, targets made
                    runs = []
                    for _ in range(repeats):
                        pipe.run(timed=True)
                        runs.append(dict(pipe.timings))
                    ms = {k: statistics.median(r[k] for r in runs) * 1e3 for k in runs[0]}
                finally:
                    pipe.release()
                    for obj in reversed(made):
                        obj.release()
                ms["ao+blur"] = ms["ao"] + ms["blurX"] + ms["blurY"]
                ms["total"] = sum(v for k, v in ms.items() if k not in ("floor", "ao+blur"))
                rows.append({"ao": "compute" if compute else "fragment", "samples": n, "ms": ms})
    return {
        "benchmark": "ssao", "renderer": gpu.caps.renderer, "width": shape[0], "height": shape[1],
        "timer": "gpu timer" if gpu.caps.timer_trustworthy else "wall clock + finish() per pass",
        "repeats": repeats, "rows": rows,
    }  # fmt: skip


def table(r: dict[str, Any]) -> list[str]:
    cols = ("gbuffer", "ao", "blurX", "blurY", "composite", "total", "ao+blur", "floor")
    out = [
        f"renderer: {r['renderer']}  ({r['width']}x{r['height']}, {r['timer']}, median of {r['repeats']})",
        f"{'AO pass':<9} {'N':>3} " + " ".join(f"{c:>9}" for c in cols) + f" {'AO/floor':>9}",
    ]
    for row in r["rows"]:
        ms = row["ms"]
        ratio = ms["ao"] / ms["floor"] if ms["floor"] > 0 else float("nan")
        out.append(
            f"{row['ao']:<9} {row['samples']:>3} "
            + " ".join(f"{ms[c]:>9.3f}" for c in cols)
            + f" {ratio:>8.1f}x"
        )
    out.append(
        "ms per pass; floor = one depth fetch per pixel, the baseline any full-screen pass pays"
    )
    return out
