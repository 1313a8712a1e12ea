use scree_core::{ConfigError, ConfigResult};

/// Applies one `key.path=value` override to a parsed scene file. The value is read as a TOML
/// value (`1e-6`, `true`, `[0, 1, 0]`, `"text"`); anything that does not parse as one is taken
/// as a string, so `--set contact.model=linear_spring_dashpot` works without quotes.
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> ConfigResult<()> {
    let (path, raw) = split_override(assignment).ok_or_else(|| ConfigError::Invalid {
        key: assignment.to_string(),
        message: "an override is key.path=value".to_string(),
    })?;
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(ConfigError::Invalid {
            key: path.to_string(),
            message: "empty key in path".to_string(),
        });
    }
    let value = format!("v = {}", raw.trim())
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.trim().to_string()));
    let (last, parents) = keys.split_last().expect("non-empty path");
    let mut node = table;
    for (depth, key) in parents.iter().enumerate() {
        let entry = node
            .entry(key.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry.as_table_mut().ok_or_else(|| ConfigError::Invalid {
            key: keys[..=depth].join("."),
            message: "is not a table, so it has no sub-keys".to_string(),
        })?;
    }
    node.insert(last.to_string(), value);
    Ok(())
}

/// The dotted key path (trimmed) and the raw value of a `key.path=value` override; `None`
/// without `=`.
pub(crate) fn split_override(assignment: &str) -> Option<(&str, &str)> {
    assignment
        .split_once('=')
        .map(|(key, raw)| (key.trim(), raw))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_set_values_of_the_right_type() {
        let mut t: toml::Table = "[time]\ndt = 1e-7\n[contact]\nmodel = \"x\""
            .parse()
            .unwrap();
        apply_override(&mut t, "time.dt=1e-6").unwrap();
        apply_override(&mut t, "contact.model=linear_spring_dashpot").unwrap();
        apply_override(&mut t, "scene.gravity=[0, -9.81, 0]").unwrap();
        assert_eq!(t["time"]["dt"].as_float(), Some(1e-6));
        assert_eq!(
            t["contact"]["model"].as_str(),
            Some("linear_spring_dashpot")
        );
        assert_eq!(t["scene"]["gravity"].as_array().map(|a| a.len()), Some(3));
        assert!(apply_override(&mut t, "time.dt.x=1").is_err());
        assert!(apply_override(&mut t, "novalue").is_err());
    }
}
