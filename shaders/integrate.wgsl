// Leap-frog, as scree_integrate: v += Δt·(F/m + g), x += Δt·v (in fixed-point units, whole
// units into the integer centre, the rest carried in pos_frac), ω += Δt·T/I with the rolling resistance applied last and never reversing a
// spin. A non-finite velocity is counted in the status buffer for the host to report.

fn is_finite3(v: vec3<f32>) -> bool {
    let e = bitcast<vec3<u32>>(v) & vec3<u32>(0x7f800000u);
    return all(e != vec3<u32>(0x7f800000u));
}

@compute @workgroup_size(64)
fn integrate(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) {
        return;
    }
    let dt = P.gravity_dt.w;
    let v = vel[i];
    let inv_mass = v.w;
    // A kinematic particle (1/m = 0) drifts with the velocity its motion prescribes.
    let g = select(P.gravity_dt.xyz, vec3<f32>(0.0), inv_mass == 0.0);
    let vn = v.xyz + dt * (force[i].xyz * inv_mass + g);
    vel[i] = vec4<f32>(vn, inv_mass);
    if (!is_finite3(vn)) {
        atomicAdd(&status[2], 1u);
        atomicMin(&status[3], u32(pos[i].w));
        return;
    }
    // The displacement in units, added to the carried fraction; whole units move the centre.
    let moved = pos_frac[i].xyz + dt * vn * P.inv_unit;
    let whole = round(moved);
    let p = pos[i];
    pos[i] = vec4<i32>(p.xyz + vec3<i32>(whole), p.w);
    pos_frac[i] = vec4<f32>(moved - whole, 0.0);
//#if ROTATION
    let w = omega[i];
    let tq = torque[i];
    var spin = w.xyz + dt * w.w * tq.xyz;
//#if ROLLING
    if (tq.w > 0.0) {
        let speed = length(spin);
        if (speed > 0.0) {
            spin -= min(dt * w.w * tq.w, speed) / speed * spin;
        }
    }
//#endif
    omega[i] = vec4<f32>(spin, w.w);
//#endif
}
