"""Found by a newcomer pass over tutorial-style shaders (this round): each case as it broke."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from glslkit.cli import main

SAXPY = """#version 430
layout(local_size_x = 8) in;
layout(std430, binding = 0) readonly buffer InX { float x[]; };
layout(std430, binding = 1) buffer InOutY { float y[]; };
uniform float a;
uniform uint n;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < n) y[i] = a * x[i] + y[i];
}
"""


def _write(path: Path, text: str) -> str:
    path.write_text(text)
    return str(path)


def test_dispatch_refuses_a_plain_uniform_left_unset(gpu, tmp_path, capsys):
    """`dispatch saxpy.comp` without --set ran with a = 0 and n = 0 and left y as it was, exit
    0; render refuses the same. A compute shader fills no uniform by convention."""
    comp = _write(tmp_path / "saxpy.comp", SAXPY)
    x, y = np.arange(16, dtype=np.float32), np.ones(16, np.float32)
    np.save(tmp_path / "x.npy", x)
    np.save(tmp_path / "y.npy", y)
    base = ["dispatch", comp, "--buffer", f"InX={tmp_path / 'x.npy'}", "--buffer",
            f"InOutY={tmp_path / 'y.npy'}", "--out", f"InOutY={tmp_path / 'o.npy'}"]  # fmt: skip
    assert main(base) == 1
    err = capsys.readouterr().err
    assert f"{comp}:5: error: uniforms not set: float a, uint n." in err, err
    assert not (tmp_path / "o.npy").exists()
    assert main([*base, "--set", "a=2", "--set", "n=12"]) == 0
    want = y.copy()
    want[:12] += 2 * x[:12]
    np.testing.assert_allclose(np.load(tmp_path / "o.npy"), want)
    capsys.readouterr()
