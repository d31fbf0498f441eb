// glslkit demo lod: a terrain of quad patches whose levels follow each edge's projected length.
// Each outer level is computed from the two end points of its edge alone, so the two
// patches that share an edge compute the same level and the same vertices: no cracks.
// EDGE_LEVELS=0 gives each patch one level from its centre instead, which cracks.
#version 400 core
#ifndef EDGE_LEVELS
#define EDGE_LEVELS 1
#endif
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform vec2 resolution;
uniform float pixelsPerSegment = 12.0;

float height(vec2 p) {
    return 0.35 * sin(2.1 * p.x + 0.3) * cos(1.7 * p.y) + 0.12 * sin(5.3 * p.x * p.y + 1.0);
}

-- Vertex
#include "patch_vertex.glsl"

-- TessControl
layout(vertices = 4) out;
in vec3 vPosition[];
out vec3 tcPosition[];
patch out float tcLevel;

float screenLevel(vec3 a, vec3 b) {
    mat4 pmv = projMatrix * modelviewMatrix;
    vec4 ca = pmv * vec4(a.x, height(a.xz), a.z, 1.0);
    vec4 cb = pmv * vec4(b.x, height(b.xz), b.z, 1.0);
    vec2 sa = ca.xy / max(ca.w, 1e-3) * 0.5 * resolution;
    vec2 sb = cb.xy / max(cb.w, 1e-3) * 0.5 * resolution;
    return clamp(distance(sa, sb) / pixelsPerSegment, 1.0, 64.0);
}

void main() {
    tcPosition[gl_InvocationID] = vPosition[gl_InvocationID];
    if (gl_InvocationID == 0) {
        vec3 p0 = vPosition[0], p1 = vPosition[1], p2 = vPosition[2], p3 = vPosition[3];
#if EDGE_LEVELS
        // Quad outer levels: 0 is the u = 0 edge, 1 is v = 0, 2 is u = 1, 3 is v = 1.
        float e0 = screenLevel(p0, p3), e1 = screenLevel(p0, p1);
        float e2 = screenLevel(p1, p2), e3 = screenLevel(p3, p2);
#else
        vec3 c = 0.25 * (p0 + p1 + p2 + p3);
        float l = screenLevel(c - 0.5 * (p1 - p0), c + 0.5 * (p1 - p0));
        float e0 = l, e1 = l, e2 = l, e3 = l;
#endif
        gl_TessLevelOuter[0] = e0;
        gl_TessLevelOuter[1] = e1;
        gl_TessLevelOuter[2] = e2;
        gl_TessLevelOuter[3] = e3;
        gl_TessLevelInner[0] = max(e1, e3);
        gl_TessLevelInner[1] = max(e0, e2);
        tcLevel = max(max(e0, e1), max(e2, e3));
    }
}

-- TessEval
layout(quads, fractional_even_spacing, ccw) in;
in vec3 tcPosition[];
patch in float tcLevel;
out vec3 tePosition;
out vec2 teCoord;
out float tePatch;
out float teLevel;
void main() {
    vec3 a = mix(tcPosition[0], tcPosition[1], gl_TessCoord.x);
    vec3 b = mix(tcPosition[3], tcPosition[2], gl_TessCoord.x);
    vec3 p = mix(a, b, gl_TessCoord.y);
    p.y = height(p.xz);
    tePosition = p;
    teCoord = gl_TessCoord.xy;
    tePatch = float(gl_PrimitiveID);
    teLevel = tcLevel;
    gl_Position = projMatrix * modelviewMatrix * vec4(p, 1.0);
}

-- Fragment
in vec3 tePosition;
in float teLevel;
out vec4 out_Color;
void main() {
    // Colour by the patch's level: blue far (coarse), orange near (fine).
    float t = clamp(log2(teLevel) / 6.0, 0.0, 1.0);
    vec3 c = mix(vec3(0.15, 0.3, 0.8), vec3(0.95, 0.55, 0.15), t);
    out_Color = vec4(c * (0.75 + 0.6 * tePosition.y), 1.0);
}
