// Multiple render targets: three outputs bound by name, as the lecture's setFragDataLocation.
// glslkit render examples/mrt.glsl --mesh sphere -o albedo.png --out normal=normal.png --out depth=depth.png
#version 400 core
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform mat3 normalMatrix;

-- Vertex
in vec3 in_Position;
in vec3 in_Normal;
out vec3 vNormal;
void main() {
    vNormal = normalMatrix * in_Normal;
    gl_Position = projMatrix * modelviewMatrix * vec4(in_Position, 1.0);
}

-- Fragment
in vec3 vNormal;
out vec4 albedo;
out vec4 normal;
void main() {
    vec3 n = normalize(vNormal);
    albedo = vec4(vec3(0.8, 0.5, 0.3) * (0.3 + 0.7 * max(n.z, 0.0)), 1.0);
    normal = vec4(n * 0.5 + 0.5, 1.0);
}
