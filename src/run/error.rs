//! Why a run could not start or go on ([`RunError`]), and why a run's sample sink failed
//! ([`OutputError`]): thiserror enums with the facts as fields, so a caller (the CLI's exit
//! code, a sweep's row status, the tuner) matches on the variant, never on the text.

use super::interrupt::StopCause;
use crate::backend::BackendError;
use crate::control::{Algorithm, GainError};
use crate::engine::{DirectError, FaultCause};
use crate::plant::PlantError;
use crate::record::RecordError;
use std::path::PathBuf;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario's gains are refused before the first period.
    #[error(transparent)]
    Gains(#[from] GainError),
    /// The simulated arm refused to start. Not a `source`: the message already holds the
    /// plant's, so it is printed once.
    #[error("the simulated arm: {0}")]
    Plant(PlantError),
    /// The backend thread could not be started or commanded.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The backend refused a command of the run's.
    #[error("the backend refused {command}: {reason}")]
    Refused { command: String, reason: String },
    /// The backend thread crashed mid-run.
    #[error("the backend crashed: {message}")]
    Crashed { message: String },
    /// The backend's telemetry or event stream closed before the run ended.
    #[error("the backend {0}")]
    Disconnected(&'static str),
    /// The recorder could not be attached.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The caller's sink failed (a CSV that cannot be written) or asked to stop.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Sample `k` (at `t_s`) faulted with zero torque; `recording` holds the run up to it.
    #[error("{}", fault_message(*.algorithm, *.k, *.t_s, .cause, .recording.as_ref()))]
    Fault {
        algorithm: Algorithm,
        k: u64,
        t_s: f64,
        cause: FaultCause,
        recording: Option<PathBuf>,
    },
    /// Stopped by a signal or a stop request, after writing what it had.
    #[error("stopped by {0}")]
    Interrupted(StopCause),
}

fn fault_message(
    algorithm: Algorithm,
    k: u64,
    t_s: f64,
    cause: &FaultCause,
    recording: Option<&PathBuf>,
) -> String {
    let text = super::outcome::fault_text(algorithm, k, t_s, cause);
    match recording {
        Some(path) => format!(
            "the recording up to the end is in {}: {text}",
            path.display()
        ),
        None => text,
    }
}

impl From<DirectError> for RunError {
    fn from(e: DirectError) -> Self {
        match e {
            DirectError::Gains(e) => RunError::Gains(e),
            DirectError::Plant(e) => RunError::Plant(e),
        }
    }
}

/// Why a run's sample sink stopped the run.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A CSV row could not be written. The OS error is in the message, not chained as a
    /// source, so it is printed once.
    #[error("cannot write the CSV file {}: {error}", path.display())]
    Csv {
        path: PathBuf,
        error: std::io::Error,
    },
    /// Any other write of the sink's (a test's buffer).
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The caller no longer wants the run (a cancelled sweep point): not a failure.
    #[error("cancelled by the caller")]
    Cancelled,
}
