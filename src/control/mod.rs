//! Pure control laws: the paper's finite-time robust adaptive law and its two baselines.
//!
//! Owns the gains and their validation ([`Gains`], [`GainId`]), the controller state
//! (filters, W, N, Θ̂, P) and the per-sample step ([`Controller::step`]). No threads, I/O
//! or clocks; a step runs on fixed-size nalgebra types and never allocates.

mod gains;
mod law;
mod linalg;

pub use gains::{Algorithm, GainError, GainId, GainSpec, GainWarning, Gains};
pub use law::{Controller, ControllerState, DemandPoint, Measurement, NonFinite, StepOutput};
pub use linalg::{symmetric_extreme_eigenvalues, unit_or_zero};
