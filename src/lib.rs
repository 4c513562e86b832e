//! adaptune: a bench tool for tuning the finite-time robust adaptive arm controller of
//! Mahyuddin, Khan & Herrmann (2014).
//!
//! The crate is layered so that the numeric core never knows who drives it:
//! - [`model`]: pure planar-arm dynamics, generic in the number of joints;
//! - [`control`]: the pure control laws (the novel finite-time law and its baselines);
//! - [`scenario`]: demands, disturbances and the paper's experiments;
//! - [`config`]: TOML scenario/preset files, parsed then validated into the core's types;
//! - [`plant`]: the `Plant` seam, the simulated arm, the safety decorator and the CAN arm;
//! - [`engine`]: the one SPEC §7 control period under every run;
//! - [`files`]: the output plan, atomic writes and the one input reader every command uses;
//! - [`backend`]: the live control thread around the engine;
//! - [`twin`]: the sim twin beside a CAN plant, and the check of the arm's model;
//! - [`metrics`]: the paper's performance index and the extra bench figures;
//! - [`record`]: Rerun recording and CSV;
//! - [`sweep`]: gain sweeps (grid, Latin hypercube, ranking, Pareto front) on the engine;
//! - [`recorded`]: sessions read back from `.rrd` or CSV, for replay and compare;
//! - [`identify`]: the arm's masses, friction, inertia, torque scale and delay fitted to a
//!   recorded session;
//! - [`plot`]: image files of results (the identification's fit and validation as a PNG);
//! - [`replay`]: the estimator re-run open loop on a recorded session;
//! - [`run`]: the run API: a scenario run on any plant, its typed outcome and errors, and
//!   the stop request (signals) beside it; every command, sweeps and the GUI call it;
//! - [`cli`]: the headless `adaptune run`, `sweep`, `replay` and `compare` commands;
//! - [`gui`]: the desktop window (the default command).

pub mod backend;
pub mod cli;
pub mod config;
pub mod control;
pub mod engine;
pub mod files;
pub mod gui;
pub mod identify;
pub mod metrics;
pub mod model;
pub mod numfmt;
pub mod plant;
pub mod plot;
pub mod record;
pub mod recorded;
pub mod replay;
pub mod run;
pub mod sample;
pub mod scenario;
pub mod sweep;
pub mod tune;
pub mod twin;
