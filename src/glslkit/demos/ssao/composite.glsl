// SSAO, pass 5: the image. Ambient light scaled by the occlusion, plus one directional light.
#version 430 core
-- Fragment
uniform sampler2D gNormal;
uniform sampler2D gAlbedo;
uniform sampler2D gDepth;
uniform sampler2D occlusionMap;
uniform float ambient = 0.6;
uniform int showAO = 0;     // 1: the occlusion alone, grey
in vec2 uv;
out vec4 color;
void main() {
    float ao = texture(occlusionMap, uv).r;
    if (showAO == 1) { color = vec4(vec3(ao), 1.0); return; }
    if (texture(gDepth, uv).r >= 1.0) { color = vec4(0.08, 0.09, 0.12, 1.0); return; }
    vec3 n = normalize(texture(gNormal, uv).xyz);
    vec3 light = normalize(vec3(0.4, 0.8, 0.5));
    vec3 albedo = texture(gAlbedo, uv).rgb;
    float occ = ao * ao;  // squared: the contact shadows read at the size the README shows them
    vec3 lit = albedo * (ambient * occ + 0.45 * max(dot(n, light), 0.0) * (0.5 + 0.5 * occ));
    color = vec4(pow(lit, vec3(1.0 / 2.2)), 1.0);
}
