//! Metrics and loop health: running E_IAE per mass and joint, estimates against the
//! truth, time to enter 2%, chattering; the loop's actual rate, period p99, overruns,
//! dropped telemetry, and the GUI's own frame time.
//!
//! Reads the [`Session`]'s metrics accumulator (fed with every received sample) and the
//! loop statistics carried by the telemetry blocks.

use super::gains_panel::{ERROR_RED, OK_GREEN, PENDING_AMBER};
use super::session::{Session, fmt_num};
use eframe::egui;
use egui::RichText;

/// The figures beside the plots.
#[derive(Default)]
pub struct MetricsPanel {
    /// The CPU time of the last frames' `ui` (ms), newest last.
    frame_ms: std::collections::VecDeque<f64>,
    /// The sim twin's allowance for the disturbance, calibrated in the background.
    twin_allowance: super::twin_allowance::TwinAllowanceJob,
}

impl MetricsPanel {
    /// Records how long the last frame's ui took (ms).
    pub fn record_frame_ms(&mut self, ms: f64) {
        self.frame_ms.push_back(ms);
        while self.frame_ms.len() > 120 {
            self.frame_ms.pop_front();
        }
    }

    /// The mean and worst frame time over the last 120 frames (ms).
    pub fn frame_stats_ms(&self) -> Option<(f64, f64)> {
        let n = self.frame_ms.len();
        (n > 0).then(|| {
            let mean = self.frame_ms.iter().sum::<f64>() / n as f64;
            let max = self.frame_ms.iter().copied().fold(0.0, f64::max);
            (mean, max)
        })
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        // Small text throughout, so both grids fit a narrow side panel.
        ui.scope(|ui| {
            ui.style_mut().override_text_style = Some(egui::TextStyle::Small);
            self.grids(ui, session);
        });
    }

    fn grids(&mut self, ui: &mut egui::Ui, session: &Session) {
        let m = session.metrics.finish();
        ui.label(RichText::new(format!("Metrics (this epoch, {:.1} s)", m.duration_s)).strong());
        egui::Grid::new("metrics")
            .striped(true)
            .num_columns(3)
            .show(ui, |ui| {
                ui.label("");
                ui.label("joint/link 1");
                ui.label("joint/link 2");
                ui.end_row();
                let row = |ui: &mut egui::Ui, name: &str, v: [String; 2]| {
                    ui.label(name);
                    ui.label(&v[0]);
                    ui.label(&v[1]);
                    ui.end_row();
                };
                let pair = |v: &[f64], f: &dyn Fn(f64) -> String| -> [String; 2] {
                    [
                        f(v.first().copied().unwrap_or(0.0)),
                        f(v.get(1).copied().unwrap_or(0.0)),
                    ]
                };
                row(
                    ui,
                    "E_IAE mass (kg)",
                    pair(&m.iae_mass_kg, &|x| format!("{x:.4}")),
                );
                row(
                    ui,
                    "E_IAE q (rad)",
                    pair(&m.iae_q_rad, &|x| format!("{x:.3e}")),
                );
                row(
                    ui,
                    "estimate (kg)",
                    pair(&m.final_theta_hat_kg, &|x| format!("{x:.3}")),
                );
                row(
                    ui,
                    "true mass (kg)",
                    pair(&m.theta_true_kg, &|x| format!("{x:.3}")),
                );
                let t2 = |i: usize| match m.time_to_2pct_s.get(i).copied().flatten() {
                    Some(t) => format!("{t:.2} s"),
                    None => "not yet".into(),
                };
                row(ui, "entered 2% at", [t2(0), t2(1)]);
                row(
                    ui,
                    "chattering (N·m/s)",
                    pair(&m.chattering_nm_per_s, &|x| format!("{x:.1}")),
                );
                row(
                    ui,
                    "peak |τ| (N·m)",
                    pair(&m.peak_tau_nm, &|x| format!("{x:.2}")),
                );
            });
        if let Some(c) = m.max_cond_w_after_5s {
            ui.label(format!("max cond(W) after 5 s: {}", fmt_num(c)));
        }
        for e in &m.implausible_estimates {
            ui.colored_label(PENDING_AMBER, format!("WARNING: {e}"));
        }
        let ctx = ui.ctx().clone();
        let allowance = self
            .twin_allowance
            .view(session, move || ctx.request_repaint());
        super::twin_view::metrics_ui(ui, &m, allowance);
        super::reference::panel::ui(ui, session);

        ui.add_space(6.0);
        ui.label(RichText::new("Loop health").strong());
        let s = &session.loop_stats;
        let target = session.scenario.rate_hz;
        let rate_ok = s.rate_hz > 0.0 && (s.rate_hz - target).abs() <= 0.02 * target;
        egui::Grid::new("health").num_columns(2).show(ui, |ui| {
            ui.label("actual rate");
            let c = if rate_ok { OK_GREEN } else { PENDING_AMBER };
            ui.colored_label(
                c,
                format!("{:.1} Hz (target {})", s.rate_hz, fmt_num(target)),
            );
            ui.end_row();
            ui.label("period p50 / p99 / max");
            ui.label(format!(
                "{:.0} / {:.0} / {:.0} µs",
                s.period_p50_us, s.period_p99_us, s.period_max_us
            ));
            ui.end_row();
            ui.label("step p99");
            ui.label(format!("{:.1} µs", s.step_p99_us));
            ui.end_row();
            ui.label("overruns");
            let c = if s.overruns_total == 0 {
                OK_GREEN
            } else {
                PENDING_AMBER
            };
            ui.colored_label(c, s.overruns_total.to_string());
            ui.end_row();
            ui.label("dropped telemetry");
            let c = if session.dropped_samples_total == 0 {
                OK_GREEN
            } else {
                ERROR_RED
            };
            ui.colored_label(
                c,
                format!(
                    "{} samples ({} reports)",
                    session.dropped_samples_total, session.telemetry_drop_reports
                ),
            );
            ui.end_row();
        });
        // Outside the grid: the frame time changes every frame, and a grid whose column
        // widths change asks egui for one more frame, so a paused window would keep
        // drawing itself.
        let frame = match self.frame_stats_ms() {
            Some((mean, max)) => format!("{mean:.1} / {max:.1} ms (mean / max)"),
            None => "-".into(),
        };
        ui.label(format!("GUI frame (CPU): {frame}"));
    }
}
