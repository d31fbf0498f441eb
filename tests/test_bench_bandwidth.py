"""The bandwidth figure `bench life` divides by: two ways of copying, each checked."""

from __future__ import annotations

import math

import pytest

from glslkit.benchmarks import _bandwidth, life
from glslkit.errors import GlslkitError


def test_bandwidth_is_the_faster_of_two_checked_copies(gpu):
    bw = _bandwidth.measure(gpu, nbytes=3 << 20, repeats=2)
    assert set(bw["ways"]) == {"compute-shader copy", "glCopyBufferSubData"}
    assert all(math.isfinite(v) and v > 0 for v in bw["ways"].values())
    assert bw["bytes_per_s"] == max(bw["ways"].values()) == bw["ways"][bw["by"]]
    assert bw["bytes"] == 3 << 20


def test_a_copy_that_leaves_the_destination_unlike_the_source_gives_no_figure(
    gpu, monkeypatch, tmp_path
):
    """A kernel that stops a vector short (count - 1) leaves the last 16 bytes unset: the check
    at the end of the buffer sees it, and the measurement refuses to give a figure."""
    from glslkit._resources import read_shader

    broken = tmp_path / "copy.glsl"
    broken.write_text(read_shader("benchmarks/copy.glsl").replace("i < count;", "i + 1u < count;"))
    monkeypatch.setattr(_bandwidth, "load_shader", lambda name: broken)
    with pytest.raises(GlslkitError, match="compute-shader copy .* unlike the source"):
        _bandwidth.measure(gpu, nbytes=1 << 20, repeats=1)


def test_the_life_table_names_both_copies_and_explains_a_share_above_the_copies(gpu):
    result = life.run(gpu, size=32, steps=2, variants=("compute",))
    text = "\n".join(life.table(result))
    assert "measured bandwidth:" in text and "glCopyBufferSubData" in text
    assert "compute-shader copy" in text
    assert "floor of this card's bandwidth" not in text  # 32^2 cells move far less than a copy
    result["rows"][0]["bandwidth_fraction"] = 2.4  # as an H200's compute variant showed
    assert "floor of this card's bandwidth" in "\n".join(life.table(result))
