//! The arm the live run is simulated on when it is not the preset's: "Use this arm" puts
//! an identified arm here ([`Session::use_arm`]). On the simulated arm it becomes the
//! scenario's arm (masses, friction, reflected inertia, torque scale, delay) through one
//! `SetScenario`, so the run restarts on it and every later Start, Reset, sweep and tune
//! runs on it; beside a CAN plant only the sim twin takes it (`SetTwinModel`, the run goes
//! on) and sweeps and tunes run on it ([`Session::model_scenario`]), and the twin's RMS
//! error before and after the change is kept for the window to show side by side.
//! "Use nominal" puts the arm back as it was; a preset or any scenario that replaces the
//! arm ends the override.

use super::Session;
use crate::backend::Command;
use crate::config::arm_file::{ArmFileDoc, describe_masses, with_arm};
use crate::model::{ArmModel, JointModel};
use crate::sample::Sample;
use crate::scenario::{DriveEffects, Scenario};
use crate::twin::TwinModel;

/// What an arm override acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmTarget {
    /// The simulated arm (the scenario's arm).
    Sim,
    /// The sim twin beside a CAN plant.
    Twin,
}

/// The parts of a scenario that make its arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmParts {
    pub preset: String,
    pub arm: ArmModel<2>,
    pub joints: JointModel<2>,
    pub drive: DriveEffects<2>,
}

impl ArmParts {
    pub fn of(s: &Scenario<2>) -> Self {
        Self {
            preset: s.arm_preset.clone(),
            arm: s.arm,
            joints: s.effects.joints,
            drive: s.effects.drive,
        }
    }

    /// `s` with these parts in place of its own.
    pub fn put(&self, s: &Scenario<2>) -> Scenario<2> {
        let mut out = s.clone();
        out.arm_preset = self.preset.clone();
        out.arm = self.arm;
        out.effects.joints = self.joints;
        out.effects.drive = self.drive;
        out
    }
}

/// The sim twin's RMS error per joint (rad) before the change, and since.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TwinCompare {
    pub before_rms_rad: Option<[f64; 2]>,
    /// The first sample of the new model (epoch, k), once the backend confirmed it.
    from: Option<(u32, u64)>,
    sum_sq: [f64; 2],
    samples: u64,
}

impl TwinCompare {
    /// The RMS since the change, once a sample of the new model arrived.
    pub fn after_rms_rad(&self) -> Option<[f64; 2]> {
        let n = self.samples as f64;
        (self.samples > 0).then(|| self.sum_sq.map(|s| (s / n).sqrt()))
    }

    pub fn after_samples(&self) -> u64 {
        self.samples
    }

    pub(super) fn confirmed(&mut self, epoch: u32, k: u64) {
        self.from = Some((epoch, k));
    }

    pub(super) fn push(&mut self, epoch: u32, s: &Sample<2>) {
        let Some((e0, k0)) = self.from else { return };
        if epoch < e0 || (epoch == e0 && s.k < k0) {
            return;
        }
        if let Some(e) = s.twin_error_rad() {
            for (acc, x) in self.sum_sq.iter_mut().zip(e.iter()) {
                *acc += x * x;
            }
            self.samples += 1;
        }
    }
}

/// An arm in force in place of the preset's.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmOverride {
    /// Where it came from: "identified from run.rrd".
    pub label: String,
    pub target: ArmTarget,
    /// The arm put in.
    pub parts: ArmParts,
    /// The arm it replaced, for "use nominal".
    pub before: ArmParts,
    /// Beside a CAN plant: the twin's figures before and after.
    pub twin: Option<TwinCompare>,
}

impl Session {
    /// Puts the arm of `doc` in force: the simulated arm's (the run restarts on it), or
    /// with `twin` the sim twin's beside the CAN plant. One event-log entry says so.
    /// The error names what in `doc` is out of range; nothing changes then.
    pub fn use_arm(&mut self, doc: &ArmFileDoc, label: &str, twin: bool) -> Result<(), String> {
        let base = match &self.arm_override {
            Some(o) => o.before.put(&self.scenario),
            None => self.scenario.clone(),
        };
        let before = ArmParts::of(&base);
        let scenario = with_arm(&base, doc, label).map_err(|e| e.to_string())?;
        let parts = ArmParts::of(&scenario);
        let what = format!(
            "{label}: {}, torque scale {}, {}, {}, delay {} period(s)",
            describe_masses(&parts.arm),
            crate::numfmt::num(parts.drive.torque_scale[0]),
            crate::numfmt::num(parts.drive.torque_scale[1]),
            friction_words(&parts.joints),
            parts.drive.delay_periods
        );
        let compare = if twin {
            let model = TwinModel::of_scenario(&scenario);
            if !self.command(Command::SetTwinModel(Box::new(model)), "set twin model") {
                return Err("the backend did not take the twin's new model".into());
            }
            let before_rms_rad = self.metrics.finish().twin_rms_rad.map(|v| [v[0], v[1]]);
            self.log_event(format!("twin arm: {what}"));
            Some(TwinCompare {
                before_rms_rad,
                ..TwinCompare::default()
            })
        } else {
            self.request_scenario(scenario)?;
            self.log_event(format!("arm: {what}"));
            None
        };
        self.arm_override = Some(ArmOverride {
            label: label.to_string(),
            target: if twin {
                ArmTarget::Twin
            } else {
                ArmTarget::Sim
            },
            parts,
            before,
            twin: compare,
        });
        Ok(())
    }

    /// Back to the arm the override replaced (the preset's), as one event-log entry.
    pub fn use_nominal_arm(&mut self) -> Result<(), String> {
        let Some(o) = self.arm_override.take() else {
            return Ok(());
        };
        let text = format!("arm: back to the preset's ({})", o.before.preset);
        match o.target {
            ArmTarget::Sim => {
                if let Err(e) = self.request_scenario(o.before.put(&self.scenario)) {
                    self.arm_override = Some(o);
                    return Err(e);
                }
            }
            ArmTarget::Twin => {
                let model = TwinModel::nominal(self.scenario.arm);
                if !self.command(Command::SetTwinModel(Box::new(model)), "set twin model") {
                    self.arm_override = Some(o);
                    return Err("the backend did not take the twin's model".into());
                }
            }
        }
        self.log_event(text);
        Ok(())
    }

    /// The scenario a sweep or a tune simulates: the live one, with the arm of an
    /// override beside a CAN plant (on the simulated arm the scenario already holds it).
    pub fn model_scenario(&self) -> Scenario<2> {
        match &self.arm_override {
            Some(o) if o.target == ArmTarget::Twin => o.parts.put(&self.scenario),
            _ => self.scenario.clone(),
        }
    }

    /// A new scenario arrived (or one was refused): an override of the simulated arm ends when the scenario no
    /// longer holds its arm (a preset was loaded), and the twin's when the twin was
    /// rebuilt on the scenario's arm.
    pub(super) fn arm_scenario_changed(&mut self) {
        let ends = match &self.arm_override {
            Some(o) if o.target == ArmTarget::Sim => ArmParts::of(&self.scenario) != o.parts,
            Some(_) => true,
            None => false,
        };
        if ends && let Some(o) = self.arm_override.take() {
            self.log_event(format!("arm: {} no longer in force", o.label));
        }
    }
}

/// "friction 0.5, 0.3 N·m·s/rad and 0.4, 0.3 N·m".
fn friction_words(j: &JointModel<2>) -> String {
    let f = &j.friction;
    let num = crate::numfmt::num;
    format!(
        "friction {}, {} N·m·s/rad and {}, {} N·m",
        num(f[0].viscous_nm_s_per_rad),
        num(f[1].viscous_nm_s_per_rad),
        num(f[0].coulomb_nm),
        num(f[1].coulomb_nm)
    )
}
