//! "Identify…" in the replay view: the loaded session's arm fitted off the window's thread
//! ([`super::identify_job`]), shown in its own window as the parameter table (value ± 2σ,
//! unit, the session's value, how it was found), the condition number, R² per joint, the
//! held-out validation and two plots; "Use this arm" puts the identified arm in force
//! ([`Session::use_arm`]): the simulated arm's, or beside a CAN plant the sim twin's.
//! An identification that cannot be made says why here ("not enough excitation: … a
//! hold …"), never by a panic.

use super::gains_panel::{ERROR_RED, displayable};
use super::identify_job::{IdentifyJob, IdentifyOutcome};
use super::identify_plots::{IdentifyCurves, plots};
use super::session::Session;
use crate::config::arm_file::{ArmFileDoc, arm_file_doc};
use crate::identify::{Identified, IdentifyOptions, MAX_CONDITION};
use crate::numfmt::num;
use crate::recorded::Recorded;
use crate::scenario::Scenario;
use eframe::egui;
use egui::RichText;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The window's title and the buttons' labels (tests find them by these names).
pub const IDENTIFY_TITLE: &str = "Identify the arm";
pub const IDENTIFY_LABEL: &str = "Identify…";
pub const USE_ARM_LABEL: &str = "Use this arm";

/// A finished identification, ready to show and to use.
pub struct Fitted {
    pub outcome: IdentifyOutcome,
    curves: IdentifyCurves,
    /// The identified arm over the session's preset, as an arm file holds it.
    pub doc: ArmFileDoc,
    /// "identified from run.rrd".
    pub label: String,
}

/// The identified arm of a session whose first epoch ran `s`, as an arm file's contents
/// (what `--out` writes).
pub fn arm_doc(s: &Scenario<2>, ident: &Identified) -> ArmFileDoc {
    arm_file_doc(
        &s.arm_preset,
        &ident.arm(&s.arm),
        &ident.joints(&s.effects.joints),
        &ident.drive(&s.effects.drive),
    )
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
}

/// The view's state: closed until "Identify…" opens it.
#[derive(Default)]
pub struct IdentifyView {
    pub open: bool,
    job: Option<IdentifyJob>,
    /// The session being fitted, or the one the result is of.
    path: Option<PathBuf>,
    pub result: Option<Result<Fitted, String>>,
    /// What "Use this arm" did, or why it did not: (text, is an error).
    pub message: Option<(String, bool)>,
}

impl IdentifyView {
    /// Opens the window and starts fitting `rec` with the default options.
    pub fn start(&mut self, rec: Arc<Recorded<2>>, ctx: Option<&egui::Context>) {
        self.open = true;
        if self.job.is_some() {
            return;
        }
        let repaint = ctx.map(|c| {
            let c = c.clone();
            Arc::new(move || c.request_repaint()) as Arc<dyn Fn() + Send + Sync>
        });
        self.path = Some(rec.path.clone());
        self.message = None;
        match IdentifyJob::start(rec, IdentifyOptions::default(), repaint) {
            Ok(job) => {
                self.job = Some(job);
                self.result = None;
            }
            Err(e) => self.result = Some(Err(e)),
        }
    }

    /// Whether a fit runs.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// Takes the fit's outcome once it ended.
    pub fn poll(&mut self) {
        let Some(out) = self.job.as_ref().and_then(IdentifyJob::try_result) else {
            return;
        };
        self.job = None;
        let name = self.path.as_deref().map(file_name).unwrap_or_default();
        self.result = Some(match out {
            Ok(outcome) => Ok(Fitted {
                curves: IdentifyCurves::of(&outcome.ident),
                doc: arm_doc(&outcome.scenario, &outcome.ident),
                label: format!("identified from {name}"),
                outcome,
            }),
            Err(e) => Err(format!("cannot identify {name}: {e}")),
        });
    }

    /// "Use this arm": the identified arm in force on the simulated arm, or beside a CAN
    /// plant in the sim twin.
    pub fn use_arm(&mut self, session: &mut Session, can_arm: bool) {
        let Some(Ok(f)) = &self.result else {
            return;
        };
        self.message = Some(match session.use_arm(&f.doc, &f.label, can_arm) {
            Ok(()) if can_arm => (
                "the sim twin beside the CAN arm now runs on the identified arm; sweeps and \
                 tunes simulate it"
                    .into(),
                false,
            ),
            Ok(()) => (
                "the simulated arm restarts on the identified arm; sweeps and tunes simulate it"
                    .into(),
                false,
            ),
            Err(e) => (format!("cannot use this arm: {e}"), true),
        });
    }

    pub fn show(&mut self, ctx: &egui::Context, session: &mut Session, can_arm: bool) {
        self.poll();
        if !self.open {
            return;
        }
        let mut open = self.open;
        let at = ctx.content_rect().left_top() + egui::vec2(420.0, 130.0);
        egui::Window::new(IDENTIFY_TITLE)
            .open(&mut open)
            .default_pos(at)
            .default_size([860.0, 640.0])
            .constrain_to(super::window::floating_area(ctx))
            .show(ctx, |ui| {
                egui::ScrollArea::vertical()
                    .id_salt("identify-scroll")
                    .show(ui, |ui| self.ui(ui, session, can_arm));
            });
        self.open = open;
        if self.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session, can_arm: bool) {
        if let Some(job) = &self.job {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label(format!(
                    "fitting {} … {} s (below the control loop's priority)",
                    self.path.as_deref().map(file_name).unwrap_or_default(),
                    num((job.elapsed_s() * 10.0).round() / 10.0)
                ));
            });
            return;
        }
        let fitted = match &self.result {
            None => {
                ui.label("Open a session in the replay view and press Identify….");
                false
            }
            Some(Err(e)) => {
                ui.label(RichText::new(displayable(e)).color(ERROR_RED));
                false
            }
            Some(Ok(f)) => {
                report(ui, f);
                ui.separator();
                plots(ui, &f.curves, 200.0);
                ui.separator();
                true
            }
        };
        if fitted {
            self.use_row(ui, session, can_arm);
        }
    }

    fn use_row(&mut self, ui: &mut egui::Ui, session: &mut Session, can_arm: bool) {
        let hover = if can_arm {
            "The sim twin beside the CAN arm takes the identified arm (the run goes on), and \
             sweeps and tunes simulate it"
        } else {
            "The simulated arm takes the identified masses, friction, inertia, torque scale and \
             delay (the run restarts), and sweeps and tunes simulate it"
        };
        if ui.button(USE_ARM_LABEL).on_hover_text(hover).clicked() {
            self.use_arm(session, can_arm);
        }
        if let Some((text, is_error)) = &self.message {
            let t = RichText::new(displayable(text)).small();
            if *is_error {
                ui.colored_label(ERROR_RED, t);
            } else {
                ui.label(t);
            }
        }
        super::arm_override_view::ui(ui, session);
    }
}

/// The figures and the parameter table.
fn report(ui: &mut egui::Ui, f: &Fitted) {
    let id = &f.outcome.ident;
    ui.label(format!(
        "{}: fitted over t = {} s to {} s, {} windows of {} s, in {} ms",
        file_name(&f.outcome.path),
        num(id.fit_from_s),
        num(id.fit_to_s),
        id.windows,
        num(id.window_s),
        num(f.outcome.compute_ms.round())
    ));
    for n in &id.notes {
        ui.label(
            RichText::new(format!("note: {}", displayable(n)))
                .small()
                .weak(),
        );
    }
    let r2: Vec<String> = id
        .joints
        .iter()
        .map(|j| format!("joint {} {}", j.joint + 1, num(j.r2)))
        .collect();
    ui.label(format!(
        "condition number {} (limit {}) · R² {} · delay {} period(s){}",
        num(id.condition),
        num(MAX_CONDITION),
        r2.join(", "),
        id.delay.periods,
        if id.delay.searched {
            " (least residual)"
        } else {
            " (held)"
        }
    ));
    match &id.validation {
        Some(v) => ui.label(format!(
            "held-out t = {} s to {} s, q over {} s horizons: RMS error identified {}°, {}°; \
             nominal {}°, {}°",
            num(v.from_s),
            num(v.to_s),
            num(v.horizon_s),
            num(v.identified_rms_deg[0]),
            num(v.identified_rms_deg[1]),
            num(v.nominal_rms_deg[0]),
            num(v.nominal_rms_deg[1])
        )),
        None => ui.label("no held-out validation"),
    };
    egui::Grid::new("identify-params")
        .num_columns(5)
        .striped(true)
        .spacing([16.0, 2.0])
        .show(ui, |ui| {
            for h in ["parameter", "value ± 2σ", "unit", "session", "how"] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            for e in &id.estimates {
                ui.label(e.param.name());
                ui.label(match e.sigma {
                    Some(s) => format!("{} ± {}", num(e.value), num(2.0 * s)),
                    None => num(e.value),
                });
                ui.label(displayable(e.param.unit()));
                ui.label(num(e.session_value));
                ui.label(e.origin.word());
                ui.end_row();
            }
        });
}
