// glslkit demo hair: line segments widened into camera-facing ribbons (the lecture's hair
// demo). The geometry shader offsets both ends across the segment's direction on screen by
// half the width in pixels, so every ribbon is `width` pixels wide whatever its depth.
#version 430
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform vec2 resolution;
uniform float width = 2.0;  // pixels

-- Vertex
layout(std430) readonly buffer Nodes { vec4 node[]; };
uniform uint nodes;
out float vAlong;  // 0 at the root, 1 at the tip
void main() {
    vAlong = float(uint(gl_VertexID) % nodes) / float(nodes - 1u);
    gl_Position = projMatrix * modelviewMatrix * vec4(node[gl_VertexID].xyz, 1.0);
}

-- Geometry
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
in float vAlong[];
out float gAlong;
void main() {
    vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;
    vec2 sa = a.xy / a.w * 0.5 * resolution, sb = b.xy / b.w * 0.5 * resolution;  // pixels
    vec2 dir = sb - sa;
    dir = length(dir) > 1e-6 ? normalize(dir) : vec2(1.0, 0.0);
    vec2 across = vec2(-dir.y, dir.x) * width * 0.5;                     // half the width
    vec2 ndc = across / (0.5 * resolution);
    gAlong = vAlong[0];
    gl_Position = a + vec4(ndc * a.w, 0.0, 0.0); EmitVertex();
    gl_Position = a - vec4(ndc * a.w, 0.0, 0.0); EmitVertex();
    gAlong = vAlong[1];
    gl_Position = b + vec4(ndc * b.w, 0.0, 0.0); EmitVertex();
    gl_Position = b - vec4(ndc * b.w, 0.0, 0.0); EmitVertex();
    EndPrimitive();
}

-- Fragment
in float gAlong;
uniform vec3 rootColour = vec3(0.23, 0.12, 0.05);
uniform vec3 tipColour = vec3(0.85, 0.62, 0.3);
out vec4 fragColor;
void main() {
    fragColor = vec4(mix(rootColour, tipColour, gAlong), 1.0);
}
