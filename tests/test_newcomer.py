"""What a newcomer's first hour found, through the CLI: a lone fragment shader beside an
unrelated program, a fragment shader given to dispatch, dispatch's default groups, printf's
heading, glslkit's own names in notes, and a target or a read-back too large for the
machine: each a clear message and a contract exit code, never a traceback."""

from __future__ import annotations

import os
import re
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import glslkit as gk
from glslkit.cli import main
from glslkit.errors import UniformError

LEARN_VS = """#version 330 core
layout (location = 0) in vec3 aPos;
uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;
void main() { gl_Position = projection * view * model * vec4(aPos, 1.0); }
"""
LEARN_FS = """#version 330 core
out vec4 FragColor;
void main() { FragColor = vec4(1.0, 0.5, 0.2, 1.0); }
"""
BOOK = """#ifdef GL_ES
precision mediump float;
#endif
uniform vec2 u_resolution;
void main() { gl_FragColor = vec4(gl_FragCoord.xy / u_resolution, 0.0, 1.0); }
"""


def _write(path: Path, text: str) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return str(path)


def test_check_of_two_folders_pairs_a_vertex_shader_only_within_its_folder(tmp_path, capsys):
    vs = _write(tmp_path / "learn" / "shader.vs", LEARN_VS)
    fs = _write(tmp_path / "learn" / "shader.fs", LEARN_FS)
    book = _write(tmp_path / "book" / "waves.frag", BOOK)
    assert main(["check", vs, fs, book]) == 0
    out = capsys.readouterr().out
    assert f"ok  {vs} + {fs}" in out
    assert f"ok  {book}  (vertex (supplied), fragment" in out


def test_one_vertex_shader_still_serves_every_fragment_shader_of_its_folder(tmp_path, capsys):
    quad = _write(tmp_path / "post" / "quad.vert", "#version 330 core\nin vec2 pos;\nout vec2 uv;\n"
                  "void main() { uv = pos * 0.5 + 0.5; gl_Position = vec4(pos, 0.0, 1.0); }\n")  # fmt: skip
    blur = _write(tmp_path / "post" / "blur.frag", "#version 330 core\nin vec2 uv;\nout vec4 c;\n"
                  "void main() { c = vec4(uv, 0.0, 1.0); }\n")  # fmt: skip
    tint = _write(tmp_path / "post" / "tint.frag", "#version 330 core\nin vec2 uv;\nout vec4 c;\n"
                  "void main() { c = vec4(1.0, uv, 1.0); }\n")  # fmt: skip
    assert main(["check", quad, blur, tint]) == 0
    out = capsys.readouterr().out
    assert f"ok  {quad} + {blur}" in out and f"ok  {quad} + {tint}" in out


def test_dispatch_of_a_fragment_shader_says_to_render_it(gpu, tmp_path, capsys):
    book = _write(tmp_path / "waves.frag", BOOK)
    assert main(["dispatch", book, "--out", f"x={tmp_path / 'x.npy'}"]) == 2
    err = capsys.readouterr().err
    assert "has no compute shader; render it with glslkit render" in err
    assert "outputs: )" not in err


def test_dispatch_without_groups_covers_the_elements_of_the_buffer_given(gpu, tmp_path, capsys):
    comp = _write(tmp_path / "double.comp", """#version 430
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Data { float values[]; };
void main() { uint i = gl_GlobalInvocationID.x; if (i < uint(values.length())) values[i] *= 2.0; }
""")  # fmt: skip
    data = np.arange(300, dtype=np.float32)  # not a multiple of 64: the last group is partial
    np.save(tmp_path / "d.npy", data)
    out = tmp_path / "o.npy"
    assert (
        main(["dispatch", comp, "--buffer", f"Data={tmp_path / 'd.npy'}", "--out", f"Data={out}"])
        == 0
    )
    np.testing.assert_array_equal(np.load(out), data * 2)
    captured = capsys.readouterr()
    assert "dispatched 5x1x1 groups" in captured.out
    assert "an invocation an element of Data.values (300 elements)" in captured.err


def test_printf_heads_a_vertex_record_once_with_its_stage(gpu, tmp_path, capsys):
    fx = _write(tmp_path / "v.glsl", """#version 430
-- Vertex
in vec3 position;
void main() { printf("p=%v3f", position); gl_Position = vec4(position, 1.0); }
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
""")  # fmt: skip
    assert main(["debug", fx, "--vertex", "1", "--size", "8"]) == 0
    out = capsys.readouterr().out
    assert "\nvertex 1\n" in f"\n{out}" and "vertex vertex" not in out


def test_glslkit_s_own_vertex_input_is_not_a_note(gpu, tmp_path, capsys):
    book = _write(tmp_path / "waves.frag", BOOK)
    assert main(["render", book, "--size", "8", "-o", str(tmp_path / "w.png")]) == 0
    assert "_gk_" not in capsys.readouterr().err


def test_a_target_the_driver_cannot_make_is_an_error_not_a_traceback(gpu, tmp_path, capsys):
    book = _write(tmp_path / "waves.frag", BOOK)
    out = tmp_path / "w.png"
    out.write_bytes(b"earlier")
    # the largest side and the most samples the driver allows: gigabytes past any card (an
    # H200's 139 GiB too: 32768^2 x 32 samples x 8 bytes is 256 GiB), past llvmpipe's RAM
    side = min(gpu.caps.limit("GL_MAX_TEXTURE_SIZE"), gpu.caps.limit("GL_MAX_RENDERBUFFER_SIZE"))
    samples = max(4, gpu.caps.limit("GL_MAX_SAMPLES"))
    code = main(["render", book, "--size", str(side), "--samples", str(samples), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1, err
    # either glslkit's memory check or the driver's refusal, said in one line
    assert f"could not make a {side}x{side} target with {samples} samples" in err or (
        "GiB is free on" in err
    ), err
    assert "Traceback" not in err
    assert out.read_bytes() == b"earlier"


@pytest.mark.skipif(sys.platform != "linux", reason="address-space limit (RLIMIT_AS) on Linux")
def test_running_out_of_memory_is_a_one_line_error(tmp_path):
    book = _write(tmp_path / "waves.frag", BOOK)

    def limit() -> (
        None
    ):  # 4 GiB of address space: the GL driver starts, a 1 GiB read-back does not fit
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))

    src = str(Path(__file__).parents[1] / "src")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run([sys.executable, "-m", "glslkit", "render", book, "--size", "16384",
                          "-o", str(tmp_path / "w.png")], capture_output=True, text=True,
                         preexec_fn=limit, env=env, timeout=600)  # fmt: skip
    if run.returncode == 3:  # NVIDIA's driver maps more than 4 GiB of address space to start
        pytest.skip(f"the GL driver does not start in 4 GiB of address space: {run.stderr[:200]}")
    assert run.returncode == 1, run.stderr
    assert "Traceback" not in run.stderr
    assert "out of memory" in run.stderr or "GiB is free on" in run.stderr, run.stderr


def test_a_folder_given_as_an_effect_is_a_usage_error_like_a_missing_file(tmp_path, capsys):
    (tmp_path / "shaders").mkdir()
    assert main(["render", str(tmp_path / "shaders"), "-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert "is a folder; give the files in it" in err
    assert main(["render", str(tmp_path / "nothing.frag"), "-o", str(tmp_path / "o.png")]) == 2


def test_an_unset_uniform_or_unbound_sampler_points_at_the_file_and_line_declaring_it(
    gpu, tmp_path, capsys
):
    vs = _write(tmp_path / "lit.vs", LEARN_VS)
    fs = _write(tmp_path / "lit.fs", """#version 330 core
out vec4 FragColor;
uniform sampler2D texture_diffuse1;
uniform float shininess;
layout(std140) uniform Light { vec4 colour; };
void main() { FragColor = texture(texture_diffuse1, vec2(0.5)) * shininess * colour; }
""")  # fmt: skip
    out = str(tmp_path / "o.png")
    assert main(["render", vs, fs, "-o", out]) == 1
    assert f"{fs}:3: error: sampler2D texture_diffuse1 has nothing bound" in capsys.readouterr().err
    np.save(tmp_path / "t.npy", np.ones((2, 2, 4), np.float32))
    tex = ["--texture", f"texture_diffuse1={tmp_path / 't.npy'}"]
    assert main(["render", vs, fs, "-o", out, *tex]) == 1
    assert f"{fs}:4: error: uniform not set: float shininess" in capsys.readouterr().err
    assert main(["render", vs, fs, "-o", out, *tex, "--set", "shininess=2"]) == 1
    err = capsys.readouterr().err
    assert f"{fs}:5: error: uniform block Light has no buffer bound" in err, err


PARTICLES = """#version 430
layout(local_size_x = 32) in;
struct Particle { vec3 pos; float mass; vec3 vel; uint id; };
layout(std430, binding = 0) buffer Particles { Particle particles[]; };
layout(std430, binding = 1) buffer Stats { uint count; float totalMass; };
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(particles.length())) return;
    particles[i].pos += particles[i].vel * particles[i].mass;
    particles[i].id = i * 10u;
    atomicAdd(count, 1u);
}
"""


@pytest.mark.parametrize("order", ["as-declared", "shuffled-float64"])
def test_a_structured_npy_fills_an_array_of_structs_and_comes_back_as_records(
    gpu, tmp_path, capsys, order
):
    comp = _write(tmp_path / "p.comp", PARTICLES)
    if order == "as-declared":
        dt = np.dtype([("pos", "<f4", (3,)), ("mass", "<f4"), ("vel", "<f4", (3,)), ("id", "<u4")])
    else:  # numpy's defaults and another order: packed at the block's offsets all the same
        dt = np.dtype([("id", "<i8"), ("vel", "<f8", (3,)), ("mass", "<f8"), ("pos", "<f8", (3,))])
    n = 45
    p = np.zeros(n, dt)
    p["pos"] = np.arange(3 * n).reshape(n, 3)
    p["vel"] = np.linspace(-1, 1, 3 * n).reshape(n, 3)
    p["mass"] = np.arange(n) % 4
    np.save(tmp_path / "p.npy", p)
    out, stats = tmp_path / "o.npy", tmp_path / "s.npy"
    assert main(["dispatch", comp, "--buffer", f"Particles={tmp_path / 'p.npy'}", "--buffer", "Stats=8",
                 "--out", f"Particles={out}", "--out", f"Stats={stats}"]) == 0  # fmt: skip
    got = np.load(out)
    assert got.shape == (n,) and got.dtype.names == ("pos", "mass", "vel", "id")
    assert [got.dtype.fields[k][1] for k in got.dtype.names] == [0, 12, 16, 28]  # std430 offsets
    want = p["pos"] + p["vel"] * p["mass"][:, None]
    np.testing.assert_allclose(got["pos"], want, rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(got["id"], np.arange(n) * 10)
    np.testing.assert_allclose(got["mass"], p["mass"])
    s = np.load(stats)
    assert s.shape == (1,) and s["count"][0] == n and s["totalMass"][0] == 0.0
    assert "Traceback" not in capsys.readouterr().err


def test_fixed_members_read_back_from_the_bytes_of_their_data_alone(gpu):
    """NVIDIA sizes `uint count; float totalMass;` at 8 bytes, Mesa at 16 (rounded up): the
    8 bytes are one record all the same (seen on an H200 as raw bytes)."""
    from glslkit.scene._buffers import block_records

    with gpu.effect(source=PARTICLES) as fx:
        layout = fx.block_layout("Stats")
    raw = np.array([45], np.uint32).tobytes() + np.array([2.5], np.float32).tobytes()
    for data in (raw, raw + bytes(8)):
        rec = block_records(layout, data)
        assert rec is not None and rec.shape == (1,)
        assert (rec["count"][0], rec["totalMass"][0]) == (45, 2.5)
    assert block_records(layout, raw[:7]) is None  # short of the data: no record


def test_a_structured_npy_of_other_fields_names_the_members_it_needs(gpu, tmp_path, capsys):
    comp = _write(tmp_path / "p.comp", PARTICLES)
    np.save(tmp_path / "w.npy", np.zeros(4, [("position", "<f4", (3,)), ("mass", "<f4")]))
    assert main(["dispatch", comp, "--buffer", f"Particles={tmp_path / 'w.npy'}", "--buffer", "Stats=8",
                 "--out", f"Stats={tmp_path / 's.npy'}"]) == 1  # fmt: skip
    err = capsys.readouterr().err
    assert "fields position, mass" in err and "the members of Particle (pos, mass, vel, id)" in err


def test_layout_takes_a_programs_stage_files_like_the_other_verbs(tmp_path, capsys):
    vert = _write(tmp_path / "lit.vert", "#version 430\nlayout(std140) uniform Camera { mat4 view; vec3 eye; };\n"
                  "in vec3 p;\nvoid main() { gl_Position = view * vec4(p + eye, 1.0); }\n")  # fmt: skip
    frag = _write(tmp_path / "lit.frag", "#version 430\nlayout(std430) buffer Lights { vec4 c[]; };\n"
                  "out vec4 o;\nvoid main() { o = c[0]; }\n")  # fmt: skip
    assert main(["layout", vert, frag]) == 0
    out = capsys.readouterr().out
    assert f"== {vert}" in out and f"== {frag}" in out
    assert (
        "uniform block Camera (std140), 80 bytes" in out and "buffer block Lights (std430)" in out
    )
    # a Vulkan program: Vulkan's rules for every file, also one that alone looks like GL GLSL
    (tmp_path / "lit.vert").write_text("#version 450\nlayout(push_constant) uniform P { mat4 mvp; } p;\n"
                                       "void main() { gl_Position = p.mvp * vec4(0.0); }\n")  # fmt: skip
    (tmp_path / "lit.frag").write_text("#version 450\nlayout(binding = 0) uniform U { float a[2]; };\n"
                                       "layout(location = 0) out vec4 c;\nvoid main() { c = vec4(a[1]); }\n")  # fmt: skip
    assert main(["layout", vert, frag]) == 0
    out = capsys.readouterr().out
    assert "uniform block U (std140)" in out and "driver's" not in out


def test_matrices_in_a_uniform_block_get_a_sphere_and_the_camera(gpu, tmp_path, capsys):
    """SuperBible style: proj_matrix and mv_matrix in a std140 block, normals read: with no
    --mesh that is a lit object, not a full-screen triangle without normals."""
    vert = _write(tmp_path / "lit.vert", """#version 410 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(std140) uniform Transforms { mat4 proj_matrix; mat4 mv_matrix; };
out vec3 vNormal;
void main() { vNormal = mat3(mv_matrix) * normal; gl_Position = proj_matrix * mv_matrix * vec4(position, 1.0); }
""")  # fmt: skip
    frag = _write(tmp_path / "lit.frag", "#version 410 core\nin vec3 vNormal;\nout vec4 color;\n"
                  "void main() { color = vec4(normalize(vNormal) * 0.5 + 0.5, 1.0); }\n")  # fmt: skip
    out = tmp_path / "l.npy"
    assert main(["render", vert, frag, "--size", "64", "-o", str(out)]) == 0
    assert "drawing the 'sphere' mesh" in capsys.readouterr().err
    img = np.load(out).astype(float) / 255  # GL order, [y, x]
    assert (img[0, 0, :3] == 0).all()  # the corner is background: the sphere is framed
    np.testing.assert_allclose(img[32, 32, :3], [0.5, 0.5, 1.0], atol=0.08)  # facing the camera


def test_printf_at_a_pixel_that_two_fragments_cover_says_why_it_prints_twice(gpu, tmp_path, capsys):
    fx = _write(tmp_path / "s.glsl", """#version 430
-- Vertex
in vec3 position;
uniform mat4 mvp;
void main() { gl_Position = mvp * vec4(position, 1.0); }
-- Fragment
out vec4 c;
void main() { printf("z=%f", gl_FragCoord.z); c = vec4(1.0); }
""")  # fmt: skip
    assert main(["debug", fx, "--mesh", "sphere", "--pixel", "16,16", "--size", "32"]) == 0
    out = capsys.readouterr().out
    assert out.count(f"{fx}:8: z=") == 2  # the sphere's front and back
    assert "every fragment there runs it, hidden ones too" in out
    assert (
        main(["debug", fx, "--mesh", "sphere", "--pixel", "16,16", "--size", "32", "--cull"]) == 0
    )
    out = capsys.readouterr().out
    assert out.count(f"{fx}:8: z=") == 1 and "hidden ones too" not in out


def test_structured_matrices_are_column_row_both_ways_and_lossy_values_are_refused(
    gpu, tmp_path, capsys
):
    comp = _write(tmp_path / "m.comp", """#version 430
layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer B { mat4 m; vec4 col1; uint id; };
void main() { col1 = m[1]; id += 1u; }
""")  # fmt: skip
    dt = np.dtype([("m", "<f4", (4, 4)), ("col1", "<f4", (4,)), ("id", "<u4")])
    rec = np.zeros(1, dt)
    rec["m"][0] = np.arange(16).reshape(4, 4)  # [column][row]: column 1 is 4, 5, 6, 7
    rec["id"] = 41
    np.save(tmp_path / "b.npy", rec)
    out = tmp_path / "o.npy"
    assert main(["dispatch", comp, "--buffer", f"B={tmp_path / 'b.npy'}", "--out", f"B={out}"]) == 0
    got = np.load(out)
    np.testing.assert_array_equal(got["m"][0], rec["m"][0])  # unchanged, not transposed
    np.testing.assert_array_equal(got["col1"][0], [4, 5, 6, 7])
    assert got["id"][0] == 42
    for field, bad, word in (("id", 1.7, "not a whole number"), ("id", -1, "does not fit")):
        wrong = np.zeros(1, [("m", "<f4", (4, 4)), ("col1", "<f4", (4,)), (field, "<f8")])
        wrong[field] = bad
        np.save(tmp_path / "w.npy", wrong)
        assert (
            main(["dispatch", comp, "--buffer", f"B={tmp_path / 'w.npy'}", "--out", f"B={out}"])
            == 1
        )
        err = capsys.readouterr().err
        assert word in err and "id" in err, err


def test_review_mends_backbuffer_pairing_groups_and_declarators(gpu, tmp_path, capsys):
    """What a review of the above found: each a regression the first version had."""
    # a backbuffer only in a comment is no pipeline; a --texture backbuffer is the user's texture
    post = _write(tmp_path / "post.frag", "#version 330 core\n/* uniform sampler2D backbuffer; */\n"
                  "uniform sampler2D backbuffer;\nout vec4 color;\n"
                  "void main() { color = texelFetch(backbuffer, ivec2(0), 0); }\n")  # fmt: skip
    commented = _write(tmp_path / "c.frag", "#version 330 core\n// uniform sampler2D backbuffer;\n"
                       "out vec4 color;\nvoid main() { color = vec4(1.0); }\n")  # fmt: skip
    assert (
        main(
            [
                "render",
                commented,
                "--mesh",
                "fullscreen",
                "--size",
                "4",
                "-o",
                str(tmp_path / "c.png"),
            ]
        )
        == 0
    )
    np.save(tmp_path / "t.npy", np.full((2, 2, 4), 0.75, np.float32))
    out = tmp_path / "p.npy"
    assert (
        main(
            [
                "render",
                post,
                "--size",
                "4",
                "--texture",
                f"backbuffer={tmp_path / 't.npy'}",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    np.testing.assert_allclose(np.load(out)[..., 0] / 255, 0.75, atol=1 / 255)
    # ./quad.vert and blur.frag are one folder however they are written
    _write(tmp_path / "pr" / "quad.vert", "#version 330 core\nin vec2 pos;\nout vec2 uv;\n"
                  "void main() { uv = pos; gl_Position = vec4(pos, 0.0, 1.0); }\n")  # fmt: skip
    for name in ("blur", "tone"):
        _write(tmp_path / "pr" / f"{name}.frag", "#version 330 core\nin vec2 uv;\nout vec4 c;\n"
               "void main() { c = vec4(uv, 0.0, 1.0); }\n")  # fmt: skip
    cwd = os.getcwd()
    os.chdir(tmp_path / "pr")
    try:
        capsys.readouterr()
        assert main(["check", "./quad.vert", "blur.frag", "tone.frag"]) == 0
        text = capsys.readouterr().out
    finally:
        os.chdir(cwd)
    assert "./quad.vert + blur.frag" in text and "./quad.vert + tone.frag" in text
    # Shadertoy inputs declared two to a line
    toy = _write(tmp_path / "two.frag", "uniform float iTime, iTimeDelta;\nuniform vec3 iResolution;\n"
                 "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, iTime + iTimeDelta, 1.0); }\n")  # fmt: skip
    assert main(["render", toy, "--size", "4", "-o", str(tmp_path / "t.png")]) == 0


def test_a_two_dimensional_work_group_is_not_guessed_over_a_buffer(gpu, tmp_path, capsys):
    comp = _write(tmp_path / "sq.comp", """#version 430
layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) buffer Data { float v[]; };
void main() { uint i = gl_GlobalInvocationID.x; if (i < uint(v.length())) v[i] += 1.0; }
""")  # fmt: skip
    np.save(tmp_path / "d.npy", np.zeros(200, np.float32))
    assert (
        main(
            [
                "dispatch",
                comp,
                "--buffer",
                f"Data={tmp_path / 'd.npy'}",
                "--out",
                f"Data={tmp_path / 'o.npy'}",
            ]
        )
        == 0
    )
    assert "no --groups: one work group (give --groups X,Y,Z for more)" in capsys.readouterr().err


def test_tessellation_in_point_mode_still_feeds_a_geometry_shader_of_points(gpu, tmp_path):
    fx = _write(tmp_path / "tp.glsl", """#version 410 core
-- Vertex
in vec3 position;
void main() { gl_Position = vec4(position, 1.0); }
-- TessControl
layout(vertices = 3) out;
void main() { gl_out[gl_InvocationID].gl_Position = gl_in[gl_InvocationID].gl_Position;
              gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = 2.0; gl_TessLevelInner[0] = 2.0; }
-- TessEval
layout(triangles, point_mode) in;
void main() { gl_Position = gl_TessCoord.x * gl_in[0].gl_Position + gl_TessCoord.y * gl_in[1].gl_Position + gl_TessCoord.z * gl_in[2].gl_Position; }
-- Geometry
layout(points) in;
layout(points, max_vertices = 1) out;
void main() { gl_Position = gl_in[0].gl_Position; EmitVertex(); }
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
""")  # fmt: skip
    assert (
        main(["render", fx, "--mesh", "icosahedron", "--size", "8", "-o", str(tmp_path / "t.png")])
        == 0
    )


ONE_EACH = """#version 430
layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer Data { float v[]; };
void main() { v[gl_GlobalInvocationID.x] += 1.0; }
"""


def test_a_buffer_of_few_elements_comes_back_as_given_and_too_many_groups_are_named(
    gpu, tmp_path, capsys
):
    comp = _write(tmp_path / "one.comp", ONE_EACH)
    np.save(tmp_path / "one.npy", np.array([3.0], np.float32))  # fewer bytes than a block's minimum
    out = tmp_path / "o.npy"
    assert (
        main(["dispatch", comp, "--buffer", f"Data={tmp_path / 'one.npy'}", "--out", f"Data={out}"])
        == 0
    )
    np.testing.assert_array_equal(np.load(out), [4.0])  # one in, one out: not the padding
    assert "1 group of 1, an invocation an element of Data.v (1 element)" in capsys.readouterr().err
    most = gpu.mgl.info["GL_MAX_COMPUTE_WORK_GROUP_COUNT"][0]  # 65535 on Mesa; NVIDIA: 2^31 - 1
    if most > 1 << 20:
        return  # a buffer of more elements than groups would be gigabytes
    np.save(tmp_path / "many.npy", np.zeros(most + 1, np.float32))
    assert (
        main(
            ["dispatch", comp, "--buffer", f"Data={tmp_path / 'many.npy'}", "--out", f"Data={out}"]
        )
        == 1
    )
    assert f"{most + 1} work groups along x: this driver runs at most" in capsys.readouterr().err


MEAN = """#version 430
layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer Data { float values[]; };
layout(std430, binding = 1) buffer Result { float mean; uint count; };
void main() {
    float s = 0.0;
    for (int i = 0; i < values.length(); i++) s += values[i];
    mean = s / float(values.length());
    count = uint(values.length());
}
"""


@pytest.mark.parametrize("n", [1, 3, 5])
def test_a_runtime_array_given_fewer_bytes_than_the_blocks_minimum_has_their_length(
    gpu, tmp_path, n
):
    """Found by a hostile-input pass: the buffer was padded to the driver's block size and
    bound whole, so `values.length()` was 4 for 1-3 floats (Mesa: 16 bytes) and the mean was
    off. The bound range is now the bytes given."""
    comp = _write(tmp_path / "mean.comp", MEAN)
    values = np.arange(1, n + 1, dtype=np.float32) * 1.5
    np.save(tmp_path / "v.npy", values)
    out = tmp_path / "r.npy"
    assert main(["dispatch", comp, "--groups", "1", "--buffer", f"Data={tmp_path / 'v.npy'}",
                 "--buffer", "Result=8", "--out", f"Result={out}"]) == 0  # fmt: skip
    got = np.load(out)
    assert got["count"][0] == n
    np.testing.assert_allclose(got["mean"][0], values.mean(), rtol=1e-6)
    # BYTES of zeros: the length counts the bytes asked for, after the fixed member
    fixed = _write(tmp_path / "l.comp", "#version 430\nlayout(local_size_x = 1) in;\n"
                   "layout(std430) buffer L { uint n; float vals[]; };\nvoid main() { n = uint(vals.length()); }\n")  # fmt: skip
    assert main(["dispatch", fixed, "--groups", "1", "--buffer", f"L={4 + 4 * (n - 1)}",
                 "--out", f"L={tmp_path / 'l.npy'}"]) == 0  # fmt: skip
    assert np.load(tmp_path / "l.npy").view(np.uint32)[0] == n - 1


def test_rows_of_another_width_are_refused_not_re_cut(gpu, tmp_path, capsys):
    """Found by a hostile-input pass: a (4, 3) array for `vec4 colours[]` became 3 vec4s of
    mixed-up components, silently. An (N, 4) array and a flat multiple of 4 still go in."""
    comp = _write(tmp_path / "v4.comp", "#version 430\nlayout(local_size_x = 1) in;\n"
                  "layout(std430) buffer Cols { vec4 colours[]; };\nvoid main() { colours[0].x += 1.0; }\n")  # fmt: skip
    rgb = np.arange(12, dtype=np.float32)
    for name, arr in (("rgb.npy", rgb.reshape(4, 3)), ("six.npy", np.zeros((2, 6), np.float32))):
        np.save(tmp_path / name, arr)
        argv = [
            "dispatch",
            comp,
            "--groups",
            "1",
            "--buffer",
            f"Cols={tmp_path / name}",
            "--out",
            f"Cols={tmp_path / 'o.npy'}",
        ]
        assert main(argv) == 1
        assert "are not re-cut into rows of 4" in capsys.readouterr().err
    for arr in (rgb.reshape(3, 4), rgb):
        np.save(tmp_path / "ok.npy", arr)
        out = tmp_path / "o.npy"
        assert main(["dispatch", comp, "--groups", "1", "--buffer", f"Cols={tmp_path / 'ok.npy'}",
                     "--out", f"Cols={out}"]) == 0  # fmt: skip
        np.testing.assert_array_equal(
            np.load(out), rgb.reshape(3, 4) + [[1, 0, 0, 0], [0] * 4, [0] * 4]
        )


def test_an_element_of_a_storage_block_array_is_named_like_in_python(gpu, tmp_path, capsys):
    """Found by a hostile-input pass: `--buffer B[0]=...` was refused as a malformed NAME
    (and the message's example named --texture), though fx.bind_block("B[0]", ...) works."""
    comp = _write(tmp_path / "ba.comp", "#version 430\nlayout(local_size_x = 4) in;\n"
                  "layout(std430) buffer B { float v[4]; } bs[2];\n"
                  "void main() { uint i = gl_GlobalInvocationID.x; bs[0].v[i] += 1.0; bs[1].v[i] *= 2.0; }\n")  # fmt: skip
    np.save(tmp_path / "b.npy", np.arange(4, dtype=np.float32))
    b = str(tmp_path / "b.npy")
    o0, o1 = tmp_path / "o0.npy", tmp_path / "o1.npy"
    assert main(["dispatch", comp, "--groups", "1", "--buffer", f"B[0]={b}", "--buffer", f"B[1]={b}",
                 "--out", f"B[0]={o0}", "--out", f"B[1]={o1}"]) == 0  # fmt: skip
    np.testing.assert_array_equal(np.load(o0), np.arange(4) + 1)
    np.testing.assert_array_equal(np.load(o1), np.arange(4) * 2)
    capsys.readouterr()
    assert main(["dispatch", comp, "--buffer", f"B 0={b}", "--out", f"B[0]={o0}"]) == 2
    assert "e.g. --buffer Data=values.npy" in capsys.readouterr().err


def test_a_storage_block_set_by_member_comes_back_with_out(gpu, tmp_path):
    """Found by a hostile-input pass: `--set Fixed.a=... --out Fixed=...` was refused ("has
    no buffer") though glslkit makes and binds a buffer for members set by name."""
    comp = _write(tmp_path / "fixed.comp", "#version 430\nlayout(local_size_x = 1) in;\n"
                  "layout(std430) buffer Fixed { float a; vec3 v; };\n"
                  "void main() { a = a * 2.0; v = v + vec3(1.0); }\n")  # fmt: skip
    out = tmp_path / "f.npy"
    assert main(["dispatch", comp, "--groups", "1", "--set", "Fixed.a=1.5", "--set", "Fixed.v=1,2,3",
                 "--out", f"Fixed={out}"]) == 0  # fmt: skip
    got = np.load(out)
    assert got["a"][0] == 3.0 and list(got["v"][0]) == [2, 3, 4]


def test_structured_input_takes_nested_records_and_one_field_records(gpu, tmp_path, capsys):
    comp = _write(tmp_path / "n.comp", """#version 430
layout(local_size_x = 1) in;
struct In { vec2 a; float w; };
struct P { In in0; vec4 c; };
layout(std430, binding = 0) buffer Data { uint count; float scale; P items[]; };
layout(std430, binding = 1) buffer Flat { float f[]; };
void main() { uint i = gl_GlobalInvocationID.x; items[i].c *= scale * items[i].in0.w; f[i] = items[i].in0.a.y; }
""")  # fmt: skip
    inner = np.dtype([("a", "<f4", (2,)), ("w", "<f4")])
    rec = np.zeros(
        1,
        [("count", "<u4"), ("scale", "<f4"), ("items", [("in0", inner), ("c", "<f4", (4,))], (3,))],
    )
    rec["scale"] = 2
    rec["items"][0]["c"] = np.arange(12).reshape(3, 4)
    rec["items"][0]["in0"]["w"] = [1, 2, 3]
    rec["items"][0]["in0"]["a"] = [[0, 5], [0, 6], [0, 7]]
    np.save(tmp_path / "n.npy", rec)
    np.save(tmp_path / "f.npy", np.zeros(3, [("f", "<f4")]))  # records of the block's one array
    data, flat = tmp_path / "d.npy", tmp_path / "f_out.npy"
    assert main(["dispatch", comp, "--buffer", f"Data={tmp_path / 'n.npy'}", "--buffer", f"Flat={tmp_path / 'f.npy'}",
                 "--out", f"Data={data}", "--out", f"Flat={flat}"]) == 0  # fmt: skip
    np.testing.assert_array_equal(np.load(flat), [5, 6, 7])
    raw = np.load(data)  # no numpy view of fixed members before a runtime array: bytes, said so
    assert (
        raw.dtype == np.uint8
        and "raw bytes (uint8): numpy has no view of block 'Data'" in capsys.readouterr().err
    )
    c = raw[16:].view(np.float32).reshape(3, 8)[:, 4:]  # items at 16, 32 bytes each, c at 16
    np.testing.assert_array_equal(c, np.arange(12).reshape(3, 4) * 2 * np.array([1, 2, 3])[:, None])


def test_shadertoy_in_es_1_and_preprocessed_declarations(gpu, tmp_path):
    es1 = _write(tmp_path / "es1.frag", "#version 100\nprecision highp float;\n"
                 "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.5, 1.0); }\n")  # fmt: skip
    dead = _write(tmp_path / "dead.frag", "#if 0\nuniform float iTime;\n#endif\n"
                  "void mainImage(out vec4 c, in vec2 p) { c = vec4(fract(iTime)); }\n")  # fmt: skip
    for fx in (es1, dead):
        out = tmp_path / "o.npy"
        assert main(["render", fx, "--size", "4", "-o", str(out)]) == 0
    if shutil.which("glslangValidator"):
        assert (
            main(["compile", dead, "--spirv", str(tmp_path / "spv")]) == 0
        )  # its uniforms auto-mapped


def test_check_pairs_a_shared_vertex_shader_only_with_its_own_language(tmp_path, capsys):
    quad = _write(tmp_path / "quad.vert", "#version 330 core\nin vec2 pos;\nout vec2 uv;\n"
                  "void main() { uv = pos; gl_Position = vec4(pos, 0.0, 1.0); }\n")  # fmt: skip
    post = _write(
        tmp_path / "post.frag",
        "#version 330 core\nin vec2 uv;\nout vec4 c;\nvoid main() { c = vec4(uv, 0.0, 1.0); }\n",
    )
    book = _write(tmp_path / "circle.frag", BOOK)
    assert main(["check", book, post, quad]) == 0
    out = capsys.readouterr().out
    assert f"ok  {book}  (vertex (supplied)" in out and f"ok  {post} + {quad}" in out


def test_an_error_at_the_very_end_of_a_file_is_on_its_last_line(gpu, tmp_path, capsys):
    open_comment = _write(
        tmp_path / "oc.frag",
        "#version 330 core\nout vec4 o;\nvoid main() { o = vec4(1.0); }\n/* open",
    )
    no_end = _write(
        tmp_path / "nl.frag", "#version 330 core\nout vec4 o;\nvoid main() { o = vec4(1)"
    )
    assert main(["check", open_comment]) == 1
    assert f"{open_comment}:4" in capsys.readouterr().err
    assert main(["check", no_end]) == 1
    err = capsys.readouterr().err
    assert f"{no_end}:3" in err and "<glslkit>" not in err


def test_layout_json_of_several_files_is_one_document_and_vulkan_only_layouts_are_refused(
    tmp_path, capsys
):
    import json

    a = _write(tmp_path / "a.vert", "#version 430\nlayout(std140) uniform Cam { mat4 view; };\n"
               "void main() { gl_Position = view[0]; }\n")  # fmt: skip
    b = _write(
        tmp_path / "b.frag",
        "#version 430\nlayout(std430) buffer L { vec4 c[]; };\nout vec4 o;\nvoid main() { o = c[0]; }\n",
    )
    assert main(["layout", a, b, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [(d["file"], [x["block"] for x in d["blocks"]]) for d in doc] == [
        (a, ["Cam"]),
        (b, ["L"]),
    ]
    for qual in ("scalar", "shared"):
        vk = _write(tmp_path / f"{qual}.comp", f"#version 450\nlayout(local_size_x = 1) in;\n"
                    f"layout(set = 0, binding = 0, {qual}) buffer S {{ vec3 a; float b; }} s;\nvoid main() {{ s.b = 1.0; }}\n")  # fmt: skip
        assert main(["layout", vk]) == 1
        err = capsys.readouterr().err
        assert f"{vk}:3" in err and "block S" in err and qual in err


def test_layout_table_shows_every_row_of_an_array_of_arrays(tmp_path, capsys):
    comp = _write(
        tmp_path / "two.comp",
        "#version 430\nlayout(std430) buffer Data { float f[2][3]; vec4 t; };\nvoid main() {}\n",
    )
    assert main(["layout", comp]) == 0
    out = capsys.readouterr().out
    assert (
        "float f[1][0]" in out and "      24     8" in out
    )  # bytes 12..24 are f[1][*]; 24..32 padding


def test_probes_in_a_pipeline_go_to_the_passes_compiling_their_file(gpu, tmp_path, capsys):
    _write(
        tmp_path / "scene.frag",
        "#version 330 core\nout vec4 col;\nvoid main() { col = vec4(gl_FragCoord.xy / 8.0, 0.0, 1.0); }\n",
    )
    _write(tmp_path / "comp.frag", "#version 330 core\nuniform sampler2D src;\nout vec4 o;\nvoid main() {\n"
           "    vec4 z = texelFetch(src, ivec2(gl_FragCoord.xy), 0);\n    o = z * 0.5;\n}\n")  # fmt: skip
    toml = _write(tmp_path / "post.toml", 'size = [8, 8]\n[[pass]]\nname = "scene"\neffect = "scene.frag"\n'
                  'outputs = { col = "rgba8" }\n[[pass]]\nname = "composite"\neffect = "comp.frag"\n'
                  'inputs = { src = "scene.col" }\noutputs = { o = "rgba8" }\n')  # fmt: skip
    assert main(["debug", toml, "--pixel", "3,3", "--probe", "comp.frag:5:z"]) == 0
    out = capsys.readouterr().out
    assert "== pass composite" in out and "== pass scene" not in out
    assert "comp.frag:5: z = (0.439216, 0.439216, 0, 1)" in out  # (3.5 / 8) in rgba8
    assert main(["debug", toml, "--probe", "nofile.frag:5:z"]) == 2
    assert "no pass of post.toml compiles nofile.frag" in capsys.readouterr().err
    assert main(["debug", toml, "--probe", "comp.frag:abc:z"]) == 2
    assert "write FILE:LINE:EXPR" in capsys.readouterr().err


def test_a_pipeline_pass_that_writes_an_output_it_does_not_list_says_where_to_add_it(
    gpu, tmp_path, capsys
):
    _write(tmp_path / "trail.frag", "#version 330 core\nlayout(location = 0) out vec4 color;\n"
           "layout(location = 1) out vec4 age;\nvoid main() { color = vec4(1.0); age = vec4(0.5); }\n")  # fmt: skip
    toml = _write(tmp_path / "e.toml", 'size = [4, 4]\n[[pass]]\nname = "trail"\neffect = "trail.frag"\n'
                  'outputs = { color = "rgba16f" }\n')  # fmt: skip
    assert main(["render", toml, "-o", str(tmp_path / "e.png")]) == 1
    err = capsys.readouterr().err
    assert (
        f"{toml}:5: error: pass 'trail': outputs: " in err
        and "trail.frag also writes 'age'; add it" in err
    )


def test_gif_frame_delays_are_what_gif_can_hold(gpu, tmp_path, capsys):
    from PIL import Image

    toy = _write(
        tmp_path / "t.frag",
        "void mainImage(out vec4 c, in vec2 p) { c = vec4(fract(iTime * 7.0)); }\n",
    )
    for fps, delay in ((12, 80), (1000, 20)):
        out = tmp_path / f"t{fps}.gif"
        assert (
            main(["render", toy, "--size", "4", "--frames", "3", "--fps", str(fps), "-o", str(out)])
            == 0
        )
        with Image.open(out) as im:
            assert im.info["duration"] == delay
    assert "a GIF holds at most 50 frames a second" in capsys.readouterr().err
    assert (
        main(["render", toy, "--size", "4", "--frames", "1", "-o", str(tmp_path / "one.gif")]) == 2
    )
    assert "need --frames N of 2 or more" in capsys.readouterr().err


def test_a_selection_that_cannot_match_is_a_usage_error(gpu, tmp_path, capsys):
    fx = _write(tmp_path / "f.glsl", "#version 430\n-- Vertex\nin vec3 position;\n"
                "void main() { gl_Position = vec4(position, 1.0); }\n-- Fragment\nout vec4 c;\n"
                "void main() { printf(\"x=%f\", gl_FragCoord.x); c = vec4(1.0); }\n")  # fmt: skip
    assert main(["debug", fx, "--size", "64", "--pixel", "100,100"]) == 2
    assert "--pixel 100,100: outside the 64x64 target" in capsys.readouterr().err
    assert main(["debug", fx, "--size", "64", "--invocation", "0,0,0"]) == 2
    assert "has no compute shader" in capsys.readouterr().err
    assert main(["debug", fx, "--size", "64", "--pixel", "63,0", "--mesh", "fullscreen"]) == 0
    assert "x=63.5" in capsys.readouterr().out


def test_zero_elements_run_nothing(gpu, tmp_path, capsys):
    comp = _write(tmp_path / "one.comp", ONE_EACH)
    np.save(tmp_path / "none.npy", np.zeros(0, np.float32))
    out = tmp_path / "o.npy"
    assert (
        main(
            ["dispatch", comp, "--buffer", f"Data={tmp_path / 'none.npy'}", "--out", f"Data={out}"]
        )
        == 0
    )
    assert "holds no elements; nothing to run" in capsys.readouterr().err
    assert np.load(out).shape == (0,)


def test_python_api_misuse_is_named(gpu):
    import glslkit as gk

    other = gk.Context()
    try:
        src = "#version 430\n-- Fragment\nuniform sampler2D src;\nout vec4 c;\nvoid main() { c = texelFetch(src, ivec2(0), 0); }\n"
        with gpu.effect(source=src) as fx, other.texture((2, 2), "rgba8") as theirs:
            with pytest.raises(gk.UniformError, match="belongs to another Context"):
                fx["src"] = theirs
        with other.effect(source=src) as theirs_fx, gpu.target((2, 2)) as t:
            with pytest.raises(gk.InputError, match="different Contexts"):
                t.fullscreen(theirs_fx)
    finally:
        other.release()
    comp = "#version 430\nlayout(local_size_x = 1) in;\nlayout(std430) buffer Vals { float v[]; };\nvoid main() { v[0] = 1.0; }\n"
    with gpu.effect(source=comp) as cs:
        with pytest.raises(gk.UniformError, match="takes a BlockBuffer or a Buffer"):
            cs.bind_block("Vals", np.zeros(4))
        for bad in ((2.5,), (100000,), (-1,)):
            with pytest.raises(gk.InputError):
                cs.dispatch(*bad)
    with pytest.raises(gk.InputError, match="give bytes or a numpy array"):
        gpu.buffer([1, 2, 3])
    with gpu.pipeline_statistics():
        with pytest.raises(gk.InputError, match="inside another"):
            gpu.pipeline_statistics().__enter__()


def test_a_texture_of_the_wrong_shape_or_image_format_is_refused(gpu):
    import glslkit as gk

    comp = ("#version 430\nlayout(local_size_x = 4, local_size_y = 4) in;\nlayout(r32f) uniform image2D img;\n"
            "void main() { ivec2 p = ivec2(gl_GlobalInvocationID.xy); imageStore(img, p, vec4(p.x * 10 + p.y)); }\n")  # fmt: skip
    frag = "#version 430\n-- Fragment\nuniform sampler2D s;\nout vec4 c;\nvoid main() { c = texture(s, vec2(0.5)); }\n"
    with (
        gpu.effect(source=comp) as cs,
        gpu.texture((4, 4), "rgba8") as wrong,
        gpu.texture((4, 4), "r32f") as right,
    ):
        with pytest.raises(gk.UniformError, match=r"layout\(r32f\); this texture is rgba8"):
            cs["img"] = wrong
        cs["img"] = right
        cs.dispatch(1)
        y, x = np.mgrid[0:4, 0:4]
        np.testing.assert_array_equal(right.read()[..., 0], x * 10 + y)
    layers = np.full((2, 4, 4, 4), 200, np.uint8)
    with gpu.effect(source=frag) as fx, gpu.texture_stack("2d_array", layers) as stack:
        with pytest.raises(gk.UniformError, match="is sampler2D; this texture is 2DArray"):
            fx["s"] = stack


@pytest.mark.parametrize(("fmt", "values", "said"), [
    ("r32ui", 1.7, "holds whole numbers"), ("r32i", float("nan"), "holds whole numbers"),
    ("r16f", 70000.0, "half floats (to 65504)"), ("r8ui", 300, "holds 0..255"),
])  # fmt: skip
def test_texture_data_that_the_format_cannot_hold_is_refused(gpu, fmt, values, said):
    import glslkit as gk

    with pytest.raises(gk.InputError, match=re.escape(said)) as caught:
        gpu.texture((2, 2), fmt, np.full((2, 2), values))
    assert "8-bit format" not in str(caught.value)  # that hint is for rgba8 and its kin only


def test_a_mip_level_or_offset_that_is_not_there_is_named(gpu):
    import glslkit as gk

    with gpu.texture((4, 4), "rgba8") as flat, gpu.texture((4, 4), "rgba8", mipmaps=True) as mipped:
        with pytest.raises(gk.InputError, match=r"levels 0\.\.0 \(make it with mipmaps=True"):
            flat.write(np.zeros((2, 2, 4), np.uint8), level=1)
        mipped.write(np.full((1, 1, 4), 9, np.uint8), level=2)
        with pytest.raises(gk.InputError, match=r"levels 0\.\.2"):
            mipped.write(np.zeros((1, 1, 4), np.uint8), level=3)
    with gpu.buffer(size=16) as buf, pytest.raises(gk.InputError, match="a byte offset, 0 or more"):
        buf.write(b"1234", offset=-4)


def test_transform_feedback_checks_its_sizes_and_layout(gpu):
    import glslkit as gk

    src = ("#version 430\nin vec4 pos;\nin vec4 vel;\nout vec4 opos;\nout vec4 ovel;\n"
           "void main() { opos = pos + vel; ovel = vel; }\n")  # fmt: skip
    records = np.arange(80, dtype=np.float32).reshape(10, 8)
    with gpu.effect(source=src, varyings=["opos", "ovel"]) as fx, gpu.buffer(records) as source:
        tf = gpu.transform(fx, "4f 4f", ["pos", "vel"])
        with (
            gpu.buffer(size=16) as small,
            pytest.raises(gk.InputError, match="the destination holds 16"),
        ):
            tf.run(source, small, 10)
        with gpu.buffer(size=320) as dest:
            with pytest.raises(gk.InputError, match="the source holds 320"):
                tf.run(source, dest, 11)
            tf.run(source, dest, 10)
            got = dest.read(np.float32).reshape(10, 8)
        np.testing.assert_array_equal(got[:, :4], records[:, :4] + records[:, 4:])
        np.testing.assert_array_equal(got[:, 4:], records[:, 4:])
        bad = gpu.transform(fx, "4f", ["pos", "vel"])
        with gpu.buffer(size=320) as dest, pytest.raises(gk.InputError, match="one format each"):
            bad.run(source, dest, 10)
        tf.release()
        bad.release()


def test_sampling_the_texture_a_draw_writes_is_refused(gpu):
    import glslkit as gk

    src = "#version 430\n-- Fragment\nuniform sampler2D src;\nout vec4 c;\nvoid main() { c = texelFetch(src, ivec2(0), 0) + 0.25; }\n"
    with (
        gpu.effect(source=src) as fx,
        gpu.texture((4, 4), "rgba8") as a,
        gpu.texture((4, 4), "rgba8") as b,
    ):
        with gpu.target_for(a, depth=False) as t:
            fx["src"] = a
            with pytest.raises(gk.InputError, match="feedback loop"):
                t.fullscreen(fx)
            fx["src"] = b  # the other texture of a ping-pong pair: fine
            t.fullscreen(fx)
            np.testing.assert_allclose(t.read()[..., 0] / 255, 0.25, atol=1 / 255)


def test_second_review_mends(gpu, tmp_path, capsys):
    """A stage-less generator stays a vertex shader for capture; an image's format is read from
    live code only; a picture fills a layout(rgba32f) image; a pipeline's --pixel is checked
    against the pipeline's size; --groups past the driver's limit is exit 1; GIF 40 fps is 30 ms."""
    from PIL import Image

    gen = _write(
        tmp_path / "gen.glsl",
        "#version 330\nout vec3 p;\nout float w;\nvoid main() { p = vec3(1, 2, 3); w = 4.0; }\n",
    )
    assert main(["capture", gen, "-o", str(tmp_path / "g.npz")]) == 0
    got = np.load(tmp_path / "g.npz")
    assert got["p"][0].tolist() == [1, 2, 3] and got["w"][0].tolist() == [4]
    # layout(format) from live code only
    src = ("#version 430\nlayout(local_size_x = 4, local_size_y = 4) in;\n// was: layout(rgba8) uniform image2D img;\n"
           "#ifdef HALF\nlayout(rgba16f) uniform image2D img;\n#else\nlayout(binding = 0) uniform layout(RGBA32F) writeonly image2D img;\n"
           "#endif\nvoid main() { imageStore(img, ivec2(gl_GlobalInvocationID.xy), vec4(1.0)); }\n")  # fmt: skip
    with gpu.effect(source=src) as cs, gpu.texture((4, 4), "rgba32f") as t:
        cs["img"] = t
    # a PNG into a layout(rgba32f) image: its 0..1 values as floats
    comp = _write(tmp_path / "img.comp", "#version 430\nlayout(local_size_x = 4, local_size_y = 4) in;\n"
                  "layout(rgba32f, binding = 0) readonly uniform image2D src;\n"
                  "layout(rgba32f, binding = 1) writeonly uniform image2D dst;\n"
                  "void main() { ivec2 p = ivec2(gl_GlobalInvocationID.xy); imageStore(dst, p, imageLoad(src, p) * 2.0); }\n")  # fmt: skip
    Image.fromarray(np.full((4, 4, 3), 128, np.uint8)).save(tmp_path / "in.png")
    out = tmp_path / "d.npy"
    assert main(["dispatch", comp, "--groups", "1,1", "--texture", f"src={tmp_path / 'in.png'}",
                 "--image", "dst=4x4:rgba32f", "--out", f"dst={out}"]) == 0  # fmt: skip
    np.testing.assert_allclose(np.load(out)[..., :3], 2 * 128 / 255, rtol=1e-6)
    many = gpu.mgl.info["GL_MAX_COMPUTE_WORK_GROUP_COUNT"][0] + 1
    assert main(["dispatch", comp, "--groups", f"{many},1", "--texture", f"src={tmp_path / 'in.png'}",
                 "--image", "dst=4x4:rgba32f", "--out", f"dst={out}"]) == 1  # fmt: skip
    assert f"--groups {many},1,1: {many} work groups along x" in capsys.readouterr().err
    # a 640x480 pipeline takes --pixel 600,400 (not a 512x512 default)
    examples = Path(__file__).resolve().parents[1] / "examples"
    assert main(["debug", str(examples / "ssao.toml"), "--pixel", "600,400", "-q"]) == 0
    capsys.readouterr()
    toy = _write(
        tmp_path / "t.frag",
        "void mainImage(out vec4 c, in vec2 p) { c = vec4(fract(iTime * 7.0)); }\n",
    )
    assert (
        main(
            [
                "render",
                toy,
                "--size",
                "4",
                "--frames",
                "3",
                "--fps",
                "40",
                "-o",
                str(tmp_path / "t.gif"),
            ]
        )
        == 0
    )
    with Image.open(tmp_path / "t.gif") as im:
        assert im.info["duration"] == 30


def test_capture_without_a_position_like_output_writes_the_varyings_to_npz(gpu, tmp_path, capsys):
    gen = _write(
        tmp_path / "w.glsl",
        "#version 330\nout float w;\nvoid main() { w = float(gl_VertexID) + 4.0; }\n",
    )
    assert main(["capture", gen, "-o", str(tmp_path / "w.npz")]) == 0
    got = np.load(tmp_path / "w.npz")
    np.testing.assert_array_equal(got["w"].ravel(), [4, 5, 6])  # the fullscreen mesh's 3 vertices
    assert "no position-like output" in capsys.readouterr().out
    assert main(["capture", gen, "-o", str(tmp_path / "w.obj")]) == 1
    assert "save every varying as .npz" in capsys.readouterr().err


def test_layout_of_a_programs_stages_says_where_one_block_is_laid_out_two_ways(tmp_path, capsys):
    vert = _write(tmp_path / "cam.vert", "#version 430\nlayout(std140) uniform Cam { mat4 view; vec3 eye; float t; };\n"
                  "in vec3 p;\nvoid main() { gl_Position = view * vec4(p + eye * t, 1.0); }\n")  # fmt: skip
    frag = _write(tmp_path / "cam.frag", "#version 430\nlayout(std140) uniform Cam { mat4 view; vec4 eye; float t; };\n"
                  "out vec4 o;\nvoid main() { o = eye * t; }\n")  # fmt: skip
    assert main(["layout", vert, frag]) == 1
    out = capsys.readouterr().out
    assert f"MISMATCH uniform block Cam: {vert} makes it 80 bytes, {frag} 96" in out
    assert "eye vec3 at 64" in out and "eye vec4 at 64" in out
    same = _write(tmp_path / "cam2.frag", "#version 430\nlayout(std140) uniform Cam { mat4 view; vec3 eye; float t; };\n"
                  "out vec4 o;\nvoid main() { o = vec4(eye * t, 1.0) * view; }\n")  # fmt: skip
    assert main(["layout", vert, same]) == 0
    assert "MISMATCH" not in capsys.readouterr().out


def test_a_fragment_files_colour_and_normal_inputs_get_glslviewers_billboard_values(gpu):
    """glslViewer feeds a lone fragment shader's v_color white and v_normal (0, 0, 1); the
    supplied vertex stage had fed them the clip-space position (blue 0, a tilted normal)."""
    src = """#ifdef GL_ES
precision mediump float;
#endif
varying vec4 v_color;
varying vec3 v_normal;
varying vec2 v_texcoord;
void main() { gl_FragColor = v_color * vec4(v_normal.z, v_texcoord, 1.0); }
"""
    with gpu.effect(source=src) as fx, gpu.target((4, 4), color=["rgba32f"]) as t:
        assert fx.source.supplied == {"vertex"}
        t.fullscreen(fx)
        got = t.read()
    x = (np.arange(4) + 0.5) / 4
    np.testing.assert_allclose(got[..., 0], 1.0, atol=1e-6)  # white * normal.z = 1
    # in a block too; a name that only begins like one (v_normalizedPos) keeps the position;
    # a flat input gets a flat output (the link needs both alike)
    blocky = """#version 330 core
in VData { vec4 color; vec3 normal; } v;
in vec3 v_normalizedPos;
flat in vec4 vColour;
out vec4 c;
void main() { c = vec4(v.color.r * v.normal.z, v_normalizedPos.x, vColour.b, 1.0); }
"""
    with gpu.effect(source=blocky) as fx, gpu.target((4, 4), color=["rgba32f"]) as t:
        t.fullscreen(fx)
        fed = t.read()
    np.testing.assert_allclose(fed[..., 0], 1.0, atol=1e-6)
    np.testing.assert_allclose(fed[..., 1], np.broadcast_to(x[None, :] * 2 - 1, (4, 4)), atol=1e-6)
    np.testing.assert_allclose(fed[..., 2], 1.0, atol=1e-6)
    np.testing.assert_allclose(got[..., 1], np.broadcast_to(x[None, :], (4, 4)), atol=1e-6)
    np.testing.assert_allclose(got[..., 2], np.broadcast_to(x[:, None], (4, 4)), atol=1e-6)


def test_a_misspelt_uniform_points_at_the_users_file_that_declares_the_name_it_suggests(
    gpu, tmp_path, capsys
):
    """ "did you mean" points at the file declaring the suggestion (the fragment file of a
    .vs/.fs pair, not the first file given), never at glslkit's own Shadertoy prelude."""
    vs = _write(tmp_path / "lit.vs", "#version 330 core\nin vec3 aPos;\n"
                "void main() { gl_Position = vec4(aPos, 1.0); }\n")  # fmt: skip
    fs = _write(tmp_path / "lit.fs", "#version 330 core\nout vec4 FragColor;\n"
                "uniform float weights[3];\nvoid main() { FragColor = vec4(weights[2]); }\n")  # fmt: skip
    out = str(tmp_path / "o.png")
    assert main(["render", vs, fs, "--set", "weigths=1,2,3", "-o", out]) == 1
    assert (
        f"{fs}:3: error: no uniform 'weigths'; did you mean 'weights'?" in capsys.readouterr().err
    )
    assert main(["render", vs, fs, "--set", "weights[1]=2", "-o", out]) == 1
    assert f"{fs}:3: error: uniform 'weights' is an array (float[3]); set it whole" in (
        capsys.readouterr().err
    )
    toy = _write(tmp_path / "toy.glsl", "void mainImage(out vec4 fragColor, in vec2 fragCoord) {\n"
                 "    fragColor = vec4(fract(iTime));\n}\n")  # fmt: skip
    assert main(["render", toy, "--set", "iTme=1", "-o", out]) == 1
    err = capsys.readouterr().err
    assert (
        f"{toy}: error: no uniform 'iTme'; did you mean 'iTime'?" in err and "<glslkit" not in err
    )
    with gpu.effect(toy) as fx, pytest.raises(UniformError) as info:
        fx.bindings["iTme"] = "time"
    assert str(info.value).startswith(f"{toy}: bindings['iTme'] = 'time': no uniform 'iTme'")


def test_bytes_that_end_inside_an_element_are_refused(gpu, tmp_path, capsys):
    """Found by a newcomer pass: 280 bytes for 32-byte Particle elements went in as 8 of them,
    the rest dropped without a word; 13 bytes dispatched 0 groups and said it succeeded."""
    comp = _write(tmp_path / "p.comp", PARTICLES)
    out = f"Particles={tmp_path / 'o.npy'}"
    for arr in (np.zeros((10, 7), np.float32), np.zeros(13, np.uint8)):
        np.save(tmp_path / "p.npy", arr)
        assert main(["dispatch", comp, "--buffer", f"Particles={tmp_path / 'p.npy'}",
                     "--buffer", "Stats=8", "--out", out]) == 1  # fmt: skip
        assert (
            f"{arr.nbytes} bytes are not a whole number of 32-byte elements"
            in capsys.readouterr().err
        )
    assert (
        main(["dispatch", comp, "--buffer", "Particles=100", "--buffer", "Stats=8", "--out", out])
        == 2
    )
    np.save(tmp_path / "p.npy", np.zeros((10, 8), np.float32))  # whole elements: raw bytes go in
    assert main(["dispatch", comp, "--buffer", f"Particles={tmp_path / 'p.npy'}",
                 "--buffer", "Stats=8", "--out", out]) == 0  # fmt: skip


def test_capture_of_a_fragment_shader_says_what_capture_needs(gpu, tmp_path, capsys):
    """Found by a newcomer pass: `capture bos.frag` compiled the fragment shader as a vertex
    shader and printed five errors about gl_FragCoord in a [vertex shader]."""
    text = ("#ifdef GL_ES\nprecision mediump float;\n#endif\nuniform vec2 u_resolution;\n"
            "void main() { gl_FragColor = vec4(gl_FragCoord.xy / u_resolution, 0.0, 1.0); }\n")  # fmt: skip
    for name in ("bos.frag", "bos.glsl"):  # told by its name; told by its code
        f = _write(tmp_path / name, text)
        assert main(["capture", f, "-o", str(tmp_path / "o.ply")]) == 2
        err = capsys.readouterr().err
        assert f"{name} is a fragment shader" in err and "[vertex shader]" not in err, err
    with pytest.raises(gk.UsageError, match="is a fragment shader"):
        gpu.effect(source=text, varyings=["x"])


def test_a_misspelt_texture_option_is_named_not_read_as_a_file(gpu, tmp_path, capsys):
    """Found by a newcomer pass: `--texture t=checker.png:wrap=sideways` said "no such file:
    checker.png:wrap=sideways"."""
    from PIL import Image

    Image.fromarray(np.zeros((4, 4, 3), np.uint8)).save(tmp_path / "checker.png")
    frag = _write(tmp_path / "t.frag", "#version 330 core\nuniform sampler2D texture1;\nout vec4 c;\n"
                  "void main() { c = texture(texture1, vec2(0.5)); }\n")  # fmt: skip
    png = tmp_path / "checker.png"
    for option in ("wrap=sideways", "filtr=nearest", "bogus"):
        argv = [
            "render",
            frag,
            "--texture",
            f"texture1={png}:{option}",
            "-o",
            str(tmp_path / "o.png"),
        ]
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert (
            f"option '{option}': write filter=nearest|linear" in err and "no such file" not in err
        )
    assert main(["render", frag, "--texture", f"texture1={tmp_path / 'gone.png'}:wrap=clamp",
                 "-o", str(tmp_path / "o.png")]) == 2  # fmt: skip
    assert "no such file" in capsys.readouterr().err


def test_an_element_of_a_block_array_left_unset_is_named_not_zero(gpu, tmp_path, capsys):
    """Found by a newcomer pass: with `waves[0].*` set and `waves[1]` not, the block drew with
    waves[1] zero, silently (the README: an unset uniform is never silently zero)."""
    frag = _write(tmp_path / "waves.frag", "#version 330 core\nstruct Wave { vec2 dir; float freq; float amp; };\n"
                  "layout(std140) uniform Waves { Wave waves[2]; float roll; };\nout vec4 c;\n"
                  "void main() { c = vec4(waves[0].amp + waves[1].amp + roll, 0.0, 0.0, 1.0); }\n")  # fmt: skip
    first = ["--set", "waves[0].dir=1,0", "--set", "waves[0].freq=10", "--set", "waves[0].amp=0.5"]
    out = tmp_path / "w.npy"
    assert main(["render", frag, "--size", "2", *first, "--set", "roll=0", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "block 'Waves' has no value for waves[1].dir (and 2 more)" in err and not out.exists()
    second = ["--set", "waves[1].dir=0,1", "--set", "waves[1].freq=1", "--set", "waves[1].amp=0.25"]
    assert (
        main(
            ["render", frag, "--size", "2", *first, *second, "--set", "roll=0.125", "-o", str(out)]
        )
        == 0
    )
    np.testing.assert_allclose(np.load(out)[0, 0, 0], round((0.5 + 0.25 + 0.125) * 255))


def test_check_puts_each_compute_shader_in_a_program_of_its_own(gpu, tmp_path, capsys):
    """Found by a newcomer pass: `check lo.vs lo.fs particles.comp` linked the compute shader
    with the vertex and fragment shaders and blamed lo.vs."""
    vs = _write(tmp_path / "lo.vs", "#version 330 core\nlayout (location = 0) in vec3 aPos;\n"
                "void main() { gl_Position = vec4(aPos, 1.0); }\n")  # fmt: skip
    fs = _write(
        tmp_path / "lo.fs",
        "#version 330 core\nout vec4 FragColor;\nvoid main() { FragColor = vec4(1.0); }\n",
    )
    cs = _write(tmp_path / "particles.comp", "#version 430\nlayout(local_size_x = 1) in;\n"
                "layout(std430) buffer D { float v[]; };\nvoid main() { v[0] = 1.0; }\n")  # fmt: skip
    assert main(["check", cs, vs, fs]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split("  ")[1] for line in out] == [cs, f"{vs} + {fs}"]
    # a compute file without main() (shared functions) still links with the compute main
    main_c = _write(tmp_path / "main.comp", "#version 430\nlayout(local_size_x = 1) in;\n"
                    "layout(std430) buffer D { float v[]; };\nfloat helper(float x);\n"
                    "void main() { v[0] = helper(1.0); }\n")  # fmt: skip
    lib = _write(
        tmp_path / "common.comp", "#version 430\nfloat helper(float x) { return 2.0 * x; }\n"
    )
    assert main(["check", vs, main_c, fs, lib]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split("  ")[1] for line in out] == [f"{vs} + {fs}", f"{main_c} + {lib}"]


def test_ogldev_tessellation_names_are_read_by_their_code(gpu, tmp_path, capsys):
    """ogldev names the tessellation stages tess.cs (control) and tess.es (evaluation); .cs is
    compute elsewhere, so the code decides (found by a newcomer pass: contradictory errors)."""
    files = {
        "t.vs": "#version 410 core\nlayout (location = 0) in vec3 Position_VS_in;\nout vec3 WorldPos_CS_in;\n"
                "void main() { WorldPos_CS_in = Position_VS_in; }\n",
        "t.cs": "#version 410 core\nlayout (vertices = 3) out;\nin vec3 WorldPos_CS_in[];\nout vec3 WorldPos_ES_in[];\n"
                "void main() { WorldPos_ES_in[gl_InvocationID] = WorldPos_CS_in[gl_InvocationID];\n"
                "  gl_TessLevelOuter[0] = 2.0; gl_TessLevelOuter[1] = 2.0; gl_TessLevelOuter[2] = 2.0;\n"
                "  gl_TessLevelInner[0] = 2.0; }\n",
        "t.es": "#version 410 core\nlayout(triangles, equal_spacing, ccw) in;\nin vec3 WorldPos_ES_in[];\n"
                "void main() { gl_Position = vec4(gl_TessCoord.x * WorldPos_ES_in[0], 1.0); }\n",
        "t.fs": "#version 410 core\nout vec4 FragColor;\nvoid main() { FragColor = vec4(1.0); }\n",
    }  # fmt: skip
    paths = [_write(tmp_path / n, t) for n, t in files.items()]
    assert main(["check", *paths]) == 0
    assert (
        "(vertex, tessellation control, tessellation evaluation, fragment;"
        in capsys.readouterr().out
    )
    from glslkit.source import stage_of_file

    comp = _write(tmp_path / "k.cs", "#version 430\nlayout(local_size_x = 8) in;\nvoid main() {}\n")
    assert stage_of_file(comp) == "compute" and stage_of_file(tmp_path / "absent.cs") == "compute"


def test_buffer_files_that_are_not_the_blocks_data_are_named(gpu, tmp_path, capsys):
    """From a hostile-input pass: records of one field named otherwise than the block's array
    went in; 400 bytes into a 16-byte block of fixed members went in; and a float64 array for
    an array of structs was said to be for a block that "is not one array"."""
    vals = _write(tmp_path / "v.comp", "#version 430\nlayout(local_size_x = 1) in;\n"
                  "layout(std430) buffer Vals { float values[]; };\nvoid main() { values[0] += 1.0; }\n")  # fmt: skip
    out = f"Vals={tmp_path / 'o.npy'}"
    argv = [
        "dispatch",
        vals,
        "--groups",
        "1",
        "--buffer",
        f"Vals={tmp_path / 'r.npy'}",
        "--out",
        out,
    ]
    np.save(tmp_path / "r.npy", np.array([(1.0,), (2.0,)], dtype=[("nope", "f4")]))
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "records of one field 'nope', but block 'Vals' is the one array 'values'" in err
    np.save(tmp_path / "r.npy", np.array([(1.0,), (2.0,)], dtype=[("values", "f4")]))
    assert main(argv) == 0
    np.testing.assert_array_equal(np.load(tmp_path / "o.npy"), [2.0, 2.0])
    fixed = _write(tmp_path / "f.comp", "#version 430\nlayout(local_size_x = 1) in;\n"
                   "layout(std430) buffer Fixed { vec4 a; };\nvoid main() { a += vec4(1.0); }\n")  # fmt: skip
    np.save(tmp_path / "big.npy", np.zeros(100, np.float32))
    assert main(["dispatch", fixed, "--groups", "1", "--buffer", f"Fixed={tmp_path / 'big.npy'}",
                 "--out", f"Fixed={tmp_path / 'f.npy'}"]) == 1  # fmt: skip
    assert "400 bytes for block 'Fixed', which holds 16" in capsys.readouterr().err
    np.save(tmp_path / "p64.npy", np.zeros((4, 8), np.float64))
    assert main(["dispatch", _write(tmp_path / "p.comp", PARTICLES), "--buffer",
                 f"Particles={tmp_path / 'p64.npy'}", "--buffer", "Stats=8",
                 "--out", f"Particles={tmp_path / 'o.npy'}"]) == 1  # fmt: skip
    assert "the block is not one array of numbers (it holds structs" in capsys.readouterr().err


def test_an_unterminated_comment_is_shown_where_it_opens(gpu, tmp_path, capsys):
    """Found by a newcomer pass: Mesa names the end of the file; the fix is at the `/*`."""
    f = _write(tmp_path / "u.frag", "#version 430 core\nout vec4 FragColor; /* closed */\n"
               "float k = 1.0; /* a comment that never ends\nvoid main() { FragColor = vec4(k); }\n")  # fmt: skip
    assert main(["check", f]) == 1
    err = capsys.readouterr().err
    assert f"{f}:3:16: error:" in err and "opens here and is never closed" in err, err
    # one comment closes on a line where another opens (from a review)
    g = _write(tmp_path / "g.frag", "#version 430 core\nout vec4 FragColor;\n/* first\n"
               "*/ float k = 1.0; /* second, never closed\nvoid main() { FragColor = vec4(k); }\n")  # fmt: skip
    assert main(["check", g]) == 1
    assert f"{g}:4:19: error:" in capsys.readouterr().err


def test_an_unbound_shadertoy_channel_is_named_where_the_shader_uses_it(gpu, tmp_path, capsys):
    """Found by a newcomer pass: the error pointed at glslkit's Shadertoy prelude (line 13)."""
    toy = _write(tmp_path / "toy.glsl", "void mainImage(out vec4 fragColor, in vec2 fragCoord) {\n"
                 "    vec2 uv = fragCoord / iResolution.xy;\n    fragColor = texture(iChannel0, uv);\n}\n")  # fmt: skip
    assert main(["render", toy, "--size", "4", "-o", str(tmp_path / "t.png")]) == 1
    err = capsys.readouterr().err
    assert (
        f"{toy}:3: error: sampler2D iChannel0 has nothing bound; give --channel 0=IMAGE" in err
    ), err


def test_an_include_of_a_folder_says_it_is_a_folder(gpu, tmp_path, capsys):
    (tmp_path / "common").mkdir()
    f = _write(
        tmp_path / "b.frag",
        '#version 330 core\n#include "common"\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n',
    )
    assert main(["check", f]) == 1
    assert (
        f'{f}:2: error: #include "common": ' in (err := capsys.readouterr().err)
        and "is a folder" in err
    )


def test_out_of_a_name_on_a_gl_fragcolor_shader_says_it_has_no_named_output(gpu, tmp_path, capsys):
    f = _write(tmp_path / "old.frag", "#version 120\nvoid main() { gl_FragColor = vec4(1.0); }\n")
    assert (
        main(
            [
                "render",
                f,
                "--size",
                "4",
                "--out",
                f"nosuch={tmp_path / 'x.png'}",
                "-o",
                str(tmp_path / "o.png"),
            ]
        )
        == 1
    )
    assert "the shader writes gl_FragColor, no named output" in capsys.readouterr().err


def test_a_probe_past_the_files_end_says_how_long_the_file_is(gpu, tmp_path, capsys):
    f = _write(
        tmp_path / "d.frag",
        "#version 330 core\nout vec4 c;\nvoid main() {\n    float d = 0.5;\n    c = vec4(d);\n}\n",
    )
    assert main(["debug", f, "--probe", f"{f}:99:d", "--size", "4"]) == 1  # a line the file lacks
    assert (
        f"{f}: error: --probe {f}:99: the file has 6 lines; give a line of it"
        in capsys.readouterr().err
    )


def test_unset_elements_of_storage_blocks_and_plain_arrays_are_named_too(gpu, tmp_path, capsys):
    """From a review: a storage block listed only waves[0] (so waves[1] went unchecked), and
    setting k[3] of `float k[4]` counted as setting all of k."""
    comp = _write(tmp_path / "w.comp", "#version 430\nlayout(local_size_x = 1) in;\n"
                  "struct Wave { vec2 dir; float amp; };\nlayout(std430) buffer W { Wave waves[3]; };\n"
                  "layout(std430) buffer O { float o[]; };\nvoid main() { o[0] = waves[1].amp; }\n")  # fmt: skip
    args = ["dispatch", comp, "--groups", "1", "--buffer", "O=4", "--out", f"O={tmp_path / 'o.npy'}",
            "--set", "W.waves[0].dir=1,2", "--set", "W.waves[0].amp=5"]  # fmt: skip
    assert main(args) == 1
    assert "block 'W' has no value for waves[1].dir (and 3 more)" in capsys.readouterr().err
    frag = _write(tmp_path / "k.frag", "#version 330 core\nlayout(std140) uniform A { float k[4]; };\n"
                  "out vec4 c;\nvoid main() { c = vec4(k[3]); }\n")  # fmt: skip
    assert (
        main(["render", frag, "--size", "2", "--set", "A.k[3]=7", "-o", str(tmp_path / "k.png")])
        == 1
    )
    assert "block 'A' has no value for k[0] (and 2 more)" in capsys.readouterr().err
    assert (
        main(
            ["render", frag, "--size", "2", "--set", "A.k=1,2,3,0.5", "-o", str(tmp_path / "k.png")]
        )
        == 0
    )
