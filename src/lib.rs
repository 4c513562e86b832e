//! adaptune: a bench tool for tuning the finite-time robust adaptive arm controller of
//! Mahyuddin, Khan & Herrmann (2014).
//!
//! The crate is layered so that the numeric core never knows who drives it:
//! - [`model`]: pure planar-arm dynamics, generic in the number of joints;
//! - [`control`]: the pure control laws (the novel finite-time law and its baselines);
//! - [`scenario`]: demands, disturbances and the paper's experiments;
//! - [`config`]: TOML scenario/preset files, parsed then validated;
//! - [`sim`]: the paper's stepping scheme (forward-Euler controller, RK4 arm);
//! - [`metrics`]: the paper's performance index and the extra bench figures;
//! - [`cli`]: the headless `adaptune run` command;
//! - [`gui`]: the desktop window (the default command).

pub mod backend;
pub mod cli;
pub mod config;
pub mod control;
pub mod gui;
pub mod metrics;
pub mod model;
pub mod plant;
pub mod record;
pub mod sample;
pub mod scenario;
pub mod sim;
