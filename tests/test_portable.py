"""What GL leaves to the driver, glslkit fixes: storage made without data starts clean, and the
texture-unit shadow never mistakes a reused GL name for the texture it used to name. llvmpipe
happens to zero new storage and never reuses names, so these pin the contract for a GPU
driver, where both differ."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import glslkit as gk
from glslkit.gpu._target import FORMATS


def _fill(fmt: str) -> np.ndarray:
    comps, _, ndtype = FORMATS[fmt]
    shape = (8, 8) if comps == 1 else (8, 8, comps)
    return np.full(shape, 3, np.dtype(ndtype))


@pytest.fixture(params=["now", "gl42"])
def driver(gpu, request):
    """The context as it is, and as a GL 4.0-4.2 driver (no glClearTexImage nor glClearBufferData): the fallbacks."""
    if request.param == "now":
        yield gpu
        return
    real = gpu.caps
    gpu._caps = dataclasses.replace(real, version=(4, 2))
    try:
        yield gpu
    finally:
        gpu._caps = real


@pytest.mark.parametrize(
    "fmt", ["rgba8", "rgb8", "r16f", "rgba32f", "r8ui", "r32ui", "rgba32i", "rgba16ui"]
)
def test_a_texture_made_without_data_reads_zeros(driver, fmt):
    old = driver.texture((8, 8), fmt, _fill(fmt))  # leave something behind for the next one
    old.release()
    with driver.texture((8, 8), fmt) as t:
        got = t.read()
    assert got.shape[:2] == (8, 8)
    assert not got.any(), fmt
    if FORMATS[fmt][1][0] in "iu":
        with pytest.raises(gk.InputError, match="no mipmaps"):
            driver.texture((8, 8), fmt, mipmaps=True)
        return
    with driver.texture((8, 8), fmt, mipmaps=True) as t:  # mipmaps built from the clean level
        assert not t.read().any()


def test_a_depth_texture_starts_at_the_far_plane(driver):
    with driver.depth_texture((8, 8)) as d:
        np.testing.assert_array_equal(d.read(), np.ones((8, 8, 1), np.float32))


def test_a_depth_texture_is_ready_to_draw_into_without_a_clear(gpu):
    src = """#version 330 core
-- Vertex
in vec3 position;
void main() { gl_Position = vec4(position.xy, 0.5, 1.0); }
-- Fragment
out vec4 color;
void main() { color = vec4(1.0); }
"""
    with (
        gpu.effect(source=src) as fx,
        gpu.texture((8, 8), "rgba8") as color,
        gpu.depth_texture((8, 8)) as depth,
        gpu.target_for(color, depth=depth) as t,
    ):
        t.draw(fx, gk.meshes.fullscreen())
        assert (t.read()[..., 0] == 255).all()  # depth 0.5 passes "less" against 1.0 everywhere
        np.testing.assert_allclose(depth.read(), 0.75, atol=1e-6)  # (0.5 + 1) / 2 in window space


def test_a_buffer_of_a_size_reads_zeros(driver):
    old = driver.buffer(np.full(256, 0xFFFFFFFF, np.uint32))
    old.release()
    with driver.buffer(size=1024) as b:
        assert not np.frombuffer(b.read(), np.uint8).any()


def test_the_unit_shadow_rebinds_a_texture_that_took_a_freed_name(gpu):
    """A texture freed behind the shadow, and a new one given its GL name (NVIDIA reuses the
    lowest free name): the new one must still be bound."""
    with gpu.texture((4, 4), "rgba8") as first:
        gpu.state.use_texture(3, first)

        class SameName:  # what a new texture with the freed name looks like to the shadow
            calls: list[int] = []

            class tex:
                glo = first.tex.glo

                @staticmethod
                def use(unit: int) -> None:
                    SameName.calls.append(unit)

        gpu.state.use_texture(3, SameName)
        assert SameName.calls == [3]
        gpu.state.use_texture(3, SameName)  # bound now: no second call
        assert SameName.calls == [3]
    gpu.state.forget()


def _gl_objects(gpu) -> tuple[int, int]:
    gl = gpu.gl
    top = gl.names_from()[0] + 64
    return (sum(bool(gl.glIsProgram(n)) for n in range(1, top)),
            sum(bool(gl.glIsShader(n)) for n in range(1, top)))  # fmt: skip


@pytest.mark.parametrize("broken", [
    "-- Vertex\nvoid main() { gl_Position = vec4(0.0); }\n-- Fragment\nout vec4 c;\nvoid main() { c = vec4(nope); }\n",
    "-- Vertex\nout vec3 v;\nvoid main() { gl_Position = vec4(0.0); }\n-- Fragment\nin vec4 v;\nout vec4 c;\nvoid main() { c = v; }\n",
    "layout(local_size_x = 1) in;\nvoid main() { nope(); }\n",
], ids=["compile", "link", "compute"])  # fmt: skip
def test_a_failed_build_leaves_no_program_or_shader_behind(gpu, broken):
    """moderngl keeps the program and shaders of a failed build; the live view rebuilds every
    broken save, so they would pile up."""
    before = _gl_objects(gpu)
    for _ in range(10):
        with pytest.raises(gk.ShaderError):
            gpu.effect(source="#version 430\n" + broken)
    assert _gl_objects(gpu) == before
