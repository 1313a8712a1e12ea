//! Reading a tagged table (`kind = "..."`, `shape = "..."`) through one plain struct of every
//! kind's keys. serde buffers an internally tagged enum whole before it knows the variant, which
//! loses the key path of a refused value; a plain struct keeps it. These two checks then turn the
//! struct into the variant, with serde's wording.

/// `value` when given, else serde's `missing field `key``.
pub fn required<T>(value: Option<T>, key: &str) -> Result<T, String> {
    value.ok_or_else(|| format!("missing field `{key}`"))
}

/// `Err` naming the first of `keys` that is given (`true`) although `tag = "kind"` takes no
/// such key.
pub fn refuse_keys(tag: &str, kind: &str, keys: &[(&str, bool)]) -> Result<(), String> {
    match keys.iter().find(|(_, given)| *given) {
        Some((key, _)) => Err(format!("`{tag} = \"{kind}\"` takes no `{key}`")),
        None => Ok(()),
    }
}
