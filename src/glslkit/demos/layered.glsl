// glslkit demo layered: layered rendering. One draw fills all six faces of a 2D array texture:
// the geometry shader runs six times per triangle (invocations = 6), picks the face with
// gl_Layer and projects with that face's camera. layered_face.glsl draws the same scene
// through one camera: the reference, face by face.
#version 400 core
uniform mat4 model;

-- Vertex
in vec3 in_Position;
in vec3 in_Normal;
out vec3 vWorld;
out vec3 vNormal;
void main() {
    vWorld = (model * vec4(in_Position, 1.0)).xyz;
    vNormal = mat3(model) * in_Normal;
}

-- Geometry
layout(triangles, invocations = 6) in;
layout(triangle_strip, max_vertices = 3) out;
uniform mat4 faceViewProj[6];
in vec3 vWorld[];
in vec3 vNormal[];
out vec3 gWorld;
out vec3 gNormal;
void main() {
    for (int i = 0; i < 3; ++i) {
        gl_Layer = gl_InvocationID;  // the face this invocation draws into
        gWorld = vWorld[i];
        gNormal = vNormal[i];
        gl_Position = faceViewProj[gl_InvocationID] * vec4(vWorld[i], 1.0);
        EmitVertex();
    }
    EndPrimitive();
}

-- Fragment
#include "layered_shade.glsl"
