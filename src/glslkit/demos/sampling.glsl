// The lecture's texture functions, one per MODE (glslkit demo sampling draws every panel).
// glslkit render examples/texture_functions.glsl --texture tex=image.png --set mode=4 -o gather.png
// MODE: 0 texture, 1 textureLod, 2 textureOffset, 3 texelFetch, 4 textureGather (the red of
// the four texels, each in its texel's quarter), 5 textureGatherOffsets (four scattered texels).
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
    else {  // the four reds a gather returns, each drawn in the quarter of the footprint its
            // texel sits in (x: i0,j1 top-left, y: i1,j1 top-right, z: i1,j0, w: i0,j0): the
            // panel is the red channel again, which shows the order is the spec's
        vec4 g = mode == 4 ? textureGather(tex, uv, 0) : textureGatherOffsets(tex, uv, SCATTER, 0);
        vec2 f = fract(uv * vec2(size) - 0.5);
        float red = f.y >= 0.5 ? (f.x < 0.5 ? g.x : g.y) : (f.x < 0.5 ? g.w : g.z);
        color = vec4(red, red * 0.35, 0.0, 1.0);
    }
}
