"""Frames and sweeps on several contexts (glslkit.batch, render --workers/--sweep/--cluster)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

import glslkit as gk
from glslkit.cli import main
from glslkit.demos._common import shader_path

ICO = str(shader_path("icosphere.glsl"))
SPIN = """
-- Vertex
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform float time;
in vec3 in_Position;
void main() {
    float a = time * 2.0;
    mat3 r = mat3(cos(a), 0.0, sin(a), 0.0, 1.0, 0.0, -sin(a), 0.0, cos(a));
    gl_Position = projMatrix * modelviewMatrix * vec4(r * in_Position, 1.0);
}
-- Fragment
uniform int level = 1;
out vec4 c;
void main() { c = vec4(vec3(float(level) / 4.0), 1.0) + vec4(gl_FragCoord.xy / 256.0, 0.0, 0.0); }
"""


def test_workers_give_the_serial_frames_byte_for_byte(gpu, tmp_path):
    fx = tmp_path / "spin.glsl"
    fx.write_text(SPIN)
    args = ["render", str(fx), "--mesh", "cube", "--frames", "12", "--size", "48"]
    assert main([*args, "-o", str(tmp_path / "serial.gif")]) == 0
    assert main([*args, "--workers", "2", "-o", str(tmp_path / "two.gif")]) == 0
    assert (tmp_path / "serial.gif").read_bytes() == (tmp_path / "two.gif").read_bytes()
    frames = gk.batch.render_frames(fx, 12, workers=2, mesh="cube", size=48)
    with Image.open(tmp_path / "serial.gif") as gif:
        assert gif.n_frames == 12
    assert len({f.tobytes() for f in frames}) == 12  # the cube turns: every frame differs
    serial = gk.batch.render_frames(fx, 12, mesh="cube", size=48)
    assert all((a == b).all() for a, b in zip(frames, serial, strict=True))


def test_sweep_writes_points_index_and_sheet(gpu, tmp_path, capsys):
    out = tmp_path / "sweep.png"
    assert main(["render", ICO, "--sweep", "innerTess=1..2", "--sweep", "outerTess=1,2,4", "--size", "40",
                 "--workers", "2", "-o", str(out)]) == 0  # fmt: skip
    index = json.loads((tmp_path / "sweep.json").read_text())
    points = index["points"]
    assert len(points) == 6
    for p in points:
        f = tmp_path / p["file"]
        assert f.exists() and f"innerTess={p['values']['innerTess']}" in f.name
        with gpu.effect(ICO) as fx, gpu.target((40, 40)) as t:  # each point as a plain draw
            stats = t.draw(fx, gk.meshes.icosahedron(), uniforms=p["values"], stats=True)
            ref = t.picture()
        assert stats.primitives == p["primitives"]
        assert (np.asarray(Image.open(f).convert("RGBA"))[..., :3] == ref[..., :3]).all()
    sheet = np.asarray(Image.open(out))
    assert sheet.shape[0] > 80 and sheet.shape[1] > 80
    assert "6 points in" in capsys.readouterr().out


def test_a_failing_point_is_reported_and_the_rest_finish(gpu, tmp_path, capsys):
    fx = tmp_path / "spin.glsl"
    fx.write_text(SPIN)
    out = tmp_path / "levels.png"
    assert (
        main(
            [
                "render",
                str(fx),
                "--mesh",
                "cube",
                "--sweep",
                "level=1,2.5,3",
                "--size",
                "32",
                "-o",
                str(out),
            ]
        )
        == 1
    )
    err = capsys.readouterr().err
    assert "point level=2.5:" in err and "non-integer" in err
    points = json.loads((tmp_path / "levels.json").read_text())["points"]
    assert [p["file"] is not None for p in points] == [True, False, True]
    assert (tmp_path / "levels.level=3.png").exists() and out.exists()


def test_sweep_list_file(gpu, tmp_path):
    (tmp_path / "points.csv").write_text("innerTess,outerTess\n1,1\n3,2\n")
    out = tmp_path / "listed.png"
    assert (
        main(
            [
                "render",
                ICO,
                "--sweep-list",
                str(tmp_path / "points.csv"),
                "--size",
                "32",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    points = json.loads((tmp_path / "listed.json").read_text())["points"]
    assert [p["values"] for p in points] == [
        {"innerTess": 1, "outerTess": 1},
        {"innerTess": 3, "outerTess": 2},
    ]
    results = gk.batch.render_sweep(ICO, {"innerTess": [2]}, points=[{"outerTess": 3}], size=32,
                                    errors="keep")  # fmt: skip
    assert [r.values for r in results] == [{"innerTess": 2}, {"outerTess": 3}]
    assert all(r.image is None and "not set" in r.error for r in results)  # the other level unset


def test_a_sweep_whose_points_fail_raises_with_the_reason(gpu):
    with pytest.raises(gk.InputError) as err:
        gk.batch.render_sweep(ICO, {"innerTess": [1, 2, 4]}, size=16)  # outerTess never set
    text = str(err.value)
    assert "innerTess=1" in text and "3 of 3 failed" in text and "outerTess" in text
    good = gk.batch.render_sweep(ICO, {"innerTess": [1, 4]}, size=16, set={"outerTess": 2})
    assert all(r.error is None and r.image is not None for r in good)
    assert good[1].primitives > good[0].primitives > 0  # a finer inner level, more triangles


def test_batch_usage_errors(gpu, tmp_path):
    assert main(["render", ICO, "--workers", "2", "-o", str(tmp_path / "x.png")]) == 2  # one frame
    assert (
        main(
            [
                "render",
                ICO,
                "--sweep",
                "innerTess=1..2",
                "--frames",
                "3",
                "-o",
                str(tmp_path / "x.gif"),
            ]
        )
        == 2
    )
    assert main(["render", ICO, "--sweep", "innerTess=1..2", "-o", str(tmp_path / "x.gif")]) == 2
    assert main(["render", ICO, "--sweep", "innerTess=2..1", "-o", str(tmp_path / "x.png")]) == 2
    with pytest.raises(gk.UsageError, match="no render option 'colour'"):
        gk.batch.render_frames(ICO, 2, colour=1)


@pytest.mark.slow
def test_frames_on_a_local_ray_cluster(gpu, tmp_path):
    pytest.importorskip(
        "ray", reason="Ray is not installed (pip install 'glslkit[cluster]'; make test installs it)"
    )
    (tmp_path / "lib.glsl").write_text("float spin(float t) { return t * 2.0; }\n")
    fx = tmp_path / "spin.glsl"
    fx.write_text(
        SPIN.replace("-- Vertex\n", '#include "lib.glsl"\n-- Vertex\n', 1).replace(
            "time * 2.0", "spin(time)"
        )
    )
    args = ["render", str(fx), "--mesh", "cube", "--frames", "6", "--size", "32"]
    assert main([*args, "-o", str(tmp_path / "serial.gif")]) == 0
    assert (
        main([*args, "--cluster", "local", "-o", str(tmp_path / "ray.gif")]) == 0
    )  # files travel with the tasks
    assert (tmp_path / "serial.gif").read_bytes() == (tmp_path / "ray.gif").read_bytes()


def _die_once(marker: str) -> int:
    """Killed by SIGKILL the first time (no marker yet), 42 the second."""
    import os
    import pathlib
    import signal

    if not pathlib.Path(marker).exists():
        pathlib.Path(marker).write_text("died")
        os.kill(os.getpid(), signal.SIGKILL)
    return 42


def _die_always(_: object) -> int:
    import os
    import signal

    os.kill(os.getpid(), signal.SIGKILL)
    return 0


def _children(pid: int) -> list[int]:
    import os

    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and fields[0] != "Z":
                out.append(int(entry))
    return out


@pytest.mark.slow
def test_a_worker_that_dies_is_replaced_and_its_share_tried_once_more(tmp_path, monkeypatch):
    import os
    from pathlib import Path

    from glslkit.worker import Pool, WorkerDied

    root = str(Path(__file__).resolve().parents[1])  # the workers import this module by name
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]))
    before = set(_children(os.getpid()))
    with Pool(2) as pool:
        assert pool.map(_die_once, [str(tmp_path / "a"), str(tmp_path / "b")]) == [42, 42]
        lost = pool.map(_die_always, [1])
    assert (
        isinstance(lost[0], WorkerDied) and "signal 9" in str(lost[0]) and "2 times" in str(lost[0])
    )
    assert set(_children(os.getpid())) <= before  # every worker ended with the pool


@pytest.mark.slow
def test_batch_runs_from_a_script_without_the_main_guard(gpu, tmp_path):
    import subprocess
    import sys

    script = tmp_path / "noguard.py"
    script.write_text(
        "import glslkit as gk\n"
        f"frames = gk.batch.render_frames({str(ICO)!r}, 3, workers=2, size=16,"
        " set={'innerTess': 2, 'outerTess': 2})\n"
        "print(len(frames), frames[0].shape)\n"
    )
    for run in ([sys.executable, str(script)], [sys.executable, "-"]):
        r = subprocess.run(run, input=script.read_text() if run[-1] == "-" else None,
                           capture_output=True, text=True, timeout=120)  # fmt: skip
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip() == "3 (16, 16, 4)"
