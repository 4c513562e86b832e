//! The raw, serde-facing shape of a scenario/preset file (degrees at this edge). The
//! `[gains]` table's keys come from the one gain table (`gains_file.rs`); the `[demand]`
//! table is the pure [`DemandSpec`].

pub use super::compensation_file::CompensationFile;
pub use super::effects_file::ArmEffectsFile;
pub use super::gains_file::GainsFile;
use crate::control::Algorithm;
use crate::scenario::plausible::{DEFAULT_IMPLAUSIBLE_AFTER_S, DEFAULT_PLAUSIBLE_MULTIPLE};
use crate::scenario::{DemandSpec, Scenario};
use serde::{Deserialize, Serialize};

fn default_rate_hz() -> f64 {
    1000.0
}
fn default_duration_s() -> f64 {
    60.0
}
/// The disturbance seed when a file gives none: 1, as the shipped scenarios and the docs'
/// schema say (it was 0, which no shipped file uses).
fn default_seed() -> u64 {
    1
}
fn default_true() -> bool {
    true
}
fn default_preset() -> String {
    "bert2".into()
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
    #[serde(default = "default_seed")]
    pub seed: u64,
    #[serde(default)]
    pub arm: ArmFile,
    #[serde(default)]
    pub gains: GainsFile,
    #[serde(default)]
    pub demand: DemandSpec,
    #[serde(default)]
    pub disturbance: DisturbanceFile,
    #[serde(default)]
    pub initial: InitialFile,
    #[serde(default)]
    pub limits: LimitsFile,
    /// `[arm_effects]`: the simulated arm's joint, drive and sensor effects; absent is the
    /// paper's ideal arm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm_effects: Option<ArmEffectsFile>,
    /// `[compensation]`: friction the controller adds to its command; absent is off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compensation: Option<CompensationFile>,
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
    /// The plausible range of the mass estimates, |m̂ᵢ| ≤ this (kg); beyond it the run
    /// faults as diverged. Default: 10 × `arm.masses_kg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_hat_kg: Option<Vec<f64>>,
    /// An estimate above this multiple of its mass (or below 0 kg) is implausible.
    /// Default 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_hat_plausible_multiple: Option<f64>,
    /// ... once it stayed so this long (s); then a warning names the joint. Default 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_hat_implausible_s: Option<f64>,
    /// Whether an implausible estimate faults the run instead of warning. Default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_hat_implausible_faults: Option<bool>,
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
                theta_hat_kg: Some(s.limits.theta_hat_max_kg.to_vec()),
                theta_hat_plausible_multiple: {
                    let m = s.limits.estimates.multiple;
                    (m != DEFAULT_PLAUSIBLE_MULTIPLE).then_some(m)
                },
                theta_hat_implausible_s: {
                    let t = s.limits.estimates.after_s;
                    (t != DEFAULT_IMPLAUSIBLE_AFTER_S).then_some(t)
                },
                theta_hat_implausible_faults: s.limits.estimates.faults.then_some(true),
            },
            arm_effects: ArmEffectsFile::from_effects(&s.effects),
            compensation: CompensationFile::from_compensation(&s.compensation),
            can: None,
        }
    }
}
