// The entry point Shadertoy provides: one mainImage() call per pixel, fragCoord from the
// bottom-left corner at pixel centres, as gl_FragCoord gives it.
out vec4 glslkit_FragColor;
void main() {
    vec4 color = vec4(0.0, 0.0, 0.0, 1.0);
    mainImage(color, gl_FragCoord.xy);
    glslkit_FragColor = color;
}
