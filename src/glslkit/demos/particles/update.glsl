// One particle's step, shared by the compute shader and the transform-feedback vertex shader
// (and mirrored in numpy by glslkit.demos.particles.step_numpy). position.w is the time the
// particle has left; velocity.w counts its respawns, which seeds the next spawn.
uniform float dt = 0.016666668;
uniform vec3 gravity = vec3(0.0, -9.8, 0.0);
uniform float drag = 0.4;
uniform float restitution = 0.55;
uniform vec3 emitter = vec3(0.0, 0.05, 0.0);
uniform uint seed = 1u;

uint hash(uint x) {  // lowbias32 (Wellons): an integer hash, the same bits in numpy
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

float unit(inout uint s) {  // [0, 1) from the top 24 bits
    s = hash(s);
    return float(s >> 8) * (1.0 / 16777216.0);
}

void spawn(uint id, float respawns, out vec4 p, out vec4 v) {
    uint s = hash(id ^ hash(uint(respawns) * 0x9e3779b9u ^ seed));
    float angle = 6.2831853 * unit(s);
    float spread = 0.35 * unit(s);
    float speed = 5.0 + 2.5 * unit(s);
    float life = 1.5 + 2.0 * unit(s);
    vec3 dir = normalize(vec3(spread * cos(angle), 1.0, spread * sin(angle)));
    p = vec4(emitter, life);
    v = vec4(dir * speed, respawns);
}

void advance(uint id, inout vec4 p, inout vec4 v) {
    v.xyz += gravity * dt;
    v.xyz *= 1.0 - drag * dt;
    p.xyz += v.xyz * dt;
    if (p.y < 0.0) {  // the ground: bounce, losing energy
        p.y = -p.y;
        v.y = -v.y * restitution;
    }
    p.w -= dt;
    if (p.w <= 0.0) spawn(id, v.w + 1.0, p, v);
}
