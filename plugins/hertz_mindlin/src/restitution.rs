//! The restitution of a Hertz contact with damping γ = d·√(S_n·m*), and its inverse.
//!
//! With F = k_n δ + γ_n δ̇, k_n = (4/3)E*√(R*δ), S_n = 2E*√(R*δ) = (3/2)k_n and
//! γ_n = d·√(S_n m*), lengths scaled by (m*v²/K)^{2/5} and times by that length over v
//! (K = (4/3)E*√R*) turn the impact into
//!
//! x″ = −x^{3/2} − c·x^{1/4}·x′,  x(0) = 0, x′(0) = 1,  c = d·√(3/2),
//!
//! so the restitution e = −x′ at separation depends on d alone, not on the impact speed or the
//! material (Tsuji, Tanaka & Ishida 1992). [`restitution`] integrates this equation; with the
//! clamp the force max(0, ·) stays zero from the instant it first vanishes and e is −x′ there.
//! [`damping_for_restitution`] inverts it by bisection.
//!
//! The x^{1/4} factor is not smooth at x = 0, which spoils a time integration at the start of
//! the contact. With y = x^{1/4} and the time variable s of dτ = y³ ds the equation becomes
//!
//! dy/ds = p/4,  dp/ds = −y⁴·(y⁵ + c·p),  y(0) = 0, p(0) = 1  (p = x′),
//!
//! a polynomial system that classical RK4 integrates to round-off with a few thousand steps.
//! The force is y·(y⁵ + c·p) in scaled units: the clamped contact ends where y⁵ + c·p first
//! vanishes, the unclamped one where y does.

use scree_core::{PI, Real};

/// RK4 steps per unit of y in the scaled system (y rises to about 1 and falls back).
const STEPS_PER_UNIT_Y: Real = 2000.0;
/// Steps after which a contact that has not ended counts as stuck (e = 0): a contact ends
/// within about 8·[`STEPS_PER_UNIT_Y`]/e steps.
const MAX_STEPS: usize = 2_000_000;

/// Restitution e (dimensionless) of a normal Hertz impact with damping γ_n = d·√(S_n·m*), for
/// the damping constant `damping` = d ≥ 0 (dimensionless); with `clamp` the normal force is
/// max(0, ·), otherwise it may turn attractive and the contact ends at δ = 0. Without the clamp a
/// strong damping (d = 3, say) holds the spheres together as δ → 0 (the viscous pull outlasts the
/// spring): the contact never ends and e = 0.
pub fn restitution(damping: Real, clamp: bool) -> Real {
    restitution_with_steps(damping, clamp, STEPS_PER_UNIT_Y)
}

/// [`restitution`] with `steps` RK4 steps per unit of y.
fn restitution_with_steps(damping: Real, clamp: bool, steps: Real) -> Real {
    let c = damping * (1.5 as Real).sqrt();
    // The overlap peaks near y = min(1, (5/(4c))^{1/5}); resolve that range.
    let h = (5.0 / (4.0 * c)).powf(0.2).min(1.0) / steps;
    let rate = |y: Real, p: Real| (0.25 * p, -y.powi(4) * (y.powi(5) + c * p));
    // The contact ends where this changes sign with p < 0.
    let gate = |y: Real, p: Real| if clamp { y.powi(5) + c * p } else { y };
    let (mut y, mut p) = (0.0, 1.0);
    for _ in 0..MAX_STEPS {
        let (a1, b1) = rate(y, p);
        let (a2, b2) = rate(y + 0.5 * h * a1, p + 0.5 * h * b1);
        let (a3, b3) = rate(y + 0.5 * h * a2, p + 0.5 * h * b2);
        let (a4, b4) = rate(y + h * a3, p + h * b3);
        let y_new = y + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        let p_new = p + h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        let (g_old, g_new) = (gate(y, p), gate(y_new, p_new));
        if p_new < 0.0 && g_new <= 0.0 {
            let frac = if g_old > g_new {
                g_old / (g_old - g_new)
            } else {
                1.0
            };
            return -(p + frac * (p_new - p));
        }
        (y, p) = (y_new, p_new);
    }
    0.0
}

/// The damping constant d ≥ 0 (dimensionless) for which a normal Hertz impact with
/// γ_n = d·√(S_n·m*) rebounds with restitution `restitution` (0 < e ≤ 1), to a relative 1e-12:
/// the inverse of [`restitution`], by bisection.
pub fn damping_for_restitution(restitution_target: Real, clamp: bool) -> Real {
    if restitution_target >= 1.0 {
        return 0.0;
    }
    let mut hi: Real = 1.0;
    while restitution(hi, clamp) > restitution_target && hi < 1e9 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    while hi - lo > 1e-12 * hi {
        let mid = 0.5 * (lo + hi);
        if restitution(mid, clamp) > restitution_target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The damping constant d = −2√(5/6)·β (dimensionless) of LIGGGHTS' `model hertz`, with
/// β = ln e/√(ln²e + π²) from the configured restitution e (0 < e ≤ 1). Exact for a linear
/// spring; for the Hertz spring the restitution it gives is [`restitution`] of it.
pub fn liggghts_damping(restitution_target: Real) -> Real {
    let l = restitution_target.ln();
    let beta = l / (l * l + PI * PI).sqrt();
    -2.0 * (5.0 as Real / 6.0).sqrt() * beta
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same impact integrated in the original variables, x″ = −x^{3/2} − c x^{1/4} x′, by
    /// RK4 with a fine fixed time step: an independent check of the transformed system.
    fn restitution_in_time(damping: Real, clamp: bool) -> Real {
        let c = damping * (1.5 as Real).sqrt();
        let force = |x: Real, v: Real| {
            let x = x.max(0.0);
            let f = x.powf(0.25) * (x.powf(1.25) + c * v);
            if clamp { f.max(0.0) } else { f }
        };
        let h = 2e-6;
        let (mut x, mut v) = (0.0 as Real, 1.0 as Real);
        loop {
            let (a1, b1) = (v, -force(x, v));
            let (a2, b2) = (v + 0.5 * h * b1, -force(x + 0.5 * h * a1, v + 0.5 * h * b1));
            let (a3, b3) = (v + 0.5 * h * b2, -force(x + 0.5 * h * a2, v + 0.5 * h * b2));
            let (a4, b4) = (v + h * b3, -force(x + h * a3, v + h * b3));
            x += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            v += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
            if v < 0.0 && (x <= 0.0 || (clamp && force(x, v) <= 0.0)) {
                return -v;
            }
        }
    }

    #[test]
    fn no_damping_is_elastic() {
        for clamp in [true, false] {
            assert!((restitution(0.0, clamp) - 1.0).abs() < 1e-12);
        }
        assert_eq!(damping_for_restitution(1.0, true), 0.0);
    }

    /// Weak damping: the energy lost along the elastic path, ∫ c x^{1/4} x′² dτ = c·π/√5
    /// (with x′² = 1 − (4/5)x^{5/2} the integral is 2(5/4)^{1/2}·(2/5)B(1/2, 3/2)), gives
    /// 1 − e = c·π/√5 to first order. For LIGGGHTS' d = −2√(5/6)β that is 1 − e = −πβ ≈ −ln e:
    /// both mappings agree as e → 1.
    #[test]
    fn weak_damping_matches_the_energy_loss_of_the_elastic_path() {
        let d = 1e-5;
        let c = d * (1.5 as Real).sqrt();
        let slope = (1.0 - restitution(d, true)) / c;
        let theory = PI / (5.0 as Real).sqrt();
        assert!(
            (slope - theory).abs() < 1e-4 * theory,
            "{slope} vs {theory}"
        );
        let e = 0.9999;
        let ratio = damping_for_restitution(e, true) / liggghts_damping(e);
        assert!((ratio - 1.0).abs() < 1e-3, "{ratio}");
    }

    #[test]
    fn the_transformed_system_agrees_with_the_time_integration() {
        for d in [0.05, 0.3, 1.0] {
            for clamp in [true, false] {
                let (a, b) = (restitution(d, clamp), restitution_in_time(d, clamp));
                assert!((a - b).abs() < 2e-5, "d = {d}, clamp {clamp}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn converged_in_the_step() {
        for d in [0.01, 0.3, 1.0] {
            for clamp in [true, false] {
                let e = restitution(d, clamp);
                let finer = restitution_with_steps(d, clamp, 2.0 * STEPS_PER_UNIT_Y);
                assert!(e > 0.0 && e < 1.0, "{d}: {e}");
                // RK4 on a polynomial system; the end of contact is interpolated linearly.
                assert!((e - finer).abs() < 1e-7 * (1.0 - e), "{d}: {e} vs {finer}");
            }
        }
    }

    /// The numbers of the crate documentation: LIGGGHTS' mapping is exact for the unclamped force
    /// and gives e = 0.9020 (for 0.9) and 0.5503 (for 0.5) with the clamp.
    #[test]
    fn liggghts_mapping_with_and_without_the_clamp() {
        for (e, clamped) in [(0.9, 0.90203), (0.5, 0.55028)] {
            let d = liggghts_damping(e);
            assert!((restitution(d, false) - e).abs() < 1e-6, "{e}");
            assert!(
                (restitution(d, true) - clamped).abs() < 1e-5,
                "{e}: {}",
                restitution(d, true)
            );
        }
    }

    #[test]
    fn bisection_inverts_the_map() {
        for clamp in [true, false] {
            for e in [0.2, 0.5, 0.9, 0.99] {
                let d = damping_for_restitution(e, clamp);
                assert!(
                    (restitution(d, clamp) - e).abs() < 1e-10,
                    "{e} clamp {clamp}"
                );
            }
        }
        // Without the clamp the viscous pull at the end of the contact lowers e.
        let d = damping_for_restitution(0.5, true);
        assert!(restitution(d, false) < 0.5 - 0.01);
    }
}
