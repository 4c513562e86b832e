//! The gains of all three laws, their allowed ranges, and validation with named fields.

use serde::{Deserialize, Serialize};
use std::fmt;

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

/// Every gain of every law, in SI units. `Default` is the paper's Table 2 (SPEC §6–7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<const N: usize> {
    /// Γ = diag(γ): parameter adaptation weights, per link mass.
    pub gamma: [f64; N],
    /// kFF: forgetting factor of W and N (1/s).
    pub k_ff: f64,
    /// κ: time constant of the regressor/torque filters (s).
    pub kappa_s: f64,
    /// ω1: weight of the normalised sliding adaptation term.
    pub omega1: f64,
    /// ω2: weight of the linear sliding adaptation term.
    pub omega2: f64,
    /// Kr1: sliding-mode tracking gain on r/‖r‖ (N·m).
    pub kr1_nm: f64,
    /// Kr2: linear tracking gain on r (N·m·s/rad).
    pub kr2: f64,
    /// Λ = diag(λ): sliding-surface gains, per joint (1/s).
    pub lambda: [f64; N],
    /// k in W(0) = k·I.
    pub w0_k: f64,
    /// LS forgetting β (1/s).
    pub ls_beta: f64,
    /// LS P(0) = P0·I.
    pub ls_p0: f64,
    /// Boundary layer ε of r/‖r‖ (rad/s); 0 is the paper's discontinuous law.
    pub eps_r: f64,
    /// Boundary layer ε of (WΘ̂−N)/‖WΘ̂−N‖; 0 is the paper's discontinuous law.
    pub eps_w: f64,
    /// Whether the gradient and LS baselines also use the Kr1 sliding term (default off).
    pub baseline_kr1: bool,
}

impl<const N: usize> Default for Gains<N> {
    fn default() -> Self {
        Self {
            gamma: [15.0; N],
            k_ff: 0.1,
            kappa_s: 0.02,
            omega1: 40.0,
            omega2: 1.0,
            kr1_nm: 10.0,
            kr2: 5.0,
            lambda: [0.5; N],
            w0_k: 0.01,
            ls_beta: 1.0,
            ls_p0: 15.0,
            eps_r: 0.0,
            eps_w: 0.0,
            baseline_kr1: false,
        }
    }
}

/// One scalar gain, addressable by the GUI, the backend and files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GainId {
    Gamma(usize),
    KFf,
    Kappa,
    Omega1,
    Omega2,
    Kr1,
    Kr2,
    Lambda(usize),
    W0K,
    LsBeta,
    LsP0,
    EpsR,
    EpsW,
}

/// The allowed range and presentation of one gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSpec {
    pub min: f64,
    /// Whether `min` itself is excluded (the gain must be strictly positive).
    pub min_exclusive: bool,
    pub max: f64,
    pub unit: &'static str,
    /// Whether a slider should be log-scaled (the gain spans decades).
    pub log_scale: bool,
    pub doc: &'static str,
}

impl GainSpec {
    const fn new(min: f64, min_exclusive: bool, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_exclusive,
            max,
            unit,
            log_scale: min_exclusive,
            doc: "",
        }
    }
    const fn doc(mut self, doc: &'static str) -> Self {
        self.doc = doc;
        self
    }

    /// Whether `value` is finite and inside the range.
    pub fn contains(&self, value: f64) -> bool {
        value.is_finite()
            && value <= self.max
            && (value > self.min || (!self.min_exclusive && value == self.min))
    }

    /// The range in interval notation, e.g. `(0, 10]`.
    pub fn range_text(&self) -> String {
        let open = if self.min_exclusive { '(' } else { '[' };
        format!("{open}{}, {}]", self.min, self.max)
    }
}

impl GainId {
    /// Every gain of an `N`-joint arm, in display order.
    pub fn all<const N: usize>() -> Vec<GainId> {
        let mut ids: Vec<GainId> = (0..N).map(GainId::Gamma).collect();
        ids.extend([GainId::KFf, GainId::Kappa, GainId::Omega1, GainId::Omega2]);
        ids.extend([GainId::Kr1, GainId::Kr2]);
        ids.extend((0..N).map(GainId::Lambda));
        ids.extend([GainId::W0K, GainId::LsBeta, GainId::LsP0]);
        ids.extend([GainId::EpsR, GainId::EpsW]);
        ids
    }

    /// The field name used in files, errors and events, e.g. `gamma[1]` or `kappa_s`.
    pub fn name(self) -> String {
        match self {
            GainId::Gamma(i) => format!("gamma[{i}]"),
            GainId::Lambda(i) => format!("lambda[{i}]"),
            other => other.base_name().to_string(),
        }
    }

    /// The name without an element index, as the key in a TOML `[gains]` table.
    pub fn base_name(self) -> &'static str {
        match self {
            GainId::Gamma(_) => "gamma",
            GainId::KFf => "k_ff",
            GainId::Kappa => "kappa_s",
            GainId::Omega1 => "omega1",
            GainId::Omega2 => "omega2",
            GainId::Kr1 => "kr1",
            GainId::Kr2 => "kr2",
            GainId::Lambda(_) => "lambda",
            GainId::W0K => "w0_k",
            GainId::LsBeta => "ls_beta",
            GainId::LsP0 => "ls_p0",
            GainId::EpsR => "eps_r",
            GainId::EpsW => "eps_w",
        }
    }

    /// The short symbol for labels, e.g. `γ1`, `κ`, `Kr2`.
    pub fn symbol(self) -> String {
        match self {
            GainId::Gamma(i) => format!("γ{}", i + 1),
            GainId::KFf => "kFF".into(),
            GainId::Kappa => "κ".into(),
            GainId::Omega1 => "ω1".into(),
            GainId::Omega2 => "ω2".into(),
            GainId::Kr1 => "Kr1".into(),
            GainId::Kr2 => "Kr2".into(),
            GainId::Lambda(i) => format!("λ{}", i + 1),
            GainId::W0K => "k (W0)".into(),
            GainId::LsBeta => "LS β".into(),
            GainId::LsP0 => "LS P0".into(),
            GainId::EpsR => "ε r".into(),
            GainId::EpsW => "ε WΘ−N".into(),
        }
    }

    /// The allowed range, unit and scale of this gain.
    pub fn spec(self) -> GainSpec {
        match self {
            GainId::Gamma(_) => {
                GainSpec::new(0.0, true, 1e4, "").doc("parameter adaptation weight")
            }
            GainId::KFf => GainSpec::new(0.0, true, 100.0, "1/s").doc("forgetting factor of W, N"),
            GainId::Kappa => GainSpec::new(0.0, true, 10.0, "s").doc("filter time constant"),
            GainId::Omega1 => {
                GainSpec::new(0.0, false, 1e4, "").doc("normalised sliding adaptation weight")
            }
            GainId::Omega2 => {
                GainSpec::new(0.0, false, 1e4, "").doc("linear sliding adaptation weight")
            }
            GainId::Kr1 => GainSpec::new(0.0, false, 1e3, "N·m").doc("sliding-mode tracking gain"),
            GainId::Kr2 => GainSpec::new(0.0, false, 1e4, "N·m·s/rad").doc("linear tracking gain"),
            GainId::Lambda(_) => GainSpec::new(0.0, true, 1e3, "1/s").doc("sliding-surface gain"),
            GainId::W0K => GainSpec::new(0.0, true, 1e3, "").doc("W(0) = k·I"),
            GainId::LsBeta => GainSpec::new(0.0, false, 100.0, "1/s").doc("LS forgetting"),
            GainId::LsP0 => GainSpec::new(0.0, true, 1e6, "").doc("LS P(0) = P0·I"),
            GainId::EpsR => {
                GainSpec::new(0.0, false, 100.0, "rad/s").doc("boundary layer of r/‖r‖ (0 = paper)")
            }
            GainId::EpsW => {
                GainSpec::new(0.0, false, 1e4, "").doc("boundary layer of (WΘ̂−N)/‖·‖ (0 = paper)")
            }
        }
    }
}

/// A gain that cannot be used, naming the field and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainError {
    #[error("{field} = {value} is not a finite number; allowed range {range}")]
    NonFinite {
        field: String,
        value: f64,
        range: String,
    },
    #[error("{field} = {value} is out of range; allowed range {range}{unit}")]
    OutOfRange {
        field: String,
        value: f64,
        range: String,
        unit: String,
    },
    #[error("{field}: this arm has {joints} joints, so the index must be below {joints}")]
    NoSuchElement { field: String, joints: usize },
    #[error("{field} = {value} is too small for the {rate_hz} Hz controller: {reason}")]
    TooFastForRate {
        field: String,
        value: f64,
        rate_hz: f64,
        reason: String,
    },
}

/// Advice from the paper that a valid set of gains goes against.
#[derive(Debug, Clone, PartialEq)]
pub struct GainWarning {
    pub field: String,
    pub message: String,
}

impl fmt::Display for GainWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl<const N: usize> Gains<N> {
    /// The value of one gain, or `None` for an element index past `N`.
    pub fn get(&self, id: GainId) -> Option<f64> {
        Some(match id {
            GainId::Gamma(i) => *self.gamma.get(i)?,
            GainId::KFf => self.k_ff,
            GainId::Kappa => self.kappa_s,
            GainId::Omega1 => self.omega1,
            GainId::Omega2 => self.omega2,
            GainId::Kr1 => self.kr1_nm,
            GainId::Kr2 => self.kr2,
            GainId::Lambda(i) => *self.lambda.get(i)?,
            GainId::W0K => self.w0_k,
            GainId::LsBeta => self.ls_beta,
            GainId::LsP0 => self.ls_p0,
            GainId::EpsR => self.eps_r,
            GainId::EpsW => self.eps_w,
        })
    }

    /// Sets one gain after checking it against its range; on error nothing changes.
    pub fn set(&mut self, id: GainId, value: f64) -> Result<(), GainError> {
        check_value(id, value)?;
        let slot = match id {
            GainId::Gamma(i) => self.gamma.get_mut(i),
            GainId::KFf => Some(&mut self.k_ff),
            GainId::Kappa => Some(&mut self.kappa_s),
            GainId::Omega1 => Some(&mut self.omega1),
            GainId::Omega2 => Some(&mut self.omega2),
            GainId::Kr1 => Some(&mut self.kr1_nm),
            GainId::Kr2 => Some(&mut self.kr2),
            GainId::Lambda(i) => self.lambda.get_mut(i),
            GainId::W0K => Some(&mut self.w0_k),
            GainId::LsBeta => Some(&mut self.ls_beta),
            GainId::LsP0 => Some(&mut self.ls_p0),
            GainId::EpsR => Some(&mut self.eps_r),
            GainId::EpsW => Some(&mut self.eps_w),
        };
        let slot = slot.ok_or(GainError::NoSuchElement {
            field: id.name(),
            joints: N,
        })?;
        *slot = value;
        Ok(())
    }

    /// Checks every gain against its range and against the controller rate's forward-Euler
    /// stability, and returns the paper's advice that these gains go against.
    pub fn validate(&self, rate_hz: f64) -> Result<Vec<GainWarning>, GainError> {
        for id in GainId::all::<N>() {
            let value = self.get(id).ok_or(GainError::NoSuchElement {
                field: id.name(),
                joints: N,
            })?;
            check_value(id, value)?;
        }
        let dt_secs = 1.0 / rate_hz;
        if self.kappa_s < dt_secs / 2.0 {
            return Err(GainError::TooFastForRate {
                field: "kappa_s".into(),
                value: self.kappa_s,
                rate_hz,
                reason: format!(
                    "the filter's Euler step is unstable below dt/2 = {} s; raise kappa_s or the rate",
                    dt_secs / 2.0
                ),
            });
        }
        if self.k_ff * dt_secs >= 1.0 {
            return Err(GainError::TooFastForRate {
                field: "k_ff".into(),
                value: self.k_ff,
                rate_hz,
                reason: format!(
                    "W and N lose positivity unless k_ff < 1/dt = {rate_hz} 1/s; lower k_ff or raise the rate"
                ),
            });
        }
        Ok(self.warnings())
    }

    /// The paper's tuning advice (section 4.1) that these gains go against.
    pub fn warnings(&self) -> Vec<GainWarning> {
        let mut out = Vec::new();
        let ratio = self.kappa_s * self.k_ff;
        if ratio >= 1.0 {
            out.push(GainWarning {
                field: "kappa_s".into(),
                message: format!(
                    "κ = {} s is not below 1/kFF = {} s: the filters are slower than W and N learn (paper §4.1)",
                    self.kappa_s,
                    1.0 / self.k_ff
                ),
            });
        } else if ratio > 0.1 {
            out.push(GainWarning {
                field: "kappa_s".into(),
                message: format!(
                    "κ = {} s is not well below 1/kFF = {} s (paper §4.1 asks for κ ≪ 1/kFF)",
                    self.kappa_s,
                    1.0 / self.k_ff
                ),
            });
        }
        out
    }
}

fn check_value(id: GainId, value: f64) -> Result<(), GainError> {
    let spec = id.spec();
    if !value.is_finite() {
        return Err(GainError::NonFinite {
            field: id.name(),
            value,
            range: spec.range_text(),
        });
    }
    if !spec.contains(value) {
        let unit = if spec.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", spec.unit)
        };
        return Err(GainError::OutOfRange {
            field: id.name(),
            value,
            range: spec.range_text(),
            unit,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_defaults_are_valid_without_warnings() {
        let g = Gains::<2>::default();
        assert_eq!(g.validate(1000.0), Ok(vec![]));
        assert_eq!(g.get(GainId::Kr2), Some(5.0));
        assert_eq!(g.get(GainId::Gamma(1)), Some(15.0));
    }

    #[test]
    fn nan_and_negative_gains_name_the_field_and_range() {
        let mut g = Gains::<2>::default();
        let err = g.set(GainId::Kappa, f64::NAN).unwrap_err();
        assert!(err.to_string().contains("kappa_s"), "{err}");
        assert!(err.to_string().contains("(0, 10]"), "{err}");
        let err = g.set(GainId::Kappa, -0.1).unwrap_err();
        assert!(matches!(err, GainError::OutOfRange { .. }), "{err}");
        assert_eq!(g.kappa_s, 0.02, "a rejected set changes nothing");
        let err = g.set(GainId::Kappa, 0.0).unwrap_err();
        assert!(err.to_string().contains("kappa_s = 0"), "{err}");
        let err = g.set(GainId::Gamma(2), 1.0).unwrap_err();
        assert!(err.to_string().contains("gamma[2]"), "{err}");
    }

    #[test]
    fn kappa_not_below_one_over_kff_warns() {
        let g = Gains::<2> {
            kappa_s: 5.0,
            k_ff: 0.5,
            ..Default::default()
        };
        let w = g.validate(1000.0).expect("valid but unwise");
        assert_eq!(w.len(), 1);
        assert!(w[0].message.contains("not below 1/kFF"), "{}", w[0]);
    }

    #[test]
    fn kappa_below_half_dt_is_rejected_for_the_rate() {
        let g = Gains::<2> {
            kappa_s: 0.0004,
            ..Default::default()
        };
        assert!(g.validate(10_000.0).is_ok());
        let err = g.validate(1000.0).unwrap_err();
        assert!(matches!(err, GainError::TooFastForRate { .. }), "{err}");
    }
}
