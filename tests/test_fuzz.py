"""Property tests over everything that reads user input: whatever comes in, the result is a
value or a GlslkitError (or argparse's usage error), never another exception.

Bounded by example count (a few thousand in all, well under a minute); `make fuzz` runs the
atheris harnesses in tools/fuzz/ for longer, coverage-guided."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glslkit.errors import GlslkitError

FAST = settings(max_examples=400, deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip

PIECES = [
    "-- Vertex\n", "-- Fragment\n", "-- TessControl\n", "-- TessEval\n", "-- Geometry\n", "-- Compute\n",
    "-- FlatTessEval\n", "#version 400 core\n", "#version 430\n", "#version 999\n", "#version\n",
    "#ifdef _VERTEX_\n", "#ifndef X\n", "#if defined(FRAGMENT_SHADER) && !FOO\n", "#elif 1\n", "#else\n",
    "#endif\n", "#define X 1\n", "#define F(a) a\n", "#undef X\n", '#include "a.glsl"\n', "#include <b>\n",
    "#include c.glsl\n", "#include\n", "#line 7 2\n", "#pragma once\n", "#extension GL_ARB_foo : enable\n",
    "/* ", " */", "// ", "\n", "\r\n", "\r", "\x0c", "\u2028", "\t", "void main() { gl_Position = vec4(0); }\n",
    "uniform float k;\n", "layout(std140) uniform B { vec4 a; float b[2]; };\n", "struct S { vec3 p; };\n",
    "in vec3 in_Position;\n", "out vec4 c;\n", "layout(vertices = 3) out;\n", "layout(triangles) in;\n",
    "void mainImage(out vec4 o, in vec2 p) { o = vec4(1); }\n", "while (true) { }\n", "{", "}", ";", "(",
]  # fmt: skip
glsl = st.lists(st.one_of(st.sampled_from(PIECES), st.text(max_size=6)), max_size=14).map("".join)


@FAST
@given(text=glsl)
def test_the_effect_parser_returns_an_effect_or_a_glslkit_error(text):
    from glslkit.source import parse_effect, scan

    try:
        fx = parse_effect(text, "fuzz.glsl")
    except GlslkitError:
        return
    for stage in fx.stages.values():
        scan(stage)
        for n in range(1, len(stage.line_map) + 1):
            stage.locate(n)


@settings(max_examples=150, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip
@given(graph=st.lists(st.tuples(st.integers(0, 4), st.integers(0, 6)), max_size=10),
       guard=st.booleans())  # fmt: skip
def test_the_include_resolver_on_random_include_graphs(tmp_path_factory, graph, guard):
    from glslkit.source import load_effect

    root = tmp_path_factory.mktemp("inc")
    for i in range(5):
        lines = ["#pragma once\n"] if guard else []
        lines += [f'#include "f{j}.glsl"\n' for a, j in graph if a == i]  # j 5 and 6 do not exist
        (root / f"f{i}.glsl").write_text("".join(lines) + f"float v{i};\n")
    main = root / "main.glsl"
    main.write_text('#include "f0.glsl"\n-- Vertex\nvoid main() { gl_Position = vec4(0); }\n')
    with contextlib.suppress(GlslkitError):
        load_effect(main)


log_line = st.one_of(
    st.builds(lambda a, b, c, m: f"{a}:{b}({c}): error: {m}", st.integers(0, 9), st.integers(-5, 10**7),
              st.integers(-5, 500), st.text(max_size=20)),
    st.builds(lambda a, b, m: f"{a}({b}) : error C{b % 9999:04d}: {m}", st.integers(0, 9), st.integers(-5, 10**7),
              st.text(max_size=20)),
    st.builds(lambda a, b, m: f"ERROR: {a}:{b}: {m}", st.integers(0, 9), st.integers(-5, 10**7), st.text(max_size=20)),
    st.text(max_size=40),
)  # fmt: skip


@FAST
@given(lines=st.lists(log_line, max_size=8))
def test_the_log_rewriter_maps_any_log(lines):
    from glslkit.source import parse_effect, parse_log

    stage = parse_effect("-- Vertex\n/* c */\tvoid main() { x; }\n", "l.glsl").stages["vertex"]
    for d in parse_log("\n".join(lines), stage):
        d.format()
        assert d.severity in ("error", "warning", "note")


@FAST
@given(text=st.one_of(
    st.text(max_size=60),
    st.builds(lambda x, y, body: f"x = {x}, y = {y}\n{body}", st.integers(-3, 10**6), st.integers(-3, 10**6),
              st.text(alphabet="bo$!0123456789 \n.", max_size=40)),
))  # fmt: skip
def test_the_rle_parser(text):
    from glslkit.life import parse_rle

    try:
        grid = parse_rle(text)
    except GlslkitError:
        return
    assert grid.ndim == 2 and grid.dtype == bool


member = st.builds(
    lambda q, t, n, d: f"{q}{t} {n}{d};",
    st.sampled_from(["", "layout(row_major) ", "layout(offset = 16) ", "layout(align = 32) ", "readonly ", "layout(offset=3) "]),
    st.sampled_from(["float", "vec3", "mat3", "dvec2", "bool", "S", "Nope", "sampler2D", "mat2x3", "uint"]),
    st.sampled_from(["a", "b", "c", "d"]),
    st.sampled_from(["", "[2]", "[]", "[0x4]", "[N]", "[0]", "[2][3]", "[-1]"]),
)  # fmt: skip
block = st.builds(
    lambda s, layout, kind, members, inst: f"{s}layout({layout}) {kind} B {{ {' '.join(members)} }}{inst};",
    st.sampled_from(["", "struct S { vec2 x; float y; };\n", "struct S { };\n", "const int N = 3;\n"]),
    st.sampled_from(["std140", "std430", "shared", "packed", "std140, binding = 2"]),
    st.sampled_from(["uniform", "buffer"]),
    st.lists(member, max_size=5),
    st.sampled_from(["", " inst", " inst[3]"]),
)  # fmt: skip


@FAST
@given(text=st.one_of(block, st.text(max_size=40)))
def test_the_block_parser_and_layout_engine(text):
    from glslkit.layout import block_layouts

    try:
        for b in block_layouts(text, "f.glsl"):
            b.leaves()
            b.pack_paths({})
    except GlslkitError:
        pass


@FAST
@given(text=st.text(max_size=30))
def test_the_set_parser(text):
    from glslkit.cli import _args

    for parse in (_args.assignment, _args.size, _args.orbit, _args.sweep, _args.attribute, _args.up,
                  _args.groups, _args.image_spec, _args.binding, _args.file_stage, _args.fps):  # fmt: skip
        with contextlib.suppress(argparse.ArgumentTypeError):
            parse(text)


ROOT = Path(__file__).resolve().parent.parent
EFFECT = str(ROOT / "examples" / "icosphere.glsl")
args_space = st.lists(
    st.sampled_from(["--size", "8x8", "0x0", "--set", "innerTess=2", "outerTess=nan", "innerTess=1e30",
                     "--mesh", "cube", "nope", "--mode", "points", "patches", "--instances", "0", "2",
                     "--orbit", "30,100", "--radius", "-1", "--samples", "2", "--frames", "2", "--fps", "0",
                     "-D", "X=1", "--define", "=", "--wireframe", "--out", "depth=/proc/x.png", "--alpha",
                     "keep", "--up", "z", "w", "--bind", "innerTess=time", "--timeout", "-1"]),
    max_size=7,
)  # fmt: skip


@settings(max_examples=120, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip
@given(extra=args_space, verb=st.sampled_from(["render", "capture", "check"]))
def test_the_cli_argument_space_only_gives_exit_codes(gpu, tmp_path_factory, capsys, extra, verb):
    from glslkit.cli import main

    out = tmp_path_factory.mktemp("cli") / ("o.png" if verb == "render" else "o.npz")
    argv = [verb, EFFECT, *extra] + (["-o", str(out)] if verb != "check" else [])
    code = main(argv)
    assert code in (0, 1, 2, 3)
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.parametrize("name", ["glsl", "log", "rle", "blocks"])
def test_the_atheris_harnesses_take_hostile_bytes(name):
    """The harnesses `make fuzz` runs, on a few inputs without atheris: they must not raise."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        f"fuzz_{name}", ROOT / "tools" / "fuzz" / f"fuzz_{name}.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    for data in (b"", b"\xff\xfe", b"-- Vertex\n#include <", b"x = 9999999, y = 9999999\n!",
                 b"layout(std140) uniform B { float a[0x7fffffff]; };", bytes(range(256))):  # fmt: skip
        mod.one_input(data)


TOML_PIECES = [
    "[[pass]]\n", 'name = "a"\n', 'name = "b"\n', 'effect = "fx.glsl"\n', 'effect = ["fx.glsl"]\n',
    'effect = "/etc/passwd"\n', 'effect = "../../x"\n', "effect = 5\n", 'mesh = "cube"\n', "mesh = 5\n",
    'outputs = { color = "rgba8" }\n', 'outputs = { color = "nope" }\n', "outputs = 3\n",
    'inputs = { t = "a.color" }\n', 'inputs = { t = "noise:4x4" }\n', 'inputs = { t = "noise:99999x1" }\n',
    'inputs = { t = "b.x@previous" }\n', "size = [8, 8]\n", 'size = "half"\n', "size = [0, 8]\n",
    'size = "big"\n', "uniforms = { gain = 0.5 }\n", "uniforms = { gain = [1, [2]] }\n", "uniforms = 5\n",
    "clear = false\n", 'clear = ["a"]\n', "cull = true\n", 'cull = "false"\n', "instances = 0\n",
    'blend = "add"\n', 'mode = "points"\n', "patch_vertices = 0\n", 'section = { Fragment = "X" }\n',
    'bind = { gain = "time" }\n', 'buffers = { B = 64 }\n', "[camera]\n", "orbit = [1, 2]\n",
    'up = "q"\n', "frame = -1\n", "[uniforms]\n", "gain = 2\n", 'output = "a.color"\n',
    'include_path = ["."]\n', "include_path = [1]\n", "x = 1\n", "= =\n", "[\n", '"\n', "\n",
]  # fmt: skip
toml_text = st.lists(st.sampled_from(TOML_PIECES), max_size=16).map("".join)


@FAST
@given(text=toml_text)
def test_a_pipeline_file_loads_or_is_a_glslkit_error(tmp_path_factory, text):
    """Whatever a pipeline file says, reading and checking it gives a spec or an error with
    the file's name; never another exception."""
    from glslkit.pipeline import check_spec, load_pipeline

    folder = tmp_path_factory.mktemp("toml")
    (folder / "fx.glsl").write_text("uniform float gain = 1.0;\nout vec4 color;\n"
                                    "void main() { color = vec4(gain); }\n")  # fmt: skip
    path = folder / "p.toml"
    path.write_text(text)
    try:
        check_spec(load_pipeline(path))
    except GlslkitError as exc:
        assert "p.toml" in exc.format(), exc.format()


commands = st.fixed_dictionaries(
    {"op": st.sampled_from(["set", "camera", "mouse", "wireframe", "play", "time", "reset", "nope"])},
    optional={
        "name": st.one_of(st.sampled_from(["iTime", "gain", "", "x" * 300]), st.integers(), st.none()),
        "value": st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(), st.booleans(),
                           st.none(), st.text(max_size=8),
                           st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=20)),
        "azimuth": st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4)),
        "elevation": st.floats(allow_nan=True, allow_infinity=True), "zoom": st.floats(),
    },
)  # fmt: skip


def test_any_command_json_leaves_the_live_session_drawing(gpu):
    """The page's commands as an attacker would send them: the session refuses what it must
    (a message), its state stays JSON, and it still draws."""
    import json

    from glslkit.live import LiveSession
    from glslkit.scene import Job

    session = LiveSession(gpu, Job.make(str(ROOT / "examples" / "rings.frag"), size=4))
    session.poll()

    @settings(max_examples=300, deadline=None, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip
    @given(batch=st.lists(commands, min_size=1, max_size=6))
    def send(batch: list) -> None:
        for command in batch:
            session.apply(command)
        session.render()
        json.dumps(session.state(), allow_nan=False, default=str)  # what the server publishes
        assert session.program is not None and session.frame is not None

    try:
        send()
    finally:
        session.close()


def test_any_request_body_leaves_the_live_server_serving(tmp_path):
    """The server's own half (HTTP, the body's bytes, its JSON, the depth check) under hostile
    POSTs: each is answered 204, 400, 403 or 413, never a dropped connection, and the page is
    still served and drawn after all of them."""
    import json
    import random

    from tests.test_live_page import Watch

    rng = random.Random(26)
    atoms = [b"NaN", b"Infinity", b"-Infinity", b"1e999", b"-0", b"null", b"true", b'"\\ud800"',
             b"9" * 400, b'"set"', b'"camera"', b'"op"', b"[", b"]", b"{", b"}", b":", b",",
             b'"\\u0000"', b"\xff\xfe", b"\x00"]  # fmt: skip

    def body() -> bytes:
        kind = rng.randrange(4)
        if kind == 0:  # random bytes
            return bytes(rng.randrange(256) for _ in range(rng.randrange(64)))
        if kind == 1:  # a token soup
            return b"".join(rng.choice(atoms) for _ in range(rng.randrange(1, 24)))
        if kind == 2:  # deep nesting, cut anywhere
            depth = rng.choice([3, 17, 200, 5000])
            text = b"[" * depth + b"1" + b"]" * depth
            return text[: rng.randrange(len(text) + 1)]
        command = {"op": rng.choice(["set", "camera", "mouse", "time", "play", "reset", "x"]),
                   "name": rng.choice(["speed", "", "a" * 300, None]),
                   "value": rng.choice([0.5, [1, 2], {"a": 1}, "x", 10**30, -1, True])}  # fmt: skip
        return json.dumps(command).encode()

    w = Watch([str(ROOT / "examples" / "rings.frag"), "--size", "8", "--serve", "0"], tmp_path)
    try:
        for i in range(300):
            status = w.get("/command", {"Content-Type": "application/json"}, "POST", body())[0]
            assert status in (204, 400, 403, 413), (i, status)
        assert w.proc.poll() is None
        s = w.state()
        assert s["frame"] and w.get(f"/frame/{s['outputs'][0]}.png")[0] == 200
    finally:
        w.close()
    assert "Traceback" not in w.proc.stderr.read()
