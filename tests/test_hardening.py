"""Bad input, bad paths, bad timing: each case a regression test of a defect once found.
Nothing lost, nothing silently wrong, no hang, no traceback."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import glslkit as gk
from glslkit.cli import main
from glslkit.errors import EffectError, GlslkitError, InputError
from glslkit.source import load_effect, parse_effect, parse_log

from ._devices import slow_frames

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
ICO = str(EXAMPLES / "icosphere.glsl")
ICO_ARGS = ["--set", "innerTess=2", "--set", "outerTess=2", "--size", "24x24"]


def _cli(*args: str, timeout: float = 60, **env: str) -> subprocess.CompletedProcess:
    """The real command in a fresh process (the worker, signals and exit paths included)."""
    full = {**os.environ, **env}
    return subprocess.run([sys.executable, "-m", "glslkit", *args], capture_output=True, text=True,
                          timeout=timeout, env=full)  # fmt: skip


# -- 1: data loss ---------------------------------------------------------------------------


def test_a_bad_extra_output_is_refused_before_anything_is_written(gpu, tmp_path):
    keep = tmp_path / "keep.png"
    Image.fromarray(np.full((4, 4, 3), 7, np.uint8)).save(keep)
    before = keep.read_bytes()
    mrt = str(EXAMPLES / "mrt.glsl")
    assert (
        main(
            [
                "render",
                mrt,
                "--mesh",
                "sphere",
                "-o",
                str(keep),
                "--out",
                f"normal={tmp_path / 'n.jpg'}",
            ]
        )
        == 2
    )
    assert (
        main(["render", mrt, "--mesh", "sphere", "-o", str(keep), "--out", f"normal={tmp_path}"])
        == 2
    )
    assert keep.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.png"]


def test_all_outputs_appear_together(gpu, tmp_path):
    mrt = str(EXAMPLES / "mrt.glsl")
    out = tmp_path / "a.png"
    assert main(["render", mrt, "--mesh", "sphere", "--size", "16x16", "-o", str(out),
                 "--out", f"normal={tmp_path / 'n.npy'}", "--out", f"depth={tmp_path / 'd.png'}"]) == 0  # fmt: skip
    assert {p.name for p in tmp_path.iterdir()} == {"a.png", "n.npy", "d.png"}


# -- 2: GL errors are not success -----------------------------------------------------------


def test_samplers_of_different_kinds_get_their_own_units(gpu):
    src = """#version 400 core
-- Vertex
void main() { vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2); gl_Position = vec4(p * 2.0 - 1.0, 0, 1); }
-- Fragment
uniform sampler2D flat2d;
uniform samplerCube sky;
out vec4 c;
void main() { c = texture(flat2d, vec2(0.5)) + texture(sky, vec3(1.0, 0.0, 0.0)); }
"""
    with pytest.warns(UserWarning, match="no texture"), gpu.effect(source=src) as fx:
        assert fx.units["flat2d"] != fx.units["sky"]
        with gpu.target((4, 4)) as t:
            t.draw(fx, gk.meshes.fullscreen())  # GL_INVALID_OPERATION once both sat on unit 0
            assert gpu.gl_error() is None


def test_a_texture_beyond_the_limit_is_refused_with_the_limit(gpu):
    side = gpu.caps.limit("GL_MAX_TEXTURE_SIZE")
    with pytest.raises(InputError, match="GL_MAX_TEXTURE_SIZE"):
        gpu.texture((side + 1, 1), "r8")


def test_gl_errors_after_a_draw_are_reported(gpu):
    with gpu.effect(source=MINIMAL) as fx, gpu.target((4, 4)) as t:
        gpu.gl.glEnable(0x1234)  # leave an error behind, as a bad call would
        with pytest.raises(gk.GLError, match="GL_INVALID_ENUM"):
            t.draw(fx, gk.meshes.fullscreen(), stats=True)  # a counted draw checks at once
        gpu.gl.glEnable(0x1234)
        t.draw(fx, gk.meshes.fullscreen())  # a plain draw costs what moderngl's does ...
        with pytest.raises(gk.GLError, match="GL_INVALID_ENUM"):
            t.read()  # ... and the pixels are not handed over


MINIMAL = """-- Vertex
void main() { vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2); gl_Position = vec4(p * 2.0 - 1.0, 0, 1); }
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
"""


# -- 3: explicit offsets and alignment -------------------------------------------------------


def test_layout_offset_and_align_match_the_driver(gpu, tmp_path, capsys):
    f = tmp_path / "enhanced.glsl"
    f.write_text("""#version 440 core
layout(std140) uniform Explicit {
    float a;
    layout(offset = 32) vec3 b;
    layout(align = 64) float c;
    vec2 d;
};
layout(std430, align = 16) buffer Aligned { float x; float y; vec2 z; };
""")  # fmt: skip
    assert main(["layout", str(f), "--verify"]) == 0
    out = capsys.readouterr().out
    assert "32    12" in out and "64     4" in out  # b at 32; c at 64
    assert "no differences" in out


def test_a_bad_offset_is_named(tmp_path):
    from glslkit.layout import block_layouts

    with pytest.raises(gk.LayoutError, match=r"offset = 6\) is not a multiple"):
        block_layouts("layout(std140) uniform B { float a; layout(offset = 6) vec2 b; };", "b.glsl")


# -- 4: endless loops -------------------------------------------------------------------------


def test_an_endless_loop_is_refused_with_its_line(gpu):
    src = MINIMAL.replace(
        "void main() { c = vec4(1.0); }",
        "uniform float k;\nvoid main() {\n  float x = 0.0;\n  while (true) { x += k; }\n  c = vec4(x);\n}",
    )
    with pytest.raises(gk.ShaderError, match="endless loop") as info:
        gpu.effect(source=src)
    assert info.value.diagnostics[0].line == 8
    ok = src.replace("while (true) { x += k; }", "while (true) { x += k; if (x > 9.0) break; }")
    gpu.effect(source=ok).release()


# -- 5: files that are not files ----------------------------------------------------------------


def test_devices_and_fifos_are_refused(tmp_path, capsys):
    assert main(["check", "/dev/zero"]) == 1
    assert "not a regular file" in capsys.readouterr().err
    fifo = tmp_path / "pipe.glsl"
    os.mkfifo(fifo)
    t0 = time.monotonic()
    assert main(["check", str(fifo)]) == 1
    assert time.monotonic() - t0 < 5
    assert "FIFO" in capsys.readouterr().err


def test_an_oversized_source_is_refused(tmp_path, monkeypatch):
    big = tmp_path / "big.glsl"
    big.write_text("// x\n" * 1000)
    monkeypatch.setenv("GLSLKIT_MAX_SOURCE_BYTES", "100")
    with pytest.raises(EffectError, match="over the 0 MiB limit|limit for a source file"):
        load_effect(big)


# -- 6: sizes that cannot fit ---------------------------------------------------------------------


def test_boards_and_targets_that_cannot_fit_are_refused_before_allocation(gpu, capsys):
    assert main(["demo", "life", "--size", "100000"]) == 1
    assert "at most 8192 pixels" in capsys.readouterr().err
    # 10^12 cells, terabytes: past any host (10^10, 37 GiB, fit the GPU machine's 128 GiB, and
    # the run then benchmarked that board for minutes, starving the rest of the suite of the GPU)
    assert main(["bench", "life", "--size", "1000000", "--variant", "packed"]) == 1
    assert "needs about" in capsys.readouterr().err
    with pytest.raises(InputError, match="GL_MAX_TEXTURE_SIZE"):
        gpu.target((100000, 100000))


def test_demo_life_ends_on_the_last_generation(gpu, tmp_path):
    from glslkit.demos.life import frame_steps

    assert frame_steps(130)[-1] == 130 and frame_steps(130)[0] == 0
    assert frame_steps(7) == list(range(8))


# -- 7: timeouts and Ctrl-C -------------------------------------------------------------------------

# a hundred million full-screen triangles: minutes of llvmpipe, and on a GPU minutes too, of
# one draw that the stopped process cannot take back: it starves every other process of the
# card (the 2026-12-24 NVIDIA run crawled). These stops are timed on llvmpipe, or skipped.
SLOW = ["--mesh", "fullscreen", "--instances", "100000000", "--size", "256x256"]


@pytest.mark.slow
def test_a_long_render_times_out_and_leaves_the_output_alone(gpu, tmp_path):
    out = tmp_path / "slow.png"
    out.write_bytes(b"earlier")
    t0 = time.monotonic()
    r = _cli("render", str(EXAMPLES / "plasma.glsl"), *SLOW, "-o", str(out), "--timeout", "2",
             GLSLKIT_DEVICE=slow_frames())  # fmt: skip
    assert r.returncode == 1, r.stderr
    assert time.monotonic() - t0 < 20
    assert "did not finish in 2 s" in r.stderr and "drawing frame 1 of 1" in r.stderr
    assert out.read_bytes() == b"earlier"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["slow.png"]  # no temp files left


@pytest.mark.slow
def test_ctrl_c_stops_a_long_render(gpu, tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "glslkit", "render", str(EXAMPLES / "plasma.glsl"), *SLOW,
                             "-o", str(tmp_path / "s.png")], env={**os.environ, "GLSLKIT_DEVICE": slow_frames()},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    time.sleep(2.5)
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the render was still running 15 s after SIGINT")
    assert proc.returncode == 130 and "interrupted" in err
    assert not (tmp_path / "s.png").exists()


# -- 8, 13: preprocessor and input edge cases -----------------------------------------------------


@pytest.mark.parametrize(
    "text",
    [
        '// TODO: #include "helper.glsl"\n-- Vertex\nvoid main() { gl_Position = vec4(0); }\n',
        '#if 0\n#include "missing.glsl"\n#endif\n-- Vertex\nvoid main() { gl_Position = vec4(0); }\n',
        "-- Vertex\n/* a form feed \x0c in a comment */ void main() { gl_Position = vec4(0); }\n",
    ],
)
def test_includes_in_comments_and_dead_branches_and_form_feeds_are_harmless(gpu, text):
    gpu.effect(source=text).release()


def test_an_include_under_an_unknown_condition_fails_only_if_taken(gpu):
    text = '#ifdef GL_ARB_nope\n#include "missing.glsl"\n#endif\n-- Vertex\nvoid main() { gl_Position = vec4(0); }\n'
    gpu.effect(source=text).release()  # the driver does not define it: the branch is skipped


def test_line_separators_other_than_newlines_do_not_shift_lines():
    fx = parse_effect(
        "-- Vertex\n// a \u2028 separator and a \x0b tab\nvoid main() { bad; }\n", "ls.glsl"
    )
    vs = fx.stages["vertex"]
    n = next(i for i in range(1, 20) if vs.locate(i)[2] == "void main() { bad; }")
    assert vs.locate(n)[1] == 3


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("#version \u00b2\n-- Vertex\nvoid main(){}\n", "malformed #version"),
        ("#version 999\n-- Vertex\nvoid main(){}\n", "does not exist"),
        (
            '#include "' + "x" * 300 + '.glsl"\n-- Vertex\nvoid main(){}\n',
            "longer than a file name",
        ),
    ],
)
def test_malformed_input_is_a_clear_error(text, match):
    with pytest.raises(EffectError, match=match):
        parse_effect(text, "bad.glsl")


def test_a_deep_include_chain_is_an_error_not_a_recursion_error(tmp_path):
    for i in range(200):
        (tmp_path / f"i{i}.glsl").write_text(f'#include "i{i + 1}.glsl"\n')
    (tmp_path / "i200.glsl").write_text("float x;\n")
    main_file = tmp_path / "m.glsl"
    main_file.write_text('#include "i0.glsl"\n-- Vertex\nvoid main(){}\n')
    with pytest.raises(EffectError, match="nest more than"):
        load_effect(main_file)


def test_a_define_value_with_a_non_ascii_byte_is_refused(capsys):
    assert main(["check", ICO, "-D", "X=\udcff"]) == 2


def test_bad_mesh_and_texture_files_are_named(gpu, tmp_path, capsys):
    (tmp_path / "noise.obj").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "short.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n"
    )
    (tmp_path / "bad.gltf").write_text("{ not json")
    for name in ("noise.obj", "short.ply", "bad.gltf"):
        assert (
            main(
                [
                    "render",
                    ICO,
                    *ICO_ARGS,
                    "--mesh",
                    str(tmp_path / name),
                    "-o",
                    str(tmp_path / "x.png"),
                ]
            )
            == 1
        )
        err = capsys.readouterr().err
        assert name in err and "Traceback" not in err
    huge = tmp_path / "huge.png"
    Image.new("L", (20000, 16)).save(huge)
    tex = str(EXAMPLES / "texture_functions.glsl")
    assert (
        main(
            [
                "render",
                tex,
                "--texture",
                f"tex={huge}",
                "--set",
                "mode=0",
                "-o",
                str(tmp_path / "t.png"),
            ]
        )
        == 1
    )
    assert "at most" in capsys.readouterr().err


def test_an_empty_struct_in_a_block_is_named():
    from glslkit.layout import block_layouts

    with pytest.raises(gk.LayoutError, match="no members"):
        block_layouts("struct E { };\nlayout(std140) uniform B { E e; float f; };", "e.glsl")


# -- 9: output paths -------------------------------------------------------------------------------


def test_output_paths_that_cannot_be_written(gpu, tmp_path, capsys):
    assert main(["render", ICO, *ICO_ARGS, "-o", str(tmp_path)]) == 2  # a folder
    assert main(["render", ICO, *ICO_ARGS, "-o", "/proc/glslkit.png"]) == 1
    assert main(["demo", "icosphere", "-o", "/proc/glslkit-demo"]) == 1
    assert main(["bench", "tess", "--plot", str(tmp_path)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_stdout_on_a_full_device_is_an_error_not_a_traceback():
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "glslkit", "demo", "--list"], stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=60)  # fmt: skip
    assert r.returncode == 1 and "Traceback" not in r.stderr


def test_a_symlinked_output_is_written_through_and_permissions_are_kept(gpu, tmp_path):
    real = tmp_path / "real.png"
    real.write_bytes(b"old")
    real.chmod(0o600)
    link = tmp_path / "link.png"
    link.symlink_to(real)
    assert main(["render", ICO, *ICO_ARGS, "-o", str(link)]) == 0
    assert link.is_symlink() and real.read_bytes()[:4] == b"\x89PNG"
    assert (real.stat().st_mode & 0o777) == 0o600


# -- 10, 11: option values and captures ---------------------------------------------------------------


@pytest.mark.parametrize(
    "extra",
    [
        ["--samples", "3"],
        ["--fps", "0", "--frames", "2"],
        ["--fps", "nan", "--frames", "2"],
        ["--fps", "1e-9", "--frames", "2"],
        ["--fps", "-5", "--frames", "2"],
        ["--orbit", "inf,0"],
        ["--size", "0x5"],
        ["--set", "innerTess"],
    ],
)
def test_bad_option_values_are_usage_errors(tmp_path, extra):
    assert main(["render", ICO, *ICO_ARGS, *extra, "-o", str(tmp_path / "x.gif")]) == 2


def test_capture_of_one_varying_and_npz_names(gpu, tmp_path):
    out = tmp_path / "c.npz"
    assert main(["capture", ICO, "--set", "innerTess=2", "--set", "outerTess=2", "--varying", "gFacetNormal",
                 "-o", str(out)]) == 0  # fmt: skip
    data = np.load(out)
    assert {"gFacetNormal", "gl_Position", "positions", "faces"} <= set(data.files)
    src = tmp_path / "names.glsl"
    src.write_text(
        "-- Vertex\nin vec3 in_Position; out vec3 positions;\nvoid main() { positions = in_Position; gl_Position = vec4(in_Position, 1); }\n"
    )
    assert main(["capture", str(src), "--mesh", "icosahedron", "-o", str(out)]) == 0
    assert "varying_positions" in np.load(out).files


# -- 14: API misuse -----------------------------------------------------------------------------------


def test_api_misuse_gives_glslkit_errors(gpu):
    t = gpu.target((4, 4))
    t.release()
    t.release()  # twice is fine
    with pytest.raises(gk.ReleasedError, match="was released"):
        t.read()
    with pytest.raises(InputError, match="wrap mode"):
        gpu.texture((2, 2), "rgba8", wrap="sideways")
    with pytest.raises(InputError, match="filter"):
        gpu.texture((2, 2), "rgba8", filter="cubic")
    with pytest.raises(InputError, match="at least 1"):
        gpu.buffer(size=-1)


# -- 15-18: mapping lines and columns ---------------------------------------------------------------


def test_a_file_past_100000_lines_maps_exactly(gpu, tmp_path):
    big = tmp_path / "long.glsl"
    big.write_text(
        "-- Vertex\n"
        + "// filler\n" * 100_005
        + "void main() { gl_Position = vec4(undefined_thing); }\n"
    )
    with pytest.raises(gk.ShaderError) as info:
        gpu.effect(big)
    d = info.value.errors[0]
    assert d.path.endswith("long.glsl") and d.line == 100_007


def test_columns_point_at_the_users_text_on_indented_lines(gpu, tmp_path):
    f = tmp_path / "col.glsl"
    f.write_text(
        "-- Vertex\nvoid main() {\n\t\tvec4 y = vec4(1.0)   +   undefined_thing;\n    gl_Position = y;\n}\n"
    )
    with pytest.raises(gk.ShaderError) as info:
        gpu.effect(f)
    d = next(x for x in info.value.errors if "undefined_thing" in x.message)
    if gpu.caps.is_software:  # Mesa gives columns (NVIDIA none)
        assert d.column == f.read_text().splitlines()[2].index("undefined_thing") + 1


def test_a_version_the_driver_rejects_points_at_the_users_line(gpu, tmp_path):
    f = tmp_path / "v.glsl"
    f.write_text(
        "// a comment\n// another\n#version 460 core\n-- Vertex\nvoid main() { gl_Position = vec4(0); }\n"
    )
    if gpu.caps.version >= (4, 6):
        pytest.skip("this driver takes 4.60")
    with pytest.raises(gk.ShaderError) as info:
        gpu.effect(f)
    assert info.value.errors[0].line == 3 and info.value.errors[0].path.endswith("v.glsl")


def test_a_users_line_directive_does_not_break_the_mapping(gpu):
    src = "-- Vertex\n#line 500\nvoid main() {\n  gl_Position = vec4(undefined_thing);\n}\n"
    with pytest.raises(gk.ShaderError) as info:
        gpu.effect(source=src)
    assert info.value.errors[0].line == 4


def test_a_link_error_points_at_the_declaration(gpu):
    src = "-- Vertex\nout vec3 vColor;\nvoid main() { vColor = vec3(1); gl_Position = vec4(0); }\n-- Fragment\nin vec4 vColor;\nout vec4 c;\nvoid main() { c = vColor; }\n"
    with pytest.raises(gk.ShaderError) as info:
        gpu.effect(source=src)
    d = info.value.diagnostics[0]
    assert d.line in (2, 5) and "vColor" in d.message


def test_mesa_columns_after_comments_and_runs_of_spaces():
    fx = parse_effect(
        "-- Vertex\nvoid main() {\n  float a = 1.0; /* c */   float b = a + nope;\n}\n", "c.glsl"
    )
    vs = fx.stages["vertex"]
    n = next(i for i in range(1, 20) if vs.locate(i)[1] == 3)
    # glcpp collapses "  float a = 1.0; /* c */   float b = a + " to " float a = 1.0; float b = a + "
    d = parse_log(f"0:{n}(31): error: `nope' undeclared", vs)[0]
    assert d.column == vs.locate(n)[2].index("nope") + 1


# -- 19: layout verification --------------------------------------------------------------------------


def test_layout_verify_takes_instance_arrays_std_overrides_and_hex_sizes(gpu, tmp_path, capsys):
    f = tmp_path / "blocks.glsl"
    f.write_text(
        "layout(std140) uniform G { vec3 v; float f[0x4]; } g[3];\nlayout(std430) buffer S { vec2 a; float b[3]; };\n"
    )
    assert main(["layout", str(f), "--verify"]) == 0
    assert main(["layout", str(f), "--verify", "--std430", "--block", "S"]) == 0
    out = capsys.readouterr().out
    assert "MISMATCH" not in out and "<string>" not in out


# -- 20-22: values, devices, output side effects ---------------------------------------------------------


def test_uniform_values_that_overflow_their_type(gpu):
    src = MINIMAL.replace(
        "void main() { c = vec4(1.0); }",
        "uniform uint count; uniform float t; uniform sampler2D s;\nvoid main() { c = vec4(float(count) + t) + texture(s, vec2(0)); }",
    )
    with gpu.effect(source=src) as fx:
        with pytest.raises(gk.UniformError, match="outside"):
            fx["count"] = 4294967296
        with pytest.raises(gk.UniformError, match="overflows"):
            fx["t"] = 1e39
        fx["t"] = 1e26  # large but a float32
        with pytest.raises(gk.UniformError, match="texture unit"):
            fx["s"] = 100000


def test_a_struct_uniform_says_to_set_its_members(gpu):
    src = MINIMAL.replace(
        "void main() { c = vec4(1.0); }",
        "struct L { vec3 color; float k; };\nuniform L light;\nvoid main() { c = vec4(light.color * light.k, 1.0); }",
    )
    with (
        gpu.effect(source=src) as fx,
        pytest.raises(
            gk.UniformError, match=r"is a struct; give its members by name.*light\.color="
        ),
    ):
        fx["light"] = 1.0


def test_a_bad_device_name_is_a_usage_error_everywhere(capsys):
    assert main(["info", "--device", "bogus"]) == 2
    r = _cli("info", GLSLKIT_DEVICE="bogus")
    assert r.returncode == 2 and "unknown device 'bogus'" in r.stderr


def test_glslkit_errors_never_escape_as_other_exceptions():
    with pytest.raises(GlslkitError):
        gk.meshes.make_mesh("bad", np.zeros((3, 3)), indices=np.array([0, 1, 7]))


@pytest.mark.slow
def test_sigint_to_the_process_alone_stops_between_frames_and_keeps_the_output(gpu, tmp_path):
    """From a newcomer pass: `kill -INT PID` (not the terminal's whole group) reached only the
    supervising process; the worker drew on, wrote the GIF over the earlier one, and the run
    said "interrupted". The SIGINT is now passed on where the worker did not get it."""
    frag = tmp_path / "orb.frag"
    frag.write_text("#version 330 core\nuniform vec2 resolution;\nuniform float time;\nout vec4 colour;\n"
                    "void main() { colour = vec4(gl_FragCoord.xy / resolution, 0.5 + 0.5 * sin(time), 1.0); }\n")  # fmt: skip
    out = tmp_path / "o.gif"
    out.write_bytes(b"earlier")
    proc = subprocess.Popen([sys.executable, "-m", "glslkit", "render", str(frag), "--size", "64", "--frames",
                             "5000", "-q", "-o", str(out)], env={**os.environ, "GLSLKIT_DEVICE": slow_frames()},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)  # to the one process, as `kill -INT` does
    try:
        stdout, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the render was still running 30 s after SIGINT")
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err, err
    assert "wrote" not in stdout and out.read_bytes() == b"earlier"
