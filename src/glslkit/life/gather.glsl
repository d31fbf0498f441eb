// Life with gathers: 2 textureGatherOffsets (the 8 neighbours, 4 each) + 1 texelFetch (the
// cell itself) = 3 sampling calls per cell instead of 9. Wrapping is the sampler's job
// (repeat for a torus, a black border for a dead one).
#version 430 core
-- Vertex
#include "fullscreen_vertex.glsl"
-- Fragment
uniform sampler2D state;  // r8: 0.0 dead, 1.0 alive
out float next;

const ivec2 ROW_BELOW_AND_WEST[4] = ivec2[4](ivec2(-1, -1), ivec2(0, -1), ivec2(1, -1), ivec2(-1, 0));
const ivec2 EAST_AND_ROW_ABOVE[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 1), ivec2(0, 1), ivec2(1, 1));

void main() {
    vec2 size = vec2(textureSize(state, 0));
    // Each offset picks texel i0j0 of the footprint at P + offset; P a quarter texel past the
    // centre makes i0j0 the texel itself, robust to rounding.
    vec2 uv = (gl_FragCoord.xy + 0.25) / size;
    vec4 a = textureGatherOffsets(state, uv, ROW_BELOW_AND_WEST);
    vec4 b = textureGatherOffsets(state, uv, EAST_AND_ROW_ABOVE);
    uint n = uint(dot(a, vec4(1.0)) + dot(b, vec4(1.0)) + 0.5);
    bool alive = texelFetch(state, ivec2(gl_FragCoord.xy), 0).r > 0.5;
    next = (n == 3u || (n == 2u && alive)) ? 1.0 : 0.0;
}
