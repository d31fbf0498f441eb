"""Pipeline files against their schema: every key applied or refused with file:line, uniform
typos caught as they are for one effect, paths kept inside the file's folders."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glslkit.cli import main

EFFECT = """uniform float gain = 1.0;
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position, 1.0); }
-- Fragment
out vec4 color;
void main() { color = vec4(gain, 0.0, 0.0, 1.0); }
-- Fragment.Green
out vec4 color;
void main() { color = vec4(0.0, gain, 0.0, 1.0); }
"""


def _write(tmp: Path, body: str, name: str = "p.toml") -> Path:
    (tmp / "fx.glsl").write_text(EFFECT)
    p = tmp / name
    p.write_text(body)
    return p


def _render(capsys, toml: Path, *extra: str) -> tuple[int, str, Path]:
    out = toml.with_suffix(".png")
    code = main(["render", str(toml), "--size", "8", "-o", str(out), *extra])
    return code, capsys.readouterr().err, out


def _pixel(path: Path) -> tuple[int, ...]:
    return tuple(np.asarray(Image.open(path))[4, 4][:3])


PASS = '[[pass]]\nname = "a"\neffect = "fx.glsl"\n'


def test_render_keys_a_pass_takes_are_applied(gpu, tmp_path, capsys):
    code, err, out = _render(
        capsys, _write(tmp_path, PASS + 'section = { Fragment = "Fragment.Green" }\n')
    )
    assert code == 0, err
    assert _pixel(out)[:2] == (0, 255)  # the Green section, not the plain one
    code, err, out = _render(capsys, _write(tmp_path, PASS + "effect2 = 1\n"))
    assert code == 1 and "unknown key 'effect2'" in err and "did you mean 'effect'" in err
    assert "p.toml:4" in err


def test_set_overrides_the_file_and_a_uniform_nobody_has_is_refused(gpu, tmp_path, capsys):
    toml = _write(tmp_path, PASS + "uniforms = { gain = 0.6 }\n")
    code, err, out = _render(capsys, toml)
    assert code == 0 and _pixel(out)[0] == 153
    code, err, out = _render(capsys, toml, "--set", "gain=1.0")
    assert code == 0 and _pixel(out)[0] == 255  # the command line wins over the file
    code, err, _ = _render(capsys, toml, "--set", "gian=1.0")
    assert code == 1 and "--set gian" in err and "did you mean 'gain'" in err
    code, err, _ = _render(capsys, _write(tmp_path, PASS + "uniforms = { gian = 0.5 }\n"))
    assert (
        code == 1
        and "p.toml:4" in err
        and "no uniform 'gian'" in err
        and "did you mean 'gain'" in err
    )
    code, err, _ = _render(capsys, _write(tmp_path, "[uniforms]\ngian = 0.5\n" + PASS))
    assert code == 1 and "p.toml:2" in err and "[uniforms] 'gian'" in err


@pytest.mark.parametrize(
    ("body", "words"),
    [
        (PASS + 'cull = "false"\n', ['cull = \'false\'', "true or false"]),
        (PASS + "size = [8, 8]\n", None),
        (PASS + "mesh = 5\n", ["mesh = 5", "a string"]),
        (PASS + 'clear = ["a", 0, 0]\n', ["clear", "numbers"]),
        ("[camera]\norbit = \"x\"\n" + PASS, ["orbit", "list of 2 numbers"]),
        ("[camera]\nframe = \"big\"\n" + PASS, ["frame", "finite number"]),
        ("[camera]\norbitt = [1, 2]\n" + PASS, ["unknown key 'orbitt'", "did you mean 'orbit'"]),
        ("camera = 5\n" + PASS, ["camera = 5", "table"]),
        (PASS + "uniforms = 5\n", ["uniforms = 5", "table"]),
        ('include_path = [1]\n' + PASS, ["include_path", "list of strings"]),
        ('include_path = "inc"\n' + PASS, ["include_path", "list of strings"]),
        ("output = 5\n" + PASS, ["output = 5", "a string"]),
        ('output = "ghost"\n' + PASS, ["no pass 'ghost'"]),
        (PASS + 'inputs = { tex = "noise:100000x100000" }\n', ["noise tile", "4096"]),
        (PASS + 'blend = "mix"\n', ["blend", "add, alpha, premultiplied"]),
        (PASS + 'mode = "trangles"\n', ["mode", "did you mean 'triangles'"]),
        (PASS.replace('effect = "fx.glsl"', 'effect = "/etc/passwd"'), ["absolute path"]),
        (PASS.replace('effect = "fx.glsl"', 'effect = "../../../../etc/passwd"'), ["leaves the pipeline's folder"]),
    ],
)  # fmt: skip
def test_every_documented_key_is_checked(gpu, tmp_path, capsys, body, words):
    code, err, out = _render(capsys, _write(tmp_path, body))
    if words is None:
        assert code == 0, err
        return
    assert code == 1, err
    assert "Traceback" not in err and "root:x" not in err
    assert "p.toml:" in err, err
    for w in words:
        assert w in err, err
    assert not out.exists()


def test_show_of_an_output_nobody_writes_is_refused(gpu, tmp_path, capsys):
    code, err, _ = _render(capsys, _write(tmp_path, PASS), "--show", "ghost")
    assert code == 1 and "no pass 'ghost'" in err and "Traceback" not in err


def test_effects_from_include_path_folders(gpu, tmp_path, capsys):
    shaders = tmp_path / "shaders"
    shaders.mkdir()
    (shaders / "fx.glsl").write_text(EFFECT)
    toml = tmp_path / "q.toml"
    toml.write_text('include_path = ["shaders"]\n' + PASS + "uniforms = { gain = 1.0 }\n")
    code, err, out = _render(capsys, toml)
    assert code == 0, err
    assert _pixel(out)[0] == 255
