#version 430
// A compute shader that writes an image: one invocation per pixel, 16x16 per work group.
// glslkit dispatch examples/mandelbrot.comp --groups 32,32 --image picture=512x512:rgba8 --out picture=mandelbrot.png
layout(local_size_x = 16, local_size_y = 16) in;
layout(rgba8) uniform writeonly image2D picture;
uniform int maxIterations = 200; // [10, 1000]

void main() {
    ivec2 texel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(picture);
    if (any(greaterThanEqual(texel, size))) return;
    vec2 c = vec2(-0.745, 0.11) + (vec2(texel) / vec2(size) - 0.5) * 0.05;
    vec2 z = vec2(0.0);
    int n = 0;
    for (; n < maxIterations && dot(z, z) < 4.0; ++n)
        z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
    float t = float(n) / float(maxIterations);
    vec3 colour = n == maxIterations ? vec3(0.0) : 0.5 + 0.5 * cos(6.2832 * (t * 4.0 + vec3(0.0, 0.33, 0.67)));
    imageStore(picture, texel, vec4(colour, 1.0));
}
