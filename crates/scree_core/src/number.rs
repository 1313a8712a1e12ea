//! How numbers read in messages: as an engineer writes them.

use crate::Real;

/// `v` as `(x, y, z)`, each component as [`format_number`] writes it (the unit is the caller's).
pub fn format_vector(v: crate::Vec3) -> String {
    format!(
        "({}, {}, {})",
        format_number(v.x),
        format_number(v.y),
        format_number(v.z)
    )
}

/// `x` to 3 significant figures, as an engineer writes it: scientific when |x| < 1e-2 or
/// |x| ≥ 1e4 (`5.72e-5`, `1.2e10`), plain otherwise (`0.24`, `9.81`, `2500`); trailing zeros
/// dropped, `0`, `NaN`, `inf` and `-inf` as such. The one formatter of numbers in scree's
/// messages and reports (the unit is the caller's).
pub fn format_number(x: Real) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{}", if x == 0.0 { 0.0 } else { x });
    }
    let scientific = format!("{x:.2e}");
    let (mantissa, exponent) = scientific
        .split_once('e')
        .expect("`{:e}` formats with an exponent");
    let exponent: i32 = exponent
        .parse()
        .expect("`{:e}` formats an integer exponent");
    if !(-2..4).contains(&exponent) {
        return format!("{}e{exponent}", trim_zeros(mantissa));
    }
    let decimals = (2 - exponent).max(0) as usize;
    trim_zeros(&format!("{x:.decimals$}")).to_string()
}

/// A lower bound `x` (> 0) as [`format_number`] writes it, rounded *up* to 3 significant figures,
/// so that the value a message shows passes the check it states.
pub fn format_lower_bound(x: Real) -> String {
    if !(x.is_finite() && x > 0.0) {
        return format_number(x);
    }
    let unit = Real::powi(10.0, x.log10().floor() as i32 - 2);
    format_number((x / unit).ceil() * unit)
}

/// `s` without trailing zeros after a decimal point (and without the point if nothing is left).
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::format_number;

    #[test]
    fn three_significant_figures_scientific_outside_1e_minus_2_to_1e4() {
        for (x, text) in [
            (5.715119107324228e-5, "5.72e-5"),
            (2.25e-3, "2.25e-3"),
            (-0.003, "-3e-3"),
            (1e-4, "1e-4"),
            (0.01, "0.01"),
            (0.24000000000000002, "0.24"),
            (1.2, "1.2"),
            (9.81, "9.81"),
            (-1.0, "-1"),
            (123.456, "123"),
            (2500.0, "2500"),
            (9990.0, "9990"),
            (9999.0, "1e4"),
            (1e4, "1e4"),
            (-1.0e7, "-1e7"),
            (1.234e10, "1.23e10"),
            (0.0, "0"),
            (-0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(format_number(x), text, "{x:e}");
        }
    }
}
