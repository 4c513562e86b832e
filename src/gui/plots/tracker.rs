//! The crosshair readout, as PlotJuggler's tracker gives it: while the pointer is over
//! any plot, every plot shows a vertical line at the hovered time, a dot on each drawn
//! trace, and a box beside the line with each trace's value at the stored sample
//! nearest that time (the sample itself, not the envelope or the moving mean).

use super::defs::{PLOTS, PlotDef};
use super::{log_label, sig3};
use crate::gui::history::{HistoryRow, SERIES_COUNT};
use crate::gui::session::Session;
use eframe::egui;
use egui::{Align2, Color32, FontId, Pos2, Rect, Stroke};
use egui_plot::{PlotPoint, PlotTransform};

/// One trace's value at the readout's time.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceValue {
    pub name: &'static str,
    /// In the plot's units (for a log plot, the value itself, not its log).
    pub value: f64,
    /// As the box shows it, e.g. "τ1 = 3.21 N·m".
    pub text: String,
    pub colour: Color32,
    /// Where the plot draws it (its log10 on a log plot).
    plotted: f64,
}

/// The readout of one plot.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotReadout {
    pub plot_id: &'static str,
    pub values: Vec<TraceValue>,
}

/// The readout at one time, across every plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Readout {
    /// The session time of the sample read (s).
    pub t_s: f64,
    /// Its epoch and time within it (the time a CSV export of the epoch shows).
    pub epoch: u32,
    pub t_epoch_s: f64,
    /// In the order of [`PLOTS`].
    pub plots: Vec<PlotReadout>,
}

/// The hovered session time and the time one pixel spans there (s), from the plots'
/// responses this frame.
pub(super) fn hovered_t_s(plots: &[(PlotTransform, egui::Response)]) -> Option<(f64, f64)> {
    plots.iter().find_map(|(transform, response)| {
        let pos = response.hover_pos()?;
        let px_s = transform.dvalue_dpos()[0].abs();
        transform
            .frame()
            .contains(pos)
            .then(|| (transform.value_from_position(pos).x, px_s))
    })
}

/// The values of every drawn trace at the sample nearest `t_s`, if a sample is drawn
/// within a few pixels (`px_s` each) of it: none past the newest drawn time `end_s` or
/// before the oldest stored one, where the plots show nothing.
pub(super) fn readout(
    session: &Session,
    hidden: &[bool; SERIES_COUNT],
    (t_s, px_s): (f64, f64),
    end_s: f64,
) -> Option<Readout> {
    let row = session.history.nearest_row(t_s.min(end_s))?;
    if (row.t_session_s - t_s).abs() > 3.0 * px_s {
        return None;
    }
    let plots = PLOTS
        .iter()
        .map(|def| PlotReadout {
            plot_id: def.id,
            values: plot_values(def, &row, session, hidden),
        })
        .collect();
    Some(Readout {
        t_s: row.t_session_s,
        epoch: row.epoch,
        t_epoch_s: row.t_epoch_s,
        plots,
    })
}

fn plot_values(
    def: &PlotDef,
    row: &HistoryRow,
    session: &Session,
    hidden: &[bool; SERIES_COUNT],
) -> Vec<TraceValue> {
    let unit = if def.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", def.unit)
    };
    def.traces
        .iter()
        .filter(|t| !hidden[t.series as usize] && crate::gui::twin_view::drawn(t, session))
        .map(|t| {
            let plotted = f64::from(row.values[t.series as usize]);
            let (value, shown) = if def.is_log() {
                (10f64.powf(plotted), log_label(plotted))
            } else {
                (plotted, sig3(plotted))
            };
            TraceValue {
                name: t.name,
                value,
                text: format!("{} = {shown}{unit}", t.name),
                colour: t.colour,
                plotted,
            }
        })
        .collect()
}

/// Draws the line, the dots and the box on each plot (`frames` and the marker labels
/// drawn on each, `labels`, in the order of [`PLOTS`]).
pub(super) fn paint(
    ui: &egui::Ui,
    frames: &[PlotTransform],
    labels: &[(Rect, Vec<(String, Rect)>)],
    readout: &Readout,
) {
    let line = Stroke::new(1.0, ui.visuals().weak_text_color());
    let font = FontId::proportional(11.0);
    for (i, (transform, plot)) in frames.iter().zip(&readout.plots).enumerate() {
        let frame = *transform.frame();
        let below_labels = labels.get(i).map_or(frame.top(), |(_, drawn)| {
            drawn
                .iter()
                .map(|(_, r)| r.bottom())
                .fold(frame.top(), f32::max)
        }) + 4.0;
        let x = transform.position_from_point_x(readout.t_s);
        if !(frame.left()..=frame.right()).contains(&x) {
            continue;
        }
        let painter = ui.painter().with_clip_rect(frame.intersect(ui.clip_rect()));
        painter.vline(x, frame.y_range(), line);
        for v in &plot.values {
            let p = transform.position_from_point(&PlotPoint::new(readout.t_s, v.plotted));
            if frame.contains(p) {
                painter.circle_filled(p, 3.0, v.colour);
            }
        }
        let time = format!("t = {:.3} s", readout.t_s);
        let lines: Vec<(String, Color32)> = std::iter::once((time, ui.visuals().text_color()))
            .chain(plot.values.iter().map(|v| (v.text.clone(), v.colour)))
            .collect();
        paint_box(
            &painter,
            (frame, below_labels),
            x,
            &lines,
            &font,
            ui.visuals(),
        );
    }
}

/// The box beside the line, on the side with more room, near the top of the frame.
fn paint_box(
    painter: &egui::Painter,
    (frame, below_labels): (Rect, f32),
    x: f32,
    lines: &[(String, Color32)],
    font: &FontId,
    visuals: &egui::Visuals,
) {
    let row_h = painter.fonts_mut(|f| f.row_height(font)) + 1.0;
    let width = lines
        .iter()
        .map(|(t, _)| {
            painter
                .layout_no_wrap(t.clone(), font.clone(), Color32::WHITE)
                .size()
                .x
        })
        .fold(0.0, f32::max);
    let size = egui::vec2(width + 8.0, row_h * lines.len() as f32 + 4.0);
    let left_side = x > frame.center().x;
    let min_x = if left_side { x - 6.0 - size.x } else { x + 6.0 };
    // Below the change markers' labels along the top, where it fits.
    let top = if below_labels + size.y < frame.bottom() {
        below_labels
    } else {
        frame.top() + 4.0
    };
    let rect = Rect::from_min_size(Pos2::new(min_x, top), size);
    let bg = visuals.extreme_bg_color.gamma_multiply(0.9);
    painter.rect_filled(rect, 3.0, bg);
    painter.rect_stroke(
        rect,
        3.0,
        Stroke::new(1.0, visuals.weak_text_color()),
        egui::StrokeKind::Inside,
    );
    for (i, (text, colour)) in lines.iter().enumerate() {
        painter.text(
            rect.min + egui::vec2(4.0, 2.0 + i as f32 * row_h),
            Align2::LEFT_TOP,
            text,
            font.clone(),
            *colour,
        );
    }
}
