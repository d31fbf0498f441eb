"""Every texture function of the lecture against values computed from the texture itself."""

from __future__ import annotations

import numpy as np
import pytest

import glslkit as gk

W, H = 8, 4


def _texture_values() -> np.ndarray:
    # (H, W, 4) uint8, every texel distinct: r = x, g = y, b = x + 8 y, a = 255 - b
    y, x = np.mgrid[0:H, 0:W]
    b = x + 8 * y
    return np.stack([x * 16, y * 32, b, 255 - b], axis=-1).astype(np.uint8)


@pytest.fixture
def tex(gpu):
    t = gpu.texture((W, H), "rgba8", _texture_values())
    yield t
    t.release()


def _draw(gpu, src_body, n, textures, **kw):
    src = f"""#version 430 core
-- Vertex
void main() {{ gl_Position = vec4(float(2 * gl_VertexID + 1) / {n}.0 - 1.0, 0.0, 0.0, 1.0); }}
-- Fragment
{kw.get("header", "uniform sampler2D tex;")}
out {kw.get("out", "vec4")} result;
void main() {{ int i = int(gl_FragCoord.x); {src_body} }}
"""
    mesh = gk.meshes.make_mesh("points", np.zeros((n, 3)), primitive="points")
    with (
        gpu.effect(source=src) as fx,
        gpu.target((n, 1), color=[kw.get("fmt", "rgba32f")], depth=False) as t,
    ):
        for name, value in textures.items():
            fx[name] = value
        t.clear((-1, -1, -1, -1))
        t.draw(fx, mesh)
        return t.read()[0]


COORDS = [(0, 0), (3, 1), (7, 3), (5, 2)]  # texel (x, y), y counted from the bottom as GL does


def _texel(x: int, y: int) -> np.ndarray:
    """The value GL sees at texel (x, y): arrays are in GL order, data[y, x] is texel (x, y)."""
    return _texture_values()[y, x].astype(np.float64) / 255.0


def test_texel_fetch_is_exact(gpu, tex):
    body = " ".join(
        f"if (i == {k}) result = texelFetch(tex, ivec2({x}, {y}), 0);"
        for k, (x, y) in enumerate(COORDS)
    )
    got = _draw(gpu, body, len(COORDS), {"tex": tex})
    np.testing.assert_allclose(got, [_texel(x, y) for x, y in COORDS], atol=1e-6)


def test_texture_offset_is_a_shifted_fetch(gpu, tex):
    offsets = [(1, 0), (-1, 1), (2, -1), (-3, 2)]
    body = " ".join(
        f"if (i == {k}) result = textureOffset(tex, vec2({x}.5 / {W}.0, {y}.5 / {H}.0), ivec2({dx}, {dy}));"
        for k, ((x, y), (dx, dy)) in enumerate(zip(COORDS, offsets, strict=True))
    )
    got = _draw(gpu, body, len(COORDS), {"tex": tex})
    want = [
        _texel((x + dx) % W, (y + dy) % H) for (x, y), (dx, dy) in zip(COORDS, offsets, strict=True)
    ]
    np.testing.assert_allclose(got, want, atol=1e-6)


def test_texture_lod_picks_the_mip_level(gpu):
    size = 16
    colors = [
        (255, 0, 0, 255),
        (0, 255, 0, 255),
        (0, 0, 255, 255),
        (255, 255, 0, 255),
        (0, 255, 255, 255),
    ]
    t = gpu.texture((size, size), "rgba8", np.zeros((size, size, 4), np.uint8), mipmaps=True)
    for level, c in enumerate(colors):
        n = size >> level
        t.write(np.tile(np.array(c, np.uint8), (n, n, 1)), level=level)
    body = " ".join(
        f"if (i == {k}) result = textureLod(tex, vec2(0.3, 0.6), {k}.0);" for k in range(5)
    )
    got = _draw(gpu, body, 5, {"tex": t})
    t.release()
    np.testing.assert_allclose(got, np.array(colors) / 255.0, atol=1e-6)


@pytest.mark.parametrize("comp", [0, 1, 2, 3])
def test_texture_gather_returns_i0j1_i1j1_i1j0_i0j0(gpu, tex, comp):
    corners = [(1, 1), (4, 2), (7, 3)]  # i0 j0 of each footprint
    body = " ".join(
        f"if (i == {k}) result = textureGather(tex, vec2({x + 1}.0 / {W}.0, {y + 1}.0 / {H}.0), {comp});"
        for k, (x, y) in enumerate(corners)
    )
    got = _draw(gpu, body, len(corners), {"tex": tex})
    for row, (x, y) in zip(got, corners, strict=True):
        x1, y1 = (x + 1) % W, (y + 1) % H
        want = [_texel(x, y1)[comp], _texel(x1, y1)[comp], _texel(x1, y)[comp], _texel(x, y)[comp]]
        np.testing.assert_allclose(row, want, atol=1e-6)


def test_texture_gather_offsets_equals_four_gathers(gpu, tex):
    offsets = "ivec2[4](ivec2(0, 0), ivec2(2, 1), ivec2(-1, 2), ivec2(3, -1))"
    p = f"vec2(2.25 / {W}.0, 1.25 / {H}.0)"
    body = (
        f"const ivec2 o[4] = {offsets};"
        f"if (i == 0) result = textureGatherOffsets(tex, {p}, o, 2);"
        f"if (i == 1) result = vec4(textureGatherOffset(tex, {p}, o[0], 2).w, textureGatherOffset(tex, {p}, o[1], 2).w,"
        f" textureGatherOffset(tex, {p}, o[2], 2).w, textureGatherOffset(tex, {p}, o[3], 2).w);"
    )
    got = _draw(gpu, body, 2, {"tex": tex})
    np.testing.assert_allclose(got[0], got[1], atol=1e-6)
    # P = (2.25, 1.25) texels: the footprint's i0j0 is (floor(2.25 - 0.5), floor(1.25 - 0.5)) = (1, 0)
    want = [_texel((1 + dx) % W, (0 + dy) % H)[2] for dx, dy in ((0, 0), (2, 1), (-1, 2), (3, -1))]
    np.testing.assert_allclose(got[0], want, atol=1e-6)


def test_integer_samplers_gather_integers(gpu):
    values = np.arange(W * H, dtype=np.uint32).reshape(H, W) * 1000 + 7
    t = gpu.texture((W, H), "r32ui", values)
    body = f"if (i == 0) result = textureGather(tex, vec2(3.0 / {W}.0, 2.0 / {H}.0));"
    got = _draw(
        gpu, body, 1, {"tex": t}, header="uniform usampler2D tex;", out="uvec4", fmt="rgba32ui"
    )
    t.release()
    gl = values  # GL order: row 0 is y = 0
    np.testing.assert_array_equal(got[0], [gl[2, 2], gl[2, 3], gl[1, 3], gl[1, 2]])


def test_two_samplers_get_their_own_units(gpu, tex):
    other = gpu.texture((1, 1), "rgba8", np.array([[[10, 20, 30, 40]]], np.uint8))
    body = "result = texelFetch(tex, ivec2(0, 0), 0) + texelFetch(other, ivec2(0, 0), 0);"
    got = _draw(
        gpu,
        body,
        1,
        {"tex": tex, "other": other},
        header="uniform sampler2D tex; uniform sampler2D other;",
    )
    other.release()
    np.testing.assert_allclose(got[0], _texel(0, 0) + np.array([10, 20, 30, 40]) / 255, atol=1e-6)


def test_array_3d_and_cube_textures_sample_their_layers(gpu):
    layers = np.stack([np.full((4, 4, 4), v, np.uint8) for v in (10, 80, 160, 240)])
    arr = gpu.texture_stack("2d_array", layers)
    vol = gpu.texture_stack("3d", layers)
    faces = np.stack([np.full((2, 2, 4), 20 * (k + 1), np.uint8) for k in range(6)])
    cube = gpu.texture_stack("cube", faces)
    body = (
        "if (i < 4) result = texture(arr, vec3(0.5, 0.5, float(i)));"
        "else if (i < 8) result = texture(vol, vec3(0.5, 0.5, (float(i - 4) + 0.5) / 4.0));"
        "else { vec3 d[6] = vec3[6](vec3(1,0,0), vec3(-1,0,0), vec3(0,1,0), vec3(0,-1,0), vec3(0,0,1), vec3(0,0,-1));"
        " result = texture(cube, d[i - 8]); }"
    )
    header = "uniform sampler2DArray arr; uniform sampler3D vol; uniform samplerCube cube;"
    got = _draw(gpu, body, 14, {"arr": arr, "vol": vol, "cube": cube}, header=header)
    for t in (arr, vol, cube):
        t.release()
    np.testing.assert_allclose(got[:4, 0] * 255, [10, 80, 160, 240], atol=0.01)
    np.testing.assert_allclose(got[4:8, 0] * 255, [10, 80, 160, 240], atol=0.01)
    np.testing.assert_allclose(got[8:, 0] * 255, [20, 40, 60, 80, 100, 120], atol=0.01)
    with pytest.raises(gk.InputError, match="6 square faces"):
        gpu.texture_stack("cube", faces[:5])


ARRAY_OF_SAMPLERS = """#version 400 core
uniform sampler2D cascades[3];
uniform int pick;
in vec2 uv;
out vec4 colour;
void main() {
    // a dynamically uniform index (GLSL 4.00 on), as shadow cascades pick theirs
    colour = texelFetch(cascades[pick], ivec2(gl_FragCoord.xy), 0);
}
"""


def test_each_element_of_a_sampler_array_binds_from_a_flag_and_from_python(gpu, tmp_path, capsys):
    """An array of samplers (shadow cascades, material layers) had no way in from flags:
    `--texture cascades[1]=FILE` binds one element, to the array's unit + 1; a partly bound
    array names the elements left, and an element past the end names the array's length."""
    from glslkit.cli import main

    rng = np.random.default_rng(3)
    layers = [rng.random((4, 8, 4)).astype(np.float32) for _ in range(3)]
    files = []
    for i, a in enumerate(layers):
        np.save(tmp_path / f"c{i}.npy", a)
        files += ["--texture", f"cascades[{i}]={tmp_path / f'c{i}.npy'}"]
    fx = tmp_path / "cascades.frag"
    fx.write_text(ARRAY_OF_SAMPLERS)
    for pick in range(3):
        out = tmp_path / f"o{pick}.npy"
        assert main(["render", str(fx), *files, "--set", f"pick={pick}", "--size", "8x4",
                     "--out", f"colour={out}", "-o", str(tmp_path / "o.png")]) == 0  # fmt: skip
        got = np.load(out)
        got = got.astype(np.float64) / 255 if got.dtype == np.uint8 else got
        np.testing.assert_allclose(got, layers[pick], atol=0.6 / 255)
    capsys.readouterr()
    assert (
        main(
            [
                "render",
                str(fx),
                *files[:2],
                "--set",
                "pick=0",
                "--size",
                "8x4",
                "-o",
                str(tmp_path / "o.png"),
            ]
        )
        == 1
    )
    err = capsys.readouterr().err
    assert (
        f"{fx}:2: error: sampler2D cascades[1], sampler2D cascades[2] have nothing bound" in err
    ), err
    assert main(["render", str(fx), "--texture", f"cascades[3]={tmp_path / 'c0.npy'}", "--set", "pick=0",
                 "-o", str(tmp_path / "o.png")]) == 1  # fmt: skip
    assert "sampler2D cascades holds 3 (elements 0..2)" in capsys.readouterr().err
    with gpu.effect(fx) as e, gpu.target((8, 4), color=["rgba32f"]) as t:
        texs = [gpu.texture((8, 4), "rgba32f", a) for a in layers]
        e["cascades"] = texs  # a list binds them all, in order
        e["pick"] = 2
        t.draw(e, gk.meshes.fullscreen())
        np.testing.assert_allclose(t.read(0), layers[2], atol=1e-6)
        for x in texs:
            x.release()


def test_an_effects_text_given_where_its_path_goes_is_read_as_source(gpu):
    """gpu.effect(text) said '.: is a folder, not a file' (the text's directory part): a
    string with a line break is no path, so it is taken as the effect's source."""
    text = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(0.25, 0.5, 0.75, 1.0); }\n"
    with gpu.effect(text) as fx, gpu.target((2, 2), color=["rgba32f"]) as t:
        t.draw(fx, gk.meshes.fullscreen())
        np.testing.assert_allclose(t.read(0), np.broadcast_to([0.25, 0.5, 0.75, 1.0], (2, 2, 4)))
