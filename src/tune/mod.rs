//! Tuning to requirements (`adaptune tune`): search the gains for the best objective among
//! the points that meet every requirement, robust to the disturbance seed and to
//! uncertain arm and actuator parameters.
//!
//! Owns the search space ([`space`]), the requirements ([`require`]), the uncertain plant
//! parameters and their samples ([`uncertain`]), the optimiser ([`cmaes`]), a candidate's
//! robust evaluation and Deb's feasibility-first order ([`evaluate`]), the loop that runs
//! generations on worker threads ([`search`]) and the history with its reader for
//! `--resume` ([`history`]). Runs go through [`crate::sweep::run::run_row`], so through
//! [`crate::run`] like `adaptune run`; the command line is `cli::tune`.

pub mod cmaes;
pub mod evaluate;
pub mod history;
pub mod require;
pub mod search;
pub mod space;
pub mod uncertain;

pub use evaluate::{Evaluation, MetricStat, Problem, Robust, RunLabel};
pub use require::{Bound, Requirement};
pub use search::{DEFAULT_SIGMA0, Known, TuneOptions, TuneOutcome, population, tune};
pub use space::{TuneAxis, default_axes};
pub use uncertain::Uncertain;
