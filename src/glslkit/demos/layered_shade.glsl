// The fragment stage of layered.glsl and layered_face.glsl: Lambert from a light at the
// centre (where the cameras are); the room gets a checkerboard.
uniform vec3 colour;
uniform int room = 0;
in vec3 gWorld;
in vec3 gNormal;
out vec4 fragColor;
void main() {
    vec3 toLight = normalize(-gWorld);
    float diffuse = max(dot(normalize(gNormal) * (room != 0 ? -1.0 : 1.0), toLight), 0.0);
    vec3 base = colour;
    if (room != 0) {
        vec3 c = floor(gWorld * 1.5 + 1000.0);
        base *= mod(c.x + c.y + c.z, 2.0) < 1.0 ? 0.55 : 0.85;
    }
    fragColor = vec4(base * (0.3 + 0.7 * diffuse), 1.0);
}
