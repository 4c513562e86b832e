//! The sweep panel's plots: with one gain, a line of the shown metric over the gain; with
//! two, a heat map with its colour bar and the live gains marked; and always the scatter
//! of summed mass E_IAE against summed chattering with the Pareto front drawn. Hovering
//! shows a point's metrics; a click selects it. Reads a [`SweepResult`]; changes nothing
//! but the selection it returns.

use super::sweep_result::{Shown, SweepResult};
use crate::numfmt::num;
use crate::sweep::{PointSummary, Status, pareto_front};
use eframe::egui::{self, Color32, RichText};
use egui_plot::{
    GridInput, GridMark, Heatmap, Line, MarkerShape, Plot, PlotPoint, PlotPoints, Points, Polygon,
    VLine,
};

/// The viridis colour map's stops (dark = low = better).
const VIRIDIS: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];
/// Cells without a value (a fault, a rejection).
pub const NO_VALUE_GREY: Color32 = Color32::from_rgb(90, 90, 90);
const SELECTED: Color32 = Color32::from_rgb(255, 80, 80);
const LIVE: Color32 = Color32::WHITE;
const FRONT: Color32 = Color32::from_rgb(255, 170, 0);

/// The colour of `t` in [0, 1] on the viridis map.
pub fn viridis(t: f64) -> Color32 {
    let t = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (t.floor() as usize).min(VIRIDIS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * f).round() as u8;
    Color32::from_rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Tooltip text for one point: its gains, rank and every mean metric.
pub fn point_text(result: &SweepResult, p: &PointSummary) -> String {
    let mut lines = vec![result.setting(&p.values)];
    match p.status {
        Status::Ok => {
            lines.push(format!(
                "rank {} of {}{}",
                p.rank,
                result.points.len(),
                if p.pareto {
                    ", on the Pareto front"
                } else {
                    ""
                }
            ));
            lines.push(format!("objective {}", opt(p.objective)));
            for (name, v) in crate::sweep::METRICS.iter().zip(&p.metrics) {
                lines.push(format!("{name} {}", opt(*v)));
            }
        }
        other => lines.push(format!("{}: {}", other.name(), p.message)),
    }
    lines.join("\n")
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_else(|| "—".into())
}

/// Grid marks at the cell centres 0.5, 1.5, … (the heat map's gain values): every cell
/// up to 12 cells, else about 10 marks.
fn cell_marks(n: usize) -> impl Fn(GridInput) -> Vec<GridMark> {
    move |_: GridInput| {
        let step = if n <= 12 { 1 } else { n.div_ceil(10) };
        (0..n)
            .step_by(step)
            .map(|i| GridMark {
                value: i as f64 + 0.5,
                step_size: 1.0,
            })
            .collect()
    }
}

/// The heat map of the shown metric over two gains. Returns the clicked point.
pub fn heat_map(
    ui: &mut egui::Ui,
    result: &SweepResult,
    shown: Shown,
    selected: Option<usize>,
    live_values: &[f64],
) -> Option<usize> {
    let (nx, ny) = (result.grid[0].len(), result.grid[1].len());
    let mut values = Vec::with_capacity(nx * ny);
    for row in 0..ny {
        for col in 0..nx {
            let v = result
                .point_at(&[col, row])
                .and_then(|i| result.shown(&result.points[i], shown));
            values.push(v.unwrap_or(f64::NAN));
        }
    }
    let (lo, hi) = result.shown_range(shown);
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    ui.label(
        RichText::new(format!(
            "heat map: {} over {} × {} (dark is lower: better)",
            shown.label(&result.objective),
            result.names[0],
            result.names[1]
        ))
        .strong(),
    );
    let mut clicked = None;
    ui.horizontal(|ui| {
        let size = egui::vec2((ui.available_width() - 90.0).max(200.0), 300.0);
        let gx = result.grid[0].clone();
        let gy = result.grid[1].clone();
        let heat = Heatmap::new(values.clone(), nx)
            .custom_mapping(Box::new(move |v| {
                if v.is_finite() {
                    viridis((v - lo) / span)
                } else {
                    NO_VALUE_GREY
                }
            }))
            .show_labels(nx * ny <= 64)
            .formatter(Box::new(
                |v| if v.is_finite() { num(v) } else { "—".into() },
            ))
            .name("heat map");
        let live = result.live_cell(live_values);
        let sel = selected.and_then(|i| result.cell_of(&result.points[i]));
        let response = Plot::new("sweep-heat-map")
            .width(size.x)
            .height(size.y)
            .x_axis_label(result.names[0].clone())
            .y_axis_label(result.names[1].clone())
            .x_grid_spacer(cell_marks(nx))
            .y_grid_spacer(cell_marks(ny))
            .x_axis_formatter(move |m, _| index_label(&gx, m.value))
            .y_axis_formatter(move |m, _| index_label(&gy, m.value))
            .show_x(false)
            .show_y(false)
            .allow_scroll(false)
            .allow_zoom(false)
            .allow_drag(false)
            .show(ui, |plot| {
                plot.heatmap(heat);
                if let Some((x, y)) = live {
                    plot.points(
                        Points::new("live gains", vec![[x, y]])
                            .shape(MarkerShape::Cross)
                            .radius(9.0)
                            .color(LIVE),
                    );
                }
                if let Some((c, r)) = sel {
                    let (x, y) = (c as f64, r as f64);
                    let corners = vec![[x, y], [x + 1.0, y], [x + 1.0, y + 1.0], [x, y + 1.0]];
                    plot.polygon(
                        Polygon::new("selected", PlotPoints::from(corners))
                            .stroke(egui::Stroke::new(3.0, SELECTED))
                            .fill_color(Color32::TRANSPARENT),
                    );
                }
                plot.pointer_coordinate()
            });
        let cell = response.inner.and_then(|p: PlotPoint| {
            let (c, r) = (p.x.floor(), p.y.floor());
            (c >= 0.0 && r >= 0.0 && (c as usize) < nx && (r as usize) < ny)
                .then(|| result.point_at(&[c as usize, r as usize]))
                .flatten()
        });
        if let Some(i) = cell {
            if response.response.clicked() {
                clicked = Some(i);
            }
            response
                .response
                .on_hover_text_at_pointer(point_text(result, &result.points[i]));
        }
        colour_bar(ui, lo, hi, size.y);
    });
    if result.live_cell(live_values).is_none() {
        ui.label(
            RichText::new(format!(
                "the live gains ({}) are outside the swept ranges",
                result.setting(live_values)
            ))
            .weak(),
        );
    }
    clicked
}

/// The gain value of a cell-centre mark.
fn index_label(grid: &[f64], mark: f64) -> String {
    let i = (mark - 0.5).round();
    if i >= 0.0 && (i as usize) < grid.len() && (mark - 0.5 - i).abs() < 1e-6 {
        num(grid[i as usize])
    } else {
        String::new()
    }
}

/// A vertical colour bar from `lo` (bottom) to `hi` (top) with its labels.
fn colour_bar(ui: &mut egui::Ui, lo: f64, hi: f64, height: f32) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(80.0, height), egui::Sense::hover());
    let bar = egui::Rect::from_min_size(
        rect.min + egui::vec2(4.0, 10.0),
        egui::vec2(16.0, height - 40.0),
    );
    let painter = ui.painter_at(rect);
    let steps = 48;
    for s in 0..steps {
        let t0 = s as f32 / steps as f32;
        let t1 = (s + 1) as f32 / steps as f32;
        let y0 = bar.bottom() - t1 * bar.height();
        let y1 = bar.bottom() - t0 * bar.height();
        painter.rect_filled(
            egui::Rect::from_x_y_ranges(bar.x_range(), y0..=y1),
            0.0,
            viridis(((t0 + t1) / 2.0) as f64),
        );
    }
    let text = ui.visuals().text_color();
    let font = egui::FontId::proportional(11.0);
    for (t, v) in [(0.0, lo), (0.5, (lo + hi) / 2.0), (1.0, hi)] {
        painter.text(
            egui::pos2(bar.right() + 4.0, bar.bottom() - t * bar.height()),
            egui::Align2::LEFT_CENTER,
            num(v),
            font.clone(),
            text,
        );
    }
    painter.rect_filled(
        egui::Rect::from_min_size(
            egui::pos2(bar.left(), rect.bottom() - 8.0),
            egui::vec2(8.0, 8.0),
        ),
        0.0,
        NO_VALUE_GREY,
    );
    painter.text(
        egui::pos2(bar.left() + 12.0, rect.bottom() - 4.0),
        egui::Align2::LEFT_CENTER,
        "no value",
        font,
        text,
    );
}

/// x of a gain value on the plot: log10 for a log axis.
fn axis_x(result: &SweepResult, v: f64) -> f64 {
    if result.log[0] { v.log10() } else { v }
}

/// The line of the shown metric over one gain. Returns the clicked point.
pub fn line_plot(
    ui: &mut egui::Ui,
    result: &SweepResult,
    shown: Shown,
    selected: Option<usize>,
    live_values: &[f64],
) -> Option<usize> {
    ui.label(
        RichText::new(format!(
            "{} over {} (lower is better)",
            shown.label(&result.objective),
            result.names[0]
        ))
        .strong(),
    );
    let mut pts: Vec<(f64, f64, usize)> = result
        .points
        .iter()
        .enumerate()
        .filter_map(|(i, p)| Some((axis_x(result, p.values[0]), result.shown(p, shown)?, i)))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let log = result.log[0];
    let response = Plot::new("sweep-line")
        .height(300.0)
        .allow_scroll(false)
        .x_axis_label(result.names[0].clone())
        .x_axis_formatter(move |m, _| num(if log { 10f64.powf(m.value) } else { m.value }))
        .show_x(false)
        .show_y(false)
        .show(ui, |plot| {
            let xy: Vec<[f64; 2]> = pts.iter().map(|&(x, y, _)| [x, y]).collect();
            plot.line(Line::new(
                shown.label(&result.objective),
                PlotPoints::from(xy.clone()),
            ));
            plot.points(Points::new("points", xy).radius(3.0));
            if let Some(&v) = live_values.first().filter(|v| v.is_finite()) {
                plot.vline(VLine::new("live gain", axis_x(result, v)).color(LIVE));
            }
            ring_selected(plot, &pts, selected, 7.0);
            let pointer = plot.pointer_coordinate()?;
            nearest(plot, &pts, pointer)
        });
    pick(ui, result, response)
}

/// A ring of `radius_px` around the selected point, if it is among `pts`.
fn ring_selected(
    plot: &mut egui_plot::PlotUi,
    pts: &[(f64, f64, usize)],
    selected: Option<usize>,
    radius_px: f32,
) {
    if let Some(i) = selected
        && let Some(&(x, y, _)) = pts.iter().find(|p| p.2 == i)
    {
        plot.points(
            Points::new("selected", vec![[x, y]])
                .radius(radius_px)
                .filled(false)
                .color(SELECTED),
        );
    }
}

/// The point nearest the pointer within 12 px.
fn nearest(
    plot: &egui_plot::PlotUi,
    pts: &[(f64, f64, usize)],
    pointer: PlotPoint,
) -> Option<usize> {
    let at = plot.screen_from_plot(pointer);
    pts.iter()
        .map(|&(x, y, i)| (plot.screen_from_plot(PlotPoint::new(x, y)).distance(at), i))
        .filter(|(d, _)| *d <= 12.0)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, i)| i)
}

fn pick(
    _ui: &mut egui::Ui,
    result: &SweepResult,
    response: egui_plot::PlotResponse<Option<usize>>,
) -> Option<usize> {
    let hovered = response.inner?;
    let clicked = response.response.clicked();
    response
        .response
        .on_hover_text_at_pointer(point_text(result, &result.points[hovered]));
    clicked.then_some(hovered)
}

/// The scatter of summed mass E_IAE against summed chattering (log), the Pareto front as
/// a line, the gains the sweep started from and the selection marked. Returns the clicked point.
pub fn pareto_scatter(
    ui: &mut egui::Ui,
    result: &SweepResult,
    selected: Option<usize>,
) -> Option<usize> {
    ui.label(
        RichText::new(
            "summed mass E_IAE (kg) against summed chattering (N·m/s, log); Pareto front in orange",
        )
        .strong(),
    );
    let xy = |p: &PointSummary| Some((p.iae_mass_sum()?, p.chatter_sum()?.max(1e-12).log10()));
    let pts: Vec<(f64, f64, usize)> = result
        .points
        .iter()
        .enumerate()
        .filter_map(|(i, p)| xy(p).map(|(x, y)| (x, y, i)))
        .collect();
    let front: Vec<[f64; 2]> = pareto_front(&result.points)
        .into_iter()
        .filter_map(|p| xy(p).map(|(x, y)| [x, y]))
        .collect();
    let response = Plot::new("sweep-pareto")
        .height(260.0)
        .allow_scroll(false)
        .x_axis_label("Σ E_IAE(M) (kg)")
        .y_axis_label("Σ chattering (N·m/s)")
        .y_axis_formatter(|m, _| num(10f64.powf(m.value)))
        .show_x(false)
        .show_y(false)
        .show(ui, |plot| {
            let all: Vec<[f64; 2]> = pts.iter().map(|&(x, y, _)| [x, y]).collect();
            plot.points(Points::new("points", all).radius(3.0));
            plot.line(
                Line::new("Pareto front", PlotPoints::from(front.clone()))
                    .color(FRONT)
                    .width(2.0),
            );
            plot.points(Points::new("front", front.clone()).radius(4.5).color(FRONT));
            if let Some((x, y)) = result.baseline.as_ref().and_then(xy) {
                plot.points(
                    Points::new("gains at the start", vec![[x, y]])
                        .shape(MarkerShape::Cross)
                        .radius(8.0)
                        .color(LIVE),
                );
            }
            ring_selected(plot, &pts, selected, 8.0);
            let pointer = plot.pointer_coordinate()?;
            nearest(plot, &pts, pointer)
        });
    pick(ui, result, response)
}
