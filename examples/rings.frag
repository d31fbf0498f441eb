// Shadertoy-style code: mainImage(out vec4, in vec2) with iTime, iResolution and iMouse.
// glslkit render examples/rings.frag --frames 48 -o rings.gif
// glslkit watch examples/rings.frag --serve 8000    (drag the frame: iMouse follows)
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    vec2 centre = iMouse.z > 0.0 ? (2.0 * iMouse.xy - iResolution.xy) / iResolution.y : vec2(0.0);
    float d = length(uv - centre);
    float rings = 0.5 + 0.5 * cos(24.0 * d - 4.0 * iTime);
    vec3 col = mix(vec3(0.05, 0.08, 0.2), vec3(1.0, 0.7, 0.3), rings * exp(-1.5 * d));
    fragColor = vec4(col, 1.0);
}
