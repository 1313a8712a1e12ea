//! Elastic Hertz impact of two spheres, or of a sphere on a flat wall (Johnson 1985, *Contact
//! Mechanics*, ch. 11; reference document §3.1).
//!
//! The normal force is F = k ξ^{3/2} with k = (4/3) E* √R*; for a central impact at relative
//! normal speed v the maximum overlap is δ_max = (5 m* v²/(4k))^{2/5}, the maximum force
//! F_max = k δ_max^{3/2} and the contact lasts t_c = C_t δ_max / v with
//! C_t = 2∫₀¹(1 − x^{5/2})^{-1/2} dx = (4/5) B(2/5, 1/2) = 2.943275 ([`contact_time_constant`]).

use std::sync::OnceLock;

use crate::Real;
use crate::elastic::{plane_strain_modulus, sphere_mass};

/// The constant C_t = 2∫₀¹(1 − x^{5/2})^{-1/2} dx = (4/5)·B(2/5, 1/2) ≈ 2.943275
/// (dimensionless) of the Hertz contact time t_c = C_t δ_max / v (Johnson 1985, §11.4;
/// reference document §3.1).
///
/// Computed, not typed: the substitution x = 1 − u² turns the integral into
/// ∫₀¹ 4u (1 − (1 − u²)^{5/2})^{-1/2} du, whose integrand is bounded (it tends to 4/√(5/2) at
/// u = 0), and composite Simpson's rule with 20 000 panels evaluates it to about 1e-12.
pub fn contact_time_constant() -> Real {
    static C_T: OnceLock<Real> = OnceLock::new();
    *C_T.get_or_init(|| {
        // 1 − (1 − u²)^{5/2}, written with expm1/ln_1p to avoid cancellation near u = 0.
        let integrand = |u: Real| -> Real {
            if u == 0.0 {
                4.0 / 2.5_f64.sqrt()
            } else {
                let d = -(2.5 * (-u * u).ln_1p()).exp_m1();
                4.0 * u / d.sqrt()
            }
        };
        simpson(integrand, 0.0, 1.0, 20_000)
    })
}

/// Prefactor c of the closed form t_c = c (m*²/(R* E*² v))^{1/5} (dimensionless),
/// c = C_t (15/16)^{2/5} ≈ 2.868; LIGGGHTS rounds it to 2.87 (reference document §3.1, §7).
pub fn hertz_time_prefactor() -> Real {
    contact_time_constant() * (15.0_f64 / 16.0).powf(0.4)
}

/// Hertz contact radius a = √(R* δ) in m, from the effective radius R* (m) and the normal
/// overlap δ (m). Johnson (1985), eq. 4.23.
pub fn contact_radius(effective_radius: Real, overlap: Real) -> Real {
    (effective_radius * overlap).sqrt()
}

/// Composite Simpson's rule of `f` on [a, b] with `panels` (even) sub-intervals.
fn simpson(f: impl Fn(Real) -> Real, a: Real, b: Real, panels: usize) -> Real {
    let n = panels + panels % 2;
    let h = (b - a) / n as Real;
    let mut sum = f(a) + f(b);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(a + h * i as Real);
    }
    sum * h / 3.0
}

/// One elastic Hertz contact configuration, reduced to its effective properties (SI units).
/// Johnson (1985), *Contact Mechanics*, ch. 4 and §11.4; reference document §1.2 and §3.1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzImpact {
    /// Effective modulus E* in Pa, 1/E* = Σ(1−ν²)/Y.
    pub effective_modulus: Real,
    /// Effective radius R* in m, 1/R* = 1/R1 + 1/R2 (R* = R on a flat wall).
    pub effective_radius: Real,
    /// Effective (reduced) mass m* in kg, 1/m* = 1/m1 + 1/m2 (m* = m on a fixed wall).
    pub effective_mass: Real,
}

impl HertzImpact {
    /// Two identical spheres of Young's modulus `young` (Pa), Poisson's ratio `poisson`,
    /// radius `radius` (m) and density `density` (kg/m³): E* = E/2 with E = Y/(1−σ²),
    /// R* = R/2, m* = m/2 (reference document §1.2, "pp").
    pub fn particle_particle(young: Real, poisson: Real, radius: Real, density: Real) -> Self {
        Self {
            effective_modulus: plane_strain_modulus(young, poisson) / 2.0,
            effective_radius: radius / 2.0,
            effective_mass: sphere_mass(radius, density) / 2.0,
        }
    }

    /// A sphere (Young's modulus `young` in Pa, Poisson's ratio `poisson`, radius `radius` in m,
    /// density `density` in kg/m³) on a fixed flat wall of the same material: E* = E/2, R* = R,
    /// m* = m. This is what Zhou's (2/3)E√R̄ implies for a wall (reference document §1.2,
    /// "pw-same").
    pub fn particle_wall_same(young: Real, poisson: Real, radius: Real, density: Real) -> Self {
        Self {
            effective_modulus: plane_strain_modulus(young, poisson) / 2.0,
            effective_radius: radius,
            effective_mass: sphere_mass(radius, density),
        }
    }

    /// A sphere (Young's modulus `young` in Pa, Poisson's ratio `poisson`, radius `radius` in m,
    /// density `density` in kg/m³) on a rigid fixed flat wall: E* = E = Y/(1−σ²), R* = R, m* = m
    /// (reference document §1.2, "pw-rigid"; Chung & Ooi 2011, test 2).
    pub fn particle_wall_rigid(young: Real, poisson: Real, radius: Real, density: Real) -> Self {
        Self {
            effective_modulus: plane_strain_modulus(young, poisson),
            effective_radius: radius,
            effective_mass: sphere_mass(radius, density),
        }
    }

    /// Hertz stiffness k = (4/3) E* √R* in N/m^{3/2}, so that F = k ξ^{3/2} (Johnson 1985,
    /// eq. 4.23); it equals Zhou's (2/3)E√R̄ for identical materials.
    pub fn stiffness(&self) -> Real {
        4.0 / 3.0 * self.effective_modulus * self.effective_radius.sqrt()
    }

    /// α = k/m* in m^{-1/2} s^{-2}, the scale of the contact ODE (reference document §3.2).
    pub fn alpha(&self) -> Real {
        self.stiffness() / self.effective_mass
    }

    /// Elastic normal force F = k δ^{3/2} in N at overlap `overlap` (m; negative counts as 0).
    pub fn force(&self, overlap: Real) -> Real {
        self.stiffness() * overlap.max(0.0).powf(1.5)
    }

    /// Incremental normal stiffness dF/dδ = (3/2) k δ^{1/2} = 2E*a in N/m at overlap
    /// `overlap` (m), a = √(R*δ) (Johnson 1985, §4.2; reference document §1.2 remarks).
    pub fn incremental_stiffness(&self, overlap: Real) -> Real {
        2.0 * self.effective_modulus * contact_radius(self.effective_radius, overlap.max(0.0))
    }

    /// Maximum overlap δ_max = (5 m* v²/(4k))^{2/5} = (15 m* v²/(16 E* √R*))^{2/5} in m for a
    /// central impact at relative normal speed `speed` (m/s). Johnson (1985), eq. 11.24.
    pub fn max_overlap(&self, speed: Real) -> Real {
        (5.0 * self.effective_mass * speed * speed / (4.0 * self.stiffness())).powf(0.4)
    }

    /// Maximum normal force F_max = k δ_max^{3/2} in N at relative normal speed `speed` (m/s).
    /// Johnson (1985), §11.4.
    pub fn max_force(&self, speed: Real) -> Real {
        self.force(self.max_overlap(speed))
    }

    /// Maximum contact radius a_max = √(R* δ_max) in m at relative normal speed `speed` (m/s).
    /// Johnson (1985), §11.4.
    pub fn max_contact_radius(&self, speed: Real) -> Real {
        contact_radius(self.effective_radius, self.max_overlap(speed))
    }

    /// Contact duration t_c = C_t δ_max / v in s at relative normal speed `speed` (m/s), with
    /// C_t = [`contact_time_constant`] ≈ 2.943275. Johnson (1985), eq. 11.25; reference
    /// document §3.1. The force peaks at t_c/2.
    pub fn contact_time(&self, speed: Real) -> Real {
        contact_time_constant() * self.max_overlap(speed) / speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::{NU, R, RHO, Y};
    use crate::rel;

    /// Rows of the table in reference §1.2: (v m/s, δ_max µm, δ_max/R, F_max N, t_c s).
    const PP: [(Real, Real, Real, Real, Real); 3] = [
        (0.1, 15.245, 0.0102, 0.014490, 4.4870e-4),
        (0.5, 55.246, 0.0368, 0.09996, 3.2521e-4),
        (1.0, 96.188, 0.0641, 0.22965, 2.8311e-4),
    ];
    const PW_SAME: [(Real, Real, Real, Real, Real); 3] = [
        (0.1, 17.512, 0.0117, 0.025228, 5.1542e-4),
        (0.5, 63.461, 0.0423, 0.17404, 3.7356e-4),
        (1.0, 110.49, 0.0737, 0.39984, 3.2521e-4),
    ];
    const PW_RIGID: [(Real, Real, Real, Real, Real); 3] = [
        (0.1, 13.271, 0.0088, 0.033289, 3.9061e-4),
        (0.5, 48.094, 0.0321, 0.22965, 2.8311e-4),
        (1.0, 83.737, 0.0558, 0.52759, 2.4646e-4),
    ];

    fn check_rows(case: &str, h: HertzImpact, rows: &[(Real, Real, Real, Real, Real)]) {
        for &(v, dmax_um, dmax_over_r, fmax, tc) in rows {
            let d = h.max_overlap(v);
            assert!(rel(d * 1e6, dmax_um) < 1e-3, "{case} v={v}: δmax {d}");
            // δ_max/R is tabulated to 3 significant figures only.
            assert!(
                (d / R - dmax_over_r).abs() < 6e-5,
                "{case} v={v}: δmax/R {}",
                d / R
            );
            let f = h.max_force(v);
            assert!(rel(f, fmax) < 1e-3, "{case} v={v}: Fmax {f}");
            let t = h.contact_time(v);
            assert!(rel(t, tc) < 1e-3, "{case} v={v}: tc {t}");
            // dt = 4e-7 s of the paper: the table's dt/t_c column, steps per contact.
            let steps = t / 4e-7;
            assert!(steps > 600.0 && steps < 1300.0, "{case} v={v}: {steps}");
        }
    }

    /// Reference §3.1: C_t = (4/5)B(2/5, 1/2) = 2.943275.
    #[test]
    fn contact_time_constant_value() {
        let c = contact_time_constant();
        assert!((c - 2.943275).abs() < 1e-6, "{c}");
    }

    /// Reference §3.1 and §7: t_c = 2.868 (m*²/(R*E*²v))^{1/5}; LIGGGHTS writes 2.87.
    #[test]
    fn closed_form_prefactor() {
        let c = hertz_time_prefactor();
        assert!((c - 2.868).abs() < 5e-4, "{c}");
        assert!(rel(c, 2.87) < 1e-3, "{c}");
        // And it is the same contact time as C_t δ_max / v.
        let h = HertzImpact::particle_particle(Y, NU, R, RHO);
        let v = 0.5;
        let closed = c
            * (h.effective_mass.powi(2) / (h.effective_radius * h.effective_modulus.powi(2) * v))
                .powf(0.2);
        assert!(rel(closed, 3.2521e-4) < 1e-3, "{closed}");
    }

    /// Reference §1.2: pp has R̄ = 0.75 mm, m* = m/2, E* = E/2 = 6.667e6 Pa; pw-rigid E* = E.
    #[test]
    fn configurations() {
        let pp = HertzImpact::particle_particle(Y, NU, R, RHO);
        assert!(rel(pp.effective_modulus, 6.667e6) < 1e-4);
        assert!(rel(pp.effective_radius, 0.75e-3) < 1e-14);
        let pws = HertzImpact::particle_wall_same(Y, NU, R, RHO);
        assert!(rel(pws.effective_modulus, 6.667e6) < 1e-4);
        assert!(rel(pws.effective_mass, 2.0 * pp.effective_mass) < 1e-14);
        let pwr = HertzImpact::particle_wall_rigid(Y, NU, R, RHO);
        assert!(rel(pwr.effective_modulus, 2.0 * 6.667e6) < 1e-4);
        assert!(rel(pwr.effective_radius, R) < 1e-14);
    }

    /// Reference §1.2 table: δ_max, δ_max/R, F_max and t_c, pp / pw-same / pw-rigid at
    /// 0.1, 0.5, 1 m/s, to 0.1 %.
    #[test]
    fn base_case_table() {
        check_rows("pp", HertzImpact::particle_particle(Y, NU, R, RHO), &PP);
        check_rows(
            "pw-same",
            HertzImpact::particle_wall_same(Y, NU, R, RHO),
            &PW_SAME,
        );
        check_rows(
            "pw-rigid",
            HertzImpact::particle_wall_rigid(Y, NU, R, RHO),
            &PW_RIGID,
        );
    }

    /// a_max = √(R* δ_max), with the §1.2 table's δ_max (pp, 1 m/s: R̄ = 0.75 mm, 96.188 µm).
    #[test]
    fn max_contact_radius_from_table() {
        let h = HertzImpact::particle_particle(Y, NU, R, RHO);
        let expected = (0.75e-3 * 96.188e-6_f64).sqrt();
        assert!(rel(h.max_contact_radius(1.0), expected) < 1e-3);
    }

    /// Energy balance: the elastic work ∫₀^δmax k ξ^{3/2} dξ = (2/5) k δ_max^{5/2} equals the
    /// kinetic energy ½ m* v² of the relative motion (Johnson 1985, eq. 11.23).
    #[test]
    fn work_equals_kinetic_energy() {
        let h = HertzImpact::particle_wall_rigid(Y, NU, R, RHO);
        for v in [0.1, 0.5, 1.0] {
            let d = h.max_overlap(v);
            let work = 0.4 * h.stiffness() * d.powf(2.5);
            assert!(rel(work, 0.5 * h.effective_mass * v * v) < 1e-12);
        }
    }

    /// Reference §1.2 remarks: the incremental normal stiffness is k_n = 2E*a, the derivative of
    /// k ξ^{3/2}.
    #[test]
    fn incremental_stiffness_is_derivative() {
        let h = HertzImpact::particle_particle(Y, NU, R, RHO);
        let d = 1e-5;
        let e = 1e-9;
        let fd = (h.force(d + e) - h.force(d - e)) / (2.0 * e);
        assert!(rel(h.incremental_stiffness(d), fd) < 1e-6);
        // a = √(R̄ δ) with R̄ = 0.75 mm (reference §1.3).
        assert!(rel(contact_radius(0.75e-3, d), 7.5e-9_f64.sqrt()) < 1e-14);
    }
}
