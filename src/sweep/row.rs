//! One row of a sweep: a point, a seed, how its run ended, and its metrics in the CSV's
//! named columns (the names `--objective` uses).

use crate::metrics::Metrics;

/// The metric columns, in CSV order; `--objective` names these.
pub const METRICS: [&str; 11] = [
    "iae_m1_kg",
    "iae_m2_kg",
    "iae_q1_rad",
    "iae_q2_rad",
    "chatter1_nm_s",
    "chatter2_nm_s",
    "peak_tau1_nm",
    "peak_tau2_nm",
    "t2pct_m1_s",
    "t2pct_m2_s",
    "max_cond_w",
];

/// Index of `iae_m1_kg` and `iae_m2_kg` (the Pareto front's first axis is their sum).
pub const IAE_MASS: [usize; 2] = [0, 1];
/// Index of `chatter1_nm_s` and `chatter2_nm_s` (the front's second axis).
pub const CHATTER: [usize; 2] = [4, 5];

/// The metric values of one run; `None` where the run has no value (an estimate that
/// never stayed in its 2% band, cond(W) of a run shorter than 5 s, a run that did not end).
pub type MetricValues = [Option<f64>; METRICS.len()];

/// How a point's run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// It ran to the end.
    Ok,
    /// It faulted (a limit, a non-finite number); the message is the cause.
    Fault,
    /// Its gains failed validation (a range, κ against the rate); it did not run.
    Rejected,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Fault => "fault",
            Status::Rejected => "rejected",
        }
    }

    pub fn parse(text: &str) -> Option<Status> {
        match text {
            "ok" => Some(Status::Ok),
            "fault" => Some(Status::Fault),
            "rejected" => Some(Status::Rejected),
            _ => None,
        }
    }
}

/// One run of one point with one seed, and after ranking its point's standing.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// One value per axis.
    pub values: Vec<f64>,
    pub seed: u64,
    pub status: Status,
    /// The fault or rejection, or the paper's warnings on an ok run; empty otherwise.
    pub message: String,
    pub metrics: MetricValues,
    /// The objective of this run (None unless ok).
    pub objective: Option<f64>,
    /// Whether the point is on the Pareto front (set by ranking).
    pub pareto: bool,
    /// The point's rank, 1 best (set by ranking; 0 before).
    pub rank: usize,
}

impl Row {
    /// A row before ranking.
    pub fn new(values: Vec<f64>, seed: u64, status: Status, message: String) -> Row {
        Row {
            values,
            seed,
            status,
            message,
            metrics: [None; METRICS.len()],
            objective: None,
            pareto: false,
            rank: 0,
        }
    }

    /// An ok row with the metrics of its run.
    pub fn ok(values: Vec<f64>, seed: u64, metrics: &Metrics, message: String) -> Row {
        Row {
            metrics: metric_values(metrics),
            ..Row::new(values, seed, Status::Ok, message)
        }
    }

    /// The sum of a pair of metric columns, if both are known.
    pub fn sum(&self, columns: [usize; 2]) -> Option<f64> {
        Some(self.metrics[columns[0]]? + self.metrics[columns[1]]?)
    }
}

/// A run's metrics in the CSV's columns.
pub fn metric_values(m: &Metrics) -> MetricValues {
    let at = |v: &[f64], i: usize| v.get(i).copied();
    [
        at(&m.iae_mass_kg, 0),
        at(&m.iae_mass_kg, 1),
        at(&m.iae_q_rad, 0),
        at(&m.iae_q_rad, 1),
        at(&m.chattering_nm_per_s, 0),
        at(&m.chattering_nm_per_s, 1),
        at(&m.peak_tau_nm, 0),
        at(&m.peak_tau_nm, 1),
        m.time_to_2pct_s.first().copied().flatten(),
        m.time_to_2pct_s.get(1).copied().flatten(),
        m.max_cond_w_after_5s,
    ]
}
