// glslkit demo smooth: PN triangles (Vlachos et al., "Curved PN Triangles", 2001). Each input
// triangle with its three vertex normals becomes a cubic Bezier triangle (10 control points)
// with a quadratic normal field, evaluated by the tessellator: "a smoothed surface instead of a
// surface with sharp corners". pn = 0 tessellates the same triangles flat, for comparison.
// The control points of an edge depend on that edge's two vertices and normals alone, so two
// triangles sharing an edge (and its normals) agree on it: the surface stays watertight.
#version 400 core
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform float level = 4.0;
uniform int pn = 1;

-- Vertex
in vec3 in_Position;
in vec3 in_Normal;
out vec3 vPosition;
out vec3 vNormal;
void main() {
    vPosition = in_Position;
    vNormal = normalize(in_Normal);
}

-- TessControl
layout(vertices = 3) out;
in vec3 vPosition[];
in vec3 vNormal[];
out vec3 tcPosition[];
out vec3 tcNormal[];
patch out vec3 b210, b120, b021, b012, b102, b201, b111;
patch out vec3 n110, n011, n101;

vec3 edgePoint(vec3 pi, vec3 ni, vec3 pj) {  // b_ij: a third along the edge, onto i's plane
    return (2.0 * pi + pj - dot(pj - pi, ni) * ni) / 3.0;
}

vec3 edgeNormal(vec3 pi, vec3 ni, vec3 pj, vec3 nj) {  // the normal mirrored across the edge
    vec3 d = pj - pi;
    float v = 2.0 * dot(d, ni + nj) / dot(d, d);
    return normalize(ni + nj - v * d);
}

void main() {
    tcPosition[gl_InvocationID] = vPosition[gl_InvocationID];
    tcNormal[gl_InvocationID] = vNormal[gl_InvocationID];
    if (gl_InvocationID == 0) {
        vec3 p1 = vPosition[0], p2 = vPosition[1], p3 = vPosition[2];
        vec3 n1 = vNormal[0], n2 = vNormal[1], n3 = vNormal[2];
        b210 = edgePoint(p1, n1, p2);
        b120 = edgePoint(p2, n2, p1);
        b021 = edgePoint(p2, n2, p3);
        b012 = edgePoint(p3, n3, p2);
        b102 = edgePoint(p3, n3, p1);
        b201 = edgePoint(p1, n1, p3);
        vec3 e = (b210 + b120 + b021 + b012 + b102 + b201) / 6.0;
        vec3 v = (p1 + p2 + p3) / 3.0;
        b111 = e + (e - v) / 2.0;
        n110 = edgeNormal(p1, n1, p2, n2);
        n011 = edgeNormal(p2, n2, p3, n3);
        n101 = edgeNormal(p3, n3, p1, n1);
        gl_TessLevelInner[0] = level;
        gl_TessLevelOuter[0] = level;
        gl_TessLevelOuter[1] = level;
        gl_TessLevelOuter[2] = level;
    }
}

-- TessEval
layout(triangles, equal_spacing, ccw) in;
in vec3 tcPosition[];
in vec3 tcNormal[];
patch in vec3 b210, b120, b021, b012, b102, b201, b111;
patch in vec3 n110, n011, n101;
out vec3 tePosition;
out vec3 teNormal;
void main() {
    float w = gl_TessCoord.x, u = gl_TessCoord.y, v = gl_TessCoord.z;  // weights of p1, p2, p3
    vec3 p1 = tcPosition[0], p2 = tcPosition[1], p3 = tcPosition[2];
    vec3 n1 = tcNormal[0], n2 = tcNormal[1], n3 = tcNormal[2];
    vec3 planar = w * p1 + u * p2 + v * p3;
    vec3 cubic = p1 * w * w * w + p2 * u * u * u + p3 * v * v * v
               + b210 * 3.0 * w * w * u + b120 * 3.0 * w * u * u + b201 * 3.0 * w * w * v
               + b021 * 3.0 * u * u * v + b102 * 3.0 * w * v * v + b012 * 3.0 * u * v * v
               + b111 * 6.0 * w * u * v;
    vec3 quadratic = n1 * w * w + n2 * u * u + n3 * v * v + n110 * w * u + n011 * u * v + n101 * w * v;
    tePosition = pn != 0 ? cubic : planar;
    teNormal = normalize(pn != 0 ? quadratic : w * n1 + u * n2 + v * n3);
    gl_Position = projMatrix * modelviewMatrix * vec4(tePosition, 1.0);
}

-- Geometry
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
in vec3 tePosition[3];
in vec3 teNormal[3];
out vec3 gPosition;
out vec3 gNormal;
noperspective out vec3 gEdge;
void main() {
    for (int i = 0; i < 3; ++i) {
        gPosition = tePosition[i];
        gNormal = teNormal[i];
        gEdge = vec3(i == 0, i == 1, i == 2);
        gl_Position = gl_in[i].gl_Position;
        EmitVertex();
    }
    EndPrimitive();
}

-- Fragment
in vec3 gPosition;
in vec3 gNormal;
noperspective in vec3 gEdge;
out vec4 out_Color;
void main() {
    vec3 n = normalize(mat3(modelviewMatrix) * gNormal);
    vec3 light = normalize(vec3(0.4, 0.7, 0.6));
    float diffuse = max(dot(n, light), 0.0);
    float rim = pow(1.0 - abs(n.z), 3.0);
    vec3 base = vec3(0.32, 0.55, 0.85) * (0.25 + 0.75 * diffuse) + 0.15 * rim;
    float d = min(min(gEdge.x, gEdge.y), gEdge.z);
    float line = 1.0 - smoothstep(0.0, 1.5 * fwidth(d), d);  // the tessellated triangles' edges
    out_Color = vec4(mix(base, vec3(0.06, 0.08, 0.12), 0.75 * line), 1.0);
}
