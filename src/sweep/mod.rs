//! Gain sweeps: search the gain table for better trade-offs without touching the arm.
//!
//! Owns the sweep's axes (`--vary NAME=VALUES`, [`vary`]), its points (grid, Latin
//! hypercube, shards: [`points`]), the objective ([`objective`]), the requirements
//! ([`require`], shared with the tuner), what a point is ranked by ([`ranking`]), ranking
//! and the Pareto front ([`rank`]), the CSV and its reader for `--merge` ([`csv`]), the
//! provenance line of its first row that `--merge` checks ([`provenance`]), the
//! points of an earlier CSV (`--points`, [`listed`]), a local grid (`--around`,
//! [`around`]), the seeds ([`seeds`]),
//! and the runner that runs each point as one headless run of the one engine on a rayon
//! pool ([`run`], through [`crate::run`] like `adaptune run`). The
//! command line is `cli::sweep`; the GUI's panel is `gui::sweep_panel`. Everything but
//! [`run`] is pure.

pub mod around;
pub mod csv;
pub mod listed;
pub mod objective;
pub mod points;
pub mod provenance;
pub mod rank;
pub mod ranking;
pub mod require;
pub mod row;
pub mod run;
pub mod seeds;
pub mod vary;

pub use objective::{DEFAULT_OBJECTIVE, Objective, ObjectiveError};
pub use points::{Point, Shard, grid, latin_hypercube};
pub use rank::{PointSummary, pareto_front, rank, rank_with};
pub use ranking::{ParetoAxes, Ranking, Robust};
pub use require::{Bound, Requirement};
pub use row::{METRICS, Row, Status};
pub use run::{
    RunOptions, SweepPlan, SweepRun, idle_this_thread, nice_this_thread, point_scenario,
    run_baseline, run_point, run_sweep,
};
pub use seeds::{MAX_SEEDS, SeedsError, parse_seeds};
pub use vary::{Values, Vary, VaryError};
