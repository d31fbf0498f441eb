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

    def _build(self, make) -> None:
        """self.fx = make(), releasing what the constructor already made if it fails."""
        try:
            self.fx = make()
        except BaseException:
            self.release()
            raise

    def finish(self) -> None:
        """Wait until every step queued has run on the GPU (step() only queues the work)."""
        self.gpu.finish()

    def release(self) -> None:
        """Release the variant's textures, buffers and programs; safe to call twice."""
        for obj in self._owned():
            if obj is not None:
                obj.release()

    @property
    def dram_bytes_per_cell(self) -> float:
        """Device-memory traffic per cell per generation: the board read and written once."""
        return 2.0

    @property
    def onchip_bytes_per_cell(self) -> float:
        """Loads served by caches, texture units or shared memory, per cell per generation."""
        return 9.0

    def __enter__(self):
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
        self.tex, self.targets = [], []
        try:
            for _ in range(2):
                self.tex.append(gpu.texture((w, h), fmt, board.astype(np.uint8) * self._scale(),
                                            wrap="repeat" if wrap else "border"))  # fmt: skip
            self.targets = [gpu.target_for(t) for t in self.tex]
        except BaseException:
            self.release()
            raise
        self.current = 0

    def _scale(self) -> int:
        return 1

    @property
    def state(self) -> np.ndarray:
        """The board now, read back from the GPU (waiting for the steps queued): (rows, columns)
        bool, indexed as the board given."""
        return self.tex[self.current].read()[..., 0] > 0

    def _owned(self) -> tuple:
        return (*self.targets, *self.tex, getattr(self, "fx", None))


class FetchLife(_PingPong):
    """The lecture's baseline: a fragment shader, 9 texelFetch per cell, r8ui ping-pong."""

    variant = "fetch"

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        super().__init__(gpu, state, wrap, "r8ui")
        self._build(
            lambda: gpu.effect(load_shader("life/fetch.glsl"), defines={"WRAP": str(int(wrap))})
        )

    def step(self, n: int = 1) -> None:
        """Queue `n` generations: a full-screen draw each, from one texture into the other."""
        for _ in range(n):
            src, dst = self.current, 1 - self.current
            self.fx["state"] = self.tex[src]
            self.targets[dst].fullscreen(self.fx)
            self.current = dst


class GatherLife(FetchLife):
    """2 textureGatherOffsets + 1 texelFetch per cell; the sampler wraps (repeat or black border)."""

    variant = "gather"
    onchip_bytes_per_cell = 9.0  # 2 x 4 texels gathered + 1 fetched, a byte each

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        _PingPong.__init__(self, gpu, state, wrap, "r8")
        self._build(lambda: gpu.effect(load_shader("life/gather.glsl")))

    def _scale(self) -> int:
        return 255  # r8 is normalised: 255 samples as 1.0


class Gather4Life(GatherLife):
    """4 plain textureGather calls per cell: one call more than `gather`, cheaper where
    textureGatherOffsets is emulated (llvmpipe)."""

    variant = "gather4"
    onchip_bytes_per_cell = 16.0  # 4 gathers of 4 texels

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        _PingPong.__init__(self, gpu, state, wrap, "r8")
        self._build(lambda: gpu.effect(load_shader("life/gather4.glsl")))


class ComputeImageLife(_PingPong):
    """A compute shader, one byte per cell in r8ui images, an 18x18 shared-memory tile per
    16x16 group: the form for boards whose width is not a multiple of 16."""

    variant = "compute"
    reads_per_cell = 18 * 18 / 256

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        super().__init__(gpu, state, wrap, "r8ui")
        self._build(lambda: gpu.effect(load_shader("life/compute.glsl")))
        self.fx["wrap"] = int(wrap)
        h, w = self.shape
        self.groups = ((w + 15) // 16, (h + 15) // 16)

    @property
    def onchip_bytes_per_cell(self) -> float:
        """Loads from caches and shared memory, bytes per cell per generation: the 18x18 tile's
        loads, then 9 shared reads."""
        return self.reads_per_cell + 9.0  # the tile's loads, then 9 shared reads

    def step(self, n: int = 1) -> None:
        """Queue `n` generations: a dispatch each, from one r8ui image into the other."""
        for _ in range(n):
            src, dst = self.current, 1 - self.current
            self.tex[src].bind_image(0, read=True, write=False)
            self.tex[dst].bind_image(1, read=False, write=True)
            self.fx.dispatch(*self.groups)
            self.current = dst


class ComputeLife(_GpuLife):
    """A compute shader, one byte per cell in a storage buffer, 16 cells an invocation summed
    byte-wise in 32-bit words, a sliding window of rows (compute_bytes.glsl). Boards whose
    width is not a multiple of 16 use r8ui images and a shared tile (ComputeImageLife)."""

    variant = "compute"
    ROWS = 32

    def __new__(cls, gpu: Context, state: np.ndarray, wrap: bool = True):
        board = _board(state)
        if board.shape[1] % 16:
            return ComputeImageLife(gpu, board, wrap)
        return super().__new__(cls)

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True):
        board = _board(state)
        self.gpu, self.wrap, self.shape = gpu, wrap, board.shape
        h, w = board.shape
        data = np.ascontiguousarray(board, dtype=np.uint8)
        self.buffers = []
        try:
            self.buffers = [gpu.buffer(data), gpu.buffer(size=data.nbytes)]
            defines = {
                "QUADS": str(w // 16),
                "ROWS_ALL": str(h),
                "ROWS": str(self.ROWS),
                "WRAP": str(int(wrap)),
            }
            self.fx = gpu.effect(load_shader("life/compute_bytes.glsl"), defines=defines)
            self.fx.bind_block("Src", self.buffers[0])
            self.fx.bind_block("SrcWords", self.buffers[0])
            self.fx.bind_block("Dst", self.buffers[1])
        except BaseException:
            self.release()
            raise
        self.groups = ((w // 16 + 63) // 64, (h + self.ROWS - 1) // self.ROWS)
        self.current = 0

    @property
    def dram_bytes_per_cell(self) -> float:
        """Device-memory bytes per cell per generation: each row read once (with 2 halo rows per
        32-row window) and written once."""
        return (
            1.0 * (self.ROWS + 2) / self.ROWS + 1.0
        )  # each row read once (+ halo rows), written once

    @property
    def onchip_bytes_per_cell(self) -> float:
        """Loads from caches, bytes per cell per generation: a 16-cell quad and its two edge
        words for every 16 cells, per row of a window with its halo."""
        return (16 + 8) / 16 * (self.ROWS + 2) / self.ROWS  # the quad and the two edge words

    def step(self, n: int = 1) -> None:
        """Queue `n` generations: a dispatch each, from one storage buffer into the other."""
        for _ in range(n):
            src, dst = self.current, 1 - self.current
            self.fx.swap_block("Src", self.buffers[src])
            self.fx.swap_block("SrcWords", self.buffers[src])
            self.fx.swap_block("Dst", self.buffers[dst])
            self.fx.dispatch(*self.groups)
            self.current = dst

    @property
    def state(self) -> np.ndarray:
        """The board now, read back from the GPU (waiting for the steps queued): (rows, columns)
        bool, indexed as the board given."""
        h, w = self.shape
        return self.buffers[self.current].read(np.uint8)[: h * w].reshape(h, w) > 0

    def _owned(self) -> tuple:
        return (*self.buffers, getattr(self, "fx", None))


def pack(board: np.ndarray) -> tuple[np.ndarray, int, int]:
    """(rows, words) uint32 with bit b of word w = cell 32 w + b; and words, tail bits."""
    h, w = board.shape
    words = (w + 31) // 32
    padded = np.zeros((h, words * 32), dtype=bool)
    padded[:, :w] = board
    packed = np.packbits(padded, axis=1, bitorder="little").view("<u4")
    return np.ascontiguousarray(packed), words, w - (words - 1) * 32


def unpack(packed: np.ndarray, width: int) -> np.ndarray:
    """pack's inverse: (rows, words) uint32 -> (rows, width) bool; cell x of a row is bit
    x % 32 of word x // 32."""
    bits = np.unpackbits(np.ascontiguousarray(packed).view(np.uint8), axis=1, bitorder="little")
    return bits[:, :width].astype(bool)


class PackedLife(_GpuLife):
    """32 cells per uint in a storage buffer, bit-sliced adders, several generations a dispatch.

    Kernels, chosen by the renderer (or `kernel=`):
    - "wave" (hardware GPUs): GENS generations in registers as each invocation walks down a
      band of rows, neighbours by subgroup shuffle (packed_wave.glsl); the board crosses
      device memory once per GENS generations.
    - "multi" (llvmpipe): GENS generations on whole-row bands in shared memory
      (packed_multi4.glsl, four words an invocation; packed_multi.glsl otherwise).
    - "single": one generation a dispatch, a sliding window of rows (packed.glsl); also
      for the remainder when a step count is not a multiple of GENS.
    """

    variant = "packed"
    KERNELS = ("wave", "multi", "single")

    def __init__(self, gpu: Context, state: np.ndarray, wrap: bool = True, *,
                 gens: int | None = None, band: int | None = None, kernel: str | None = None,
                 bands: int | None = None, shuffle: bool | None = None):  # fmt: skip
        board = _board(state)
        self.gpu, self.wrap, self.shape = gpu, wrap, board.shape
        words_arr, self.words, tail = pack(board)
        self.tail = tail
        flat = words_arr.reshape(-1)
        if flat.nbytes < 16:  # the driver reports a runtime-array block as at least 16 bytes
            flat = np.concatenate([flat, np.zeros(4 - len(flat), dtype=flat.dtype)])
        if kernel is not None and kernel not in self.KERNELS:
            raise InputError(f"packed kernel {kernel!r}: use one of {', '.join(self.KERNELS)}")
        self.buffers: list = []
        self.fx = self.single = None
        try:
            self.buffers = [gpu.buffer(flat), gpu.buffer(size=flat.nbytes)]
            self.kernel = kernel or ("multi" if gpu.caps.is_software else "wave")
            if self.kernel == "wave" and wrap and tail != 32:
                self.kernel = (
                    "multi" if gpu.caps.is_software else "single"
                )  # a partial last word wraps bit-wise
            self.gens, self.band = 1, 0
            if self.kernel == "wave":
                self._wave(gens, band, bands, shuffle)
            elif self.kernel == "multi":
                self.gens, self.band = self._plan(gens, band)
                if self.gens > 1:
                    self._multi()
                else:
                    self.kernel = "single"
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
        except BaseException:
            self.release()
            raise
        self.current = 0

    def _wave(
        self, gens: int | None, band: int | None, bands: int | None, shuffle: bool | None
    ) -> None:
        rows = self.shape[0]
        self.gens = max(1, min(gens or 8, 31))
        self.band = max(1, band or 128)
        self.bands = max(1, bands or 2)
        if shuffle is None:
            ext = self.gpu.caps.extensions
            shuffle = "nvidia" in self.gpu.caps.vendor.lower() and (
                "GL_KHR_shader_subgroup" in ext or "GL_NV_shader_thread_shuffle" in ext
            )
        self.shuffle = shuffle
        mask = (1 << self.tail) - 1 if self.tail < 32 else 0xFFFFFFFF
        defines = {"WORDS": str(self.words), "ROWS": str(rows), "GENS": str(self.gens),
                   "BAND": str(self.band), "BANDS": str(self.bands), "WRAP": str(int(self.wrap)),
                   "TAILMASK": f"0x{mask:08X}u"}  # fmt: skip
        if shuffle:
            defines["USE_SHUFFLE"] = "1"
        self.fx = self.gpu.effect(load_shader("life/packed_wave.glsl"), defines=defines)
        strips = -(-self.words // 30)
        bands = -(-rows // self.band)
        self.groups = (strips, -(-bands // self.bands))

    def _multi(self) -> None:
        defines = {"WORDS": str(self.words), "BAND": str(self.band), "GENS": str(self.gens)}
        shader = "life/packed_multi.glsl"
        if self.words % 4 == 0:  # four words per invocation: a third fewer shared loads
            defines["QUADS"] = str(self.words // 4)
            shader = "life/packed_multi4.glsl"
        self.fx = self.gpu.effect(load_shader(shader), defines=defines)
        self.fx.set({"rows": self.shape[0], "tail": self.tail, "wrap": int(self.wrap)})
        self.groups = ((self.shape[0] + self.band - 1) // self.band, 1)

    def _plan(self, gens: int | None, band: int | None) -> tuple[int, int]:
        """Generations per dispatch and band height that fit the shared memory and group size."""
        caps = self.gpu.caps
        if self.words > min(1024, caps.limit("GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS")):
            return 1, 0
        shared = caps.limit("GL_MAX_COMPUTE_SHARED_MEMORY_SIZE")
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
        """Words a generation loads from device memory or shared memory, in bytes per cell."""
        return self.onchip_bytes_per_cell

    @property
    def dram_bytes_per_cell(self) -> float:
        """Device-memory bytes per cell per generation: the band with its halo read and the band
        written once per dispatch, over the generations the dispatch advances."""
        if self.kernel == "wave":
            rows = (self.band + 2 * self.gens) / self.band * 32 / 30  # halo rows, edge lanes
            return 4 * (rows + 1) / 32 / self.gens
        if self.kernel == "multi":
            return 4 * ((self.band + 2 * self.gens) / self.band + 1) / 32 / self.gens
        return 4 * (18 / 16 + 1) / 32  # one generation: 18 rows read for 16 written

    @property
    def onchip_bytes_per_cell(self) -> float:
        """Loads from shared memory, caches or other lanes, bytes per cell per generation."""
        if self.kernel == "wave":
            return 4 * 2 / 32 * (self.band + 2 * self.gens) / self.band  # two shuffled words a word
        if self.kernel == "multi":
            return 4 * 6 / 4 / 32 if self.words % 4 == 0 else 4 * 3 / 32  # shared loads
        return 3 * 4 * 18 / 16 / 32  # 3 words per row of a 16-row sliding window

    def _dispatch(self, fx, groups) -> None:
        src, dst = self.current, 1 - self.current
        fx.swap_block("Src", self.buffers[src])
        fx.swap_block("Dst", self.buffers[dst])
        fx.dispatch(*groups)
        self.current = dst

    def step(self, n: int = 1) -> None:
        """Queue `n` generations: n // gens dispatches of the multi-generation kernel, then the
        rest one generation a dispatch (packed.glsl)."""
        if self.gens > 1 and self.fx is not None:
            for _ in range(n // self.gens):
                self._dispatch(self.fx, self.groups)
            n %= self.gens
        for _ in range(n):
            self._dispatch(self.single, self.single_groups)

    @property
    def state(self) -> np.ndarray:
        """The board now, unpacked from the GPU's words (waiting for the steps queued): (rows,
        columns) bool, indexed as the board given."""
        h, w = self.shape
        words = self.buffers[self.current].read(np.uint32)[: h * self.words]
        return unpack(words.reshape(h, self.words), w)

    def _owned(self) -> tuple:
        return (*self.buffers, self.fx, self.single)
