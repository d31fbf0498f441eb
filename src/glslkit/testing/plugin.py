"""The glslkit pytest plugin: a real GL context per session, GL-error and leak checks, markers."""

from __future__ import annotations

import os
import sys

import pytest

from ..errors import DriverError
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


def _unbless() -> None:
    os.environ.pop(BLESS_ENV, None)


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "requires_gl(major, minor): skip unless the context is at least this GL version"
    )
    config.addinivalue_line(
        "markers", "requires_extension(name): skip unless the driver has this extension"
    )
    if config.getoption("--glslkit-bless", default=False) and not os.environ.get(BLESS_ENV):
        os.environ[BLESS_ENV] = "1"
        config.add_cleanup(_unbless)


def _context(config: pytest.Config):
    """The one session context, probed once; an Exception instance if there is none."""
    if "ctx" not in _PROBE:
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


def _skip(reason: str) -> None:
    """Skip the running test, reported at the test's own line (not this plugin's)."""
    raise pytest.skip.Exception(reason, _use_item_location=True)


def pytest_runtest_setup(item: pytest.Item) -> None:
    gl_marks = list(item.iter_markers("requires_gl")) + list(
        item.iter_markers("requires_extension")
    )
    if not gl_marks:
        return
    ctx = _context(item.config)
    if isinstance(ctx, Exception):
        _skip(f"no OpenGL 4 context: {str(ctx).splitlines()[0]}")
    for mark in item.iter_markers("requires_gl"):
        want = tuple(int(v) for v in mark.args[:2]) if mark.args else (4, 0)
        if ctx.caps.version < want:
            _skip(
                f"needs OpenGL {want[0]}.{want[1]}; {ctx.caps.renderer} has {ctx.caps.version_string}"
            )
    for mark in item.iter_markers("requires_extension"):
        for name in mark.args:
            if name not in ctx.caps.extensions:
                _skip(f"needs {name}; {ctx.caps.renderer} does not have it")


@pytest.fixture(scope="session")
def _glslkit_session(request: pytest.FixtureRequest):
    ctx = _context(request.config)
    if isinstance(ctx, Exception):
        if os.environ.get("GLSLKIT_REQUIRE_GL"):
            pytest.fail(f"GLSLKIT_REQUIRE_GL is set but there is no GL 4 context: {ctx}")
        _skip(f"no OpenGL 4 context: {str(ctx).splitlines()[0]}")
    yield ctx


_RAW = ("buffer", "texture", "texture_array", "texture3d", "texture_cube", "depth_texture",
        "framebuffer", "simple_framebuffer", "renderbuffer", "depth_renderbuffer", "program",
        "compute_shader", "vertex_array", "simple_vertex_array", "query", "sampler")  # fmt: skip


def _watch_raw(ctx) -> list:
    """Track moderngl objects a test makes directly on the context (not through glslkit)."""

    made: list = []  # strong references: a dropped, unreleased object still holds GL memory
    mgl = ctx.mgl
    if getattr(mgl, "_glslkit_watched", None) is not None:
        return mgl._glslkit_watched
    for name in _RAW:
        original = getattr(mgl, name, None)
        if original is None:
            continue

        def wrapper(*args, _original=original, _name=name, **kwargs):
            obj = _original(*args, **kwargs)
            caller = sys._getframe(1).f_globals.get("__name__", "")
            if not caller.startswith("glslkit.") and not caller.startswith("moderngl"):
                made.append((_name, obj))
            return obj

        setattr(mgl, name, wrapper)
    mgl._glslkit_watched = made
    return made


def _snapshot(ctx) -> dict:
    from ..gpu import Context

    return {
        "objects": {id(o) for c in Context._live for _, _, o in c.owned()},
        "raw": len(_watch_raw(ctx)),
        "contexts": set(map(id, Context._live)),
    }


def _problems(ctx, before: dict, *, release: bool) -> list[str]:
    """GL errors, and glslkit objects (in any context) and raw moderngl objects the test left."""
    from ..gpu import Context

    out = []
    ctx._activate()
    err = ctx.gl_error()
    if before.get("stale"):
        out.append(f"a GL error was pending before the test: {before['stale']}")
    if err:
        out.append(f"the test left a GL error: {err}")
    leaked = [(kind, label, obj) for c in Context._live for kind, label, obj in c.owned()
              if id(obj) not in before["objects"]]  # fmt: skip
    if leaked:
        listed = ", ".join(f"{kind} '{label}'" for kind, label, _ in leaked)
        out.append(
            f"the test leaked {len(leaked)} glslkit object(s): {listed} (release them or use `with`)"
        )
    new_contexts = [c for c in Context._live if id(c) not in before["contexts"]]
    if new_contexts:
        out.append(
            f"the test left {len(new_contexts)} Context(s) open (release them or use `with`)"
        )
    raw = _watch_raw(ctx)[before["raw"] :]
    alive = [(name, obj) for name, obj in raw if type(obj.mglo).__name__ != "InvalidObject"]
    if alive:
        out.append(f"the test left {len(alive)} moderngl object(s) unreleased: "
                   f"{', '.join(sorted({n for n, _ in alive}))}")  # fmt: skip
    if release:
        for _, _, obj in leaked:
            obj.release()
        for c in new_contexts:
            c.release()
        for _, obj in alive:
            obj.release()
        del raw[:]
    return out


@pytest.fixture
def gl(_glslkit_session, request: pytest.FixtureRequest):
    """A real headless GL 4 context. The test fails if it leaves a GL error or an object it
    made (a glslkit object in any context, a Context, or a raw moderngl object) unreleased."""
    ctx = _glslkit_session
    ctx._activate()
    before = _snapshot(ctx) | {"stale": ctx.gl_error()}
    request.node.stash[_SETUP] = before
    yield ctx
    # the check ran at the end of the test (one failure, not a pass and an error); here the
    # leftovers are released quietly, and a leak made by another fixture's teardown is caught
    problems = _problems(ctx, before, release=True)
    if problems and not request.node.stash.get(_REPORTED, False):
        pytest.fail("; ".join(problems), pytrace=False)


_REPORTED = pytest.StashKey[bool]()


_SETUP = pytest.StashKey[dict]()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item: pytest.Item):
    """The leak check at the end of the test body: objects other fixtures made in their setup
    (and release in their teardown) are in the snapshot taken just before the body ran."""
    ctx = _PROBE.get("ctx")
    uses_gl = _SETUP in item.stash and ctx is not None and not isinstance(ctx, Exception)
    before = _snapshot(ctx) | {"stale": item.stash[_SETUP].get("stale")} if uses_gl else None
    outcome = yield
    if before is None or outcome.excinfo is not None:
        return
    problems = _problems(ctx, before, release=False)

    if problems:
        item.stash[_REPORTED] = True
        outcome.force_exception(pytest.fail.Exception("; ".join(problems), pytrace=False))
