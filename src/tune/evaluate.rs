//! One candidate's evaluation: its gains run on every seed and every plant sample (each
//! run through the same [`crate::sweep::run::run_row`] as a sweep's, so a figure here is
//! `adaptune run`'s), then reduced to robust figures (the worst or the mean over the
//! runs), the requirements' total violation, and the feasibility-first order of Deb's
//! rules: a feasible point beats every infeasible one, two feasible points compare by
//! objective, two infeasible ones by violation, and a point with a failed run (a fault, a
//! rejected gain) comes after every point whose runs all finished.

use super::require::Requirement;
use super::space::TuneAxis;
use super::uncertain::{Sample, Uncertain, sample_scenario};
use crate::scenario::Scenario;
use crate::sweep::row::{METRICS, MetricValues, Row, Status};
use crate::sweep::{Objective, run::run_row};
use std::cmp::Ordering;
use std::sync::atomic::AtomicBool;

/// How the runs of one candidate make its figures (the sweep's `--rank` too).
pub use crate::sweep::ranking::Robust;

/// Everything a candidate is judged on.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The nominal scenario (its gains are the start unless `--from` says otherwise).
    pub base: Scenario<2>,
    pub axes: Vec<TuneAxis>,
    pub requirements: Vec<Requirement>,
    pub objective: Objective,
    pub seeds: Vec<u64>,
    pub robust: Robust,
    pub uncertain: Vec<Uncertain>,
    /// The plant samples (one empty sample, the nominal plant, without `--uncertain`).
    pub samples: Vec<Sample>,
}

/// Which run of a candidate: a seed and a plant sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunLabel {
    pub seed: u64,
    /// Index into [`Problem::samples`].
    pub sample: usize,
}

/// One metric over a candidate's runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MetricStat {
    /// The largest value (the smallest for a metric with a `>=` requirement); `None` if a
    /// run has no value.
    pub worst: Option<f64>,
    pub mean: Option<f64>,
    pub worst_run: Option<RunLabel>,
}

/// One evaluated candidate.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Its number among the tune's evaluations, from 0 (the start point).
    pub index: usize,
    /// Its generation (0: the start point).
    pub generation: usize,
    /// One gain value per axis.
    pub values: Vec<f64>,
    /// Ok when every run ran to its end.
    pub status: Status,
    /// The first failed run's cause, if any.
    pub message: String,
    pub runs: usize,
    pub failed_runs: usize,
    /// The robust objective (+∞ with a failed run or a metric without a value).
    pub objective: f64,
    /// The robust figure of each requirement (`None` with a failed run or a missing value).
    pub figures: Vec<Option<f64>>,
    /// The requirements' summed relative miss (0: feasible; +∞ with a failed run).
    pub violation: f64,
    /// Per metric column, the worst and mean over the runs.
    pub stats: Vec<MetricStat>,
}

impl Evaluation {
    /// Ran everywhere and meets every requirement.
    pub fn feasible(&self) -> bool {
        self.status == Status::Ok && self.violation == 0.0
    }

    /// Deb's rules (feasible first, by objective; then by violation; failed runs last),
    /// ties by evaluation order, so the order never depends on how runs were scheduled.
    pub fn cmp_rank(&self, other: &Evaluation) -> Ordering {
        let class = |e: &Evaluation| match (e.status == Status::Ok, e.feasible()) {
            (true, true) => 0,
            (true, false) => 1,
            (false, _) => 2,
        };
        class(self)
            .cmp(&class(other))
            .then_with(|| match class(self) {
                0 => self.objective.total_cmp(&other.objective),
                1 => self
                    .violation
                    .total_cmp(&other.violation)
                    .then(self.objective.total_cmp(&other.objective)),
                _ => self.failed_runs.cmp(&other.failed_runs),
            })
            .then(self.index.cmp(&other.index))
    }
}

impl Problem {
    /// The runs of one candidate, in order: seeds outer, samples inner.
    pub fn run_labels(&self) -> Vec<RunLabel> {
        self.seeds
            .iter()
            .flat_map(|&seed| (0..self.samples.len()).map(move |sample| RunLabel { seed, sample }))
            .collect()
    }

    /// The nominal scenario with `values` set on the axes, or why they are refused.
    pub fn scenario_with(&self, values: &[f64]) -> Result<Scenario<2>, String> {
        let mut s = self.base.clone();
        for (axis, &value) in self.axes.iter().zip(values) {
            for &id in &axis.targets {
                s.gains
                    .set(id, value)
                    .map_err(|e| format!("gains.{}: {e}", id.key()))?;
            }
        }
        s.gains
            .validate(s.rate_hz)
            .map_err(|e| format!("gains.{}: {e}", e.id().key()))?;
        Ok(s)
    }

    /// One run of a candidate; `None` when cancelled before it finished.
    pub fn run_one(&self, values: &[f64], label: RunLabel, cancel: &AtomicBool) -> Option<Row> {
        match self.scenario_with(values) {
            Err(message) => Some(Row::new(
                values.to_vec(),
                label.seed,
                Status::Rejected,
                message,
            )),
            Ok(s) => {
                let mut s = sample_scenario(&s, &self.uncertain, &self.samples[label.sample]);
                s.seed = label.seed;
                run_row(&s, values, cancel)
            }
        }
    }

    /// The `>=`-requirement direction of a metric column: its worst is its smallest.
    fn lower_is_worse(&self, col: usize) -> bool {
        self.requirements
            .iter()
            .any(|r| r.metric == col && r.bound == super::require::Bound::AtLeast)
    }

    /// The candidate's figures from its runs (in [`Self::run_labels`] order).
    pub fn evaluate(
        &self,
        index: usize,
        generation: usize,
        values: Vec<f64>,
        rows: &[Row],
    ) -> Evaluation {
        let labels = self.run_labels();
        let failed: Vec<&Row> = rows.iter().filter(|r| r.status != Status::Ok).collect();
        let metrics: Vec<&MetricValues> = rows.iter().map(|r| &r.metrics).collect();
        let stats: Vec<MetricStat> = (0..METRICS.len())
            .map(|col| {
                let lower = self.lower_is_worse(col);
                stat(&metrics, &labels, col, lower)
            })
            .collect();
        let reduce = |xs: &[Option<f64>], worse: &dyn Fn(f64, f64) -> bool| -> Option<f64> {
            let xs: Option<Vec<f64>> = xs.iter().copied().collect();
            let xs = xs?;
            match self.robust {
                Robust::Worst => xs
                    .iter()
                    .copied()
                    .reduce(|a, b| if worse(b, a) { b } else { a }),
                Robust::Mean => Some(xs.iter().sum::<f64>() / xs.len().max(1) as f64),
            }
        };
        let ok = failed.is_empty() && !rows.is_empty();
        let figures: Vec<Option<f64>> = self
            .requirements
            .iter()
            .map(|r| {
                if !ok {
                    return None;
                }
                let xs: Vec<Option<f64>> = metrics.iter().map(|m| m[r.metric]).collect();
                reduce(&xs, &|a, b| r.worse(a, b))
            })
            .collect();
        let objective = if ok {
            let xs: Vec<Option<f64>> = metrics
                .iter()
                .map(|m| Some(self.objective.eval(m)))
                .collect();
            reduce(&xs, &|a, b| a > b).unwrap_or(f64::INFINITY)
        } else {
            f64::INFINITY
        };
        let violation = if ok {
            self.requirements
                .iter()
                .zip(&figures)
                .map(|(r, &x)| r.violation(x))
                .sum()
        } else {
            f64::INFINITY
        };
        let status = failed
            .iter()
            .map(|r| r.status)
            .max_by_key(|s| matches!(s, Status::Fault))
            .unwrap_or(Status::Ok);
        let message = failed
            .first()
            .map_or(String::new(), |r| format!("seed {}: {}", r.seed, r.message));
        Evaluation {
            index,
            generation,
            values,
            status,
            message,
            runs: rows.len(),
            failed_runs: failed.len(),
            objective,
            figures,
            violation,
            stats,
        }
    }

    /// How a run is named in reports: `seed 3` or `seed 3, sample 2 (mass1_kg = 2.1)`.
    pub fn label_text(&self, label: RunLabel) -> String {
        if self.uncertain.is_empty() {
            return format!("seed {}", label.seed);
        }
        let sample = &self.samples[label.sample];
        let values: Vec<String> = self
            .uncertain
            .iter()
            .zip(sample)
            .map(|(p, v)| format!("{} = {}", p.name, crate::numfmt::num(*v)))
            .collect();
        format!(
            "seed {}, sample {} ({})",
            label.seed,
            label.sample + 1,
            values.join(", ")
        )
    }
}

fn stat(metrics: &[&MetricValues], labels: &[RunLabel], col: usize, lower: bool) -> MetricStat {
    let mut worst: Option<(f64, RunLabel)> = None;
    let mut sum = 0.0;
    let mut all = !metrics.is_empty();
    for (m, &label) in metrics.iter().zip(labels) {
        match m[col] {
            Some(x) => {
                sum += x;
                let replace = match worst {
                    None => true,
                    Some((w, _)) => {
                        if lower {
                            x < w
                        } else {
                            x > w
                        }
                    }
                };
                if replace {
                    worst = Some((x, label));
                }
            }
            None => all = false,
        }
    }
    MetricStat {
        worst: worst.filter(|_| all).map(|(x, _)| x),
        mean: all.then(|| sum / metrics.len() as f64),
        worst_run: worst.map(|(_, l)| l),
    }
}
