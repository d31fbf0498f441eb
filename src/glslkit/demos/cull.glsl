// glslkit demo cull: frustum culling in the tessellation control shader (the lecture's example).
// A patch whose four corners all lie outside one clip plane gets tessellation level 0: GL
// discards it before the tessellator runs. (The lecture tests "every corner is off screen",
// which also drops a large patch that spans the view with its corners outside; testing one
// plane at a time keeps those.) CULL=0 turns it off for the comparison.
#version 400 core
#ifndef CULL
#define CULL 1
#endif
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform float level = 6.0;

-- Vertex
#include "patch_vertex.glsl"

-- TessControl
layout(vertices = 4) out;
in vec3 vPosition[];
out vec3 tcPosition[];

bool outsideOnePlane(vec4 c[4]) {
    for (int axis = 0; axis < 3; ++axis) {
        bool below = true, above = true;
        for (int k = 0; k < 4; ++k) {
            below = below && c[k][axis] < -c[k].w;
            above = above && c[k][axis] > c[k].w;
        }
        if (below || above) return true;
    }
    return false;
}

void main() {
    tcPosition[gl_InvocationID] = vPosition[gl_InvocationID];
    if (gl_InvocationID == 0) {
        mat4 pmv = projMatrix * modelviewMatrix;
        vec4 c[4];
        for (int k = 0; k < 4; ++k) c[k] = pmv * vec4(vPosition[k], 1.0);
        float l = (CULL != 0 && outsideOnePlane(c)) ? 0.0 : level;
        gl_TessLevelInner[0] = l;
        gl_TessLevelInner[1] = l;
        gl_TessLevelOuter[0] = l;
        gl_TessLevelOuter[1] = l;
        gl_TessLevelOuter[2] = l;
        gl_TessLevelOuter[3] = l;
    }
}

-- TessEval
layout(quads, equal_spacing, ccw) in;
in vec3 tcPosition[];
out vec3 tePosition;
void main() {
    vec3 a = mix(tcPosition[0], tcPosition[1], gl_TessCoord.x);
    vec3 b = mix(tcPosition[3], tcPosition[2], gl_TessCoord.x);
    vec3 p = mix(a, b, gl_TessCoord.y);
    p.y = 0.15 * sin(3.0 * p.x) * cos(2.0 * p.z);
    tePosition = p;
    gl_Position = projMatrix * modelviewMatrix * vec4(p, 1.0);
}

-- Fragment
in vec3 tePosition;
out vec4 out_Color;
void main() {
    vec2 cell = floor(tePosition.xz * 2.0);
    float checker = mod(cell.x + cell.y, 2.0);
    out_Color = vec4(mix(vec3(0.2, 0.5, 0.3), vec3(0.8, 0.9, 0.6), checker) * (0.7 + 2.0 * tePosition.y), 1.0);
}
