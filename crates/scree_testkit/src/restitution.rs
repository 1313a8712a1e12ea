//! Coefficient of restitution of the viscoelastic Hertz model (Brilliantov, Spahn, Hertzsch &
//! Pöschel 1996, PRE 53:5382; Kuwabara & Kono 1987), in Zhou's normalisation
//! (reference document §3.2–§3.3):
//!
//! m* ξ̈ = −k [ξ^{3/2} + (3/2) η_n ξ^{1/2} ξ̇],  ξ(0) = 0, ξ̇(0) = v,
//!
//! with k = (4/3)E*√R* (N/m^{3/2}), η_n the damping time (s, = A of Schwager & Pöschel 2008 and
//! MercuryDPM) and ε = −ξ̇/v at separation. [`restitution_ode`] integrates this ODE directly;
//! [`pade_3_6`] is the Müller & Pöschel (2011, PRE 84:021302) [3/6] Padé approximant of the
//! Schwager & Pöschel (2008) series, in x = β^{1/2} v^{1/10} with β = (3/2) η_n (k/m*)^{2/5}.

use crate::Real;
use crate::hertz::contact_time_constant;

/// Outcome of one integrated viscoelastic Hertz impact (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RestitutionResult {
    /// Normal coefficient of restitution ε = −ξ̇_sep / v (dimensionless).
    pub restitution: Real,
    /// Contact duration in s, from ξ = 0 to separation (linearly interpolated within the step).
    pub contact_time: Real,
    /// Largest overlap ξ reached during the contact, in m.
    pub max_overlap: Real,
}

/// Default number of RK4 steps per elastic Hertz contact time: the step is t_c/1e5, as the
/// reference document §3.3 recommends (accurate to about 1e-9 in ε).
pub const DEFAULT_STEPS_PER_CONTACT: usize = 100_000;

/// Damping parameter β = (3/2) η_n α^{2/5} in (m/s)^{-1/5}, α = k/m*, from the Hertz stiffness
/// `k` (N/m^{3/2}), the effective mass `m_eff` (kg) and the damping time `eta_n` (s).
/// Reference document §3.2 (Ramírez et al. 1999; Müller & Pöschel 2011).
pub fn beta(k: Real, m_eff: Real, eta_n: Real) -> Real {
    1.5 * eta_n * (k / m_eff).powf(0.4)
}

/// Müller & Pöschel (2011, PRE 84:021302) [3/6] Padé approximant of ε(v), dimensionless, for the
/// damping parameter `beta` ((m/s)^{-1/5}, see [`beta`]) and the impact speed `speed` (m/s);
/// x = β^{1/2} v^{1/10}. It assumes the force is clamped at F ≥ 0 (Schwager & Pöschel 2008).
/// Coefficients as in Yade's `HertzMindlin.cpp` and MercuryDPM (reference document §3.3).
pub fn pade_3_6(beta: Real, speed: Real) -> Real {
    let x = beta.sqrt() * speed.powf(0.1);
    let num = 1.0 + x * (1.07232 + x * (0.574198 + x * 0.141552));
    let den = 1.0
        + x * (1.07232
            + x * (1.72765 + x * (1.37842 + x * (1.19449 + x * (0.467273 + x * 0.235585)))));
    num / den
}

/// ε, contact time and maximum overlap of the viscoelastic Hertz impact, by RK4 integration of
/// m* ξ̈ = −k[ξ^{3/2} + (3/2)η_n ξ^{1/2} ξ̇] with step t_c/1e5 (t_c the elastic Hertz time).
///
/// Inputs: Hertz stiffness `k` (N/m^{3/2}), effective mass `m_eff` (kg), damping time `eta_n`
/// (s), impact speed `speed` (m/s, > 0). With `clamp` the force is max(0, ·) and the contact
/// ends when the force first vanishes while ξ̇ < 0 ("delayed recovery", the case the Padé
/// values assume); without it the force may turn attractive and the contact ends at ξ = 0.
/// Reference document §1.2 ("e_ODE") and §3.3 (recommended test reference).
///
/// # Panics
/// If an input is not positive (η_n ≥ 0) or the contact has not ended after 100 t_c.
pub fn restitution_ode(
    k: Real,
    m_eff: Real,
    eta_n: Real,
    speed: Real,
    clamp: bool,
) -> RestitutionResult {
    restitution_ode_steps(k, m_eff, eta_n, speed, clamp, DEFAULT_STEPS_PER_CONTACT)
}

/// [`restitution_ode`] with `steps_per_contact` RK4 steps per elastic Hertz contact time
/// (step = t_c / `steps_per_contact`), for convergence checks. Units and panics as there.
pub fn restitution_ode_steps(
    k: Real,
    m_eff: Real,
    eta_n: Real,
    speed: Real,
    clamp: bool,
    steps_per_contact: usize,
) -> RestitutionResult {
    assert!(k > 0.0 && m_eff > 0.0 && speed > 0.0 && eta_n >= 0.0 && steps_per_contact > 0);
    let alpha = k / m_eff;
    let a_b = 1.5 * eta_n;
    // ξ^{1/2} of a (round-off) negative overlap counts as 0: no force outside contact.
    let accel = |xi: Real, xid: Real| -> Real {
        let x = xi.max(0.0);
        let s = x.sqrt();
        let f = alpha * s * (x + a_b * xid);
        -(if clamp { f.max(0.0) } else { f })
    };
    // The force sign is that of g = ξ + A ξ̇ (clamped) or of ξ (unclamped, contact ends at 0).
    let gate = |xi: Real, xid: Real| -> Real { if clamp { xi + a_b * xid } else { xi } };

    let d_max = (5.0 * speed * speed / (4.0 * alpha)).powf(0.4);
    let t_c = contact_time_constant() * d_max / speed;
    let h = t_c / steps_per_contact as Real;
    let max_steps = 100 * steps_per_contact;

    let (mut xi, mut xid, mut t, mut peak) = (0.0, speed, 0.0, 0.0_f64);
    for _ in 0..max_steps {
        let k1x = xid;
        let k1v = accel(xi, xid);
        let k2x = xid + 0.5 * h * k1v;
        let k2v = accel(xi + 0.5 * h * k1x, xid + 0.5 * h * k1v);
        let k3x = xid + 0.5 * h * k2v;
        let k3v = accel(xi + 0.5 * h * k2x, xid + 0.5 * h * k2v);
        let k4x = xid + h * k3v;
        let k4v = accel(xi + h * k3x, xid + h * k3v);
        let xi_new = xi + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let xid_new = xid + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        peak = peak.max(xi_new);
        let g_new = gate(xi_new, xid_new);
        if xid_new < 0.0 && g_new <= 0.0 {
            let g_old = gate(xi, xid);
            let frac = if g_old > g_new {
                g_old / (g_old - g_new)
            } else {
                1.0
            };
            // Clamped: the force is zero after the crossing, so ξ̇_new is the rebound speed.
            let v_sep = if clamp {
                xid_new
            } else {
                xid + frac * (xid_new - xid)
            };
            return RestitutionResult {
                restitution: -v_sep / speed,
                contact_time: t + frac * h,
                max_overlap: peak,
            };
        }
        xi = xi_new;
        xid = xid_new;
        t += h;
    }
    panic!("restitution_ode: contact did not end within 100 t_c (k={k}, m*={m_eff}, η_n={eta_n})");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::{NU, R, RHO, Y};
    use crate::hertz::HertzImpact;
    use crate::rel;
    const ETA: Real = 1e-6;

    /// A row of the e columns of reference §1.2: (v m/s, e_ODE clamp, e_ODE no clamp, e_Padé).
    type Row = (Real, Real, Real, Real);
    /// A configuration: name, Hertz properties, its three rows, its β of the §1.2 remarks.
    type Case = (&'static str, HertzImpact, [Row; 3], Real);

    /// Reference §1.2 e columns: (v, e_ODE clamp, e_ODE no clamp, e_Padé[3/6]).
    const PP: [Row; 3] = [
        (0.1, 0.98769, 0.98768, 0.98769),
        (0.5, 0.98306, 0.98305, 0.98306),
        (1.0, 0.98057, 0.98056, 0.98057),
    ];
    const PW_SAME: [Row; 3] = [
        (0.1, 0.98927, 0.98927, 0.98927),
        (0.5, 0.98523, 0.98523, 0.98523),
        (1.0, 0.98306, 0.98305, 0.98306),
    ];
    const PW_RIGID: [Row; 3] = [
        (0.1, 0.98587, 0.98587, 0.98587),
        (0.5, 0.98057, 0.98056, 0.98057),
        (1.0, 0.97773, 0.97771, 0.97772),
    ];

    fn cases() -> [Case; 3] {
        [
            (
                "pp",
                HertzImpact::particle_particle(Y, NU, R, RHO),
                PP,
                0.01705,
            ),
            (
                "pw-same",
                HertzImpact::particle_wall_same(Y, NU, R, RHO),
                PW_SAME,
                0.01484,
            ),
            (
                "pw-rigid",
                HertzImpact::particle_wall_rigid(Y, NU, R, RHO),
                PW_RIGID,
                0.01959,
            ),
        ]
    }

    /// Reference §1.2 remarks: β = 0.01705 (pp), 0.01484 (pw-same), 0.01959 (pw-rigid).
    #[test]
    fn base_case_beta() {
        for (name, h, _, b) in cases() {
            let got = beta(h.stiffness(), h.effective_mass, ETA);
            assert!(rel(got, b) < 1e-3, "{name}: {got}");
            // β = (3/2) η_n α^{2/5} with α = k/m* (§3.2).
            assert!(rel(1.5 * ETA * h.alpha().powf(0.4), b) < 1e-3, "{name}");
        }
    }

    /// Reference §1.2 table, e_ODE clamp / no clamp and e_Padé columns, to 2e-5.
    #[test]
    fn base_case_restitution_table() {
        for (name, h, rows, _) in cases() {
            let (k, m) = (h.stiffness(), h.effective_mass);
            let b = beta(k, m, ETA);
            for (v, e_clamp, e_free, e_pade) in rows {
                let c = restitution_ode(k, m, ETA, v, true);
                let f = restitution_ode(k, m, ETA, v, false);
                let p = pade_3_6(b, v);
                assert!((c.restitution - e_clamp).abs() < 2e-5, "{name} {v}: {c:?}");
                assert!((f.restitution - e_free).abs() < 2e-5, "{name} {v}: {f:?}");
                assert!((p - e_pade).abs() < 2e-5, "{name} {v}: {p}");
                // §3.3: Padé and clamped ODE agree to ≤ 1e-5 at β ≈ 0.017.
                assert!((p - c.restitution).abs() < 1e-5, "{name} {v}");
                // §1.2 remarks: the clamp shortens the contact by about 1.5 µs.
                let dt = f.contact_time - c.contact_time;
                assert!((dt - 1.5e-6).abs() < 0.1e-6, "{name} {v}: {dt}");
                // The damped contact stays close to the elastic one (§1.2 t_c column).
                assert!(rel(c.contact_time, h.contact_time(v)) < 0.02, "{name} {v}");
                assert!(c.max_overlap < h.max_overlap(v));
            }
        }
    }

    /// η_n = 0 reproduces the elastic Hertz impact of the §1.2 table: ε = 1, t_c and δ_max.
    #[test]
    fn elastic_limit_matches_hertz_table() {
        let h = HertzImpact::particle_particle(Y, NU, R, RHO);
        for (v, tc, dmax) in [(0.1, 4.4870e-4, 15.245e-6), (1.0, 2.8311e-4, 96.188e-6)] {
            for clamp in [true, false] {
                let r = restitution_ode(h.stiffness(), h.effective_mass, 0.0, v, clamp);
                assert!((r.restitution - 1.0).abs() < 1e-9, "{r:?}");
                assert!(rel(r.contact_time, tc) < 1e-4, "{r:?}");
                assert!(rel(r.max_overlap, dmax) < 1e-4, "{r:?}");
            }
        }
    }

    /// Step t_c/1e5 is converged to 1e-7 in ε (checked against t_c/4e5), clamped and unclamped,
    /// at weak (base case) and strong (β = 0.83) damping.
    #[test]
    fn step_convergence() {
        let h = HertzImpact::particle_wall_rigid(Y, NU, R, RHO);
        let (k, m) = (h.stiffness(), h.effective_mass);
        let strong = 0.83 / (1.5 * (k / m).powf(0.4));
        for eta in [ETA, strong] {
            for clamp in [true, false] {
                let a = restitution_ode_steps(k, m, eta, 1.0, clamp, 100_000);
                let b = restitution_ode_steps(k, m, eta, 1.0, clamp, 400_000);
                let d = (a.restitution - b.restitution).abs();
                assert!(d < 1e-8, "η={eta} clamp={clamp}: {d}");
                assert!(rel(a.contact_time, b.contact_time) < 1e-4);
            }
        }
    }

    /// Reference §1.2 remarks and §3.3: at the MercuryDPM test's β = 0.826, ε(1 m/s) = 0.450
    /// with the clamp and 0.402 without; Padé and clamped ODE agree to 2e-4 at β = 0.83.
    ///
    /// ε depends on the parameters only through β v^{1/5} (§3.4), so two unrelated (k, m*, η_n)
    /// sets with the same β must give the same ε.
    #[test]
    fn strong_damping_mercury_beta() {
        // (k N/m^{3/2}, m* kg): a soft millimetre grain and a unit-scaled set.
        for (k, m) in [(1.0e5_f64, 1.0e-4_f64), (1.0, 1.0)] {
            let eta_for = |b: Real| b / (1.5 * (k / m).powf(0.4));
            let eta = eta_for(0.826);
            assert!(rel(beta(k, m, eta), 0.826) < 1e-12);
            let c = restitution_ode(k, m, eta, 1.0, true);
            let f = restitution_ode(k, m, eta, 1.0, false);
            assert!((c.restitution - 0.450).abs() < 5e-4, "{c:?}");
            assert!((f.restitution - 0.402).abs() < 5e-4, "{f:?}");
            assert!((pade_3_6(0.826, 1.0) - 0.450).abs() < 5e-4);
            let eta = eta_for(0.83);
            let c = restitution_ode(k, m, eta, 1.0, true);
            assert!((pade_3_6(0.83, 1.0) - c.restitution).abs() < 2e-4, "{c:?}");
        }
    }

    /// Reference §3.4: 1 − ε ∝ v^{1/5} to leading order; halving v multiplies 1 − ε by 0.871.
    #[test]
    fn half_speed_scaling() {
        let h = HertzImpact::particle_particle(Y, NU, R, RHO);
        let (k, m) = (h.stiffness(), h.effective_mass);
        let e1 = restitution_ode(k, m, ETA, 0.5, true).restitution;
        let e2 = restitution_ode(k, m, ETA, 0.25, true).restitution;
        let ratio = (1.0 - e2) / (1.0 - e1);
        assert!((ratio - 0.871).abs() < 3e-3, "{ratio}");
    }
}
