//! The run API: planning and running one scenario on any plant (the simulated arm on the
//! direct engine or the backend thread, a CAN arm, a virtual one), to its end, a fault or
//! a stop request, and its typed outcome ([`RunOutcome`], [`RunEnd`]) and errors
//! ([`RunError`]). The stop request (Ctrl-C, SIGTERM, SIGHUP) is [`Interrupt`].
//!
//! `adaptune run`, sweeps, replay, the GUI and the tuner call this; the CLI only parses,
//! prints and maps [`RunError`] to an exit code. Nothing here returns `anyhow`.

mod error;
pub mod interrupt;
mod outcome;
mod runner;

pub use error::{OutputError, RunError};
pub use interrupt::{Interrupt, StopCause};
pub use outcome::{RunEnd, RunOutcome};
pub use runner::{
    Recording, SinkResult, run_on_plant, run_scenario, run_scenario_recorded, run_scenario_until,
    run_sim_until, run_with_config, run_with_config_until,
};
