// glslkit demo isolines: isoline tessellation grows a field of curves from one patch (hair),
// and a geometry shader widens each line segment into a camera-facing ribbon.
// outer[0] = how many curves, outer[1] = segments per curve.
#version 400 core
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform float curves = 24.0;
uniform float segments = 12.0;
uniform float width = 0.012;

-- Vertex
#include "patch_vertex.glsl"

-- TessControl
layout(vertices = 4) out;
in vec3 vPosition[];
out vec3 tcPosition[];
void main() {
    tcPosition[gl_InvocationID] = vPosition[gl_InvocationID];
    if (gl_InvocationID == 0) {
        gl_TessLevelOuter[0] = curves;
        gl_TessLevelOuter[1] = segments;
    }
}

-- TessEval
layout(isolines, equal_spacing) in;
in vec3 tcPosition[];
out float teAlong;
out float teWhich;
void main() {
    float t = gl_TessCoord.x;   // along one curve
    float v = gl_TessCoord.y;   // which curve: 0, 1/n, ..., (n-1)/n
    // Roots spread along the bottom edge of the patch; each curve is a cubic Bezier that
    // bends sideways by an amount that depends on its root.
    vec3 root = mix(tcPosition[0], tcPosition[1], v);
    vec3 tip = mix(tcPosition[3], tcPosition[2], v);
    float bend = 0.6 * sin(9.0 * v + 1.0);
    vec3 c1 = mix(root, tip, 0.33) + vec3(bend, 0.0, 0.3);
    vec3 c2 = mix(root, tip, 0.66) + vec3(-0.5 * bend, 0.0, -0.2);
    float s = 1.0 - t;
    vec3 p = s * s * s * root + 3.0 * s * s * t * c1 + 3.0 * s * t * t * c2 + t * t * t * tip;
    teAlong = t;
    teWhich = v;
    gl_Position = projMatrix * modelviewMatrix * vec4(p, 1.0);
}

-- Geometry
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
in float teAlong[];
in float teWhich[];
out float gAlong;
out float gWhich;
void main() {
    // Widen in screen space, perpendicular to the segment, tapering towards the tip.
    vec2 a = gl_in[0].gl_Position.xy / gl_in[0].gl_Position.w;
    vec2 b = gl_in[1].gl_Position.xy / gl_in[1].gl_Position.w;
    vec2 side = normalize(vec2(a.y - b.y, b.x - a.x) + 1e-9);
    for (int k = 0; k < 2; ++k) {
        float w = width * (1.0 - 0.8 * teAlong[k]) * gl_in[k].gl_Position.w;
        for (int s = -1; s <= 1; s += 2) {
            gl_Position = gl_in[k].gl_Position + vec4(side * w * float(s), 0.0, 0.0);
            gAlong = teAlong[k];
            gWhich = teWhich[k];
            EmitVertex();
        }
    }
    EndPrimitive();
}

-- Fragment
in float gAlong;
in float gWhich;
out vec4 out_Color;
void main() {
    vec3 root = vec3(0.35, 0.18, 0.08), tip = vec3(0.95, 0.8, 0.45);
    out_Color = vec4(mix(root, tip, gAlong) * (0.8 + 0.2 * sin(40.0 * gWhich)), 1.0);
}
