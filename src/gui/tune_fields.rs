//! The Tune window's set-up as widgets: the gain rows (tick, LO, HI, log, the live
//! value), the requirement rows (metric, ≤ or ≥, value; add, remove, fill from the live
//! run), the objective, seeds, robust mode, duration, budget and rng seed, each with its
//! error in red beside it. Edits a [`TuneSetup`]; reads the [`Session`] for live values.

use super::session::Session;
use super::tune_plots::bound_text;
use super::tune_setup::{RequirementRow, SetupErrors, TuneSetup};
use crate::numfmt::num;
use crate::sweep::DEFAULT_OBJECTIVE;
use crate::sweep::row::{METRICS, metric_values};
use crate::tune::Robust;
use crate::tune::require::Bound;
use eframe::egui::{self, Color32, RichText};

/// The label of the button that adds a requirement row.
pub const ADD_REQUIREMENT: &str = "Add requirement";
/// The label of the button that refills the requirement rows from the live run.
pub const FILL_FROM_LIVE: &str = "Fill from the live run";

const ERROR_RED: Color32 = Color32::from_rgb(230, 60, 60);

/// A field's error beside it, in red.
fn error_label(ui: &mut egui::Ui, error: &Option<String>) {
    if let Some(e) = error {
        ui.colored_label(ERROR_RED, e);
    }
}

/// The whole set-up.
pub fn setup_ui(ui: &mut egui::Ui, setup: &mut TuneSetup, errors: &SetupErrors, session: &Session) {
    ui.label(RichText::new("Gains to vary").strong());
    egui::Grid::new("tune-gains").num_columns(6).show(ui, |ui| {
        for (i, g) in setup.gains.iter_mut().enumerate() {
            ui.checkbox(&mut g.on, &g.name);
            let l = ui.label("LO");
            ui.add(
                egui::TextEdit::singleline(&mut g.lo_text)
                    .desired_width(80.0)
                    .min_size(egui::vec2(80.0, 0.0)),
            )
            .labelled_by(l.id);
            let l = ui.label("HI");
            ui.add(
                egui::TextEdit::singleline(&mut g.hi_text)
                    .desired_width(80.0)
                    .min_size(egui::vec2(80.0, 0.0)),
            )
            .labelled_by(l.id);
            ui.checkbox(&mut g.log, "log");
            let live = crate::sweep::vary::targets_of(&g.name)
                .and_then(|t| t.first().copied())
                .and_then(|id| session.confirmed.get(id));
            ui.label(
                RichText::new(live.map_or(String::new(), |v| format!("live {}", num(v)))).weak(),
            );
            error_label(ui, errors.gains.get(i).unwrap_or(&None));
            ui.end_row();
        }
    });
    error_label(ui, &errors.no_gain);
    requirements_ui(ui, setup, errors, session);
    ui.horizontal(|ui| {
        let l = ui.label("objective");
        ui.add(egui::TextEdit::singleline(&mut setup.objective_text).desired_width(300.0))
            .labelled_by(l.id);
        if ui.small_button("default").clicked() {
            setup.objective_text = DEFAULT_OBJECTIVE.into();
        }
        error_label(ui, &errors.objective);
    });
    runs_ui(ui, setup, errors, session);
}

fn requirements_ui(
    ui: &mut egui::Ui,
    setup: &mut TuneSetup,
    errors: &SetupErrors,
    session: &Session,
) {
    ui.label(RichText::new("Requirements").strong());
    let mut remove = None;
    egui::Grid::new("tune-requirements")
        .num_columns(5)
        .show(ui, |ui| {
            for (i, r) in setup.requirements.iter_mut().enumerate() {
                let l = ui.label(format!("{}.", i + 1));
                egui::ComboBox::from_id_salt(("tune-metric", i))
                    .width(130.0)
                    .selected_text(METRICS[r.metric])
                    .show_ui(ui, |ui| {
                        for (m, name) in METRICS.iter().enumerate() {
                            ui.selectable_value(&mut r.metric, m, *name);
                        }
                    })
                    .response
                    .labelled_by(l.id);
                egui::ComboBox::from_id_salt(("tune-bound", i))
                    .width(40.0)
                    .selected_text(bound_text(r.bound))
                    .show_ui(ui, |ui| {
                        for b in [Bound::AtMost, Bound::AtLeast] {
                            ui.selectable_value(&mut r.bound, b, bound_text(b));
                        }
                    })
                    .response
                    .labelled_by(l.id);
                ui.add(
                    egui::TextEdit::singleline(&mut r.value_text)
                        .desired_width(100.0)
                        .min_size(egui::vec2(100.0, 0.0)),
                )
                .labelled_by(l.id);
                ui.horizontal(|ui| {
                    if ui.small_button("remove").clicked() {
                        remove = Some(i);
                    }
                    error_label(ui, errors.requirements.get(i).unwrap_or(&None));
                });
                ui.end_row();
            }
        });
    if let Some(i) = remove {
        setup.requirements.remove(i);
    }
    ui.horizontal(|ui| {
        if ui.button(ADD_REQUIREMENT).clicked() {
            setup.requirements.push(RequirementRow {
                metric: 0,
                bound: Bound::AtMost,
                value_text: "1".into(),
            });
        }
        let m = session.metrics.finish();
        if ui
            .button(FILL_FROM_LIVE)
            .on_hover_text(format!(
                "Each of iae_m1/m2, iae_q1/q2 and chatter1/2 at most its live figure (the live run is at {} s)",
                num(m.duration_s)
            ))
            .clicked()
        {
            setup.fill_requirements(&metric_values(&m), m.duration_s);
        }
    });
    if let Some(t) = setup.filled_from_s
        && (t - setup.duration_s).abs() > 0.01 * setup.duration_s
    {
        ui.label(
            RichText::new(format!(
                "the live figures are from its first {} s; the tune's runs last {} s",
                num(t),
                num(setup.duration_s)
            ))
            .weak(),
        );
    }
}

fn runs_ui(ui: &mut egui::Ui, setup: &mut TuneSetup, errors: &SetupErrors, session: &Session) {
    ui.horizontal(|ui| {
        let l = ui.label("seeds");
        ui.add(
            egui::TextEdit::singleline(&mut setup.seeds_text)
                .hint_text(session.scenario.seed.to_string())
                .desired_width(90.0),
        )
        .labelled_by(l.id);
        ui.label("robust");
        for r in [Robust::Worst, Robust::Mean] {
            ui.selectable_value(&mut setup.robust, r, r.name());
        }
        let l = ui.label("duration");
        ui.add(
            egui::DragValue::new(&mut setup.duration_s)
                .range(0.1..=crate::config::DURATION_RANGE_S.1)
                .suffix(" s"),
        )
        .labelled_by(l.id);
    });
    error_label(ui, &errors.seeds);
    error_label(ui, &errors.duration);
    ui.horizontal(|ui| {
        let l = ui.label("budget");
        ui.add(egui::TextEdit::singleline(&mut setup.budget_text).desired_width(60.0))
            .labelled_by(l.id);
        let l = ui.label("rng seed");
        ui.add(egui::TextEdit::singleline(&mut setup.rng_seed_text).desired_width(60.0))
            .labelled_by(l.id);
    });
    error_label(ui, &errors.budget);
    error_label(ui, &errors.rng_seed);
    let seeds = crate::sweep::parse_seeds(setup.seeds_text.trim()).map_or(1, |s| s.len());
    ui.label(
        RichText::new(format!(
            "each evaluation runs {seeds} seed(s) of {} s at {} Hz from the live scenario and gains, on the simulated arm; the runs take the cores below the control loop's priority",
            num(setup.duration_s),
            num(session.scenario.rate_hz)
        ))
        .weak(),
    );
}
