// The linear spring–dashpot on the GPU: the same operations as kernel.rs, in f32.
// Parameters (m.law): [0].x normal stiffness k_n, N/m; [0].y damping ratio ζ; [0].z tangential
// stiffness k_t, N/m; [0].w sliding friction μ.

// F_n = k_n·δn − 2ζ√(k_n m*)·(v·n̂), N.
fn law_normal_force(c: Contact, m: Material) -> f32 {
    let damping = 2.0 * m.law[0].y * sqrt(m.law[0].x * c.effective_mass);
    return m.law[0].x * c.overlap - damping * normal_velocity(c);
}

//#if TANGENTIAL
// Tangential spring δs (turned into the tangent plane, grown by v_s·Δt), its force −k_t·δs
// capped at μ|F_n| by shortening δs.
fn law_tangential_force(c: Contact, m: Material, normal_force: f32,
                        history: ptr<function, vec3<f32>>, dt: f32) -> vec3<f32> {
    let kt = m.law[0].z;
    var ds = turn_into_tangent_plane(c, *history) + slip_velocity(c) * dt;
    let cap = m.law[0].w * abs(normal_force);
    let len = length(ds);
    if (kt * len > cap && len > 0.0) {
        ds = ds * (cap / (kt * len));
    }
    *history = ds;
    return -kt * ds;
}
//#endif
