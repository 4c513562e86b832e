//! The replay view's results: the recorded and replayed estimates in one plot, and their
//! metrics side by side with Δ.

use super::gains_panel::displayable;
use super::gains_panel::{OK_GREEN, PENDING_AMBER};
use super::replay_view::{Loaded, ReplayResult};
use crate::metrics::Metrics;
use crate::numfmt::num;
use crate::sample::Sample;
use eframe::egui;
use egui::{Color32, RichText};
use egui_plot::{HLine, Legend, Line, LineStyle, Plot, PlotPoints};

const M_COLOURS: [Color32; 2] = [
    Color32::from_rgb(80, 150, 240),
    Color32::from_rgb(245, 150, 60),
];

/// An estimate replayed as recorded within this of the recording's is exact (kg).
pub const EXACT_KG: f64 = 1e-9;

/// The largest |m̂ replayed − m̂ recorded| over two sample runs (kg).
pub fn max_deviation_kg(recorded: &[Sample<2>], replayed: &[Sample<2>]) -> f64 {
    recorded
        .iter()
        .zip(replayed)
        .map(|(a, b)| (a.theta_hat_kg - b.theta_hat_kg).amax())
        .fold(0.0, f64::max)
}

/// Whether a replay as recorded reproduced the recording, and if not, why: the
/// recording's own notes (a late start, a gap) say what the estimator could not know.
pub fn exactness(r: &ReplayResult, notes: &[String]) -> (String, bool) {
    if r.what != "as recorded" {
        return (
            format!("replayed with {}: not the recording's own gains", r.what),
            true,
        );
    }
    if r.max_dev_kg <= EXACT_KG {
        return (
            format!(
                "exact: the recorded gains reproduce the recorded estimates (largest |Δm̂| {} kg)",
                num(r.max_dev_kg)
            ),
            true,
        );
    }
    let why = if notes.is_empty() {
        "the estimator's state at the recording's first sample is not in the file".to_string()
    } else {
        notes.join("; ")
    };
    (
        format!("not exact (largest |Δm̂| {} kg): {why}", num(r.max_dev_kg)),
        false,
    )
}

/// How a row of the metrics table reads link i's figure.
type MetricOf = fn(&Metrics, usize) -> Option<f64>;

/// The recorded and replayed estimates, and their metrics side by side.
pub(super) fn results(ui: &mut egui::Ui, l: &Loaded) {
    let status = match (&l.result, l.busy()) {
        (_, true) => "replaying…".to_string(),
        (Some(Ok(r)), false) => format!("replayed {} in {} ms", r.what, num(r.compute_ms)),
        (Some(Err(e)), false) => format!("replay failed: {e}"),
        (None, false) => String::new(),
    };
    ui.label(RichText::new(displayable(&status)).small());
    if let Some(Ok(r)) = &l.result
        && !l.busy()
    {
        let (text, exact) = exactness(r, &l.rec.notes);
        let colour = if exact { OK_GREEN } else { PENDING_AMBER };
        ui.colored_label(colour, RichText::new(displayable(&text)).small());
    }
    let truth = l.rec.theta_true_kg;
    let replayed = match &l.result {
        Some(Ok(r)) => Some(r),
        _ => None,
    };
    Plot::new("replay-estimates")
        .height(260.0)
        .legend(Legend::default().position(egui_plot::Corner::RightBottom))
        .x_axis_label("t (s)")
        .y_axis_label("mass estimate (kg)")
        .show(ui, |plot| {
            for i in 0..2 {
                let c = M_COLOURS[i];
                plot.add(
                    Line::new(
                        format!("m{} estimate, recorded", i + 1),
                        PlotPoints::from(l.recorded_curves[i].clone()),
                    )
                    .color(c.gamma_multiply(0.45))
                    .width(3.0),
                );
                if let Some(r) = replayed {
                    plot.add(
                        Line::new(
                            format!("m{} estimate, replayed", i + 1),
                            PlotPoints::from(r.curves[i].clone()),
                        )
                        .color(c)
                        .width(1.5),
                    );
                }
                plot.add(
                    HLine::new(format!("M{} true", i + 1), truth[i])
                        .color(c)
                        .style(LineStyle::dashed_dense()),
                );
            }
        });
    let rows: [(&str, MetricOf); 3] = [
        ("E_IAE mass (kg)", |m, i| m.iae_mass_kg.get(i).copied()),
        ("entered 2% at (s)", |m, i| {
            m.time_to_2pct_s.get(i).copied().flatten()
        }),
        ("final estimate (kg)", |m, i| {
            m.final_theta_hat_kg.get(i).copied()
        }),
    ];
    egui::Grid::new("replay-metrics")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            ui.label(RichText::new("recorded").strong());
            ui.label(RichText::new("replayed").strong());
            ui.label(RichText::new("Δ").strong());
            ui.end_row();
            for (name, get) in rows {
                for i in 0..2 {
                    let a = get(&l.recorded_metrics, i);
                    let b = replayed.and_then(|r| get(&r.metrics, i));
                    side_by_side_row(ui, &format!("{name}, link {}", i + 1), a, b);
                }
            }
            let a = l.recorded_metrics.max_cond_w_after_5s;
            let b = replayed.and_then(|r| r.metrics.max_cond_w_after_5s);
            side_by_side_row(ui, "max cond(W) after 5 s", a, b);
        });
}

/// One row: its name, recorded, replayed and Δ ("not reached" or "—" where a figure is
/// missing).
fn side_by_side_row(ui: &mut egui::Ui, name: &str, a: Option<f64>, b: Option<f64>) {
    let show = |x: Option<f64>| x.map_or("not reached".to_string(), num);
    ui.label(name);
    ui.label(show(a));
    ui.label(show(b));
    ui.label(match (a, b) {
        (Some(a), Some(b)) => num(b - a),
        _ => "—".into(),
    });
    ui.end_row();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(what: &str, max_dev_kg: f64) -> ReplayResult {
        ReplayResult {
            metrics: crate::metrics::MetricsAccumulator::<2>::new(
                1e-3,
                crate::model::VecN::<2>::zeros(),
            )
            .finish(),
            curves: Default::default(),
            compute_ms: 1.0,
            what: what.into(),
            max_dev_kg,
        }
    }

    #[test]
    fn a_replay_as_recorded_says_exact_or_why_not() {
        let (text, exact) = exactness(&result("as recorded", 0.0), &[]);
        assert!(exact && text.starts_with("exact"), "{text}");
        let late =
            "the recording starts 523 s into its run: the estimator state before it is unknown";
        let (text, exact) = exactness(&result("as recorded", 0.106), &[late.to_string()]);
        assert!(!exact, "{text}");
        assert!(
            text.contains("not exact") && text.contains("523 s into its run"),
            "{text}"
        );
        let (text, _) = exactness(&result("ω1 = 4", 0.2), &[]);
        assert!(text.contains("ω1 = 4") && !text.contains("exact"), "{text}");
    }
}
