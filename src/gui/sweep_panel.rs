//! The Sweep window: pick one or two gains with their ranges (lin/log) and point counts,
//! the objective or metric, the duration and the seeds; run the grid from the live
//! scenario and gains in the background, below the control thread's priority, with
//! progress and Cancel; see the heat map (two gains) or line (one gain) and the Pareto
//! scatter; hover for a point's metrics, click to select, and "Apply to live run" sends
//! the selected point's gains as one `SetGains`, labelled "from sweep" in the gain
//! history (on the CAN arm only after a confirmation).
//!
//! Talks to the backend only through `Session::request_gains_from`.

use super::plant_panel::{CanLink, PlantPanel};
use super::session::Session;
use super::style::ARROW;
use super::sweep_job::{BACKGROUND, SweepJob};
use super::sweep_plots::{heat_map, line_plot, pareto_scatter};
use super::sweep_result::{Shown, SweepResult};
use crate::config::DURATION_RANGE_S;
use crate::control::{GainId, Scale};
use crate::numfmt::num;
use crate::sweep::vary::{targets_of, valid_names};
use crate::sweep::{DEFAULT_OBJECTIVE, METRICS, Objective, Status, SweepPlan, Values, Vary, grid};
use eframe::egui::{self, Color32, RichText};
use std::sync::Arc;

/// The toolbar button that opens the window.
pub const SWEEP_BUTTON: &str = "Sweep…";
pub const RUN_LABEL: &str = "Run sweep";
pub const CANCEL_LABEL: &str = "Cancel sweep";
pub const APPLY_LABEL: &str = "Apply to live run";
/// The confirmation on the CAN arm.
pub const CONFIRM_LABEL: &str = "Send to the arm";
/// The gain-history label of an applied point.
pub const SWEEP_SOURCE: &str = "from sweep";
/// The most points per axis the window offers.
pub const MAX_COUNT: usize = 50;

const ERROR_RED: Color32 = Color32::from_rgb(230, 60, 60);

/// The label of the row that selects rank `rank` (tests click it by this prefix).
pub fn rank_label(rank: usize, setting: &str) -> String {
    format!("#{rank}  {setting}")
}

/// Whether the session drives the real arm (the Apply needs a confirmation then).
pub fn on_can_arm(plant: &PlantPanel) -> bool {
    plant.link != CanLink::Off
}

/// One gain axis of the set-up.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisSetup {
    /// A `--vary` name: a gain key (`kr1`, `gamma` for both entries, `gamma2`).
    pub name: String,
    pub lo: f64,
    pub hi: f64,
    pub count: usize,
    pub log: bool,
}

impl AxisSetup {
    /// The gain's slider span, its scale, and 8 points.
    pub fn for_gain(name: &str) -> AxisSetup {
        let def = targets_of(name).and_then(|t| t.first().map(|id| id.def()));
        let (mut lo, hi, log) = match def {
            Some(d) => (d.slider_min, d.slider_max, d.scale == Scale::Log),
            None => (1.0, 10.0, false),
        };
        if log && lo <= 0.0 {
            lo = hi / 1e3;
        }
        AxisSetup {
            name: name.to_string(),
            lo,
            hi,
            count: 8,
            log,
        }
    }

    /// The axis as a sweep axis, or what is wrong with it.
    pub fn vary(&self) -> Result<Vary, String> {
        let targets =
            targets_of(&self.name).ok_or_else(|| format!("unknown gain {}", self.name))?;
        if !(self.lo.is_finite() && self.hi.is_finite()) || self.hi <= self.lo {
            return Err(format!(
                "{}: the range {}..{} is empty",
                self.name,
                num(self.lo),
                num(self.hi)
            ));
        }
        if self.log && self.lo <= 0.0 {
            return Err(format!("{}: a log range must start above 0", self.name));
        }
        if !(2..=MAX_COUNT).contains(&self.count) {
            return Err(format!("{}: 2 to {MAX_COUNT} points", self.name));
        }
        Ok(Vary {
            name: self.name.clone(),
            targets,
            values: Values::Range {
                lo: self.lo,
                hi: self.hi,
                count: Some(self.count),
                log: self.log,
            },
        })
    }
}

/// What a running job was started with (to build its result).
struct JobSetup {
    axes: Vec<Vary>,
    grid: Vec<Vec<f64>>,
    objective: Objective,
    base_gains: crate::control::Gains<2>,
    live_values: Vec<f64>,
    rate_hz: f64,
    duration_s: f64,
    /// The arm the sweep simulates (the live one, or an identified one in force).
    arm: crate::gui::session::ArmParts,
}

/// The Sweep window's state.
pub struct SweepPanel {
    pub open: bool,
    pub axes: [AxisSetup; 2],
    /// Sweep the second gain too (a heat map) or only the first (a line).
    pub two_gains: bool,
    pub objective_text: String,
    pub duration_s: f64,
    /// Empty: the scenario's seed.
    pub seeds_text: String,
    pub shown: Shown,
    pub error: Option<String>,
    pub job: Option<SweepJob>,
    setup: Option<JobSetup>,
    pub result: Option<SweepResult>,
    pub selected: Option<usize>,
    /// Changes waiting for the CAN confirmation.
    pub confirm: Option<Vec<(GainId, f64)>>,
    /// What the last Apply did.
    pub applied: Option<String>,
}

impl Default for SweepPanel {
    fn default() -> Self {
        let mut omega = AxisSetup::for_gain("omega1");
        (omega.lo, omega.hi, omega.log) = (1.0, 80.0, true);
        let mut kr1 = AxisSetup::for_gain("kr1");
        (kr1.lo, kr1.hi) = (1.0, 20.0);
        Self {
            open: false,
            axes: [omega, kr1],
            two_gains: true,
            objective_text: DEFAULT_OBJECTIVE.into(),
            duration_s: 60.0,
            seeds_text: String::new(),
            shown: Shown::Objective,
            error: None,
            job: None,
            setup: None,
            result: None,
            selected: None,
            confirm: None,
            applied: None,
        }
    }
}

impl SweepPanel {
    /// The toolbar's toggle.
    pub fn toggle_button(&mut self, ui: &mut egui::Ui) {
        let text = match &self.job {
            Some(job) => format!("Sweep… {}/{}", job.progress(), job.total),
            None => SWEEP_BUTTON.to_string(),
        };
        if ui
            .selectable_label(self.open, text)
            .on_hover_text("Search the gains for better trade-offs on the simulated arm")
            .clicked()
        {
            self.open = !self.open;
        }
    }

    /// The window (when open) and the job's polling (always).
    pub fn window(&mut self, ctx: &egui::Context, session: &mut Session, on_can: bool) {
        self.poll();
        if self.job.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        let mut open = self.open;
        let area = super::window::floating_area(ctx);
        let height = (area.height() - 20.0).max(300.0);
        egui::Window::new("Sweep")
            .open(&mut open)
            .default_size([860.0, height])
            .constrain_to(area)
            .vscroll(true)
            .show(ctx, |ui| self.ui(ui, session, on_can));
        self.open = open;
        self.confirm_modal(ctx, session);
    }

    /// Takes a finished job's rows into a result.
    pub fn poll(&mut self) {
        let Some(job) = self.job.as_mut() else { return };
        let Some(outcome) = job.try_result() else {
            return;
        };
        self.finish(outcome);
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

    fn finish(&mut self, outcome: Result<super::sweep_job::JobOutcome, String>) {
        self.job = None;
        let Some(setup) = self.setup.take() else {
            return;
        };
        match outcome {
            Ok(o) => {
                let log = setup
                    .axes
                    .iter()
                    .map(|a| matches!(a.values, Values::Range { log: true, .. }))
                    .collect();
                self.result = Some(SweepResult::new(
                    setup.axes,
                    setup.grid,
                    log,
                    setup.objective,
                    o.run.rows,
                    o.baseline,
                    setup.base_gains,
                    setup.live_values,
                    setup.rate_hz,
                    setup.duration_s,
                    o.run.missing,
                    o.run.elapsed_s,
                    o.run.threads,
                ));
                self.selected = None;
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// The arm the running sweep simulates.
    pub fn running_arm(&self) -> Option<&crate::gui::session::ArmParts> {
        self.job.as_ref().and(self.setup.as_ref()).map(|s| &s.arm)
    }

    /// Starts the sweep from the live scenario and confirmed gains.
    pub fn start(&mut self, session: &Session, ctx: Option<&egui::Context>) -> Result<(), String> {
        let objective = Objective::parse(&self.objective_text).map_err(|e| e.to_string())?;
        let used = if self.two_gains { 2 } else { 1 };
        let axes = self.axes[..used]
            .iter()
            .map(AxisSetup::vary)
            .collect::<Result<Vec<_>, _>>()?;
        if used == 2 && axes[0].targets.iter().any(|t| axes[1].targets.contains(t)) {
            return Err(format!(
                "{} and {} set the same gain entry; pick two different gains",
                axes[0].name, axes[1].name
            ));
        }
        let (lo, hi) = DURATION_RANGE_S;
        if !(self.duration_s > lo && self.duration_s <= hi) {
            return Err(format!(
                "duration {} s is out of range; allowed range ({}, {}] s",
                num(self.duration_s),
                num(lo),
                num(hi)
            ));
        }
        // The live scenario, on an identified arm if one is in force ("Use this arm").
        let mut base = session.model_scenario();
        base.gains = session.confirmed;
        base.duration_s = self.duration_s;
        let seeds = if self.seeds_text.trim().is_empty() {
            vec![base.seed]
        } else {
            crate::sweep::parse_seeds(self.seeds_text.trim()).map_err(|e| e.to_string())?
        };
        let grid_values = axes
            .iter()
            .map(|a| a.grid_values().map_err(|e| e.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        let points = grid(&axes).map_err(|e| e.to_string())?;
        let plan = SweepPlan {
            base,
            axes: axes.clone(),
            points,
            seeds,
        };
        let repaint = ctx.map(|c| {
            let c = c.clone();
            Arc::new(move || c.request_repaint()) as Arc<dyn Fn() + Send + Sync>
        });
        let setup = JobSetup {
            live_values: plan.base_values(),
            axes,
            grid: grid_values,
            objective,
            base_gains: plan.base.gains,
            rate_hz: plan.base.rate_hz,
            duration_s: plan.base.duration_s,
            arm: crate::gui::session::ArmParts::of(&plan.base),
        };
        self.job = Some(SweepJob::start(plan, BACKGROUND, repaint)?);
        self.setup = Some(setup);
        self.error = None;
        self.applied = None;
        Ok(())
    }

    /// Sends the selected point's gains (after the confirmation on the CAN arm).
    pub fn apply_selected(&mut self, session: &mut Session, on_can: bool) {
        let Some(result) = &self.result else { return };
        let Some(p) = self.selected.and_then(|i| result.points.get(i)) else {
            return;
        };
        if p.status != Status::Ok {
            self.applied = Some("this point did not run ok; pick another".into());
            return;
        }
        let changes = result.changes_from(p, &session.confirmed);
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
        session.request_gains_from(changes, SWEEP_SOURCE);
        self.applied = Some(format!("sent: {text}"));
    }

    fn confirm_modal(&mut self, ctx: &egui::Context, session: &mut Session) {
        let Some(changes) = self.confirm.clone() else {
            return;
        };
        let mut decided = None;
        egui::Modal::new(egui::Id::unique("sweep-confirm")).show(ctx, |ui| {
            ui.heading("Send these gains to the real arm?");
            ui.label(describe(&changes, session));
            ui.label(
                RichText::new("The sweep simulated them on the model arm, not on this one.")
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
        self.setup_ui(ui, session);
        ui.separator();
        self.run_ui(ui, session);
        if let Some(e) = &self.error {
            ui.colored_label(ERROR_RED, e);
        }
        if self.result.is_some() {
            ui.separator();
            self.results_ui(ui, session, on_can);
        }
    }

    fn setup_ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.label(RichText::new("Set-up").strong());
        let names = valid_names();
        let used = if self.two_gains { 2 } else { 1 };
        for (i, axis) in self.axes.iter_mut().enumerate().take(used) {
            ui.horizontal(|ui| {
                let before = axis.name.clone();
                let l = ui.label(format!("gain {}", i + 1));
                egui::ComboBox::from_id_salt(("sweep-gain", i))
                    .selected_text(&axis.name)
                    .show_ui(ui, |ui| {
                        for n in &names {
                            ui.selectable_value(&mut axis.name, n.clone(), n);
                        }
                    })
                    .response
                    .labelled_by(l.id);
                if axis.name != before {
                    *axis = AxisSetup::for_gain(&axis.name);
                }
                let l = ui.label("from");
                ui.add(egui::DragValue::new(&mut axis.lo).speed(0.1))
                    .labelled_by(l.id);
                let l = ui.label("to");
                ui.add(egui::DragValue::new(&mut axis.hi).speed(0.1))
                    .labelled_by(l.id);
                let l = ui.label("points");
                ui.add(egui::DragValue::new(&mut axis.count).range(2..=MAX_COUNT))
                    .labelled_by(l.id);
                ui.checkbox(&mut axis.log, "log");
                if let Some(v) = targets_of(&axis.name)
                    .and_then(|t| t.first().copied())
                    .and_then(|id| session.confirmed.get(id))
                {
                    ui.label(RichText::new(format!("live {}", num(v))).weak());
                }
            });
        }
        ui.checkbox(&mut self.two_gains, "two gains (a heat map)");
        ui.horizontal(|ui| {
            let l = ui.label("objective");
            ui.add(egui::TextEdit::singleline(&mut self.objective_text).desired_width(340.0))
                .labelled_by(l.id);
            let l = ui.label("or pick");
            egui::ComboBox::from_id_salt("sweep-objective")
                .selected_text("an objective or metric")
                .show_ui(ui, |ui| {
                    for text in [
                        DEFAULT_OBJECTIVE,
                        "iae_m1_kg + iae_m2_kg + 1e-5*chatter2_nm_s",
                    ]
                    .into_iter()
                    .chain(METRICS)
                    {
                        if ui
                            .selectable_label(self.objective_text == text, text)
                            .clicked()
                        {
                            self.objective_text = text.to_string();
                        }
                    }
                })
                .response
                .labelled_by(l.id);
        });
        if let Err(e) = Objective::parse(&self.objective_text) {
            ui.colored_label(ERROR_RED, e.to_string());
        }
        ui.horizontal(|ui| {
            let l = ui.label("duration");
            ui.add(
                egui::DragValue::new(&mut self.duration_s)
                    .range(0.1..=DURATION_RANGE_S.1)
                    .suffix(" s"),
            )
            .labelled_by(l.id);
            let l = ui.label("seeds");
            ui.add(
                egui::TextEdit::singleline(&mut self.seeds_text)
                    .hint_text(session.scenario.seed.to_string())
                    .desired_width(90.0),
            )
            .labelled_by(l.id);
        });
        let points: usize = self.axes[..used].iter().map(|a| a.count).product();
        let seeds = crate::sweep::parse_seeds(self.seeds_text.trim()).map_or(1, |s| s.len());
        ui.label(
            RichText::new(format!(
                "{points} points × {seeds} seed(s) of {} s at {} Hz, from the live scenario and gains, on the simulated arm; the runs take the cores below the control loop's priority",
                num(self.duration_s),
                num(session.scenario.rate_hz)
            ))
            .weak(),
        );
    }

    fn run_ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.horizontal(|ui| match &self.job {
            None => {
                if ui.button(RUN_LABEL).clicked()
                    && let Err(e) = self.start(session, Some(ui.ctx()))
                {
                    self.error = Some(e);
                }
            }
            Some(job) => {
                if ui
                    .add_enabled(!job.cancelling(), egui::Button::new(CANCEL_LABEL))
                    .clicked()
                {
                    job.cancel();
                }
                let done = job.progress();
                let eta = job
                    .eta_s()
                    .map(|s| format!(", ETA {s:.0} s"))
                    .unwrap_or_default();
                ui.add(
                    egui::ProgressBar::new(done as f32 / job.total.max(1) as f32)
                        .desired_width(300.0)
                        .text(format!(
                            "{done}/{} runs on {} threads{eta}",
                            job.total, job.threads
                        )),
                );
            }
        });
    }

    fn results_ui(&mut self, ui: &mut egui::Ui, session: &mut Session, on_can: bool) {
        let Some(result) = &self.result else { return };
        let ok = result
            .points
            .iter()
            .filter(|p| p.status == Status::Ok)
            .count();
        ui.label(
            RichText::new(format!(
                "{} points ({ok} ok) in {:.1} s on {} threads{}",
                result.points.len(),
                result.elapsed_s,
                result.threads,
                if result.missing > 0 {
                    format!("; cancelled: {} runs missing", result.missing)
                } else {
                    String::new()
                }
            ))
            .strong(),
        );
        if result.rate_hz != session.scenario.rate_hz {
            ui.colored_label(
                ERROR_RED,
                format!(
                    "the live rate is now {} Hz; this sweep ran at {} Hz",
                    num(session.scenario.rate_hz),
                    num(result.rate_hz)
                ),
            );
        }
        egui::ComboBox::from_label("shown")
            .selected_text(self.shown.label(&result.objective))
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut self.shown,
                    Shown::Objective,
                    Shown::Objective.label(&result.objective),
                );
                for (i, m) in METRICS.iter().enumerate() {
                    ui.selectable_value(&mut self.shown, Shown::Metric(i), *m);
                }
            });
        // The gains in force now (after an Apply, the applied point).
        let live = result.values_in(&session.confirmed);
        let clicked = if result.grid.len() == 2 {
            heat_map(ui, result, self.shown, self.selected, &live)
        } else {
            line_plot(ui, result, self.shown, self.selected, &live)
        };
        let scatter = pareto_scatter(ui, result, self.selected);
        if let Some(i) = clicked.or(scatter) {
            self.selected = Some(i);
        }
        ui.label(RichText::new("Best points (click to select)").strong());
        let mut select = None;
        if let Some(b) = &result.baseline {
            ui.label(
                RichText::new(format!(
                    "gains at the start ({}): objective {}",
                    result.setting(&b.values),
                    b.objective.map(num).unwrap_or_else(|| "—".into())
                ))
                .weak(),
            );
        }
        for (i, p) in result.points.iter().enumerate().take(10) {
            let text = format!(
                "{}   objective {}{}",
                rank_label(p.rank, &result.setting(&p.values)),
                p.objective
                    .map(num)
                    .unwrap_or_else(|| p.status.name().into()),
                if p.pareto { "  (front)" } else { "" }
            );
            if ui
                .selectable_label(self.selected == Some(i), text)
                .clicked()
            {
                select = Some(i);
            }
        }
        if let Some(i) = select {
            self.selected = Some(i);
        }
        let selected = self.selected.and_then(|i| result.points.get(i));
        let mut apply = false;
        if let Some(p) = selected {
            ui.separator();
            ui.label(super::sweep_plots::point_text(result, p));
            let changes = result.changes_from(p, &session.confirmed);
            ui.label(
                RichText::new(if changes.is_empty() {
                    "the live run has these gains".to_string()
                } else {
                    format!("Apply sends: {}", describe(&changes, session))
                })
                .weak(),
            );
            let enabled = p.status == Status::Ok && self.confirm.is_none();
            if ui
                .add_enabled(enabled, egui::Button::new(APPLY_LABEL))
                .on_hover_text("Send this point's gains to the live run as one change")
                .clicked()
            {
                apply = true;
            }
        }
        if apply {
            self.apply_selected(session, on_can);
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
