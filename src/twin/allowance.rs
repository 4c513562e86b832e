//! The twin's allowance for the scenario's disturbance. The twin integrates the model with
//! the torques really applied but cannot know the disturbance torque, so with the
//! disturbance on even a perfectly set arm parts from its twin (Table 2's preset: 8–10° on
//! the shoulder over a 0.5 s horizon). A joint is then named only when its twin error is
//! also above what the disturbance alone gives.
//!
//! What the disturbance alone gives is measured, not guessed: [`calibrate`] runs the
//! scenario [`CALIBRATION_RUNS`] times on the simulated arm (the scenario's model, gains,
//! demand, duration and disturbance power, with seeds no run uses), with the same twin
//! beside it, and takes per joint the mean twin RMS error plus [`SIGMAS`] standard
//! deviations over those runs. A clean run on the real or virtual arm then lands inside
//! the allowance, while a torque scale of 0.7 or a sign flip lands well beyond it (see
//! `tests/twin_disturbance.rs`). Run once before a run, never in the control loop.

use super::{BUS_DELAY_PERIODS, Twin, TwinSettings};
use crate::engine::{DirectError, run_direct};
use crate::model::VecN;
use crate::scenario::Scenario;
use serde::Serialize;
use std::ops::ControlFlow;

/// How many simulated runs the allowance is measured over.
pub const CALIBRATION_RUNS: u64 = 16;
/// The first of their seeds (then +1 each): far from the seeds a user picks.
pub const CALIBRATION_SEED0: u64 = 1_000_001;
/// The allowance is the mean plus this many standard deviations of the runs' twin errors.
pub const SIGMAS: f64 = 4.0;

/// The twin error the disturbance alone accounts for, per joint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TwinAllowance {
    /// Mean + [`SIGMAS`] σ of the simulated runs' twin RMS errors (rad).
    pub allowance_rad: Vec<f64>,
    /// Their mean and standard deviation (rad).
    pub mean_rad: Vec<f64>,
    pub sd_rad: Vec<f64>,
    /// How many runs, and how long each was (s).
    pub runs: u64,
    pub duration_s: f64,
}

impl TwinAllowance {
    /// "the disturbance alone accounts for up to 13.1° and 26.2° RMS (16 simulated runs
    /// of 10 s)".
    pub fn describe(&self) -> String {
        let deg: Vec<String> = self
            .allowance_rad
            .iter()
            .map(|a| format!("{}°", crate::numfmt::num(a.to_degrees())))
            .collect();
        format!(
            "the disturbance alone accounts for up to {} RMS ({} simulated runs of {} s, mean + {} σ)",
            deg.join(" and "),
            self.runs,
            crate::numfmt::num(self.duration_s),
            crate::numfmt::num(SIGMAS)
        )
    }
}

/// The allowance for `scenario`'s disturbance with a twin of `settings`; `None` when the
/// disturbance is off (a clean arm then follows its twin closely and needs none).
pub fn calibrate<const N: usize>(
    scenario: &Scenario<N>,
    settings: TwinSettings,
) -> Result<Option<TwinAllowance>, DirectError> {
    if !scenario.disturbance.enabled {
        return Ok(None);
    }
    let mut rms_runs: Vec<VecN<N>> = Vec::with_capacity(CALIBRATION_RUNS as usize);
    for r in 0..CALIBRATION_RUNS {
        let mut s = scenario.clone();
        s.seed = CALIBRATION_SEED0 + r;
        // The simulated arm has the bus's delay too, as the arm beside the twin has.
        s.effects.drive.delay_periods = s.effects.drive.delay_periods.max(BUS_DELAY_PERIODS);
        let mut twin = Twin::for_scenario(&s, settings);
        let mut sum_sq = VecN::<N>::zeros();
        let mut n = 0u64;
        run_direct(&s, |sample| {
            let mut seen = *sample;
            twin.observe(&mut seen);
            if let Some(e) = seen.twin_error_rad() {
                sum_sq += e.map(|x| x * x);
                n += 1;
            }
            ControlFlow::Continue(())
        })?;
        if n > 0 {
            rms_runs.push(sum_sq.map(|x| (x / n as f64).sqrt()));
        }
    }
    let runs = rms_runs.len() as f64;
    if runs < 2.0 {
        return Ok(None);
    }
    let mean = rms_runs.iter().fold(VecN::<N>::zeros(), |a, r| a + r) / runs;
    let var = rms_runs
        .iter()
        .fold(VecN::<N>::zeros(), |a, r| a + (r - mean).map(|d| d * d))
        / (runs - 1.0);
    let sd = var.map(f64::sqrt);
    Ok(Some(TwinAllowance {
        allowance_rad: (mean + sd * SIGMAS).iter().copied().collect(),
        mean_rad: mean.iter().copied().collect(),
        sd_rad: sd.iter().copied().collect(),
        runs: rms_runs.len() as u64,
        duration_s: scenario.duration_s,
    }))
}
