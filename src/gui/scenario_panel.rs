//! Scenario settings: the demand and its parameters, the disturbance, the controller
//! rate, and the safety limits (presets are in `presets.rs`).
//!
//! Sends `SetDemand`, `SetDisturbance` and `SetScenario` through the [`Session`].

use super::gains_panel::{ERROR_RED, OK_GREEN, displayable};
use super::session::{Session, fmt_num};
use crate::scenario::{DemandSpec, SineJointSpec, SineTermSpec};
use eframe::egui;
use egui::RichText;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DemandKind {
    Sr,
    Steps,
    Sines,
    Hold,
}

/// The demand editor's fields (degrees, as in the files).
#[derive(Debug, Clone)]
struct DemandEditor {
    kind: DemandKind,
    step_period_s: f64,
    wn_rad_s: f64,
    levels_text: [String; 2],
    /// Per joint: offset, amplitude (deg), ω (rad/s), phase (rad) of one sine.
    sine: [[f64; 4]; 2],
    hold_deg: [f64; 2],
}

impl Default for DemandEditor {
    fn default() -> Self {
        Self {
            kind: DemandKind::Sr,
            step_period_s: 10.0,
            wn_rad_s: 2.0,
            levels_text: [
                "20, -10, 25, 5, -15, 10".into(),
                "15, 5, 22, 0, 18, 8".into(),
            ],
            sine: [[20.0, 15.0, 0.3, 0.0], [24.0, 10.0, 0.2, 0.0]],
            hold_deg: [20.0, 24.0],
        }
    }
}

impl DemandEditor {
    fn load(&mut self, f: &DemandSpec) {
        match f {
            DemandSpec::Sr => self.kind = DemandKind::Sr,
            DemandSpec::Steps {
                levels_deg,
                step_period_s,
                wn_rad_s,
            } => {
                self.kind = DemandKind::Steps;
                self.step_period_s = *step_period_s;
                self.wn_rad_s = *wn_rad_s;
                if let Some(levels) = levels_deg {
                    for (j, lv) in levels.iter().take(2).enumerate() {
                        self.levels_text[j] = lv
                            .iter()
                            .map(|x| fmt_num(*x))
                            .collect::<Vec<_>>()
                            .join(", ");
                    }
                }
            }
            DemandSpec::Sines { joints } => {
                self.kind = DemandKind::Sines;
                for (j, jf) in joints.iter().take(2).enumerate() {
                    self.sine[j][0] = jf.offset_deg;
                    if let Some(t) = jf.terms.first() {
                        self.sine[j][1] = t.amplitude_deg;
                        self.sine[j][2] = t.omega_rad_s;
                        self.sine[j][3] = t.phase_rad;
                    }
                }
            }
            DemandSpec::Hold { q_deg } => {
                self.kind = DemandKind::Hold;
                for (j, q) in q_deg.iter().take(2).enumerate() {
                    self.hold_deg[j] = *q;
                }
            }
        }
    }

    fn file(&self) -> Result<DemandSpec, String> {
        Ok(match self.kind {
            DemandKind::Sr => DemandSpec::Sr,
            DemandKind::Steps => {
                let mut levels = Vec::new();
                for (j, text) in self.levels_text.iter().enumerate() {
                    let lv: Result<Vec<f64>, _> = text
                        .split(',')
                        .map(str::trim)
                        .filter(|s| !s.is_empty())
                        .map(str::parse::<f64>)
                        .collect();
                    levels.push(lv.map_err(|e| {
                        format!("demand.levels_deg[{j}]: '{text}' is not a list of degrees: {e}")
                    })?);
                }
                DemandSpec::Steps {
                    levels_deg: Some(levels),
                    step_period_s: self.step_period_s,
                    wn_rad_s: self.wn_rad_s,
                }
            }
            DemandKind::Sines => DemandSpec::Sines {
                joints: self
                    .sine
                    .iter()
                    .map(|s| SineJointSpec {
                        offset_deg: s[0],
                        terms: vec![SineTermSpec {
                            amplitude_deg: s[1],
                            omega_rad_s: s[2],
                            phase_rad: s[3],
                        }],
                    })
                    .collect(),
            },
            DemandKind::Hold => DemandSpec::Hold {
                q_deg: self.hold_deg.to_vec(),
            },
        })
    }
}

/// A DragValue named for accessibility by the label before it.
fn labelled_drag(ui: &mut egui::Ui, label: &str, value: &mut f64, speed: f64) -> egui::Response {
    let l = ui.label(label);
    ui.add(egui::DragValue::new(value).speed(speed))
        .labelled_by(l.id)
}

/// The scenario, preset and limits sections.
pub struct ScenarioPanel {
    demand: DemandEditor,
    demand_seen: Option<DemandSpec>,
    demand_message: Option<Result<String, String>>,
    noise_power: f64,
    rate_hz: f64,
    scenario_seen: Option<(f64, f64)>,
    scenario_message: Option<Result<String, String>>,
}

impl Default for ScenarioPanel {
    fn default() -> Self {
        Self {
            demand: DemandEditor::default(),
            demand_seen: None,
            demand_message: None,
            noise_power: 0.1,
            rate_hz: 1000.0,
            scenario_seen: None,
            scenario_message: None,
        }
    }
}

fn show_message(ui: &mut egui::Ui, m: &Option<Result<String, String>>) {
    match m {
        Some(Ok(text)) => {
            ui.colored_label(OK_GREEN, displayable(text));
        }
        Some(Err(text)) => {
            ui.colored_label(ERROR_RED, displayable(text));
        }
        None => {}
    }
}

impl ScenarioPanel {
    /// The demand and disturbance section.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        if self.demand_seen.as_ref() != Some(&session.scenario.demand_spec) {
            self.demand.load(&session.scenario.demand_spec);
            self.demand_seen = Some(session.scenario.demand_spec.clone());
        }
        let seen = (session.scenario.disturbance.power, session.scenario.rate_hz);
        if self.scenario_seen != Some(seen) {
            (self.noise_power, self.rate_hz) = seen;
            self.scenario_seen = Some(seen);
        }
        ui.horizontal(|ui| {
            ui.label(RichText::new("Demand").strong());
            let kinds = [
                (DemandKind::Sr, "SR (64)"),
                (DemandKind::Steps, "steps"),
                (DemandKind::Sines, "sine"),
                (DemandKind::Hold, "hold"),
            ];
            for (kind, text) in kinds {
                ui.selectable_value(&mut self.demand.kind, kind, text);
            }
        });
        let d = &mut self.demand;
        match d.kind {
            DemandKind::Sr => {
                ui.label(RichText::new("the paper's sum of sines, about 20° and 24°").small());
            }
            DemandKind::Steps => {
                ui.horizontal(|ui| {
                    labelled_drag(ui, "every (s)", &mut d.step_period_s, 0.1);
                    labelled_drag(ui, "ωn (rad/s)", &mut d.wn_rad_s, 0.05);
                });
                for j in 0..2 {
                    ui.horizontal(|ui| {
                        let l = ui.label(format!("q{} levels (deg)", j + 1));
                        ui.add(
                            egui::TextEdit::singleline(&mut d.levels_text[j]).desired_width(170.0),
                        )
                        .labelled_by(l.id);
                    });
                }
            }
            DemandKind::Sines => {
                for j in 0..2 {
                    ui.horizontal(|ui| {
                        ui.label(format!("q{}:", j + 1));
                        labelled_drag(ui, "offset°", &mut d.sine[j][0], 0.5);
                        labelled_drag(ui, "amp°", &mut d.sine[j][1], 0.5);
                        labelled_drag(ui, "ω", &mut d.sine[j][2], 0.01);
                        labelled_drag(ui, "phase", &mut d.sine[j][3], 0.05);
                    });
                }
            }
            DemandKind::Hold => {
                ui.horizontal(|ui| {
                    labelled_drag(ui, "q1 (deg)", &mut d.hold_deg[0], 0.5);
                    labelled_drag(ui, "q2 (deg)", &mut d.hold_deg[1], 0.5);
                });
            }
        }
        if ui.button("Apply demand").clicked() {
            self.demand_message = Some(
                self.demand
                    .file()
                    .and_then(|f| session.request_demand(f))
                    .map(|()| "demand sent".to_string()),
            );
        }
        show_message(ui, &self.demand_message);

        ui.add_space(6.0);
        ui.label(RichText::new("Disturbance and rate").strong());
        let mut on = session.scenario.disturbance.enabled;
        if ui
            .checkbox(&mut on, "band-limited white noise Td")
            .on_hover_text("Takes effect at the next period, without a reset")
            .changed()
        {
            session.request_disturbance(on);
        }
        ui.horizontal(|ui| {
            labelled_drag(ui, "power ((N·m)²·s)", &mut self.noise_power, 0.005);
            ui.label(format!(
                "σ = {:.2} N·m",
                (self.noise_power.max(0.0) / session.scenario.disturbance.sample_time_s).sqrt()
            ));
        });
        ui.horizontal(|ui| {
            labelled_drag(ui, "controller rate (Hz)", &mut self.rate_hz, 10.0);
        });
        let changed = (self.noise_power, self.rate_hz) != seen;
        if ui
            .add_enabled(
                changed,
                egui::Button::new("Apply power and rate (resets the run)"),
            )
            .clicked()
        {
            let mut s = session.scenario.clone();
            s.gains = session.confirmed;
            s.disturbance.power = self.noise_power;
            s.rate_hz = self.rate_hz;
            let check = crate::config::ScenarioFile::from_scenario(&s).validate::<2>("settings");
            self.scenario_message = Some(match check {
                Ok(valid) => session
                    .request_scenario(valid)
                    .map(|()| "sent; the run restarts".to_string()),
                Err(e) => Err(e.to_string()),
            });
        }
        show_message(ui, &self.scenario_message);
    }

    /// The safety limits of the running scenario, per joint.
    pub fn limits_ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.label(RichText::new("Safety limits (τ clamped; q, dq/dt fault)").strong());
        let l = &session.scenario.limits;
        egui::Grid::new("limits")
            .striped(true)
            .num_columns(4)
            .show(ui, |ui| {
                let small = |ui: &mut egui::Ui, text: String| ui.label(RichText::new(text).small());
                small(ui, "joint".into());
                small(ui, "|τ| max (N·m)".into());
                small(ui, "q (deg)".into());
                small(ui, "|dq/dt| (deg/s)".into());
                ui.end_row();
                for j in 0..2 {
                    small(ui, crate::model::BERT2_JOINT_NAMES[j].into());
                    small(ui, fmt_num(l.tau_max_nm[j]));
                    small(
                        ui,
                        format!(
                            "{} to {}",
                            fmt_num(l.q_min_rad[j].to_degrees()),
                            fmt_num(l.q_max_rad[j].to_degrees())
                        ),
                    );
                    small(ui, fmt_num(l.qdot_max_rad_s[j].to_degrees()));
                    ui.end_row();
                }
            });
    }
}
