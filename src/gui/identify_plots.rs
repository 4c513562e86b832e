//! The identification's two plots: the recorded against the fitted torque per joint (the
//! fit's windows, as bucket means), and the held-out validation's q per joint (recorded,
//! identified arm, nominal arm). Reads an [`Identified`]; changes nothing.

use crate::identify::Identified;
use eframe::egui::{self, Color32};
use egui_plot::{Line, LineStyle, Plot, PlotPoints};

/// Points per curve: a 10-minute session has 300 000 windows, which no frame can draw.
const CURVE_POINTS: usize = 600;
const JOINT_COLOURS: [Color32; 2] = [
    Color32::from_rgb(90, 170, 255),
    Color32::from_rgb(255, 140, 60),
];
const NOMINAL_GREY: Color32 = Color32::from_rgb(150, 150, 150);

/// One curve: (t s, value) points.
type Curve = Vec<[f64; 2]>;

/// The plots' curves, computed once per result.
#[derive(Debug, Clone, Default)]
pub struct IdentifyCurves {
    /// Per joint: recorded and fitted torque (N·m).
    pub torque: [(Curve, Curve); 2],
    /// Per joint: recorded, identified and nominal q (°).
    pub q: [(Curve, Curve, Curve); 2],
}

/// Bucket means of `points` (t, a, b, …) picked by `f`, at most [`CURVE_POINTS`].
fn buckets<T>(points: &[T], t: impl Fn(&T) -> f64, f: impl Fn(&T) -> f64) -> Curve {
    let per = points.len().div_ceil(CURVE_POINTS).max(1);
    points
        .chunks(per)
        .map(|c| {
            let n = c.len() as f64;
            [
                c.iter().map(&t).sum::<f64>() / n,
                c.iter().map(&f).sum::<f64>() / n,
            ]
        })
        .collect()
}

impl IdentifyCurves {
    pub fn of(ident: &Identified) -> Self {
        let torque = std::array::from_fn(|j| {
            let p = &ident.torque.points[j];
            (buckets(p, |x| x.0, |x| x.1), buckets(p, |x| x.0, |x| x.2))
        });
        let q = std::array::from_fn(|j| {
            let empty = Vec::new();
            let p = ident
                .validation
                .as_ref()
                .map_or(&empty, |v| &v.trace.points[j]);
            (
                buckets(p, |x| x.0, |x| x.1),
                buckets(p, |x| x.0, |x| x.2),
                buckets(p, |x| x.0, |x| x.3),
            )
        });
        Self { torque, q }
    }
}

fn line(name: String, c: &Curve, colour: Color32, style: LineStyle) -> Line<'static> {
    Line::new(name, PlotPoints::from(c.clone()))
        .color(colour)
        .style(style)
}

/// The two plots side by side, `height` points tall.
pub fn plots(ui: &mut egui::Ui, curves: &IdentifyCurves, height: f32) {
    let dashed = LineStyle::Dashed { length: 6.0 };
    ui.columns(2, |cols| {
        // The key in words: a legend covers most of a plot this size.
        cols[0].label("Torque per window: recorded solid, fitted dashed; joint 1 blue, 2 orange");
        Plot::new("identify-torque")
            .height(height)
            .allow_scroll(false)
            .x_axis_label("t (s)")
            .y_axis_label("τ (N·m)")
            .show(&mut cols[0], |plot| {
                for (j, (rec, fit)) in curves.torque.iter().enumerate() {
                    let c = JOINT_COLOURS[j];
                    let n = j + 1;
                    plot.line(line(
                        format!("joint {n} recorded"),
                        rec,
                        c,
                        LineStyle::Solid,
                    ));
                    plot.line(line(format!("joint {n} fitted"), fit, c, dashed));
                }
            });
        cols[1].label("Held-out q: recorded solid, identified dashed, nominal arm grey");
        Plot::new("identify-validation")
            .height(height)
            .allow_scroll(false)
            .x_axis_label("t (s)")
            .y_axis_label("q (°)")
            .show(&mut cols[1], |plot| {
                let solid = LineStyle::Solid;
                // The nominal arm's first, behind: its predictions scatter widely.
                for (j, (_, _, nominal)) in curves.q.iter().enumerate() {
                    let name = format!("joint {} nominal", j + 1);
                    plot.line(line(name, nominal, NOMINAL_GREY, solid).width(1.0));
                }
                for (j, (rec, ident, _)) in curves.q.iter().enumerate() {
                    let c = JOINT_COLOURS[j];
                    let n = j + 1;
                    plot.line(line(format!("joint {n} recorded"), rec, c, solid));
                    plot.line(line(format!("joint {n} identified"), ident, c, dashed));
                }
            });
    });
}
