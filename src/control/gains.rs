//! The gains of all three laws: the row type of the one gain table, addressing one gain
//! entry ([`GainId`]), range checks and validation against the controller rate, with
//! errors that name the gain by its symbol, its value and its allowed range.

pub use super::gain_table::{GAINS, Gain, Gains};
use crate::numfmt::num;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The largest dt/κ accepted. The filters' forward-Euler step x += (u − x)·dt/κ has its
/// pole at 1 − dt/κ: it is unstable at dt/κ = 2, and alternates in sign (rings every
/// sample) above 1. Requiring dt/κ ≤ 1, i.e. κ ≥ dt, keeps a factor of 2 from the
/// stability limit and a pole in [0, 1) (see `adaptune-bench stability` for the sweep).
pub const MAX_DT_OVER_KAPPA: f64 = 1.0;

/// Which adaptation law runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// The paper's finite-time law with the auxiliary W, N and the sliding term R.
    Novel,
    /// Gradient adaptation Θ̂̇ = Γ φᵀ r (Remark 2, R = 0).
    Gradient,
    /// Least-squares adaptation Θ̂̇ = P φᵀ r, Ṗ = βP − P φᵀ φ P.
    Ls,
}

impl Algorithm {
    pub const ALL: [Algorithm; 3] = [Algorithm::Novel, Algorithm::Gradient, Algorithm::Ls];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Novel => "novel",
            Algorithm::Gradient => "gradient",
            Algorithm::Ls => "ls",
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What values a gain holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    Scalar,
    /// One value per link mass (Γ).
    PerLink,
    /// One value per joint (Λ).
    PerJoint,
    /// On or off, stored as 1 or 0.
    Switch,
}

/// How a slider moves over the gain's span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Lin,
    /// Logarithmic: the gain spans decades.
    Log,
}

/// What a change of the gain does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// It changes only the estimator: a recorded run can be replayed with another value.
    Estimator,
    /// It changes the torque and so the arm's motion: only a closed-loop run shows it.
    Tracking,
}

/// One row of the gain table ([`GAINS`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainDef {
    pub gain: Gain,
    /// The key in a `[gains]` table, which is also the field name in [`Gains`].
    pub key: &'static str,
    /// The symbol for labels and messages, e.g. `κ`, `Kr2`, `γ` (with the element number
    /// appended for vector gains).
    pub symbol: &'static str,
    /// The SI unit, empty when dimensionless or composite.
    pub unit: &'static str,
    pub shape: Shape,
    pub min: f64,
    /// Whether `min` itself is excluded (the gain must be strictly positive).
    pub min_exclusive: bool,
    pub max: f64,
    /// The Table 2 value (or the project's default for what the paper leaves open).
    pub default: f64,
    /// The slider's span: the useful bench range (a typed value may use the full range).
    pub slider_min: f64,
    pub slider_max: f64,
    pub scale: Scale,
    pub role: Role,
    /// The laws whose torque or estimates the gain changes.
    pub laws: &'static [Algorithm],
    /// One line on what it does (the doc comment of its table row).
    pub doc: &'static str,
}

impl GainDef {
    /// Whether `value` is finite and allowed (a switch takes only 0 and 1).
    pub fn contains(&self, value: f64) -> bool {
        if self.shape == Shape::Switch {
            return value == 0.0 || value == 1.0;
        }
        value.is_finite()
            && value <= self.max
            && (value > self.min || (!self.min_exclusive && value == self.min))
    }

    /// The range in interval notation with its unit, e.g. `(0, 10] s`.
    pub fn range_text(&self) -> String {
        if self.shape == Shape::Switch {
            return "0 (off) or 1 (on)".into();
        }
        let open = if self.min_exclusive { '(' } else { '[' };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{open}{}, {}]{unit}", num(self.min), num(self.max))
    }

    /// The doc line without the doc comment's leading space.
    pub fn doc_line(&self) -> &'static str {
        self.doc.trim()
    }

    /// How many entries this gain has on an `n`-joint arm.
    pub fn len(&self, n: usize) -> usize {
        match self.shape {
            Shape::PerLink | Shape::PerJoint => n,
            Shape::Scalar | Shape::Switch => 1,
        }
    }
}

impl Gain {
    /// This gain's row of the table.
    pub fn def(self) -> &'static GainDef {
        &GAINS[self as usize]
    }

    /// The gain whose file key is `key` (`kappa_s`, `gamma`).
    pub fn from_key(key: &str) -> Option<Gain> {
        GAINS.iter().find(|d| d.key == key).map(|d| d.gain)
    }
}

/// One scalar entry of the gains: a scalar gain, a switch, or element `index` of a vector
/// gain (Γ, Λ), counted from 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GainId {
    pub gain: Gain,
    pub index: usize,
}

impl From<Gain> for GainId {
    fn from(gain: Gain) -> Self {
        Self { gain, index: 0 }
    }
}

impl GainId {
    pub const fn new(gain: Gain, index: usize) -> Self {
        Self { gain, index }
    }

    /// Every entry of an `N`-joint arm's gains, in table order.
    pub fn all<const N: usize>() -> Vec<GainId> {
        GAINS
            .iter()
            .flat_map(|d| (0..d.len(N)).map(|i| GainId::new(d.gain, i)))
            .collect()
    }

    pub fn def(self) -> &'static GainDef {
        self.gain.def()
    }

    fn is_vector(self) -> bool {
        matches!(self.def().shape, Shape::PerLink | Shape::PerJoint)
    }

    /// The entry's name on the command line and in recordings: the file key, with the
    /// element number from 1 for a vector gain (`gamma2`, `kappa_s`).
    pub fn key(self) -> String {
        if self.is_vector() {
            format!("{}{}", self.def().key, self.index + 1)
        } else {
            self.def().key.to_string()
        }
    }

    /// The symbol for labels and messages (`γ2`, `κ`).
    pub fn symbol(self) -> String {
        if self.is_vector() {
            format!("{}{}", self.def().symbol, self.index + 1)
        } else {
            self.def().symbol.to_string()
        }
    }

    /// The entry named by [`GainId::key`] on an `N`-joint arm (`gamma2`, `kr2`).
    pub fn parse<const N: usize>(key: &str) -> Option<GainId> {
        GainId::all::<N>().into_iter().find(|id| id.key() == key)
    }

    /// `value` with this gain's unit, e.g. `0.02 s`.
    pub fn value_text(self, value: f64) -> String {
        let def = self.def();
        // A switch reads on/off; any other number is shown as the number it is.
        if def.shape == Shape::Switch && (value == 0.0 || value == 1.0) {
            return if value != 0.0 { "on" } else { "off" }.into();
        }
        if def.unit.is_empty() {
            num(value)
        } else {
            format!("{} {}", num(value), def.unit)
        }
    }
}

impl fmt::Display for GainId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.symbol())
    }
}

/// A gain value that cannot be used, naming the gain, its value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainError {
    #[error("{id} = {} is not a finite number; allowed range {}", num(*value), id.def().range_text())]
    NonFinite { id: GainId, value: f64 },
    #[error("{id} = {} is out of range; allowed range {}", id.value_text(*value), id.def().range_text())]
    OutOfRange { id: GainId, value: f64 },
    #[error("{id}: this arm has {joints} joints, so {} has {joints} entries", id.def().symbol)]
    NoSuchElement { id: GainId, joints: usize },
    #[error("{id} = {} is too {direction} for the {} Hz controller: {reason}", id.value_text(*value), num(*rate_hz))]
    RateLimit {
        id: GainId,
        value: f64,
        rate_hz: f64,
        /// `small` or `large`.
        direction: &'static str,
        reason: String,
    },
}

impl GainError {
    /// The gain entry the error is about.
    pub fn id(&self) -> GainId {
        match self {
            GainError::NonFinite { id, .. }
            | GainError::OutOfRange { id, .. }
            | GainError::NoSuchElement { id, .. }
            | GainError::RateLimit { id, .. } => *id,
        }
    }
}

/// Advice from the paper that a valid set of gains goes against.
#[derive(Debug, Clone, PartialEq)]
pub struct GainWarning {
    pub id: GainId,
    pub message: String,
}

impl fmt::Display for GainWarning {
    /// The message, which names the gain itself ("κ = 0.5 s is not below …").
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Checks one value against its gain's range.
pub fn check_value(id: GainId, value: f64) -> Result<(), GainError> {
    let def = id.def();
    if def.shape != Shape::Switch && !value.is_finite() {
        return Err(GainError::NonFinite { id, value });
    }
    if !def.contains(value) {
        return Err(GainError::OutOfRange { id, value });
    }
    Ok(())
}

impl<const N: usize> Gains<N> {
    /// The value of one entry (a switch reads 0 or 1), or `None` for an index past `N`.
    pub fn get(&self, id: GainId) -> Option<f64> {
        self.raw_get(id)
    }

    /// Sets one entry after checking it against its range; on error nothing changes.
    pub fn set(&mut self, id: GainId, value: f64) -> Result<(), GainError> {
        check_value(id, value)?;
        // A typed "-0" is stored (and logged) as 0.
        let value = if value == 0.0 { 0.0 } else { value };
        if self.raw_set(id, value) {
            Ok(())
        } else {
            Err(GainError::NoSuchElement { id, joints: N })
        }
    }

    /// Every entry with its value, in table order.
    pub fn entries(&self) -> Vec<(GainId, f64)> {
        GainId::all::<N>()
            .into_iter()
            .filter_map(|id| self.get(id).map(|v| (id, v)))
            .collect()
    }

    /// The entries whose values differ from `other`'s: (entry, this value, other value).
    pub fn differing(&self, other: &Self) -> Vec<(GainId, f64, f64)> {
        self.entries()
            .into_iter()
            .zip(other.entries())
            .filter(|((_, a), (_, b))| a != b)
            .map(|((id, a), (_, b))| (id, a, b))
            .collect()
    }

    /// Checks every gain against its range only (not against the rate).
    pub fn check_ranges(&self) -> Result<(), GainError> {
        for (id, value) in self.entries() {
            check_value(id, value)?;
        }
        Ok(())
    }

    /// Checks every gain against its range and against the controller rate's forward-Euler
    /// stability, and returns the paper's advice that these gains go against.
    pub fn validate(&self, rate_hz: f64) -> Result<Vec<GainWarning>, GainError> {
        self.check_ranges()?;
        let dt_secs = 1.0 / rate_hz;
        if dt_secs / self.kappa_s > MAX_DT_OVER_KAPPA {
            return Err(GainError::RateLimit {
                id: Gain::Kappa.into(),
                value: self.kappa_s,
                rate_hz,
                direction: "small",
                reason: format!(
                    "the filters' Euler step needs dt/κ ≤ {} (it is unstable at 2), so κ ≥ {} s; raise κ or the rate",
                    num(MAX_DT_OVER_KAPPA),
                    num(dt_secs / MAX_DT_OVER_KAPPA)
                ),
            });
        }
        if self.k_ff * dt_secs >= 1.0 {
            return Err(GainError::RateLimit {
                id: Gain::KFf.into(),
                value: self.k_ff,
                rate_hz,
                direction: "large",
                reason: format!(
                    "W and N lose positivity unless kFF < 1/dt = {} 1/s; lower kFF or raise the rate",
                    num(rate_hz)
                ),
            });
        }
        Ok(self.warnings())
    }

    /// The paper's tuning advice (section 4.1) that these gains go against.
    pub fn warnings(&self) -> Vec<GainWarning> {
        let mut out = Vec::new();
        let ratio = self.kappa_s * self.k_ff;
        let (kappa, inverse) = (num(self.kappa_s), num(1.0 / self.k_ff));
        if ratio >= 1.0 {
            out.push(GainWarning {
                id: Gain::Kappa.into(),
                message: format!(
                    "κ = {kappa} s is not below 1/kFF = {inverse} s: the filters are slower than W and N learn (paper §4.1)"
                ),
            });
        } else if ratio > 0.1 {
            out.push(GainWarning {
                id: Gain::Kappa.into(),
                message: format!(
                    "κ = {kappa} s is not well below 1/kFF = {inverse} s (paper §4.1 asks for κ ≪ 1/kFF)"
                ),
            });
        }
        out
    }
}

#[cfg(test)]
mod tests;
