"""Render targets: MRT by name and by location, readback of any attachment, errors by name."""

from __future__ import annotations

import numpy as np
import pytest

import glslkit as gk

MRT = """#version 430 core
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position.xy, 0.0, 1.0); }
-- Fragment
out vec4 albedo;
out vec4 normal;
out float depthish;
out uint id;
void main() {
    albedo = vec4(0.25, 0.5, 0.75, 1.0);
    normal = vec4(-0.5, 0.125, 2.5, 1.0);
    depthish = 1234.5;
    id = 77u;
}
"""


def test_four_attachments_of_different_formats_by_name(gpu):
    color = [("albedo", "rgba8"), ("normal", "rgba16f"), ("depthish", "r32f"), ("id", "r32ui")]
    with gpu.effect(source=MRT) as fx, gpu.target((5, 3), color=color) as t:
        t.clear((0, 0, 0, 0))
        t.draw(fx, gk.meshes.fullscreen())
        # GL converts f to unorm as f * 255 rounded to a neighbour: 0.5 may store as 127 or 128
        # (llvmpipe 128, NVIDIA 127), so each channel is within half a step of the exact value
        got = t.read(0)[1, 2].astype(np.float64)
        assert np.all(np.abs(got - np.array([0.25, 0.5, 0.75, 1.0]) * 255) <= 0.5), got
        np.testing.assert_array_equal(
            t.read(1)[0, 0], np.array([-0.5, 0.125, 2.5, 1.0], np.float16)
        )
        assert t.read(2)[2, 4, 0] == np.float32(1234.5)
        assert t.read(3).dtype == np.uint32 and t.read(3)[0, 0, 0] == 77


def test_swapping_the_name_mapping_swaps_the_outputs(gpu):
    a = [("albedo", "rgba16f"), ("normal", "rgba16f"), ("depthish", "r32f"), ("id", "r32ui")]
    b = [("normal", "rgba16f"), ("albedo", "rgba16f"), ("depthish", "r32f"), ("id", "r32ui")]
    with gpu.effect(source=MRT) as fx:
        outs = []
        for color in (a, b):
            with gpu.target((2, 2), color=color) as t:
                t.clear((0, 0, 0, 0))
                t.draw(fx, gk.meshes.fullscreen())
                outs.append((t.read(0)[0, 0].copy(), t.read(1)[0, 0].copy()))
    np.testing.assert_array_equal(outs[0][0], outs[1][1])
    np.testing.assert_array_equal(outs[0][1], outs[1][0])
    assert not np.array_equal(outs[0][0], outs[0][1])


def test_outputs_and_attachments_that_do_not_meet_are_named(gpu):
    with gpu.effect(source=MRT) as fx:
        with (
            gpu.target((2, 2), color=[("albedo", "rgba8"), ("normals", "rgba8")]) as t,
            pytest.raises(gk.InputError, match="'normals' has no fragment output.*albedo, normal"),
        ):
            t.draw(fx, gk.meshes.fullscreen())
        with (
            gpu.target((2, 2), color=["rgba8", "rgba8"]) as t,
            pytest.raises(gk.InputError, match="has no attachment"),
        ):
            t.draw(fx, gk.meshes.fullscreen())
    single = "-- Vertex\nin vec3 in_Position; void main() { gl_Position = vec4(in_Position, 1); }\n-- Fragment\nout vec4 c; void main() { c = vec4(1); }\n"
    with gpu.effect(source=single) as fx, gpu.target((2, 2), color=["rgba8", "r32f"]) as t:
        with pytest.raises(
            gk.InputError, match="attachment 1 \\(r32f\\) receives no fragment output"
        ):
            t.draw(fx, gk.meshes.fullscreen())


def test_explicit_locations_are_honoured(gpu):
    src = (
        "#version 430 core\n-- Vertex\nin vec3 in_Position; void main() { gl_Position = vec4(in_Position, 1); }\n"
        "-- Fragment\nlayout(location = 1) out vec4 first;\nlayout(location = 0) out vec4 second;\n"
        "void main() { first = vec4(1, 0, 0, 1); second = vec4(0, 1, 0, 1); }\n"
    )
    with gpu.effect(source=src) as fx, gpu.target((1, 1), color=["rgba8", "rgba8"]) as t:
        t.draw(fx, gk.meshes.fullscreen())
        assert t.read(0)[0, 0, 1] == 255 and t.read(1)[0, 0, 0] == 255
    with (
        gpu.effect(source=src) as fx,
        gpu.target((1, 1), color=[("first", "rgba8"), ("second", "rgba8")]) as t,
    ):
        with pytest.raises(gk.InputError, match="layout\\(location = 1\\)"):
            t.draw(fx, gk.meshes.fullscreen())


def test_odd_sized_rgb8_readback_is_exact(gpu):
    w, h = 37, 23
    src = (
        "#version 430 core\n-- Vertex\nin vec3 in_Position; void main() { gl_Position = vec4(in_Position, 1); }\n"
        "-- Fragment\nout vec4 c;\nvoid main() { ivec2 p = ivec2(gl_FragCoord.xy);"
        " c = vec4(float(p.x) / 255.0, float(p.y) / 255.0, float((p.x * 7 + p.y * 13) % 256) / 255.0, 1.0); }\n"
    )
    with gpu.effect(source=src) as fx, gpu.target((w, h), color=["rgb8"]) as t:
        t.draw(fx, gk.meshes.fullscreen())
        got = t.read()
    y, x = np.mgrid[0:h, 0:w]
    gy = y  # read() is in GL order: row 0 is y = 0
    want = np.stack([x, gy, (x * 7 + gy * 13) % 256], axis=-1).astype(np.uint8)
    assert got.shape == (h, w, 3)
    np.testing.assert_array_equal(got, want)


def test_depth_readback(gpu):
    src = "-- Vertex\nin vec3 in_Position; void main() { gl_Position = vec4(in_Position.xy, 0.5, 1); }\n-- Fragment\nout vec4 c; void main() { c = vec4(1); }\n"
    with gpu.effect(source=src) as fx, gpu.target((4, 4)) as t:
        t.clear()
        t.draw(fx, gk.meshes.fullscreen())
        np.testing.assert_allclose(t.read_depth(), 0.75, atol=1e-6)  # window z = (ndc + 1) / 2


def test_multisampling_resolves_on_read(gpu):
    src = (
        "#version 430 core\n-- Vertex\nin vec3 in_Position; void main() { gl_Position = vec4(in_Position.xy * 0.8, 0, 1); }\n"
        "-- Fragment\nout vec4 a; out vec4 b; void main() { a = vec4(1); b = vec4(0, 1, 0, 1); }\n"
    )
    tri = gk.meshes.make_mesh("tri", np.array([[-1.0, -1, 0], [1, -0.6, 0], [-0.2, 1, 0]]))
    images = {}
    for samples in (0, 4):
        with (
            gpu.effect(source=src) as fx,
            gpu.target((32, 32), color=[("a", "rgba8"), ("b", "rgba8")], samples=samples) as t,
        ):
            t.clear((0, 0, 0, 1))
            t.draw(fx, tri)
            images[samples] = (t.read(0), t.read(1))
    hard, soft = images[0][0][..., 0], images[4][0][..., 0]
    assert set(np.unique(hard)) <= {0, 255}
    partial = ((soft > 0) & (soft < 255)).sum()
    assert partial > 10  # edge pixels covered by some of the samples
    assert (
        abs(int(soft.astype(int).sum()) - int(hard.astype(int).sum()))
        < 0.05 * hard.astype(int).sum()
    )
    assert (
        images[4][1][..., 1].max() == 255 and images[4][1][..., 0].max() == 0
    )  # the second attachment resolves too


def test_integer_fragment_outputs_are_rendered_and_saved_as_integers(gpu, tmp_path, capsys):
    """From a newcomer pass: `out int cell` went into an rgba8 target (zeros) and an `out ivec2`
    into rgba32f (the integers' bits read as floats, 1.4e-43): integer outputs now get integer
    attachments of their width, and an attachment of the wrong kind is refused by name."""
    from PIL import Image

    from glslkit.cli import main

    one = tmp_path / "cell.frag"
    one.write_text("#version 330 core\nout int cell;\n"
                   "void main() { cell = int(gl_FragCoord.x) * 100 - 150 + int(gl_FragCoord.y); }\n")  # fmt: skip
    y, x = np.mgrid[0:4, 0:6]
    want = x * 100 - 150 + y  # gl_FragCoord (x + 0.5, y + 0.5), truncated; .npy row 0 is y = 0
    assert main(["render", str(one), "--size", "6x4", "-o", str(tmp_path / "cell.npy")]) == 0
    got = np.load(tmp_path / "cell.npy")
    assert got.dtype == np.int32 and got.shape == (4, 6, 1)
    np.testing.assert_array_equal(got[..., 0], want)
    assert main(["render", str(one), "--size", "6x4", "-o", str(tmp_path / "cell.png")]) == 0
    grey = np.asarray(Image.open(tmp_path / "cell.png").convert("L"))
    np.testing.assert_array_equal(grey, np.flipud(np.clip(want, 0, 255)))  # 0..255 as they are
    mrt = tmp_path / "ids.frag"
    mrt.write_text("#version 330 core\nout vec4 colour;\nlayout(location = 1) out ivec2 id;\n"
                   "layout(location = 2) out uvec3 bits;\nvoid main() { colour = vec4(1.0);\n"
                   "  id = ivec2(gl_FragCoord.xy) - 3;\n  bits = uvec3(gl_FragCoord.xyx) * 7u; }\n")  # fmt: skip
    assert main(["render", str(mrt), "--size", "6x4", "-o", str(tmp_path / "c.png"), "--out",
                 f"id={tmp_path / 'id.npy'}", "--out", f"bits={tmp_path / 'bits.npy'}"]) == 0  # fmt: skip
    ids, bits = np.load(tmp_path / "id.npy"), np.load(tmp_path / "bits.npy")
    assert ids.dtype == np.int32 and ids.shape == (4, 6, 2) and bits.dtype == np.uint32
    np.testing.assert_array_equal(ids, np.stack([x - 3, y - 3], axis=-1))
    np.testing.assert_array_equal(bits[..., :3], np.stack([x * 7, y * 7, x * 7], axis=-1))
    capsys.readouterr()
    fx = gpu.effect(mrt)
    with gpu.target(
        (6, 4), color=[("colour", "rgba8"), ("id", "rgba32f"), ("bits", "rgba32ui")]
    ) as t:
        with pytest.raises(gk.InputError, match="output 'id' is ivec2, but its attachment is rgba32f; "
                           "give it a signed integer format"):  # fmt: skip
            t.draw(fx, gk.meshes.fullscreen())
    fx.release()
