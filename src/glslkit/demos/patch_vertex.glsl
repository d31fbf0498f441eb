// The vertex stage of the patch demos: positions pass through untouched; the tessellation
// stages place them (included by cull.glsl, isolines.glsl and lod.glsl).
in vec3 in_Position;
out vec3 vPosition;
void main() { vPosition = in_Position; }
