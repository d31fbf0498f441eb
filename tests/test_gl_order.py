"""Arrays are in GL order everywhere below the scene layer: data[y, x] is texel (x, y), as
texelFetch and imageStore count, for uploads and read-backs of every texture kind; image files
and Frame pictures are upright, and a .npy is GL order whichever way it was made."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import glslkit as gk
from glslkit.cli import main
from glslkit.images import flip_rows

W, H, L = 5, 3, 2  # odd sizes: a flip cannot map a row onto itself except the middle one


def _values(*shape: int) -> np.ndarray:
    return np.arange(int(np.prod(shape)), dtype=np.float32).reshape(shape) + 1.0


def _run(gpu, header: str, fetch: str, n: int, textures: dict) -> np.ndarray:
    src = f"""#version 430
layout(local_size_x = 1) in;
{header}
layout(std430, binding = 0) buffer Out {{ float got[]; }};
void main() {{
    ivec3 p = ivec3(gl_GlobalInvocationID);
    got[p.x + {W} * (p.y + {H} * p.z)] = {fetch};
}}
"""
    with gpu.effect(source=src) as fx, gpu.buffer(size=4 * W * H * n) as out:
        for name, tex in textures.items():
            fx[name] = tex
        fx.bind_block("Out", out)
        fx.dispatch(W, H, n)
        return out.read(np.float32).reshape(n, H, W)


def test_texel_fetch_at_x_y_is_the_array_at_y_x(gpu):
    data = _values(H, W)
    with gpu.texture((W, H), "r32f", data) as tex:
        got = _run(gpu, "uniform sampler2D t;", "texelFetch(t, p.xy, 0).r", 1, {"t": tex})
        np.testing.assert_array_equal(got[0], data)
        np.testing.assert_array_equal(tex.read()[..., 0], data)  # read() gives back what went in
        np.testing.assert_array_equal(tex.picture()[..., 0], data[::-1])  # upright: y = H-1 on top


@pytest.mark.parametrize(("kind", "sampler", "coord"), [
    ("2d_array", "sampler2DArray", "texelFetch(t, p, 0).r"),
    ("3d", "sampler3D", "texelFetch(t, p, 0).r"),
])  # fmt: skip
def test_layers_and_slices_are_z_y_x(gpu, kind, sampler, coord):
    data = _values(L, H, W, 1)
    with gpu.texture_stack(kind, data, "r32f") as tex:
        got = _run(gpu, f"uniform {sampler} t;", coord, L, {"t": tex})
        np.testing.assert_array_equal(got, data[..., 0])
        np.testing.assert_array_equal(tex.read(), data)


def test_cube_faces_are_face_t_s(gpu):
    s = 3
    data = _values(6, s, s, 1)
    with gpu.texture_stack("cube", data, "r32f") as tex:
        src = f"""#version 430
layout(local_size_x = 1) in;
uniform samplerCube t;
layout(std430, binding = 0) buffer Out {{ float got[]; }};
// the direction through the centre of texel (s, t) of each face (GL spec, table 8.19)
vec3 dir(int face, vec2 st) {{
    vec2 c = 2.0 * (st + 0.5) / {s}.0 - 1.0;
    if (face == 0) return vec3(1.0, -c.y, -c.x);
    if (face == 1) return vec3(-1.0, -c.y, c.x);
    if (face == 2) return vec3(c.x, 1.0, c.y);
    if (face == 3) return vec3(c.x, -1.0, -c.y);
    if (face == 4) return vec3(c.x, -c.y, 1.0);
    return vec3(-c.x, -c.y, -1.0);
}}
void main() {{
    ivec3 p = ivec3(gl_GlobalInvocationID);
    got[p.x + {s} * (p.y + {s} * p.z)] = texture(t, dir(p.z, vec2(p.xy))).r;
}}
"""
        with gpu.effect(source=src) as fx, gpu.buffer(size=4 * s * s * 6) as out:
            fx["t"] = tex
            fx.bind_block("Out", out)
            fx.dispatch(s, s, 6)
            got = out.read(np.float32).reshape(6, s, s)
        np.testing.assert_array_equal(got, data[..., 0])


def test_read_at_y_x_is_what_image_store_wrote_at_x_y(gpu):
    src = """#version 430
layout(local_size_x = 1) in;
layout(r32f) uniform writeonly image2D plane;
layout(r32f) uniform writeonly image2DArray layers;
layout(r32f) uniform writeonly image3D vol;
void main() {
    ivec3 p = ivec3(gl_GlobalInvocationID);
    float v = float(p.x + 10 * p.y + 100 * p.z);
    if (p.z == 0) imageStore(plane, p.xy, vec4(v));
    imageStore(layers, p, vec4(v));
    imageStore(vol, p, vec4(v));
}
"""
    z, y, x = np.mgrid[0:L, 0:H, 0:W]
    want = (x + 10 * y + 100 * z).astype(np.float32)
    zeros = np.zeros((L, H, W, 1), np.float32)
    with (
        gpu.effect(source=src) as fx,
        gpu.texture((W, H), "r32f") as plane,
        gpu.texture_stack("2d_array", zeros, "r32f") as layers,
        gpu.texture_stack("3d", zeros, "r32f") as vol,
    ):
        fx["plane"], fx["layers"], fx["vol"] = plane, layers, vol
        fx.dispatch(W, H, L)
        np.testing.assert_array_equal(plane.read()[..., 0], want[0])
        np.testing.assert_array_equal(layers.read()[..., 0], want)
        np.testing.assert_array_equal(vol.read()[..., 0], want)


def test_a_target_reads_in_gl_order_and_pictures_upright(gpu):
    src = """#version 330 core
-- Vertex
void main() { gl_Position = vec4(vec2(gl_VertexID & 1, gl_VertexID >> 1) * 4.0 - 1.0, 0.0, 1.0); }
-- Fragment
out vec4 c;
void main() { c = vec4(floor(gl_FragCoord.xy), 0.0, 1.0); }
"""
    with gpu.effect(source=src) as fx, gpu.target((W, H), color=["rgba32f"], depth=False) as t:
        t.fullscreen(fx)
        y, x = np.mgrid[0:H, 0:W]
        np.testing.assert_array_equal(t.read()[..., :2], np.stack([x, y], -1))
        np.testing.assert_array_equal(t.picture()[..., 1], (H - 1 - y))


def test_files_round_trip_a_picture_and_an_array(gpu, tmp_path, capsys):
    """A picture file is upright, a .npy is GL order: a render's .npy fed back as a texture
    reads the same texels, and its .png looks the same as the sampled picture."""
    fx = tmp_path / "copy.frag"
    fx.write_text("#version 330 core\nuniform sampler2D src;\nout vec4 colour;\n"
                  "void main() { colour = texelFetch(src, ivec2(gl_FragCoord.xy), 0); }\n")  # fmt: skip
    pic = np.zeros((H, W, 4), np.uint8)
    pic[0] = (255, 0, 0, 255)  # the top row red, the rest black
    pic[1:, :, 3] = 255
    Image.fromarray(pic).save(tmp_path / "top_red.png")
    png, npy = tmp_path / "o.png", tmp_path / "o.npy"
    size = f"{W}x{H}"
    assert main(["render", str(fx), "--size", size, "--texture", f"src={tmp_path / 'top_red.png'}",
                 "-o", str(png), "--out", f"colour={npy}"]) == 0  # fmt: skip
    np.testing.assert_array_equal(np.asarray(Image.open(png)), pic)  # upright in, upright out
    arr = np.load(npy)  # the rgba8 attachment's values, 0..1
    assert (arr[H - 1, :, 0] == 1.0).all() and (arr[: H - 1, :, 0] == 0).all()  # y = H-1: the top
    npy2 = tmp_path / "o2.npy"
    assert main(["render", str(fx), "--size", size, "--texture", f"src={npy}", "-o", str(png),
                 "--out", f"colour={npy2}"]) == 0  # fmt: skip
    np.testing.assert_array_equal(np.load(npy2), arr)  # a .npy goes back in the same way
    np.testing.assert_array_equal(flip_rows(arr) * 255, pic)
    capsys.readouterr()


def test_flip_rows_is_its_own_inverse():
    a = np.arange(24).reshape(2, 3, 4)
    np.testing.assert_array_equal(flip_rows(flip_rows(a)), a)
    np.testing.assert_array_equal(flip_rows(a, axis=1)[:, 0], a[:, 2])
    assert gk.images.flip_rows is flip_rows


def test_a_runtime_sized_block_takes_any_whole_number_of_elements(gpu):
    """std430 `float v[]` after a uint: the fixed part is 4 bytes, then 4 a float; two floats
    (12 bytes) bind where the driver's one-element size, rounded, said 16."""
    src = """#version 430
layout(local_size_x = 1) in;
layout(std430) buffer Out { uint n; float v[]; };
void main() { n = uint(v.length()); for (int i = 0; i < v.length(); ++i) v[i] = float(i) + 0.5; }
"""
    with gpu.effect(source=src) as fx:
        with gpu.buffer(size=12) as buf:
            fx.bind_block("Out", buf)
            fx.dispatch(1)
            raw = buf.read(np.uint8)
        assert np.frombuffer(raw[:4].tobytes(), np.uint32)[0] == 2  # v.length() is 2
        np.testing.assert_array_equal(np.frombuffer(raw[4:].tobytes(), np.float32), [0.5, 1.5])
        with gpu.buffer(size=2) as small, pytest.raises(gk.UniformError) as err:
            fx.bind_block("Out", small)
        assert "needs 4 bytes plus 4 bytes per element" in str(err.value)


def test_cube_face_pictures_keep_their_top_at_t_0(gpu, tmp_path, capsys):
    """Six face pictures with the sky (top half) red: looking up a little at +X sees red, as
    skybox images are drawn (GL's cube-map tables: t = 0 is the face's top)."""
    faces = []
    for i in range(6):
        pic = np.zeros((8, 8, 3), np.uint8)
        pic[:4] = (255, 0, 0)
        pic[4:] = (0, 0, 255)
        faces.append(tmp_path / f"f{i}.png")
        Image.fromarray(pic).save(faces[-1])
    fx = tmp_path / "sky.frag"
    fx.write_text("#version 330 core\nuniform samplerCube sky;\nout vec4 c;\n"
                  "void main() { c = texture(sky, normalize(vec3(1.0, 0.6, 0.0))); }\n")  # fmt: skip
    out = tmp_path / "s.npy"
    assert main(["render", str(fx), "--texture", "sky=" + ",".join(map(str, faces)), "--size", "1",
                 "-q", "-o", str(out)]) == 0  # fmt: skip
    got = np.load(out)[0, 0]
    assert got[0] > 200 and got[2] < 50  # red: the sky
