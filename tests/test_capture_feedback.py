"""Capture without gl_Position (issue 25, item 4): a vertex or geometry shader that writes only
its own outputs (a particle step) is captured, its inputs from --attr arrays, its uniforms
checked against the program that runs; values checked against numpy."""

from __future__ import annotations

import numpy as np
import pytest

from glslkit.cli import main

STEP = """#version 330
in vec2 in_pos;
in vec2 in_vel;
out vec2 out_pos;
out vec2 out_vel;
uniform float dt;
uniform vec2 gravity;
void main() {
    out_vel = in_vel + gravity * dt;
    out_pos = in_pos + out_vel * dt;
}
"""


def _particles(tmp, n=64):
    rng = np.random.default_rng(7)
    pos = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
    vel = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
    np.save(tmp / "pos.npy", pos)
    np.save(tmp / "vel.npy", vel)
    return pos, vel


def test_a_particle_step_is_captured_from_attribute_arrays(tmp_path, capsys):
    pos, vel = _particles(tmp_path)
    fx = tmp_path / "step.vert"
    fx.write_text(STEP)
    out = tmp_path / "step.npz"
    assert main(["capture", str(fx), "--set", "dt=0.25", "--set", "gravity=0,-9.8",
                 "--attr", f"in_pos={tmp_path / 'pos.npy'}", "--attr", f"in_vel={tmp_path / 'vel.npy'}",
                 "-o", str(out)]) == 0  # fmt: skip
    captured = capsys.readouterr()
    assert "inactive" not in captured.err  # dt and gravity are live in the feedback program
    assert "64 points" in captured.out
    got = np.load(out)
    want_vel = vel + np.array([0, -9.8], np.float32) * np.float32(0.25)
    np.testing.assert_allclose(got["out_vel"], want_vel, rtol=1e-6)
    np.testing.assert_allclose(
        got["out_pos"], pos + want_vel * np.float32(0.25), rtol=1e-6, atol=1e-6
    )
    assert "gl_Position" not in got.files
    # a typo is still an error, against the program that runs
    assert main(["capture", str(fx), "--set", "dtt=0.25", "--attr", f"in_pos={tmp_path / 'pos.npy'}",
                 "--attr", f"in_vel={tmp_path / 'vel.npy'}", "-o", str(out)]) == 1  # fmt: skip
    assert "did you mean 'dt'" in capsys.readouterr().err


def test_a_mesh_file_from_a_vec2_position_output(tmp_path):
    pos, vel = _particles(tmp_path, 5)
    fx = tmp_path / "step.vert"
    fx.write_text(STEP)
    out = tmp_path / "step.ply"
    assert main(["capture", str(fx), "--set", "dt=0", "--set", "gravity=0,0",
                 "--attr", f"in_pos={tmp_path / 'pos.npy'}", "--attr", f"in_vel={tmp_path / 'vel.npy'}",
                 "--varying", "out_pos", "-o", str(out)]) == 0  # fmt: skip
    text = out.read_bytes().split(b"end_header\n", 1)
    assert b"element vertex 5" in text[0]


def test_a_geometry_shader_that_emits_only_its_own_outputs(tmp_path):
    pos, vel = _particles(tmp_path, 16)
    fx = tmp_path / "split.glsl"
    fx.write_text(
        "-- Vertex\n#version 330\nin vec2 in_pos;\nin vec2 in_vel;\nout vec2 p;\nout vec2 v;\n"
        "void main() { p = in_pos; v = in_vel; }\n"
        "-- Geometry\n#version 330\nlayout(points) in;\nlayout(points, max_vertices = 2) out;\n"
        "in vec2 p[];\nin vec2 v[];\nout vec2 child;\n"
        "void main() { child = p[0] + v[0]; EmitVertex(); child = p[0] - v[0]; EmitVertex(); }\n"
    )
    out = tmp_path / "split.npz"
    assert main(["capture", str(fx), "--attr", f"in_pos={tmp_path / 'pos.npy'}",
                 "--attr", f"in_vel={tmp_path / 'vel.npy'}", "-o", str(out)]) == 0  # fmt: skip
    got = np.load(out)["child"]
    want = np.stack([pos + vel, pos - vel], axis=1).reshape(-1, 2)
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6)


def test_attribute_arrays_of_different_lengths_are_an_error(tmp_path, capsys):
    np.save(tmp_path / "a.npy", np.zeros((4, 2), np.float32))
    np.save(tmp_path / "b.npy", np.zeros((5, 2), np.float32))
    fx = tmp_path / "step.vert"
    fx.write_text(STEP)
    assert main(["capture", str(fx), "--attr", f"in_pos={tmp_path / 'a.npy'}",
                 "--attr", f"in_vel={tmp_path / 'b.npy'}", "-o", str(tmp_path / "o.npz")]) == 1  # fmt: skip
    assert "in_pos (4 rows), in_vel (5 rows)" in capsys.readouterr().err


@pytest.mark.parametrize("varying", ["gl_Position", "nope"])
def test_an_unknown_varying_names_the_outputs(tmp_path, capsys, varying):
    _particles(tmp_path, 4)
    fx = tmp_path / "step.vert"
    fx.write_text(STEP)
    assert main(["capture", str(fx), "--attr", f"in_pos={tmp_path / 'pos.npy'}",
                 "--attr", f"in_vel={tmp_path / 'vel.npy'}", "--varying", varying,
                 "-o", str(tmp_path / "o.npz")]) == 1  # fmt: skip
    assert "outputs: out_pos, out_vel" in capsys.readouterr().err
