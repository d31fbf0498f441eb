"""`glslkit render PIPELINE.toml`: a multi-pass pipeline file to an image, and its intermediates."""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

import numpy as np

from .. import worker
from ..errors import UsageError
from ..images import Animation, Outputs, contact_sheet, display, opaque, picture, write_depth_png
from ..scene import Job
from ._build import context, note, pipeline_files, plural


def show_path(out: Path, ref: str, suffix: str = ".png") -> Path:
    """Where --show writes PASS.OUTPUT: beside -o, named after both."""
    return out.with_name(f"{out.stem}.{ref.replace('@', '-')}{suffix}")


def run(args: argparse.Namespace, job: Job) -> int:
    from ..pipeline import build, check_spec, load_pipeline

    job.effect.require()
    if len(job.effect.files) > 1:
        raise UsageError("a pipeline file is rendered alone (its passes name their own effects)")
    spec = load_pipeline(job.effect.files[0], job.inputs.textures, job.effect.include_path)
    assert job.output is not None
    out = Path(job.output)
    d = job.draw
    animated = d.frames > 1
    main = (".gif", ".mp4") if animated else (".png", ".npy")
    if out.suffix.lower() not in main:
        raise UsageError(f"-o {job.output}: use {' or '.join(main)}")
    with Outputs(pipeline_files(spec)) as outputs:
        outputs.check(out, main, "image")
        shows = list(dict.fromkeys(args.show))
        for ref in shows:
            ref, _, given = ref.partition("=")
            path = Path(given) if given else show_path(out, "passes" if ref == "all" else ref)
            outputs.check(path, (".png", ".npy") if given else (".png",), f"--show {ref}")
        check_spec(spec)
        said: list[str] = []
        with context(args) as gpu:
            worker.status("compiling the passes")
            pipe, made = build(gpu, spec, size=d.size or spec.size, defines=dict(job.effect.defines),
                               include_path=list(job.effect.include_path), camera_spec=job.camera,
                               values=dict(job.inputs.values), notes=said)  # fmt: skip
            try:
                for text in dict.fromkeys(said):
                    note(text)
                final = pipe.key(spec.output or pipe.passes[-1].name)
                for ref in shows:
                    if ref != "all":
                        pipe.key(ref.partition("=")[0])
                uniforms = dict(job.inputs.values)
                if animated:
                    anim = Animation(out, d.fps, outputs)
                    try:
                        for i in range(d.frames):
                            worker.status(f"frame {i + 1} of {d.frames}")
                            pipe.run(time=d.time_of(i), frame=i, fps=d.fps, uniforms=uniforms)
                            anim.add(picture(pipe.read(final)))
                        anim.close()
                    except BaseException:
                        anim.abort()
                        raise
                else:
                    worker.status("frame 1 of 1")
                    pipe.run(time=d.time, frame=0, fps=d.fps, uniforms=uniforms)
                    image = pipe.read(final)
                    shape = (image.shape[1], image.shape[0])
                    outputs.save(
                        out, image if out.suffix.lower() == ".npy" else opaque(picture(image))
                    )
                lines = _write_shows(pipe, shows, out, outputs)
                renderer = gpu.caps.renderer
            finally:
                pipe.release()
                for obj in reversed(made):
                    obj.release()
    for line in lines:
        print(line)
    what = f"{d.frames} frames" if animated else f"{shape[0]}x{shape[1]}"  # the output's own
    print(f"wrote {out} ({what}, {plural(len(pipe.passes), 'pass')}, output {final}; {renderer})")
    return 0


def _write_shows(pipe, shows: list[str], out: Path, outputs: Outputs) -> list[str]:
    """--show: one output each (floats with one channel as a 16-bit PNG of 0..1), or 'all' as
    a labelled contact sheet; the value mapping is printed for each."""
    lines = []
    if "all" in shows:
        keys = list(pipe.textures)
        h, w = pipe.size[1], pipe.size[0]
        panels = []
        for key in keys:
            img, how = display(pipe.read(key), key)
            from ..demos.ssao import _fit

            panels.append((_fit(img, (h // 2, w // 2)), f"{key}: {how}"))
        sheet = contact_sheet(
            panels,
            min(3, len(panels)),
            title=f"{out.name}: every pass output (non-8-bit outputs stretched, as each says)",
        )
        path = show_path(out, "passes")
        outputs.save(path, sheet)
        lines.append(f"wrote {path} ({len(panels)} outputs; floats and depth stretched over their "
                     "range, each tile says how; --show PASS.OUT=FILE.npy keeps the values)")  # fmt: skip
    for show in shows:
        if show == "all":
            continue
        ref, _, given = show.partition("=")
        key = pipe.key(ref)
        data = pipe.read(key)
        path = Path(given) if given else show_path(out, key)
        if path.suffix.lower() == ".npy":
            outputs.save(path, data)
            lines.append(f"wrote {path} ({key}: the raw values, {data.dtype}, shape {data.shape})")
        elif key.endswith(".depth"):  # as render --out depth= writes it: to look at, not to measure
            outputs.write(path, functools.partial(write_depth_png, data[..., 0]))
            lines.append(f"wrote {path} ({key}: 16-bit grey, the depths drawn stretched near black "
                         "to far white, the background white; the raw values: --show "
                         f"{key}=FILE.npy)")  # fmt: skip
        elif data.dtype.kind in "iu" and data.dtype != np.uint8:  # as render -o writes integers
            pic = opaque(picture(data.clip(0, 255).astype(np.uint8)))
            outputs.save(path, pic)
            lines.append(f"wrote {path} ({key}: integers, 0..255 as they are, clamped; the values: "
                         f"--show {key}=FILE.npy)")  # fmt: skip
        elif data.dtype != np.uint8 and data.shape[-1] == 1:
            v = np.clip(np.nan_to_num(data[..., 0].astype(np.float64)), 0, 1)
            outputs.save(path, v, bits=16)
            lines.append(f"wrote {path} ({key}: 16-bit grey, value 0..1 -> 0..65535, clamped)")
        else:
            pic = opaque(picture(data))
            outputs.save(path, pic)
            lines.append(
                f"wrote {path} ({key}: {'8-bit' if data.dtype == np.uint8 else 'floats clamped to 0..1'})"
            )
    return lines
