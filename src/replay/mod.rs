//! Replay: the estimator re-run open loop on a recorded session, with the gains in force at
//! each sample (the recording's, changes included at their samples) except the ones the
//! caller overrides, or another law's estimator.
//!
//! Each sample feeds the law's two halves exactly as the live period did: `command` with
//! the recorded measurement and demand (its torque is discarded: the arm's motion is the
//! recording's), then `adapt` with the recorded applied torque. So without overrides the
//! replayed estimates equal the recorded ones. Gains that change the torque (the tracking
//! gains) would change the arm's motion, which an open-loop replay cannot show: they are
//! refused.

use crate::control::{Algorithm, Controller, GainError, GainId, Role};
use crate::recorded::{Change, Recorded};
use crate::sample::Sample;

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
    #[error("epoch {epoch}, sample {k}: the replayed estimator met a non-finite {what}")]
    NonFinite {
        epoch: u32,
        k: u64,
        what: &'static str,
    },
}

/// The replayed session: the recorded samples with the replayed estimator's figures
/// (Θ̂, R, WΘ̂ − N, cond(W), λmin(W), r) in place of the recorded ones.
#[derive(Debug, Clone)]
pub struct Replayed<const N: usize> {
    pub samples: Vec<Sample<N>>,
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

/// Replays every epoch of `rec`.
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
    let overridden = |id: GainId| options.overrides.iter().any(|(o, _)| *o == id);
    let mut out = Vec::with_capacity(rec.samples.len());
    let mut changes = rec.changes.iter().peekable();
    for (e, epoch) in rec.epochs.iter().enumerate() {
        let s = &epoch.scenario;
        let bad = |source| ReplayError::Gains {
            epoch: epoch.epoch,
            source,
        };
        let mut gains = s.gains;
        for (id, v) in &options.overrides {
            gains.set(*id, *v).map_err(bad)?;
        }
        let algorithm = options.algorithm.unwrap_or(s.algorithm);
        let (mut ctrl, _) = Controller::new(
            s.arm.geometry,
            gains,
            algorithm,
            s.rate_hz,
            s.initial.theta_hat_kg,
        )
        .map_err(bad)?;
        ctrl = ctrl.with_compensation(s.compensation);
        let first = epoch.first;
        for (offset, sample) in rec.epoch_samples(e).iter().enumerate() {
            let i = first + offset;
            let mut changed = None;
            while let Some((_, change)) = changes.next_if(|(at, _)| *at <= i) {
                match *change {
                    Change::Gain { id, value } if !overridden(id) => {
                        let mut g = changed.unwrap_or(*ctrl.gains());
                        g.set(id, value).map_err(bad)?;
                        changed = Some(g);
                    }
                    Change::Algorithm(a) if options.algorithm.is_none() => ctrl.set_algorithm(a),
                    _ => {}
                }
            }
            if let Some(g) = changed {
                ctrl.set_gains(g).map_err(bad)?;
            }
            let non_finite = |what| ReplayError::NonFinite {
                epoch: epoch.epoch,
                k: sample.k,
                what,
            };
            let step = ctrl
                .command(&sample.measurement(), &sample.demand())
                .map_err(|nf| non_finite(nf.what))?;
            ctrl.adapt(&sample.tau_nm)
                .map_err(|nf| non_finite(nf.what))?;
            out.push(Sample {
                theta_hat_kg: step.theta_hat,
                cond_w: step.cond_w,
                lambda_min_w: step.lambda_min_w,
                big_r: step.big_r,
                w_err: step.w_err,
                r: step.r,
                ..*sample
            });
        }
    }
    Ok(Replayed { samples: out })
}
