//! Replay: the estimator re-run open loop on a recorded session, with the gains in force at
//! each sample (the recording's, changes included at their samples) except the ones the
//! caller overrides, or another law's estimator.
//!
//! Each sample is one period of the one [`Engine`] over a [`RecordedPlant`]: it reads the
//! recorded measurement, follows the recorded demand, and reports the recorded torque as
//! applied (the replayed law's own torque is discarded: the arm's motion is the
//! recording's), so `adapt` sees what the live period's did. Without overrides the
//! replayed estimates equal the recorded ones; with them, a diverging estimator faults and
//! is named exactly as in `adaptune run`, and the samples before the fault are kept. Gains
//! that change the torque (the tracking gains) would change the arm's motion, which an
//! open-loop replay cannot show: they are refused.

mod plant;

pub use plant::RecordedPlant;

use crate::control::{Algorithm, Controller, GainError, GainId, Role};
use crate::engine::{Engine, FaultCause};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::plant::{Limited, Plant};
use crate::recorded::{Change, Epoch, Recorded};
use crate::sample::Sample;
use std::iter::Peekable;

/// The metrics of `samples` (a recorded session's, or its replay's), as `adaptune run`
/// computes them, at the session's first rate and with its true masses.
pub fn metrics_of(rec: &Recorded<2>, samples: &[Sample<2>]) -> Metrics {
    let dt = 1.0 / rec.epochs[0].scenario.rate_hz;
    let mut acc = MetricsAccumulator::new(dt, rec.theta_true_kg);
    for s in samples {
        acc.push(s);
    }
    acc.finish()
}

/// What to replay differently from the recording.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayOptions {
    /// Gain entries held at these values throughout (estimator gains only).
    pub overrides: Vec<(GainId, f64)>,
    /// Another law's estimator instead of the recorded one(s).
    pub algorithm: Option<Algorithm>,
}

/// Why a replay cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplayError {
    #[error(
        "{id} is a tracking gain: it changes the torque and so the arm's motion, which an open-loop replay of the recorded motion cannot show; try it on the simulated arm with `adaptune run --scenario FILE` or `adaptune sweep --vary {key}=…`"
    )]
    TrackingGain { id: GainId, key: String },
    #[error("{path} was recorded before q̇, q̇d and q̈d were recorded, so it cannot be replayed")]
    NoReplayInputs { path: String },
    #[error(
        "{path} has no scenario, so its gains are unknown; give the run's scenario with --scenario FILE"
    )]
    NoScenario { path: String },
    #[error("epoch {epoch}: {source}")]
    Gains { epoch: u32, source: GainError },
    #[error("epoch {epoch}: the recording cannot be played back: {source}")]
    Plant {
        epoch: u32,
        source: crate::plant::PlantError,
    },
    #[error(transparent)]
    Fault(#[from] ReplayFault),
}

/// Where and why a replay faulted, as `adaptune run` names a run's fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{algorithm} replay faulted at sample {k} (t = {} s){}: {cause}",
    crate::numfmt::num(*.t_s),
    if *.epoch > 0 { format!(" of epoch {}", .epoch) } else { String::new() }
)]
pub struct ReplayFault {
    pub algorithm: Algorithm,
    pub epoch: u32,
    /// The sample's index within its epoch, and its run time k / f_c.
    pub k: u64,
    pub t_s: f64,
    pub cause: FaultCause,
}

/// The replayed session: the recorded samples with the replayed estimator's figures
/// (Θ̂, R, WΘ̂ − N, cond(W), λmin(W), r) in place of the recorded ones, up to the fault if
/// the replay faulted.
#[derive(Debug, Clone)]
pub struct Replayed<const N: usize> {
    pub samples: Vec<Sample<N>>,
    pub fault: Option<ReplayFault>,
}

impl<const N: usize> Replayed<N> {
    /// The whole replay, or its fault as an error, for callers that show no partial one.
    pub fn whole(self) -> Result<Self, ReplayError> {
        match self.fault {
            Some(fault) => Err(fault.into()),
            None => Ok(self),
        }
    }
}

/// Checks the options: only estimator gains may be overridden.
pub fn check_options(options: &ReplayOptions) -> Result<(), ReplayError> {
    for (id, _) in &options.overrides {
        if id.def().role == Role::Tracking {
            return Err(ReplayError::TrackingGain {
                id: *id,
                key: id.key(),
            });
        }
    }
    Ok(())
}

/// Replays every epoch of `rec`, up to the first fault.
pub fn replay<const N: usize>(
    rec: &Recorded<N>,
    options: &ReplayOptions,
) -> Result<Replayed<N>, ReplayError> {
    check_options(options)?;
    let path = rec.path.display().to_string();
    if !rec.has_replay_inputs {
        return Err(ReplayError::NoReplayInputs { path });
    }
    if !rec.scenario_known {
        return Err(ReplayError::NoScenario { path });
    }
    let mut out = Replayed {
        samples: Vec::with_capacity(rec.samples.len()),
        fault: None,
    };
    let mut changes = rec.changes.iter().peekable();
    for (e, epoch) in rec.epochs.iter().enumerate() {
        let samples = rec.epoch_samples(e);
        out.fault = replay_epoch(epoch, samples, &mut changes, options, &mut out.samples)?;
        if out.fault.is_some() {
            break;
        }
    }
    Ok(out)
}

/// Replays one epoch's `samples` (the first at index `epoch.first` of the session) into
/// `out`, applying the recorded changes as they come; its fault, if it faulted.
fn replay_epoch<'a, const N: usize>(
    epoch: &Epoch<N>,
    samples: &[Sample<N>],
    changes: &mut Peekable<impl Iterator<Item = &'a (usize, Change)>>,
    options: &ReplayOptions,
    out: &mut Vec<Sample<N>>,
) -> Result<Option<ReplayFault>, ReplayError> {
    let s = &epoch.scenario;
    let bad = |source| ReplayError::Gains {
        epoch: epoch.epoch,
        source,
    };
    let overridden = |id: GainId| options.overrides.iter().any(|(o, _)| *o == id);
    let mut gains = s.gains;
    for (id, v) in &options.overrides {
        gains.set(*id, *v).map_err(bad)?;
    }
    let algorithm = options.algorithm.unwrap_or(s.algorithm);
    let (ctrl, _) = Controller::new(
        s.arm.geometry,
        gains,
        algorithm,
        s.rate_hz,
        s.initial.theta_hat_kg,
    )
    .map_err(bad)?;
    let mut ctrl = ctrl.with_compensation(s.compensation);
    if let Some(state) = epoch.state_at_first {
        // A recording started mid-epoch: the law picks up where the live one was.
        ctrl.restore_state(state);
    }
    let mut plant = Limited::new(RecordedPlant::new(samples), s.limits);
    let not_playable = |source| ReplayError::Plant {
        epoch: epoch.epoch,
        source,
    };
    plant.configure().map_err(not_playable)?;
    plant.activate().map_err(not_playable)?;
    let mut engine = Engine::new(plant, ctrl, s.demand.clone());
    engine.watch_estimates(std::array::from_fn(|i| s.arm.masses_kg[i]));
    for (offset, sample) in samples.iter().enumerate() {
        let i = epoch.first + offset;
        let mut changed = None;
        while let Some((_, change)) = changes.next_if(|(at, _)| *at <= i) {
            match *change {
                Change::Gain { id, value } if !overridden(id) => {
                    let mut g = changed.unwrap_or(*engine.controller().gains());
                    g.set(id, value).map_err(bad)?;
                    changed = Some(g);
                }
                Change::Algorithm(a) if options.algorithm.is_none() => {
                    engine.controller_mut().set_algorithm(a)
                }
                _ => {}
            }
        }
        if let Some(g) = changed {
            engine.controller_mut().set_gains(g).map_err(bad)?;
        }
        match engine.period_at(sample.k, &sample.demand()) {
            Ok(step) => out.push(Sample {
                theta_hat_kg: step.theta_hat_kg,
                cond_w: step.cond_w,
                lambda_min_w: step.lambda_min_w,
                big_r: step.big_r,
                w_err: step.w_err,
                r: step.r,
                ..*sample
            }),
            Err(cause) => {
                return Ok(Some(ReplayFault {
                    algorithm: engine.controller().algorithm(),
                    epoch: epoch.epoch,
                    k: sample.k,
                    t_s: engine.time_s(sample.k),
                    cause,
                }));
            }
        }
    }
    Ok(None)
}
