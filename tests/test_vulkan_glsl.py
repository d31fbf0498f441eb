"""Vulkan GLSL runs on GL: descriptor sets flattened to GL bindings (16 S + B), push constants
as a uniform block set with --set Block.member, gl_VertexIndex; glslang's errors on the
user's file and line; checked against numpy."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from glslkit.cli import main

pytestmark = pytest.mark.skipif(
    not (shutil.which("glslangValidator") and shutil.which("spirv-cross")),
    reason="needs glslang-tools and spirv-cross (make test installs them as root)",
)

COMPUTE = """#version 450
layout(local_size_x = 8) in;
layout(set = 0, binding = 1) buffer Data { float v[]; } data;
layout(set = 1, binding = 0) buffer Extra { float add[]; } extra;
layout(push_constant) uniform Params { float scale; uint count; } params;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < params.count) data.v[i] = data.v[i] * params.scale + extra.add[i];
}
"""


def _write(tmp: Path, name: str, text: str) -> str:
    p = tmp / name
    p.write_text(text)
    return str(p)


def test_sets_push_constants_and_buffers_in_a_compute_shader(gpu, tmp_path, capsys):
    comp = _write(tmp_path, "k.comp", COMPUTE)
    v, add = np.arange(16, dtype=np.float32), np.linspace(0, 1, 16, dtype=np.float32)
    np.save(tmp_path / "v.npy", v)
    np.save(tmp_path / "a.npy", add)
    out = tmp_path / "r.npy"
    assert main(["dispatch", comp, "--groups", "2", "--buffer", f"Data={tmp_path / 'v.npy'}",
                 "--buffer", f"Extra={tmp_path / 'a.npy'}", "--set", "Params.scale=3",
                 "--set", "Params.count=12", "--out", f"Data={out}"]) == 0  # fmt: skip
    want = v.copy()
    want[:12] = v[:12] * 3 + add[:12]
    np.testing.assert_allclose(np.load(out), want, rtol=1e-6)
    capsys.readouterr()


GRAPHICS = """-- Vertex
#version 450
layout(push_constant) uniform Push { vec4 tint; } pc;
layout(location = 0) out vec4 colour;
void main() {
    // a full-screen triangle from gl_VertexIndex, as Vulkan samples write it
    vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
    colour = pc.tint;
}
-- Fragment
#version 450
layout(location = 0) in vec4 colour;
layout(set = 1, binding = 2) uniform sampler2D ramp;
layout(location = 0) out vec4 result;
void main() { result = colour * texelFetch(ramp, ivec2(gl_FragCoord.xy), 0); }
"""


def test_a_vulkan_pipeline_draws_with_its_set_bound_texture(gpu, tmp_path, capsys):
    fx = _write(tmp_path, "vk.glsl", GRAPHICS)
    ramp = np.linspace(0, 1, 8 * 4, dtype=np.float32).reshape(4, 8)
    np.save(tmp_path / "ramp.npy", ramp)
    out = tmp_path / "o.npy"
    assert main(["render", fx, "--mesh", "fullscreen", "--size", "8x4", "--set", "Push.tint=1,0.5,0.25,1",
                 "--texture", f"ramp={tmp_path / 'ramp.npy'}", "--out", f"result={out}",
                 "-o", str(tmp_path / "o.png")]) == 0  # fmt: skip
    assert "GL binding 16 S + B" in capsys.readouterr().err
    got = np.load(out).astype(np.float64)  # GL order, as the .npy texture was given
    got = got / 255 if np.load(out).dtype == np.uint8 else got
    np.testing.assert_allclose(got[..., 0], ramp, atol=0.6 / 255)  # tint.r x the r32f ramp
    np.testing.assert_allclose(got[..., 1:3], 0.0, atol=0.6 / 255)  # an r32f texel is (r, 0, 0, 1)
    np.testing.assert_allclose(got[..., 3], 1.0, atol=0.6 / 255)


def test_glslangs_errors_name_the_users_file_and_line(gpu, tmp_path, capsys):
    bad = _write(tmp_path, "bad.comp", COMPUTE.replace("params.scale", "params.scael"))
    assert main(["check", bad]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:8:" in err and "scael" in err and "Vulkan GLSL" in err


def test_a_binding_the_mapping_cannot_hold_is_refused(gpu, tmp_path, capsys):
    bad = _write(
        tmp_path, "b.comp", COMPUTE.replace("set = 1, binding = 0", "set = 1, binding = 20")
    )
    assert main(["check", bad]) == 1
    assert f"{bad}:4: error: set = 1, binding = 20" in capsys.readouterr().err


def test_pairs_that_would_share_a_gl_binding_are_refused(gpu, tmp_path, capsys):
    clash = _write(tmp_path, "c.frag", "#version 450\n"
                   "layout(set = 0, binding = 16) uniform A { vec4 a; };\n"
                   "layout(set = 1, binding = 0) uniform B { vec4 b; };\n"
                   "layout(location = 0) out vec4 o;\nvoid main() { o = a + b; }\n")  # fmt: skip
    assert main(["check", clash]) == 1
    assert f"{clash}:2: error: set = 0, binding = 16" in capsys.readouterr().err
    sub = _write(tmp_path, "s.frag", "#version 450\n"
                 "layout(input_attachment_index = 0, set = 0, binding = 0) uniform subpassInput inColor;\n"
                 "layout(location = 0) out vec4 o;\nvoid main() { o = subpassLoad(inColor); }\n")  # fmt: skip
    assert main(["check", sub]) == 1
    assert "OpenGL has none" in capsys.readouterr().err


def _spirv_words(path: Path) -> np.ndarray:
    return np.frombuffer(path.read_bytes(), dtype=np.uint32)


def _decorations(words: np.ndarray) -> set[tuple[int, int, int]]:
    """(target id, decoration, value) of every OpDecorate with one operand (SPIR-V 3.32.2)."""
    found, i = set(), 5  # the header is 5 words
    while i < len(words):
        count, op = int(words[i]) >> 16, int(words[i]) & 0xFFFF
        if op == 71 and count == 4:  # OpDecorate %target Decoration value
            found.add((int(words[i + 1]), int(words[i + 2]), int(words[i + 3])))
        i += max(count, 1)
    return found


def test_compile_spirv_keeps_vulkan_sets_and_push_constants_as_written(tmp_path, capsys):
    comp = _write(tmp_path, "k.comp", COMPUTE)
    out = tmp_path / "spv"
    assert main(["compile", comp, "--spirv", str(out)]) == 0  # Vulkan GLSL: -V without asking
    assert "Vulkan SPIR-V (glslang -V)" in capsys.readouterr().err
    words = _spirv_words(out / "k.comp.spv")
    assert words[0] == 0x07230203
    decorations = _decorations(words)
    sets = {(d, v) for _, d, v in decorations if d in (33, 34)}  # Binding 33, DescriptorSet 34
    assert {(34, 0), (33, 1), (34, 1), (33, 0)} <= sets  # set 0 binding 1, set 1 binding 0
    # a push-constant variable: OpVariable (59) with storage class PushConstant (9)
    i, classes = 5, set()
    while i < len(words):
        count, op = int(words[i]) >> 16, int(words[i]) & 0xFFFF
        if op == 59:
            classes.add(int(words[i + 3]))
        i += max(count, 1)
    assert 9 in classes


def test_compile_spirv_errors_in_vulkan_glsl_name_the_users_line(tmp_path, capsys):
    bad = COMPUTE.replace("params.scale +", "params.scael +")
    comp = _write(tmp_path, "k.comp", bad)
    assert main(["compile", comp, "--spirv", str(tmp_path / "spv")]) == 1
    err = capsys.readouterr().err
    assert f"{comp}:8" in err and "SPIRV-Cross" not in err
    assert not (tmp_path / "spv" / "k.comp.spv").exists()


VK_BLOCKS = """#version 450
layout(push_constant) uniform P { float arr[2]; vec3 tint; float gain; } p;
layout(set = 0, binding = 0) uniform Scene { float weights[2]; vec3 light; mat3 turn; } scene;
layout(set = 0, binding = 1) buffer Out { vec2 a; float b[3]; vec3 c; } outs;
layout(location = 0) out vec4 color;
void main() {
    color = vec4(p.tint * p.arr[1] * scene.weights[0] * scene.light * scene.turn, p.gain);
    outs.b[2] = outs.a.x + outs.c.z;
}
"""


def _member_offsets(words: np.ndarray) -> list[list[int]]:
    """Per struct id, its members' Offset decorations (OpMemberDecorate 72, Offset 35), in
    member order: what glslang lays out for Vulkan."""
    found: dict[int, dict[int, int]] = {}
    i = 5
    while i < len(words):
        count, op = int(words[i]) >> 16, int(words[i]) & 0xFFFF
        if op == 72 and int(words[i + 3]) == 35:
            found.setdefault(int(words[i + 1]), {})[int(words[i + 2])] = int(words[i + 4])
        i += max(count, 1)
    return sorted([v[k] for k in sorted(v)] for v in found.values())


def test_layout_of_vulkan_glsl_follows_vulkans_rules_as_glslang_does(tmp_path, capsys):
    import json

    f = _write(tmp_path, "pc.frag", VK_BLOCKS)
    assert main(["layout", f, "--json"]) == 0
    blocks = json.loads(capsys.readouterr().out)
    assert {b["block"]: b["layout"] for b in blocks} == {
        "P": "std430",
        "Scene": "std140",
        "Out": "std430",
    }
    ours = sorted(
        sorted(
            {m["name"].split(".", 1)[1].split("[")[0]: m["offset"] for m in b["members"]}.values()
        )
        for b in blocks
    )
    assert main(["compile", f, "--spirv", str(tmp_path / "spv")]) == 0
    theirs = _member_offsets(_spirv_words(tmp_path / "spv" / "pc.frag.spv"))
    assert ours == theirs, (ours, theirs)
    capsys.readouterr()
    assert main(["layout", f, "--verify"]) == 2
    assert "Vulkan GLSL; --verify compares with the GL driver" in capsys.readouterr().err


def test_an_unset_vulkan_block_or_sampler_is_named_in_the_users_file(gpu, tmp_path, capsys):
    """From a newcomer pass: the errors pointed at `<SPIRV-Cross of tri.vert>:12`, a text the
    user never sees; the push-constant block is declared at tri.vert:3."""
    vert = tmp_path / "tri.vert"
    vert.write_text("#version 450\nlayout(location = 0) out vec3 colour;\n"
                    "layout(push_constant) uniform Push { vec4 tint; float scale; } pc;\n"
                    "void main() {\n    vec2 p = vec2(gl_VertexIndex & 1, gl_VertexIndex >> 1);\n"
                    "    colour = pc.tint.rgb;\n    gl_Position = vec4(p * pc.scale, 0.0, 1.0);\n}\n")  # fmt: skip
    frag = tmp_path / "tri.frag"
    frag.write_text("#version 450\nlayout(set = 1, binding = 2) uniform sampler2D albedoMap;\n"
                    "layout(location = 0) in vec3 colour;\nlayout(location = 0) out vec4 outColor;\n"
                    "void main() { outColor = vec4(colour, 1.0) * texture(albedoMap, vec2(0.5)); }\n")  # fmt: skip
    out = str(tmp_path / "t.png")
    assert main(["render", str(vert), str(frag), "--size", "8", "-o", out]) == 1
    err = capsys.readouterr().err
    assert f"{frag}:2: error: sampler2D albedoMap has nothing bound" in err, err
    np.save(tmp_path / "white.npy", np.ones((2, 2, 4), np.float32))
    assert main(["render", str(vert), str(frag), "--size", "8", "--texture",
                 f"albedoMap={tmp_path / 'white.npy'}", "-o", out]) == 1  # fmt: skip
    err = capsys.readouterr().err
    assert f"{vert}:3: error:" in err and "Push has no buffer bound" in err, err
    assert "SPIRV-Cross of" not in err


# -- Vulkan's raster rules: rows top first, depth 0..1, Vulkan's front faces -----------------

TRIANGLE = """#version 450
layout(location = 0) out vec3 vColour;
// as the triangle of a first Vulkan tutorial: y = -0.5 is the top of the window in Vulkan
const vec2 corners[3] = vec2[](vec2(0.0, -0.5), vec2(0.5, 0.5), vec2(-0.5, 0.5));
const vec3 tints[3] = vec3[](vec3(1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1));
layout(push_constant) uniform Push { float z; float order; } pc;
void main() {
    int i = pc.order > 0.5 ? (3 - gl_VertexIndex) % 3 : gl_VertexIndex;  // 0, 2, 1: the other way round
    gl_Position = vec4(corners[i], pc.z, 1.0);
    vColour = tints[i];
}
"""
SHADE = """#version 450
layout(location = 0) in vec3 vColour;
layout(location = 0) out vec4 outColour;
layout(location = 1) out vec4 outFacing;
void main() {
    outColour = vec4(vColour, 1.0);
    outFacing = vec4(gl_FrontFacing ? 1.0 : 0.0, gl_FragCoord.y / 64.0, 0.0, 1.0);
}
"""


def _vulkan_coverage(n: int, order: tuple[int, int, int] = (0, 1, 2)) -> tuple[np.ndarray, float]:
    """Which pixel centres of an n x n picture (row 0 the top) the triangle covers, by Vulkan's
    rule (framebuffer y = (y_ndc + 1) / 2 * n counts rows from the top), and the polygon's area
    by the Vulkan spec's formula (a = -1/2 sum x_i y_i+1 - x_i+1 y_i, framebuffer coordinates),
    whose sign says front (> 0) or back under VK_FRONT_FACE_COUNTER_CLOCKWISE."""
    ndc = np.array([(0.0, -0.5), (0.5, 0.5), (-0.5, 0.5)])[list(order)]
    fb = (ndc + 1.0) / 2.0 * n
    area = -0.5 * sum(
        fb[i, 0] * fb[(i + 1) % 3, 1] - fb[(i + 1) % 3, 0] * fb[i, 1] for i in range(3)
    )
    ys, xs = np.mgrid[0:n, 0:n] + 0.5
    inside = np.ones((n, n), bool)
    for i in range(3):
        (x0, y0), (x1, y1) = fb[i], fb[(i + 1) % 3]
        edge = (x1 - x0) * (ys - y0) - (y1 - y0) * (xs - x0)
        inside &= edge * np.sign(-area) >= 0
    return inside, area


def _picture(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGBA"))


def test_a_vulkan_triangle_is_drawn_as_vulkan_draws_it(gpu, tmp_path, capsys):
    """The tutorial triangle's apex (y = -0.5) is at the top of the picture, as on a Vulkan
    window: clip-space y down, gl_FragCoord.y counting rows from the top; checked against the
    coverage of Vulkan's own rasterization rule, computed in numpy."""
    vert, frag = _write(tmp_path, "tri.vert", TRIANGLE), _write(tmp_path, "tri.frag", SHADE)
    png, facing = tmp_path / "tri.png", tmp_path / "facing.png"
    assert main(["render", vert, frag, "--size", "64", "--set", "Push.z=0.25", "--set", "Push.order=0",
                 "-o", str(png), "--out", f"outFacing={facing}"]) == 0  # fmt: skip
    assert "drawn as Vulkan draws" in capsys.readouterr().err
    pic, want = _picture(png), _vulkan_coverage(64)[0]
    drawn = pic[..., :3].max(axis=-1) > 0
    assert np.mean(drawn != want) < 0.01, np.argwhere(drawn != want)[:5]  # edge pixels at most
    assert drawn[20].any() and not drawn[60].any()  # apex up: rows near the top are covered
    assert (
        pic[18, 32, 0] > 200 and pic[46, 19, 2] > 200 and pic[46, 45, 1] > 200
    )  # red apex, blue left
    rows = _picture(facing)[..., 1].astype(np.float64)
    r = np.arange(64)[:, None] + 0.5
    np.testing.assert_allclose(
        rows[drawn], np.broadcast_to(r / 64 * 255, (64, 64))[drawn], atol=1.0
    )


def test_vulkans_front_faces_and_depth_range(gpu, tmp_path, capsys):
    """Vulkan's front faces are counter-clockwise by its area formula (the tutorial triangle
    is a back face, and --cull removes it; the same corners in the other order are a front
    face and stay), and its depth range is z 0..1: z = 0.25 is depth 0.25 (GL's rule would
    give 0.625)."""
    vert, frag = _write(tmp_path, "tri.vert", TRIANGLE), _write(tmp_path, "tri.frag", SHADE)
    for order, corners in ((0, (0, 1, 2)), (1, (0, 2, 1))):
        inside, area = _vulkan_coverage(64, corners)
        facing, depth = tmp_path / f"f{order}.png", tmp_path / f"d{order}.npy"
        assert main(["render", vert, frag, "--size", "64", "--set", "Push.z=0.25", "--set",
                     f"Push.order={order}", "-o", str(tmp_path / "c.png"), "--out",
                     f"outFacing={facing}", "--out", f"depth={depth}"]) == 0  # fmt: skip
        front = _picture(facing)[..., 0][inside]
        assert (front > 127).all() == (area > 0) and (front < 127).all() == (area < 0), (
            order,
            area,
        )
        z = np.load(depth)
        np.testing.assert_allclose(z[np.flipud(inside)], 0.25, atol=1e-6)  # .npy: bottom row first
        assert main(["render", vert, frag, "--size", "64", "--set", "Push.z=0.25", "--set",
                     f"Push.order={order}", "--cull",
                     "-o", str(tmp_path / "cull.png")]) == 0  # fmt: skip
        kept = _picture(tmp_path / "cull.png")[..., :3].max(axis=-1)[inside] > 0
        assert kept.all() == (area > 0) and (~kept).all() == (area < 0)
    capsys.readouterr()


FULLSCREEN_SAMPLE = """-- Vertex
#version 450
layout(location = 0) out vec2 uv;
void main() {
    uv = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);  // (0, 0) at the top left
    gl_Position = vec4(uv * 2.0 - 1.0, 0.0, 1.0);
}
-- Fragment
#version 450
layout(location = 0) in vec2 uv;
layout(set = 0, binding = 0) uniform sampler2D image;
layout(location = 0) out vec4 colour;
void main() { colour = texture(image, uv); }
"""


def test_a_vulkan_shader_samples_a_picture_and_an_earlier_pass_upright(gpu, tmp_path, capsys):
    """Vulkan's texture (0, 0) is the first row a loader uploads, a picture's top: a full-screen
    pass that samples a picture file by its uv shows the picture as it is, and so does a second
    Vulkan pass that samples the first pass's output (rows stay top first between passes)."""
    from PIL import Image

    rng = np.random.default_rng(7)
    art = rng.integers(0, 256, (16, 16, 4), dtype=np.uint8)
    art[..., 3] = 255
    art[:4] = (255, 0, 0, 255)  # a red band along the top
    Image.fromarray(art).save(tmp_path / "art.png")
    fx = _write(tmp_path, "show.glsl", FULLSCREEN_SAMPLE)
    out = tmp_path / "shown.png"
    assert main(["render", fx, "--size", "16", "--texture", f"image={tmp_path / 'art.png'}:filter=nearest",
                 "-o", str(out)]) == 0  # fmt: skip
    np.testing.assert_array_equal(_picture(out), art)
    (tmp_path / "chain.toml").write_text(
        'size = [16, 16]\noutput = "second.colour"\n'
        '[[pass]]\nname = "first"\neffect = "show.glsl"\n'
        'inputs = { image = "art.png" }\noutputs = { colour = "rgba8" }\n'
        '[[pass]]\nname = "second"\neffect = "show.glsl"\n'
        'inputs = { image = "first.colour" }\noutputs = { colour = "rgba8" }\n'
    )
    chained = tmp_path / "chained.png"
    assert main(["render", str(tmp_path / "chain.toml"), "-o", str(chained)]) == 0
    np.testing.assert_array_equal(_picture(chained), art)
    capsys.readouterr()


def test_check_counts_blocks_as_well_as_uniforms(gpu, tmp_path, capsys):
    """From the last round's notes: check said '0 uniforms' of a Vulkan shader whose every
    input is a push constant or a set-bound block; blocks are counted now (GL's too)."""
    vert, frag = _write(tmp_path, "tri.vert", TRIANGLE), _write(tmp_path, "tri.frag", SHADE)
    assert main(["check", vert, frag]) == 0
    assert "0 uniforms, 1 block, 0 inputs" in capsys.readouterr().out
    gl = _write(tmp_path, "m.frag", "#version 330 core\nlayout(std140) uniform A { vec4 a; };\n"
                "layout(std140) uniform B { vec4 b; };\nout vec4 o;\nvoid main() { o = a + b; }\n")  # fmt: skip
    assert main(["check", gl]) == 0
    assert "0 uniforms, 2 blocks, 0 inputs" in capsys.readouterr().out


def test_a_vulkan_compute_shaders_image_keeps_vulkans_rows(gpu, tmp_path, capsys):
    """imageStore at y = 0 writes a Vulkan image's first row, the top of its picture (a GL
    shader's y = 0 is the bottom); the .npy stays bottom row first, as every .npy glslkit writes."""
    from PIL import Image

    src = ("#version 450\nlayout(local_size_x = 8, local_size_y = 8) in;\n"
           "layout(set = 0, binding = 0, rgba8) uniform writeonly image2D target;\n"
           "void main() { ivec2 p = ivec2(gl_GlobalInvocationID.xy);\n"
           "  imageStore(target, p, vec4(p.y < 2 ? 1.0 : 0.0, 0.0, 0.0, 1.0)); }\n")  # fmt: skip
    comp = _write(tmp_path, "rows.comp", src)
    png, npy = tmp_path / "rows.png", tmp_path / "rows.npy"
    assert main(["dispatch", comp, "--image", "target=8x8:rgba8", "--out", f"target={png}"]) == 0
    assert main(["dispatch", comp, "--image", "target=8x8:rgba8", "--out", f"target={npy}"]) == 0
    assert "images keep Vulkan's rows" in capsys.readouterr().err
    want = np.zeros(8, np.uint8)
    want[:2] = 255  # rows y = 0, 1: the top two
    np.testing.assert_array_equal(np.asarray(Image.open(png))[:, 0, 0], want)
    np.testing.assert_array_equal(np.load(npy)[:, 0, 0], want[::-1])


def test_front_face_cw_flips_which_winding_faces_the_viewer_in_both_apis(gpu, tmp_path, capsys):
    """--front-face cw (glFrontFace(GL_CW), VK_FRONT_FACE_CLOCKWISE): the tutorial triangle,
    a back face by Vulkan's default, faces the viewer and survives --cull; a GL triangle the
    other way round by GL's rule likewise; and a pipeline pass takes front_face = "cw"."""
    vert, frag = _write(tmp_path, "tri.vert", TRIANGLE), _write(tmp_path, "tri.frag", SHADE)
    inside, area = _vulkan_coverage(64)
    assert area < 0  # clockwise on a Vulkan window: the tutorial sets VK_FRONT_FACE_CLOCKWISE
    for face, front in (("ccw", False), ("cw", True)):
        out = tmp_path / f"{face}.png"
        assert main(["render", vert, frag, "--size", "64", "--set", "Push.z=0.25", "--set", "Push.order=0",
                     "--front-face", face, "--cull", "-o", str(out)]) == 0  # fmt: skip
        kept = _picture(out)[..., :3].max(axis=-1)[inside] > 0
        assert kept.all() == front and (~kept).all() == (not front), face
    gl = _write(tmp_path, "cw.glsl", "-- Vertex\n#version 330 core\n"
                "const vec2 p[3] = vec2[](vec2(-0.5, -0.5), vec2(0.0, 0.5), vec2(0.5, -0.5));\n"
                "void main() { gl_Position = vec4(p[gl_VertexID], 0.0, 1.0); }\n"
                "-- Fragment\n#version 330 core\nout vec4 c;\n"
                "void main() { c = vec4(gl_FrontFacing ? 1.0 : 0.25, 0.0, 0.0, 1.0); }\n")  # fmt: skip
    for face, red in (("ccw", 64), ("cw", 255)):  # clockwise on GL's y-up screen
        out = tmp_path / f"gl_{face}.npy"
        assert (
            main(
                [
                    "render",
                    gl,
                    "--mesh",
                    "vertices:3",
                    "--size",
                    "8",
                    "--front-face",
                    face,
                    "-o",
                    str(out),
                ]
            )
            == 0
        )
        assert np.load(out)[3, 4, 0] == red, face
    (tmp_path / "p.toml").write_text('size = [8, 8]\n[[pass]]\nname = "p"\neffect = "cw.glsl"\n'
                                     'mesh = "vertices:3"\nfront_face = "cw"\noutputs = { c = "rgba8" }\n')  # fmt: skip
    out = tmp_path / "pipe.npy"
    assert main(["render", str(tmp_path / "p.toml"), "-o", str(out)]) == 0
    assert np.load(out)[3, 4, 0] == 255
    capsys.readouterr()


TESS = {
    "t.vert": "#version 450\nlayout(location = 0) in vec3 in_Position;\n"
    "void main() { gl_Position = vec4(in_Position, 1.0) + 0.0 * float(gl_VertexIndex); }\n",
    "t.tesc": "#version 450\nlayout(vertices = 4) out;\nvoid main() {\n"
    "    gl_out[gl_InvocationID].gl_Position = gl_in[gl_InvocationID].gl_Position;\n"
    "    for (int i = 0; i < 4; ++i) gl_TessLevelOuter[i] = 2.0;\n"
    "    gl_TessLevelInner[0] = 2.0; gl_TessLevelInner[1] = 2.0;\n}\n",
    "t.tese": "#version 450\nlayout(quads, equal_spacing, ccw) in;\n"
    "void main() { gl_Position = vec4(gl_TessCoord.xy * 1.6 - 0.8, 0.0, 1.0); }\n",
    "t.frag": "#version 450\nlayout(location = 0) out vec4 o;\n"
    "void main() { o = vec4(gl_FrontFacing ? 1.0 : 0.25, 0.0, 0.0, 1.0); }\n",
}


def test_vulkans_tessellation_domain_winds_as_vulkan_says(gpu, tmp_path, capsys):
    """Vulkan's tessellation domain has its origin at the upper left: `ccw` output there with
    positions from gl_TessCoord is counter-clockwise on a Vulkan window, a front face; GL's
    domain (lower left) with the same text is front-facing too. Without turning the winding
    over, the Vulkan shader's triangles were all back faces (and --cull drew nothing)."""
    for gl in (False, True):
        files = []
        for name, text in TESS.items():
            if gl:  # the same stages as GL GLSL
                text = text.replace("#version 450", "#version 410 core").replace(
                    " + 0.0 * float(gl_VertexIndex)", "").replace("layout(location = 0) in", "in")  # fmt: skip
            files.append(_write(tmp_path, ("gl_" if gl else "") + name, text))
        out = tmp_path / f"t{gl}.npy"
        assert main(["render", *files, "--mesh", "quad", "--size", "16", "-o", str(out)]) == 0
        red = np.load(out)[..., 0]
        assert set(np.unique(red)) == {0, 255}, (gl, np.unique(red))  # background and front faces
    capsys.readouterr()


def test_an_array_of_samplers_that_would_overlap_another_gl_binding_is_refused(
    gpu, tmp_path, capsys
):
    """Vulkan gives `texs[4]` at binding 14 one binding; GL gives its elements units 14..17, and
    set 1 binding 0 is GL 16: element 2 sampled the other texture, exit 0."""
    frag = _write(tmp_path, "a.frag", "#version 450\nlayout(set = 0, binding = 14) uniform sampler2D texs[4];\n"
                  "layout(set = 1, binding = 0) uniform sampler2D other;\nlayout(location = 0) out vec4 o;\n"
                  "void main() { o = texture(texs[2], vec2(0.5)) + texture(other, vec2(0.5)); }\n")  # fmt: skip
    assert main(["check", frag]) == 1
    err = capsys.readouterr().err
    assert (
        f"{frag}:2: error: set = 0, binding = 14: an array of 4 takes GL bindings 14..17" in err
    ), err
    assert "set = 1, binding = 0 is GL binding 16, inside it" in err
    one = _write(tmp_path, "b.frag", "#version 450\nlayout(set = 0, binding = 0) uniform sampler2D texs[2];\n"
                 "layout(set = 0, binding = 1) uniform sampler2D other;\nlayout(location = 0) out vec4 o;\n"
                 "void main() { o = texture(texs[1], vec2(0.5)) + texture(other, vec2(0.5)); }\n")  # fmt: skip
    assert main(["check", one]) == 1  # one set, still an overlap: binding 1 is texs[1]'s unit
    assert "an array of 2 takes GL bindings 0..1" in capsys.readouterr().err


def test_a_pipeline_that_mixes_vulkan_and_gl_passes_keeps_the_picture_upright(
    gpu, tmp_path, capsys
):
    """A Vulkan pass keeps its rows top first, a GL pass bottom first: a GL pass that sampled a
    Vulkan pass's output by gl_FragCoord showed it upside down (and the reverse); the rows are
    turned over between them now, so every pass's picture is the same way up."""
    from PIL import Image

    (tmp_path / "vk.frag").write_text(
        "#version 450\nlayout(location = 0) out vec4 colour;\n"
        "layout(push_constant) uniform P { float edge; } pc;\n"
        "void main() { colour = gl_FragCoord.y < pc.edge ? vec4(1, 0, 0, 1) : vec4(0, 0, 1, 1); }\n")  # fmt: skip
    (tmp_path / "gl.frag").write_text(
        "#version 330 core\nuniform sampler2D source;\nuniform vec2 size;\nout vec4 colour;\n"
        "void main() { colour = texture(source, gl_FragCoord.xy / size); }\n")  # fmt: skip
    (tmp_path / "vkshow.frag").write_text(
        "#version 450\nlayout(set = 0, binding = 0) uniform sampler2D source;\n"
        "layout(location = 0) out vec4 colour;\n"
        "void main() { colour = texelFetch(source, ivec2(gl_FragCoord.xy), 0); }\n")  # fmt: skip
    head = 'size = [16, 16]\nuniforms = { "P.edge" = 4.0, size = [16.0, 16.0] }\n'
    vk_gl = (head + 'output = "show.colour"\n[[pass]]\nname = "gen"\neffect = "vk.frag"\n'
             'outputs = { colour = "rgba8" }\n[[pass]]\nname = "show"\neffect = "gl.frag"\n'
             'inputs = { source = "gen.colour" }\noutputs = { colour = "rgba8" }\n')  # fmt: skip
    (tmp_path / "vk_gl.toml").write_text(vk_gl)
    (tmp_path / "vk_gl_vk.toml").write_text(
        vk_gl.replace('output = "show.colour"', 'output = "again.colour"')
        + '[[pass]]\nname = "again"\neffect = "vkshow.frag"\ninputs = { source = "show.colour" }\n'
        'outputs = { colour = "rgba8" }\n')  # fmt: skip
    want = np.zeros((16, 16), bool)
    want[:4] = True  # gl_FragCoord.y < 4 in Vulkan: the top four rows
    for name in ("vk_gl", "vk_gl_vk"):
        out = tmp_path / f"{name}.png"
        assert main(["render", str(tmp_path / f"{name}.toml"), "-o", str(out)]) == 0, name
        np.testing.assert_array_equal(np.asarray(Image.open(out))[..., 0] > 127, want, err_msg=name)
    capsys.readouterr()


def test_a_vulkan_link_error_points_at_the_users_line(gpu, tmp_path, capsys):
    """A type mismatch between stages was placed at `<SPIRV-Cross of lk.frag>:4`, a text the
    user never sees; it names the user's declaration now (lk.frag:2)."""
    vert = _write(tmp_path, "lk.vert", "#version 450\nlayout(location = 0) out vec3 vColour;\n"
                  "void main() { vColour = vec3(1.0);\n"
                  "  gl_Position = vec4(0.0, 0.0, 0.0, 1.0) + 0.0 * float(gl_VertexIndex); }\n")  # fmt: skip
    frag = _write(tmp_path, "lk.frag", "#version 450\nlayout(location = 0) in vec4 vColour;\n"
                  "layout(location = 0) out vec4 o;\nvoid main() { o = vColour; }\n")  # fmt: skip
    assert main(["check", vert, frag]) == 1
    err = capsys.readouterr().err
    assert "SPIRV-Cross of" not in err, err
    assert f"{frag}:2: error:" in err or f"{vert}:2: error:" in err, (
        err
    )  # the driver picks the stage
