"""Every effect the project ships (examples/ and the package's demos and Life shaders) compiles."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "src" / "glslkit"
# #include'd pieces, and blocks.glsl, a declarations file for `glslkit layout` (tested there)
FRAGMENTS = {
    "fullscreen_vertex.glsl",
    "lifeword.glsl",
    "lifesum.glsl",
    "blocks.glsl",
    "ao_common.glsl",
    "patch_vertex.glsl",
    "layered_shade.glsl",
    "update.glsl",
}
EFFECTS = sorted(
    [*ROOT.glob("examples/*.glsl"), *ROOT.glob("examples/*.comp"), *ROOT.glob("examples/*.frag"), *PACKAGE.glob("demos/*.glsl"), *PACKAGE.glob("demos/*/*.glsl"), *PACKAGE.glob("life/*.glsl"),
     *PACKAGE.glob("benchmarks/*.glsl")],
    key=lambda p: str(p),
)  # fmt: skip


@pytest.mark.parametrize(
    "path",
    [p for p in EFFECTS if p.name not in FRAGMENTS],
    ids=lambda p: f"{p.parent.name}/{p.name}",
)
def test_shipped_effect_compiles_and_links(gpu, path):
    with gpu.effect(path) as fx:
        assert fx.stages
        assert not any(n.startswith("gl_") for n in fx.attributes)
