"""Every resource a desktop GL 4 shader declares, from the CLI (issue 25): samplers of every
type from files and arrays, checked texel by texel against numpy; what does not fit is an
error naming both; nothing active is left unbound."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glslkit.cli import main


def _fx(tmp: Path, name: str, body: str) -> str:
    p = tmp / name
    p.write_text("#version 430\n" + body)
    return str(p)


def _render(tmp: Path, fx: str, size: str, *extra: str) -> np.ndarray:
    """The float values of output `c` (rgba32f), rows as an image (top first)."""
    out = tmp / "c.npy"
    code = main(
        ["render", fx, "--size", size, "-o", str(tmp / "o.png"), "--out", f"c={out}", *extra]
    )
    assert code == 0
    return np.load(out)


def test_a_cube_map_from_an_array_six_files_or_a_cross(gpu, tmp_path):
    faces = np.zeros((6, 4, 4, 4), np.float32)
    for i in range(6):
        faces[i, ..., 0] = i + 1  # each face its number
    np.save(tmp_path / "cube.npy", faces)
    directions = "vec3(1,0,0), vec3(-1,0,0), vec3(0,1,0), vec3(0,-1,0), vec3(0,0,1), vec3(0,0,-1)"
    fx = _fx(
        tmp_path,
        "cube.frag",
        f"""uniform samplerCube sky; out vec4 c;
const vec3 d[6] = vec3[6]({directions});
void main() {{ c = texture(sky, d[int(gl_FragCoord.x)]); }}
""",
    )
    got = _render(
        tmp_path,
        fx,
        "6x1",
        "--texture",
        "sky=cube.npy".replace("cube.npy", str(tmp_path / "cube.npy")),
    )
    assert got[0, :, 0].tolist() == [1, 2, 3, 4, 5, 6]  # GL's face order +X -X +Y -Y +Z -Z
    eight = (faces / 6 * 255).astype(np.uint8)
    eight[..., 3] = 255
    names = []
    for i in range(6):
        names.append(str(tmp_path / f"f{i}.png"))
        Image.fromarray(eight[i]).save(names[-1])
    got = _render(tmp_path, fx, "6x1", "--texture", "sky=" + ",".join(names))
    np.testing.assert_allclose(got[0, :, 0], eight[:, 0, 0, 0] / 255, atol=1e-6)
    cross = np.zeros((12, 16, 4), np.uint8)  # +Y / -X +Z +X -Z / -Y, 4x4 faces
    at = {0: (1, 2), 1: (1, 0), 2: (0, 1), 3: (2, 1), 4: (1, 1), 5: (1, 3)}
    for i, (r, col) in at.items():
        cross[r * 4 : r * 4 + 4, col * 4 : col * 4 + 4] = eight[i]
    Image.fromarray(cross).save(tmp_path / "cross.png")
    got = _render(tmp_path, fx, "6x1", "--texture", f"sky={tmp_path / 'cross.png'}")
    np.testing.assert_allclose(got[0, :, 0], eight[:, 0, 0, 0] / 255, atol=1e-6)


def test_integer_samplers_read_integers(gpu, tmp_path):
    ints = np.arange(12, dtype=np.int32).reshape(3, 4) * 1000 - 5000
    np.save(tmp_path / "i.npy", ints)
    fx = _fx(
        tmp_path,
        "i.frag",
        """uniform isampler2D t; out vec4 c;
void main() { c = vec4(texelFetch(t, ivec2(gl_FragCoord.xy), 0).r, 0, 0, 1); }
""",
    )
    got = _render(tmp_path, fx, "4x3", "--texture", f"t={tmp_path / 'i.npy'}")
    np.testing.assert_array_equal(got[..., 0], ints)  # exact, far outside 0..1
    u = np.array([[0, 70000, 4_000_000_000]], np.uint32)
    np.save(tmp_path / "u.npy", u)
    fx = _fx(
        tmp_path,
        "u.frag",
        """uniform usampler2D t; out vec4 c;
void main() { c = vec4(float(texelFetch(t, ivec2(gl_FragCoord.xy), 0).r), 0, 0, 1); }
""",
    )
    got = _render(tmp_path, fx, "3x1", "--texture", f"t={tmp_path / 'u.npy'}")
    np.testing.assert_allclose(got[0, :, 0], u[0].astype(np.float32))


def test_layers_volumes_and_texture_buffers(gpu, tmp_path):
    rng = np.random.default_rng(7)
    vol = rng.random((3, 2, 5)).astype(np.float32)
    np.save(tmp_path / "v.npy", vol)
    for sampler, fetch in (
        ("sampler3D", "ivec3(gl_FragCoord.xy, L)"),
        ("sampler2DArray", "ivec3(gl_FragCoord.xy, L)"),
    ):
        for layer in (0, 2):
            fx = _fx(
                tmp_path,
                "v.frag",
                f"""uniform {sampler} v; out vec4 c;
void main() {{ int L = {layer}; c = texelFetch(v, {fetch}, 0); }}
""",
            )
            got = _render(tmp_path, fx, "5x2", "--texture", f"v={tmp_path / 'v.npy'}")
            np.testing.assert_allclose(got[..., 0], vol[layer], atol=1e-6)
    values = np.linspace(-3, 3, 7).astype(np.float32)
    np.save(tmp_path / "b.npy", values)
    fx = _fx(
        tmp_path,
        "b.frag",
        """uniform samplerBuffer b; out vec4 c;
void main() { c = texelFetch(b, int(gl_FragCoord.x)); }
""",
    )
    got = _render(tmp_path, fx, "7x1", "--texture", f"b={tmp_path / 'b.npy'}")
    np.testing.assert_allclose(got[0, :, 0], values)


def test_a_shadow_sampler_compares(gpu, tmp_path):
    depth = np.full((2, 2), 0.5, np.float32)
    np.save(tmp_path / "d.npy", depth)
    fx = _fx(
        tmp_path,
        "s.frag",
        """uniform sampler2DShadow s; out vec4 c;
void main() { float ref = gl_FragCoord.x < 1.0 ? 0.25 : 0.75; c = vec4(texture(s, vec3(0.5, 0.5, ref))); }
""",
    )
    got = _render(tmp_path, fx, "2x1", "--texture", f"s={tmp_path / 'd.npy'}")
    assert got[0, :, 0].tolist() == [1.0, 0.0]  # 0.25 <= 0.5 passes, 0.75 <= 0.5 does not


def test_sampling_options(gpu, tmp_path):
    img = np.zeros((1, 2, 4), np.uint8)
    img[0, 1] = 255
    Image.fromarray(img).save(tmp_path / "two.png")
    fx = _fx(
        tmp_path,
        "t.frag",
        """uniform sampler2D t; out vec4 c;
void main() { c = texture(t, vec2(gl_FragCoord.x / 4.0, 0.5)); }
""",
    )
    near = _render(tmp_path, fx, "4x1", "--texture", f"t={tmp_path / 'two.png'}:filter=nearest")[
        0, :, 0
    ]
    lin = _render(
        tmp_path, fx, "4x1", "--texture", f"t={tmp_path / 'two.png'}:filter=linear,wrap=clamp"
    )[0, :, 0]
    assert set(np.round(near, 3)) <= {0.0, 1.0} and 0.0 < lin[1] < 1.0
    assert lin[0] == 0.0  # clamped at the left edge, not wrapped round to the white texel


@pytest.mark.parametrize(
    ("decl", "given", "words"),
    [
        ("samplerCube", "flat.png", ["samplerCube", "cross (4:3) or a strip", "flat.png"]),
        ("isampler2D", "floats.npy", ["isampler2D", "reads integers", "float32"]),
        ("sampler3D", "flat.png", ["sampler3D", "layers"]),
        ("sampler2D", "stack.npy", ["sampler2D", "one image", "sampler2DArray"]),
    ],
)  # fmt: skip
def test_a_sampler_given_the_wrong_kind_is_an_error_naming_both(
    gpu, tmp_path, capsys, decl, given, words
):
    Image.fromarray(np.zeros((4, 4, 4), np.uint8)).save(tmp_path / "flat.png")
    np.save(tmp_path / "floats.npy", np.zeros((4, 4), np.float32))
    np.save(tmp_path / "stack.npy", np.zeros((3, 4, 4, 4), np.float32))
    fx = _fx(tmp_path, "w.frag", f"uniform {decl} t; out vec4 c; void main() {{ c = vec4(texture(t, "
             f"{'vec3(0.5)' if decl in ('samplerCube', 'sampler3D') else 'vec2(0.5)'})); }}\n")  # fmt: skip
    assert (
        main(["render", fx, "--texture", f"t={tmp_path / given}", "-o", str(tmp_path / "x.png")])
        == 1
    )
    err = capsys.readouterr().err
    for w in words:
        assert w in err, err
    assert not (tmp_path / "x.png").exists()


def test_an_active_sampler_left_unbound_is_an_error_not_a_black_picture(gpu, tmp_path, capsys):
    fx = _fx(
        tmp_path,
        "cubemap.glsl",
        """-- Vertex
in vec3 in_position; uniform mat4 m_proj; uniform mat4 m_view; out vec3 pos;
void main() { pos = in_position; gl_Position = m_proj * m_view * vec4(in_position, 1.0); }
-- Fragment
uniform samplerCube texture0; in vec3 pos; out vec4 fragColor;
void main() { fragColor = texture(texture0, normalize(pos)); }
""",
    )
    out = tmp_path / "x.png"
    assert main(["render", fx, "--mesh", "cube", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "samplerCube texture0 has nothing bound" in err and "--texture texture0=" in err
    assert not out.exists()
    Image.fromarray(np.zeros((4, 4, 4), np.uint8)).save(tmp_path / "checker.png")
    assert main(["render", fx, "--mesh", "cube", "--texture", f"texture0={tmp_path / 'checker.png'}",
                 "-o", str(out)]) == 1  # a flat image is no cube map  # fmt: skip
    assert "samplerCube texture0" in capsys.readouterr().err and not out.exists()


def test_images_and_atomic_counters_in_a_draw(gpu, tmp_path, capsys):
    fx = _fx(
        tmp_path,
        "a.frag",
        """layout(binding = 0) uniform atomic_uint hits;
layout(binding = 0, offset = 4) uniform atomic_uint odd;
layout(r32f) uniform writeonly image2D dst;
out vec4 c;
void main() {
    atomicCounterIncrement(hits);
    if (int(gl_FragCoord.x) % 2 == 1) atomicCounterIncrement(odd);
    imageStore(dst, ivec2(gl_FragCoord.xy), vec4(gl_FragCoord.x * 10.0 + gl_FragCoord.y));
    c = vec4(1.0);
}
""",
    )
    out = tmp_path / "o.png"
    code = main(["render", fx, "--size", "6x4", "--image", "dst=6x4:r32f", "-o", str(out),
                 "--out", f"dst={tmp_path / 'dst.npy'}", "--out", f"hits={tmp_path / 'hits.npy'}"])  # fmt: skip
    assert code == 0
    assert "hits = 24, odd = 12" in capsys.readouterr().err  # 6x4 fragments, every other column
    assert np.load(tmp_path / "hits.npy").tolist() == [24]
    dst = np.load(tmp_path / "dst.npy")[..., 0]
    x, y = np.meshgrid(np.arange(6) + 0.5, np.arange(4) + 0.5)
    np.testing.assert_allclose(dst, x * 10 + y)  # a .npy is in GL order: dst[y, x]
    assert main(["render", fx, "--size", "6x4", "-o", str(out)]) == 1  # the image left unbound
    assert "image2D dst has nothing bound" in capsys.readouterr().err


def test_arrays_and_structs_from_files_and_arrays_of_blocks(gpu, tmp_path, capsys):
    import json

    fx = _fx(
        tmp_path,
        "blk.glsl",
        """-- Vertex
in vec3 in_Position;
layout(std140) uniform Transform { mat4 MVP; float scale; } transform[2];
void main() { gl_Position = transform[1].MVP * vec4(in_Position * transform[1].scale * transform[0].scale, 1.0); }
-- Fragment
struct Light { vec3 position; vec3 color; };
uniform Light lights[3];
uniform vec3 samples[4];
out vec4 c;
void main() {
    vec3 s = vec3(0);
    for (int i = 0; i < 3; i++) s += lights[i].color;
    for (int i = 0; i < 4; i++) s += samples[i];
    c = vec4(s, 1.0);
}
""",
    )
    samples = np.arange(12, dtype=np.float32).reshape(4, 3) / 100
    np.save(tmp_path / "samples.npy", samples)
    colors = np.array([[0.1, 0, 0], [0, 0.2, 0], [0, 0, 0.3]], np.float32)
    (tmp_path / "lights.json").write_text(
        json.dumps([{"position": [0, 1, 0], "color": c.tolist()} for c in colors])
    )
    record = np.dtype([("position", "<f4", (3,)), ("color", "<f4", (3,))])
    lights = np.zeros(3, record)
    lights["color"] = colors
    np.save(tmp_path / "lights.npy", lights)
    eye = ",".join(str(v) for v in np.eye(4).reshape(-1))
    base = ["--mesh", "cube", "--set", f"transform[1].MVP={eye}", "--set", f"transform[0].MVP={eye}",
            "--set", "transform[1].scale=1", "--set", "transform[0].scale=1",
            "--set", f"samples={tmp_path / 'samples.npy'}"]  # fmt: skip
    want = colors.sum(0) + samples.sum(0)
    for given in ("lights.json", "lights.npy"):
        got = _render(tmp_path, fx, "8", *base, "--set", f"lights={tmp_path / given}")
        np.testing.assert_allclose(got[4, 4, :3], want, atol=1e-6)  # the light sum, as numpy's
    np.save(tmp_path / "five.npy", np.zeros((5, 3), np.float32))
    code = main(["render", fx, "--size", "8", "-o", str(tmp_path / "x.png"), *base[:-2],
                 "--set", f"samples={tmp_path / 'five.npy'}", "--set", f"lights={tmp_path / 'lights.json'}"])  # fmt: skip
    assert code == 1 and "vec3[4]" in capsys.readouterr().err  # the error names the array length


def test_images_of_every_dimension_written_and_read_back(tmp_path, capsys):
    fx = tmp_path / "store.comp"
    fx.write_text(
        "#version 430\nlayout(local_size_x = 1) in;\n"
        "layout(rgba32f) uniform image3D vol;\n"
        "layout(r32ui) uniform uimageBuffer ids;\n"
        "layout(r32i) uniform iimage2DArray layers;\n"
        "layout(rgba8) uniform imageCube sky;\n"
        "void main() {\n"
        "    ivec3 p = ivec3(gl_GlobalInvocationID);\n"
        "    imageStore(vol, p, vec4(p, 1.0));\n"
        "    imageStore(ids, p.x + 4 * p.y + 16 * p.z, uvec4(p.x + 4 * p.y + 16 * p.z));\n"
        "    imageStore(layers, p, ivec4(-p.z - 1));\n"
        "    for (int face = 0; face < 6; ++face)\n"
        "        imageStore(sky, ivec3(p.xy, face), vec4(float(face) / 5.0));\n"
        "}\n"
    )
    outs = {n: tmp_path / f"{n}.npy" for n in ("vol", "ids", "layers", "sky")}
    assert main(["dispatch", str(fx), "--groups", "4,4,2", "--image", "vol=4x4x2:rgba32f",
                 "--image", "ids=32:r32ui", "--image", "layers=4x4x2:r32i", "--image", "sky=4x4:rgba8",
                 *(a for n, p in outs.items() for a in ("--out", f"{n}={p}"))]) == 0  # fmt: skip
    vol = np.load(outs["vol"])  # (layers, H, W, C) in GL order, as every .npy: vol[z, y, x]
    z, y, x = np.meshgrid(np.arange(2), np.arange(4), np.arange(4), indexing="ij")
    want = np.stack([x, y, z, np.ones_like(x)], axis=-1).astype(np.float32)
    np.testing.assert_array_equal(vol, want)
    np.testing.assert_array_equal(np.load(outs["ids"]).ravel(), np.arange(32))
    layers = np.load(outs["layers"])
    assert layers.shape == (2, 4, 4, 1) and (layers[0] == -1).all() and (layers[1] == -2).all()
    sky = np.load(outs["sky"])
    assert sky.shape == (6, 4, 4, 4)
    np.testing.assert_array_equal(sky[:, 0, 0, 0], np.round(np.arange(6) / 5 * 255))


@pytest.mark.parametrize(
    ("image", "message"),
    [
        ("vol=4x4:rgba32f", "vol is an image3D: give WxHxD"),
        ("vol=4x4x2:r32ui", "vol is an image3D, which takes a float or normalized format"),
        ("nope=4x4:rgba32f", "no active image uniform 'nope' (images: vol)"),
    ],  # fmt: skip
)
def test_an_image_that_does_not_fit_its_declaration_is_refused(tmp_path, capsys, image, message):
    fx = tmp_path / "v.comp"
    fx.write_text("#version 430\nlayout(local_size_x = 1) in;\nlayout(rgba32f) uniform image3D vol;\n"
                  "void main() { imageStore(vol, ivec3(0), vec4(1.0)); }\n")  # fmt: skip
    assert main(["dispatch", str(fx), "--image", image, "--out", f"vol={tmp_path / 'v.npy'}"]) == 2
    assert message in capsys.readouterr().err


def test_a_cube_shadow_sampler_compares_against_each_face(tmp_path):
    depths = np.stack([np.full((4, 4), (i + 1) / 10, np.float32) for i in range(6)])
    np.save(tmp_path / "depth.npy", depths)
    directions = "vec3(1,0,0), vec3(-1,0,0), vec3(0,1,0), vec3(0,-1,0), vec3(0,0,1), vec3(0,0,-1)"
    fx = _fx(tmp_path, "shadow.frag",
             f"""uniform samplerCubeShadow shadow; uniform float ref; out vec4 c;
const vec3 d[6] = vec3[6]({directions});
void main() {{ c = vec4(texture(shadow, vec4(d[int(gl_FragCoord.x)], ref))); }}
""")  # fmt: skip
    for ref in (0.05, 0.35, 0.65):
        got = _render(tmp_path, fx, "6x1", "--texture", f"shadow={tmp_path / 'depth.npy'}",
                      "--set", f"ref={ref}")  # fmt: skip
        want = (ref <= depths[:, 0, 0]).astype(np.float32)  # GL_LEQUAL: 1 where ref <= the depth
        np.testing.assert_array_equal(got[0, :, 0], want)
