"""Every Life variant against the numpy reference; oscillators, gliders, RLE."""

from __future__ import annotations

import numpy as np
import pytest

from glslkit import life
from glslkit.errors import InputError

GPU_VARIANTS = ["fetch", "gather", "gather4", "compute", "packed"]


def _reference(board: np.ndarray, steps: int, wrap: bool) -> np.ndarray:
    for _ in range(steps):
        board = life.step_numpy(board, wrap)
    return board


@pytest.mark.parametrize("variant", GPU_VARIANTS)
@pytest.mark.parametrize("shape", [(64, 64), (61, 97), (1, 1), (2, 3), (33, 65), (128, 32)])
@pytest.mark.parametrize("wrap", [True, False])
def test_variant_equals_numpy(gpu, variant, shape, wrap):
    for seed in (0, 1):
        board = life.soup(shape, seed=seed)
        with life.make(variant, gpu, board, wrap=wrap) as sim:
            done = 0
            for steps in (1, 1, 48):  # states after 1, 2 and 50 steps
                sim.step(steps)
                done += steps
                np.testing.assert_array_equal(
                    sim.state, _reference(board, done, wrap), err_msg=f"after {done} steps"
                )


@pytest.mark.parametrize(
    "options",
    [
        {"kernel": "wave", "gens": 8, "band": 16},
        {"kernel": "wave", "gens": 5, "band": 7, "bands": 3},
        {"kernel": "wave", "gens": 31, "band": 64, "bands": 1},
        {"kernel": "multi"},
        {"kernel": "single"},
    ],
)
@pytest.mark.parametrize("shape", [(64, 64), (50, 96), (128, 512), (40, 1024), (19, 100)])
@pytest.mark.parametrize("wrap", [True, False])
def test_every_packed_kernel_equals_numpy(gpu, options, shape, wrap):
    """The GPU's register-wave kernel (here with its shared-memory exchange, as on llvmpipe),
    the shared-memory bands and one generation a dispatch, at step counts that are and are not
    multiples of the generations a dispatch advances."""
    from glslkit.life._gpu import PackedLife

    board = life.soup(shape, seed=5)
    with PackedLife(gpu, board, wrap, **options) as sim:
        done = 0
        for steps in (1, options.get("gens", 16), 23):
            sim.step(steps)
            done += steps
            np.testing.assert_array_equal(
                sim.state, _reference(board, done, wrap), err_msg=f"{sim.kernel} after {done} steps"
            )


@pytest.mark.parametrize("shape", [(48, 64), (20, 36)])
def test_compute_takes_the_byte_kernel_when_rows_hold_whole_quads(gpu, shape):
    board = life.soup(shape, seed=2)
    with life.make("compute", gpu, board) as sim:
        assert type(sim).__name__ == ("ComputeLife" if shape[1] % 16 == 0 else "ComputeImageLife")
        sim.step(9)
        np.testing.assert_array_equal(sim.state, _reference(board, 9, True))


def test_a_variant_that_fails_to_build_leaks_nothing(gpu):
    """The buffers are made before the kernel compiles; a kernel the driver refuses (a work
    group larger than it allows) must not leave them behind (the gl fixture counts)."""
    from glslkit.errors import ShaderError
    from glslkit.life._gpu import PackedLife

    with pytest.raises(ShaderError):
        PackedLife(gpu, life.soup((32, 64), seed=1), kernel="wave", bands=4096)


@pytest.mark.parametrize("variant", ["numpy", *GPU_VARIANTS])
def test_oscillators(gpu, variant):
    for name, period, shape in (("blinker", 2, (9, 9)), ("pulsar", 3, (19, 21))):
        board = life.place(life.load_pattern(name), shape)
        with life.make(variant, gpu, board) as sim:
            sim.step(1)
            assert not np.array_equal(sim.state, board)
            sim.step(period - 1)
            np.testing.assert_array_equal(sim.state, board, err_msg=f"{name} period {period}")


@pytest.mark.parametrize("variant", ["numpy", *GPU_VARIANTS])
def test_glider_moves_one_cell_diagonally_every_4_steps_across_the_wrap(gpu, variant):
    shape = (12, 40)
    board = life.place(
        life.load_pattern("glider"), shape, at=(9, 37)
    )  # near the bottom-right corner
    with life.make(variant, gpu, board) as sim:
        for k in range(1, 6):
            sim.step(4)
            expected = np.roll(np.roll(board, k, axis=0), k, axis=1)  # down and right, wrapping
            np.testing.assert_array_equal(sim.state, expected, err_msg=f"after {4 * k} steps")


def test_rle_round_trip():
    for name in life.PATTERNS:
        grid = life.load_pattern(name)
        assert np.array_equal(life.parse_rle(life.to_rle(grid)), grid), name
    gun = life.load_pattern("gosper-glider-gun")
    assert gun.shape == (9, 36) and gun.sum() == 36


@pytest.mark.parametrize(
    ("text", "match", "line"),
    [
        ("bo$2bo$3o!", "header", 1),
        ("x = 3, y = 3\nbob$2bo$3o", "closing '!'", 2),
        ("x = 3, y = 3\nbob$2bo$5o!", "outside its 3x3", 2),
        ("x = 3, y = 3, rule = B36/S23\n3o!", "only Conway", 1),
        ("#C a comment\nx = 2, y = 1\no?o!", "unexpected '\\?", 3),
    ],
)
def test_malformed_rle_names_the_line(text, match, line):
    with pytest.raises(InputError, match=match) as info:
        life.parse_rle(text, "bad.rle")
    assert info.value.line == line


def test_unknown_variant_and_bad_board(gpu):
    with pytest.raises(InputError, match="unknown Life variant"):
        life.make("quantum", gpu, np.zeros((4, 4), bool))
    with pytest.raises(InputError, match="2-D array"):
        life.make("fetch", gpu, np.zeros((0, 4), bool))


@pytest.mark.parametrize("gens", [2, 5, 16])
def test_packed_multi_generation_kernels_on_any_renderer(gpu, gens):
    for shape in ((61, 97), (64, 128), (37, 32)):
        board = life.soup(shape, seed=5)
        with life.PackedLife(gpu, board, gens=gens, band=16, kernel="multi") as sim:
            assert sim.gens == gens
            sim.step(2 * gens + 1)
            np.testing.assert_array_equal(sim.state, _reference(board, 2 * gens + 1, True))
