//! The stable names of a Rerun recording: timelines, entity paths and series colours.
//!
//! These are a public contract (the README lists them): viewers' saved layouts, notebooks
//! and the round-trip tests address data by these paths. Change them only with a note.

use crate::control::GainId;

/// The duration timeline: run seconds. Within an epoch it is the sample's `t_s`; after a
/// reset (a new epoch) it carries on from where the previous epoch ended.
pub const TIMELINE_T: &str = "t";
/// The wall-clock timestamp timeline: when the recorder received each sample.
pub const TIMELINE_WALL: &str = "wall";

/// Text log of gain changes, state changes, faults and resets.
pub const EVENTS: &str = "events";
/// Static markdown: versions, algorithm, seed, rate, plant and the gains at the start.
pub const SESSION_INFO: &str = "session/info";
/// Static text: the scenario as a preset TOML file (loadable with `--scenario FILE`).
pub const SESSION_SCENARIO: &str = "session/scenario_toml";
/// The epoch number, one row at each epoch's first sample (a reset starts a new epoch).
pub const SESSION_EPOCH: &str = "session/epoch";
/// The scenario in force at each epoch's first sample (TOML text): gains, algorithm,
/// rate and initial state as the backend ran them. Replay starts each epoch from it.
pub const SESSION_EPOCH_SCENARIO: &str = "session/epoch_scenario";
/// The adaptation law from a change on (0 novel, 1 gradient, 2 LS, as
/// `Algorithm::ALL`), one row per change at its sample.
pub const SESSION_ALGORITHM: &str = "session/algorithm";
/// The controller state (filters, W, N, Θ̂, P) before the first sample of a recording
/// that starts mid-epoch, as TOML ([`crate::control::state_to_text`]), at that sample.
pub const SESSION_CONTROLLER_STATE: &str = "session/controller_state";

/// cond(W) = ‖W‖‖W⁻¹‖ (dimensionless).
pub const COND_W: &str = "adapt/cond_w";
/// λmin(W), the smallest eigenvalue of W.
pub const LAMBDA_MIN_W: &str = "adapt/lambda_min_w";
/// Loop period percentiles over the last second (µs): three series, p50, p99 and max.
pub const LOOP_PERIOD_US: &str = "loop/period_us";
/// Missed deadlines since the backend started (count).
pub const LOOP_OVERRUNS: &str = "loop/overruns";
/// Samples the backend had to drop for the recorder (count; zero when it kept up).
pub const LOOP_RECORDER_DROPPED: &str = "loop/recorder_dropped_samples";
/// The measured arm as a 2D line strip base → elbow → wrist (m).
pub const ARM_ACTUAL: &str = "arm/actual";
/// The demanded arm, drawn the same way (m).
pub const ARM_DESIRED: &str = "arm/desired";
/// Static: the arm's reach (a circle about the shoulder) and the base, for scale (m).
pub const ARM_REACH: &str = "arm/reach";

/// Recordings made since format 2 log each per-joint (or per-link) quantity as one entity
/// with a batch of N scalars per row, joint (or link) order, named per series in the
/// viewer: `joint/q` holds q of every joint. Older recordings have one entity per joint
/// ([`v1`]); the reader reads both.
///
/// `joint/q`: measured joint angles (rad).
pub const JOINT_Q: &str = "joint/q";
/// `joint/qd`: demanded joint angles (rad).
pub const JOINT_QD: &str = "joint/qd";
/// `joint/qdot`: measured joint velocities q̇ (rad/s).
pub const JOINT_QDOT: &str = "joint/qdot";
/// `joint/qd_dot`: demanded joint velocities q̇d (rad/s).
pub const JOINT_QD_DOT: &str = "joint/qd_dot";
/// `joint/qd_ddot`: demanded joint accelerations q̈d (rad/s²).
pub const JOINT_QD_DDOT: &str = "joint/qd_ddot";
/// `joint/q_twin`: the sim twin's prediction of the joint angles (rad), beside a CAN plant
/// only (rows only where a twin ran).
pub const JOINT_Q_TWIN: &str = "joint/q_twin";
/// `joint/error`: tracking errors qd − q (rad).
pub const JOINT_ERROR: &str = "joint/error";
/// `joint/tau`: commanded torques after the clamp (N·m).
pub const JOINT_TAU: &str = "joint/tau";
/// `estimate/m_hat`: the estimated link masses (kg).
pub const M_HAT: &str = "estimate/m_hat";
/// `estimate/m_true`: the simulated arm's true link masses (kg), twice per batch.
pub const M_TRUE: &str = "estimate/m_true";
/// `adapt/R`: the sliding adaptation term R, one scalar per element.
pub const ADAPT_R: &str = "adapt/R";
/// `adapt/WthetaN`: WΘ̂ − N, one scalar per element.
pub const ADAPT_WTHETA_N: &str = "adapt/WthetaN";

/// The paths of format 1 (before the multi-series entities): one entity per joint or link.
pub mod v1 {
    /// `joint/<name>/q`: measured joint angle (rad).
    pub fn joint_q(joint: &str) -> String {
        format!("joint/{joint}/q")
    }
    /// `joint/<name>/qd`: demanded joint angle (rad).
    pub fn joint_qd(joint: &str) -> String {
        format!("joint/{joint}/qd")
    }
    /// `joint/<name>/qdot`: measured joint velocity q̇ (rad/s).
    pub fn joint_qdot(joint: &str) -> String {
        format!("joint/{joint}/qdot")
    }
    /// `joint/<name>/qd_dot`: demanded joint velocity q̇d (rad/s).
    pub fn joint_qd_dot(joint: &str) -> String {
        format!("joint/{joint}/qd_dot")
    }
    /// `joint/<name>/qd_ddot`: demanded joint acceleration q̈d (rad/s²).
    pub fn joint_qd_ddot(joint: &str) -> String {
        format!("joint/{joint}/qd_ddot")
    }
    /// `joint/<name>/tau`: commanded torque after the clamp (N·m).
    pub fn joint_tau(joint: &str) -> String {
        format!("joint/{joint}/tau")
    }
    /// `estimate/m_hat/<link>`: the estimated link mass (kg).
    pub fn m_hat(link: &str) -> String {
        format!("estimate/m_hat/{link}")
    }
    /// `estimate/m_true/<link>`: the simulated arm's true link mass (kg).
    pub fn m_true(link: &str) -> String {
        format!("estimate/m_true/{link}")
    }
    /// `adapt/R/<i>`: the sliding adaptation term R, element i (numbered from 1).
    pub fn adapt_r(i: usize) -> String {
        format!("adapt/R/{}", i + 1)
    }
    /// `adapt/WthetaN/<i>`: WΘ̂ − N, element i (numbered from 1).
    pub fn adapt_wtheta_n(i: usize) -> String {
        format!("adapt/WthetaN/{}", i + 1)
    }
}

/// `<path>/mean`: the moving means of a chattering quantity (error, τ, m̂, R, WΘ̂ − N), one
/// scalar per joint or link as in `<path>`, centred, over the recording's mean window (its
/// series names say which), in the quantity's unit.
pub fn mean_of(path: &str) -> String {
    format!("{path}/mean")
}
/// `gains/<key>`: one gain's value over time, a step at each change. The key is the
/// file name of the gain with elements numbered from 1: `gamma1`, `k_ff`, `kr2`, `lambda2`.
pub fn gain(id: GainId) -> String {
    format!("gains/{}", gain_key(id))
}

/// The path segment of a gain entry, its key in the gain table: `gamma1`, `kappa_s`,
/// `kr2`, `lambda1`, `baseline_kr1`, ...
pub fn gain_key(id: GainId) -> String {
    id.key()
}

/// An RGB colour per joint or link index (a qualitative palette that reads on dark and
/// light backgrounds).
pub fn series_colour(i: usize) -> [u8; 3] {
    const PALETTE: [[u8; 3]; 6] = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
    ];
    PALETTE[i % PALETTE.len()]
}

/// A lighter version of [`series_colour`] for demands and true values.
pub fn reference_colour(i: usize) -> [u8; 3] {
    let [r, g, b] = series_colour(i);
    let lighten = |c: u8| (u16::from(c) + (255 - u16::from(c)) / 2) as u8;
    [lighten(r), lighten(g), lighten(b)]
}
