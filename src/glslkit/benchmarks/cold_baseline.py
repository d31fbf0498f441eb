# mypy: ignore-errors
"""The baseline for glslkit's cold-render goal: the icosphere rendered by a plain moderngl
script, process start to PNG (what `glslkit render examples/icosphere.glsl ...` does).

    python cold_baseline.py EFFECT OUT.png [SIZE]
"""

import sys

import moderngl
import numpy as np
from PIL import Image

with open(sys.argv[1]) as f:
    SRC = f.read()
SIZE = int(sys.argv[3]) if len(sys.argv) > 3 else 512
STAGES = {"vertex_shader": "_VERTEX_", "tess_control_shader": "_TESSCONTROL_",
          "tess_evaluation_shader": "_TESSEVAL_", "geometry_shader": "_GEOMETRY_",
          "fragment_shader": "_FRAGMENT_"}  # fmt: skip


def stage(macro: str) -> str:
    head, _, body = SRC.partition("#version 400 core\n")
    return f"#version 400 core\n#define {macro} 1\n{body}"


def main() -> None:
    ctx = moderngl.create_context(standalone=True, backend="egl", require=400)
    prog = ctx.program(**{k: stage(v) for k, v in STAGES.items()})
    t = (1 + 5**0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t],
                  [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], "f4")  # fmt: skip
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    faces = np.array([0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2,
                      10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11,
                      6, 2, 10, 8, 6, 7, 9, 8, 1], "u4")  # fmt: skip
    proj = np.array([[1.81, 0, 0, 0], [0, 2.41, 0, 0], [0, 0, -1.02, -0.06], [0, 0, -1, 0]], "f4")
    view = np.eye(4, dtype="f4")
    view[2, 3] = -3.1
    prog["projMatrix"].write(proj.T.tobytes())
    prog["modelviewMatrix"].write(view.T.tobytes())
    prog["innerTess"].value = 4.0
    prog["outerTess"].value = 4.0
    vao = ctx.vertex_array(prog, [(ctx.buffer(v.tobytes()), "3f", "in_Position")],
                           index_buffer=ctx.buffer(faces.tobytes()), index_element_size=4)  # fmt: skip
    fbo = ctx.framebuffer([ctx.texture((SIZE, SIZE), 4)], ctx.depth_texture((SIZE, SIZE)))
    fbo.use()
    fbo.clear(0, 0, 0, 1, depth=1.0)
    ctx.enable(moderngl.DEPTH_TEST)
    ctx.patch_vertices = 3
    vao.render(moderngl.PATCHES)
    img = np.frombuffer(fbo.read(components=4), "u1").reshape(SIZE, SIZE, 4)[::-1]
    Image.fromarray(img).save(sys.argv[2])


main()
