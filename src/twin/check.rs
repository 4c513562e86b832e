//! The twin check: a joint whose twin error is large against its tracking error is named,
//! with what to check. The controller hides a configuration error from the tracking (it
//! is robust and adapts), but not from the twin, which integrates the model open loop
//! with the torques really sent: where the arm and the model part, the joint's torque
//! constant, gear ratio or sign is off (or an unmodelled torque acts on it).
//!
//! A joint is named when its twin RMS error is both more than [`RATIO`] times its RMS
//! tracking error and above [`FLOOR_RAD`]. The floor keeps the check quiet where both are
//! tiny; the values and the figures behind them are in the README ("Replay and the
//! twin").

use super::allowance::TwinAllowance;
use crate::metrics::Metrics;
use crate::plant::can::virtual_can::joint_label;

/// How much larger than the tracking error the twin's error must be to name a joint.
pub const RATIO: f64 = 3.0;
/// Twin errors below this are never named (rad; 0.25°).
pub const FLOOR_RAD: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// One joint the model does not predict.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinFinding {
    /// The joint index (from 0).
    pub joint: usize,
    pub twin_rms_rad: f64,
    pub tracking_rms_rad: f64,
    /// "joint 2 (elbow): the model predicts the arm 3.1° RMS off …".
    pub message: String,
}

/// The joints the model does not predict, worst first; empty when no twin ran or all agree.
/// With the disturbance on, `allowance` is what it alone accounts for
/// ([`super::allowance::calibrate`]): a joint must also exceed that to be named.
pub fn findings<const N: usize>(
    metrics: &Metrics,
    allowance: Option<&TwinAllowance>,
) -> Vec<TwinFinding> {
    let Some(twin) = &metrics.twin_rms_rad else {
        return Vec::new();
    };
    let allowed = |joint: usize| {
        allowance
            .and_then(|a| a.allowance_rad.get(joint).copied())
            .unwrap_or(0.0)
    };
    let mut out: Vec<TwinFinding> = twin
        .iter()
        .zip(&metrics.tracking_rms_rad)
        .enumerate()
        .filter(|(joint, (t, e))| **t > FLOOR_RAD && **t > RATIO * **e && **t > allowed(*joint))
        .map(|(joint, (&twin_rms_rad, &tracking_rms_rad))| TwinFinding {
            joint,
            twin_rms_rad,
            tracking_rms_rad,
            message: format!(
                "{}: the model predicts the arm {:.1}° RMS off; check its torque constant, gear ratio and sign (tracking error {}° RMS{})",
                joint_label::<N>(joint),
                twin_rms_rad.to_degrees(),
                crate::numfmt::num(tracking_rms_rad.to_degrees()),
                match allowance {
                    Some(_) => format!(
                        "; the disturbance alone accounts for up to {}°",
                        crate::numfmt::num(allowed(joint).to_degrees())
                    ),
                    None => String::new(),
                }
            ),
        })
        .collect();
    out.sort_by(|a, b| b.twin_rms_rad.total_cmp(&a.twin_rms_rad));
    out
}

/// What to add when joints are named: the joints are coupled, so a mistake on one throws
/// the other's prediction off too, and where one joint alone is named the mistake may still
/// be on the other.
pub fn coupling_note(findings: &[TwinFinding]) -> Option<&'static str> {
    match findings.len() {
        0 => None,
        1 => Some(
            "the joints are coupled: a mistake on the other joint can show here too, and a sign flipped on one joint looks like one flipped on the other (the arm is mirror-symmetric), so check both joints if this one is right",
        ),
        _ => Some(
            "several joints are off: a mistake on one joint also throws the others' predictions off through the coupled dynamics, and a sign flipped on one joint looks exactly like one flipped on the other (the arm is mirror-symmetric), so check each named joint",
        ),
    }
}

/// One line per joint: "joint 1 (shoulder): twin 0.02° RMS, tracking 0.03° RMS".
pub fn summary_lines<const N: usize>(metrics: &Metrics) -> Vec<String> {
    let Some(twin) = &metrics.twin_rms_rad else {
        return Vec::new();
    };
    twin.iter()
        .zip(&metrics.tracking_rms_rad)
        .enumerate()
        .map(|(i, (t, e))| {
            format!(
                "{}: twin {}° RMS, tracking {}° RMS",
                joint_label::<N>(i),
                crate::numfmt::num(t.to_degrees()),
                crate::numfmt::num(e.to_degrees())
            )
        })
        .collect()
}
