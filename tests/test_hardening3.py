"""Hardening, third round (issue 26): each defect found by an attacker, through the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glslkit.cli import main
from tests._procs import tagged

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SOLID = """-- Vertex
in vec3 in_Position; uniform mat4 mvp;
void main() { gl_Position = mvp * vec4(in_Position, 1.0); }
-- Fragment
out vec4 c; void main() { c = vec4(1.0); }
"""


def test_an_empty_effect_says_so(gpu, tmp_path, capsys):
    for name, text in (
        ("empty.glsl", ""),
        ("blank.frag", "\n\n  \n"),
        ("said.frag", "// nothing\n"),
    ):
        f = tmp_path / name
        f.write_text(text)
        for verb, extra in (("render", ["-o", str(tmp_path / "x.png")]),
                            ("capture", ["-o", str(tmp_path / "x.ply")]), ("debug", []),
                            ("dispatch", ["--out", f"x={tmp_path / 'x.npy'}"]), ("check", [])):  # fmt: skip
            assert main([verb, str(f), *extra]) == 1
            err = capsys.readouterr().err
            assert f"{name}: error: empty, no shader code" in err, (verb, err)
            assert "#version 400 core" not in err and "syntax error" not in err


def test_messages_name_the_file_and_the_fix(gpu, tmp_path, capsys):
    assert main(["layout", str(EXAMPLES / "blocks.glsl"), "--std430", "--verify"]) == 1
    err = capsys.readouterr().err
    assert (
        "blocks.glsl:10: error: uniform block 'Scene' cannot be std430" in err
        and "<glslkit>" not in err
    )
    assert main(["demo", "life", "-o", "/proc/no/such/place", "--steps", "1", "--size", "8"]) == 1
    assert "/proc/no/such/place: error: cannot make the output folder" in capsys.readouterr().err
    (tmp_path / "g.gltf").write_text("garbage")
    fx = tmp_path / "solid.glsl"
    fx.write_text(SOLID)
    assert (
        main(["render", str(fx), "--mesh", str(tmp_path / "g.gltf"), "-o", str(tmp_path / "x.png")])
        == 1
    )
    err = capsys.readouterr().err
    assert "g.gltf:1: error: not a glTF file: not valid JSON" in err and "NoneType" not in err
    assert main(["demo", "life", "--pattern", "/dev/zero", "--steps", "1", "--size", "8",
                 "-o", str(tmp_path / "life")]) == 1  # fmt: skip
    assert "/dev/zero: error: is a device" in capsys.readouterr().err
    (tmp_path / "t.txt").write_text("hello")
    tex = tmp_path / "t.frag"
    tex.write_text(
        "uniform sampler2D tex; out vec4 c; void main() { c = texture(tex, vec2(0.5)); }\n"
    )
    assert (
        main(
            [
                "render",
                str(tex),
                "--texture",
                f"tex={tmp_path / 't.txt'}",
                "-o",
                str(tmp_path / "x.png"),
            ]
        )
        == 1
    )
    err = capsys.readouterr().err
    assert "not an image file glslkit can read" in err and "BytesIO" not in err
    assert main(["bench", "draw", "--plot", str(tmp_path / "p.png")]) == 2
    assert "bench draw has no plot" in capsys.readouterr().err


def test_a_tiny_up_vector_still_frames_the_mesh(gpu, tmp_path):
    fx = tmp_path / "solid.glsl"
    fx.write_text(SOLID)
    out = {}
    for name, up in (("tiny", "0,1e-300,0"), ("plain", "y")):
        out[name] = tmp_path / f"{name}.png"
        assert (
            main(
                [
                    "render",
                    str(fx),
                    "--mesh",
                    "cube",
                    "--size",
                    "32",
                    "--up",
                    up,
                    "-o",
                    str(out[name]),
                ]
            )
            == 0
        )
    tiny, plain = (np.asarray(Image.open(out[k])) for k in ("tiny", "plain"))
    assert (tiny[..., 0] > 0).sum() > 50 and np.array_equal(tiny, plain)


ICO = str(Path(__file__).resolve().parents[1] / "src" / "glslkit" / "demos" / "icosphere.glsl")


def test_sweeps_are_bounded_and_their_point_files_checked(gpu, tmp_path, capsys, monkeypatch):
    out = str(tmp_path / "s.png")
    code = main(
        ["render", ICO, "--sweep", "innerTess=0..9999", "--sweep", "outerTess=0..9999", "-o", out]
    )
    assert code == 2 and "100,000,000 points" in capsys.readouterr().err
    cases = {"slash.json": '[{"inner/Tess": 1}]', "empty.json": "[]", "blank.json": "[{}]",
             "bytes.csv": b"innerTess\n\xff\n", "wide.csv": "innerTess\n1,2\n"}  # fmt: skip
    for name, body in cases.items():
        f = tmp_path / name
        f.write_bytes(body if isinstance(body, bytes) else body.encode())
        code = main(["render", ICO, "--size", "8", "--sweep-list", str(f), "-o", out])
        err = capsys.readouterr().err
        named = name in err or "inner/Tess" in err  # the file, or the bad name in it
        assert code in (1, 2) and "Traceback" not in err and named, (name, err)
    monkeypatch.setenv("GLSLKIT_MAX_POINTS_BYTES", "64")
    (tmp_path / "big.json").write_text("[" + ",".join('{"innerTess": 1}' for _ in range(20)) + "]")
    assert (
        main(["render", ICO, "--size", "8", "--sweep-list", str(tmp_path / "big.json"), "-o", out])
        == 1
    )
    assert "limit" in capsys.readouterr().err


def test_a_full_disk_during_a_sweep_leaves_nothing_behind(gpu, tmp_path, capsys, monkeypatch):
    import errno

    import glslkit.images as images

    real, calls = images.write_png, []

    def full(image, tmp, **kw):
        calls.append(tmp)
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, "No space left on device")
        real(image, tmp, **kw)

    monkeypatch.setattr(images, "write_png", full)
    code = main(["render", ICO, "--size", "8", "--set", "outerTess=2", "--sweep", "innerTess=1..4",
                 "-o", str(tmp_path / "s.png")])  # fmt: skip
    assert code == 1 and "the disk is full" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # no point file, no sheet, no temporary left


@pytest.mark.slow
@pytest.mark.parametrize("how, stop", [("workers", "6"), ("workers", "SIGINT"), ("workers", "SIGTERM"),
                                       ("cluster", "15"), ("cluster", "2"), ("cluster", "SIGINT")])  # fmt: skip
def test_no_process_outlives_a_stopped_batch(gpu, tmp_path, how, stop):
    """Item 11: a timeout, Ctrl-C or SIGTERM ends every process the run started: the pool's
    workers, and a local Ray cluster's daemons, also when it is stopped while Ray starts
    ("2": DashboardAgent and RuntimeEnvAgent were left behind)."""
    import os
    import signal
    import subprocess
    import sys
    import time
    import uuid

    if how == "cluster":
        pytest.importorskip("ray", reason="ray is not installed")
    from ._devices import slow_frames

    tag = f"GLSLKIT_TREE_{uuid.uuid4().hex}"
    env = dict(os.environ, **{tag: "1"}, GLSLKIT_DEVICE=slow_frames())  # frames of seconds
    extra = ["--workers", "2"] if how == "workers" else ["--cluster", "local"]
    timeout = stop if stop.isdigit() else "600"  # the default: the run is isolated
    p = subprocess.Popen([sys.executable, "-m", "glslkit", "render", ICO, "--size", "16", "--instances", "20000",
                          "--set", "innerTess=64", "--set", "outerTess=64", "--frames", "6", *extra,
                          "-o", str(tmp_path / "r.gif"), "--timeout", timeout],
                         env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    if not stop.isdigit():
        time.sleep(4)  # workers drawing, or Ray still starting
        p.send_signal(getattr(signal, stop))
    _, err = p.communicate(timeout=120)
    want = {"SIGINT": (130, "interrupted"), "SIGTERM": (143, "stopped")}.get(
        stop, (1, "did not finish")
    )
    assert (p.returncode, want[1] in err) == (want[0], True), err
    assert err.count("interrupted") <= 1, err  # the worker does not say it too
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and tagged(tag):
        time.sleep(0.25)
    assert tagged(tag) == [], "processes left behind"
    assert not (tmp_path / "r.gif").exists()


_SRC = os.pathsep.join(
    [str(Path(__file__).resolve().parents[1] / "src"), os.environ.get("PYTHONPATH", "")]
)
_COMMIT_RACE = """
import sys, time
from pathlib import Path
from glslkit import worker
from glslkit.images import Outputs

out, after = sys.argv[1], sys.argv[2]

def work():
    with Outputs() as outputs:
        outputs.write(out, lambda tmp: Path(tmp).write_text("new"))
    if after == "more":
        worker.status("rendering the next point")
    time.sleep(1.5)  # past the deadline, after the outputs were put in place
    return 0

sys.exit(worker.isolate(work, timeout=0.3, outputs=[out], label="glslkit"))
"""


@pytest.mark.parametrize("after", ["done", "more"])
def test_a_deadline_after_the_outputs_are_in_place_never_says_nothing_changed(tmp_path, after):
    """From a newcomer pass: with --timeout 0.001, 2 runs in 8 wrote the output and then said
    "it was stopped and no output was changed". A deadline that falls once the outputs are in
    place waits for the work to end; one that falls later (more work) says they were kept."""
    out = tmp_path / "o.txt"
    out.write_text("old")
    run = subprocess.run([sys.executable, "-c", _COMMIT_RACE, str(out), after], capture_output=True,
                         text=True, timeout=60, env={**os.environ, "PYTHONPATH": _SRC})  # fmt: skip
    assert out.read_text() == "new"
    if after == "done":
        assert run.returncode == 0 and "they are written" in run.stderr, run.stderr
    else:
        assert run.returncode == 1, run.stderr
        assert "outputs it had put in place before are kept" in run.stderr
        assert "no output was changed" not in run.stderr
