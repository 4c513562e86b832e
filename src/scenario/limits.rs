//! The arm's safety limits (torque clamp, joint range, velocity) and the BERT II preset's.
//!
//! Pure data and its validation. The plant's `Limited` decorator enforces them; the
//! scenario owns them, so they change with it.

/// The safety limits of an arm, per joint (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits<const N: usize> {
    /// |τ| is clamped to this (N·m).
    pub tau_max_nm: [f64; N],
    /// q outside [q_min, q_max] faults (rad).
    pub q_min_rad: [f64; N],
    pub q_max_rad: [f64; N],
    /// |q̇| above this faults (rad/s).
    pub qdot_max_rad_s: [f64; N],
    /// The plausible range of the mass estimates: |m̂ᵢ| beyond this is a divergence fault
    /// with zero torque (kg). The file's `limits.theta_hat_kg`; by default
    /// [`THETA_HAT_FACTOR`] times the arm's masses (BERT II: 23.5 and 30 kg).
    pub theta_hat_max_kg: [f64; N],
    /// When an estimate counts as implausible (below 0 or above a multiple of the mass,
    /// held), and whether that faults: `limits.theta_hat_plausible_multiple`,
    /// `limits.theta_hat_implausible_s`, `limits.theta_hat_implausible_faults`.
    pub estimates: EstimateCheck,
}

/// The default plausible range of the mass estimates, as a multiple of the arm's masses:
/// |m̂ᵢ| ≤ 10·mᵢ. A sound run stays well inside it (the estimates start at 0 and
/// converge to mᵢ; at the Table 2 gains the largest seen in the sweeps and the 8-hour
/// soak is under 1.5·mᵢ), while a diverging estimator passes it within seconds
/// (`adaptune-bench stability`).
pub const THETA_HAT_FACTOR: f64 = 10.0;

use super::FieldError;
use super::plausible::{EstimateCheck, MAX_IMPLAUSIBLE_AFTER_S};
use crate::numfmt::num;

/// The BERT II preset's safety limits (project choices; SPEC gives none): τ within
/// ±40 / ±30 N·m, shoulder −120°…200°, elbow −45°…160°, |q̇| ≤ 360 °/s.
pub const BERT2_LIMITS_DEG: ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) = (
    [40.0, 30.0],
    [-120.0, -45.0],
    [200.0, 160.0],
    [360.0, 360.0],
);

impl<const N: usize> Limits<N> {
    /// The limits of an arm preset by name (`bert2`), if it has `N` joints, with the
    /// estimates' range for the preset's nominal masses (Table 1: 2.35, 3 kg).
    pub fn preset(name: &str) -> Option<Self> {
        let (tau, lo, hi, qd) = BERT2_LIMITS_DEG;
        let nominal = crate::model::bert2().masses_kg;
        match name {
            "bert2" if N == 2 => Some(Limits {
                tau_max_nm: std::array::from_fn(|i| tau[i]),
                q_min_rad: std::array::from_fn(|i| lo[i].to_radians()),
                q_max_rad: std::array::from_fn(|i| hi[i].to_radians()),
                qdot_max_rad_s: std::array::from_fn(|i| qd[i].to_radians()),
                theta_hat_max_kg: std::array::from_fn(|i| THETA_HAT_FACTOR * nominal[i]),
                estimates: EstimateCheck::default(),
            }),
            _ => None,
        }
    }

    /// The default estimate range for an arm with these masses: [`THETA_HAT_FACTOR`]·mᵢ.
    pub fn default_theta_hat_max_kg(masses_kg: &crate::model::VecN<N>) -> [f64; N] {
        std::array::from_fn(|i| THETA_HAT_FACTOR * masses_kg[i])
    }

    /// Checks that every limit is finite, positive and that each joint range is non-empty.
    /// Fields are named as in the file (`limits.tau_max_nm[0]`).
    pub fn validate(&self) -> Result<(), FieldError> {
        for i in 0..N {
            let positive = [
                ("tau_max_nm", self.tau_max_nm[i]),
                ("qdot_max_deg_s", self.qdot_max_rad_s[i].to_degrees()),
                ("theta_hat_kg", self.theta_hat_max_kg[i]),
            ];
            for (name, v) in positive {
                if !(v.is_finite() && v > 0.0) {
                    return Err(FieldError {
                        field: format!("limits.{name}[{i}]"),
                        message: format!("{} must be a finite number above 0", num(v)),
                    });
                }
            }
            let (lo, hi) = (self.q_min_rad[i], self.q_max_rad[i]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(FieldError {
                    field: format!("limits.q_min_deg[{i}]"),
                    message: format!(
                        "the range [{}, {}] deg must be finite with min below max",
                        num(lo.to_degrees()),
                        num(hi.to_degrees())
                    ),
                });
            }
        }
        let e = &self.estimates;
        if !(e.multiple.is_finite() && e.multiple > 1.0 && e.multiple <= THETA_HAT_FACTOR) {
            return Err(FieldError {
                field: "limits.theta_hat_plausible_multiple".into(),
                message: format!(
                    "{} must be above 1 and at most {} (the estimates' fault range, limits.theta_hat_kg, is {} × the masses by default)",
                    num(e.multiple),
                    num(THETA_HAT_FACTOR),
                    num(THETA_HAT_FACTOR)
                ),
            });
        }
        if !(e.after_s.is_finite() && (0.0..=MAX_IMPLAUSIBLE_AFTER_S).contains(&e.after_s)) {
            return Err(FieldError {
                field: "limits.theta_hat_implausible_s".into(),
                message: format!(
                    "{} s must be in [0, {}] s",
                    num(e.after_s),
                    num(MAX_IMPLAUSIBLE_AFTER_S)
                ),
            });
        }
        Ok(())
    }
}
