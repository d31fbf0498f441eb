"""Draw state from flags (issue 25, item 7): --depth-test, --depth-write, --blend,
--point-size and gl_PointSize, --patch-order, patch meshes without tessellation, quad-faced
.obj files; each checked against what GL's rules give for the same numbers."""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path

import numpy as np
import pytest

from glslkit.cli import main

# Two full-screen layers, one per instance, drawn in instance order: 0 is near and green,
# 1 is far and red
LAYERS = """-- Vertex
#version 330 core
layout(location = 0) in vec3 position;
flat out int layer;
void main() {
    layer = gl_InstanceID;
    gl_Position = vec4(position.xy, gl_InstanceID == 0 ? -0.5 : 0.5, 1.0);
}
-- Fragment
#version 330 core
flat in int layer;
out vec4 color;
void main() { color = layer == 0 ? vec4(0.0, 1.0, 0.0, 1.0) : vec4(1.0, 0.0, 0.0, 1.0); }
"""
GREEN, RED, BLUE = (0, 1, 0), (1, 0, 0), (0, 0, 1)


def _color(tmp: Path, fx: str, *flags: str, name: str = "color", size: str = "4") -> np.ndarray:
    out = tmp / "c.npy"
    code = main(
        ["render", fx, "--size", size, "-o", str(tmp / "o.png"), "--out", f"{name}={out}", *flags]
    )
    assert code == 0
    return np.load(out)


def _layers(tmp: Path) -> str:
    p = tmp / "layers.glsl"
    p.write_text(LAYERS)
    return str(p)


@pytest.mark.parametrize(
    ("flags", "expect"),
    [
        ((), GREEN),  # less: the near layer, drawn first, keeps its pixels
        (("--depth-test", "always"), RED),  # every fragment passes: the last drawn
        (("--depth-test", "off"), RED),
        (("--depth-test", "greater"), BLUE),  # nothing is farther than the cleared 1.0
        (("--depth-test", "lequal", "--depth-write", "off"), RED),  # depth stays 1.0: both pass
    ],
)
def test_depth_test_and_depth_write(tmp_path, flags, expect):
    got = _color(tmp_path, _layers(tmp_path), "--mesh", "fullscreen", "--instances", "2",
                 "--background", "0,0,1", *flags)  # fmt: skip
    np.testing.assert_allclose(got[..., :3], np.broadcast_to(expect, got[..., :3].shape))


FLAT = """-- Vertex
#version 330 core
layout(location = 0) in vec3 position;
void main() { gl_Position = vec4(position, 1.0); }
-- Fragment
#version 330 core
uniform vec4 paint;
out vec4 color;
void main() { color = paint; }
"""


@pytest.mark.parametrize(
    ("mode", "paint", "background"),
    [
        ("add", (0.5, 0.25, 0.0, 1.0), (0.25, 0.25, 0.25)),
        ("alpha", (1.0, 0.0, 0.0, 0.25), (0.0, 0.0, 1.0)),
        ("premultiplied", (0.25, 0.0, 0.0, 0.25), (0.0, 0.0, 1.0)),
        ("multiply", (0.5, 0.5, 1.0, 1.0), (0.5, 1.0, 0.25)),
    ],  # fmt: skip
)
def test_blend_modes_match_their_equations(tmp_path, mode, paint, background):
    fx = tmp_path / "flat.glsl"
    fx.write_text(FLAT)
    src, dst = np.array(paint), np.array(background)
    want = {
        "add": src[:3] + dst,
        "alpha": src[:3] * src[3] + dst * (1 - src[3]),
        "premultiplied": src[:3] + dst * (1 - src[3]),
        "multiply": src[:3] * dst,
    }[mode]
    got = _color(tmp_path, str(fx), "--mesh", "fullscreen", "--blend", mode, "--set",
                 "paint=" + ",".join(map(str, paint)), "--background", ",".join(map(str, background)))  # fmt: skip
    np.testing.assert_allclose(got[..., :3], np.broadcast_to(want, got[..., :3].shape), atol=1e-6)


POINT = """-- Vertex
#version 330 core
layout(location = 0) in vec3 position;
void main() {
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);  // every vertex at the centre
#ifdef SIZED
    gl_PointSize = 6.0;
#endif
}
-- Fragment
#version 330 core
out vec4 color;
void main() { color = vec4(1.0); }
"""


@pytest.mark.parametrize(("flags", "side"), [(("--point-size", "2"), 2), (("--point-size", "4"), 4),
                                             (("-D", "SIZED", "--point-size", "2"), 6)])  # fmt: skip
def test_point_size_from_the_flag_and_from_gl_point_size(tmp_path, flags, side):
    fx = tmp_path / "point.glsl"
    fx.write_text(POINT)
    got = _color(
        tmp_path, str(fx), "--mesh", "fullscreen", "--mode", "points", "--size", "16", *flags
    )
    # a point of even size s at the centre (8, 8) of a 16x16 target covers the pixels whose
    # centres lie in [8 - s/2, 8 + s/2]: an s x s square, no centre on its edge
    want = np.zeros((16, 16), bool)
    want[8 - side // 2 : 8 + side // 2, 8 - side // 2 : 8 + side // 2] = True
    np.testing.assert_array_equal(got[..., 0] > 0.5, want)


ROWS_TES = """-- Vertex
#version 400 core
layout(location = 0) in vec3 position;
void main() { gl_Position = vec4(position, 1.0); }
-- TessControl
#version 400 core
layout(vertices = 4) out;
void main() {
    gl_out[gl_InvocationID].gl_Position = gl_in[gl_InvocationID].gl_Position;
    gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = gl_TessLevelOuter[3] = 4.0;
    gl_TessLevelInner[0] = gl_TessLevelInner[1] = 4.0;
}
-- TessEval
#version 400 core
layout(quads) in;
void main() {  // the control points read row by row: p00 p10 p01 p11
    vec4 bottom = mix(gl_in[0].gl_Position, gl_in[1].gl_Position, gl_TessCoord.x);
    vec4 top = mix(gl_in[2].gl_Position, gl_in[3].gl_Position, gl_TessCoord.x);
    gl_Position = mix(bottom, top, gl_TessCoord.y);
}
-- Fragment
#version 400 core
out vec4 color;
void main() { color = vec4(1.0); }
"""


def test_patch_order_rows_untwists_a_row_major_tes(tmp_path, capsys):
    fx = tmp_path / "rows.glsl"
    fx.write_text(ROWS_TES)
    # the quad's corners span clip space: read in the right order, it covers every pixel
    twisted = _color(tmp_path, str(fx), "--mesh", "quad", "--size", "32")[..., 0] > 0.5
    right = _color(tmp_path, str(fx), "--mesh", "quad", "--size", "32", "--patch-order", "rows")
    assert (right[..., 0] > 0.5).all()
    assert twisted.mean() < 0.75  # a bow tie
    same = _color(tmp_path, str(fx), "--mesh", "quad", "--size", "32", "--patch-order", "0,1,3,2")
    np.testing.assert_array_equal(same, right)
    assert main(["render", str(fx), "--mesh", "quad", "--patch-order", "0,1,1,2", "-o",
                 str(tmp_path / "x.png")]) == 1  # fmt: skip
    assert "not a permutation of 0..3" in capsys.readouterr().err
    assert main(["render", str(fx), "--mesh", "cube", "--patch-order", "rows", "-o",
                 str(tmp_path / "x.png")]) == 1  # fmt: skip
    assert "not patches" in capsys.readouterr().err


def test_a_quad_patch_without_tessellation_is_two_triangles_and_a_teapot_an_error(tmp_path, capsys):
    fx = tmp_path / "flat.glsl"
    fx.write_text(FLAT)
    got = _color(tmp_path, str(fx), "--mesh", "quad", "--set", "paint=1,1,1,1", "--size", "16")
    assert (got[..., 0] == 1).all()  # the quad spans clip space: all of it, not 4 points
    assert "drawing each quad as two triangles" in capsys.readouterr().err
    out = tmp_path / "teapot.png"
    assert main(["render", str(fx), "--mesh", "teapot", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "16 control points" in err and "sphere, cube, plane" in err and not out.exists()
    assert main(["render", str(fx), "--mesh", "teapot", "--mode", "points", "--set", "paint=1,1,1,1",
                 "-o", str(out)]) == 0  # fmt: skip


def test_a_quad_faced_obj_keeps_its_texcoords(tmp_path):
    obj = tmp_path / "q.obj"
    obj.write_text(
        "# one quad\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"
    )
    fx = tmp_path / "uv.glsl"
    fx.write_text(
        "-- Vertex\n#version 330 core\nlayout(location = 0) in vec3 position;\n"
        "layout(location = 2) in vec2 texcoord;\nout vec2 uv;\n"
        "void main() { uv = texcoord; gl_Position = vec4(position, 1.0); }\n"
        "-- Fragment\n#version 330 core\nin vec2 uv;\nout vec4 color;\n"
        "void main() { color = vec4(uv, 0.0, 1.0); }\n"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy warnings from reading it
        got = _color(tmp_path, str(fx), "--mesh", str(obj), "--size", "8")
    centres = (np.arange(8) + 0.5) / 8
    np.testing.assert_allclose(got[:, :, 0], np.tile(centres, (8, 1)), atol=1e-5)  # GL order
    np.testing.assert_allclose(got[:, :, 1], np.tile(centres[:, None], (1, 8)), atol=1e-5)


@pytest.mark.parametrize(
    "record",
    ["f 1/1 2/2 9/3", "f 1 2", "v 1 2", "f 1/x/1 2 3", "f 0 1 2"],
)
def test_a_broken_obj_names_its_line(tmp_path, capsys, record):
    obj = tmp_path / "bad.obj"
    obj.write_text(f"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n{record}\n")
    fx = tmp_path / "flat.glsl"
    fx.write_text(FLAT)
    assert main(["render", str(fx), "--mesh", str(obj), "-o", str(tmp_path / "o.png")]) == 1
    assert f"{obj}:7:" in capsys.readouterr().err


def test_pipeline_passes_take_the_same_draw_state(tmp_path):
    (tmp_path / "flat.glsl").write_text(FLAT)
    (tmp_path / "p.toml").write_text(
        '[[pass]]\nname = "paint"\neffect = "flat.glsl"\nmesh = "quad"\nblend = "multiply"\n'
        'depth_test = "always"\ndepth_write = false\nclear = [0.5, 1.0, 0.25, 1.0]\n'
        "uniforms = { paint = [0.5, 0.5, 1.0, 1.0] }\n"
    )
    out = tmp_path / "o.npy"
    assert main(["render", str(tmp_path / "p.toml"), "--size", "4", "-o", str(out)]) == 0
    got = np.load(out)
    np.testing.assert_allclose(
        got[..., :3], np.broadcast_to([0.25, 0.5, 0.25], (4, 4, 3)), atol=1e-6
    )
    (tmp_path / "p.toml").write_text(
        '[[pass]]\nname = "paint"\neffect = "flat.glsl"\ndepth_test = "sometimes"\n'
    )
    assert main(["render", str(tmp_path / "p.toml"), "-o", str(out)]) == 1


COLOUR = ("#version 330 core\n-- Vertex\nin vec3 in_Position;\n"
          "void main() { gl_Position = vec4(in_Position, 1.0); }\n"
          "-- Fragment\nuniform vec4 colour;\nout vec4 c;\nvoid main() { c = colour; }\n")  # fmt: skip


class _Interrupted:
    """A real framebuffer whose use() is interrupted (Ctrl-C, a test's timeout), after GL has
    bound it or before."""

    def __init__(self, real, *, bound: bool):
        self.real, self.bound = real, bound

    def use(self) -> None:
        if self.bound:
            self.real.use()
        raise KeyboardInterrupt

    def __getattr__(self, name: str):
        return getattr(self.real, name)


@contextlib.contextmanager
def _interrupted(owner, attr: str, *, bound: bool):
    """owner.attr (a framebuffer) interrupted inside the block's draw, then put back."""
    real = getattr(owner, attr)
    setattr(owner, attr, _Interrupted(real, bound=bound))
    try:
        with pytest.raises(KeyboardInterrupt):
            yield
    finally:
        setattr(owner, attr, real)


def test_an_interrupt_inside_a_state_change_leaves_the_shadow_unsure(gpu):
    """Ctrl-C (or a test's timeout) can land between GL binding a framebuffer and the shadow
    recording it; the next draw must still go to its own target, not to the one GL has bound."""
    with gpu.effect(source=COLOUR) as fx, gpu.target((4, 4)) as a, gpu.target((4, 4)) as b:
        fx["colour"] = (0.0, 1.0, 0.0, 1.0)
        b.fullscreen(fx)  # the shadow: b is bound
        with _interrupted(a, "fbo", bound=True):
            a.fullscreen(fx)
        a.clear((0.0, 0.0, 0.0, 1.0))
        b.clear((0.0, 0.0, 0.0, 1.0))
        fx["colour"] = (1.0, 0.0, 0.0, 1.0)
        b.fullscreen(fx)
        assert tuple(b.read()[0, 0]) == (255, 0, 0, 255)
        assert tuple(a.read()[0, 0]) == (0, 0, 0, 255)


def test_an_interrupt_before_the_bind_keeps_a_plan_off_its_fast_path(gpu):
    """The plan that last set the state redraws without a state check (its fast path); an
    interrupt inside its state change must take that away, or its next draw lands in the
    target GL still has bound."""
    with gpu.effect(source=COLOUR) as fx, gpu.target((4, 4)) as a, gpu.target((4, 4)) as b:
        fx["colour"] = (0.0, 1.0, 0.0, 1.0)
        a.fullscreen(fx)
        a.fullscreen(fx)
        b.fullscreen(fx)  # GL has b bound now
        plan = next(p for p in gpu._plans.values() if p.target is a)
        with _interrupted(plan, "_fbo", bound=False):
            a.fullscreen(fx)
        fx["colour"] = (1.0, 0.0, 0.0, 1.0)
        a.fullscreen(fx)
        assert tuple(a.read()[0, 0]) == (255, 0, 0, 255)
        assert tuple(b.read()[0, 0]) == (0, 255, 0, 255)
