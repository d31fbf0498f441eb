"""The glslkit pytest plugin: a real GL context per session, GL-error and leak checks, markers."""

from __future__ import annotations

import os

import pytest

from ._images import BLESS_ENV

_PROBE: dict[str, object] = {}


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("glslkit")
    group.addoption(
        "--glslkit-bless", action="store_true", help="(re)write golden images from this run"
    )
    group.addoption(
        "--glslkit-device",
        default=None,
        help="EGL device for the gl fixture (llvmpipe, nvidia, index)",
    )


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "requires_gl(major, minor): skip unless the context is at least this GL version"
    )
    config.addinivalue_line(
        "markers", "requires_extension(name): skip unless the driver has this extension"
    )
    if config.getoption("--glslkit-bless", default=False) and not os.environ.get(BLESS_ENV):
        os.environ[BLESS_ENV] = "1"
        config.add_cleanup(lambda: os.environ.pop(BLESS_ENV, None))


def _context(config: pytest.Config):  # noqa: ANN202
    """The one session context, probed once; an Exception instance if there is none."""
    if "ctx" not in _PROBE:
        from ..errors import DriverError
        from ..gpu import Context

        try:
            _PROBE["ctx"] = Context(
                device=config.getoption("--glslkit-device", default=None)
                or os.environ.get("GLSLKIT_DEVICE")
                or None
            )
        except DriverError as exc:
            _PROBE["ctx"] = exc
    return _PROBE["ctx"]


def pytest_runtest_setup(item: pytest.Item) -> None:
    gl_marks = list(item.iter_markers("requires_gl")) + list(
        item.iter_markers("requires_extension")
    )
    if not gl_marks:
        return
    ctx = _context(item.config)
    if isinstance(ctx, Exception):
        pytest.skip(f"no OpenGL 4 context: {str(ctx).splitlines()[0]}")
    for mark in item.iter_markers("requires_gl"):
        want = tuple(int(v) for v in mark.args[:2]) if mark.args else (4, 0)
        if ctx.caps.version < want:
            pytest.skip(
                f"needs OpenGL {want[0]}.{want[1]}; {ctx.caps.renderer} has {ctx.caps.version_string}"
            )
    for mark in item.iter_markers("requires_extension"):
        for name in mark.args:
            if name not in ctx.caps.extensions:
                pytest.skip(f"needs {name}; {ctx.caps.renderer} does not have it")


@pytest.fixture(scope="session")
def _glslkit_session(request: pytest.FixtureRequest):  # noqa: ANN202
    ctx = _context(request.config)
    if isinstance(ctx, Exception):
        if os.environ.get("GLSLKIT_REQUIRE_GL"):
            pytest.fail(f"GLSLKIT_REQUIRE_GL is set but there is no GL 4 context: {ctx}")
        pytest.skip(f"no OpenGL 4 context: {str(ctx).splitlines()[0]}")
    yield ctx


@pytest.fixture
def gl(_glslkit_session):  # noqa: ANN001, ANN201
    """A real headless GL 4 context. The test fails if it leaves a GL error or a live object."""
    ctx = _glslkit_session
    ctx.activate()
    stale = ctx.gl_error()
    before = {id(obj) for _, _, obj in ctx.owned()}
    yield ctx
    ctx.activate()
    err = ctx.gl_error()
    leaked = [(kind, label, obj) for kind, label, obj in ctx.owned() if id(obj) not in before]
    for _, _, obj in leaked:
        obj.release()
    problems = []
    if stale:
        problems.append(f"a GL error was pending before the test: {stale}")
    if err:
        problems.append(f"the test left a GL error: {err}")
    if leaked:
        listed = ", ".join(f"{kind} '{label}'" for kind, label, _ in leaked)
        problems.append(
            f"the test leaked {len(leaked)} glslkit object(s): {listed} (release them or use `with`)"
        )
    if problems:
        pytest.fail("; ".join(problems), pytrace=False)
