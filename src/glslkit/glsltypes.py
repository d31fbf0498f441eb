"""GLSL types: GL enums as names, with the shape and scalar kind a value must have. No GL."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class GlslType:
    name: str
    base: str  # "float" | "double" | "int" | "uint" | "bool" | "sampler" | "image"
    columns: int = 1  # matrices: column count; vectors and scalars: 1
    rows: int = 1  # components per column

    @property
    def components(self) -> int:
        return self.columns * self.rows

    @property
    def is_matrix(self) -> bool:
        return self.columns > 1

    @property
    def scalar_size(self) -> int:
        return 8 if self.base == "double" else 4


def _table() -> dict[int, GlslType]:
    t: dict[int, GlslType] = {}
    vec = {
        "float": (0x1406, 0x8B50, 0x8B51, 0x8B52, ""),
        "double": (0x140A, 0x8FFC, 0x8FFD, 0x8FFE, "d"),
        "int": (0x1404, 0x8B53, 0x8B54, 0x8B55, "i"),
        "uint": (0x1405, 0x8DC6, 0x8DC7, 0x8DC8, "u"),
        "bool": (0x8B56, 0x8B57, 0x8B58, 0x8B59, "b"),
    }
    for base, (scalar, v2, v3, v4, prefix) in vec.items():
        t[scalar] = GlslType(base, base)
        for n, code in ((2, v2), (3, v3), (4, v4)):
            t[code] = GlslType(f"{prefix}vec{n}", base, 1, n)
    mats = {
        "float": {
            (2, 2): 0x8B5A, (3, 3): 0x8B5B, (4, 4): 0x8B5C, (2, 3): 0x8B65, (2, 4): 0x8B66,
            (3, 2): 0x8B67, (3, 4): 0x8B68, (4, 2): 0x8B69, (4, 3): 0x8B6A,
        },
        "double": {
            (2, 2): 0x8F46, (3, 3): 0x8F47, (4, 4): 0x8F48, (2, 3): 0x8F49, (2, 4): 0x8F4A,
            (3, 2): 0x8F4B, (3, 4): 0x8F4C, (4, 2): 0x8F4D, (4, 3): 0x8F4E,
        },
    }  # fmt: skip
    for base, table in mats.items():
        prefix = "d" if base == "double" else ""
        for (c, r), code in table.items():
            name = f"{prefix}mat{c}" if c == r else f"{prefix}mat{c}x{r}"
            t[code] = GlslType(name, base, c, r)
    samplers = {
        0x8B5D: "sampler1D", 0x8B5E: "sampler2D", 0x8B5F: "sampler3D", 0x8B60: "samplerCube",
        0x8B61: "sampler1DShadow", 0x8B62: "sampler2DShadow", 0x8DC0: "sampler1DArray",
        0x8DC1: "sampler2DArray", 0x8DC3: "sampler1DArrayShadow", 0x8DC4: "sampler2DArrayShadow",
        0x8DC5: "samplerCubeShadow", 0x8DC2: "samplerBuffer", 0x9108: "sampler2DMS",
        0x910B: "sampler2DMSArray", 0x8B63: "sampler2DRect", 0x8B64: "sampler2DRectShadow",
        0x900C: "samplerCubeArray", 0x900D: "samplerCubeArrayShadow",
    }  # fmt: skip
    for prefix, codes in {"i": (0x8DC9, 0x8DCA, 0x8DCB, 0x8DCC, 0x8DCE, 0x8DCF, 0x9109, 0x910C, 0x8DD0, 0x8DCD, 0x900E),
                          "u": (0x8DD1, 0x8DD2, 0x8DD3, 0x8DD4, 0x8DD6, 0x8DD7, 0x910A, 0x910D, 0x8DD8, 0x8DD5, 0x900F)}.items():  # fmt: skip
        shapes = (
            "1D",
            "2D",
            "3D",
            "Cube",
            "1DArray",
            "2DArray",
            "2DMS",
            "2DMSArray",
            "Buffer",
            "2DRect",
            "CubeArray",
        )
        samplers.update(
            {code: f"{prefix}sampler{shape}" for code, shape in zip(codes, shapes, strict=True)}
        )
    for code, name in samplers.items():
        t[code] = GlslType(name, "sampler")
    image_shapes = (
        "1D",
        "2D",
        "3D",
        "2DRect",
        "Cube",
        "Buffer",
        "1DArray",
        "2DArray",
        "CubeArray",
        "2DMS",
        "2DMSArray",
    )
    images = {}
    for start, prefix in (
        (0x904C, ""),
        (0x9057, "i"),
        (0x9062, "u"),
    ):  # GL lists them in this order
        images.update({start + k: f"{prefix}image{shape}" for k, shape in enumerate(image_shapes)})
    for code, name in images.items():
        t[code] = GlslType(name, "image")
    return t


GL_TYPES = _table()
GLSL_TYPES = {t.name: t for t in GL_TYPES.values()}


def glsl_type(gl_type: int) -> GlslType:
    return GL_TYPES.get(gl_type, GlslType(f"<GL type 0x{gl_type:04X}>", "unknown"))
