//! How one run of a scenario ended ([`RunEnd`]) and what it produced ([`RunOutcome`]):
//! typed, so callers decide on the cause and never on its text.

use super::interrupt::StopCause;
use crate::control::{Algorithm, GainWarning};
use crate::engine::FaultCause;
use crate::metrics::Metrics;
use serde::Serialize;

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "end", rename_all = "lowercase")]
pub enum RunEnd {
    /// Every sample of the scenario's duration ran.
    Complete,
    /// Stopped cleanly at a period boundary by Ctrl-C, SIGTERM, SIGHUP or a stop request.
    Interrupted {
        #[serde(serialize_with = "as_text")]
        cause: StopCause,
    },
    /// Sample `k` (at `t_s`) faulted with zero torque; the samples before it were kept.
    Fault {
        k: u64,
        t_s: f64,
        #[serde(serialize_with = "as_text")]
        cause: FaultCause,
    },
}

/// One algorithm's run of a scenario.
#[derive(Debug, Clone, Serialize)]
pub struct RunOutcome {
    pub algorithm: Algorithm,
    /// The figures of the samples that ran (up to a fault or stop).
    pub metrics: Metrics,
    #[serde(serialize_with = "warnings_as_text")]
    pub warnings: Vec<GainWarning>,
    #[serde(flatten)]
    pub end: RunEnd,
}

impl RunOutcome {
    pub fn fault(&self) -> Option<&FaultCause> {
        match &self.end {
            RunEnd::Fault { cause, .. } => Some(cause),
            _ => None,
        }
    }

    /// The run's fault as the error `adaptune run` reports, e.g. "ls run faulted at
    /// sample 410 (t = 0.41 s): estimate diverged: …".
    pub fn fault_text(&self) -> Option<String> {
        match &self.end {
            RunEnd::Fault { k, t_s, cause } => Some(fault_text(self.algorithm, *k, *t_s, cause)),
            _ => None,
        }
    }
}

impl RunOutcome {
    /// The outcome, or its fault as [`RunError::Fault`] (naming `recording`, the file
    /// that holds the run up to it), for callers to whom a fault is an error.
    pub fn fault_as_error(
        self,
        recording: Option<std::path::PathBuf>,
    ) -> Result<Self, super::RunError> {
        match self.end {
            RunEnd::Fault { k, t_s, cause } => Err(super::RunError::Fault {
                algorithm: self.algorithm,
                k,
                t_s,
                cause,
                recording,
            }),
            _ => Ok(self),
        }
    }
}

/// "novel run faulted at sample 410 (t = 0.41 s): …".
pub(super) fn fault_text(algorithm: Algorithm, k: u64, t_s: f64, cause: &FaultCause) -> String {
    format!(
        "{algorithm} run faulted at sample {k} (t = {} s): {cause}",
        crate::numfmt::num(t_s)
    )
}

fn as_text<T: std::fmt::Display, S: serde::Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(v)
}

fn warnings_as_text<S: serde::Serializer>(w: &[GainWarning], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(w.iter().map(|w| w.to_string()))
}
