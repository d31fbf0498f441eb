// The lecture's "A Simple Example": a quad patch, section style, no #version (400 core is used).
// glslkit render examples/quad.glsl --mesh quad --set TessLevelInner=3 --set TessLevelOuter=2 --wireframe -o quad.png
// SPACING picks the tessellator's spacing; glslkit demo quad also defines TESS_COORD_COLOUR.
#ifndef SPACING
#define SPACING fractional_odd_spacing
#endif
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;

-- Vertex
in vec3 in_Position;
out vec3 vPosition;
void main() {
    vPosition = in_Position;
}

-- TessControl
layout(vertices = 4) out;
in vec3 vPosition[];
out vec3 tcPosition[];
uniform float TessLevelInner;
uniform float TessLevelOuter;
#define ID gl_InvocationID
void main() {
    tcPosition[ID] = vPosition[ID];
    if (ID == 0) {
        gl_TessLevelInner[0] = TessLevelInner;
        gl_TessLevelInner[1] = TessLevelInner;
        gl_TessLevelOuter[0] = TessLevelOuter;
        gl_TessLevelOuter[1] = TessLevelOuter;
        gl_TessLevelOuter[2] = TessLevelOuter;
        gl_TessLevelOuter[3] = TessLevelOuter;
    }
}

-- TessEval
layout(quads, SPACING, ccw) in;
in vec3 tcPosition[];
#ifdef TESS_COORD_COLOUR
out vec2 teCoord;
#endif
void main() {
    float u = gl_TessCoord.x, v = gl_TessCoord.y;
    vec3 a = mix(tcPosition[1], tcPosition[0], u);
    vec3 b = mix(tcPosition[2], tcPosition[3], u);
#ifdef TESS_COORD_COLOUR
    teCoord = gl_TessCoord.xy;
#endif
    gl_Position = projMatrix * modelviewMatrix * vec4(mix(a, b, v), 1);
}

-- Fragment
out vec4 out_Color;
#ifdef TESS_COORD_COLOUR
in vec2 teCoord;
void main() {
    // Colour by gl_TessCoord so each generated vertex's (u, v) can be read off the picture.
    out_Color = vec4(0.35 + 0.65 * teCoord.x, 0.35 + 0.65 * teCoord.y, 0.9, 1.0);
}
#else
void main() {
    out_Color = vec4(1.0);
}
#endif
