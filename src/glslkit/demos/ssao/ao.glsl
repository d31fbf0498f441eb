// SSAO, pass 2 (fragment): occlusion per pixel from the depth buffer and the normals.
#version 430 core
-- Fragment
#include "ao_common.glsl"
in vec2 uv;
out float ao;
void main() { ao = occlusion(uv, gl_FragCoord.xy); }
