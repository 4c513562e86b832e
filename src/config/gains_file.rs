//! `[gains]`: any subset of the gain table's keys, each in its shape (a number, a list per
//! link or joint, or a switch); missing gains take their defaults. The schema is the gain
//! table itself, so an unknown key is refused with the list of the table's keys.

use crate::control::{GAINS, Gain, GainError, GainId, Gains, Shape};
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::sync::LazyLock;

/// One gain's value as written in a file.
#[derive(Debug, Clone, PartialEq)]
pub enum GainValue {
    Number(f64),
    /// One value per link (Γ) or joint (Λ).
    List(Vec<f64>),
    Switch(bool),
}

/// The `[gains]` table: the entries the file gives, in table order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GainsFile {
    pub entries: Vec<(Gain, GainValue)>,
}

/// A gain value in a file that cannot be used: the field (`gains.gamma`) and why.
#[derive(Debug, Clone, PartialEq)]
pub struct GainFileError {
    pub field: String,
    pub message: String,
}

impl GainsFile {
    /// Every gain written out.
    pub fn from_gains<const N: usize>(g: &Gains<N>) -> Self {
        let entries = GAINS
            .iter()
            .map(|def| {
                let value = |i: usize| g.get(GainId::new(def.gain, i)).unwrap_or(f64::NAN);
                let v = match def.shape {
                    Shape::Scalar => GainValue::Number(value(0)),
                    Shape::Switch => GainValue::Switch(value(0) != 0.0),
                    Shape::PerLink | Shape::PerJoint => {
                        GainValue::List((0..N).map(value).collect())
                    }
                };
                (def.gain, v)
            })
            .collect();
        Self { entries }
    }

    /// The defaults with this file's entries applied, each checked against its range.
    pub fn to_gains<const N: usize>(&self) -> Result<Gains<N>, GainFileError> {
        let mut g = Gains::<N>::default();
        for (gain, value) in &self.entries {
            let def = gain.def();
            let field = format!("gains.{}", def.key);
            let bad = |e: GainError| GainFileError {
                field: field.clone(),
                message: e.to_string(),
            };
            match value {
                GainValue::Number(x) => g.set((*gain).into(), *x).map_err(bad)?,
                GainValue::Switch(on) => g
                    .set((*gain).into(), if *on { 1.0 } else { 0.0 })
                    .map_err(bad)?,
                GainValue::List(xs) => {
                    if xs.len() != N {
                        return Err(GainFileError {
                            field,
                            message: format!(
                                "has {} values but the arm has {N} joints; {} takes one per {}",
                                xs.len(),
                                def.symbol,
                                if def.shape == Shape::PerLink {
                                    "link"
                                } else {
                                    "joint"
                                },
                            ),
                        });
                    }
                    for (i, x) in xs.iter().enumerate() {
                        g.set(GainId::new(*gain, i), *x)
                            .map_err(|e| GainFileError {
                                field: format!("{field}[{i}]"),
                                message: e.to_string(),
                            })?;
                    }
                }
            }
        }
        Ok(g)
    }
}

impl Serialize for GainsFile {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut entries = self.entries.clone();
        entries.sort_by_key(|(gain, _)| *gain);
        let mut map = s.serialize_map(Some(entries.len()))?;
        for (gain, value) in &entries {
            let key = gain.def().key;
            match value {
                GainValue::Number(x) => map.serialize_entry(key, x)?,
                GainValue::List(xs) => map.serialize_entry(key, xs)?,
                GainValue::Switch(on) => map.serialize_entry(key, on)?,
            }
        }
        map.end()
    }
}

/// The table's keys, for "expected one of …".
static KEYS: LazyLock<Vec<&'static str>> = LazyLock::new(|| GAINS.iter().map(|d| d.key).collect());

/// A `[gains]` key, checked against the table while the key itself is read (so an
/// unknown key's error points at its line).
struct GainKey(Gain);

impl<'de> Deserialize<'de> for GainKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = GainKey;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a gain's key")
            }
            fn visit_str<E: de::Error>(self, key: &str) -> Result<GainKey, E> {
                Gain::from_key(key)
                    .map(GainKey)
                    .ok_or_else(|| de::Error::unknown_field(key, &KEYS))
            }
        }
        d.deserialize_identifier(KeyVisitor)
    }
}

struct GainsVisitor;

impl<'de> Visitor<'de> for GainsVisitor {
    type Value = GainsFile;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a table of gains")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<GainsFile, A::Error> {
        let mut entries: Vec<(Gain, GainValue)> = Vec::new();
        while let Some(GainKey(gain)) = map.next_key()? {
            let value = match gain.def().shape {
                Shape::Scalar => GainValue::Number(map.next_value()?),
                Shape::Switch => GainValue::Switch(map.next_value()?),
                Shape::PerLink | Shape::PerJoint => GainValue::List(map.next_value()?),
            };
            entries.retain(|(g, _)| *g != gain);
            entries.push((gain, value));
        }
        entries.sort_by_key(|(gain, _)| *gain);
        Ok(GainsFile { entries })
    }
}

impl<'de> Deserialize<'de> for GainsFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(GainsVisitor)
    }
}
