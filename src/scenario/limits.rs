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
}

use super::FieldError;

/// The BERT II preset's safety limits (project choices; SPEC gives none): τ within
/// ±40 / ±30 N·m, shoulder −120°…200°, elbow −45°…160°, |q̇| ≤ 360 °/s.
pub const BERT2_LIMITS_DEG: ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) = (
    [40.0, 30.0],
    [-120.0, -45.0],
    [200.0, 160.0],
    [360.0, 360.0],
);

impl<const N: usize> Limits<N> {
    /// The limits of an arm preset by name (`bert2`), if it has `N` joints.
    pub fn preset(name: &str) -> Option<Self> {
        let (tau, lo, hi, qd) = BERT2_LIMITS_DEG;
        match name {
            "bert2" if N == 2 => Some(Limits {
                tau_max_nm: std::array::from_fn(|i| tau[i]),
                q_min_rad: std::array::from_fn(|i| lo[i].to_radians()),
                q_max_rad: std::array::from_fn(|i| hi[i].to_radians()),
                qdot_max_rad_s: std::array::from_fn(|i| qd[i].to_radians()),
            }),
            _ => None,
        }
    }

    /// Checks that every limit is finite, positive and that each joint range is non-empty.
    /// Fields are named as in the file (`limits.tau_max_nm[0]`).
    pub fn validate(&self) -> Result<(), FieldError> {
        for i in 0..N {
            let positive = [
                ("tau_max_nm", self.tau_max_nm[i]),
                ("qdot_max_deg_s", self.qdot_max_rad_s[i]),
            ];
            for (name, v) in positive {
                if !(v.is_finite() && v > 0.0) {
                    return Err(FieldError {
                        field: format!("limits.{name}[{i}]"),
                        message: format!("{v} must be a finite number above 0"),
                    });
                }
            }
            let (lo, hi) = (self.q_min_rad[i], self.q_max_rad[i]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(FieldError {
                    field: format!("limits.q_min_deg[{i}]"),
                    message: format!(
                        "the range [{}, {}] deg must be finite with min below max",
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                });
            }
        }
        Ok(())
    }
}
