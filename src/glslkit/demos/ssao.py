"""The lecture's last case study, screen-space ambient occlusion, as a five-pass pipeline:
G-buffer (view-space normals and albedo by MRT, depth kept), AO from the depth buffer with
N samples in a sphere or a normal-oriented hemisphere, a separable depth-aware blur that
removes the 4x4 rotation-noise pattern, and a composite with lighting."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .. import geometry
from ..errors import InputError
from ..gpu import Context
from ..images import contact_sheet, display, save_png
from ..pipeline import Pass, Pipeline
from ._common import load, outdir

TITLE = "SSAO: G-buffer, AO from the depth buffer (sphere or hemisphere kernel), depth-aware blur, composite"
CHECK = "compare"
NOISE = 4  # the rotation-noise tile, and the blur's width


def camera() -> geometry.OrbitCamera:
    return geometry.OrbitCamera(
        target=(0.0, 0.45, -0.35), distance=5.6, azimuth=28.0, elevation=26.0, fov_y=45.0
    )


def noise_texture(gpu: Context, seed: int = 3) -> Any:
    """4x4 random unit vectors in xy (rgba32f, repeat): each pixel's kernel rotation."""
    rng = np.random.default_rng(seed)
    a = rng.random((NOISE, NOISE))[::-1] * 2 * np.pi  # rows laid out as the reviewed pictures
    data = np.stack([np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)], -1).astype(
        np.float32
    )
    return gpu.texture((NOISE, NOISE), "rgba32f", data, filter="nearest", wrap="repeat")


def pipeline(gpu: Context, size: tuple[int, int], *, samples: int = 16, kernel: str = "hemisphere",
             radius: float = 0.5, half: bool = False, compute: bool = False,
             scene: geometry.Mesh | None = None,
             view: geometry.OrbitCamera | None = None) -> tuple[Pipeline, list[Any]]:  # fmt: skip
    """The SSAO passes over the demo scene (or any mesh); the pipeline and what to release."""
    if kernel not in ("sphere", "hemisphere"):
        raise InputError(f"kernel {kernel!r}: sphere or hemisphere")
    made: list[Any] = []
    try:
        mesh = scene or geometry.ssao_scene().mesh()
        fx = {
            name: load(gpu, f"ssao/{name}.glsl")
            for name in ("gbuffer", "ao_compute" if compute else "ao", "blur", "composite")
        }
        made += fx.values()
        blur_y = load(gpu, "ssao/blur.glsl")  # a second program: each pass keeps its own uniforms
        made.append(blur_y)
        noise = noise_texture(gpu)
        made.append(noise)
        pipe = Pipeline(gpu, size, camera=view or (camera() if scene is None else None))
        ao_size = "half" if half else "full"
        settings = {"samples": samples, "radius": radius, "hemisphere": int(kernel == "hemisphere")}
        pipe.add(Pass("gbuffer", fx["gbuffer"], mesh, {"normal": "rgba16f", "albedo": "rgba8", "depth": "depth"},
                      clear=(0.0, 0.0, 0.0, 0.0), cull=True))  # fmt: skip
        inputs = {"gNormal": "gbuffer.normal", "gDepth": "gbuffer.depth", "noise": noise}
        if compute:
            pipe.add(
                Pass("ao", fx["ao_compute"], None, {"aoImage": "r32f"}, inputs, ao_size, settings)
            )
            raw = "ao.aoImage"
        else:
            pipe.add(Pass("ao", fx["ao"], None, {"ao": "r16f"}, inputs, ao_size, settings))
            raw = "ao.ao"
        pipe.add(Pass("blurX", fx["blur"], None, {"ao": "r16f"}, {"source": raw, "gDepth": "gbuffer.depth"},
                      ao_size, {"direction": (1.0, 0.0)}))  # fmt: skip
        pipe.add(Pass("blurY", blur_y, None, {"ao": "r16f"}, {"source": "blurX.ao", "gDepth": "gbuffer.depth"},
                      ao_size, {"direction": (0.0, 1.0)}))  # fmt: skip
        pipe.add(Pass("composite", fx["composite"], None, {"color": "rgba8"},
                      {"gNormal": "gbuffer.normal", "gAlbedo": "gbuffer.albedo", "gDepth": "gbuffer.depth",
                       "occlusionMap": "blurY.ao"}))  # fmt: skip
        return pipe, made
    except BaseException:
        for obj in reversed(made):
            obj.release()
        raise


def passes_sheet(pipe: Pipeline) -> np.ndarray:
    """Every intermediate, labelled: normals, albedo, depth, raw AO, blurred AO, the image."""
    panels = []
    for ref, label in (("gbuffer.normal", "view-space normals"), ("gbuffer.albedo", "albedo"),
                       ("gbuffer.depth", "depth buffer"), (next(k for k in pipe.textures if k.startswith("ao.")), "raw AO (noisy)"),
                       ("blurY.ao", "AO, depth-aware blur"), ("composite.color", "composite")):  # fmt: skip
        shown, how = display(pipe.read(ref), ref)
        panels.append((shown, f"{label}: {how}"))
    h, w = panels[-1][0].shape[:2]
    panels = [(_fit(img, (h, w)), label) for img, label in panels]
    return contact_sheet(panels, 3, title="SSAO: each pass of the pipeline")


def _fit(img: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Nearest-neighbour resize (half-resolution AO beside full-resolution passes)."""
    h, w = shape
    if img.shape[:2] == (h, w):
        return img
    ys = (np.arange(h) * img.shape[0] // h).clip(0, img.shape[0] - 1)
    xs = (np.arange(w) * img.shape[1] // w).clip(0, img.shape[1] - 1)
    return img[ys][:, xs]


def run(
    gpu: Context, out: Path, size: int = 512, samples: int = 16, kernel: str = "hemisphere"
) -> list[Path]:
    out = outdir(out)
    shape = (size, size * 3 // 4)
    pipe, made = pipeline(gpu, shape, samples=samples, kernel=kernel)
    try:
        with pipe:
            pipe.run()
            final = pipe.read("composite.color")
            sheet = passes_sheet(pipe)
    finally:
        for obj in reversed(made):
            obj.release()
    return [save_png(final, out / "ssao.png"), save_png(sheet, out / "ssao_passes.png")]
