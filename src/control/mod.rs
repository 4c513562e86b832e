//! Pure control laws: the paper's finite-time robust adaptive law and its two baselines.
//!
//! Owns the one gain table ([`GAINS`], [`Gains`], [`GainId`]) and its validation, the
//! controller state (filters, W, N, Θ̂, P) and the per-sample law in two halves:
//! [`Controller::command`] (the torque from the measured state) and
//! [`Controller::adapt`] (the estimator, fed the torque the plant really applied), with
//! an optional [`FrictionCompensation`] beyond the paper. No
//! threads, I/O or clocks; a step runs on fixed-size nalgebra types and never allocates.

mod compensation;
mod gain_table;
mod gains;
mod law;
mod linalg;
pub mod stability;
mod state_text;

pub use compensation::FrictionCompensation;
pub use gains::{
    Algorithm, GAINS, Gain, GainDef, GainError, GainId, GainWarning, Gains, MAX_DT_OVER_KAPPA,
    Role, Scale, Shape, check_value,
};
pub use law::{
    Controller, ControllerState, DemandPoint, LS_P_MAX_FACTOR, Measurement, NonFinite, STATE_BOUND,
    StepOutput, bounded_gain_forgetting,
};
pub use linalg::{condition_number, symmetric_extreme_eigenvalues, unit_or_zero};
pub use state_text::{state_from_text, state_to_text};
