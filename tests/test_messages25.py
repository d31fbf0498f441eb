"""Messages (issue 25, item 8): link errors name their files and stages, a storage block
without data asks for --buffer, SPIR-V files are named after each stage's own file, layout
--verify reads shared blocks from the driver, and `| head` keeps the exit status."""

from __future__ import annotations

import functools
import glob
import os
import re
import shutil
import subprocess
import sys

import pytest

from glslkit.cli import main

VS = "#version 330 core\nlayout(location = 0) in vec3 p;\nvoid main() { gl_Position = vec4(p, 1.0); }\n"


def test_link_errors_point_at_a_call_or_name_the_files(gpu, tmp_path, capsys):
    """The words are the driver's (Mesa: unresolved reference to function `shade'; NVIDIA:
    call to undefined function "vec4 shade();"); the place is glslkit's, on every driver."""
    mesa = "Mesa" in gpu.caps.version_string
    (tmp_path / "a.vert").write_text(VS)
    (tmp_path / "calls.frag").write_text(
        "#version 330 core\nvec4 shade();\nout vec4 c;\nvoid main() {\n    c = shade();\n}\n"
    )
    assert main(["check", str(tmp_path / "a.vert"), str(tmp_path / "calls.frag")]) == 1
    err = capsys.readouterr().err
    assert re.search(rf"{re.escape(str(tmp_path / 'calls.frag'))}:5: error: .*\bshade\b", err), err
    if mesa:
        assert "calls.frag:5: error: unresolved reference to function `shade'" in err
    assert "    5 |     c = shade();" in err
    assert f"{tmp_path / 'a.vert'} + {tmp_path / 'calls.frag'}: linking failed" in err
    assert "<glslkit>" not in err
    (tmp_path / "nomain.frag").write_text(
        "#version 330 core\nout vec4 c;\nvoid helper() { c = vec4(1.0); }\n"
    )
    assert main(["check", str(tmp_path / "a.vert"), str(tmp_path / "nomain.frag")]) == 1
    err = capsys.readouterr().err
    assert f"{tmp_path / 'nomain.frag'}: error: " in err, err
    if mesa:
        assert f"{tmp_path / 'nomain.frag'}: error: fragment shader lacks `main'" in err


def test_a_storage_block_without_data_asks_for_buffer(tmp_path, capsys):
    fx = tmp_path / "ssbo.frag"
    fx.write_text("#version 430\nlayout(std430, binding = 0) buffer Data { float v[]; };\nout vec4 c;\n"
                  "void main() { c = vec4(v[0]); }\n")  # fmt: skip
    assert main(["render", str(fx), "-o", str(tmp_path / "o.png")]) == 1
    err = capsys.readouterr().err
    assert "storage block Data has no buffer bound" in err and "--buffer Data=FILE.npy" in err
    assert "--set" not in err


@pytest.mark.skipif(
    shutil.which("glslangValidator") is None, reason="glslangValidator is not installed"
)
def test_spirv_files_are_named_after_each_stage_file(tmp_path, capsys):
    (tmp_path / "terrain.vert").write_text(VS)
    (tmp_path / "lib.frag").write_text("#version 330 core\nvec4 tint() { return vec4(1.0); }\n")
    (tmp_path / "shade.frag").write_text(
        "#version 330 core\nvec4 tint();\nlayout(location = 0) out vec4 c;\nvoid main() { c = tint(); }\n"
    )
    out = tmp_path / "spv"
    files = [str(tmp_path / n) for n in ("terrain.vert", "lib.frag", "shade.frag")]
    assert main(["compile", *files, "--spirv", str(out), "--auto-map"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["shade.frag.spv", "terrain.vert.spv"]


def test_layout_verify_reads_a_shared_block_from_the_driver(tmp_path, capsys):
    fx = tmp_path / "blocks.glsl"
    fx.write_text(
        "#version 430\nlayout(shared) uniform Params { vec3 a; float b; mat3 m; };\n"
        "layout(std140) uniform Other { vec3 c; };\nout vec4 o;\n"
        "void main() { o = vec4(a * b + m[0] + c, 1.0); }\n"
    )
    assert main(["layout", str(fx)]) == 0
    out = capsys.readouterr().out
    assert "block Params (layout shared): its offsets are the driver's choice" in out
    assert "vec3 c" in out
    assert main(["layout", str(fx), "--verify"]) == 0
    out = capsys.readouterr().out
    assert "uniform block Params (shared), 64 bytes" in out  # the driver's size, read back
    assert "1 std140/std430 block compared, 1 shared/packed read from the driver" in out
    assert "use --verify" not in out


def test_a_closed_output_pipe_keeps_the_exit_status(tmp_path):
    good = "-- Vertex\nvoid main() { gl_Position = vec4(0.0); }\n-- Fragment\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    for i in range(20):
        (tmp_path / f"ok{i:02}.glsl").write_text(good)
    (tmp_path / "zz_bad.frag").write_text("out vec4 c;\nvoid main() { c = vec4(missing); }\n")
    files = sorted(glob.glob(str(tmp_path / "*.glsl"))) + [str(tmp_path / "zz_bad.frag")]
    p = subprocess.Popen([sys.executable, "-m", "glslkit", "check", *files],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    assert p.stdout is not None and p.stderr is not None
    p.stdout.close()  # the reader leaves before the first line
    err = p.stderr.read().decode()
    assert p.wait() == 1, err  # the bad file is still checked, and still fails
    assert "zz_bad.frag:2:" in err and "Traceback" not in err


def test_one_text_in_two_stages_keeps_its_errors_with_mesa_shader_cache(tmp_path):
    """Mesa's on-disk cache keys a shader by its text: compiled once as a vertex shader, the
    same text as a fragment shader skipped its compile and failed the link with "fragment
    shader lacks `main'". Each stage's text now ends with its stage's name."""
    (tmp_path / "x.vert").write_text(
        "#version 400 core\nvoid main() { gl_Position = vec4(0.0); }\n"
    )
    (tmp_path / "x.txt").write_text((tmp_path / "x.vert").read_text())
    (tmp_path / "f.frag").write_text(
        "#version 400 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    )
    cache = tmp_path / "cache"
    cache.mkdir()
    env = {**os.environ, "MESA_SHADER_CACHE_DIR": str(cache)}
    env.pop("MESA_SHADER_CACHE_DISABLE", None)
    run = functools.partial(subprocess.run, capture_output=True, text=True, env=env, cwd=tmp_path)
    first = run([sys.executable, "-m", "glslkit", "check", "x.vert", "f.frag"])
    assert first.returncode == 0, first.stderr
    second = run(
        [sys.executable, "-m", "glslkit", "check", "x.vert", "x.txt", "--stage", "x.txt=frag"]
    )
    assert second.returncode == 1
    # Mesa: "x.txt:2:15: error: `gl_Position' undeclared"; NVIDIA: "x.txt:2: error: gl_Position
    # is not accessible in this profile (C5052)"
    assert re.search(r"x\.txt:2:(\d+:)? error: .*gl_Position.* \[fragment shader\]", second.stderr)
    assert "lacks" not in second.stderr
