// SSAO, pass 1: the G-buffer. View-space normals and albedo by MRT; depth stays in the depth
// buffer (the lecture: "use the Z-buffer"), from which later passes rebuild positions.
#version 430 core
uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;
uniform mat3 normalMatrix;  // inverse-transpose of view * model: view-space normals
-- Vertex
in vec3 in_Position;
in vec3 in_Normal;
in vec4 in_Color;
out vec3 vNormal;
out vec3 vAlbedo;
void main() {
    vNormal = normalMatrix * in_Normal;
    vAlbedo = in_Color.rgb;
    gl_Position = projection * view * model * vec4(in_Position, 1.0);
}
-- Fragment
in vec3 vNormal;
in vec3 vAlbedo;
layout(location = 0) out vec4 normal;  // xyz: unit view-space normal
layout(location = 1) out vec4 albedo;
void main() {
    normal = vec4(normalize(vNormal), 1.0);
    albedo = vec4(vAlbedo, 1.0);
}
