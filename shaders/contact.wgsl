// Contact forces as a per-particle gather: each particle finds its partners in the 27 cells
// around its own and evaluates every contact itself. A pair is always evaluated from the side
// of its smaller id, with the same operations on both threads, so the forces on the two spheres
// are bitwise opposite; a particle sums its contacts in cell order, by id within a cell. No
// float atomics: the result does not depend on the GPU's scheduling.

// The tangential history of the contact with `partner` from the last step (0 if it is new).
fn last_history(i: u32, partner: u32) -> vec3<f32> {
    let row = i * P.slots;
    for (var k = 0u; k < P.slots; k++) {
        let h = history_old[row + k];
        if (h.w == partner) {
            return bitcast<vec3<f32>>(h.xyz);
        }
        if (h.w == NO_PARTNER) {
            break;
        }
    }
    return vec3<f32>(0.0);
}

@compute @workgroup_size(64)
fn pair_forces(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) {
        return;
    }
    let pi = pos[i];
    let id_i = u32(pi.w);
    let ri = radius_m(i);
    let home = cell_coords(pi.xyz);
    let dims = P.grid_dims.xyz;
    let x_first = select(home.x - 1u, 0u, home.x == 0u);
    let x_last = min(home.x + 1u, dims.x - 1u);
    var f = vec3<f32>(0.0);
    var t = vec3<f32>(0.0);
    var normal_sum = 0.0;
    var contacts = 0u;
    for (var dz = -1; dz <= 1; dz++) {
        let cz = i32(home.z) + dz;
        if (cz < 0 || cz >= i32(dims.z)) {
            continue;
        }
        for (var dy = -1; dy <= 1; dy++) {
            let cy = i32(home.y) + dy;
            if (cy < 0 || cy >= i32(dims.y)) {
                continue;
            }
            // The three cells along x are contiguous in cell order.
            let row = (u32(cz) * dims.y + u32(cy)) * dims.x;
            let first = cell_start[row + x_first];
            let last = atomicLoad(&cell_end[row + x_last]);
            for (var s = first; s < last; s++) {
                let j = sorted[s];
                if (j == i) {
                    continue;
                }
                let pj = pos[j];
                let delta = pi.xyz - pj.xyz;
                let d = vec3<f32>(delta) * P.unit;
                let reach_units = radius[i] + radius[j];
                let reach = f32(reach_units) * P.unit;
                let dist2 = dot(d, d);
                // A cheap rejection in f32, with room for its rounding, then the exact test.
                if (dist2 >= 1.0001 * reach * reach) {
                    continue;
                }
                let excess = excess_over(
                    add_wide(add_wide(square_wide(delta.x), square_wide(delta.y)), square_wide(delta.z)),
                    reach_units,
                );
                // The sub-unit parts of the two centres, to first order along the line of centres.
                let sub_unit = dot(d, (pos_frac[i].xyz - pos_frac[j].xyz) * P.unit) / sqrt(dist2);
                let overlap = -(excess + sub_unit);
                if (overlap <= 0.0) {
                    continue;
                }
                let id_j = u32(pj.w);
                let i_first = id_i < id_j;
                let a = select(j, i, i_first);
                let b = select(i, j, i_first);
                let ra = radius_m(a);
                let rb = radius_m(b);
                let dab = select(-d, d, i_first);
                let dist = sqrt(dist2);
                let normal = dab / dist;
                let half = 0.5 * overlap;
                let va = vel[a];
                let vb = vel[b];
                var velocity = va.xyz - vb.xyz;
//#if TANGENTIAL
                let spin = omega[a].xyz * (ra - half) + omega[b].xyz * (rb - half);
                velocity -= cross(spin, normal);
//#endif
                let c = Contact(normal, overlap, velocity, ra * rb / reach, 1.0 / (va.w + vb.w));
                let m = materials[0];
                let fn_ = law_normal_force(c, m);
                var total = fn_ * normal;
//#if TANGENTIAL
                var h = last_history(i, id_j);
                let ft = law_tangential_force(c, m, fn_, &h, P.gravity_dt.w);
                if (contacts < P.slots) {
                    history_new[i * P.slots + contacts] = vec4<u32>(bitcast<vec3<u32>>(h), id_j);
                }
                total += ft;
                t += (ri - half) * cross(ft, normal);
//#endif
                contacts += 1u;
                normal_sum += abs(fn_);
                if (i_first) {
                    f += total;
                } else {
                    f -= total;
                }
            }
        }
    }
//#if TANGENTIAL
    if (contacts < P.slots) {
        history_new[i * P.slots + contacts] = vec4<u32>(0u, 0u, 0u, NO_PARTNER);
    }
    if (contacts > P.slots) {
        let most = atomicMax(&status[0], contacts);
        if (contacts > most) {
            atomicStore(&status[1], id_i);
        }
    }
//#endif
    force[i] = vec4<f32>(f, 0.0);
    torque[i] = vec4<f32>(t, materials[0].rolling.x * ri * normal_sum);
}

//#if WALLS
// The walls' contacts, added to the particles' loads in the scene's order of walls.
@compute @workgroup_size(64)
fn wall_forces(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) {
        return;
    }
    let v = vel[i];
    if (v.w == 0.0) {
        // A kinematic sphere moves with its wall: walls do not touch it.
        return;
    }
    let p = pos[i];
    let r = radius_m(i);
    let sub_unit = pos_frac[i].xyz * P.unit;
    var f = force[i];
    var t = torque[i];
    for (var w = 0u; w < P.walls; w++) {
        let wall = walls[w];
        let delta = p.xyz - wall.point.xyz;
        let rel = vec3<f32>(delta) * P.unit;
        var normal = wall.dir.xyz;
        var overlap = 0.0;
        let shape = wall.point.w;
        if (shape == WALL_PLANE) {
            overlap = r - dot(rel, normal) - dot(sub_unit, normal);
        } else if (shape == WALL_AXIS_PLANE) {
            // The normal is ±e_k: the gap in units is exact, the sub-unit part added after.
            let k = wall.axis.x;
            let along = select(select(delta.z, delta.y, k == 1), delta.x, k == 0);
            let gap = select(along, -along, dot(normal, vec3<f32>(1.0)) < 0.0);
            if (gap - 1 < radius[i]) {
                overlap = f32(radius[i] - gap) * P.unit - dot(sub_unit, normal);
            }
        } else {
            let radial = rel - dot(rel, wall.dir.xyz) * wall.dir.xyz;
            let dist = sqrt(dot(radial, radial));
            normal = -radial / dist;
            if (shape == WALL_AXIS_CYLINDER) {
                // The two coordinates across the axis, squared exactly.
                let k = wall.axis.x;
                let s = add_wide(
                    add_wide(square_wide(select(delta.x, 0, k == 0)), square_wide(select(delta.y, 0, k == 1))),
                    square_wide(select(delta.z, 0, k == 2)),
                );
                overlap = excess_over(s, wall.axis.y - radius[i]);
            } else {
                overlap = dist + r - wall.dir.w;
            }
            overlap -= dot(sub_unit, normal);
            if (dist == 0.0) {
                overlap = 0.0;
            }
        }
        let slot = i * P.walls + w;
        if (overlap <= 0.0) {
            wall_history[slot] = vec4<f32>(0.0);
            continue;
        }
        let lever = r - 0.5 * overlap;
        let point = fixed_difference(p.xyz, wall.center.xyz) - lever * normal;
        var velocity = v.xyz - (wall.velocity.xyz + cross(wall.angular_velocity.xyz, point));
//#if TANGENTIAL
        velocity -= lever * cross(omega[i].xyz, normal);
//#endif
        let c = Contact(normal, overlap, velocity, r, 1.0 / v.w);
        let m = materials[1u + w];
        let fn_ = law_normal_force(c, m);
        var total = fn_ * normal;
//#if TANGENTIAL
        var h = wall_history[slot].xyz;
        let ft = law_tangential_force(c, m, fn_, &h, P.gravity_dt.w);
        wall_history[slot] = vec4<f32>(h, 0.0);
        total += ft;
        t += vec4<f32>(lever * cross(ft, normal), 0.0);
//#endif
        f += vec4<f32>(total, 0.0);
        t.w += m.rolling.x * r * abs(fn_);
    }
    force[i] = f;
    torque[i] = t;
}
//#endif
