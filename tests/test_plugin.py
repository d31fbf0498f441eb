"""The pytest plugin, tested with pytester: pass, fail with diff files, bless, leaks, GL errors, skips."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest_plugins = ["pytester"]

HEADER = '''
import numpy as np
import pytest
from glslkit.testing import assert_image_close, render
SRC = """-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position, 1.0); }
-- Fragment
uniform vec4 tint;
out vec4 c;
void main() { c = tint; }
"""
'''


def _run(pytester, body: str, *args: str):
    pytester.makepyfile(test_user=HEADER + body)
    return pytester.runpytest_inprocess("-p", "no:cacheprovider", *args)


def test_a_passing_image_test_and_bless(pytester):
    body = """
def test_red(gl, tmp_path):
    img = render(gl, SRC, "fullscreen", (16, 16), {"tint": (1, 0, 0, 1)})
    assert_image_close(img, "golden/red.png", renderer=gl.caps.renderer)
"""
    missing = _run(pytester, body)
    missing.assert_outcomes(failed=1)
    assert "--glslkit-bless" in missing.stdout.str()
    _run(pytester, body, "--glslkit-bless").assert_outcomes(passed=1)
    assert (pytester.path / "golden" / "red.png").exists()
    _run(pytester, body).assert_outcomes(passed=1)


def test_a_relative_golden_is_beside_the_test_file_wherever_pytest_starts(pytester):
    """A leftover of round 2: "golden/red.png" was looked for under the folder pytest was
    started in, so a suite run from its parent folder failed (or blessed a second copy)."""
    body = """
def test_red(gl):
    img = render(gl, SRC, "fullscreen", (16, 16), {"tint": (1, 0, 0, 1)})
    assert_image_close(img, "golden/red.png", context=gl)
"""
    sub = pytester.mkdir("suite")
    (sub / "test_user.py").write_text(HEADER + body)
    args = ("-p", "no:cacheprovider", "suite/test_user.py")
    pytester.runpytest_inprocess(*args, "--glslkit-bless").assert_outcomes(passed=1)
    assert (sub / "golden" / "red.png").exists() and not (pytester.path / "golden").exists()
    pytester.runpytest_inprocess(*args).assert_outcomes(passed=1)


def _changed_after_bless(pytester, golden: str, side: int, tint: tuple[int, ...]):
    """A golden blessed red, then compared with a `tint` picture: (the test file, that run)."""
    body = f"""
def test_bless(gl):
    assert_image_close(render(gl, SRC, "fullscreen", ({side}, {side}), {{"tint": (1, 0, 0, 1)}}), "golden/{golden}")

def test_changed(gl):
    assert_image_close(render(gl, SRC, "fullscreen", ({side}, {side}), {{"tint": {tint}}}), "golden/{golden}")
"""
    _run(pytester, body, "--glslkit-bless", "-k", "bless").assert_outcomes(passed=1, deselected=1)
    result = _run(pytester, body, "-k", "changed")
    result.assert_outcomes(failed=1, deselected=1)
    return body, result


def test_a_failing_image_test_writes_the_diff_and_gives_numbers(pytester):
    _body, result = _changed_after_bless(pytester, "c.png", 16, (0, 0, 1, 1))
    out = result.stdout.str()
    assert "100.00% of pixels differ by more than 4" in out and "worst 255" in out
    failures = pytester.path / "golden" / "_failures"
    assert {p.name for p in failures.iterdir()} == {"c.actual.png", "c.golden.png", "c.diff.png"}


def test_a_leaking_test_fails_naming_the_object(pytester):
    body = """
def test_leak(gl):
    gl.target((8, 8))
"""
    result = _run(pytester, body)
    result.assert_outcomes(failed=1)  # one failure, not a pass and a teardown error
    assert "leaked 1 glslkit object(s): Target '8x8'" in result.stdout.str()


def test_leaks_of_a_second_context_and_of_raw_moderngl_objects_fail(pytester):
    body = """
import glslkit as gk

def test_second_context(gl):
    other = gk.Context()
    other.target((4, 4))

def test_raw_moderngl(gl):
    gl.mgl.buffer(reserve=64)

def test_raw_released_is_fine(gl):
    buf = gl.mgl.buffer(reserve=64)
    buf.release()
"""
    result = _run(pytester, body)
    result.assert_outcomes(failed=2, passed=1)
    out = result.stdout.str()
    assert "Target '4x4'" in out and "left 1 Context(s) open" in out
    assert "1 moderngl object(s) unreleased: buffer" in out


def test_a_gl_error_fails_the_test(pytester):
    body = """
def test_error(gl):
    gl.gl.glEnable(0x1234)  # GL_INVALID_ENUM
"""
    result = _run(pytester, body)
    result.assert_outcomes(failed=1)
    assert "left a GL error: GL_INVALID_ENUM" in result.stdout.str()


def test_markers_skip_with_their_reason(pytester):
    body = """
@pytest.mark.requires_gl(9, 9)
def test_future(gl):
    pass

@pytest.mark.requires_extension("GL_GLSLKIT_imaginary")
def test_imaginary(gl):
    pass

@pytest.mark.requires_gl(4, 0)
def test_present(gl):
    pass
"""
    result = _run(pytester, body, "-rs")
    result.assert_outcomes(passed=1, skipped=2)
    out = result.stdout.str()
    assert "needs OpenGL 9.9" in out and "needs GL_GLSLKIT_imaginary" in out
    assert "test_user.py:" in out and "plugin.py" not in out  # reported at the test


def test_a_failure_is_reported_at_the_test_and_blessing_clears_its_pictures(pytester):
    body, result = _changed_after_bless(pytester, "d.png", 8, (0, 1, 0, 1))
    out = result.stdout.str()
    assert "_images.py" not in out  # the helper's own frames are hidden
    stale = pytester.path / "golden" / "_failures" / "d.actual.png"
    assert stale.exists()
    _run(pytester, body, "--glslkit-bless", "-k", "changed").assert_outcomes(passed=1, deselected=1)
    assert not stale.exists() and not stale.parent.exists()  # blessed: nothing stale to review


SCRIPT = """
import sys, hashlib
import glslkit as gk
from glslkit.testing import render
with gk.Context() as gl:
    img = render(gl, sys.argv[1], "icosahedron", (64, 64), {"innerTess": 5, "outerTess": 5})
print(hashlib.sha256(img.tobytes()).hexdigest())
"""


def test_rendering_is_deterministic_in_one_session_and_across_processes(gl):
    from glslkit.testing import render

    effect = str(Path(__file__).resolve().parent.parent / "examples" / "icosphere.glsl")
    first = render(gl, effect, "icosahedron", (64, 64), {"innerTess": 5, "outerTess": 5})
    second = render(gl, effect, "icosahedron", (64, 64), {"innerTess": 5, "outerTess": 5})
    np.testing.assert_array_equal(first, second)
    if not gl.caps.is_software:
        pytest.skip("byte-identical output across processes is checked on llvmpipe")
    runs = [
        subprocess.run(
            [sys.executable, "-c", SCRIPT, effect], capture_output=True, text=True, check=True
        ).stdout
        for _ in range(2)
    ]
    import hashlib

    assert runs[0] == runs[1] == hashlib.sha256(first.tobytes()).hexdigest() + "\n"


@pytest.mark.slow
def test_under_xdist_one_context_a_worker_and_bless_in_parallel(pytester):
    """pytest -n 2: each worker opens its own context; goldens blessed by both land whole."""
    pytest.importorskip("xdist", reason="pytest-xdist is not installed (make test installs it)")
    body = "".join(
        f"""
def test_tint_{i}(gl):
    img = render(gl, SRC, "fullscreen", (24, 24), {{"tint": ({i / 8}, 0.5, {1 - i / 8}, 1)}})
    assert_image_close(img, "golden/tint_{i}.png", context=gl)
    assert_image_close(img, "golden/shared.png" if {i} == 0 else "golden/tint_{i}.png", context=gl)
"""
        for i in range(8)
    )
    pytester.makepyfile(test_user=HEADER + body)
    blessed = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-n", "2", "--glslkit-bless")
    blessed.assert_outcomes(passed=8)
    assert len(list((pytester.path / "golden").glob("tint_*.png"))) == 8
    assert not list((pytester.path / "golden").glob("*.tmp*"))  # no temporary files left
    again = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-n", "2")
    again.assert_outcomes(passed=8)
    assert "gw0" in again.stdout.str() or "2 workers" in again.stdout.str()
