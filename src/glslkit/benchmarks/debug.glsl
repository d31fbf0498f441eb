// bench debug: a full-screen shader of some weight (a little noise, a few octaves), one printf.
#version 430
-- Fragment
uniform vec2 resolution;
out vec4 colour;
float hash(vec2 p) { return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453); }
float noise(vec2 p) {
    vec2 i = floor(p), f = fract(p);
    vec2 u = f * f * (3.0 - 2.0 * f);
    return mix(mix(hash(i), hash(i + vec2(1, 0)), u.x), mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), u.x), u.y);
}
void main() {
    vec2 p = gl_FragCoord.xy / resolution * 8.0;
    float v = 0.0, a = 0.5;
    for (int o = 0; o < 5; ++o) { v += a * noise(p); p *= 2.0; a *= 0.5; }
    printf("v=%f at %v2f", v, gl_FragCoord.xy);
    colour = vec4(v, v * v, 0.5, 1.0);
}
