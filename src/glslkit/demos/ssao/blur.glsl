// SSAO, passes 3 and 4: a separable, depth-aware box blur as wide as the noise tile (4), so
// the tile's pattern averages out; samples across a depth edge are left out.
#version 430 core
-- Fragment
uniform sampler2D source;   // the AO to blur
uniform sampler2D gDepth;
uniform mat4 invProjection;
uniform vec2 direction;     // (1, 0) then (0, 1)
uniform float sharpness = 8.0;
in vec2 uv;
out float ao;
float viewZ(vec2 at) {
    vec4 v = invProjection * vec4(vec3(at, texture(gDepth, at).r) * 2.0 - 1.0, 1.0);
    return v.z / v.w;
}
void main() {
    vec2 texel = 1.0 / vec2(textureSize(source, 0));
    float z0 = viewZ(uv);
    float sum = 0.0, weight = 0.0;
    for (int k = -2; k <= 1; ++k) {
        vec2 at = uv + direction * texel * (float(k) + 0.5);
        float w = exp(-abs(viewZ(at) - z0) * sharpness);
        sum += texture(source, at).r * w;
        weight += w;
    }
    ao = sum / max(weight, 1e-6);
}
