// glslkit demo hair: the head the strands grow from, lit from the camera's side.
#version 400 core
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform float radius = 0.97;

-- Vertex
in vec3 in_Position;
out vec3 vNormal;
void main() {
    vNormal = mat3(modelviewMatrix) * normalize(in_Position);
    gl_Position = projMatrix * modelviewMatrix * vec4(normalize(in_Position) * radius, 1.0);
}

-- Fragment
in vec3 vNormal;
out vec4 fragColor;
void main() {
    float d = max(dot(normalize(vNormal), normalize(vec3(0.3, 0.6, 0.8))), 0.0);
    fragColor = vec4(vec3(0.93, 0.76, 0.64) * (0.25 + 0.75 * d), 1.0);
}
