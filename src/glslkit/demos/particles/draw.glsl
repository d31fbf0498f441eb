// glslkit demo particles: points in, camera-facing quads out (geometry shader), added up.
#version 430
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform float size = 0.035;  // the quad's half width, world units

-- Vertex
struct Particle { vec4 position; vec4 velocity; };
layout(std430) readonly buffer Particles { Particle particles[]; };
out vec4 vVelocity;
void main() {
    Particle q = particles[gl_VertexID];
    vVelocity = q.velocity;
    gl_Position = modelviewMatrix * vec4(q.position.xyz, 1.0);  // view space: quads face the camera
}

-- Geometry
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
in vec4 vVelocity[];
out vec2 corner;
out vec3 tint;
void main() {
    float speed = length(vVelocity[0].xyz);
    tint = mix(vec3(1.0, 0.25, 0.05), vec3(1.0, 0.85, 0.45), clamp(speed / 7.0, 0.0, 1.0));
    for (int i = 0; i < 4; ++i) {
        corner = vec2(i & 1, i >> 1) * 2.0 - 1.0;
        gl_Position = projMatrix * (gl_in[0].gl_Position + vec4(corner * size, 0.0, 0.0));
        EmitVertex();
    }
    EndPrimitive();
}

-- Fragment
in vec2 corner;
in vec3 tint;
uniform float intensity = 0.08;
out vec4 color;
void main() {
    float glow = exp(-4.0 * dot(corner, corner));
    color = vec4(tint * glow * intensity, 1.0);
}
