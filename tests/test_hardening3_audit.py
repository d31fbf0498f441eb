"""Hardening, third round (issue 26), what an audit of the fixes still found: through the CLI,
each case a user reaches with the documented flags and file format."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glslkit.cli import main
from tests._procs import tagged

VARIANTS = """#version 330
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position, 1.0); }
-- Fragment
out vec4 colour;
void main() { colour = vec4(1.0, 0.0, 0.0, 1.0); }
-- Fragment.Green
out vec4 colour;
void main() { colour = vec4(0.0, 1.0, 0.0, 1.0); }
"""
LOOSE = """#version 330
-- Fragment
out vec4 colour;
void main() { colour = vec4(0.25); }
-- Bright
out vec4 colour;
void main() { colour = vec4(1.0); }
"""
SOLID = """#version 330
-- Vertex
in vec3 in_Position; uniform mat4 projMatrix, modelviewMatrix;
void main() { gl_Position = projMatrix * modelviewMatrix * vec4(in_Position, 1.0); }
-- Fragment
out vec4 colour; void main() { colour = vec4(1.0); }
"""
TYPED = """#version 330
uniform vec3 tint;
uniform int count;
uniform float unused;
uniform sampler2D src;
out vec4 colour;
void main() { colour = vec4(tint * float(count), 1.0) + texture(src, vec2(0.5)); }
"""


def _run(capsys, *argv: str) -> tuple[int, str]:
    code = main(list(argv))
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    return code, err


def _pass(folder: Path, body: str, top: str = "", effect: str = "fx.glsl") -> Path:
    f = folder / "p.toml"
    f.write_text(f'size = [8, 8]\n{top}\n[[pass]]\nname = "p"\neffect = "{effect}"\n{body}\n')
    return f


def test_a_section_choice_names_a_stage_and_a_section_of_that_stage(gpu, tmp_path, capsys):
    """Item 5: a stage word that names no stage, or a section of another stage, was ignored
    (the plain section drawn, or the vertex stage dropped for glslkit's) or a KeyError."""
    fx, loose, out = tmp_path / "fx.glsl", tmp_path / "loose.glsl", str(tmp_path / "o.png")
    fx.write_text(VARIANTS)
    loose.write_text(LOOSE)
    code, err = _run(capsys, "render", str(fx), "--section", "Fragmnt=Fragment.Green", "-o", out)
    assert code == 1 and "'Fragmnt' is not a stage; did you mean 'Fragment'?" in err
    code, err = _run(capsys, "render", str(fx), "--section", "Vertex=Fragment.Green", "-o", out)
    assert code == 1 and "fx.glsl:8: error:" in err and "is a Fragment section, not a Vertex" in err
    code, err = _run(capsys, "render", f"{loose}#Bright", "-o", out)
    assert code == 1 and "'-- Bright' names no stage" in err and "--section Fragment=Bright" in err
    assert _run(capsys, "render", str(loose), "--section", "Fragment=Bright", "-o", out)[0] == 0
    assert np.asarray(Image.open(out))[0, 0, 0] == 255  # the chosen section drew
    code, err = _run(capsys, "render", str(_pass(tmp_path, 'section = { Fragmnt = "Bright" }',
                                                 effect="loose.glsl")), "-o", out)  # fmt: skip
    assert code == 1 and "p.toml:" in err and "'Fragmnt' is not a stage" in err


def test_pipeline_uniform_values_are_checked_at_their_line(gpu, tmp_path, capsys):
    """Item 14: a uniform of the wrong type failed at the first draw with no file:line; a
    sampler given a number silently unbound its input; an unused uniform was refused as
    unknown (one effect accepts it with a warning)."""
    (tmp_path / "fx.glsl").write_text(TYPED)
    out = str(tmp_path / "o.png")
    inputs = 'inputs = { src = "noise:4x4" }'
    for given, want in (("tint = [1, 2]", "tint = [1, 2]: uniform 'tint' is vec3"),
                        ("count = 1.5, tint = [1, 1, 1]", "count = 1.5: uniform 'count' is int"),
                        ("src = 3", "'src' is a sampler2D: a pass binds it with inputs")):  # fmt: skip
        f = _pass(tmp_path, f"{inputs}\nuniforms = {{ {given} }}")
        code, err = _run(capsys, "render", str(f), "-o", out)
        assert code == 1 and "p.toml:7: error: pass 'p': uniforms: " in err and want in err, err
    f = _pass(tmp_path, inputs, top="[uniforms]\ncount = 2.5")
    code, err = _run(capsys, "render", str(f), "-o", out)
    assert code == 1 and "p.toml:3: error: [uniforms]" in err and "non-integer 2.5" in err
    f = _pass(tmp_path, f"{inputs}\nuniforms = {{ count = 1, tint = [1, 1, 1], unused = 2 }}")
    code, err = _run(capsys, "render", str(f), "-o", out)
    assert code == 0 and "uniform 'unused' is declared in source but inactive" in err
    code, err = _run(capsys, "render", str(f), "--set", "tint=1,2", "-o", out)
    assert code == 1 and "--set (pass 'p'): tint" in err and "expected 3" in err
    single = tmp_path / "one.frag"
    single.write_text(TYPED)
    code, err = _run(capsys, "render", str(single), "--set", "src=3", "-o", out)
    assert code == 1 and "'src' is a sampler2D; give it a texture (--texture src=FILE)" in err


def test_pipeline_output_names_are_checked_at_their_line(gpu, tmp_path, capsys):
    (tmp_path / "fx.glsl").write_text(SOLID)
    out = str(tmp_path / "o.png")
    f = _pass(tmp_path, 'outputs = { color = "rgba8" }')
    code, err = _run(capsys, "render", str(f), "-o", out)
    assert code == 1 and "p.toml:6: error: pass 'p': outputs: " in err
    assert "fx.glsl has no fragment output 'color'; did you mean 'colour'?" in err
    f = _pass(tmp_path, 'outputs = { colour = "rgba8" }', top='output = "p.ghost"')
    code, err = _run(capsys, "render", str(f), "-o", out)
    assert code == 1 and "p.toml:2: error: output = 'p.ghost': pass 'p' writes colour" in err


def test_pipeline_paths_stay_inside_through_links_and_include_path(gpu, tmp_path, capsys,
                                                                  monkeypatch):  # fmt: skip
    """Item 14: an effect linked to /etc/passwd, include_path = ["/etc"] and mesh paths outside
    the folder were read (the error printed the file's first line)."""
    monkeypatch.chdir(tmp_path)
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "fx.glsl").write_text(SOLID)
    secret = tmp_path / "secret.txt"
    secret.write_text("the-secret-line\n")
    os.symlink(secret, sub / "link.glsl")
    (tmp_path / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    out = str(tmp_path / "o.png")
    code, err = _run(capsys, "render", str(_pass(sub, "", effect="link.glsl")), "-o", out)
    assert code == 1 and "resolves to" in err and "the-secret-line" not in err
    code, err = _run(capsys, "render", str(_pass(sub, "", top='include_path = ["/etc"]',
                                                 effect="passwd")), "-o", out)  # fmt: skip
    assert code == 1 and "include_path '/etc': outside the pipeline's folder" in err
    assert "root:" not in err
    f = _pass(sub, 'mesh = "../tri.obj"')
    code, err = _run(capsys, "render", str(f), "-o", out)
    assert code == 1 and "mesh: '../tri.obj' leaves the pipeline's folder" in err
    assert _run(capsys, "render", str(f), "-I", str(tmp_path), "-o", out)[0] == 0  # the user's
    code, err = _run(capsys, "render", str(_pass(sub, 'mesh = "teapt"')), "-o", out)
    assert code == 1 and "did you mean 'teapot'?" in err
    (sub / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    code, err = _run(capsys, "render", str(_pass(sub, 'mesh = "tri.obj"')), "-o", out)
    assert code == 0, err


def test_pipeline_cameras_that_show_nothing_are_refused(gpu, tmp_path, capsys):
    """Item 14: fov 0 was a ZeroDivisionError; fov 180, frame 0 and a far target wrote black
    pictures with exit 0; an up vector of any length framed the mesh differently."""
    (tmp_path / "fx.glsl").write_text(SOLID)
    body = 'mesh = "cube"\noutputs = { colour = "rgba8" }'
    out = tmp_path / "o.png"
    for line, want in (("fov = 0", "fov = 0: write a vertical field of view"),
                       ("fov = 180", "fov = 180: write a vertical"), ("frame = 0", "frame = 0: write the radius"),
                       ("target = [1e308, 0, 0]", "target = [1e+308, 0, 0]: write [X, Y, Z] within")):  # fmt: skip
        code, err = _run(capsys, "render", str(_pass(tmp_path, body, top=f"[camera]\n{line}")),
                         "-o", str(out))  # fmt: skip
        assert code == 1 and f"p.toml:3: error: [camera]: {want}" in err, err
    pictures = []
    for up in ("[0, 1, 0]", "[0, 2, 0]", "[0, 1e-300, 0]"):
        f = _pass(tmp_path, body, top=f"size = [32, 32]\n[camera]\nup = {up}")
        f.write_text(f.read_text().replace("size = [8, 8]\n", "", 1))
        assert _run(capsys, "render", str(f), "-o", str(out))[0] == 0
        pictures.append(np.asarray(Image.open(out)))
    assert (pictures[0][..., 0] > 0).sum() > 50
    assert all(np.array_equal(pictures[0], p) for p in pictures[1:])


def test_a_pass_of_its_own_size_says_that_size(gpu, tmp_path, capsys):
    (tmp_path / "fx.glsl").write_text(SOLID)
    f = _pass(tmp_path, 'outputs = { colour = "rgba8" }\nsize = [8, 4]')
    f.write_text(f.read_text().replace("size = [8, 8]", "size = [64, 64]", 1))
    out = tmp_path / "o.png"
    assert main(["render", str(f), "-o", str(out)]) == 0
    said = capsys.readouterr().out
    assert Image.open(out).size == (8, 4) and f"wrote {out} (8x4," in said


def test_printf_of_the_wrong_kind_says_which_conversion_fits(gpu, tmp_path, capsys):
    """Item 9: %d of a float printed 1 for 1.5; the shape errors came with the driver's
    warnings about glslkit's own temporaries."""
    f = tmp_path / "p.frag"
    for call, want in (('printf("%d", v.x)', "takes int, but the argument is a float"),
                       ('printf("%u", v.x)', "takes uint, but the argument is a float"),
                       ('printf("%f", v)', "takes float, but the argument is a vec3"),
                       ('printf("%f", true)', "takes float, but the argument is a bool")):  # fmt: skip
        f.write_text("#version 430\nout vec4 c;\nvoid main() {\n    vec3 v = vec3(1.5);\n"
                     f"    {call};\n    c = vec4(v, 1.0);\n}}\n")  # fmt: skip
        code, err = _run(capsys, "debug", str(f), "--size", "4", "--pixel", "1,1")
        assert code == 1 and "p.frag:5:" in err and want in err and "_gk_" not in err, err
    f.write_text('#version 430\nout vec4 c;\nvoid main() { int i = 3; printf("%d %f", i, i); '
                 "c = vec4(1.0); }\n")  # fmt: skip
    code = main(["debug", str(f), "--size", "4", "--pixel", "1,1"])
    assert code == 0 and "3 3.000000" in capsys.readouterr().out  # GLSL's int -> float stands


@pytest.mark.parametrize("name, text, stage", [
    ("version.frag", "#version 430 core\n", ""),
    ("dead.frag", "#version 430\n#if 0\nvoid main() {}\n#endif\n", ""),
    ("noverts.glsl", "-- Vertex\n-- Fragment\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n",
     "the Vertex stage: "),
])  # fmt: skip
def test_a_stage_without_code_says_so(gpu, tmp_path, capsys, name, text, stage):
    """Item 16: a file of only #version or of code under #if 0 was a syntax error blamed on
    <glslkit>."""
    f = tmp_path / name
    f.write_text(text)
    code, err = _run(capsys, "render", str(f), "-o", str(tmp_path / "o.png"))
    assert code == 1 and f"{name}: error: {stage}empty, no shader code" in err, err
    assert "<glslkit>" not in err


def test_gltf_files_say_what_is_wrong(gpu, tmp_path, capsys):
    """Item 15: a bad glTF showed trimesh's TypeError; one whose buffer file is missing said
    the same instead of naming the file."""
    trimesh = pytest.importorskip("trimesh")
    fx = tmp_path / "fx.glsl"
    fx.write_text(SOLID)
    out = str(tmp_path / "o.png")
    (tmp_path / "bad.gltf").write_text("garbage")
    code, err = _run(capsys, "render", str(fx), "--mesh", str(tmp_path / "bad.gltf"), "-o", out)
    assert code == 1 and "bad.gltf:1: error: not a glTF file: not valid JSON" in err
    (tmp_path / "list.gltf").write_text("[1, 2]")
    code, err = _run(capsys, "render", str(fx), "--mesh", str(tmp_path / "list.gltf"), "-o", out)
    assert code == 1 and 'no "asset" object' in err
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(trimesh.creation.box()))
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    model = str(tmp_path / "model.gltf")
    assert _run(capsys, "render", str(fx), "--mesh", model, "-o", out)[0] == 0  # beside it
    bins = sorted(n for n in files if n.endswith(".bin"))
    (tmp_path / bins[0]).unlink()
    code, err = _run(capsys, "render", str(fx), "--mesh", model, "-o", out)
    assert code == 1 and f"buffer 0: its file '{bins[0]}' is not next to the .gltf" in err
    assert "NoneType" not in err


@pytest.mark.skipif(not Path("/sys/kernel").is_dir(), reason="needs Linux's /sys")
def test_an_output_in_a_kernel_folder_is_refused_before_the_work(gpu, tmp_path, capsys):
    """Item 15: access() passes root on /sys, so bench ran its 20 s before failing to write."""
    code, err = _run(capsys, "bench", "life", "--plot", "/sys/kernel/x.png")
    assert code == 1 and "/sys/kernel/x.png: error: cannot create a file in /sys/kernel" in err


BUFFERS = """#version 430
layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer V { float v[]; };
layout(std430, binding = 1) buffer N { uint n[]; };
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < uint(v.length())) v[i] = v[i] * 2.0;
    if (i < uint(n.length())) n[i] = i * 3u;
}
"""


def test_dispatch_buffers_are_converted_to_the_block_type_and_saved_in_it(gpu, tmp_path, capsys):
    """Item 4: a float64 or int64 .npy was copied as raw bytes into a float block (garbage,
    exit 0), a block given by size saved as float32; now values are converted (refused where
    that would lose them) and each block is saved in its own element type."""
    comp = tmp_path / "b.comp"
    comp.write_text(BUFFERS)
    given = np.array([1.5, -2.25, 3.0, 8.0])  # float64, numpy's default
    np.save(tmp_path / "f64.npy", given)
    np.save(tmp_path / "i64.npy", np.arange(4, dtype=np.int64))
    v, n = tmp_path / "v.npy", tmp_path / "n.npy"
    for src in ("f64.npy", "i64.npy"):
        code, _ = _run(capsys, "dispatch", str(comp), "--groups", "4", "--buffer",
                       f"V={tmp_path / src}", "--buffer", "N=16", "--out", f"V={v}",
                       "--out", f"N={n}")  # fmt: skip
        assert code == 0
        want = (given if src == "f64.npy" else np.arange(4)) * 2.0
        out_v, out_n = np.load(v), np.load(n)
        assert out_v.dtype == np.float32 and np.array_equal(out_v[:4], want.astype(np.float32))
        assert out_n.dtype == np.uint32 and out_n.tolist() == [0, 3, 6, 9]
    for values, dtype, want in (([1.5], np.float64, "1.5 is not a whole number"),
                                ([-1], np.int64, "-1 does not fit the block's uint32"),
                                ([2**33], np.int64, "does not fit the block's uint32")):  # fmt: skip
        np.save(tmp_path / "bad.npy", np.array(values, dtype))
        code, err = _run(capsys, "dispatch", str(comp), "--groups", "1", "--buffer", "V=16",
                         "--buffer", f"N={tmp_path / 'bad.npy'}", "--out", f"N={n}")  # fmt: skip
        assert code == 1 and want in err and "np." not in err, err
    np.save(tmp_path / "big.npy", np.array([16777217], np.int64))  # 2^24 + 1: no float32 holds it
    code, err = _run(capsys, "dispatch", str(comp), "--groups", "1", "--buffer",
                     f"V={tmp_path / 'big.npy'}", "--buffer", "N=16", "--out", f"V={v}")  # fmt: skip
    assert code == 1 and "16777217 is not exactly a float32" in err
    for dtype in ("foo", "object"):
        code, err = _run(capsys, "dispatch", str(comp), "--groups", "1", "--buffer", "V=16",
                         "--buffer", "N=16", "--out", f"V={v}", "--dtype", dtype)  # fmt: skip
        assert code == 2 and f"'{dtype}'" in err


def test_sweep_point_files_are_distinct_and_lists_are_read_as_people_save_them(gpu, tmp_path,
                                                                              capsys):  # fmt: skip
    """Item 13: points that differ past %g's six digits shared a file name and the sweep was
    refused; a CSV with a byte-order mark named its first column '\\ufeffk'; a list of
    millions of rows was parsed whole before the count was refused."""
    fx = tmp_path / "k.frag"
    fx.write_text("#version 330\nuniform float k;\nout vec4 c;\nvoid main() { c = vec4(k); }\n")
    out = tmp_path / "s.png"
    code, _ = _run(capsys, "render", str(fx), "--size", "4", "--sweep", "k=1..1.000004:0.000001",
                   "-o", str(out))  # fmt: skip
    assert code == 0
    names = sorted(p.name for p in tmp_path.glob("s.k=*.png"))
    assert len(names) == 5 and "s.k=1.000001.png" in names
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbfk\n0.1\n0.1000001\n")
    assert _run(capsys, "render", str(fx), "--size", "4", "--sweep-list",
                str(tmp_path / "bom.csv"), "-o", str(tmp_path / "b.png"))[0] == 0  # fmt: skip
    assert sorted(p.name for p in tmp_path.glob("b.k=*.png")) == [
        "b.k=0.1.png",
        "b.k=0.1000001.png",
    ]
    (tmp_path / "many.csv").write_text("k\n" + "1\n" * 200_000)
    code, err = _run(capsys, "render", str(fx), "--size", "4", "--sweep-list",
                     str(tmp_path / "many.csv"), "-o", str(tmp_path / "m.png"))  # fmt: skip
    assert code == 2 and "more than 10,000 points" in err
    code, err = _run(capsys, "render", str(fx), "--sweep", "k=0..200000", "-o", str(out))
    assert code == 2 and "200,001 values; a sweep holds at most 10,000" in err


def test_a_chunk_of_a_batch_holds_a_bounded_number_of_pictures():
    """Item 13: with --workers a chunk (a quarter of a worker's share) held every picture it
    rendered until it returned: 1.8 GB for 800 points at 1024^2."""
    from glslkit import batch
    from glslkit.scene import DrawSpec, EffectRef, Job

    units = batch.sweep_units([("k", list(range(800)))])
    job = Job(EffectRef(("k.frag",)), draw=DrawSpec(size=(1024, 1024)))
    chunks = batch._chunks(units, 8, job)
    assert sum(map(len, chunks)) == 800 and [u for c in chunks for u in c] == units
    assert max(len(c) for c in chunks) * 1024 * 1024 * 4 <= batch.CHUNK_BYTES


def test_a_video_the_encoder_could_not_finish_is_not_written(gpu, tmp_path, capsys, monkeypatch):
    """Found beside item 13: on a full disk ffmpeg wrote a 4 KiB MP4 without its index and
    glslkit said 'wrote' with exit 0."""
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v2 as imageio

    real = imageio.get_writer

    def cut_short(path, *args, **kw):  # as ffmpeg leaves a file when the disk fills
        writer = real(path, *args, **kw)
        close = writer.close

        def closed() -> None:
            close()
            with open(path, "r+b") as f:
                f.truncate(64)

        writer.close = closed
        return writer

    monkeypatch.setattr(imageio, "get_writer", cut_short)
    fx = tmp_path / "k.frag"
    fx.write_text(
        "#version 330\nuniform float time;\nout vec4 c;\nvoid main() { c = vec4(fract(time)); }\n"
    )
    out = tmp_path / "v.mp4"
    out.write_bytes(b"an earlier good video")
    code, err = _run(capsys, "render", str(fx), "--size", "16", "--frames", "4", "-o", str(out),
                     "--timeout", "0")  # fmt: skip
    assert code == 1 and "the encoder could not finish the file" in err
    assert out.read_bytes() == b"an earlier good video" and list(tmp_path.glob(".v.mp4*")) == []


@pytest.mark.slow
def test_a_killed_worker_is_said_and_its_frames_rendered_again(gpu, tmp_path):
    """Item 12 through the CLI: a worker killed mid-batch (SIGKILL, as the OOM killer does)
    ended the run with BrokenProcessPool's traceback and exit 70; now its frames are rendered
    again in a fresh worker, the note names them, and the animation is written."""
    import signal
    import subprocess
    import sys
    import time
    import uuid

    ico = str(Path(__file__).resolve().parents[1] / "examples" / "icosphere.glsl")
    tag = f"GLSLKIT_KILL_{uuid.uuid4().hex}"
    out = tmp_path / "k.gif"
    p = subprocess.Popen([sys.executable, "-m", "glslkit", "render", ico, "--mesh", "icosahedron",
                          "--size", "32", "--instances", "150", "--set", "innerTess=32", "--set",
                          "outerTess=32", "--frames", "16", "--workers", "2", "-o", str(out)],
                         env=dict(os.environ, **{tag: "1"}), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(tagged(tag, b"glslkit.worker")) < 2:
        time.sleep(0.05)
    time.sleep(0.3)  # compiled by now, or nearly: either way its frames must come again
    workers = tagged(tag, b"glslkit.worker")
    assert workers, "the workers finished before one could be killed: make the work longer"
    os.kill(workers[0], signal.SIGKILL)
    stdout, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    assert "died (signal 9); they were rendered again in a fresh one" in err
    assert "Traceback" not in err and out.is_file() and f"wrote {out}" in stdout


def test_draw_counts_read_later_come_from_their_own_context(gpu):
    """Found looking for the NVIDIA failures: a draw's counts are read lazily, and a read
    made while another Context was current asked that context about query names it does not
    have (0 primitives, no error)."""
    import glslkit as gk

    ico = Path(__file__).resolve().parents[1] / "examples" / "icosphere.glsl"
    other = gk.Context()
    try:
        with gpu.effect(ico) as fx, gpu.target((16, 16)) as t:
            stats = t.draw(fx, gk.meshes.icosahedron(), uniforms={"innerTess": 2, "outerTess": 2},
                           stats=True)  # fmt: skip
            other._activate()
            assert stats.primitives == 20 * (3 * 2 * 2 // 2)  # floor(3 n^2 / 2) a patch
    finally:
        other.release()
        gpu._activate()


def test_block_members_are_checked_when_set_and_named_when_wrong(gpu, tmp_path, capsys):
    """Left from round 2: `--set Scene.tnt=...` failed at the draw saying 'no value for tint';
    a bare member's typo said 'uniforms: none'; a member's wrong shape named no file."""
    fx = tmp_path / "blk.frag"
    fx.write_text("#version 330\nlayout(std140) uniform Scene { vec4 tint; float gain; };\n"
                  "out vec4 c;\nvoid main() { c = tint * gain; }\n")  # fmt: skip
    out = str(tmp_path / "b.png")
    for given, want in (("Scene.tnt=1,0,0,1", "block 'Scene' has no member 'tnt'; did you mean 'Scene.tint'?"),
                        ("tnt=1,0,0,1", "no uniform 'tnt'; did you mean 'tint'?"),
                        ("Scene.tint=1,0,0", "blk.frag: block 'Scene': 'tint' is vec4")):  # fmt: skip
        code, err = _run(capsys, "render", str(fx), "--set", given, "--set", "gain=1", "-o", out)
        assert code == 1 and want in err, err
    assert _run(capsys, "render", str(fx), "--set", "Scene.tint=1,0,0,1", "--set", "gain=0.6",
                "-o", out)[0] == 0  # fmt: skip
    assert np.asarray(Image.open(out))[0, 0, 0] == 153


def test_a_pipeline_depth_shown_is_the_picture_render_writes(gpu, tmp_path, capsys):
    """Left from round 2: `--show PASS.depth` wrote raw 0..1 (a near-white picture) while
    `render --out depth=` stretches what was drawn; one depth picture now, raw values in .npy."""
    (tmp_path / "fx.glsl").write_text(SOLID)
    f = _pass(tmp_path, 'mesh = "cube"\noutputs = { colour = "rgba8", depth = "depth" }')
    f.write_text(f.read_text().replace("size = [8, 8]", "size = [32, 32]"))
    assert main(["render", str(f), "-o", str(tmp_path / "p.png"), "--show", "p.depth",
                 "--show", f"p.depth={tmp_path / 'raw.npy'}"]) == 0  # fmt: skip
    assert main(["render", str(tmp_path / "fx.glsl"), "--mesh", "cube", "--size", "32", "-o",
                 str(tmp_path / "r.png"), "--out", f"depth={tmp_path / 'r.depth.png'}"]) == 0  # fmt: skip
    shown = np.asarray(Image.open(tmp_path / "p.p.depth.png")).astype(int)
    written = np.asarray(Image.open(tmp_path / "r.depth.png")).astype(int)
    raw = np.load(tmp_path / "raw.npy")[..., 0]
    assert shown.min() == 0 and shown.max() == 65535 and np.abs(shown - written).max() <= 1
    assert 0.5 < raw[raw < 1].min() < 1  # the .npy keeps the depths as GL wrote them


def test_what_the_first_fixes_refused_that_they_should_not(gpu, tmp_path, capsys, monkeypatch):
    """From the review of the fixes: a mesh of radius 1e16 (the camera's bound was 1e15), real
    code under `#ifdef GL_...` (taken for an empty stage), a link into the pipeline's own
    repository, `layout` of a pipeline whose include_path needs -I, and a glTF with a BOM."""
    trimesh = pytest.importorskip("trimesh")
    fx = tmp_path / "fx.glsl"
    fx.write_text(SOLID)
    out = str(tmp_path / "o.png")
    big = tmp_path / "big.obj"
    big.write_text("v -1e16 -1e16 0\nv 1e16 -1e16 0\nv 0 1e16 0\nf 1 2 3\n")
    assert _run(capsys, "render", str(fx), "--mesh", str(big), "--size", "32", "-o", out)[0] == 0
    assert (np.asarray(Image.open(out))[..., 0] > 0).sum() > 50
    for name, text in (("ext.frag", "#version 330\n#extension GL_ARB_explicit_uniform_location : enable\n"
                                    "#ifdef GL_ARB_explicit_uniform_location\nout vec4 c;\n"
                                    "void main() { c = vec4(1.0); }\n#endif\n"),
                       ("hp.frag", "#version 300 es\n#ifdef GL_FRAGMENT_PRECISION_HIGH\n"
                                   "precision highp float;\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
                                   "#endif\n")):  # fmt: skip
        (tmp_path / name).write_text(text)
        assert _run(capsys, "render", str(tmp_path / name), "--size", "4", "-o", out)[0] == 0, name
    repo = tmp_path / "repo"
    (repo / ".git" / "objects").mkdir(parents=True)
    (repo / ".git" / "objects" / "fx.glsl").write_text(SOLID)
    (repo / "pipes").mkdir()
    os.symlink("../.git/objects/fx.glsl", repo / "pipes" / "fx.glsl")  # as git-annex keeps files
    (repo / "shaders").mkdir()
    (repo / "shaders" / "ramp.frag").write_text(
        "#version 330\nout vec4 colour;\nvoid main() { colour = vec4(1.0); }\n"
    )
    f = _pass(repo / "pipes", 'mesh = "cube"\noutputs = { colour = "rgba8" }')
    monkeypatch.chdir(tmp_path)
    assert _run(capsys, "render", str(f), "-o", out)[0] == 0  # the link stays in the repository
    outside = tmp_path / "elsewhere"
    (outside / "pipes").mkdir(parents=True)
    (outside / "shaders").mkdir()
    (outside / "shaders" / "blk.glsl").write_text("layout(std140) uniform U { vec4 a; float b; };\n"
                                                 "out vec4 colour;\nvoid main() { colour = a * b; }\n")  # fmt: skip
    p = _pass(outside / "pipes", "", top='include_path = ["../shaders"]', effect="blk.glsl")
    monkeypatch.chdir(outside / "pipes")
    code, err = _run(capsys, "layout", str(p))
    assert code == 1 and "-I ../shaders" in err
    code, err = _run(capsys, "layout", str(p), "-I", "../shaders")
    assert code == 0, err
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(trimesh.creation.box()))
    for name, data in files.items():
        (tmp_path / name).write_bytes(b"\xef\xbb\xbf" + data if name.endswith(".gltf") else data)
    assert (
        _run(capsys, "render", str(fx), "--mesh", str(tmp_path / "model.gltf"), "-o", out)[0] == 0
    )


def test_what_the_last_verification_pass_found(gpu, tmp_path, capsys):
    """A verification pass over items 2, 4 and 5: `watch -o` wrote over its own texture and a
    pipeline pass's input; a raw buffer for a uniform block was bound as a storage block (a
    black picture, exit 0); a float64 file for a block of several members was taken as raw
    bytes; a section picked for a stage the effect lacks, and a --bind or `bind` typo, were
    accepted and never applied."""
    tex = tmp_path / "in.png"
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tex)
    frag = tmp_path / "tex.frag"
    frag.write_text("#version 330\nuniform sampler2D t;\nout vec4 o;\n"
                    "void main() { o = texture(t, vec2(0.5)) * 0.5; }\n")  # fmt: skip
    before = tex.read_bytes()
    code, err = _run(capsys, "watch", str(frag), "--texture", f"t={tex}", "--size", "8",
                     "-o", str(tmp_path / "sub" / ".." / "in.png"), "--duration", "2")  # fmt: skip
    assert code == 2 and "would overwrite" in err and tex.read_bytes() == before
    toml = tmp_path / "tp.toml"
    toml.write_text('size = [8, 8]\n[[pass]]\nname = "a"\neffect = "tex.frag"\n'
                    'inputs = { t = "in.png" }\n')  # fmt: skip
    code, err = _run(capsys, "watch", str(toml), "-o", str(tex), "--duration", "3")
    assert code == 2 and "would overwrite" in err and tex.read_bytes() == before

    ubo = tmp_path / "ubo.frag"
    ubo.write_text("#version 330\nlayout(std140) uniform Params { vec4 c; };\nout vec4 colour;\n"
                   "void main() { colour = c; }\n")  # fmt: skip
    np.save(tmp_path / "c32.npy", np.array([0.2, 0.4, 0.6, 0.8], np.float32))
    np.save(tmp_path / "c64.npy", np.array([0.2, 0.4, 0.6, 0.8]))
    out = tmp_path / "o.png"
    code, _ = _run(capsys, "render", str(ubo), "--size", "1", "--buffer",
                   f"Params={tmp_path / 'c32.npy'}", "-o", str(out))  # fmt: skip
    want = np.round(np.array([0.2, 0.4, 0.6]) * 255)  # alpha is written opaque
    assert code == 0 and np.abs(np.asarray(Image.open(out))[0, 0, :3] - want).max() <= 1
    code, err = _run(capsys, "render", str(ubo), "--size", "1", "--buffer",
                     f"Params={tmp_path / 'c64.npy'}", "-o", str(out))  # fmt: skip
    assert code == 1 and "c64.npy" in err and "a float64 array's bytes are not GLSL's" in err

    fx = tmp_path / "fx.glsl"
    fx.write_text(VARIANTS)
    code, err = _run(
        capsys, "render", str(fx), "--section", "Geometry=Fragment.Green", "-o", str(out)
    )
    assert code == 1 and "fx.glsl:8:" in err and "has no Geometry section to replace" in err
    code, err = _run(capsys, "render", f"{fx}#Green", "-o", str(out))
    assert code == 1 and "did you mean 'Fragment.Green'?" in err
    f = _pass(tmp_path, 'section = { TessControl = "Fragment.Green" }')
    code, err = _run(capsys, "render", str(f), "-o", str(out))
    assert code == 1 and "p.toml:" in err and "no TessControl section" in err

    gain = tmp_path / "g.frag"
    gain.write_text(
        "#version 330\nuniform float gain;\nout vec4 o;\nvoid main() { o = vec4(gain); }\n"
    )
    code, err = _run(capsys, "render", str(gain), "--bind", "gian=time", "-o", str(out))
    assert code == 1 and "no uniform 'gian'; did you mean 'gain'?" in err
    f = _pass(tmp_path, 'bind = { gian = "time" }', effect="g.frag")
    code, err = _run(capsys, "render", str(f), "-o", str(out))
    assert code == 1 and "p.toml:" in err and "did you mean 'gain'?" in err
    assert _run(capsys, "render", str(gain), "--bind", "gain=time", "-o", str(out))[0] == 0


def test_remote_serving_answers_to_the_interfaces_addresses():
    """Item 1: with a hostname that resolves to 127.0.0.1 only, a bare --allow-remote left
    out the machine's own addresses (403 for http://ADDRESS:PORT/)."""
    import socket

    from glslkit.live._server import _interface_addresses, own_names

    names = own_names("0.0.0.0")
    found = _interface_addresses()
    assert found <= names and {"localhost", "127.0.0.1", "::1"} <= names
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("192.0.2.1", 9))  # no packet is sent: the route's source address
            primary = s.getsockname()[0]
        except OSError:
            pytest.skip("no IPv4 route on this machine")
    assert primary in names


def test_ctrl_c_ends_watch_to_a_file_during_a_long_frame(tmp_path):
    """Item 10 for `watch -o` (from the verification pass): a frame drawn in this process held
    Ctrl-C until it finished (23 s); now SIGINT ends it meanwhile, and no picture is written."""
    import signal
    import subprocess
    import sys
    import time

    from ._devices import slow_frames

    ico = (Path(__file__).parent.parent / "examples" / "icosphere.glsl").read_text()
    fx = tmp_path / "slow.glsl"
    fx.write_text(ico.replace("= innerTess;", "= 64.0;").replace("= outerTess;", "= 64.0;"))
    out = tmp_path / "live.png"
    env = dict(os.environ, PYTHONUNBUFFERED="1", GLSLKIT_DEVICE=slow_frames())  # a long frame
    p = subprocess.Popen([sys.executable, "-m", "glslkit", "watch", str(fx), "--size", "32",
                          "--instances", "400000", "--set", "innerTess=1", "--set", "outerTess=1",
                          "-o", str(out)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, env=env)  # fmt: skip
    try:
        assert "watching" in p.stdout.readline()
        time.sleep(3)  # inside the first frame (it takes minutes on llvmpipe)
        p.send_signal(signal.SIGINT)
        p.wait(20)
    finally:
        p.kill()
        p.wait()
    assert p.returncode == -signal.SIGINT and not out.exists()


def test_what_the_last_verification_pass_found_in_lists_counts_and_empty_files(
    gpu, tmp_path, capsys
):
    """Items 13, 14 and 16 from the verification pass: a CSV field over csv's limit and a
    megabyte point value were tracebacks (exit 70); --instances 2^32 drew nothing and 2^32+1
    one instance (GLsizei wraps), in a pipeline too; code only under #ifdef GL_ES in a desktop
    stage gave the driver's syntax error at a line the user never wrote."""
    frag = tmp_path / "u.frag"
    frag.write_text("#version 330\nuniform float a;\nout vec4 o;\nvoid main() { o = vec4(a); }\n")
    out = str(tmp_path / "o.png")
    wide = tmp_path / "f.csv"
    wide.write_text("a\n" + "1" * 131073 + "\n")
    code, err = _run(capsys, "render", str(frag), "--sweep-list", str(wide), "-o", out)
    assert code == 1 and "f.csv:2: error:" in err and "field larger than field limit" in err
    short = tmp_path / "s.csv"
    short.write_text("a,b\n1\n")
    code, err = _run(capsys, "render", str(frag), "--sweep-list", str(short), "-o", out)
    assert code == 1 and "s.csv:2: error: column 'b': no value" in err
    big = tmp_path / "big.json"
    big.write_text('[{"a": "' + "x" * 1_000_001 + '"}, {"a": 0.5}]')
    code, err = _run(capsys, "render", str(frag), "--sweep-list", str(big), "-o", out)
    assert code == 1 and "1 of 2 points failed" in err and len(err) < 10_000
    for n in ("4294967296", "4294967297", "2147483648"):
        code, err = _run(capsys, "render", str(frag), "--instances", n, "-o", out)
        assert code == 2 and "at most 2147483647" in err
    f = _pass(tmp_path, "instances = 4294967297", effect="u.frag")
    code, err = _run(capsys, "render", str(f), "-o", out)
    assert code == 1 and "p.toml:6:" in err and "to 2147483647" in err
    es_only = tmp_path / "es.frag"
    es_only.write_text(
        "#version 430 core\n#ifdef GL_ES\nout vec4 c; void main() { c = vec4(1); }\n#endif\n"
    )
    code, err = _run(capsys, "render", str(es_only), "-o", out)
    assert code == 1 and "es.frag: error: empty, no shader code" in err
    nan = tmp_path / "nan.json"
    nan.write_text('[{"a": 1}, {"a": NaN}]')
    code, err = _run(capsys, "render", str(frag), "--sweep-list", str(nan), "-o", out)
    assert code == 1 and "nan.json: error: point 2: a = nan: finite numbers only" in err
    for sweep, want in (("a=1,,2", "write NAME=A..B"), ("a=1,1,1.1", "1 is given twice")):
        code, err = _run(capsys, "render", str(frag), "--sweep", sweep, "-o", out)
        assert code == 2 and want in err  # were 2 points, and 3 whose names mixed 1 and 1.1 up
    code, err = _run(capsys, "render", str(frag), "--sweep", "a=1,0,0", "-o", out)
    assert (
        code == 2
        and 'to sweep a vector, list its points in --sweep-list FILE.json: [{"a": [1, 0, 0]}' in err
    )
    single = tmp_path / "single.toml"
    single.write_text('size = [4, 4]\n[pass]\nname = "a"\neffect = "u.frag"\n')
    code, err = _run(capsys, "render", str(single), "-o", out)  # was "no passes"
    assert code == 1 and "single.toml:2: error: [pass] is one table" in err
    code, err = _run(capsys, "render", f"{frag}#Nope", "-o", out)  # was drawn, '#Nope' ignored
    assert code == 1 and "'#Nope': the file has no '-- Stage' sections" in err
