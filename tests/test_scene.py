"""The scene layer: jobs, scenes, and every front end on them (CLI verbs, batch, live, pipelines).

The regressions of issue 21 each run through the CLI; the flag walk proves that every flag
of every verb that takes an effect is either read or refused with a usage error naming it."""

from __future__ import annotations

import argparse
import json
import os
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest

import glslkit as gk
from glslkit.cli import create_parser, main, verb_parser
from glslkit.scene import Job, Scene

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SSAO = str(EXAMPLES / "ssao.toml")
ICO = str(EXAMPLES / "icosphere.glsl")
RINGS = str(EXAMPLES / "rings.frag")


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".glslkit-" in p.name)


# -- jobs ---------------------------------------------------------------------------------------
def test_a_job_pickles_and_lists_every_file_it_reads(tmp_path):
    inc = tmp_path / "common.glsl"
    inc.write_text("float k() { return 1.0; }\n")
    fx = tmp_path / "fx.frag"
    fx.write_text('#include "common.glsl"\nout vec4 c; uniform sampler2D tex; uniform float w;\n'
                  "void main() { c = vec4(k() * w); }\n")  # fmt: skip
    for name in ("a.png", "b.npy", "c.npy", "m.obj"):
        (tmp_path / name).write_bytes(b"x")
    job = Job.make(fx, texture={"tex": tmp_path / "a.png"}, buffer={"Data": str(tmp_path / "b.npy")},
                   attr=[("extra", str(tmp_path / "c.npy"), 0)], mesh=str(tmp_path / "m.obj"),
                   set={"w": 2}, size=64)  # fmt: skip
    assert pickle.loads(pickle.dumps(job)) == job
    assert job.draw.size == (64, 64) and dict(job.inputs.values) == {"w": 2}
    names = [Path(f).name for f in job.files()]
    assert names == ["fx.frag", "common.glsl", "a.png", "c.npy", "b.npy", "m.obj"]
    shipped = {Path(f).name for f in gk.batch.bundle(job)}
    assert shipped == set(names)  # Ray bundles --attr and --buffer files too
    with pytest.raises(gk.UsageError, match="no render option 'meshh'"):
        Job.make(fx, meshh="cube")


def test_a_scene_owns_what_it_made(gpu, tmp_path):
    before = len(gpu.owned())
    job = Job.make(ICO, set={"innerTess": 2, "outerTess": 2}, size=32)
    with Scene(gpu, job) as scene:
        frame = scene.render(depth=True)
        assert frame.color.shape == (32, 32, 4) and frame.stats.primitives == 20 * 6
        assert frame.depth.shape == (32, 32) and frame.depth.min() < 1.0
        assert any("icosahedron" in n for n in frame.notes)
        other = scene.render(values={"innerTess": 4, "outerTess": 4})
        assert other.stats.primitives == 20 * 24  # FACTS: 24 triangles a patch at level 4
        assert scene.effect["innerTess"] == 2  # the job's own value restored
    assert scene.effect.released and scene.target.released
    assert len(gpu.owned()) == before
    bad = Job.make(ICO, set={"innerTess": 2, "outerTess": 2, "nope": 1}, size=8)
    with pytest.raises(gk.UniformError):
        Scene(gpu, bad)


# -- every verb takes a pipeline file, or says why not ------------------------------------------
def test_every_verb_reads_a_pipeline_file_as_one(gpu, tmp_path, capsys):
    assert main(["check", SSAO]) == 0
    out = capsys.readouterr().out
    assert out.count("ok  ") == 5 and "pass gbuffer" in out and "pass composite" in out
    assert main(["layout", SSAO]) == 0
    out = capsys.readouterr().out
    assert "block" in out and "== " in out or "no uniform or buffer blocks" in out
    assert main(["debug", SSAO, "--overdraw", str(tmp_path / "o.png")]) == 2
    assert "glslkit debug PASS.glsl --overdraw" in capsys.readouterr().err
    assert main(["capture", SSAO, "-o", str(tmp_path / "x.ply")]) == 2
    err = capsys.readouterr().err
    assert "pipeline file" in err and "PASS.glsl" in err, err
    assert not (tmp_path / "o.png").exists() and not (tmp_path / "x.ply").exists()
    assert main(["render", SSAO, "--size", "48x32", "-o", str(tmp_path / "s.png")]) == 0
    assert "48x32" in capsys.readouterr().out  # an explicit --size beats the file's own
    from PIL import Image

    assert Image.open(tmp_path / "s.png").size == (48, 32)


def test_check_on_a_file_of_declarations_says_it_is_a_layout_file(gpu, capsys):
    assert main(["check", str(EXAMPLES / "blocks.glsl")]) == 1
    err = capsys.readouterr().err
    assert "blocks.glsl" in err and "layout file" in err and "glslkit layout" in err
    assert "lacks 'main'" not in err


def test_compile_takes_every_pass_of_a_pipeline(tmp_path, capsys):
    from glslkit.source._reference import glslang

    try:
        glslang()
    except gk.GlslkitError:
        pytest.skip("glslang-tools is not installed")
    code = main(["compile", SSAO, "--spirv", str(tmp_path / "spv"), "--auto-map"])
    out = capsys.readouterr().out
    assert code == 0, out
    names = sorted(p.name for p in (tmp_path / "spv").iterdir())
    assert "ssao.gbuffer.frag.spv" in names and "ssao.composite.frag.spv" in names


def test_watch_writes_a_pipeline_frame(gpu, tmp_path):
    out = tmp_path / "w.png"
    assert main(["watch", SSAO, "--size", "32", "-o", str(out), "--duration", "1.5"]) == 0
    from PIL import Image

    assert Image.open(out).size == (32, 32)


# -- flags a verb cannot honour are refused ------------------------------------------------------
@pytest.mark.parametrize(
    "flag",
    [["--workers", "4"], ["--mesh", "cube"], ["--wireframe"], ["--samples", "4"],
     ["--texture", "x=nope.png"], ["--out", "depth=d.png"], ["--debug"], ["--bind", "a=time"],
     ["--instances", "3"], ["--stage", "a.glsl=frag"], ["--stats"]],
)  # fmt: skip
def test_render_refuses_what_a_pipeline_cannot_take(gpu, tmp_path, capsys, flag):
    out = tmp_path / "p.png"
    assert main(["render", SSAO, *flag, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert flag[0] in err and "pipeline file" in err
    assert not out.exists()


def test_watch_refuses_batch_flags_naming_the_verb_that_takes_them(capsys, tmp_path):
    for flag in (["--sweep", "iTime=1,2"], ["--workers", "2"], ["--cluster", "local"],
                 ["--sweep-list", "p.json"], ["--show", "all"], ["--stats"]):  # fmt: skip
        assert main(["watch", RINGS, *flag, "-o", str(tmp_path / "a.png"), "--duration", "1"]) == 2
        err = capsys.readouterr().err
        assert f"{flag[0]} is not a watch flag" in err and "render" in err
    assert not (tmp_path / "a.png").exists()
    assert (
        main(["watch", RINGS, "--timeout", "3", "-o", str(tmp_path / "a.png"), "--duration", "1"])
        == 2
    )
    assert "--timeout: watch bounds frames with --serve" in capsys.readouterr().err
    assert main(["render", RINGS, "--sizee", "8", "-o", str(tmp_path / "a.png")]) == 2
    assert "did you mean --size" in capsys.readouterr().err


def test_dispatch_checks_every_output_before_writing_any(gpu, tmp_path, capsys):
    comp = tmp_path / "t.comp"
    comp.write_text("#version 430\nlayout(local_size_x = 4, local_size_y = 4) in;\n"
                    "layout(rgba8) uniform writeonly image2D picture;\n"
                    "layout(std430) buffer Data { float v[]; };\n"
                    "void main() { ivec2 p = ivec2(gl_GlobalInvocationID.xy);\n"
                    "  imageStore(picture, p, vec4(1, 0, 0, 1)); v[p.y * 4 + p.x] = float(p.x); }\n")  # fmt: skip
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    argv = ["dispatch", str(comp), "--image", "picture=4x4:rgba8", "--buffer", "Data=64",
            "--out", f"picture={a}"]  # fmt: skip
    assert main([*argv, "--out", f"Data={b}"]) == 2  # a buffer is not a PNG: nothing written
    assert "a buffer is saved as .npy" in capsys.readouterr().err
    assert not a.exists() and _leftovers(tmp_path) == []
    assert main([*argv, "--out", f"Data={tmp_path / 'd.npy'}"]) == 0
    v = np.load(tmp_path / "d.npy")
    assert v.dtype == np.float32 and v[:16].tolist() == [float(i % 4) for i in range(16)]
    assert main(["dispatch", str(comp), "-o", f"picture={a}"]) == 2
    assert "--out picture=" in capsys.readouterr().err


# -- the flag walk --------------------------------------------------------------------------------
def _samples(tmp: Path) -> dict[str, list[str]]:
    png = tmp / "tex.png"
    gk.save_png(np.full((4, 4, 4), 200, np.uint8), png)
    np.save(tmp / "extra.npy", np.zeros((12, 1), np.float32))
    (tmp / "points.json").write_text(json.dumps([{"innerTess": 2}]))
    return {
        "define": ["-D", "FOO=1"], "include_path": ["-I", str(tmp)], "stage": ["--stage", "x.glsl=frag"],
        "section": ["--section", "TessEval=Other"], "mesh": ["--mesh", "cube"],
        "mode": ["--mode", "triangles"], "patch_vertices": ["--patch-vertices", "3"],
        "instances": ["--instances", "2"], "attr": ["--attr", f"extra={tmp / 'extra.npy'}"],
        "orbit": ["--orbit", "10,10"], "radius": ["--radius", "2"], "up": ["--up", "z"],
        "set": ["--set", "innerTess=2"], "bind": ["--bind", "foo=time"],
        "texture": ["--texture", f"tex={png}"], "buffer": ["--buffer", "Data=64"],
        "image": ["--image", "img=4x4:rgba8"], "channel": ["--channel", f"0={png}"],
        "size": ["--size", "16"], "wireframe": ["--wireframe"], "cull": ["--cull"], "front_face": ["--front-face", "cw"],
        "wireframe_own": ["--wireframe-own"], "quiet": ["-q"],
        "depth_test": ["--depth-test", "lequal"], "depth_write": ["--depth-write", "off"],
        "blend": ["--blend", "add"], "point_size": ["--point-size", "3"],
        "patch_order": ["--patch-order", "0,2,1"],
        "background": ["--background", "0,0,1"], "samples": ["--samples", "4"],
        "shadertoy": ["--shadertoy"], "outputs": ["--out", f"depth={tmp / 'd.png'}"],
        "alpha": ["--alpha", "keep"], "frames": ["--frames", "2"], "fps": ["--fps", "10"], "time": ["--time", "1.5"],
        "stats": ["--stats"], "show": ["--show", "all"], "sweep": ["--sweep", "innerTess=1,2"],
        "sweep_list": ["--sweep-list", str(tmp / "points.json")], "workers": ["--workers", "2"],
        "cluster": ["--cluster", "local"], "debug": ["--debug"], "pixel": ["--pixel", "1,1"],
        "vertex": ["--vertex", "0"], "patch": ["--patch", "0"], "invocation": ["--invocation", "0,0,0"],
        "probe": ["--probe", "x.glsl:1:1.0"], "cap": ["--cap", "5"], "device": ["--device", "llvmpipe"],
        "timeout": ["--timeout", "100"], "varying": ["--varying", "gl_Position"],
        "groups": ["--groups", "1"], "repeat": ["--repeat", "2"], "dtype": ["--dtype", "float32"],
        "overdraw": ["--overdraw", str(tmp / "od.png")], "block": ["--block", "Scene"],
        "std": ["--std430"], "verify": ["--verify"], "json": ["--json"], "reference": ["--reference"],
        "vulkan": ["--vulkan"], "auto_map": ["--auto-map"], "interval": ["--interval", "0.05"],
        "duration": ["--duration", "0.3"], "serve": ["--serve", "127.0.0.1:0"],
        "allow_remote": ["--allow-remote"], "window": ["--window"], "output": [],
        "spirv": [], "outputs_dispatch": [],
    }  # fmt: skip


def _bases(tmp: Path) -> dict[str, list[list[str]]]:
    ico = [ICO, "--set", "outerTess=2", "--set", "innerTess=2"]
    bases = {
        "check": [[ICO]], "layout": [[str(EXAMPLES / "blocks.glsl")]],
        "compile": [[str(EXAMPLES / "mandelbrot.comp"), "--spirv", str(tmp / "spv")]],
        "render": [[*ico, "--size", "8", "-o", str(tmp / "r.png")],
                   [SSAO, "--size", "8", "-o", str(tmp / "p.png")]],
        "capture": [[*ico, "-o", str(tmp / "c.ply")]],
        "dispatch": [[str(EXAMPLES / "mandelbrot.comp"), "--image", "picture=8x8:rgba8",
                      "--out", f"picture={tmp / 'm.png'}"]],
        "debug": [[*ico, "--size", "8"]],
        "watch": [[RINGS, "--size", "8", "-o", str(tmp / "w.png"), "--duration", "0.3"]],
    }  # fmt: skip
    if shutil.which("glslangValidator") is None:  # compile stops at exit 3 before its flags
        del bases["compile"]
    return bases


class _Reads(argparse.Namespace):
    """A namespace that records which attributes are read once parsing is over."""

    def __setattr__(self, name: str, value: object) -> None:
        if name == "given":  # cli.main sets it right after parsing: start recording
            object.__setattr__(self, "_reads", set())
        object.__setattr__(self, name, value)

    def __getattribute__(self, name: str) -> object:
        reads = object.__getattribute__(self, "__dict__").get("_reads")
        if reads is not None and not name.startswith("_"):
            reads.add(name)
        return object.__getattribute__(self, name)


@pytest.mark.slow
def test_every_flag_of_every_verb_is_read_or_refused(gpu, tmp_path, monkeypatch, capsys):
    """A flag that is accepted and silently ignored is the bug this walks for: each option of
    each verb is given once, and the run must read it or exit 2 naming it."""
    samples = _samples(tmp_path)
    seen: list[_Reads] = []

    def namespace(*a: object, **k: object) -> _Reads:
        ns = _Reads(*a, **k)
        seen.append(ns)
        return ns

    monkeypatch.setattr(argparse, "Namespace", namespace)
    monkeypatch.delenv("DISPLAY", raising=False)
    parser = create_parser()
    problems = []
    for verb, bases in _bases(tmp_path).items():
        sub = verb_parser(parser, verb)
        for base in bases:
            for action in sub._actions:
                dest = action.dest
                if not action.option_strings or dest == "help" or dest in ("output", "spirv"):
                    continue
                if any(s in base for s in action.option_strings):
                    continue
                if dest == "outputs" and verb == "dispatch":
                    continue  # its base gives one
                seen.clear()
                code = main([verb, *base, *samples[dest]])
                err = capsys.readouterr().err
                flag = action.option_strings[-1]
                refused = code == 2 and any(s in err for s in action.option_strings)
                reads = getattr(seen[0], "_reads", set()) if seen else set()
                if not refused and dest not in reads:
                    problems.append(
                        f"{verb} {base[0]} {flag}: exit {code}, not read ({err.strip()[:160]})"
                    )
    assert not problems, "\n".join(problems)
    assert os.path.exists(tmp_path)


def test_the_testing_helper_takes_a_job(gpu):
    from glslkit import testing

    job = Job.make(ICO, set={"innerTess": 3, "outerTess": 3}, size=24, mesh="icosahedron")
    image = testing.render(gpu, job)
    with Scene(gpu, job) as scene:
        np.testing.assert_array_equal(image, scene.render().color)
    assert image.shape == (24, 24, 4) and image[..., :3].max() > 0


def test_debug_prints_every_pass_of_a_pipeline(gpu, tmp_path, capsys):
    (tmp_path / "fx.glsl").write_text(
        "uniform float gain = 0.5;\n-- Vertex\nin vec3 in_Position;\n"
        "void main() { gl_Position = vec4(in_Position, 1.0); }\n-- Fragment\nout vec4 color;\n"
        'void main() { printf("gain %f", gain); color = vec4(gain); }\n'
    )
    (tmp_path / "p.toml").write_text('[[pass]]\nname = "a"\neffect = "fx.glsl"\n'
                                     '[[pass]]\nname = "b"\neffect = "fx.glsl"\nuniforms = { gain = 0.25 }\n')  # fmt: skip
    out = tmp_path / "o.png"
    assert (
        main(["debug", str(tmp_path / "p.toml"), "--size", "8", "--pixel", "2,3", "-o", str(out)])
        == 0
    )
    text = capsys.readouterr().out
    a, b = text.index("== pass a"), text.index("== pass b")
    assert "gain 0.500000" in text[a:b] and "gain 0.250000" in text[b:]
    assert text.count("fx.glsl:7:") == 2  # one record a pass: the selected pixel's
    assert out.exists()


# -- outputs are never inputs, nor each other -----------------------------------------------------
def test_an_output_that_is_an_input_or_another_output_is_refused(gpu, tmp_path, capsys):
    import os

    (tmp_path / "points.json").write_text('[{"innerTess": 2, "outerTess": 2}]')
    listed = (tmp_path / "points.json").read_text()
    code = main(["render", ICO, "--size", "8", "--sweep-list", str(tmp_path / "points.json"),
                 "-o", str(tmp_path / "points.png")])  # fmt: skip
    assert code == 2 and "which this command reads" in capsys.readouterr().err
    assert (tmp_path / "points.json").read_text() == listed  # the user's list survives
    mrt = str(EXAMPLES / "mrt.glsl")
    (tmp_path / "sub").mkdir()
    os.symlink(tmp_path, tmp_path / "here")
    for first, second in ((tmp_path / "sub" / ".." / "a.png", tmp_path / "a.png"),
                          (tmp_path / "here" / "b.png", tmp_path / "b.png")):  # fmt: skip
        code = main(["render", mrt, "--mesh", "sphere", "--size", "8", "-o", str(first),
                     "--out", f"normal={second}"])  # fmt: skip
        assert code == 2 and "are the same file" in capsys.readouterr().err
        assert not second.exists()
    tex = tmp_path / "tx.npy"
    np.save(tex, np.zeros((4, 4, 4), np.float32))
    before = tex.read_bytes()
    fx = tmp_path / "t.frag"
    fx.write_text(
        "uniform sampler2D img; out vec4 c; void main() { c = texture(img, vec2(0.5)); }\n"
    )
    code = main(["render", str(fx), "--texture", f"img={tex}", "--size", "8", "-o", str(tex.with_suffix(".png")),
                 "--out", f"c={tex}"])  # fmt: skip
    assert code == 2 and tex.read_bytes() == before


def test_a_sweep_of_a_name_nobody_declares_is_refused_before_any_work(gpu, tmp_path, capsys):
    out = tmp_path / "s.png"
    # a bad uniform is exit 1 (the CLI contract), named by --sweep as by --set
    assert main(["render", ICO, "--size", "8", "--sweep", "innerTes=1..3", "--set", "outerTess=2",
                 "-o", str(out)]) == 1  # fmt: skip
    assert "declares no uniform 'innerTes'; did you mean 'innerTess'?" in capsys.readouterr().err
    assert main(["render", ICO, "--size", "8", "--set", "innerTes=2", "--set", "outerTess=2",
                 "-o", str(out)]) == 1  # fmt: skip
    assert "did you mean 'innerTess'" in capsys.readouterr().err
    assert main(["render", ICO, "--size", "8", "--sweep", "innerTess=1..3", "--set", "innerTess=2",
                 "-o", str(out)]) == 2  # fmt: skip
    assert "--sweep innerTess and --set innerTess" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_a_draw_error_goes_with_the_next_good_frame(gpu):
    from glslkit.live import LiveSession

    session = LiveSession(gpu, Job.make(RINGS, size=8))
    try:
        session.poll()
        assert session.render() is not None and session.error is None
        good = session.program.draw

        def broken(*args: object) -> None:
            raise RuntimeError("the driver lost the device")

        session.program.draw = broken
        session.render()
        assert "lost the device" in session.error["text"]
        session.program.draw = good
        frame = session.render()
        assert session.error is None and frame.id == 2  # the page shows no stale error
    finally:
        session.close()


def test_a_sweep_of_a_member_or_element_is_checked_before_any_work(gpu, tmp_path, capsys):
    """A misspelt struct member, an index past the array, or one element of a plain array
    rendered every point as a failure and wrote a sheet of FAILED tiles over the earlier
    picture; now each is refused first, and a sweep whose every point fails writes nothing."""
    fx = tmp_path / "lights.frag"
    fx.write_text("#version 330 core\nstruct Light { vec3 color; float intensity; };\n"
                  "uniform Light lights[2];\nuniform float weights[3];\nuniform sampler2D tex;\n"
                  "out vec4 c;\nvoid main() { c = vec4(lights[1].color * lights[0].intensity"
                  " * weights[2], 1.0) + texture(tex, vec2(0.5)); }\n")  # fmt: skip
    out = tmp_path / "keep.png"
    out.write_bytes(b"earlier")
    base = ["render", str(fx), "--size", "8", "-o", str(out), "--set", "weights=1,2,3"]
    for sweep, said in (("lights[1].intensty=0,1", "(lights is Light[2]: color, intensity)"),
                        ("lights[2].intensity=0,1", "declares no uniform 'lights[2].intensity'"),
                        ("weights[1]=0,1", "a sweep sets it whole (weights=...)")):  # fmt: skip
        assert main([*base, "--sweep", sweep]) == 1, sweep
        assert said in capsys.readouterr().err, sweep
        assert out.read_bytes() == b"earlier" and not (tmp_path / "keep.json").exists()
    # every point fails at its draw (nothing is bound to the sampler): the earlier file stays
    assert main([*base, "--set", "lights[1].color=1,0,0", "--set", "lights[0].intensity=1",
                 "--sweep", "lights[1].intensity=0,1"]) == 1  # fmt: skip
    err = capsys.readouterr().err
    assert "every one of the 2 points failed" in err and "keep.png is unchanged" in err, err
    assert "point lights[1].intensity=0: " in err and "sampler2D tex has nothing bound" in err, err
    assert out.read_bytes() == b"earlier"
