"""Life on the GPU: the lecture's 9-fetch shader, gathers, a compute tile, and bit-packed words."""

from __future__ import annotations

import numpy as np

from .._resources import load_shader
from ..errors import InputError
from ..gpu import Context


def _board(state: np.ndarray) -> np.ndarray:
    board = np.asarray(state, dtype=bool)
    if board.ndim != 2 or min(board.shape) < 1:
        raise InputError(
            f"a Life board is a 2-D array with at least one cell, got shape {board.shape}"
        )
    return board


class _GpuLife:
    """What every GPU variant shares: waiting for the GPU, owning its objects, `with`."""

    gpu: Context

    def _owned(self) -> tuple:
        return ()

    def finish(self) -> None:
        self.gpu.finish()

    def release(self) -> None:
        for obj in self._owned():
            if obj is not None:
                obj.release()

    def __enter__(self):  # noqa: ANN204
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


class _PingPong(_GpuLife):
    """Two textures a pass reads from one and writes to the other."""

    reads_per_cell = 9.0

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool, fmt: str):
        board = _board(state)
        self.gpu, self.wrap = gpu, wrap
        self.shape = board.shape
        h, w = board.shape
        self.tex = [gpu.texture((w, h), fmt, board.astype(np.uint8) * self._scale(), wrap="repeat" if wrap else "border")
                    for _ in range(2)]  # fmt: skip
        self.targets = [gpu.target_for(t) for t in self.tex]
        self.current = 0

    def _scale(self) -> int:
        return 1

    @property
    def state(self) -> np.ndarray:
        return self.tex[self.current].read()[..., 0] > 0

    def _owned(self) -> tuple:
        return (*self.targets, *self.tex, getattr(self, "fx", None))


class FetchLife(_PingPong):
    """The lecture's baseline: a fragment shader, 9 texelFetch per cell, r8ui ping-pong."""

    variant = "fetch"
    sampling_calls = 9

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        super().__init__(gpu, state, wrap, "r8ui")
        self.fx = gpu.effect(load_shader("life/fetch.glsl"), defines={"WRAP": str(int(wrap))})

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            src, dst = self.current, 1 - self.current
            self.fx["state"] = self.tex[src]
            self.targets[dst].fullscreen(self.fx)
            self.current = dst


class GatherLife(FetchLife):
    """2 textureGatherOffsets + 1 texelFetch per cell; the sampler wraps (repeat or black border)."""

    variant = "gather"
    sampling_calls = 3

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        _PingPong.__init__(self, gpu, state, wrap, "r8")
        self.fx = gpu.effect(load_shader("life/gather.glsl"))

    def _scale(self) -> int:
        return 255  # r8 is normalised: 255 samples as 1.0


class Gather4Life(GatherLife):
    """4 plain textureGather calls per cell: one call more than `gather`, cheaper where
    textureGatherOffsets is emulated (llvmpipe)."""

    variant = "gather4"
    sampling_calls = 4

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        _PingPong.__init__(self, gpu, state, wrap, "r8")
        self.fx = gpu.effect(load_shader("life/gather4.glsl"))


class ComputeLife(_PingPong):
    """A compute shader, one byte per cell, an 18x18 shared-memory tile per 16x16 group."""

    variant = "compute"
    sampling_calls = 0
    reads_per_cell = 18 * 18 / 256

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        super().__init__(gpu, state, wrap, "r8ui")
        self.fx = gpu.effect(load_shader("life/compute.glsl"))
        self.fx["wrap"] = int(wrap)
        h, w = self.shape
        self.groups = ((w + 15) // 16, (h + 15) // 16)

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            src, dst = self.current, 1 - self.current
            self.tex[src].bind_image(0, read=True, write=False)
            self.tex[dst].bind_image(1, read=False, write=True)
            self.fx.dispatch(*self.groups)
            self.current = dst


def pack(board: np.ndarray) -> tuple[np.ndarray, int, int]:
    """(rows, words) uint32 with bit b of word w = cell 32 w + b; and words, tail bits."""
    h, w = board.shape
    words = (w + 31) // 32
    padded = np.zeros((h, words * 32), dtype=bool)
    padded[:, :w] = board
    packed = np.packbits(padded, axis=1, bitorder="little").view("<u4")
    return np.ascontiguousarray(packed), words, w - (words - 1) * 32


def unpack(packed: np.ndarray, width: int) -> np.ndarray:
    bits = np.unpackbits(np.ascontiguousarray(packed).view(np.uint8), axis=1, bitorder="little")
    return bits[:, :width].astype(bool)


class PackedLife(_GpuLife):
    """32 cells per uint in a storage buffer, bit-sliced adders.

    Boards up to 32768 cells wide (1024 words) run several generations per dispatch in
    shared memory (packed_multi4.glsl, four words an invocation, when the row has a multiple
    of 4 words; else packed_multi.glsl); wider ones one generation per dispatch with a
    sliding window of rows (packed.glsl).
    """

    variant = "packed"
    sampling_calls = 0

    def __init__(
        self,
        gpu: Context,
        state: np.ndarray,
        wrap: bool = True,
        *,
        gens: int | None = None,
        band: int | None = None,
    ):
        board = _board(state)
        self.gpu, self.wrap, self.shape = gpu, wrap, board.shape
        words_arr, self.words, tail = pack(board)
        flat = words_arr.reshape(-1)
        if flat.nbytes < 16:  # the driver reports a runtime-array block as at least 16 bytes
            flat = np.concatenate([flat, np.zeros(4 - len(flat), dtype=flat.dtype)])
        self.buffers = [gpu.buffer(flat), gpu.buffer(size=flat.nbytes)]
        self.gens, self.band = self._plan(gens, band)
        if self.gens > 1:
            defines = {"WORDS": str(self.words), "BAND": str(self.band), "GENS": str(self.gens)}
            shader = "life/packed_multi.glsl"
            if self.words % 4 == 0:  # four words per invocation: a third fewer shared loads
                defines["QUADS"] = str(self.words // 4)
                shader = "life/packed_multi4.glsl"
            self.fx = gpu.effect(load_shader(shader), defines=defines)
            self.fx.set({"rows": board.shape[0], "tail": tail, "wrap": int(wrap)})
            self.groups = ((board.shape[0] + self.band - 1) // self.band, 1)
            self.single = None
        else:
            self.fx = None
        single = {"ROWS": "16", "GROUP_X": "32", "GROUP_Y": "2"}
        self.single = gpu.effect(load_shader("life/packed.glsl"), defines=single)
        self.single.set(
            {"words": self.words, "rows": board.shape[0], "tail": tail, "wrap": int(wrap)}
        )
        self.single_groups = ((self.words + 31) // 32, (board.shape[0] + 31) // 32)
        for fx in (self.fx, self.single):
            if fx is not None:
                fx.bind_block("Src", self.buffers[0])
                fx.bind_block("Dst", self.buffers[1])
        self.current = 0

    def _plan(self, gens: int | None, band: int | None) -> tuple[int, int]:
        """Generations per dispatch and band height that fit the shared memory and group size."""
        caps = self.gpu.caps.limits
        if gens is None and not self.gpu.caps.is_software:
            return 1, 0  # dispatches are cheap on a GPU; blocking pays where each costs ~300 us
        if self.words > min(1024, caps.get("GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS", 1024)):
            return 1, 0
        shared = caps.get("GL_MAX_COMPUTE_SHARED_MEMORY_SIZE", 32768)
        max_h = shared // (2 * 4 * self.words)
        gens = gens or 16  # llvmpipe, 1024^2: 16 x 64 gave 3.4-4.9 G cells/s over runs
        band = band or 64
        while band + 2 * gens > max_h and band > 8:
            band //= 2
        while band + 2 * gens > max_h and gens > 1:
            gens //= 2
        if gens < 2 or band < 4:
            return 1, 0
        return gens, band

    @property
    def reads_per_cell(self) -> float:
        if self.gens > 1:
            return 4 * (self.band + 2 * self.gens) / self.band / self.gens / 32
        return 3 * 4 * 18 / 16 / 32  # 3 words per row of a 16-row sliding window

    def _dispatch(self, fx, groups) -> None:  # noqa: ANN001
        src, dst = self.current, 1 - self.current
        fx.swap_block("Src", self.buffers[src])
        fx.swap_block("Dst", self.buffers[dst])
        fx.dispatch(*groups)
        self.current = dst

    def step(self, n: int = 1) -> None:
        if self.gens > 1:
            for _ in range(n // self.gens):
                self._dispatch(self.fx, self.groups)
            n %= self.gens
        for _ in range(n):
            self._dispatch(self.single, self.single_groups)

    @property
    def state(self) -> np.ndarray:
        h, w = self.shape
        words = self.buffers[self.current].read(np.uint32)[: h * self.words]
        return unpack(words.reshape(h, self.words), w)

    def _owned(self) -> tuple:
        return (*self.buffers, self.fx, self.single)
