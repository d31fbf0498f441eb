"""glslang beside the driver (check --reference) and SPIR-V (compile --spirv)."""

from __future__ import annotations

import re
import shutil

import pytest

from glslkit.cli import main

pytestmark = pytest.mark.skipif(
    shutil.which("glslangValidator") is None,
    reason="glslangValidator is not installed (apt-get install glslang-tools; make test installs it as root)",
)

# GLSL 4.00 has no early_fragment_tests: it came with GLSL 4.20 (and GL_ARB_shader_image_load_store).
# Mesa takes the layout anyway; the spec, and glslang, do not.
EARLY = "#version 400 core\nlayout(early_fragment_tests) in;\nout vec4 colour;\nvoid main() { colour = vec4(1.0); }\n"
# Legal GLSL, but 100,000 vec4 uniforms are far past any driver's MAX_FRAGMENT_UNIFORM_COMPONENTS
BIG = ("#version 400 core\nuniform vec4 big[100000];\nuniform int i;\nout vec4 colour;\n"
       "void main() { colour = big[i]; }\n")  # fmt: skip


def test_driver_accepts_what_the_spec_forbids(gpu, tmp_path, capsys):
    f = tmp_path / "early.frag"
    f.write_text(EARLY)
    assert main(["check", str(f)]) == 0  # the driver alone is happy
    capsys.readouterr()
    assert main(["check", "--reference", str(f)]) == 1
    err = capsys.readouterr().err
    assert "fragment shader: the driver accepts it, glslang rejects it" in err
    assert f"{f}:2:8: error: 'early_fragment_tests'" in err and "(glslang)" in err


def test_reference_accepts_what_the_driver_cannot_link(gpu, tmp_path, capsys):
    f = tmp_path / "big.frag"
    f.write_text(BIG)
    assert main(["check", "--reference", str(f)]) == 1
    err = capsys.readouterr().err
    assert "link: glslang links the stages, the driver does not (a driver limit" in err


def test_agreement_on_the_icosphere(gpu, capsys):
    from glslkit.demos._common import shader_path

    assert main(["check", "--reference", str(shader_path("icosphere.glsl"))]) == 0
    assert "agree" in capsys.readouterr().out


def test_both_reject_with_mapped_lines(gpu, tmp_path, capsys):
    (tmp_path / "lib.glsl").write_text("// a helper\nfloat helper() { return undefinedName; }\n")
    f = tmp_path / "uses.frag"
    f.write_text(
        '#version 400 core\n#include "lib.glsl"\nout vec4 c;\nvoid main() { c = vec4(helper()); }\n'
    )
    assert main(["check", "--reference", str(f)]) == 1
    err = capsys.readouterr().err
    # Mesa: "`undefinedName' undeclared"; NVIDIA: "undefined variable \"undefinedName\" (C1503)"
    assert "both reject it" in err, err
    assert re.search(r"lib\.glsl:2:25: error: .*undefinedName", err), err


def test_spirv_per_stage(gpu, tmp_path, capsys):
    f = tmp_path / "scale.comp"
    f.write_text("#version 430\nlayout(local_size_x = 64) in;\n"
                 "layout(std430, binding = 0) buffer Data { float v[]; };\n"
                 "void main() { v[gl_GlobalInvocationID.x] *= 2.0; }\n")  # fmt: skip
    out = tmp_path / "spv"
    assert main(["compile", str(f), "--spirv", str(out)]) == 0
    spv = out / "scale.comp.spv"
    assert spv.read_bytes()[:4] == bytes.fromhex("03022307")  # SPIR-V's magic, little-endian
    assert main(["compile", str(f), "--spirv", str(out), "--vulkan"]) == 0
    g = tmp_path / "loose.comp"
    g.write_text("#version 430\nlayout(local_size_x = 1) in;\nuniform float k;\n"
                 "layout(std430) buffer D { float v[]; };\nvoid main() { v[0] = k; }\n")  # fmt: skip
    capsys.readouterr()
    assert main(["compile", str(g), "--spirv", str(out)]) == 1
    err = capsys.readouterr().err
    assert (
        f"{g}:3:15: error:" in err and "--auto-map" in err
    )  # the column of the name glslang quotes
    assert main(["compile", str(g), "--spirv", str(out), "--auto-map"]) == 0


def test_missing_glslang_exits_3(gpu, tmp_path, monkeypatch, capsys):
    f = tmp_path / "early.frag"
    f.write_text(EARLY)
    monkeypatch.setenv("PATH", str(tmp_path))  # nothing to find there
    assert main(["check", "--reference", str(f)]) == 3
    assert "glslang-tools" in capsys.readouterr().err
