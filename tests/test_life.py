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
        with life.PackedLife(gpu, board, gens=gens, band=16) as sim:
            assert sim.gens == gens
            sim.step(2 * gens + 1)
            np.testing.assert_array_equal(sim.state, _reference(board, 2 * gens + 1, True))
