//! The Tune window's convergence plot (the best feasible objective and the least
//! constraint violation against evaluations, live while the tune runs) and its result
//! table: the best point against the gains the tune started from (the live ones), per
//! metric and per gain. Reads a trace and a [`TuneResult`]; changes nothing.

use super::tune_job::TracePoint;
use crate::control::{GainId, Gains};
use crate::numfmt::num;
use crate::sweep::row::{METRICS, Status};
use crate::tune::require::{Bound, Requirement};
use crate::tune::{Evaluation, Problem, Robust, TuneOutcome};
use eframe::egui::{self, Color32, RichText};
use egui_plot::{Legend, Line, Plot, PlotPoints};

/// The label of the result table's heading (tests find it by this name).
pub const RESULT_HEADING: &str = "Best point against the live gains";
const OBJECTIVE_COLOUR: Color32 = Color32::from_rgb(90, 170, 255);
const VIOLATION_COLOUR: Color32 = Color32::from_rgb(255, 140, 60);
/// A figure that misses its requirement.
pub const MISSED_RED: Color32 = Color32::from_rgb(230, 60, 60);

/// How the window writes a bound: ≤ or ≥.
pub fn bound_text(b: Bound) -> &'static str {
    match b {
        Bound::AtMost => "≤",
        Bound::AtLeast => "≥",
    }
}

/// A finished (or cancelled) tune and what it started from.
#[derive(Debug, Clone)]
pub struct TuneResult {
    pub problem: Problem,
    pub outcome: TuneOutcome,
    /// The live gains when the tune started.
    pub live_gains: Gains<2>,
    /// The scenario's rate then (a later change makes the result stale).
    pub rate_hz: f64,
    /// The evaluations asked for (a cancelled tune has fewer).
    pub budget: usize,
}

impl TuneResult {
    pub fn best(&self) -> Option<&Evaluation> {
        self.outcome.best()
    }

    /// The start point's evaluation: the live gains, unless the notes say one was clamped.
    pub fn start(&self) -> Option<&Evaluation> {
        self.outcome.evaluations.first()
    }

    /// The whole gain set the best point ran with.
    pub fn best_gains(&self) -> Option<Gains<2>> {
        let best = self.best()?;
        self.problem
            .scenario_with(&best.values)
            .ok()
            .map(|s| s.gains)
    }

    /// The entries where the best point differs from `live`: what Apply sends.
    pub fn changes_from(&self, live: &Gains<2>) -> Vec<(GainId, f64)> {
        let Some(g) = self.best_gains() else {
            return Vec::new();
        };
        g.entries()
            .into_iter()
            .filter(|&(id, v)| live.get(id) != Some(v))
            .collect()
    }

    /// "kr1 = 12, gamma = 3.4".
    pub fn setting(&self, e: &Evaluation) -> String {
        self.problem
            .axes
            .iter()
            .zip(&e.values)
            .map(|(a, v)| format!("{} = {}", a.name, num(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// A metric's robust figure of an evaluation (the worst or the mean over its runs).
    pub fn figure(&self, e: &Evaluation, metric: usize) -> Option<f64> {
        let s = e.stats.get(metric)?;
        match self.problem.robust {
            Robust::Worst => s.worst,
            Robust::Mean => s.mean,
        }
    }
}

/// The convergence plot of a trace (empty before the first generation ends).
pub fn convergence_plot(ui: &mut egui::Ui, trace: &[TracePoint], budget: usize) {
    let objective: Vec<[f64; 2]> = trace
        .iter()
        .filter_map(|p| Some([p.evaluations as f64, p.best_feasible?]))
        .collect();
    let violation: Vec<[f64; 2]> = trace
        .iter()
        .filter_map(|p| Some([p.evaluations as f64, p.least_violation?]))
        .collect();
    let last = trace.last();
    ui.label(
        RichText::new(format!(
            "convergence: {} of {budget} evaluations; best feasible objective {}, least violation {}",
            last.map_or(0, |p| p.evaluations),
            last.and_then(|p| p.best_feasible)
                .map_or("— (none feasible yet)".into(), num),
            last.and_then(|p| p.least_violation).map_or("—".into(), num),
        ))
        .weak(),
    );
    Plot::new("tune-convergence")
        .height(200.0)
        .allow_scroll(false)
        .x_axis_label("evaluations")
        .include_x(0.0)
        .include_x(budget as f64)
        .include_y(0.0)
        .legend(Legend::default())
        .show(ui, |plot| {
            plot.line(
                Line::new("best feasible objective", PlotPoints::from(objective))
                    .color(OBJECTIVE_COLOUR)
                    .width(2.0),
            );
            plot.line(
                Line::new("least violation (relative)", PlotPoints::from(violation))
                    .color(VIOLATION_COLOUR)
                    .width(2.0),
            );
        });
}

fn opt(x: Option<f64>) -> String {
    x.map_or("—".into(), num)
}

/// The result table: per requirement, per metric and per gain, the start against the best.
pub fn result_table(ui: &mut egui::Ui, result: &TuneResult) {
    let (Some(best), Some(start)) = (result.best(), result.start()) else {
        ui.label("no evaluation finished");
        return;
    };
    let p = &result.problem;
    ui.label(RichText::new(RESULT_HEADING).strong());
    ui.label(RichText::new("a figure in red misses its requirement").weak());
    ui.label(
        RichText::new(format!(
            "evaluation {} of {} (generation {}), {}; figures are the {} over {} run(s)",
            best.index + 1,
            result.outcome.evaluations.len(),
            best.generation,
            if best.feasible() {
                "meets every requirement".to_string()
            } else if best.status != Status::Ok {
                format!("{}: {}", best.status.name(), best.message)
            } else {
                format!(
                    "no point met every requirement (violation {})",
                    num(best.violation)
                )
            },
            p.robust.name(),
            best.runs
        ))
        .weak(),
    );
    for note in &result.outcome.notes {
        ui.label(RichText::new(format!("note: {note}")).weak());
    }
    egui::Grid::new("tune-result")
        .striped(true)
        .num_columns(4)
        .show(ui, |ui| {
            for h in ["", "start (live gains)", "best", "requirement"] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            ui.label("objective");
            ui.label(num(start.objective));
            ui.label(num(best.objective));
            ui.label(p.objective.to_string());
            ui.end_row();
            for (col, name) in METRICS.iter().enumerate() {
                let reqs: Vec<&Requirement> =
                    p.requirements.iter().filter(|r| r.metric == col).collect();
                let text: Vec<String> = reqs
                    .iter()
                    .map(|r| format!("{} {}", bound_text(r.bound), num(r.value)))
                    .collect();
                ui.label(*name);
                for e in [start, best] {
                    let x = result.figure(e, col);
                    let missed = reqs.iter().any(|r| r.violation(x) > 0.0);
                    let cell = RichText::new(opt(x));
                    ui.label(if missed { cell.color(MISSED_RED) } else { cell });
                }
                ui.label(text.join(", "));
                ui.end_row();
            }
            for (i, axis) in p.axes.iter().enumerate() {
                ui.label(&axis.name);
                let live = axis
                    .targets
                    .first()
                    .and_then(|&id| result.live_gains.get(id));
                ui.label(opt(live));
                ui.label(opt(best.values.get(i).copied()));
                ui.label(RichText::new(axis.text()).weak());
                ui.end_row();
            }
        });
}
