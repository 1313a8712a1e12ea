//! Counts written as an engineer writes them: `particles = 20000` or `particles = 2e4`.
//!
//! Use with `#[serde(deserialize_with = "scree_config::count::deserialize")]` (or
//! `count::optional` on an `Option<usize>` with `#[serde(default)]`). A float is accepted when it
//! is a whole number that fits in `usize`; `1.5`, `-1`, `NaN` and `1e30` are refused.

use serde::Deserialize;
use serde::de::{Deserializer, Error, Unexpected, Visitor};

/// A count read from an integer or a whole float.
struct Count(usize);

impl<'de> Deserialize<'de> for Count {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(CountVisitor).map(Count)
    }
}

struct CountVisitor;

impl Visitor<'_> for CountVisitor {
    type Value = usize;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "a whole number ≥ 0")
    }

    fn visit_u64<E: Error>(self, v: u64) -> Result<usize, E> {
        usize::try_from(v).map_err(|_| E::invalid_value(Unexpected::Unsigned(v), &self))
    }

    fn visit_i64<E: Error>(self, v: i64) -> Result<usize, E> {
        usize::try_from(v).map_err(|_| E::invalid_value(Unexpected::Signed(v), &self))
    }

    fn visit_f64<E: Error>(self, v: f64) -> Result<usize, E> {
        // 2^64 as f64 is the first float above usize::MAX on 64-bit targets.
        if v.fract() == 0.0 && v >= 0.0 && v < usize::MAX as f64 {
            Ok(v as usize)
        } else {
            Err(E::invalid_value(Unexpected::Float(v), &self))
        }
    }
}

/// Deserializes a count (`usize`) from an integer or a whole float.
pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<usize, D::Error> {
    Count::deserialize(deserializer).map(|c| c.0)
}

/// Deserializes an optional count (`Option<usize>`) from an integer or a whole float.
pub fn optional<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<usize>, D::Error> {
    Option::<Count>::deserialize(deserializer).map(|c| c.map(|c| c.0))
}
