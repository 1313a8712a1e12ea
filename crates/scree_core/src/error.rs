use crate::{Real, format_number};

/// Result type of everything that reads or checks user input.
pub type ConfigResult<T> = Result<T, ConfigError>;

/// A problem with user input. Every variant names the key; range errors also name the value, the
/// allowed range and the unit, so that the message alone tells the user what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A numeric value outside its allowed range.
    #[error("`{key}` = {} is out of range: allowed {allowed} ({unit})", format_number(*.value))]
    OutOfRange {
        /// Dotted key path, e.g. `contact.poisson_ratio`.
        key: String,
        /// The value given.
        value: Real,
        /// The allowed range in words, e.g. `-1 < value < 1`.
        allowed: String,
        /// The unit of the value, e.g. `Pa` or `dimensionless`.
        unit: String,
    },
    /// A name that is not registered (contact model, scene type, …).
    #[error("unknown {what} `{name}`{suggestion}; registered: {registered}")]
    UnknownName {
        /// What kind of name, e.g. `contact model`.
        what: String,
        /// The name given.
        name: String,
        /// `; did you mean `x`?` or empty.
        suggestion: String,
        /// Comma-separated list of the registered names.
        registered: String,
    },
    /// Keys that exclude or require each other.
    #[error("{key}: {message}")]
    Invalid {
        /// Dotted key path or paths.
        key: String,
        /// What is wrong and what to do.
        message: String,
    },
    /// A key the schema refuses before any value is checked: a value of the wrong type, a
    /// missing or unknown key, an inapplicable one.
    #[error("{key}: {message} ({at})")]
    Schema {
        /// Full key path, e.g. `scene.diameter` or `walls[0].point`; `top level` for the file.
        key: String,
        /// What serde refused, e.g. `invalid type: string "wide", expected f64`.
        message: String,
        /// Where the value was given.
        at: Location,
    },
    /// The file could not be read or parsed.
    #[error("{0}")]
    Parse(String),
    /// A refusal with advice on what to do instead (e.g. the recommended value).
    #[error("{error}; {advice}")]
    Advised {
        /// The refusal (a range or validity error naming the key).
        error: Box<ConfigError>,
        /// What to do instead, in words.
        advice: String,
    },
    /// A value refused by a check, with where it was given.
    #[error("{error} ({at})")]
    Located {
        /// The refusal (a range or validity error naming the key).
        error: Box<ConfigError>,
        /// Where the value was given.
        at: Location,
    },
}

/// Where a value of a scene was given: in the file or on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// At `line` and `column` of the file (both counted from 1, columns in characters).
    File {
        /// Line, from 1.
        line: usize,
        /// Column, from 1, in characters.
        column: usize,
    },
    /// By the `--set` override `key=value` given here.
    Override(String),
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::File { line, column } => write!(f, "line {line}, column {column}"),
            Location::Override(o) => write!(f, "from --set {o}"),
        }
    }
}

impl ConfigError {
    /// The refusal itself, without where the value was given or the advice that came with it.
    pub fn inner(&self) -> &ConfigError {
        match self {
            ConfigError::Located { error, .. } | ConfigError::Advised { error, .. } => {
                error.inner()
            }
            other => other,
        }
    }

    /// Checks `lo < value < hi` (bounds excluded where `*_open`), naming key and unit on failure.
    pub fn check_range(
        key: &str,
        value: Real,
        lo: Option<(Real, bool)>,
        hi: Option<(Real, bool)>,
        unit: &str,
    ) -> ConfigResult<Real> {
        let ok_lo = lo.is_none_or(|(l, open)| if open { value > l } else { value >= l });
        let ok_hi = hi.is_none_or(|(h, open)| if open { value < h } else { value <= h });
        if value.is_finite() && ok_lo && ok_hi {
            return Ok(value);
        }
        Err(ConfigError::OutOfRange {
            key: key.to_string(),
            value,
            allowed: allowed_range(lo, hi),
            unit: unit.to_string(),
        })
    }

    /// Checks `value > 0` and finite.
    pub fn check_positive(key: &str, value: Real, unit: &str) -> ConfigResult<Real> {
        Self::check_range(key, value, Some((0.0, true)), None, unit)
    }

    /// Checks `value ≥ 0` and finite.
    pub fn check_non_negative(key: &str, value: Real, unit: &str) -> ConfigResult<Real> {
        Self::check_range(key, value, Some((0.0, false)), None, unit)
    }

    /// An [`ConfigError::UnknownName`] with the closest registered name as a suggestion.
    pub fn unknown_name(what: &str, name: &str, registered: &[&str]) -> Self {
        let best = registered
            .iter()
            .map(|r| (strsim::levenshtein(name, r), *r))
            .min_by_key(|(d, _)| *d);
        let suggestion = match best {
            Some((d, r)) if d <= name.len().max(3) / 2 + 2 => format!("; did you mean `{r}`?"),
            _ => String::new(),
        };
        ConfigError::UnknownName {
            what: what.to_string(),
            name: name.to_string(),
            suggestion,
            registered: registered.join(", "),
        }
    }
}

/// The range of [`ConfigError::check_range`] in words: `0 < value ≤ 1`, `value ≥ 0`, or
/// `a finite number` without bounds (bounds as `(value, excluded)`).
pub fn allowed_range(lo: Option<(Real, bool)>, hi: Option<(Real, bool)>) -> String {
    match (
        lo.map(|(l, o)| (format_number(l), o)),
        hi.map(|(h, o)| (format_number(h), o)),
    ) {
        (Some((l, lo_open)), Some((h, hi_open))) => format!(
            "{l} {} value {} {h}",
            if lo_open { "<" } else { "≤" },
            if hi_open { "<" } else { "≤" }
        ),
        (Some((l, open)), None) => format!("value {} {l}", if open { ">" } else { "≥" }),
        (None, Some((h, open))) => format!("value {} {h}", if open { "<" } else { "≤" }),
        (None, None) => "a finite number".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_message_names_key_value_range_and_unit() {
        let e = ConfigError::check_range(
            "contact.poisson_ratio",
            1.2,
            Some((-1.0, true)),
            Some((1.0, true)),
            "dimensionless",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "`contact.poisson_ratio` = 1.2 is out of range: allowed -1 < value < 1 (dimensionless)"
        );
        assert!(ConfigError::check_positive("x", Real::NAN, "m").is_err());
    }

    #[test]
    fn unknown_name_suggests_the_closest() {
        let e = ConfigError::unknown_name(
            "contact model",
            "zhou_hertz_mindln",
            &["linear_spring_dashpot", "zhou_hertz_mindlin"],
        );
        assert!(
            e.to_string().contains("did you mean `zhou_hertz_mindlin`?"),
            "{e}"
        );
    }
}
