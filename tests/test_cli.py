"""The CLI in-process through main(argv): exit codes and files, as DESIGN.md's contract says."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from PIL import Image

from glslkit.cli import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_help_and_unknown_flag(capsys):
    assert main(["--help"]) == 0
    assert main(["render", "--bogus"]) == 2
    assert main([]) == 2


def test_info_json(gpu, capsys):
    assert main(["info", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["renderer"] == gpu.caps.renderer
    assert data["limits"]["GL_MAX_PATCH_VERTICES"] >= 32


def test_check_ok_and_error(gpu, tmp_path, capsys):
    assert main(["check", str(EXAMPLES / "icosphere.glsl"), str(EXAMPLES / "quad.glsl")]) == 0
    bad = tmp_path / "bad.glsl"
    bad.write_text("-- Vertex\nvoid main() {\n  gl_Position = vec4(undefined_thing);\n}\n")
    capsys.readouterr()
    assert main(["check", str(bad)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:3:" in err and "undefined_thing" in err
    assert "gl_Position = vec4(undefined_thing);" in err  # the source line
    if gpu.caps.is_software:  # Mesa gives a column, so a caret; NVIDIA's log has none
        assert "^" in err
    assert "Traceback" not in err


def test_missing_file_is_a_usage_error(capsys):
    assert main(["check", "no/such/effect.glsl"]) == 2
    assert "no such file" in capsys.readouterr().err


def test_render_icosphere(gpu, tmp_path, capsys):
    out = tmp_path / "sphere.png"
    rc = main(["render", str(EXAMPLES / "icosphere.glsl"), "--mesh", "icosahedron", "--set", "innerTess=4",
               "--set", "outerTess=4", "--size", "96x64", "-o", str(out)])  # fmt: skip
    assert rc == 0
    assert "480 primitives" in capsys.readouterr().out
    img = np.asarray(Image.open(out))
    assert img.shape == (64, 96, 4)
    # the default camera frames the mesh's bounding sphere at 0.8 of the image height: the
    # sphere's disc is pi (0.8 * 32)^2 pixels (the level-4 polyhedron inside it a little less)
    lit = (img[..., :3].max(-1) > 0).sum()
    disc = np.pi * (0.8 * 32) ** 2
    assert 0.85 * disc < lit < 1.02 * disc, (lit, disc)
    ys, xs = np.nonzero(img[..., :3].max(-1) > 0)
    assert abs(xs.mean() - 47.5) < 1.5 and abs(ys.mean() - 31.5) < 1.5  # centred


def test_render_quad_without_version(gpu, tmp_path, capsys):
    out = tmp_path / "quad.png"
    rc = main(["render", str(EXAMPLES / "quad.glsl"), "--mesh", "quad", "--set", "TessLevelInner=3",
               "--set", "TessLevelOuter=2", "--size", "64x64", "-o", str(out)])  # fmt: skip
    assert rc == 0
    captured = capsys.readouterr()
    assert "no #version" in captured.err
    assert "18 primitives" in captured.out  # fractional_odd rounds level 2 up to 3: 3x3 quads


def test_failed_render_keeps_the_earlier_file(gpu, tmp_path, capsys):
    out = tmp_path / "keep.png"
    args = [
        "render",
        str(EXAMPLES / "icosphere.glsl"),
        "--mesh",
        "icosahedron",
        "--size",
        "32x32",
        "-o",
        str(out),
    ]
    assert main([*args, "--set", "innerTess=2", "--set", "outerTess=2"]) == 0
    before = out.read_bytes()
    assert main([*args, "--set", "innerTess=oops"]) == 2  # not a number: usage
    assert main(args) == 1  # outerTess/innerTess unset: input error
    assert main([*args, "--set", "innerTess=2", "--set", "outerTess=2", "--set", "radius=1,2"]) == 1
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.png"]


def test_bad_size_and_bad_mesh(gpu, tmp_path, capsys):
    fx = str(EXAMPLES / "quad.glsl")
    assert main(["render", fx, "--size", "12by3", "-o", str(tmp_path / "x.png")]) == 2
    assert main(["render", fx, "--mesh", "dodecahedron", "-o", str(tmp_path / "x.png")]) == 2
    assert "unknown mesh 'dodecahedron'" in capsys.readouterr().err


def test_bad_device_exits_3(tmp_path, capsys):
    assert main(["info", "--device", "57"]) == 3
    err = capsys.readouterr().err
    assert "EGL device index 57" in err and "device 0" in err  # what was found


def test_demo_list(capsys):
    assert main(["demo", "--list"]) == 0
    out = capsys.readouterr().out
    assert "icosphere" in out and "quad" in out
    assert main(["demo", "nosuchdemo"]) == 2


def test_bench_tess_json(gpu, capsys):
    assert main(["bench", "tess", "--json", "--size", "32"]) == 0
    data = json.loads(capsys.readouterr().out)
    rows = {r["level"]: r for r in data["rows"]}
    assert rows[8]["triangles"] == 20 * (3 * 64 // 2)  # the spec's count, again
    assert all(r["tess_tris_per_s"] > 0 and r["stored_tris_per_s"] > 0 for r in data["rows"])
    assert data["renderer"] == gpu.caps.renderer


def test_layout_verb_table_verify_and_json(gpu, capsys):
    fx = str(EXAMPLES / "blocks.glsl")
    assert main(["layout", fx, "--verify"]) == 0
    out = capsys.readouterr().out
    assert "124     4     4                       float exposure" in out
    assert "no differences" in out
    assert main(["layout", fx, "--block", "Particles", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data[0]["members"][0]["array_stride"] == 4
    assert main(["layout", fx, "--block", "Nope"]) == 2
    assert main(["layout", fx, "--std430", "--block", "Scene", "--json"]) == 0
    scene = json.loads(capsys.readouterr().out)[0]
    weights = next(m for m in scene["members"] if m["name"] == "weights[0]")
    assert weights["array_stride"] == 4


def test_capture_writes_meshes(gpu, tmp_path, capsys):
    fx = str(EXAMPLES / "icosphere.glsl")
    args = ["capture", fx, "--mesh", "icosahedron", "--set", "innerTess=3", "--set", "outerTess=3"]
    assert main([*args, "-o", str(tmp_path / "s.npz")]) == 0
    assert (
        "260 triangles" in capsys.readouterr().out
    )  # 20 * (3*3 + 4*1 ...) = the spec's 13 per patch
    data = np.load(tmp_path / "s.npz")
    assert data["faces"].shape == (260, 3)
    np.testing.assert_allclose(np.linalg.norm(data["positions"], axis=1), 1.0, atol=1e-4)
    assert main([*args, "-o", str(tmp_path / "s.ply")]) == 0
    head = (tmp_path / "s.ply").read_bytes()[:200]
    assert b"element vertex 780" in head and b"element face 260" in head
    assert main([*args, "-o", str(tmp_path / "s.obj")]) == 0
    lines = (tmp_path / "s.obj").read_text().splitlines()
    assert sum(ln.startswith("f ") for ln in lines) == 260
    assert main([*args, "-o", str(tmp_path / "s.stl")]) == 2
    assert main([*args, "--varying", "nope", "-o", str(tmp_path / "t.npz")]) == 1
    assert "not an output of the geometry shader" in capsys.readouterr().err


def test_render_mrt_outputs_and_depth(gpu, tmp_path, capsys):
    fx = str(EXAMPLES / "mrt.glsl")
    args = ["render", fx, "--mesh", "sphere", "--size", "48x40", "-o", str(tmp_path / "albedo.png"),
            "--out", f"normal={tmp_path / 'normal.npy'}", "--out", f"depth={tmp_path / 'depth.png'}"]  # fmt: skip
    assert main(args) == 0
    normal = np.load(tmp_path / "normal.npy")
    assert normal.shape == (40, 48, 4) and normal.dtype == np.float32
    inside = normal[20, 24]
    np.testing.assert_allclose(
        np.linalg.norm(inside[:3] * 2 - 1), 1.0, atol=1e-3
    )  # a unit normal, encoded
    depth = np.asarray(Image.open(tmp_path / "depth.png"))
    assert depth.dtype in (np.uint16, np.int32) and depth.max() > 255  # 16 bits, not 8
    assert depth[0, 0] == 65535  # the cleared far plane
    assert 0 < depth[20, 24] < 65535  # the sphere, nearer
    assert main([*args[:-4], "--out", f"nosuch={tmp_path / 'x.png'}"]) == 1  # a name it lacks


def test_render_texture_and_animation(gpu, tmp_path, capsys):
    img = np.zeros((8, 8, 3), np.uint8)
    img[:, :, 0] = 200
    Image.fromarray(img).save(tmp_path / "red.png")
    fx = str(EXAMPLES / "texture_functions.glsl")
    assert main(["render", fx, "--texture", f"tex={tmp_path / 'red.png'}", "--set", "mode=3", "--size", "16x16",
                 "-o", str(tmp_path / "t.png")]) == 0  # fmt: skip
    out = np.asarray(Image.open(tmp_path / "t.png"))
    assert out[..., 0].min() == 200 and out[..., 1].max() == 0
    assert (
        main(
            [
                "render",
                fx,
                "--texture",
                f"nope={tmp_path / 'red.png'}",
                "-o",
                str(tmp_path / "u.png"),
            ]
        )
        == 1  # a sampler the shader lacks, as --set of a uniform it lacks
    )
    plasma = str(EXAMPLES / "plasma.glsl")
    assert (
        main(["render", plasma, "--frames", "6", "--size", "32x24", "-o", str(tmp_path / "p.gif")])
        == 0
    )
    gif = Image.open(tmp_path / "p.gif")
    assert gif.n_frames == 6
    frames = []
    for i in range(2):
        gif.seek(i)
        frames.append(np.asarray(gif.convert("RGB")))
    assert not np.array_equal(frames[0], frames[1])  # time advanced
    from glslkit.images import video_available

    if video_available():  # imageio-ffmpeg is an optional extra
        assert (
            main(
                [
                    "render",
                    plasma,
                    "--frames",
                    "8",
                    "--size",
                    "34x22",
                    "-o",
                    str(tmp_path / "p.mp4"),
                ]
            )
            == 0
        )
        assert (tmp_path / "p.mp4").stat().st_size > 500

    assert main(["render", plasma, "--frames", "3", "-o", str(tmp_path / "p.png")]) == 2


def test_watch_rerenders_on_save_and_keeps_the_last_good_image(gpu, tmp_path):
    import subprocess
    import sys
    import time

    fx = tmp_path / "live.glsl"
    good = "-- Vertex\nin vec3 in_Position; void main() { gl_Position = vec4(in_Position, 1); }\n-- Fragment\nout vec4 c; void main() { c = vec4(1, 0, 0, 1); }\n"
    fx.write_text(good)
    out = tmp_path / "live.png"
    proc = subprocess.Popen([sys.executable, "-m", "glslkit", "watch", str(fx), "-o", str(out), "--size", "8x8",
                             "--interval", "0.1", "--duration", "60"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip

    def wait_for(pred, seconds=20.0):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if pred():
                return True
            time.sleep(0.05)
        return False

    import threading

    said: list[str] = []  # stderr as it comes: the broken save is seen before the good one is made
    reader = threading.Thread(
        target=lambda: said.extend(iter(proc.stderr.readline, "")), daemon=True
    )
    reader.start()
    try:
        assert wait_for(lambda: out.exists())
        assert tuple(np.asarray(Image.open(out))[0, 0][:3]) == (255, 0, 0)
        first = out.stat().st_mtime_ns
        time.sleep(0.05)
        fx.write_text(good.replace("c = vec4(1, 0, 0, 1)", "c = vec4(undefined_thing)"))
        assert wait_for(
            lambda: "kept the last good program" in "".join(said)
        )  # a loaded box polls late
        assert out.stat().st_mtime_ns == first  # the broken save leaves the image alone
        fx.write_text(good.replace("vec4(1, 0, 0, 1)", "vec4(0, 1, 0, 1)"))
        assert wait_for(
            lambda: (
                out.stat().st_mtime_ns != first
                and tuple(np.asarray(Image.open(out))[0, 0][:3]) == (0, 255, 0)
            )
        )
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        reader.join(timeout=10)  # stderr is the reader's alone
        stdout = proc.stdout.read()
    stderr = "".join(said)
    assert "undefined_thing" in stderr and "kept the last good program" in stderr
    assert stdout.count("rendered") >= 2


def test_orbit_and_frame_flags_move_the_camera(gpu, tmp_path):
    fx = str(EXAMPLES / "icosphere.glsl")
    base = [
        "render",
        fx,
        "--mesh",
        "icosahedron",
        "--set",
        "innerTess=3",
        "--set",
        "outerTess=3",
        "--size",
        "64x64",
    ]
    assert main([*base, "-o", str(tmp_path / "a.png")]) == 0
    assert main([*base, "--radius", "3", "-o", str(tmp_path / "b.png")]) == 0
    assert main([*base, "--orbit", "120,-30", "-o", str(tmp_path / "c.png")]) == 0
    lit = [
        (np.asarray(Image.open(tmp_path / f"{k}.png"))[..., :3].max(axis=-1) > 0).sum()
        for k in "abc"
    ]
    assert lit[1] < lit[0] / 4  # framing a sphere of radius 3 shows the unit sphere much smaller
    assert not np.array_equal(
        np.asarray(Image.open(tmp_path / "a.png")), np.asarray(Image.open(tmp_path / "c.png"))
    )
    assert main([*base, "--orbit", "10,100", "-o", str(tmp_path / "d.png")]) == 2


def test_render_samples(gpu, tmp_path, capsys):
    fx = str(EXAMPLES / "icosphere.glsl")
    base = [
        "render",
        fx,
        "--mesh",
        "icosahedron",
        "--set",
        "innerTess=2",
        "--set",
        "outerTess=2",
        "--size",
        "32x32",
    ]
    assert main([*base, "--samples", "4", "-o", str(tmp_path / "a.png")]) == 0
    assert main([*base, "--samples", "1024", "-o", str(tmp_path / "b.png")]) == 1
    assert "allows at most" in capsys.readouterr().err
    assert (
        main(
            [
                *base,
                "--samples",
                "4",
                "--out",
                f"depth={tmp_path / 'd.png'}",
                "-o",
                str(tmp_path / "c.png"),
            ]
        )
        == 2
    )


def test_bench_ssao_json(gpu, capsys):
    assert (
        main(["bench", "ssao", "--json", "--size", "36", "--ao-samples", "4", "--ao-samples", "8"])
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert (data["width"], data["height"]) == (64, 36)
    assert [(r["ao"], r["samples"]) for r in data["rows"]] == [
        ("fragment", 4), ("fragment", 8), ("compute", 4), ("compute", 8)
    ]  # fmt: skip
    for row in data["rows"]:
        ms = row["ms"]
        assert set(ms) >= {"gbuffer", "ao", "blurX", "blurY", "composite", "floor", "total"}
        assert all(v > 0 for v in ms.values())
        parts = ms["gbuffer"] + ms["ao"] + ms["blurX"] + ms["blurY"] + ms["composite"]
        assert abs(ms["total"] - parts) < 1e-9
    assert main(["bench", "ssao", "--steps", "3"]) == 2  # a flag this bench does not take
