//! The keys of a law's `[contact]` table, declared once by the law: they drive its range checks
//! ([`check_keys`]) and what `scree laws --describe` prints ([`describe`]).

use std::fmt::Write as _;

use scree_core::{ConfigError, ConfigResult, Real, allowed_range};
use serde::Serialize;

use crate::LawRegistration;
use crate::wall::check_wall_table;

/// One key of a `[contact]` table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawKey {
    /// Key within `[contact]`, dotted for sub-tables (`wall.restitution`).
    pub key: &'static str,
    /// Unit of the value (`Pa`, `s`, `N/m`, `dimensionless`; empty for words and switches).
    pub unit: &'static str,
    /// Lower bound and whether it is excluded (`Some((0.0, true))`: value > 0).
    pub lower: Option<(Real, bool)>,
    /// Upper bound and whether it is excluded.
    pub upper: Option<(Real, bool)>,
    /// The default in words (`"required"` for a key without one).
    pub default: &'static str,
    /// What the key sets, in one line.
    pub meaning: &'static str,
}

impl LawKey {
    /// `wall.sliding_friction`: μ of particle–wall contacts, the particles' by default; a key
    /// every law with friction declares in the same words.
    pub const WALL_SLIDING_FRICTION: LawKey = LawKey::non_negative(
        "wall.sliding_friction",
        "dimensionless",
        "particles'",
        "μ of particle–wall contacts",
    );

    /// `wall.rolling_friction`: μr of particle–wall contacts, the particles' by default.
    pub const WALL_ROLLING_FRICTION: LawKey = LawKey::non_negative(
        "wall.rolling_friction",
        "dimensionless",
        "particles'",
        "μr of particle–wall contacts",
    );

    /// A key whose value must be > 0.
    pub const fn positive(
        key: &'static str,
        unit: &'static str,
        default: &'static str,
        meaning: &'static str,
    ) -> Self {
        Self::between(key, unit, Some((0.0, true)), None, default, meaning)
    }

    /// A key whose value must be ≥ 0.
    pub const fn non_negative(
        key: &'static str,
        unit: &'static str,
        default: &'static str,
        meaning: &'static str,
    ) -> Self {
        Self::between(key, unit, Some((0.0, false)), None, default, meaning)
    }

    /// A key whose value lies between `lower` and `upper` (each `(bound, excluded)`).
    pub const fn between(
        key: &'static str,
        unit: &'static str,
        lower: Option<(Real, bool)>,
        upper: Option<(Real, bool)>,
        default: &'static str,
        meaning: &'static str,
    ) -> Self {
        Self {
            key,
            unit,
            lower,
            upper,
            default,
            meaning,
        }
    }

    /// A key of words or a switch: no unit, no bounds.
    pub const fn word(key: &'static str, default: &'static str, meaning: &'static str) -> Self {
        Self::between(key, "", None, None, default, meaning)
    }

    /// The allowed range in words, or `"—"` for a key without bounds.
    pub fn range(&self) -> String {
        match (self.lower, self.upper) {
            (None, None) => "—".into(),
            (lo, hi) => allowed_range(lo, hi),
        }
    }
}

/// Checks every bounded key of `keys` that `law` (a `[contact]` struct) holds against its range,
/// and its `[contact.wall]` table (field `wall`) with [`check_wall_table`]: an error names
/// `contact.<key>`, the value, the allowed range and the unit.
pub fn check_keys<L: Serialize>(law: &L, keys: &[LawKey]) -> ConfigResult<()> {
    let table = toml::Value::try_from(law).map_err(|e| ConfigError::Invalid {
        key: "contact".into(),
        message: format!("the table does not serialise: {e}"),
    })?;
    if let Some(toml::Value::Table(wall)) = table.get("wall") {
        check_wall_table(keys, "contact.wall", wall)?;
    }
    for k in keys
        .iter()
        .filter(|k| k.lower.is_some() || k.upper.is_some())
    {
        let value = k
            .key
            .split('.')
            .try_fold(&table, |node, part| node.get(part))
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as Real)));
        if let Some(v) = value {
            ConfigError::check_range(&format!("contact.{}", k.key), v, k.lower, k.upper, k.unit)?;
        }
    }
    Ok(())
}

/// What `scree laws --describe NAME` prints: the law's summary, equations, key table and
/// example `[contact]` table.
pub fn describe(law: &LawRegistration) -> String {
    let mut out = format!(
        "{}: {}\n\n{}\n\nkeys of [contact]:\n",
        law.name,
        law.summary,
        law.equations.trim_end()
    );
    let width = law.keys.iter().map(|k| k.key.len()).max().unwrap_or(0);
    for k in law.keys {
        let unit = if k.unit.is_empty() { "—" } else { k.unit };
        writeln!(
            out,
            "  {:<width$}  {unit:<14} {:<22} {:<12} {}",
            k.key,
            k.range(),
            k.default,
            k.meaning
        )
        .expect("writing to a String");
    }
    write!(out, "\nexample:\n[contact]\n{}", law.example).expect("writing to a String");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Law {
        young_modulus: Real,
        wall: Wall,
    }

    #[derive(Serialize)]
    struct Wall {
        restitution: Real,
    }

    const KEYS: &[LawKey] = &[
        LawKey::positive("young_modulus", "Pa", "required", "Young's modulus"),
        LawKey::between(
            "wall.restitution",
            "dimensionless",
            Some((0.0, true)),
            Some((1.0, false)),
            "restitution",
            "restitution against walls",
        ),
    ];

    #[test]
    fn bounded_keys_are_checked_by_their_dotted_path() {
        let ok = Law {
            young_modulus: 1e7,
            wall: Wall { restitution: 0.5 },
        };
        assert!(check_keys(&ok, KEYS).is_ok());
        let bad = Law {
            young_modulus: 1e7,
            wall: Wall { restitution: 1.5 },
        };
        let e = check_keys(&bad, KEYS).unwrap_err().to_string();
        assert_eq!(
            e,
            "`contact.wall.restitution` = 1.5 is out of range: allowed 0 < value ≤ 1 (dimensionless)"
        );
        let soft = Law {
            young_modulus: -1.0,
            wall: Wall { restitution: 0.5 },
        };
        assert!(
            check_keys(&soft, KEYS)
                .unwrap_err()
                .to_string()
                .contains("value > 0")
        );
        assert_eq!(KEYS[1].range(), "0 < value ≤ 1");
        assert_eq!(KEYS[0].range(), "value > 0");
    }
}
