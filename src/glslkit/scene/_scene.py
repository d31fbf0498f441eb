"""The Scene: what a Job needs on one context (effect, mesh, inputs, target, draw plans),
made once and owned together, and the frames it renders.

    with gk.Context() as gpu, Scene(gpu, Job.make("examples/icosphere.glsl",
                                              set={"innerTess": 4, "outerTess": 4})) as scene:
        frame = scene.render()
        frame.color            # (H, W, 4) uint8, top row first

Everything a render says (notes on conventions, meshes, unsaved outputs) is collected in
`scene.notes` and returned with each frame; nothing here prints.
"""

from __future__ import annotations

import contextlib
import dataclasses
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import geometry
from ..errors import GlslkitError, InputError, LayoutError, UniformError, UsageError
from ..geometry._conventions import role_of
from ..source import WIRE_COLOUR
from ._buffers import array_format, block_records, from_bytes, struct_values, to_bytes
from ._job import CameraSpec, Inputs, Job, bad_byte_count, is_byte_count, require_files
from ._textures import IMAGE_SHAPES, TextureSpec, image_shape, make_image, make_texture, supplied

if TYPE_CHECKING:
    from ..gpu import Context, DrawStats, Effect, Target

FLAG_OF = {"values": "--set", "textures": "--texture", "buffers": "--buffer", "images": "--image"}


@dataclass
class Frame:
    """What one render produced: every colour attachment by fragment output name ('color' for
    an effect of one output, whatever its name) ((H, W, C)
    as the attachment's format reads, as pictures: top row first, unlike the GL order of
    `Target.read()`; `.npy` files of them are written back in GL order), the depth buffer
    ((H, W) in 0..1, top row first, when asked), the draw's counts, what printf wrote (with --debug), and the scene's notes."""

    images: dict[str, np.ndarray]
    depth: np.ndarray | None
    stats: DrawStats | None
    printed: Any = None
    notes: tuple[str, ...] = ()
    counters: dict[str, int | list[int]] = dataclasses.field(
        default_factory=dict
    )  # atomic counters

    @property
    def color(self) -> np.ndarray:
        """The first attachment: what -o writes."""
        return next(iter(self.images.values()))

    def _repr_png_(self) -> bytes:
        """A notebook shows the first attachment (floats stretched, as images.display says)."""
        from ..images import notebook_png

        return notebook_png(self.color, next(iter(self.images)))


def _overlaid(image: np.ndarray, lines: np.ndarray) -> np.ndarray:
    """`image` with the wireframe overlay's colour (source.WIRE_COLOUR, opaque) where `lines`,
    for 8-bit colour attachments (what is looked at); float and integer attachments are data
    (normals, ids, counts) and keep their values."""
    if image.dtype != np.uint8:
        return image
    out = image.copy()
    colour = np.asarray(WIRE_COLOUR[: out.shape[-1]], np.float64)
    out[lines] = (colour * 255 + 0.5).astype(np.uint8) if out.dtype == np.uint8 else colour
    return out


def load_effect(gpu: Context, job: Job, notes: list[str], *, size: tuple[int, int] | None = None,
                **overrides: Any) -> Effect:  # fmt: skip
    """The job's effect compiled, printf selection and --bind roles applied; its source notes
    appended to `notes`. `overrides` go to Context.effect (overdraw=True, debug=False). A
    --pixel must lie in `size` (default: the job's); an --invocation needs a compute shader
    unless `size` is given (a pipeline's pass: the pipeline checks its passes together)."""
    ref, dbg = job.effect, job.debug
    if ref.is_pipeline:
        raise UsageError(f"{ref.files[0]} is a pipeline file; this takes an effect")
    ref.require()
    options: dict[str, Any] = ref.options() | {"debug": dbg.active, "probes": dbg.probes,
                                               "debug_cap": dbg.cap}  # fmt: skip
    options |= overrides
    fx = gpu.effect(ref.target(), **options)
    try:
        notes += fx.source.notes
        if options["debug"] or options["probes"]:
            w, h = size or job.draw.pixels
            if dbg.pixel is not None and not (0 <= dbg.pixel[0] < w and 0 <= dbg.pixel[1] < h):
                raise UsageError(f"--pixel {dbg.pixel[0]},{dbg.pixel[1]}: outside the {w}x{h} target "
                                 f"(x 0..{w - 1}, y 0..{h - 1}, from the bottom left)")  # fmt: skip
            if dbg.invocation is not None and not fx.is_compute and size is None:
                raise UsageError(f"--invocation picks a compute invocation; {fx.source.name} has no "
                                 "compute shader (--pixel, --vertex or --patch pick the others)")  # fmt: skip
            fx.debug_select(pixel=dbg.pixel, vertex=dbg.vertex, patch=dbg.patch,
                            invocation=dbg.invocation)  # fmt: skip
            if not fx._debug.table.calls:
                notes.append(f"{fx.source.name}: --debug, but no stage calls printf() (add one, "
                             "or use --probe FILE:LINE:EXPR)")  # fmt: skip
        for name, role in job.inputs.bind:
            try:
                fx.bindings[name] = role
            except UniformError as exc:  # the library's words are Python's: say the flag's
                said = exc.message.split(": ", 1)[-1]
                raise UniformError(
                    f"--bind {name}={role}: {said}", path=exc.path, line=exc.line
                ) from None
    except BaseException:
        fx.release()
        raise
    return fx


def mesh_for(job: Job, fx: Effect, notes: list[str]) -> geometry.Mesh:
    """The job's mesh (an unknown built-in name is a usage error), else one that suits the
    effect; --attr arrays join it."""
    name = job.mesh
    if name:
        builtin = geometry.is_builtin(name)
        if not builtin and Path(name).suffix.lower() not in geometry.FILE_SUFFIXES:
            raise UsageError(
                f"unknown mesh {name!r}: use one of {geometry.BUILTIN_NAMES}, or a path to a "
                f"{'/'.join(geometry.FILE_SUFFIXES)} file"
            )
        if not builtin and not Path(name).exists():
            raise UsageError(f"no such file: {name}")
        mesh = geometry.mesh(name)
    elif any(not divisor for _, _, divisor in job.inputs.attributes):
        mesh = attribute_points(job.inputs.attributes)
        notes.append(f"no --mesh: drawing {mesh.vertex_count} points, one a row of the --attr "
                     "arrays (give --mesh to draw those rows as a mesh's vertices)")  # fmt: skip
    else:
        mesh = default_mesh(fx)
        if mesh.name != "fullscreen" or "vertex" not in fx.source.supplied:
            more = ("; a vertex shader with no inputs draws N vertices with --mesh vertices:N"
                    if mesh.name == "fullscreen" and not fx.attributes else "")  # fmt: skip
            notes.append(f"drawing the '{mesh.name}' mesh (choose another with --mesh){more}")
    if job.inputs.attributes and mesh.name != "attributes":
        mesh = with_attributes(mesh, job.inputs.attributes)
    return drawable_mesh(mesh, fx, job.draw.mode, job.draw.patch_order, notes)


def drawable_mesh(mesh: geometry.Mesh, fx: Effect, mode: str | None, patch_order: str | None,
                  notes: list[str]) -> geometry.Mesh:  # fmt: skip
    """The mesh as `fx` draws it: each patch's points in `patch_order` (geometry.reorder_patches),
    and quad patches as two triangles a quad for a program without tessellation (noted) unless
    a draw mode is given."""
    if patch_order is not None:
        mesh = geometry.reorder_patches(mesh, patch_order)
    if (
        mesh.primitive == "patches"
        and mesh.patch_size == 4
        and not fx.has_tessellation
        and mode is None
    ):
        mesh = geometry.quads_as_triangles(mesh)
        note = (f"mesh '{mesh.name}' holds quad patches and {fx.source.name} has no tessellation "
                "stages: drawing each quad as two triangles")  # fmt: skip
        if note not in notes:
            notes.append(note)
    return mesh


def attribute_points(attrs: Sequence[tuple[str, str, int]]) -> geometry.Mesh:
    """Points made of --attr arrays alone (a transform feedback shader's particles): one
    vertex a row of the per-vertex arrays, which must agree in length; positions are zeros
    unless an array is named 'position'. InputError naming the arrays when lengths differ."""
    rows = {name: len(_attribute_array(name, path)) for name, path, divisor in attrs if not divisor}
    if len(set(rows.values())) > 1:
        listed = ", ".join(f"{n} ({r} rows)" for n, r in rows.items())
        raise InputError(
            f"--attr arrays of different lengths: {listed}; one vertex is one row of each"
        )
    n = next(iter(rows.values()))
    base = geometry.Mesh(
        "attributes", {"position": np.zeros((n, 3), np.float32)}, None, "points", 1
    )
    return with_attributes(base, attrs)


def _attribute_array(name: str, path: str) -> np.ndarray:
    from ..images import load_array

    require_files([path])
    arr = load_array(path)
    if arr.ndim == 1:
        arr = arr[:, None]
    elif arr.ndim == 3:
        arr = np.swapaxes(arr, 1, 2).reshape(len(arr), -1)
    if arr.ndim != 2:
        raise InputError(f"--attr {name}: an (N, k) array, got shape {arr.shape}", path=path)
    return arr


def with_attributes(mesh: geometry.Mesh, attrs: Sequence[tuple[str, str, int]]) -> geometry.Mesh:
    """The mesh with extra vertex attributes from (N, k) .npy arrays (divisor 1: per instance;
    (N, 4, 4) matrices become 16 columns, column-major as GLSL reads them)."""
    arrays = dict(mesh.attributes)
    divisors = dict(mesh.divisors)
    for name, path, divisor in attrs:
        arr = _attribute_array(name, path)
        kind = arr.dtype.kind
        arr = arr.astype(np.float32 if kind == "f" else np.uint32 if kind == "u" else np.int32)
        if not divisor and len(arr) != mesh.vertex_count:
            raise InputError(
                f"--attr {name}: {len(arr)} rows, but mesh '{mesh.name}' has {mesh.vertex_count} "
                "vertices; per-instance data takes a divisor (NAME=FILE.npy:1)",
                path=path,
            )
        arrays[name] = arr
        divisors[name] = divisor
    return geometry.Mesh(mesh.name, arrays, mesh.indices, mesh.primitive, mesh.patch_size, divisors)


def default_mesh(fx: Effect) -> geometry.Mesh:
    """A mesh that suits the effect: a patch of the TCS's size, a sphere for a vertex stage
    that uses a camera (uniforms or block members) or reads normals, else a full-screen
    triangle."""
    if fx.has_tessellation:
        n = fx.declarations.tcs_vertices()
        return {4: geometry.quad_patch, 16: geometry.bezier_patch}.get(
            n or 3, geometry.icosahedron
        )()

    if not fx.attributes:
        return geometry.fullscreen()
    from ..gpu._bind import attribute_key

    camera = ("projection", "mvp", "modelview", "view", "viewprojection")
    named = [(n, u.type.name) for n, u in fx.uniforms.items()]
    for block in fx.blocks:  # matrices in a uniform block (Transforms { mat4 proj_matrix; })
        with contextlib.suppress(Exception):
            named += [(leaf.name.rsplit(".", 1)[-1], leaf.type)
                      for leaf in fx.block_layout(block).leaves()]  # fmt: skip
    if any(role_of(n, t) in camera for n, t in named) or any(
        attribute_key(a) == "normal"
        for a in fx.attributes  # lighting needs a mesh's normals
    ):
        return geometry.uv_sphere()
    return geometry.fullscreen()


def camera_for(spec: CameraSpec, mesh: geometry.Mesh | None) -> geometry.OrbitCamera | None:
    """The orbit camera the spec asks for, or None for glslkit's default framing."""
    if not spec.given or mesh is None:
        return None
    centre, radius = mesh.bounding_sphere()
    az, el = spec.orbit or (30.0, 20.0)
    return geometry.OrbitCamera.framing(centre, spec.radius or radius, azimuth=az, elevation=el,
                                        up=spec.up or (0.0, 1.0, 0.0))  # fmt: skip


def orbit_camera(spec: CameraSpec, mesh: geometry.Mesh | None) -> geometry.OrbitCamera:
    """The spec's camera, or the default framing of the mesh (a unit sphere without one)."""
    cam = camera_for(spec, mesh)
    if cam is not None:
        return cam
    if mesh is None:
        return geometry.OrbitCamera()
    return geometry.OrbitCamera.framing(*mesh.bounding_sphere())


def _flag(kind: str, name: str) -> str:
    if kind == "textures" and re.fullmatch(r"iChannel\d", name):
        return f"--channel {name[-1]}"
    return f"{FLAG_OF[kind]} {name}"


def apply_inputs(
    gpu: Context, fx: Effect, inputs: Inputs, own: contextlib.ExitStack
) -> dict[str, Any]:
    """Textures, buffers, images and values onto the effect, each GL object made pushed onto
    `own`; the textures and images bound, by uniform name."""
    images: dict[str, Any] = {}
    for name, path in inputs.textures:
        info = fx.uniforms.get(name.split("[")[0])  # 'maps[1]': an element of a sampler array
        if info is None or info.type.base not in ("sampler", "image"):
            samplers = [n for n, u in fx.uniforms.items() if u.type.base == "sampler"]
            raise UniformError(  # a name the shader lacks, as --set's: exit 1
                f"{_flag('textures', name)}=...: the effect has no active sampler '{name}' "
                f"(samplers: {', '.join(samplers) or 'none'})"
            )
        flag = _flag("textures", name)
        top = fx.source.vulkan_raster  # a Vulkan shader's t = 0 is a picture's top row
        if info.type.base == "sampler":
            tex = make_texture(gpu, name, info.type.name, TextureSpec.parse(path, flag), flag, top)
        else:  # an image uniform from a file (compute shaders read and write it): as its sampler
            as_sampler = info.type.name.replace("image", "sampler")
            tex = make_texture(gpu, name, as_sampler, TextureSpec.parse(path, flag), flag, top)
            tex = _as_image_format(gpu, fx, name, tex, flag)
            _rows_from_top(tex, top, as_sampler)
        own.callback(tex.release)
        fx[name] = tex
        images[name] = tex
    for name, spec in inputs.buffers:
        buf = bind_buffer(gpu, fx, name, spec)
        own.callback(buf.release)
    for name, size, fmt in inputs.images:
        whole = name.split("[")[0]  # 'maps[1]': an element of an array of images
        if whole not in fx.uniforms or fx.uniforms[whole].type.base != "image":
            images_declared = [n for n, u in fx.uniforms.items() if u.type.base == "image"]
            raise UsageError(f"--image {name}=...: the shader has no active image uniform '{whole}' "
                             f"(images: {', '.join(images_declared) or 'none'})")  # fmt: skip
        tex = make_image(gpu, name, fx.uniforms[whole].type.name, size, fmt)
        _rows_from_top(tex, fx.source.vulkan_raster, fx.uniforms[whole].type.name)
        own.callback(tex.release)
        fx[name] = tex
        images[name] = tex
    for name, value in inputs.values:
        set_value(fx, name, value_from_file(value, name) if isinstance(value, str) else value)
    return images


def _rows_from_top(tex: Any, top: bool, type_name: str) -> None:
    """A Vulkan shader's image keeps its rows top first (imageStore at y = 0 writes the top
    row): its picture() is then upright unflipped. Cube faces and buffers have no such rows."""
    if top and not type_name.endswith(("Cube", "CubeShadow", "Buffer")):
        tex.top_first = True


def set_value(fx: Effect, name: str, value: Any) -> None:
    """fx[name] = value for a --set (or a sweep's, a page's value): UniformError for a sampler or
    image uniform, whose number is the texture unit glslkit binds (give it a texture instead),
    and the effect's UniformError for a wrong value."""
    info = fx.uniforms.get(name)
    if info is not None and info.type.base in ("sampler", "image"):
        flag = "--image" if info.type.base == "image" else _flag("textures", name)
        raise UniformError(f"--set {name}=...: {name!r} is a {info.type.name}; give it a texture "
                         f"({flag}=FILE), not a number")  # fmt: skip
    fx[name] = value


def value_from_file(path: str, name: str) -> Any:
    """--set NAME=FILE: a .npy array (a structured one for structs) or a .json value (numbers,
    lists, {member: value} objects and lists of them)."""
    import json

    from .._files import read_bytes
    from ..images import load_array

    require_files([path])
    if path.lower().endswith(".npy"):
        return load_array(path, structured=True)
    try:
        return json.loads(read_bytes(path, "points").decode("utf-8"))
    except (ValueError, UnicodeDecodeError, RecursionError) as exc:
        raise InputError(f"--set {name}: not JSON ({exc})", path=path) from None


def unbound_or_refuse(fx: Effect, rasterized: bool = True) -> None:
    """InputError for an active sampler or image uniform nothing was given for: a render
    never reads zeros from a texture nobody bound (a black or grey picture with exit 0). Not
    `rasterized` (a capture): only those the vertex-processing stages read."""
    skip = frozenset() if rasterized else fx.fragment_only
    names = [
        n for n in fx.uniforms if not n.startswith("_gk_") and n not in skip
    ]  # glslkit's own (overdraw counts) are bound at the draw
    missing = [(n, fx.uniforms[n.split("[")[0]].type.name) for n in fx.unbound_samplers(names)]
    if not missing:
        return
    flags = []
    for name, type_name in missing:
        is_image = type_name.startswith(("image", "iimage", "uimage"))
        if (
            is_image
            and image_shape(type_name)[1] not in IMAGE_SHAPES
            or (not is_image and not supplied(type_name))
        ):
            flags.append(f"a {type_name} from Python (fx['{name}'] = texture): glslkit makes no "
                         f"{type_name} from flags")  # fmt: skip
        elif re.fullmatch(r"iChannel\d", name):
            flags.append(f"--channel {name[-1]}=IMAGE")
        elif is_image:
            flags.append(
                f"--image {name}={_image_example(type_name)}:FORMAT (or --texture {name}=FILE)"
            )
        elif (
            name in fx.uniforms and fx.uniforms[name].array_length > 1
        ):  # a whole array of samplers
            last = fx.uniforms[name].array_length - 1
            flags.append(
                f"--texture {name}[0]={_example(type_name)} ... --texture {name}[{last}]=..."
            )
        else:
            flags.append(f"--texture {name}={_example(type_name)}")
    listed = ", ".join(f"{t} {n}" + (f"[{fx.uniforms[n].array_length}]" if n in fx.uniforms
                                     and fx.uniforms[n].array_length > 1 else "") for n, t in missing)  # fmt: skip
    path, line = fx.declarations.declared_at(missing[0][0].split("[")[0])
    if path is None or path.startswith("<"):  # glslkit's prelude (iChannel0), SPIRV-Cross's text
        path, line = fx.source.first_use(missing[0][0]) or (path, line)
    raise InputError(f"{listed} ha{'ve' if len(missing) > 1 else 's'} nothing bound; "
                     f"give {' and '.join(flags)}", path=path or fx.source.name, line=line)  # fmt: skip


def _as_image_format(gpu: Context, fx: Effect, name: str, tex: Any, flag: str) -> Any:
    """A file's texture in the format its image uniform's layout() declares (a PNG is rgba8:
    for `layout(rgba32f)` its values 0..1 as floats, its first channels for fewer); the
    texture itself where they agree or nothing is declared. UsageError for an integer format
    from a normalized file."""
    from ..gpu import FORMATS

    declared = fx.declarations.image_format(name)
    if (
        declared is None
        or declared == tex.format
        or declared not in FORMATS
        or tex.shape != "2D"
        or tex.format not in FORMATS
    ):
        return tex
    comps, mdtype, _ = FORMATS[declared]
    data = tex.read()
    if FORMATS[tex.format][1] == "f1":  # normalized 8-bit: the 0..1 values GL would read
        if mdtype[0] in "iu":
            tex.release()
            raise UsageError(f"{flag}=...: '{name}' is layout({declared}), integers; a picture holds "
                             "0..1 colours: give a .npy of integers")  # fmt: skip
        data = data.astype(np.float32) / 255.0
    out = np.zeros((*data.shape[:2], comps), data.dtype)
    n = min(comps, data.shape[-1])
    out[..., :n] = data[..., :n]
    if comps == 4 and n < 4:
        out[..., 3] = 1.0 if mdtype[0] == "f" else 0
    made = gpu.texture(tex.size, declared, out if comps > 1 else out[..., 0])
    tex.release()
    return made


def _image_example(type_name: str) -> str:
    shape = image_shape(type_name)[1]
    return {"3D": "WxHxD", "2DArray": "WxHxLAYERS", "Cube": "WxW", "Buffer": "N"}.get(shape, "WxH")


def _example(type_name: str) -> str:
    shape = type_name.split("sampler", 1)[-1]
    return {
        "Cube": "+X.png,-X.png,+Y.png,-Y.png,+Z.png,-Z.png (or a cross image, or a (6,H,W,C) .npy)",
        "2DArray": "LAYERS.npy (or a.png,b.png,...)",
        "3D": "VOLUME.npy (L,H,W[,C])",
        "Buffer": "VALUES.npy (N[,C])",
        "2DShadow": "DEPTHS.npy (H,W in 0..1)",
        "CubeShadow": "DEPTHS.npy (6,S,S in 0..1)",
    }.get(shape, "IMAGE")


def bind_buffer(gpu: Context, fx: Effect, name: str, spec: str) -> Any:
    """A storage buffer for block `name`, bound and returned (the caller owns it): `spec`
    bytes of zeros, or a .npy file's values (converted to the block's element type where it
    is one array: see scene/_buffers.py; records at the block's offsets). Padded to the
    driver's block size; a runtime-sized array is bound as the bytes given, so its length()
    counts them. UsageError for BYTES, InputError for a file, whose bytes end inside an
    element of the runtime array, or (a file) are more than a block of fixed members holds."""

    key = fx.block_name(name)
    need = fx.driver_blocks()[key].size
    runtime = _runtime_array(fx, key)
    counted = is_byte_count(spec)
    if bad_byte_count(spec):
        raise UsageError(f"--buffer {name}={spec}: BYTES is a whole number of bytes, 0 or more "
                         "(--buffer Data=1024), or give a .npy file")  # fmt: skip
    if counted and int(spec) == 0 and runtime is not None and runtime.offset == 0:
        raise UsageError(f"--buffer {name}=0: block '{key}' is one runtime-sized array, and 0 bytes "
                         f"hold none of its elements ({runtime.strides[0]} bytes each): give at "
                         "least one")  # fmt: skip
    if counted:
        given, fmt = int(spec), array_format(fx, key)
        if runtime is None and given > need:  # fixed members: zeros up to the driver's size
            raise UsageError(f"--buffer {name}={given}: block '{key}' has no runtime-sized array and "
                             f"holds {need} bytes; give --buffer {name}={need} (fewer are padded "
                             "with zeros to its size)")  # fmt: skip
        if fmt is not None and given > need and (given - fmt.offset) % fmt.stride:
            raise UsageError(f"--buffer {name}={given}: {given} bytes is not a whole number of "
                             f"{fmt.describe()} elements ({fmt.stride} bytes each"
                             f"{f' after {fmt.offset}' if fmt.offset else ''}); give a multiple")  # fmt: skip
        data = None
    else:
        data = _buffer_file(fx, key, name, spec, need, runtime)
        given = len(data)
    if (
        runtime is not None
        and given > runtime.offset
        and (given - runtime.offset) % runtime.strides[0]
    ):
        after = f" after the {runtime.offset} bytes before it" if runtime.offset else ""
        what = (f"--buffer {name}: {given} bytes are not a whole number of {runtime.strides[0]}-byte "
                f"elements of {key}.{runtime.name}{after}")  # fmt: skip
        if counted:
            raise UsageError(f"{what}; give a multiple")
        raise InputError(f"{what}; give a structured array of its members (or as many bytes as "
                         "whole elements)", path=spec)  # fmt: skip
    if data is None:
        buf = gpu.buffer(size=max(given, need, 4))
    else:
        buf = gpu.buffer((data + bytes(max(need - len(data), 0))) or bytes(4))
    if given < buf.size and (runtime is not None or not counted):
        buf.filled = given  # what was given; the rest pads to the block's minimum
        if runtime is not None:  # length() counts the elements given (a range of at least 1 byte)
            buf.bound_size = max(given, runtime.offset, 1)
    try:
        fx.bind_block(key, buf)
    except BaseException:
        buf.release()
        raise
    return buf


def _buffer_file(fx: Effect, key: str, name: str, spec: str, need: int, runtime: Any) -> bytes:
    """A --buffer file's bytes for block `key` (see bind_buffer), not yet padded."""
    from ..images import load_array

    require_files([spec])
    arr = load_array(spec, structured=True)
    fmt = array_format(fx, key)
    if arr.dtype.names and fmt is not None and len(arr.dtype.names) == 1:
        member = fx.block_layout(key).fields[-1].name  # records of one field: its values
        if arr.dtype.names[0] != member:
            raise InputError(f"--buffer {name}: records of one field '{arr.dtype.names[0]}', "
                             f"but block '{key}' is the one array '{member}': name the field "
                             f"{member}, or save the plain array", path=spec)  # fmt: skip
        arr = arr[member]
    if arr.dtype.names:  # records: packed member by member at the block's own offsets
        layout = fx.block_layout(key)
        values = struct_values(arr, layout, f"--buffer {name}", spec)
        try:
            return layout.pack(values)
        except LayoutError as exc:
            raise InputError(f"--buffer {name}: {exc.message}", path=spec) from None
    data = to_bytes(arr, fmt, f"--buffer {name}", spec)
    if fmt is None and runtime is None:
        try:
            most = max(need, fx.block_layout(key).size)
        except GlslkitError:
            most = need
        if len(data) > most:
            raise InputError(f"--buffer {name}: {len(data)} bytes for block '{key}', which holds "
                             f"{most}: the file is not this block's data", path=spec)  # fmt: skip
    return data


def _runtime_array(fx: Effect, key: str) -> Any:
    """Block `key`'s runtime-sized array (its last member, a layout Field), or None when it has
    none or glslkit cannot lay the block out."""
    try:
        last = fx.block_layout(key).fields[-1]
    except (GlslkitError, IndexError):
        return None
    return last if last.dims and last.dims[0] is None and last.strides else None


def attachments_for(effect: Effect) -> list[tuple[str, str]]:
    """One attachment per declared fragment output, by name, in location order, format by type."""
    outputs = effect.declarations.get("fragment")
    if outputs is None:
        return [("", "rgba8")]
    items = list(outputs.outputs.items())
    placed = {v.location: (n, v) for n, v in items if v.location is not None}
    free = [(n, v) for n, v in items if v.location is None]  # the linker's: the locations left
    if len(placed) + len(free) == len(items) and all(loc < len(items) for loc in placed):
        items = [placed[i] if i in placed else free.pop(0) for i in range(len(items))]
    else:  # locations past the outputs' count, or two at one: in order, for bind_outputs to name
        items.sort(key=lambda kv: (kv[1].location is None, kv[1].location or 0))
    return [(name, OUTPUT_FORMATS.get(v.glsl_type, "rgba32f")) for name, v in items]


# a fragment output's attachment by its type: floats as 32-bit floats, integers as integers
# (an integer output into a normalized or float attachment is undefined: zeros or bit noise);
# three components take four (no GL driver must render to an RGB integer format)
OUTPUT_FORMATS = {"float": "r32f", "vec2": "rg32f", "vec3": "rgba32f", "vec4": "rgba32f",
                  "int": "r32i", "ivec2": "rg32i", "ivec3": "rgba32i", "ivec4": "rgba32i",
                  "uint": "r32ui", "uvec2": "rg32ui", "uvec3": "rgba32ui", "uvec4": "rgba32ui"}  # fmt: skip


def attachments(fx: Effect, wanted: set[str], notes: list[str]) -> list[Any]:
    """rgba8 for one output (what a screen shows); every declared output by name for MRT.
    `wanted`: the fragment outputs asked for by name (InputError for one not declared)."""

    declared = fx.declarations.get("fragment")
    outs = declared.outputs if declared else {}
    frag = fx.source.stages.get("fragment")
    data = sorted(
        {int(i) for i in re.findall(r"\bgl_FragData\s*\[\s*(\d+)\s*\]", frag.text)}
        if frag
        else set()
    )
    if not outs and any(data):  # GLSL 1.x's MRT: glslkit saves draw buffer 0
        notes.append(f"-o saves gl_FragData[0]; {', '.join(f'gl_FragData[{i}]' for i in data if i)} not "
                     "saved (--out names outputs: write layout(location = N) out variables, #version 300 es or "
                     "330 core, to save each)")  # fmt: skip
    if not wanted and len(outs) <= 1:
        kind = next(iter(outs.values())).glsl_type if outs else "vec4"
        if kind.startswith(("int", "uint", "ivec", "uvec")):  # an integer output needs integers
            return [OUTPUT_FORMATS[kind]]
        return ["rgba8"]
    color = attachments_for(fx)
    names = {n for n, _ in color}
    if wanted - names:
        raise InputError(  # a name the shader lacks: exit 1, as dispatch's --out
            f"--out {sorted(wanted - names)[0]}=...: no fragment output of that name "
            + (f"(outputs: {', '.join(sorted(names))})" if names - {""} else
               f"(the shader writes {'gl_FragData[]' if data else 'gl_FragColor'}, no named output: -o "
               f"saves {'gl_FragData[0]' if data else 'it'}, or --out depth)")
        )  # fmt: skip
    unsaved = sorted(names - wanted - {color[0][0]})
    if unsaved:
        notes.append(f"-o saves output '{color[0][0]}'; {', '.join(unsaved)} not saved "
                     f"(save them with --out {unsaved[0]}=PATH)")  # fmt: skip
    return color


class Scene:
    """A Job made on one context: its effect, mesh, inputs and target, owned together (one
    ExitStack) and released by `release()` or `with`. A compute job has no mesh or target:
    `dispatch()` runs it (`compute=True`: a job that must be one; `draws=True`: one that must draw). Errors: UsageError for a wrong invocation (a missing file, a flag
    the effect cannot take), ShaderError / InputError / UniformError for the effect and its
    inputs; nothing is left allocated when the constructor raises."""

    def __init__(self, gpu: Context, job: Job, *, overdraw: bool = False,
                 varyings: Sequence[str] = (), compute: bool = False, draws: bool = False):  # fmt: skip
        self.gpu, self.job = gpu, job
        self.notes: list[str] = []
        self._own = contextlib.ExitStack()
        self.mesh: geometry.Mesh | None = None
        self.target: Target | None = None
        self.names: list[str] = []
        try:
            overrides: dict[str, Any] = (
                {"overdraw": True, "debug": False, "probes": ()} if overdraw else {}
            )
            if varyings:  # linked for transform feedback: its inputs checked against that program
                overrides["varyings"] = tuple(varyings)
            self.effect = fx = self._own.enter_context(
                load_effect(gpu, job, self.notes, **overrides)
            )
            if compute and not fx.is_compute:  # before its outputs are taken for attachments
                raise UsageError(
                    f"{fx.source.name} has no compute shader; render it with glslkit render"
                )
            if (draws or overdraw or varyings) and fx.is_compute:  # before its inputs are asked for
                raise UsageError(f"{job.effect.name} is a compute shader; dispatch it (glslkit "
                                 "dispatch, with --out for what it writes)")  # fmt: skip
            if not fx.is_compute:
                self.mesh = mesh_for(job, fx, self.notes)
                if job.draw.wireframe and self.mesh.name == "fullscreen":
                    self.notes.append("--wireframe: the full-screen triangle's edges lie outside "
                                      "the target, so this wireframe shows nothing")  # fmt: skip
            self.images = apply_inputs(gpu, fx, job.inputs, self._own)
            unbound_or_refuse(fx, rasterized=not varyings)
            extra = self.extras()
            if not fx.is_compute:
                wanted = {n for n, _ in job.outputs if n != "depth" and n not in extra}
                color = attachments(fx, wanted, self.notes)
                self.names = [c[0] if isinstance(c, tuple) else "color" for c in color]
                d = job.draw
                self.target = self._own.enter_context(
                    gpu.target(d.pixels, color=color, depth=True, samples=d.samples)
                )
            self.camera = camera_for(job.camera, self.mesh)
            self._plans: dict[bool, Any] = {}
            self._wire_plan: Any = None
        except BaseException:
            self._own.close()
            raise

    # -- drawing ------------------------------------------------------------
    def plan(self, wireframe: bool | None = None) -> Any:
        """The draw plan (made once per wireframe setting); its notes join the scene's."""
        if self.target is None or self.mesh is None:
            raise UsageError(f"{self.job.effect.name} is a compute shader; dispatch it")
        wire = self.job.draw.wireframe if wireframe is None else wireframe
        if wire not in self._plans:
            d = self.job.draw
            plan = self.target.plan(self.effect, self.mesh, mode=d.mode, patch_vertices=d.patch_vertices,
                                    wireframe=wire, cull=d.cull, front_face=d.front_face, depth_test=d.depth_test,
                                    depth_write=d.depth_write, blend=d.blend,
                                    point_size=d.point_size)  # fmt: skip
            self._plans[wire] = plan
            self.notes += [n for n in plan.notes if n not in self.notes]
        return self._plans[wire]

    @property
    def reads_clock(self) -> bool:
        """Whether frames differ in time: the effect reads a time or frame uniform (a
        convention role, or one the job sets)."""
        roles = {r for _, r, _ in self.plan().conventions}
        given = {n for n, _ in self.job.inputs.values}
        return bool({"time", "frame", "time_delta"} & roles or {"time", "frame"} & given)

    @contextlib.contextmanager
    def values(self, values: Mapping[str, Any] | None) -> Iterator[None]:
        """Uniform values for the frames drawn inside; the job's own restored after."""
        fx = self.effect
        if not values:
            yield
            return
        base = dict(fx.values)
        try:
            for name, value in values.items():
                set_value(fx, name, value)
            yield
        finally:
            for name in values:
                if name in base:
                    fx[name] = base[name]
                else:
                    fx.unset(name)

    def render(self, *, time: float = 0.0, frame: int = 0, camera: geometry.OrbitCamera | None = None,
               wireframe: bool | None = None, mouse: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
               values: Mapping[str, Any] | None = None, depth: bool = False,
               read: bool = True) -> Frame:  # fmt: skip
        """Clear, draw and read one frame at `time` seconds / `frame` (the job's fps), from
        `camera` (default: the job's, else the mesh framed); `values` override uniforms for
        this frame only. `read=False` skips the readback (animations read themselves)."""
        d = self.job.draw
        wire = d.wireframe if wireframe is None else wireframe
        overlay = wire and not d.wireframe_own

        plan = self.plan(False if overlay else wire)
        assert self.target is not None
        with self.values(values):
            self.effect.reset_counters()  # a frame's counts are its own
            self.target.clear(d.background)
            stats = plan.draw(camera=camera or self.camera, instances=d.instances, time=time,
                              frame=frame, fps=d.fps, mouse=mouse, stats=True)  # fmt: skip
            images = {n: self.target.picture(i) for i, n in enumerate(self.names)} if read else {}
            z = self.target.depth_picture() if depth else None
            if overlay and read:
                lines = self._wire(camera=camera or self.camera, instances=d.instances, time=time,
                                   frame=frame, fps=d.fps, mouse=mouse)  # fmt: skip
                images = {n: _overlaid(img, lines) for n, img in images.items()}
        printed = self.effect.debug_records() if self.effect._debug is not None else None
        counters = self.effect.read_counters()
        return Frame(images, z, stats, printed, tuple(self.notes), counters)

    def _wire(self, **draw: Any) -> np.ndarray:
        """Where the overlay's lines are ((H, W) bool, top row first): the effect's geometry
        drawn as edges, without depth test, into a target of its own."""
        if self._wire_plan is None:
            assert self.target is not None and self.mesh is not None
            d = self.job.draw
            target = self._own.enter_context(
                self.gpu.target(self.target.size, color=["rgba8"], depth=False)
            )
            self._wire_plan = target.plan(self.effect, self.mesh, mode=d.mode,
                                          patch_vertices=d.patch_vertices, wireframe="overlay",
                                          cull=d.cull, front_face=d.front_face, depth_test=False)  # fmt: skip
        plan = self._wire_plan
        plan.target.clear((0.0, 0.0, 0.0, 0.0))
        plan.draw(**draw)
        lines: np.ndarray = plan.target.picture(0)[..., 3] > 0
        return lines

    def extras(self) -> dict[str, str]:
        """The outputs a job may name besides fragment outputs and 'depth': image uniforms,
        storage blocks and atomic counters, name -> what it is ('image' has rows and is a
        picture; 'image buffer', 'storage block' and 'atomic counter' are saved as they are)."""
        fx = self.effect
        out = {n: "image buffer" if u.type.name.endswith("Buffer") else "image"
               for n, u in fx.uniforms.items() if u.type.base == "image"}  # fmt: skip
        for n, u in fx.uniforms.items():  # each element of an array of images by its own name
            if u.type.base == "image" and u.array_length > 1:
                out |= dict.fromkeys((f"{n}[{i}]" for i in range(u.array_length)), out[n])
        out |= (
            {n: "storage block" for n, b in fx.driver_blocks().items() if b.kind == "buffer"}
            if fx.blocks
            else {}
        )
        out |= dict.fromkeys(fx.counters.names, "atomic counter")
        return out

    def extra(self, name: str) -> np.ndarray:
        """The contents of an image uniform ((H, W, C) as a picture, top row first; or
        (layers, H, W, C) each top row first), a storage block (see
        read_block) or an atomic counter (uint32) after the last draw or dispatch."""
        kind = self.extras().get(name)
        if kind in ("image", "image buffer"):
            tex = self.images.get(name) or self.images.get(f"{name}[0]")  # an array: element 0
            if tex is None:
                raise UsageError(f"--out {name}=...: nothing was given for image {name}; give it "
                                 f"with --image {name}=WxH:FORMAT (or --texture {name}=FILE)")  # fmt: skip
            return np.asarray(tex.picture() if kind == "image" else tex.read())
        if kind == "storage block":
            return self.read_block(name)
        if kind == "atomic counter":
            return np.atleast_1d(np.asarray(self.effect.read_counters()[name], np.uint32))
        raise UsageError(f"--out {name}=...: no image, storage block or atomic counter {name!r}")

    def dispatch(
        self, groups: tuple[int, int, int] | None = None, repeat: int = 1
    ) -> tuple[int, int, int]:
        """Run a compute job `repeat` times over `groups` (default: one invocation a texel of
        the first image, else one group); the groups used."""
        fx = self.effect
        if not fx.is_compute:
            raise UsageError(f"{self.job.effect.name} has no compute shader; render it")
        if groups is not None:  # the flag's value: a usage error (exit 2) where it cannot run
            from ..gpu._blocks import check_groups

            try:
                check_groups(self.gpu, groups)
            except InputError as exc:
                raise InputError(f"--groups {','.join(map(str, groups))}: {exc.message}") from None
        groups = groups or self._cover()
        unset = [u for u in fx.unset_uniforms()
                 if u.type.base not in ("sampler", "image") and not u.name.startswith("_gk_")]  # fmt: skip
        if unset:  # a compute shader fills no uniform by convention: every one needs a value
            first = unset[0].name
            path, line = fx.declarations.declared_at(first)
            raise UniformError(f"uniform{'s' * (len(unset) > 1)} not set: "
                               f"{', '.join(f'{u.type.name} {u.name}' for u in unset)}. Set "
                               f"{'them' if len(unset) > 1 else 'it'} (--set {first}=VALUE, or "
                               f"fx['{first}'] = ...) or give a default in the shader "
                               "(uniform float x = 1.0;)", path=path or fx.source.name, line=line)  # fmt: skip
        fx.reset_counters()
        for _ in range(repeat):
            fx.dispatch(*groups)
        self.gpu.finish()
        self.gpu.check_gl(f"dispatching {fx.source.name}")
        return groups

    def read_block(self, name: str, dtype: Any = None) -> np.ndarray:
        """A storage block's contents now: in its element type, one row per element, where it
        is one array of a basic type; records (a structured array at GL's offsets), one an
        element of its one array of structs or one for a block of fixed members; else (or with
        `dtype`) the raw bytes viewed as `dtype` (default uint8). A block whose members were set
        by name reads glslkit's buffer for it; UsageError where the block has no buffer."""

        fx = self.effect
        key = fx.block_name(name)
        bound = fx.bound_blocks.get(key)
        if bound is None and fx.block_values.get(key):  # members set by name: glslkit's buffer
            from ..gpu._plan import auto_blocks

            auto_blocks(fx)
            bound = fx.bound_blocks.get(key)
        if bound is None:
            raise UsageError(f"--out {name}=...: block '{key}' has no buffer; give it one with "
                             f"--buffer {name}=FILE.npy|BYTES")  # fmt: skip
        obj = bound[0]
        raw = (obj.buffer if hasattr(obj, "buffer") else obj.buf).read()
        filled = getattr(obj, "filled", None)
        runtime = _runtime_array(fx, key) if filled is not None else None
        if runtime is not None and filled >= runtime.offset:
            raw = raw[:filled]  # a runtime array's padding to the block's minimum is not data
        fmt = array_format(fx, key)
        if dtype is None and fmt is not None:
            return from_bytes(raw, fmt)
        if dtype is None:
            records = block_records(fx.block_layout(key), raw)
            if records is not None:
                return records
            self.notes.append(f"--out {name}: raw bytes (uint8): numpy has no view of block "
                              f"'{key}' (padding inside an array or matrix, or a runtime array "
                              "after other members); `glslkit layout` shows its offsets, --dtype "
                              "views the bytes")  # fmt: skip
        dt = np.dtype(dtype or np.uint8)
        if len(raw) % dt.itemsize:
            raise UsageError(f"--dtype {dt.name}: block '{key}' holds {len(raw)} bytes, not a "
                             f"whole number of {dt.itemsize}-byte {dt.name}s; choose a dtype "
                             "whose size divides it")  # fmt: skip
        return np.frombuffer(raw, dt).copy()

    def _cover(self) -> tuple[int, int, int]:
        """One invocation a texel of the first image; else, for a 1-D work group, one an element
        of the first bound runtime-sized storage array (--buffer Particles=p.npy); else one
        group. Says which."""
        fx = self.effect
        lx, ly, lz = fx.declarations.local_size()
        if self.images:
            name, image = next(iter(self.images.items()))
            w, h = image.size
            groups = (-(-w // lx), -(-h // ly), 1)
            self.notes.append(f"no --groups: {groups[0]}x{groups[1]} groups, an invocation a "
                              f"texel of {name} ({w}x{h})")  # fmt: skip
            return groups
        for name, (buffer, _) in fx.bound_blocks.items():
            if name.startswith("_glslkit_"):  # printf's records: not the user's data
                continue
            last = _runtime_array(fx, name)
            if last is None:
                continue
            size = buffer.size if getattr(buffer, "filled", None) is None else buffer.filled
            n = max(0, (size - last.offset) // last.strides[0])
            if not n:
                self.notes.append(
                    f"no --groups: {name}.{last.name} holds no elements; nothing to run"
                )
                return (0, 1, 1)
            if ly == lz == 1:  # a 2-D or 3-D group: which axis walks the array is the shader's
                g = -(-n // lx)
                self.notes.append(f"no --groups: {g} group{'s' * (g != 1)} of {lx}, an invocation an "
                                  f"element of {name}.{last.name} ({n} element{'s' * (n != 1)})")  # fmt: skip
                return (-(-n // lx), 1, 1)
            break
        self.notes.append("no --groups: one work group (give --groups X,Y,Z for more)")
        return (1, 1, 1)

    # -- owning -------------------------------------------------------------
    def own(self, obj: Any) -> Any:
        """Release `obj` with the scene (anything with release()); returns it."""
        self._own.callback(obj.release)
        return obj

    def release(self) -> None:
        """Free everything the scene made; safe to call twice."""
        self._own.close()

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
