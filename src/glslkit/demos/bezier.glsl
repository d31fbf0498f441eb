// glslkit demo bezier: bicubic Bezier patches (16 control points each), smooth and lit.
// The TES evaluates the Bernstein basis; the normal is the cross product of the patch derivatives.
#version 400 core
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform mat3 normalMatrix;
uniform float level = 8.0;

#ifdef _VERTEX_
in vec3 in_Position;
out vec3 vPosition;
void main() { vPosition = in_Position; }
#endif

#ifdef _TESSCONTROL_
layout(vertices = 16) out;
in vec3 vPosition[];
out vec3 tcPosition[];
void main() {
    tcPosition[gl_InvocationID] = vPosition[gl_InvocationID];
    if (gl_InvocationID == 0) {
        gl_TessLevelInner[0] = level;
        gl_TessLevelInner[1] = level;
        gl_TessLevelOuter[0] = level;
        gl_TessLevelOuter[1] = level;
        gl_TessLevelOuter[2] = level;
        gl_TessLevelOuter[3] = level;
    }
}
#endif

#ifdef _TESSEVAL_
layout(quads, equal_spacing, ccw) in;
in vec3 tcPosition[];
out vec3 teNormal;
out vec3 tePosition;
out vec2 teCoord;

vec4 bernstein(float t) {
    float s = 1.0 - t;
    return vec4(s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t);
}
vec4 bernsteinDerivative(float t) {
    float s = 1.0 - t;
    return vec4(-3.0 * s * s, 3.0 * s * (s - 2.0 * t), 3.0 * t * (2.0 * s - t), 3.0 * t * t);
}

void main() {
    float u = gl_TessCoord.x, v = gl_TessCoord.y;
    vec4 bu = bernstein(u), bv = bernstein(v);
    vec4 du = bernsteinDerivative(u), dv = bernsteinDerivative(v);
    vec3 p = vec3(0), pu = vec3(0), pv = vec3(0);
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
            vec3 c = tcPosition[4 * j + i];
            p += bu[i] * bv[j] * c;
            pu += du[i] * bv[j] * c;
            pv += bu[i] * dv[j] * c;
        }
    }
    vec3 n = cross(pu, pv);
    // Degenerate corners (the lid's and the bottom's apex) have a zero derivative.
    teNormal = length(n) > 1e-6 ? normalize(n) : normalize(vec3(0.0, 0.0, p.z > 1.0 ? 1.0 : -1.0));
    tePosition = p;
    teCoord = gl_TessCoord.xy;
    gl_Position = projMatrix * modelviewMatrix * vec4(p, 1.0);
}
#endif

#ifdef _FRAGMENT_
in vec3 teNormal;
in vec3 tePosition;
in vec2 teCoord;
out vec4 out_Color;
void main() {
    vec3 n = normalize(normalMatrix * teNormal);
    n = gl_FrontFacing ? n : -n;  // the teapot is not closed: light the inside too
    vec3 l = normalize(vec3(0.4, 0.7, 0.6));
    vec3 h = normalize(l + vec3(0, 0, 1));
    float diffuse = max(dot(n, l), 0.0);
    float spec = pow(max(dot(n, h), 0.0), 48.0);
    vec3 base = vec3(0.85, 0.45, 0.2);
    out_Color = vec4(base * (0.15 + 0.85 * diffuse) + vec3(0.6) * spec, 1.0);
}
#endif
