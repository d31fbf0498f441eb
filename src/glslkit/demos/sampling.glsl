// The lecture's texture functions, one per MODE (glslkit demo sampling draws every panel).
// glslkit render examples/texture_functions.glsl --texture tex=image.png --set mode=4 -o gather.png
// MODE: 0 texture, 1 textureLod, 2 textureOffset, 3 texelFetch, 4 textureGather (red of the
// four texels as rgba), 5 textureGatherOffsets (red of four scattered texels).
#version 400 core
uniform sampler2D tex;
uniform int mode;
uniform float lod = 2.0;
uniform vec2 resolution;

-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position, 1.0); }

-- Fragment
out vec4 color;
const ivec2 SCATTER[4] = ivec2[4](ivec2(0, 0), ivec2(3, 0), ivec2(0, 3), ivec2(3, 3));
void main() {
    vec2 uv = gl_FragCoord.xy / resolution;
    ivec2 size = textureSize(tex, 0);
    if (mode == 0) color = texture(tex, uv);                          // filtered, mip chosen by gradients
    else if (mode == 1) color = textureLod(tex, uv, lod);             // an explicit mip level
    else if (mode == 2) color = textureOffset(tex, uv, ivec2(4, 2));  // shifted by whole texels
    else if (mode == 3) color = texelFetch(tex, ivec2(uv * vec2(size)), 0);  // integer texel, no filtering
    else if (mode == 4) color = vec4(textureGather(tex, uv, 0).xyz, 1.0);    // 4 texels' red -> rgb
    else color = vec4(textureGatherOffsets(tex, uv, SCATTER, 0).xyz, 1.0);
}
