// Zhou et al. (1999) on the GPU: the same operations as kernel.rs, in f32.
// Parameters (m.law): [0].x modulus E, Pa; [0].y normal damping η_n, s; [0].z 1 to clamp the
// normal force at zero, else 0; [0].w sliding friction μ; [1].x slip ratio δs,max/(μ·δn).

// F_n = E√R̄·√δn·[(2/3)δn − η_n·(v·n̂)], N (eq. 3).
fn law_normal_force(c: Contact, m: Material) -> f32 {
    let root = sqrt(c.effective_radius * c.overlap);
    let f = m.law[0].x * root * (2.0 / 3.0 * c.overlap - m.law[0].y * normal_velocity(c));
    return select(f, max(f, 0.0), m.law[0].z != 0.0);
}

//#if TANGENTIAL
// Mindlin's tangential force (eqs. 4–5): δs turned into the tangent plane, grown by v_s·Δt,
// truncated at δs,max = μ·slip_ratio·δn; F_t = −μ|F_n|(1 − (1 − |δs|/δs,max)^{3/2}) δs/|δs|.
fn law_tangential_force(c: Contact, m: Material, normal_force: f32,
                        history: ptr<function, vec3<f32>>, dt: f32) -> vec3<f32> {
    let mu = m.law[0].w;
    var ds = turn_into_tangent_plane(c, *history) + slip_velocity(c) * dt;
    let limit = mu * m.law[1].x * c.overlap;
    let len2 = dot(ds, ds);
    if (len2 == 0.0 || limit <= 0.0) {
        *history = vec3<f32>(0.0);
        return vec3<f32>(0.0);
    }
    let len = sqrt(len2);
    let dir = ds * (1.0 / len);
    let cap = mu * abs(normal_force);
    var magnitude = cap;
    if (len >= limit) {
        ds = dir * limit;
    } else {
        let rest = 1.0 - len / limit;
        magnitude = cap * (1.0 - rest * sqrt(rest));
    }
    *history = ds;
    return -magnitude * dir;
}
//#endif
