// Shared by the fragment and compute AO passes: positions rebuilt from depth, the sample
// kernel, and one pixel's occlusion.
uniform sampler2D gNormal;   // view-space normal (xyz)
uniform sampler2D gDepth;    // the depth buffer, 0..1
uniform sampler2D noise;     // 4x4 tiled random rotations (xy unit vectors), repeat, nearest
uniform mat4 projection;
uniform mat4 invProjection;
uniform int samples = 16;
uniform float radius = 0.5;  // in view-space units
uniform float bias = 0.025;
uniform int hemisphere = 1;  // 1: normal-oriented hemisphere kernel; 0: the lecture's sphere

vec3 viewPosition(vec2 uv) {
    float d = texture(gDepth, uv).r;
    vec4 v = invProjection * vec4(vec3(uv, d) * 2.0 - 1.0, 1.0);
    return v.xyz / v.w;
}

// Sample i of n: directions on a golden-angle spiral, cosine-weighted over the hemisphere
// (z = sqrt(1 - k): as many samples per unit of projected area, as ambient light arrives;
// the sphere kernel: uniform, z = 1 - 2k), at radii that fill the ball evenly (the cube root
// of a low-discrepancy fraction). Pulling samples towards the centre, as tutorials do, left
// the creases half as dark as the brute-force reference (tests/test_ssao.py measures it).
vec3 kernelSample(int i, int n, bool half_) {
    float k = (float(i) + 0.5) / float(n);
    float z = half_ ? sqrt(1.0 - k) : 1.0 - 2.0 * k;
    float r = sqrt(max(0.0, 1.0 - z * z));
    float a = float(i) * 2.39996323;
    float len = pow(fract(float(i) * 0.61803399 + 0.3) * 0.9 + 0.1, 1.0 / 3.0);
    return vec3(cos(a) * r, sin(a) * r, z) * len;
}

float occlusion(vec2 uv, vec2 pixel) {
    if (texture(gDepth, uv).r >= 1.0) return 1.0;  // the sky
    vec3 p = viewPosition(uv);
    vec3 n = normalize(texture(gNormal, uv).xyz);
    vec3 rvec = vec3(texelFetch(noise, ivec2(pixel) % textureSize(noise, 0), 0).xy, 0.0);
    vec3 t = normalize(rvec - n * dot(rvec, n));
    mat3 tbn = mat3(t, cross(n, t), n);
    float occluded = 0.0;
    for (int i = 0; i < samples; ++i) {
        vec3 s;
        if (hemisphere == 1) {
            s = tbn * kernelSample(i, samples, true);
        } else {  // the sphere kernel, spun by the noise about the view axis
            vec3 k = kernelSample(i, samples, false);
            s = vec3(rvec.x * k.x - rvec.y * k.y, rvec.y * k.x + rvec.x * k.y, k.z);
        }
        s = p + s * radius;
        vec4 q = projection * vec4(s, 1.0);
        vec2 at = q.xy / q.w * 0.5 + 0.5;
        float sceneZ = viewPosition(at).z;
        float range = smoothstep(0.0, 1.0, radius / max(abs(p.z - sceneZ), 1e-4));
        occluded += (sceneZ >= s.z + bias ? 1.0 : 0.0) * range;
    }
    float ao = 1.0 - occluded / float(samples);
    // a sphere kernel puts half its samples inside any flat surface: 0.5 is open ground
    return hemisphere == 1 ? ao : clamp(2.0 * ao, 0.0, 1.0);
}
