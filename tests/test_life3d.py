"""The instanced Life view: one draw, one cube per live cell, where the cell is."""

from __future__ import annotations

import numpy as np

from glslkit import life
from glslkit.cli import main
from glslkit.demos import life3d
from glslkit.demos._common import load


def test_one_instanced_draw_with_a_cube_at_every_live_cell(gpu):
    board = life.place(life.load_pattern("glider"), (10, 12), at=(2, 3)) | life.place(
        life.load_pattern("block"), (10, 12), at=(6, 8)
    )
    history = [board]
    cam = life3d.camera(history, top_down=True)
    size = 240
    with load(gpu, "life3d.glsl") as fx:
        image, stats = life3d.draw(gpu, fx, history, size, cam)
    live = int(board.sum())
    assert stats.instances == live
    assert stats.primitives == 12 * live  # 12 triangles a cube, all from one draw call
    u = cam.uniforms(1.0)
    mvp = u["projMatrix"] @ u["modelviewMatrix"]
    h, w = board.shape
    background = image[2, 2, :3].astype(int)
    for r in range(h):
        for c in range(w):
            centre = np.array(
                [c - 0.5 * w + 0.5, 0.0, r - 0.5 * h + 0.5, 1.0]
            )  # top face at y = 0.4
            clip = mvp @ (centre + np.array([0, 0.4, 0, 0]))
            x = int((clip[0] / clip[3] * 0.5 + 0.5) * size)
            y = int((0.5 - clip[1] / clip[3] * 0.5) * size)
            lit = np.abs(image[y, x, :3].astype(int) - background).max() > 30
            assert lit == bool(board[r, c]), (r, c, board[r, c])


def test_history_stacks_generations(gpu):
    board = life.place(life.load_pattern("blinker"), (7, 7))
    boards = [board, life.step_numpy(board), board]
    cells = life3d.instances(boards)
    assert len(cells) == 9 and set(cells[:, 2]) == {0, 1, 2}


def test_life_demo_options(gpu, tmp_path, capsys):
    assert (
        main(
            [
                "demo",
                "life",
                "-o",
                str(tmp_path),
                "--size",
                "64",
                "--steps",
                "8",
                "--variant",
                "gather4",
                "--pattern",
                "glider",
            ]
        )
        == 0
    )
    assert (tmp_path / "life.png").exists() and (tmp_path / "life.gif").exists()
    assert main(["demo", "life", "--variant", "magic"]) == 2
    assert main(["demo", "quad", "--steps", "3"]) == 2
    assert main(["demo", "--steps", "3"]) == 2
    rle = tmp_path / "bad.rle"
    rle.write_text("x = 2, y = 1\no?o!\n")
    capsys.readouterr()
    assert main(["demo", "life", "-o", str(tmp_path), "--pattern", str(rle)]) == 1
    assert "bad.rle:2" in capsys.readouterr().err
