//! The Tune window: the gains to vary with their ranges (prefilled from the gain table),
//! requirement rows (prefilled with the live run's figures), the objective, seeds, robust
//! mode, budget and rng seed; each bad field says why beside it and disables Run. Runs
//! [`crate::tune`] from the live scenario and gains in the background, below the control
//! thread's priority, with a live convergence plot and Cancel (which keeps the best so
//! far); then the best point against the live gains, and "Apply to live run", which sends
//! its gains as one `SetGains` labelled "from tune" in the gain history (on the CAN arm
//! only after a confirmation).
//!
//! Talks to the backend only through `Session::request_gains_from`.

use super::session::Session;
use super::style::ARROW;
use super::tune_fields::setup_ui;
use super::tune_job::{TuneJob, trace};
use super::tune_plots::{TuneResult, convergence_plot, result_table};
use super::tune_setup::TuneSetup;
use crate::control::GainId;
use crate::numfmt::num;
use crate::sweep::row::{Status, metric_values};
use eframe::egui::{self, Color32, RichText};
use std::sync::Arc;

/// The toolbar button that opens the window, and the window's title.
pub const TUNE_BUTTON: &str = "Tune…";
pub const TUNE_TITLE: &str = "Tune";
pub const RUN_LABEL: &str = "Run tune";
pub const CANCEL_LABEL: &str = "Cancel tune";
pub const APPLY_LABEL: &str = "Apply to live run";
/// The confirmation on the CAN arm.
pub const CONFIRM_LABEL: &str = "Send to the arm";
pub const CONFIRM_HEADING: &str = "Send the tuned gains to the real arm?";
/// The gain-history label of an applied point.
pub const TUNE_SOURCE: &str = "from tune";

const ERROR_RED: Color32 = Color32::from_rgb(230, 60, 60);

/// What a running job was started with (to build its result).
struct JobStart {
    problem: crate::tune::Problem,
    live_gains: crate::control::Gains<2>,
    rate_hz: f64,
    budget: usize,
}

/// The Tune window's state.
#[derive(Default)]
pub struct TunePanel {
    pub open: bool,
    /// Made from the live run when the window first opens (and when the law changes).
    pub setup: Option<TuneSetup>,
    pub error: Option<String>,
    pub job: Option<TuneJob>,
    started: Option<JobStart>,
    pub result: Option<TuneResult>,
    /// Changes waiting for the CAN confirmation.
    pub confirm: Option<Vec<(GainId, f64)>>,
    /// What the last Apply did.
    pub applied: Option<String>,
}

impl TunePanel {
    /// The toolbar's toggle.
    pub fn toggle_button(&mut self, ui: &mut egui::Ui) {
        let text = match &self.job {
            Some(job) => format!("Tune… {}/{}", job.progress(), job.budget),
            None => TUNE_BUTTON.to_string(),
        };
        if ui
            .selectable_label(self.open, text)
            .on_hover_text("Search the gains for the best objective that meets requirements, on the simulated arm")
            .clicked()
        {
            self.open = !self.open;
        }
    }

    /// The set-up for the live run: kept while the law stays, else made afresh.
    pub fn ensure_setup(&mut self, session: &Session) {
        if self
            .setup
            .as_ref()
            .is_some_and(|s| s.algorithm == session.scenario.algorithm)
        {
            return;
        }
        let mut setup = TuneSetup::new(session.scenario.algorithm);
        setup.duration_s = session.scenario.duration_s;
        let m = session.metrics.finish();
        setup.fill_requirements(&metric_values(&m), m.duration_s);
        self.setup = Some(setup);
    }

    /// The window (when open) and the job's polling (always).
    pub fn window(&mut self, ctx: &egui::Context, session: &mut Session, on_can: bool) {
        self.poll();
        if self.job.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if self.open {
            self.ensure_setup(session);
        }
        let mut open = self.open;
        let area = super::window::floating_area(ctx);
        let height = (area.height() - 20.0).max(300.0);
        egui::Window::new(TUNE_TITLE)
            .open(&mut open)
            .default_size([820.0, height])
            .constrain_to(area)
            .vscroll(true)
            .show(ctx, |ui| self.ui(ui, session, on_can));
        self.open = open;
        self.confirm_modal(ctx, session);
    }

    /// Takes the progress, and a finished job's outcome into a result.
    pub fn poll(&mut self) {
        let Some(job) = self.job.as_mut() else { return };
        if let Some(outcome) = job.poll() {
            self.finish(outcome);
        }
    }

    /// Waits for the running job to end and takes its result (tests; the window polls).
    pub fn wait(&mut self, timeout: std::time::Duration) -> bool {
        let Some(job) = self.job.as_mut() else {
            return false;
        };
        match job.wait(timeout) {
            Some(outcome) => {
                self.finish(outcome);
                true
            }
            None => false,
        }
    }

    fn finish(&mut self, outcome: Result<crate::tune::TuneOutcome, String>) {
        self.job = None;
        let Some(start) = self.started.take() else {
            return;
        };
        match outcome {
            Ok(outcome) => {
                self.result = Some(TuneResult {
                    problem: start.problem,
                    outcome,
                    live_gains: start.live_gains,
                    rate_hz: start.rate_hz,
                    budget: start.budget,
                })
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// The problem of the running tune (its base scenario holds the arm it simulates).
    pub fn running_problem(&self) -> Option<&crate::tune::Problem> {
        self.started.as_ref().map(|s| &s.problem)
    }

    /// Starts the tune from the live scenario and confirmed gains.
    pub fn start(&mut self, session: &Session, ctx: Option<&egui::Context>) -> Result<(), String> {
        self.ensure_setup(session);
        let setup = self.setup.as_ref().ok_or("no set-up")?;
        let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
        // On an identified arm if one is in force ("Use this arm").
        let (problem, options) =
            setup.plan(&session.model_scenario(), &session.confirmed, cores)?;
        let repaint = ctx.map(|c| {
            let c = c.clone();
            Arc::new(move || c.request_repaint()) as Arc<dyn Fn() + Send + Sync>
        });
        let budget = options.budget;
        self.job = Some(TuneJob::start(problem.clone(), options, repaint)?);
        self.started = Some(JobStart {
            budget,
            problem,
            live_gains: session.confirmed,
            rate_hz: session.scenario.rate_hz,
        });
        self.error = None;
        self.applied = None;
        self.result = None;
        Ok(())
    }

    /// Sends the best point's gains (after the confirmation on the CAN arm).
    pub fn apply_best(&mut self, session: &mut Session, on_can: bool) {
        let Some(result) = &self.result else { return };
        if result.best().is_none_or(|b| b.status != Status::Ok) {
            self.applied = Some("the best point did not run ok; nothing to apply".into());
            return;
        }
        let changes = result.changes_from(&session.confirmed);
        if changes.is_empty() {
            self.applied = Some("the live run already has these gains".into());
        } else if on_can {
            self.confirm = Some(changes);
        } else {
            self.send(session, changes);
        }
    }

    fn send(&mut self, session: &mut Session, changes: Vec<(GainId, f64)>) {
        let text = describe(&changes, session);
        session.request_gains_from(changes, TUNE_SOURCE);
        self.applied = Some(format!("sent: {text}"));
    }

    fn confirm_modal(&mut self, ctx: &egui::Context, session: &mut Session) {
        let Some(changes) = self.confirm.clone() else {
            return;
        };
        let masses = session
            .scenario
            .arm
            .masses_kg
            .iter()
            .map(|m| format!("{} kg", num(*m)))
            .collect::<Vec<_>>()
            .join(" and ");
        let mut decided = None;
        egui::Modal::new(egui::Id::unique("tune-confirm")).show(ctx, |ui| {
            ui.heading(CONFIRM_HEADING);
            ui.label(describe(&changes, session));
            ui.label(
                RichText::new(format!(
                    "The tune simulated them on the model arm ({}, link masses {masses}, or the \
                     identified arm if the live scenario holds one), not on this arm.",
                    session.scenario.arm_preset
                ))
                .color(ERROR_RED),
            );
            ui.horizontal(|ui| {
                if ui.button(CONFIRM_LABEL).clicked() {
                    decided = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    decided = Some(false);
                }
            });
        });
        match decided {
            Some(true) => {
                self.confirm = None;
                self.send(session, changes);
            }
            Some(false) => {
                self.confirm = None;
                self.applied = Some("not sent".into());
            }
            None => {}
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session, on_can: bool) {
        let Some(setup) = self.setup.as_mut() else {
            return;
        };
        let errors = setup.errors();
        let running = self.job.is_some();
        ui.add_enabled_ui(!running, |ui| setup_ui(ui, setup, &errors, session));
        ui.separator();
        self.run_ui(ui, session, errors.all().is_empty());
        if let Some(e) = &self.error {
            ui.colored_label(ERROR_RED, e);
        }
        if let Some(job) = &self.job {
            convergence_plot(ui, &job.trace, job.budget);
        } else if let Some(r) = &self.result {
            convergence_plot(ui, &trace(&r.outcome.evaluations, None), r.budget);
        }
        if self.result.is_some() {
            ui.separator();
            self.results_ui(ui, session, on_can);
        }
    }

    fn run_ui(&mut self, ui: &mut egui::Ui, session: &Session, valid: bool) {
        ui.horizontal(|ui| match &self.job {
            None => {
                let run = ui
                    .add_enabled(valid, egui::Button::new(RUN_LABEL))
                    .on_disabled_hover_text("fix the fields marked in red first");
                if run.clicked()
                    && let Err(e) = self.start(session, Some(ui.ctx()))
                {
                    self.error = Some(e);
                }
            }
            Some(job) => {
                if ui
                    .add_enabled(!job.cancelling(), egui::Button::new(CANCEL_LABEL))
                    .on_hover_text("Stop the tune; the best point so far is kept")
                    .clicked()
                {
                    job.cancel();
                }
                let done = job.progress();
                ui.add(
                    egui::ProgressBar::new(done as f32 / job.budget.max(1) as f32)
                        .desired_width(300.0)
                        .text(format!(
                            "{done}/{} evaluations on {} threads, {:.0} s",
                            job.budget,
                            job.threads,
                            job.elapsed_s()
                        )),
                );
            }
        });
    }

    fn results_ui(&mut self, ui: &mut egui::Ui, session: &mut Session, on_can: bool) {
        let Some(result) = &self.result else { return };
        let o = &result.outcome;
        ui.label(
            RichText::new(format!(
                "{} evaluations in {:.1} s on {} threads{}",
                o.evaluations.len(),
                o.elapsed_s,
                o.threads,
                if o.stopped {
                    "; cancelled: the best so far"
                } else {
                    ""
                }
            ))
            .strong(),
        );
        if result.rate_hz != session.scenario.rate_hz {
            ui.colored_label(
                ERROR_RED,
                format!(
                    "the live rate is now {} Hz; this tune ran at {} Hz",
                    num(session.scenario.rate_hz),
                    num(result.rate_hz)
                ),
            );
        }
        result_table(ui, result);
        let changes = result.changes_from(&session.confirmed);
        ui.label(
            RichText::new(if changes.is_empty() {
                "the live run has these gains".to_string()
            } else {
                format!("Apply sends: {}", describe(&changes, session))
            })
            .weak(),
        );
        let enabled =
            result.best().is_some_and(|b| b.status == Status::Ok) && self.confirm.is_none();
        let apply = ui
            .add_enabled(enabled, egui::Button::new(APPLY_LABEL))
            .on_hover_text("Send the best point's gains to the live run as one change")
            .clicked();
        if apply {
            self.apply_best(session, on_can);
        }
        if let Some(text) = &self.applied {
            ui.label(text);
        }
    }
}

/// "ω1 40 → 4, Kr1 10 → 2".
fn describe(changes: &[(GainId, f64)], session: &Session) -> String {
    changes
        .iter()
        .map(|&(id, v)| {
            let old = session.confirmed.get(id).unwrap_or(f64::NAN);
            format!("{} {} {ARROW} {}", id.symbol(), num(old), num(v))
        })
        .collect::<Vec<_>>()
        .join(", ")
}
