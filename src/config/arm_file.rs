//! Arm files (`adaptune identify --out arm.toml`, read by `--arm FILE`): an `[arm]` table
//! (the preset and its masses) and an `[arm_effects]` table (friction, reflected inertia,
//! torque scale, delay), with a header naming the session they were identified from. One
//! reader, [`apply_arm_file`], puts a file's arm into a scenario for every command.

use super::file::{ArmEffectsFile, ArmFile, ScenarioFile};
use super::{ConfigError, read_scenario_text};
use crate::model::{ArmModel, JointModel};
use crate::numfmt::num;
use crate::scenario::{DriveEffects, Scenario};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The first line of an arm file `adaptune identify` writes (by which a later run knows it
/// may replace it).
pub const ARM_FILE_HEADER: &str = "# An arm identified by adaptune identify";

/// An arm file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmFileDoc {
    pub arm: ArmFile,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm_effects: Option<ArmEffectsFile>,
}

/// The arm file of an arm: its `[arm]` (the preset and masses) and `[arm_effects]`
/// (friction, reflected inertia, torque scale, delay).
pub fn arm_file_doc(
    preset: &str,
    arm: &ArmModel<2>,
    joints: &JointModel<2>,
    drive: &DriveEffects<2>,
) -> ArmFileDoc {
    let f = &joints.friction;
    ArmFileDoc {
        arm: ArmFile {
            preset: preset.into(),
            masses_kg: Some(arm.masses_kg.iter().copied().collect()),
        },
        arm_effects: Some(ArmEffectsFile {
            viscous_nm_s_per_rad: Some(f.iter().map(|j| j.viscous_nm_s_per_rad).collect()),
            coulomb_nm: Some(f.iter().map(|j| j.coulomb_nm).collect()),
            coulomb_smoothing_rad_s: Some(f[0].smoothing_rad_s),
            rotor_inertia_kg_m2: Some(joints.rotor_inertia_kg_m2.to_vec()),
            torque_scale: Some(drive.torque_scale.to_vec()),
            delay_periods: Some(drive.delay_periods as u64),
            ..ArmEffectsFile::default()
        }),
    }
}

/// The text of an arm file: the header, `comments` (one `#` line each), then the arm.
pub fn arm_file_text(
    comments: &[String],
    preset: &str,
    arm: &ArmModel<2>,
    joints: &JointModel<2>,
    drive: &DriveEffects<2>,
) -> String {
    let doc = arm_file_doc(preset, arm, joints, drive);
    let mut text = format!("{ARM_FILE_HEADER}\n");
    for c in comments {
        for line in c.lines() {
            text.push_str("# ");
            text.push_str(line);
            text.push('\n');
        }
    }
    text.push('\n');
    text.push_str(
        &toml::to_string_pretty(&doc).unwrap_or_else(|e| format!("# cannot serialise: {e}\n")),
    );
    text
}

/// Puts the arm of the arm file at `path` into `scenario`: its `[arm]` replaces the
/// scenario's, and each key of its `[arm_effects]` replaces the scenario's (keys it does
/// not give, such as the encoder's, stay). The result is validated as a scenario, so a
/// bad value is refused naming the key and its range, and the scenario is unchanged.
pub fn apply_arm_file(scenario: &mut Scenario<2>, path: &Path) -> Result<(), ConfigError> {
    let text = read_scenario_text(path)?;
    let origin = path.display().to_string();
    let de =
        toml::Deserializer::parse(&text).map_err(|e| super::parse_error(&text, &origin, "", e))?;
    let doc: ArmFileDoc = serde_path_to_error::deserialize(de).map_err(|e| {
        let p = e.path().to_string();
        super::parse_error(
            &text,
            &origin,
            if p == "." { "" } else { &p },
            e.into_inner(),
        )
    })?;
    *scenario = with_arm(scenario, &doc, &origin)?;
    Ok(())
}

/// `scenario` with the arm of `doc`, validated.
pub fn with_arm(
    scenario: &Scenario<2>,
    doc: &ArmFileDoc,
    origin: &str,
) -> Result<Scenario<2>, ConfigError> {
    let mut file = ScenarioFile::from_scenario(scenario);
    file.arm = doc.arm.clone();
    if let Some(new) = &doc.arm_effects {
        let mut e = file.arm_effects.take().unwrap_or_default();
        macro_rules! take {
            ($($k:ident),*) => { $( if new.$k.is_some() { e.$k = new.$k.clone(); } )* };
        }
        take!(
            viscous_nm_s_per_rad,
            coulomb_nm,
            coulomb_smoothing_rad_s,
            stribeck_breakaway_nm,
            stribeck_velocity_rad_s,
            rotor_inertia_kg_m2,
            torque_scale,
            torque_quantum_nm,
            current_lag_s,
            delay_periods,
            counts_per_rev,
            velocity_cutoff_hz,
            noise_q_rad,
            noise_qdot_rad_s,
            noise_seed
        );
        file.arm_effects = Some(e);
    }
    let mut out = file.validate(origin)?;
    // The scenario's own name and paper table stay: only the arm changed.
    out.name = scenario.name.clone();
    Ok(out)
}

/// A one-line description of an arm for reports: `masses 2.82, 3.6 kg`.
pub fn describe_masses(arm: &ArmModel<2>) -> String {
    format!(
        "masses {}, {} kg",
        num(arm.masses_kg[0]),
        num(arm.masses_kg[1])
    )
}
