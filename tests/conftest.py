"""One real GL context for the session; GL errors and leaked objects fail the test."""

from __future__ import annotations

import os

import pytest

import glslkit as gk


@pytest.fixture(scope="session")
def _session_gpu():
    try:
        ctx = gk.Context(device=os.environ.get("GLSLKIT_DEVICE") or None)
    except gk.DriverError as exc:
        if os.environ.get("GLSLKIT_REQUIRE_GL"):
            pytest.fail(f"GLSLKIT_REQUIRE_GL is set but no GL 4 context: {exc}")
        pytest.skip(f"no OpenGL 4 context: {exc}")
    yield ctx
    ctx.release()


@pytest.fixture
def gpu(_session_gpu):
    """The session context; the test must leave no GL error and no live glslkit object."""
    before = set(map(tuple, _session_gpu.live_objects()))
    assert _session_gpu.gl_error() is None
    yield _session_gpu
    err = _session_gpu.gl_error()
    leaked = [o for o in _session_gpu.live_objects() if tuple(o) not in before]
    for kind, label, obj in list(_session_gpu._objects.values()):
        if (kind, label) in leaked:
            obj.release()
    assert err is None, f"the test left a GL error: {err}"
    assert not leaked, f"the test leaked: {leaked}"


def pytest_addoption(parser):
    parser.addoption("--glslkit-bless", action="store_true", help="(re)write golden images from this run")


def pytest_configure(config):
    if config.getoption("--glslkit-bless", default=False):
        os.environ["GLSLKIT_BLESS"] = "1"
