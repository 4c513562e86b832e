//! [`FaultCause`]: why a period, or the loop around it, had to stop the arm.

use crate::plant::PlantError;

/// Why the loop faulted.
#[derive(Debug, Clone, PartialEq)]
pub enum FaultCause {
    /// The e-stop was pressed.
    EStop,
    /// A non-finite number in the step (which quantity).
    NonFinite(String),
    /// A controller state left its plausible range (the message names it, its value and
    /// the time, e.g. "estimate diverged: m̂1 = 812 kg at t = 0.41 s …").
    Diverged(String),
    /// A joint hit a range or velocity limit.
    LimitHit(String),
    /// The plant failed to read or write.
    Plant(String),
    /// Too many missed deadlines in one second.
    OverrunStorm { overruns_in_last_s: u64 },
}

impl std::fmt::Display for FaultCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FaultCause::EStop => f.write_str("e-stop pressed"),
            FaultCause::NonFinite(what) => write!(f, "non-finite {what}"),
            FaultCause::Diverged(what) => f.write_str(what),
            FaultCause::LimitHit(what) => write!(f, "limit hit: {what}"),
            FaultCause::Plant(what) => write!(f, "plant error: {what}"),
            FaultCause::OverrunStorm { overruns_in_last_s } => {
                write!(
                    f,
                    "overrun storm: {overruns_in_last_s} missed deadlines in 1 s"
                )
            }
        }
    }
}

impl From<PlantError> for FaultCause {
    fn from(e: PlantError) -> Self {
        match e {
            PlantError::LimitHit { .. } => FaultCause::LimitHit(e.to_string()),
            PlantError::NonFinite(what) => FaultCause::NonFinite(format!("{what} from the plant")),
            PlantError::EStopActive => FaultCause::EStop,
            other => FaultCause::Plant(other.to_string()),
        }
    }
}

impl std::error::Error for FaultCause {}
