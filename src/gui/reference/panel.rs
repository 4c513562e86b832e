//! The A/B reference in the window: the "A/B reference" menu of the plots' toolbar (pin
//! this epoch, a past one, or unpin), and the comparison in the metrics panel: reference,
//! this epoch and Δ at the same run time, Δ coloured better (green) or worse (red), and
//! the gains that differ.

use crate::gui::gains_panel::{ERROR_RED, OK_GREEN};
use crate::gui::session::{Session, fmt_num};
use crate::gui::style::ARROW;
use crate::metrics::Metrics;
use eframe::egui;
use egui::{Color32, RichText};

/// The menu button's text (tests click it by this).
pub const MENU: &str = "A/B reference";
/// A Δ within this share of the reference counts as no change.
const SAME_SHARE: f64 = 0.005;

/// Better or worse, for a figure where lower is better.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Better,
    Worse,
    Same,
    /// One side has no value (an estimate not yet within 2%).
    Unknown,
}

/// One compared figure: its label, the reference's value and the live one (`None`: not
/// reached). Lower is better for every row.
pub struct AbRow {
    pub label: String,
    pub reference: Option<f64>,
    pub live: Option<f64>,
}

impl AbRow {
    pub fn verdict(&self) -> Verdict {
        match (self.reference, self.live) {
            (Some(a), Some(b)) if (b - a).abs() <= SAME_SHARE * a.abs().max(1e-12) => Verdict::Same,
            (Some(a), Some(b)) if b < a => Verdict::Better,
            (Some(_), Some(_)) => Verdict::Worse,
            // Reached 2% only on one side.
            (None, Some(_)) => Verdict::Better,
            (Some(_), None) => Verdict::Worse,
            (None, None) => Verdict::Unknown,
        }
    }

    /// Δ as a share of the reference, short enough for the side panel: "−17%",
    /// "+1.2%", "×600" past ten times; "0" when equal, "-" when one side has no value.
    pub fn delta_text(&self) -> String {
        match (self.reference, self.live) {
            (Some(a), Some(b)) if a == b => "0".into(),
            (Some(a), Some(b)) if a != 0.0 => {
                let pct = 100.0 * (b - a) / a.abs();
                if pct.abs() >= 1000.0 {
                    format!("×{}", sig2(b / a))
                } else {
                    let sign = if pct < 0.0 { "−" } else { "+" };
                    format!("{sign}{}%", sig2(pct.abs()))
                }
            }
            (Some(a), Some(b)) => self.delta_abs_text_of(a, b),
            _ => "-".into(),
        }
    }

    /// Δ = now − reference itself, e.g. "−0.0052" (the hover text).
    pub fn delta_abs_text(&self) -> String {
        match (self.reference, self.live) {
            (Some(a), Some(b)) => self.delta_abs_text_of(a, b),
            _ => "one side has not reached it".into(),
        }
    }

    fn delta_abs_text_of(&self, a: f64, b: f64) -> String {
        let d = b - a;
        let sign = if d < 0.0 { "−" } else { "+" };
        format!("{sign}{}", fmt_num(d.abs()))
    }
}

/// About two significant digits, integers from 10 on: 0.012, 1.2, 17, 600.
fn sig2(x: f64) -> String {
    let s = if x >= 10.0 {
        return format!("{x:.0}");
    } else if x >= 1.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    };
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The compared figures, every one lower-is-better.
pub fn rows(reference: &Metrics, live: &Metrics) -> Vec<AbRow> {
    let mut v = Vec::new();
    let mut pair = |label: &str, get: &dyn Fn(&Metrics, usize) -> Option<f64>| {
        for i in 0..2 {
            v.push(AbRow {
                label: label.replace('#', &(i + 1).to_string()),
                reference: get(reference, i),
                live: get(live, i),
            });
        }
    };
    pair("E_IAE M# (kg)", &|m, i| m.iae_mass_kg.get(i).copied());
    pair("E_IAE q# (rad)", &|m, i| m.iae_q_rad.get(i).copied());
    pair("est. error M# (kg)", &|m, i| {
        Some((m.final_theta_hat_kg.get(i)? - m.theta_true_kg.get(i)?).abs())
    });
    pair("M# within 2% at (s)", &|m, i| {
        m.time_to_2pct_s.get(i).copied().flatten()
    });
    pair("chatter τ# (N·m/s)", &|m, i| {
        m.chattering_nm_per_s.get(i).copied()
    });
    pair("peak |τ#| (N·m)", &|m, i| m.peak_tau_nm.get(i).copied());
    v.push(AbRow {
        label: "max cond(W) > 5 s".into(),
        reference: reference.max_cond_w_after_5s,
        live: live.max_cond_w_after_5s,
    });
    v
}

fn colour(v: Verdict) -> Option<Color32> {
    match v {
        Verdict::Better => Some(OK_GREEN),
        Verdict::Worse => Some(ERROR_RED),
        Verdict::Same | Verdict::Unknown => None,
    }
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "not yet".into(), crate::gui::plots::sig3)
}

/// What the menu asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PinAction {
    Epoch(u32),
    Unpin,
}

impl PinAction {
    pub fn apply(self, session: &mut Session) {
        match self {
            PinAction::Epoch(epoch) => session.pin_epoch(epoch),
            PinAction::Unpin => session.unpin(),
        }
    }
}

/// The toolbar's menu: pin the current epoch or a past one still in the history, or
/// unpin.
pub fn menu(ui: &mut egui::Ui, session: &Session) -> Option<PinAction> {
    let mut action = None;
    let current = session.epoch;
    if ui
        .button(format!("Pin this epoch ({current})"))
        .on_hover_text("Keep this epoch as it is now, to compare what follows against it")
        .clicked()
    {
        action = Some(PinAction::Epoch(current));
    }
    let past: Vec<u32> = session
        .history
        .epochs()
        .map(|m| m.epoch)
        .filter(|&e| e != current && session.epoch_log.get(e).is_some())
        .collect();
    for epoch in past.into_iter().rev() {
        if ui.button(format!("Pin epoch {epoch}")).clicked() {
            action = Some(PinAction::Epoch(epoch));
        }
    }
    ui.label(
        RichText::new("or pin a recording from the replay view (Replay…)")
            .small()
            .weak(),
    );
    if session.reference.is_some() {
        ui.separator();
        if ui.button("Unpin").clicked() {
            action = Some(PinAction::Unpin);
        }
    }
    if action.is_some() {
        ui.close();
    }
    action
}

/// The toolbar's note of what the thin lines are.
pub fn legend(ui: &mut egui::Ui, session: &Session) {
    if let Some(r) = &session.reference {
        ui.label(
            RichText::new(format!("pale lines: {} (reference)", r.label))
                .small()
                .color(ui.visuals().weak_text_color()),
        )
        .on_hover_text(
            "The pinned reference, thin and pale, aligned at this epoch's start; its figures are \
             beside this epoch's under Metrics",
        );
    }
}

/// The comparison, under the metrics: nothing while no reference is pinned.
pub fn ui(ui: &mut egui::Ui, session: &Session) {
    let Some(reference) = &session.reference else {
        return;
    };
    ui.add_space(6.0);
    ui.label(RichText::new(format!("A/B: {} against this epoch", reference.label)).strong());
    let Some(live) = session.epoch_log.get(session.epoch) else {
        ui.label("waiting for this epoch's first samples");
        return;
    };
    let Some((t_s, r, l)) = reference.compare(live) else {
        ui.label("waiting for this epoch's first samples");
        return;
    };
    let ended = reference.checkpoints.end_s < live.end_s - 0.05;
    ui.label(
        RichText::new(if ended {
            format!("both at t = {t_s:.1} s (where the reference ended)")
        } else {
            format!("both at t = {t_s:.1} s")
        })
        .weak(),
    );
    egui::Grid::new("ab-metrics")
        .striped(true)
        .num_columns(4)
        .show(ui, |ui| {
            ui.label("");
            ui.label("reference");
            ui.label("now");
            ui.label("Δ");
            ui.end_row();
            for row in rows(&r, &l) {
                ui.label(&row.label);
                ui.label(cell(row.reference));
                ui.label(cell(row.live));
                let text = RichText::new(row.delta_text());
                let text = match colour(row.verdict()) {
                    Some(c) => text.color(c),
                    None => text,
                };
                ui.label(text)
                    .on_hover_text(format!("Δ = now − reference = {}", row.delta_abs_text()));
                ui.end_row();
            }
        });
    let differ = reference.gains_that_differ(live, t_s);
    let mut notes = Vec::new();
    if reference.checkpoints.algorithm != session.scenario.algorithm {
        notes.push(format!(
            "law {} {ARROW} {}",
            reference.checkpoints.algorithm, session.scenario.algorithm
        ));
    }
    if reference.checkpoints.rate_hz != session.scenario.rate_hz {
        notes.push(format!(
            "rate {} {ARROW} {} Hz",
            fmt_num(reference.checkpoints.rate_hz),
            fmt_num(session.scenario.rate_hz)
        ));
    }
    notes.extend(differ.iter().map(|d| {
        format!(
            "{} {} {ARROW} {}",
            d.id.symbol(),
            values_text(&d.reference),
            values_text(&d.live)
        )
    }));
    if notes.is_empty() {
        ui.label("same gains, law and rate as the reference");
    } else {
        ui.label(format!(
            "differs (reference {ARROW} now): {}",
            notes.join(", ")
        ));
    }
}

/// A gain's values over a compared stretch: "10", or "10, 20 from 12.5 s".
fn values_text(values: &[(f64, f64)]) -> String {
    values
        .iter()
        .enumerate()
        .map(|(i, (t_s, v))| {
            if i == 0 {
                fmt_num(*v)
            } else {
                format!("{} from {:.1} s", fmt_num(*v), t_s)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(reference: Option<f64>, live: Option<f64>) -> AbRow {
        AbRow {
            label: String::new(),
            reference,
            live,
        }
    }

    #[test]
    fn lower_is_better_within_half_a_percent_is_the_same() {
        let r = row(Some(0.325), Some(0.0641));
        assert_eq!(
            (r.verdict(), r.delta_text().as_str()),
            (Verdict::Better, "−80%")
        );
        let r = row(Some(0.144), Some(0.187));
        assert_eq!(
            (r.verdict(), r.delta_text().as_str()),
            (Verdict::Worse, "+30%")
        );
        let r = row(Some(17208.0), Some(17210.0));
        assert_eq!(
            (r.verdict(), r.delta_text().as_str()),
            (Verdict::Same, "+0.012%")
        );
        let r = row(Some(7.2e-5), Some(0.0435));
        assert_eq!(r.delta_text(), "×604");
        assert_eq!(row(Some(1.0), Some(1.0)).delta_text(), "0");
        assert_eq!(row(None, Some(24.1)).verdict(), Verdict::Better);
        assert_eq!(row(Some(24.1), None).verdict(), Verdict::Worse);
        assert_eq!(row(None, None).delta_text(), "-");
        assert_eq!(row(Some(0.0), Some(0.5)).delta_text(), "+0.5");
    }
}
