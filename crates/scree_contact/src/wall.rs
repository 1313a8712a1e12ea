//! Contact parameters of walls.
//!
//! A law's `[contact.wall]` table sets the parameters of particle–wall contacts, each key
//! falling back to the particles' value of the same name in `[contact]`; a wall may carry its own
//! `contact` table with the same keys (`scree_walls::Wall::contact`), merged over
//! `[contact.wall]`. The keys are the `wall.*` entries of the law's key table ([`LawKey`]).
//!
//! The engine collects the walls' own tables into [`WallMaterials`] ([`WallMaterials::collect`]):
//! one material per distinct table, and the material index of each wall. The law reads each
//! material's parameters ([`WallMaterials::resolve`]) and builds one wall kernel and rolling
//! model per material ([`WallMaterials::map`]); the wall system picks them by the wall's index,
//! a small array lookup per contact in a loop that stays monomorphised. The tables are config,
//! rebuilt from it on a resumed run, not state.

use scree_core::{ConfigError, ConfigResult, Real};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::LawKey;

/// One wall material as written: a wall's own `contact` table and where it was given.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WallContactTable {
    /// Key path of the table, for messages (`walls[1].contact`).
    pub key: String,
    /// The keys of `[contact.wall]` it sets, in their units.
    pub table: toml::Table,
}

/// The distinct contact materials of a scene's walls, each a `T` (a [`WallContactTable`] as written,
/// a law's merged parameters, a kernel and rolling model), and the material of each wall.
#[derive(Debug, Clone, PartialEq)]
pub struct WallMaterials<T = WallContactTable> {
    materials: Vec<T>,
    of_wall: Vec<u16>,
}

impl WallMaterials<WallContactTable> {
    /// The materials of walls given as `(key path, own contact table)`, one per wall in the
    /// scene's order: one material per distinct table, in order of first use. Each table is
    /// checked against the law's key table `keys` ([`check_wall_table`]).
    pub fn collect<'a>(
        keys: &[LawKey],
        walls: impl IntoIterator<Item = (String, &'a toml::Table)>,
    ) -> ConfigResult<Self> {
        let mut out = Self {
            materials: Vec::new(),
            of_wall: Vec::new(),
        };
        for (key, table) in walls {
            check_wall_table(keys, &key, table)?;
            let index = match out.materials.iter().position(|m| m.table == *table) {
                Some(i) => i,
                None => {
                    out.materials.push(WallContactTable {
                        key,
                        table: table.clone(),
                    });
                    out.materials.len() - 1
                }
            };
            let index = u16::try_from(index).map_err(|_| ConfigError::Invalid {
                key: "walls".into(),
                message: format!(
                    "more than {} distinct wall contact tables",
                    u32::from(u16::MAX) + 1
                ),
            })?;
            out.of_wall.push(index);
        }
        Ok(out)
    }

    /// `walls` walls without tables of their own: one material, the `[contact.wall]` parameters
    /// (none without walls).
    pub fn plain(walls: usize) -> Self {
        Self {
            materials: if walls > 0 {
                vec![WallContactTable {
                    key: "contact.wall".into(),
                    table: toml::Table::new(),
                }]
            } else {
                Vec::new()
            },
            of_wall: vec![0; walls],
        }
    }

    /// Each material's parameters `P`, read from a table of the law's wall keys (the `wall.*`
    /// entries of `keys`): the particles' values in `law` (the `[contact]` struct, serialised),
    /// then its `[contact.wall]` sub-table (field `wall`), then the material's own table, each
    /// over the one before. `P` has one field per wall key (an `Option` where the particles'
    /// key may be absent); an error names the material's key path.
    pub fn resolve<L: Serialize, P: DeserializeOwned>(
        &self,
        law: &L,
        keys: &[LawKey],
    ) -> ConfigResult<WallMaterials<P>> {
        let contact = toml::Table::try_from(law).map_err(|e| ConfigError::Invalid {
            key: "contact".into(),
            message: format!("the table does not serialise: {e}"),
        })?;
        let mut base: toml::Table = wall_keys(keys)
            .filter_map(|name| Some((name.to_owned(), contact.get(name)?.clone())))
            .collect();
        if let Some(toml::Value::Table(wall)) = contact.get("wall") {
            base.extend(wall.clone());
        }
        self.try_map(|m| {
            let mut table = base.clone();
            table.extend(m.table.clone());
            toml::Value::Table(table)
                .try_into()
                .map_err(|e| ConfigError::Invalid {
                    key: m.key.clone(),
                    message: e.to_string(),
                })
        })
    }
}

impl<T> WallMaterials<T> {
    /// The same walls with each material turned into `f` of it.
    pub fn map<U>(&self, f: impl FnMut(&T) -> U) -> WallMaterials<U> {
        WallMaterials {
            materials: self.materials.iter().map(f).collect(),
            of_wall: self.of_wall.clone(),
        }
    }

    /// The same walls with each material turned into `f` of it, or the first error.
    pub fn try_map<U, E>(&self, f: impl FnMut(&T) -> Result<U, E>) -> Result<WallMaterials<U>, E> {
        Ok(WallMaterials {
            materials: self.materials.iter().map(f).collect::<Result<_, _>>()?,
            of_wall: self.of_wall.clone(),
        })
    }

    /// The distinct materials, indexed by [`WallMaterials::of_wall`].
    pub fn materials(&self) -> &[T] {
        &self.materials
    }

    /// The material index of each wall, in the scene's order of walls.
    pub fn of_wall(&self) -> &[u16] {
        &self.of_wall
    }

    /// Number of walls.
    pub fn walls(&self) -> usize {
        self.of_wall.len()
    }

    /// The material of wall `wall`, if there is such a wall.
    pub fn of(&self, wall: usize) -> Option<&T> {
        self.of_wall
            .get(wall)
            .and_then(|&m| self.materials.get(usize::from(m)))
    }
}

/// The names of the wall keys of a law's key table (`sliding_friction` of `wall.sliding_friction`).
fn wall_keys(keys: &[LawKey]) -> impl Iterator<Item = &str> {
    keys.iter().filter_map(|k| k.key.strip_prefix("wall."))
}

/// Checks a wall contact table (`[contact.wall]`, or a wall's own `contact` table) given at
/// `key` against the law's key table `keys`: only its wall keys (the `wall.*` entries), each key
/// with a unit or a range a number within its range. Errors name `key.<name>`, the value, the
/// range and the unit; an unknown key is named with the closest wall key.
pub fn check_wall_table(keys: &[LawKey], key: &str, table: &toml::Table) -> ConfigResult<()> {
    for (name, value) in table {
        let path = format!("{key}.{name}");
        let Some(k) = keys
            .iter()
            .find(|k| k.key.strip_prefix("wall.") == Some(name))
        else {
            let known: Vec<&str> = wall_keys(keys).collect();
            let suggestion = match ConfigError::unknown_name("wall key", name, &known) {
                ConfigError::UnknownName { suggestion, .. } => suggestion,
                _ => String::new(),
            };
            return Err(ConfigError::Invalid {
                key: path,
                message: if known.is_empty() {
                    "unknown wall key: this contact model has none".into()
                } else {
                    format!(
                        "unknown wall key{suggestion} (wall keys: {})",
                        known.join(", ")
                    )
                },
            });
        };
        if k.unit.is_empty() && k.lower.is_none() && k.upper.is_none() {
            continue;
        }
        let number = value
            .as_float()
            .or_else(|| value.as_integer().map(|i| i as Real))
            .ok_or_else(|| ConfigError::Invalid {
                key: path.clone(),
                message: format!("must be a number ({}), got {value}", k.unit),
            })?;
        ConfigError::check_range(&path, number, k.lower, k.upper, k.unit)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const KEYS: &[LawKey] = &[
        LawKey::non_negative("sliding_friction", "dimensionless", "required", "μ"),
        LawKey::positive("normal_damping", "s", "required", "η_n"),
        LawKey::non_negative(
            "wall.sliding_friction",
            "dimensionless",
            "particles'",
            "μ_w",
        ),
        LawKey::positive("wall.normal_damping", "s", "particles'", "η_n of walls"),
    ];

    fn table(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    #[derive(Serialize)]
    struct Law {
        sliding_friction: Real,
        normal_damping: Real,
        wall: toml::Table,
    }

    #[derive(Debug, PartialEq, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Material {
        sliding_friction: Real,
        normal_damping: Real,
    }

    #[test]
    fn walls_share_a_material_per_distinct_table() {
        let (a, b) = (table("sliding_friction = 0.8"), table(""));
        let walls = [("w0", &a), ("w1", &b), ("w2", &a), ("w3", &b)]
            .map(|(k, t)| (format!("walls[{k}].contact"), t));
        let m = WallMaterials::collect(KEYS, walls).unwrap();
        assert_eq!(m.of_wall(), &[0, 1, 0, 1]);
        assert_eq!(m.materials().len(), 2);
        assert_eq!(m.of(2).unwrap().table, a);
        assert!(m.of(4).is_none());
        assert_eq!(WallMaterials::plain(3).of_wall(), &[0, 0, 0]);
        assert!(WallMaterials::plain(0).materials().is_empty());
    }

    #[test]
    fn own_tables_merge_over_contact_wall_over_the_particles() {
        let law = Law {
            sliding_friction: 0.5,
            normal_damping: 1e-6,
            wall: table("normal_damping = 2e-6"),
        };
        let own = table("sliding_friction = 0.9");
        let none = toml::Table::new();
        let m = WallMaterials::collect(KEYS, [("a".to_string(), &own), ("b".to_string(), &none)])
            .unwrap();
        let p: WallMaterials<Material> = m.resolve(&law, KEYS).unwrap();
        assert_eq!(
            p.materials(),
            &[
                Material {
                    sliding_friction: 0.9,
                    normal_damping: 2e-6
                },
                Material {
                    sliding_friction: 0.5,
                    normal_damping: 2e-6
                }
            ]
        );
    }

    #[test]
    fn errors_name_the_full_key_value_range_and_unit() {
        let check = |text: &str| {
            check_wall_table(KEYS, "walls[1].contact", &table(text))
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            check("sliding_friction = -0.5"),
            "`walls[1].contact.sliding_friction` = -0.5 is out of range: allowed value ≥ 0 (dimensionless)"
        );
        assert!(
            check("sliding_frction = 0.5").contains("did you mean `sliding_friction`?"),
            "{}",
            check("sliding_frction = 0.5")
        );
        assert!(
            check("normal_damping = \"low\"")
                .starts_with("walls[1].contact.normal_damping: must be a number (s)")
        );
        assert!(check_wall_table(&KEYS[..2], "w", &table("sliding_friction = 0.5")).is_err());
        assert!(check_wall_table(KEYS, "w", &table("normal_damping = 1")).is_ok());
    }
}
