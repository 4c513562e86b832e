//! The raw, serde-facing shape of a scenario/preset file (degrees at this edge).

use crate::control::{Algorithm, Gains};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};

fn default_rate_hz() -> f64 {
    1000.0
}
fn default_duration_s() -> f64 {
    60.0
}
fn default_true() -> bool {
    true
}
fn default_preset() -> String {
    "bert2".into()
}
fn default_step_period_s() -> f64 {
    10.0
}
fn default_wn_rad_s() -> f64 {
    2.0
}

/// A whole scenario or preset file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    #[serde(default)]
    pub name: String,
    /// The paper table this reproduces (3, 4 or 5); the CLI then prints it alongside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_table: Option<u8>,
    #[serde(default = "default_algorithm")]
    pub algorithm: Algorithm,
    #[serde(default = "default_rate_hz")]
    pub rate_hz: f64,
    #[serde(default = "default_duration_s")]
    pub duration_s: f64,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub arm: ArmFile,
    #[serde(default)]
    pub gains: GainsFile,
    #[serde(default)]
    pub demand: DemandFile,
    #[serde(default)]
    pub disturbance: DisturbanceFile,
    #[serde(default)]
    pub initial: InitialFile,
    #[serde(default)]
    pub limits: LimitsFile,
    /// `[can]`: the CANopen bus and drives of the real arm (see the README's CAN section).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub can: Option<crate::plant::can::CanFile>,
}

fn default_algorithm() -> Algorithm {
    Algorithm::Novel
}

/// `[arm]`: which arm preset, optionally with other true masses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmFile {
    #[serde(default = "default_preset")]
    pub preset: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masses_kg: Option<Vec<f64>>,
}

impl Default for ArmFile {
    fn default() -> Self {
        Self {
            preset: default_preset(),
            masses_kg: None,
        }
    }
}

/// `[gains]`: any subset; missing gains take the Table 2 defaults.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsFile {
    pub gamma: Option<Vec<f64>>,
    pub k_ff: Option<f64>,
    pub kappa_s: Option<f64>,
    pub omega1: Option<f64>,
    pub omega2: Option<f64>,
    pub kr1: Option<f64>,
    pub kr2: Option<f64>,
    pub lambda: Option<Vec<f64>>,
    pub w0_k: Option<f64>,
    pub ls_beta: Option<f64>,
    pub ls_p0: Option<f64>,
    pub eps_r: Option<f64>,
    pub eps_w: Option<f64>,
    pub baseline_kr1: Option<bool>,
}

impl GainsFile {
    pub fn from_gains<const N: usize>(g: &Gains<N>) -> Self {
        Self {
            gamma: Some(g.gamma.to_vec()),
            k_ff: Some(g.k_ff),
            kappa_s: Some(g.kappa_s),
            omega1: Some(g.omega1),
            omega2: Some(g.omega2),
            kr1: Some(g.kr1_nm),
            kr2: Some(g.kr2),
            lambda: Some(g.lambda.to_vec()),
            w0_k: Some(g.w0_k),
            ls_beta: Some(g.ls_beta),
            ls_p0: Some(g.ls_p0),
            eps_r: Some(g.eps_r),
            eps_w: Some(g.eps_w),
            baseline_kr1: Some(g.baseline_kr1),
        }
    }
}

/// `[demand]`, picked by `type`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum DemandFile {
    /// The paper's SR sines (64).
    #[default]
    Sr,
    /// Filtered steps; with no `levels_deg`, the project's Table 5 levels.
    Steps {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        levels_deg: Option<Vec<Vec<f64>>>,
        #[serde(default = "default_step_period_s")]
        step_period_s: f64,
        #[serde(default = "default_wn_rad_s")]
        wn_rad_s: f64,
    },
    /// Plain sines per joint.
    Sines { joints: Vec<SineJointFile> },
    /// Hold fixed positions.
    Hold { q_deg: Vec<f64> },
}

/// One joint of a `sines` demand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineJointFile {
    #[serde(default)]
    pub offset_deg: f64,
    #[serde(default)]
    pub terms: Vec<SineTermFile>,
}

/// One term `amplitude_deg · sin(omega_rad_s · t + phase_rad)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineTermFile {
    pub amplitude_deg: f64,
    pub omega_rad_s: f64,
    #[serde(default)]
    pub phase_rad: f64,
}

/// `[disturbance]`: band-limited white noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceFile {
    #[serde(default = "default_true")]
    pub enabled: bool,
    #[serde(default = "default_power")]
    pub power: f64,
    #[serde(default = "default_sample_time_s")]
    pub sample_time_s: f64,
}

fn default_power() -> f64 {
    0.1
}
fn default_sample_time_s() -> f64 {
    0.02
}

impl Default for DisturbanceFile {
    fn default() -> Self {
        Self {
            enabled: true,
            power: default_power(),
            sample_time_s: default_sample_time_s(),
        }
    }
}

/// `[initial]`: where the run starts; missing entries start on the demand, at rest, Θ̂ = 0.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_deg: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qdot_deg_s: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_hat_kg: Option<Vec<f64>>,
}

/// `[limits]`: the safety limits per joint; missing entries take the arm preset's.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsFile {
    pub tau_max_nm: Option<Vec<f64>>,
    pub q_min_deg: Option<Vec<f64>>,
    pub q_max_deg: Option<Vec<f64>>,
    pub qdot_max_deg_s: Option<Vec<f64>>,
}

impl ScenarioFile {
    /// The file form of a typed scenario (every gain written out).
    pub fn from_scenario<const N: usize>(s: &Scenario<N>) -> Self {
        let deg = |v: &crate::model::VecN<N>| v.iter().map(|x| x.to_degrees()).collect();
        Self {
            name: s.name.clone(),
            paper_table: s.paper_table,
            algorithm: s.algorithm,
            rate_hz: s.rate_hz,
            duration_s: s.duration_s,
            seed: s.seed,
            arm: ArmFile {
                preset: s.arm_preset.clone(),
                masses_kg: Some(s.arm.masses_kg.iter().copied().collect()),
            },
            gains: GainsFile::from_gains(&s.gains),
            demand: s.demand_spec.clone(),
            disturbance: DisturbanceFile {
                enabled: s.disturbance.enabled,
                power: s.disturbance.power,
                sample_time_s: s.disturbance.sample_time_s,
            },
            initial: InitialFile {
                q_deg: s.initial.q_rad.as_ref().map(deg),
                qdot_deg_s: Some(deg(&s.initial.qdot_rad_s)),
                theta_hat_kg: Some(s.initial.theta_hat_kg.iter().copied().collect()),
            },
            limits: LimitsFile {
                tau_max_nm: Some(s.limits.tau_max_nm.to_vec()),
                q_min_deg: Some(s.limits.q_min_rad.iter().map(|x| x.to_degrees()).collect()),
                q_max_deg: Some(s.limits.q_max_rad.iter().map(|x| x.to_degrees()).collect()),
                qdot_max_deg_s: Some(
                    s.limits
                        .qdot_max_rad_s
                        .iter()
                        .map(|x| x.to_degrees())
                        .collect(),
                ),
            },
            can: None,
        }
    }
}
