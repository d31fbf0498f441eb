"""What a user sees and touches: values read back as GL holds them, messages, quiet mode."""

from __future__ import annotations

import numpy as np
import pytest

import glslkit as gk

VALUES = """#version 330 core
-- Vertex
void main() { gl_Position = vec4(0.0); }
-- Fragment
uniform float gain;
uniform int count;
uniform vec3 tint;
uniform mat2 m;
uniform sampler2D tex;
out vec4 c;
void main() { c = texture(tex, vec2(0.5)) * gain * float(count) + vec4(tint, m[0][1]); }
"""


def test_a_uniform_reads_back_what_gl_holds(gpu):
    with gpu.effect(source=VALUES) as fx, gpu.texture((1, 1), "rgba8") as tex:
        fx["gain"] = 1  # an int for a float uniform
        fx["count"] = 3
        fx["tint"] = np.array([0.5, 0.25, 2])
        fx["m"] = [1, 2, 3, 4]
        fx["tex"] = tex
        assert fx["gain"] == 1.0 and isinstance(fx["gain"], float)
        assert fx["count"] == 3 and isinstance(fx["count"], int)
        assert fx["tint"] == pytest.approx((0.5, 0.25, 2.0))
        assert fx["m"] == pytest.approx((1.0, 2.0, 3.0, 4.0))  # flat, column-major
        assert fx["tex"] is tex
        with pytest.raises(gk.UniformError, match="gian|gain"):
            fx["gian"]


TOY = "void mainImage(out vec4 o, in vec2 f) { o = vec4(f / iResolution.xy, 0.0, 1.0); }\n"


def test_quiet_keeps_results_and_errors_and_drops_notes(gpu, tmp_path, capsys):
    from glslkit.cli import main

    toy = tmp_path / "toy.glsl"
    toy.write_text(TOY)
    out = tmp_path / "o.png"
    assert main(["render", str(toy), "--size", "8", "-o", str(out)]) == 0
    loud = capsys.readouterr()
    assert "note: " in loud.err and "Shadertoy" in loud.err
    assert "(8x8, 1 primitive, " in loud.out  # one, not "1 primitives"
    assert main(["render", str(toy), "--size", "8", "-q", "-o", str(out)]) == 0
    quiet = capsys.readouterr()
    assert quiet.err == "" and "wrote" in quiet.out
    toy.write_text(TOY.replace("f / iResolution", "f / iResolutionn"))
    assert main(["render", str(toy), "-q", "-o", str(out)]) == 1
    assert "iResolutionn" in capsys.readouterr().err  # errors still say what is wrong


def test_a_missing_optional_package_is_exit_3_everywhere(gpu, tmp_path, capsys, monkeypatch):
    """MP4 without imageio, a mesh file without trimesh, --cluster without Ray: one code (3,
    as a missing driver), each message with the line that installs it."""
    import builtins

    from glslkit.cli import main

    real = builtins.__import__

    def without(*names):
        def fake(name, *args, **kwargs):
            if name.split(".")[0] in names:
                raise ImportError(f"No module named {name!r}")
            return real(name, *args, **kwargs)

        return fake

    toy = tmp_path / "toy.glsl"
    toy.write_text(TOY)
    monkeypatch.setattr(builtins, "__import__", without("imageio", "imageio_ffmpeg"))
    assert (
        main(["render", str(toy), "--size", "8", "--frames", "2", "-o", str(tmp_path / "a.mp4")])
        == 3
    )
    assert "pip install 'glslkit[video]'" in capsys.readouterr().err
    monkeypatch.setattr(builtins, "__import__", without("trimesh"))
    ply = tmp_path / "m.ply"
    ply.write_text("ply\nformat ascii 1.0\nend_header\n")
    ico = "examples/icosphere.glsl"
    assert main(["render", ico, "--mesh", str(ply), "-o", str(tmp_path / "m.png")]) == 3
    assert "pip install 'glslkit[mesh]'" in capsys.readouterr().err
    monkeypatch.setattr(builtins, "__import__", without("ray"))
    code = main(["render", str(toy), "--size", "8", "--frames", "2", "--cluster", "local",
                 "-o", str(tmp_path / "c.gif")])  # fmt: skip
    assert code == 3
    assert "pip install 'glslkit[cluster]'" in capsys.readouterr().err


def test_a_long_demo_shows_progress_unless_quiet(gpu, tmp_path, capsys):
    from glslkit.cli import main

    args = ["demo", "particles", "--count", "500", "--steps", "2", "--frames", "4", "--size", "32",
            "-o", str(tmp_path)]  # fmt: skip
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "particles: compute steps 2/2" in err and "particles: animation frames 4/4" in err
    assert main([*args, "-q"]) == 0
    assert "frames" not in capsys.readouterr().err


def test_depth_is_shown_stretched_over_what_was_drawn():
    from glslkit.images import display

    d = np.ones((4, 6), np.float32)  # the cleared background
    d[1:3, 1:5] = np.linspace(0.98, 0.99, 8).reshape(2, 4)  # what was drawn: a narrow range
    rgb, how = display(d, "gbuffer.depth")
    assert rgb.shape == (4, 6, 3)
    assert rgb[1, 1, 0] == 0.0 and rgb[2, 4, 0] == 1.0  # near black, far white
    assert (rgb[0] == 1.0).all()  # background white
    assert "0.98..0.99" in how and "black..white" in how


def test_floats_are_stretched_and_bad_values_marked():
    from glslkit.images import display

    v = np.array([[[-2.0], [0.0]], [[2.0], [np.nan]]], np.float32)
    rgb, how = display(v, "value")
    np.testing.assert_allclose(rgb[0, 0], 0.0)
    np.testing.assert_allclose(rgb[0, 1], 0.5)
    np.testing.assert_allclose(rgb[1, 0], 1.0)
    np.testing.assert_allclose(rgb[1, 1], (1.0, 0.0, 1.0))  # NaN in magenta
    assert "-2..2" in how and "1 NaN/inf" in how
    assert display(np.zeros((2, 2, 4), np.uint8))[1] == "8-bit"


def test_the_live_page_shows_depth_stretched_and_says_how(gpu):
    from glslkit.live import LiveSession
    from glslkit.scene import Job

    session = LiveSession(gpu, Job.make("examples/icosphere.glsl", size=32))
    try:
        session.poll()
        frame = session.render()
        assert frame is not None
        depth = frame.images["depth"][..., 0]
        assert depth.min() == 0 and depth.max() == 255  # the sphere spans black..white
        assert session.state()["shown"]["depth"].startswith("depth 0.")
    finally:
        session.close()


LIT = """#version 330 core
-- Vertex
layout(location = 0) in vec3 position;
uniform mat4 mvp;
void main() { gl_Position = mvp * vec4(position, 1.0); }
-- Fragment
out vec4 colour;
void main() { colour = vec4(0.2, 0.4, 0.8, 1.0); }  // no .5 ties: 51, 102, 204
"""


def test_the_wireframe_is_an_overlay_in_one_colour_over_the_shaded_picture(gpu, tmp_path):
    from glslkit.scene import Job, Scene
    from glslkit.source import WIRE_COLOUR

    fx = tmp_path / "lit.glsl"
    fx.write_text(LIT)
    base = {"mesh": "cube", "size": 64}
    with Scene(gpu, Job.make(str(fx), **base)) as s:
        plain = s.render().color
    with Scene(gpu, Job.make(str(fx), wireframe=True, **base)) as s:
        wired = s.render().color
    with Scene(gpu, Job.make(str(fx), wireframe_own=True, **base)) as s:
        own = s.render().color
    amber = (np.asarray(WIRE_COLOUR[:3]) * 255 + 0.5).astype(np.uint8)
    lines = (wired[..., :3] == amber).all(-1)
    assert lines.sum() > 50  # the cube's edges are drawn
    np.testing.assert_array_equal(wired[~lines], plain[~lines])  # the rest is the shaded picture
    blue = (plain[..., :3] == (51, 102, 204)).all(-1)
    assert (lines & blue).any()  # lines over the faces, not only beside them
    # the effect's own fragments on the edges alone: blue lines on the background
    own_lines = (own[..., :3] == (51, 102, 204)).all(-1)
    assert own_lines.any() and own_lines.sum() < blue.sum() / 2


def test_objects_show_themselves_in_a_notebook(gpu, tmp_path):
    """Target, Texture, a scene Frame, a pipeline and a capture have _repr_png_: PNG bytes of
    what they hold, decoded back to the picture."""
    import io

    from PIL import Image

    from glslkit.pipeline import Pass, Pipeline
    from glslkit.scene import Job, Scene

    def decoded(data: bytes) -> np.ndarray:
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))

    fx = tmp_path / "lit.glsl"
    fx.write_text(LIT)
    with Scene(gpu, Job.make(str(fx), mesh="cube", size=32)) as s:
        frame = s.render()
        np.testing.assert_array_equal(decoded(frame._repr_png_()), frame.color[..., :3])
        np.testing.assert_array_equal(decoded(s.target._repr_png_()), frame.color[..., :3])
    values = np.linspace(0, 4, 12, dtype=np.float32).reshape(3, 4)
    with gpu.texture((4, 3), "r32f", values) as tex:
        grey = decoded(tex._repr_png_())[..., 0]
        assert grey[0, 3] == 255 and grey[2, 0] == 0  # stretched 0..4, upright: y = 2 on top
    with gpu.effect(source=LIT) as lit, gpu.target((16, 16)) as t:
        cap = t.capture(lit, gk.meshes.cube(), uniforms={"mvp": np.eye(4)})
        assert decoded(cap._repr_png_()).max() > 0
    with gpu.effect(source=LIT) as lit, Pipeline(gpu, (16, 16)) as pipe:
        assert pipe._repr_png_() is None  # nothing run yet
        pipe.add(Pass("cube", lit, mesh=gk.meshes.cube(), outputs={"colour": "rgba8"},
                      uniforms={"mvp": np.eye(4)}))  # fmt: skip
        pipe.run()
        np.testing.assert_array_equal(decoded(pipe._repr_png_()), pipe.read("cube.colour")[..., :3])


@pytest.mark.slow
def test_bench_life_plots_with_matplotlib(gpu, tmp_path, capsys):
    pytest.importorskip("matplotlib", reason="make test installs matplotlib (the plot extra)")
    from PIL import Image

    from glslkit.cli import main

    png = tmp_path / "life.png"
    assert main(["bench", "life", "--size", "32", "--steps", "2", "--plot", str(png)]) == 0
    img = np.asarray(Image.open(png).convert("RGB"))
    assert img.shape[0] > 200 and img.shape[1] > 400
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 8  # bars in colours, not a blank page
    capsys.readouterr()


def test_members_of_a_block_without_an_instance_are_set_by_their_bare_names(gpu, tmp_path):
    from glslkit.cli import main

    fx = tmp_path / "anon.glsl"
    fx.write_text("#version 330 core\nlayout(std140) uniform Scene { vec4 tint; float exposure; };\n"
                  "-- Vertex\nin vec3 in_Position;\nvoid main() { gl_Position = vec4(in_Position, 1.0); }\n"
                  "-- Fragment\nout vec4 c;\nvoid main() { c = tint * exposure; }\n")  # fmt: skip
    out = tmp_path / "a.npy"
    assert main(["render", str(fx), "--mesh", "fullscreen", "--set", "tint=1,0.5,0,1",
                 "--set", "exposure=0.5", "--size", "4", "-q", "-o", str(out)]) == 0  # fmt: skip
    np.testing.assert_allclose(np.load(out)[0, 0] / 255, [0.5, 0.25, 0.0, 0.5], atol=1 / 255)


def test_a_block_buffer_holds_every_element_of_a_runtime_array(gpu):
    from glslkit.layout import block_layouts

    layout = block_layouts("layout(std430) buffer P { float dt; vec2 positions[]; };", "p.glsl")[0]
    values = {"dt": 0.5, "positions": np.arange(20, dtype=np.float32).reshape(10, 2)}
    with gpu.block_buffer(layout, values) as bb:
        back = bb.read()
    assert back["dt"] == 0.5
    np.testing.assert_array_equal(np.asarray(back["positions"])[:10], values["positions"])


def test_bindings_are_checked_and_take_effect_after_a_draw(gpu):
    src = """#version 330 core
-- Vertex
layout(location = 0) in vec3 position;
uniform mat4 xf;
void main() { gl_Position = xf * vec4(position, 1.0); }
-- Fragment
out vec4 c;
void main() { c = vec4(1.0); }
"""
    with gpu.effect(source=src) as fx, gpu.target((16, 16)) as t:
        with pytest.raises(gk.UniformError, match="no such role.*did you mean 'mvp'"):
            fx.bindings["xf"] = "mvpp"
        fx["xf"] = np.zeros((4, 4))  # everything collapses to a point: nothing drawn
        t.clear()
        t.draw(fx, gk.meshes.cube())
        assert t.read()[..., 0].max() == 0
        fx.unset("xf")
        fx.bindings["xf"] = "identity"  # after a draw: the next draw fills it by its role
        t.clear()
        t.draw(fx, gk.meshes.fullscreen())
        assert t.read()[..., 0].min() == 255


def test_an_unbound_sampler_warns_at_the_users_line(gpu):
    import warnings

    src = "#version 330 core\nuniform sampler2D tex;\nout vec4 c;\nvoid main() { c = texture(tex, vec2(0.5)); }\n"
    with gpu.effect(source=src) as fx, gpu.target((4, 4)) as t:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            t.draw(fx, gk.meshes.fullscreen())
    hit = [w for w in caught if issubclass(w.category, gk.GlslkitWarning)]
    assert hit and "tex" in str(hit[0].message)
    assert hit[0].filename == __file__  # this test's line, not glslkit's


def test_the_overlay_takes_a_fragment_only_block(gpu, tmp_path):
    from glslkit.cli import main

    fx = tmp_path / "blk.glsl"
    fx.write_text("#version 330 core\n-- Vertex\nlayout(location = 0) in vec3 position;\nuniform mat4 mvp;\n"
                  "void main() { gl_Position = mvp * vec4(position, 1.0); }\n-- Fragment\n"
                  "layout(std140) uniform Material { vec4 tint; };\nout vec4 c;\nvoid main() { c = tint; }\n")  # fmt: skip
    for flag in ("--wireframe", "--wireframe-own"):
        assert main(["render", str(fx), "--mesh", "cube", "--set", "Material.tint=1,0,0,1", flag,
                     "--size", "16", "-q", "-o", str(tmp_path / "o.png")]) == 0  # fmt: skip


def test_a_wireframe_of_a_full_screen_triangle_says_it_shows_nothing(gpu, tmp_path, capsys):
    from glslkit.cli import main

    toy = tmp_path / "toy.glsl"
    toy.write_text(TOY)
    assert (
        main(["render", str(toy), "--wireframe", "--size", "8", "-o", str(tmp_path / "o.png")]) == 0
    )
    assert "this wireframe shows nothing" in capsys.readouterr().err


def test_a_capture_needs_nothing_only_the_fragment_shader_reads(gpu, tmp_path, capsys):
    """A texture and a uniform declared in shared text but read by the fragment shader alone:
    the driver says so (GL_REFERENCED_BY_*), and a capture, which never rasterizes, runs
    without them; a render still asks for both."""
    from glslkit.cli import main

    fx = tmp_path / "wtex.glsl"
    fx.write_text("#version 330 core\nuniform sampler2D tex;\nuniform float level;\n-- Vertex\n"
                  "layout(location = 0) in vec3 position;\nout vec3 pos;\n"
                  "void main() { pos = position; gl_Position = vec4(position, 1.0); }\n"
                  "-- Fragment\nin vec3 pos;\nout vec4 c;\nvoid main() { c = texture(tex, pos.xy) * level; }\n")  # fmt: skip
    assert main(["capture", str(fx), "--mesh", "cube", "-q", "-o", str(tmp_path / "c.npz")]) == 0
    assert "12 triangles" in capsys.readouterr().out
    assert main(["render", str(fx), "--mesh", "cube", "-o", str(tmp_path / "o.png")]) == 1
    assert "sampler2D tex has nothing bound" in capsys.readouterr().err


def test_textures_refuse_what_their_sampler_would_misread(gpu, tmp_path, capsys):
    """An r32f texture on an isampler2D reads float bits as integers in GL: refused by name; an
    8-bit texture given floats 0..1 scales them (0.5 -> 128), out-of-range integers refused;
    a 3D texture past the driver's limit or of 0 layers refused; a grey PNG samples grey."""
    from PIL import Image

    from glslkit.cli import main

    src = "#version 330 core\nuniform isampler2D s;\nout ivec4 c;\nvoid main() { c = texelFetch(s, ivec2(0), 0); }\n"
    with (
        gpu.effect(source=src) as fx,
        gpu.texture((2, 2), "r32f", np.ones((2, 2), np.float32)) as tex,
    ):
        with pytest.raises(gk.UniformError, match="isampler2D, which reads signed integers"):
            fx["s"] = tex
    with gpu.texture((2, 1), "rgba8", np.full((1, 2, 4), 0.5, np.float32)) as t8:
        assert (t8.read() == 128).all()
    with pytest.raises(gk.InputError, match="holds 0..255; the array has 0..300"):
        gpu.texture((2, 1), "r8", np.array([[0, 300]]))
    limit = gpu.caps.limit("GL_MAX_3D_TEXTURE_SIZE")
    with pytest.raises(gk.InputError, match="this driver allows sides up to"):
        gpu.texture_stack("3d", np.zeros((1, 1, limit + 1, 4), np.uint8))
    with pytest.raises(gk.InputError, match="at least 1"):
        gpu.texture_stack("2d_array", np.zeros((0, 4, 4, 4), np.uint8))
    Image.fromarray(np.full((2, 2), 200, np.uint8)).save(tmp_path / "grey.png")
    fx2 = tmp_path / "g.frag"
    fx2.write_text(
        "#version 330 core\nuniform sampler2D src;\nout vec4 c;\nvoid main() { c = texelFetch(src, ivec2(0), 0); }\n"
    )
    out = tmp_path / "g.npy"
    assert main(["render", str(fx2), "--texture", f"src={tmp_path / 'grey.png'}", "--size", "1",
                 "-q", "-o", str(out)]) == 0  # fmt: skip
    assert np.load(out)[0, 0].tolist() == [200, 200, 200, 255]


def test_a_role_of_the_wrong_type_is_refused(gpu, tmp_path, capsys):
    from glslkit.cli import main

    fx = tmp_path / "lv.frag"
    fx.write_text(
        "#version 330 core\nuniform float level;\nout vec4 c;\nvoid main() { c = vec4(level); }\n"
    )
    assert (
        main(
            ["render", str(fx), "--bind", "level=mvp", "--size", "4", "-o", str(tmp_path / "o.png")]
        )
        == 1
    )
    assert "--bind level=mvp: mvp is a mat4; level is a float" in capsys.readouterr().err


def test_a_layered_image_as_png_is_refused_before_any_work(gpu, tmp_path, capsys):
    from glslkit.cli import main

    comp = tmp_path / "vol.comp"
    comp.write_text("#version 430\nlayout(local_size_x = 1) in;\nlayout(rgba8) uniform writeonly image3D vol;\n"
                    "void main() { imageStore(vol, ivec3(gl_GlobalInvocationID), vec4(1.0)); }\n")  # fmt: skip
    assert (
        main(
            [
                "dispatch",
                str(comp),
                "--image",
                "vol=4x4x2:rgba8",
                "--out",
                f"vol={tmp_path / 'v.png'}",
            ]
        )
        == 2
    )
    assert "save it as .npy" in capsys.readouterr().err and not list(tmp_path.glob("*.png"))


def test_data_attachments_keep_their_values_under_the_overlay_and_constants_show(gpu):
    from glslkit.images import display

    rgb, how = display(np.ones((2, 2, 4), np.float32), "value")
    assert (rgb == 1.0).all() and "every value 1" in how  # shown as itself, not black
    encoded = np.full((2, 2, 4), 0.75, np.float32)
    assert (
        display(encoded, "normal")[1] != "n * 0.5 + 0.5"
    )  # already 0..1: stretched, not re-encoded


def test_the_notebook_view_follows_set_and_says_when_nothing_loads(gpu, tmp_path):
    pytest.importorskip("ipywidgets", reason="make test installs ipywidgets")
    import glslkit.notebook as gkn

    v = gkn.view("examples/icosphere.glsl", gpu=gpu, size=32)
    v.set("innerTess", 6.0)
    assert v.controls["innerTess"].value == 6.0  # the slider follows
    v.close()
    v.close()  # twice is fine
    with pytest.raises(gk.InputError, match="closed"):
        v.set("innerTess", 2.0)
    broken = tmp_path / "broken.frag"
    broken.write_text("#version 330 core\nout vec4 c;\nvoid main() { c = vec4(oops); }\n")
    with pytest.raises(gk.InputError, match="broken.frag:3"):
        gkn.view(str(broken), gpu=gpu, size=8)


def test_a_runtime_sized_array_of_no_elements_has_length_zero(gpu):
    from glslkit.layout import block_layouts

    src = ("#version 430\nlayout(local_size_x = 1) in;\n"
           "layout(std430) buffer Particles { float dt; vec2 positions[]; };\n"
           "void main() { dt = float(positions.length()); }\n")  # fmt: skip
    layout = block_layouts("layout(std430) buffer Particles { float dt; vec2 positions[]; };", "p")[
        0
    ]
    with gpu.effect(source=src) as fx:
        for n in (0, 1, 3):
            with gpu.block_buffer(layout, {"dt": -1.0, "positions": np.zeros((n, 2))}) as bb:
                fx.bind_block("Particles", bb)
                fx.dispatch(1)
                assert bb.read()["dt"] == n  # the shader's positions.length()
