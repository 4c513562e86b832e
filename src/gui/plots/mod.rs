//! The centre plots (egui_plot): tracking, error, masses, torque, cond(W), λmin(W), R and
//! WΘ̂ − N, on linked time axes with follow mode, a frozen view, zoom/pan, a legend row
//! above each plot (click to hide a trace), and gain changes, resets, the E-STOP and
//! faults as labelled vertical markers on every plot.
//!
//! Chattering series are drawn as a light min/max envelope with their moving mean on top
//! (`band.rs`, the mean's point count in `density.rs`); smooth ones as lines, or as their
//! envelope where a pixel column spans more than a few pixels (zoomed out, a line would
//! zig-zag over the whole band); a pinned A/B reference as pale ghost lines
//! (`ghost_lines.rs`); each plot's title and legend row in `header.rs`. Reads only the
//! [`History`], the gain log, the fault log and the reference of the [`Session`]; each
//! frame draws about one column per pixel per trace, so a 10-minute window costs about
//! what a 10-second one does.

pub mod band;
pub mod defs;
pub mod density;
mod ghost_lines;
mod header;
pub mod markers;
pub mod ticks;
mod toolbar;
pub mod tracker;

pub use toolbar::VIEW_MENU_LABEL;

pub use defs::{JOINT1, JOINT2};

use super::history::{Decimated, History, SERIES_COUNT, Series};
use super::session::Session;
use band::Band;
use defs::{COND_WARN, Extra, PLOTS, PlotDef, Style};
use eframe::egui;
use egui::{Color32, Rect};
use egui_plot::{HLine, HoverPosition, Line, LineStyle, Plot, PlotPoint, PlotPoints};
use markers::Marker;

/// cond(W) above this means too little excitation (the paper's Fig. 8 reading).
pub const COND_W_THRESHOLD: f64 = 200.0;
/// The default follow window (s).
pub const DEFAULT_WINDOW_S: f64 = 20.0;
/// The default window of the moving mean drawn over chattering series (s).
pub const DEFAULT_MEAN_WINDOW_S: f64 = 0.1;
/// The envelope's opacity (of 255).
pub const BAND_ALPHA: u8 = 70;
/// Envelope columns are this wide (pixels): a software rasteriser shades 4×4 blocks, so
/// narrower columns cost up to eight times the band's area.
pub const BAND_COLUMN_PX: f32 = 4.0;
/// A smooth trace is drawn as its envelope when more than this share of its columns
/// span more than [`THICK_COLUMN_PX`].
const THICK_SHARE: f64 = 0.2;
const THICK_COLUMN_PX: f32 = 3.0;
/// Height of the title and legend row above each plot (points).
const HEADER_H: f32 = 20.0;

/// The plots and their view state.
pub struct PlotsPanel {
    /// Keep the newest `window_s` in view.
    pub follow: bool,
    pub window_s: f64,
    /// The moving mean over chattering series (s), "mean over 0.1 s".
    pub mean_window_s: f64,
    /// Frozen view: draw only data up to this session time while the run goes on.
    pub frozen_at_s: Option<f64>,
    /// Traces hidden from their legend row, by series.
    pub hidden: [bool; SERIES_COUNT],
    /// The x range shown last frame (s).
    view: (f64, f64),
    /// Set every plot's x range on the next frame.
    pending_x: Option<(f64, f64)>,
    bands: Vec<Decimated>,
    /// Each plot's y scale in the last frame (pixels per unit), by plot index.
    y_px_per_unit: [f32; PLOTS.len()],
    /// Points handed to egui_plot in the last frame (all series).
    pub last_points_drawn: usize,
    /// The mean's window in the last frame (wider than asked when a pixel column is).
    pub mean_window_shown_s: f64,
    /// The marker labels drawn in the last frame, per plot: (frame, labels).
    pub last_labels: Vec<(Rect, Vec<(String, Rect)>)>,
    /// Where the plots were on screen in the last frame (the PNG export's crop).
    pub plots_rect: Option<Rect>,
    /// The pinned reference's ghost line per series this frame (empty: none).
    ghosts: Vec<Vec<PlotPoint>>,
    /// Ghost points handed to egui_plot in the last frame.
    pub last_ghost_points: usize,
    /// The plot titles that did not fit their header in the last frame (drawn cut, "…").
    pub last_titles_cut: Vec<&'static str>,
    /// The crosshair readout on every plot while the pointer is over one (View menu).
    pub tracker: bool,
    /// The readout drawn in the last frame (none: no plot hovered, or the tracker off).
    pub last_readout: Option<tracker::Readout>,
}

impl Default for PlotsPanel {
    fn default() -> Self {
        Self {
            follow: true,
            window_s: DEFAULT_WINDOW_S,
            mean_window_s: DEFAULT_MEAN_WINDOW_S,
            frozen_at_s: None,
            hidden: [false; SERIES_COUNT],
            view: (0.0, DEFAULT_WINDOW_S),
            pending_x: None,
            y_px_per_unit: [0.0; PLOTS.len()],
            bands: (0..SERIES_COUNT).map(|_| Decimated::default()).collect(),
            last_points_drawn: 0,
            mean_window_shown_s: DEFAULT_MEAN_WINDOW_S,
            last_labels: Vec::new(),
            plots_rect: None,
            ghosts: (0..SERIES_COUNT).map(|_| Vec::new()).collect(),
            last_titles_cut: Vec::new(),
            last_ghost_points: 0,
            tracker: true,
            last_readout: None,
        }
    }
}

/// `x` with three significant digits, e.g. 0.0316, 1.52, 104.
pub fn sig3(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{x:.decimals$}")
}

fn log_label(v: f64) -> String {
    sig3(10f64.powf(v))
}

/// "mean over 0.1 s".
pub fn mean_label(window_s: f64) -> String {
    format!("mean over {} s", super::style::sig4(window_s))
}

/// A colour at the envelope's opacity.
fn translucent(c: Color32, alpha: u8) -> Color32 {
    Color32::from_rgba_unmultiplied(c.r(), c.g(), c.b(), alpha)
}

impl PlotsPanel {
    /// The time range the plots showed in the last frame (s, session time).
    pub fn view_s(&self) -> (f64, f64) {
        self.view
    }

    /// Shows the whole stored history (up to 10 minutes) and leaves follow mode.
    pub fn show_all(&mut self, history: &History) {
        self.follow = false;
        let range = (
            history.oldest_t_s(),
            history.latest_t_s().max(history.oldest_t_s() + 1.0),
        );
        self.pending_x = Some(range);
        self.view = range;
    }

    /// The x range to show this frame.
    fn x_range(&self, history: &History) -> (f64, f64) {
        let end = self.frozen_at_s.unwrap_or_else(|| history.latest_t_s());
        if self.follow {
            let start = history.oldest_t_s();
            if end - start < self.window_s {
                (start, start + self.window_s)
            } else {
                (end - self.window_s, end)
            }
        } else {
            self.pending_x.unwrap_or(self.view)
        }
    }

    /// Decimates every drawn series over `[q0, q1]` into about `columns` columns.
    fn decimate(&mut self, history: &History, (q0, q1): (f64, f64), plot_px: f32, twin: bool) {
        self.last_points_drawn = 0;
        let columns = |px: f32| ((plot_px / px).max(2.0)) as usize;
        let column_s = (q1 - q0) / columns(BAND_COLUMN_PX) as f64;
        for def in &PLOTS {
            for t in def.traces.iter().filter(|t| twin || t.style != Style::Twin) {
                let k = t.series as usize;
                // A smooth trace's line is the mean of each column.
                let window_s = if t.style == Style::Band {
                    self.mean_window_s
                } else {
                    0.0
                };
                let per = density::mean_points_per_column(t.style, column_s, self.mean_window_s);
                history.decimate_band(
                    t.series,
                    (q0, q1),
                    (columns(BAND_COLUMN_PX), per),
                    window_s,
                    &mut self.bands[k],
                );
                self.last_points_drawn += self.bands[k].points();
                if t.style == Style::Band {
                    self.mean_window_shown_s = self.bands[k].mean_window_s;
                }
            }
        }
    }

    /// The toolbar (with `extra` widgets in it, e.g. the Export menu) and the plots.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        session: &Session,
        extra: impl FnOnce(&mut egui::Ui, &Session),
    ) {
        self.toolbar(ui, session, extra);
        self.last_titles_cut.clear();
        let history = &session.history;
        let end = self.frozen_at_s.unwrap_or_else(|| history.latest_t_s());
        let (x0, x1) = self.x_range(history);
        let span = (x1 - x0).max(1e-3);
        let gap = ui.spacing().item_spacing;
        let col_w = ((ui.available_width() - gap.x) / 2.0).max(80.0);
        let (q0, q1) = (x0 - 0.02 * span, (x1 + 0.02 * span).min(end));
        // The pixels the decimated range covers (less than the plot's width while the
        // history does not fill the view), so columns keep their width in pixels.
        let plot_px = (col_w - 40.0) * ui.pixels_per_point() * ((q1 - q0) / span).max(0.0) as f32;
        self.decimate(
            history,
            (q0, q1),
            plot_px,
            super::twin_view::twin_runs(session),
        );
        self.ghost_lines(session, (q0, q1), plot_px);
        // Up to the view's right edge: a fault at the newest sample is still marked.
        let markers = markers::collect(session, q0, x1 + 0.02 * span);
        let rows = PLOTS.len().div_ceil(2);
        let row_h =
            ((ui.available_height() - rows as f32 * (HEADER_H + gap.y)) / rows as f32).max(60.0);
        let set_x = self.follow || self.pending_x.is_some();
        let mut interacted = false;
        let mut new_view = None;
        let mut double_clicked = false;
        let mut labels = Vec::new();
        let mut hovered = Vec::with_capacity(PLOTS.len());
        // Each plot in a cell of its own, clipped to it: nothing can push a neighbour
        // out of the panel, whatever the window's size.
        let top_left = ui.cursor().min;
        let cell_h = HEADER_H + row_h;
        for (index, def) in PLOTS.iter().enumerate() {
            let (r, c) = (index / 2, index % 2);
            let min =
                top_left + egui::vec2(c as f32 * (col_w + gap.x), r as f32 * (cell_h + gap.y));
            let cell = Rect::from_min_size(min, egui::vec2(col_w, cell_h));
            let builder = egui::UiBuilder::new()
                .max_rect(cell)
                .layout(egui::Layout::top_down(egui::Align::Min));
            ui.scope_builder(builder, |ui| {
                ui.set_clip_rect(cell.intersect(ui.clip_rect()));
                self.header(ui, def, session);
                let resp = self.one_plot(
                    ui,
                    index,
                    def,
                    session,
                    &markers,
                    (x0, x1),
                    set_x,
                    egui::vec2(col_w, row_h),
                    r + 1 == rows,
                );
                let r = &resp.response;
                let scrolled = r.hovered()
                    && ui.input(|i| {
                        i.smooth_scroll_delta != egui::Vec2::ZERO || i.zoom_delta() != 1.0
                    });
                if r.dragged() || scrolled {
                    interacted = true;
                }
                if r.double_clicked() {
                    double_clicked = true;
                }
                let b = resp.transform.bounds();
                new_view.get_or_insert((b.min()[0], b.max()[0]));
                self.y_px_per_unit[index] = resp.transform.dpos_dvalue_y().abs() as f32;
                let drawn = markers::paint_labels(ui, &resp.transform, &markers);
                labels.push((*resp.transform.frame(), drawn));
                hovered.push((resp.transform, resp.response));
            });
        }
        self.last_readout = tracker::hovered_t_s(&hovered)
            .filter(|_| self.tracker)
            .and_then(|at| tracker::readout(session, &self.hidden, at, end));
        if let Some(readout) = &self.last_readout {
            let frames: Vec<_> = hovered.iter().map(|(t, _)| *t).collect();
            tracker::paint(ui, &frames, &labels, readout);
        }
        let all = Rect::from_min_size(
            top_left,
            egui::vec2(2.0 * col_w + gap.x, rows as f32 * (cell_h + gap.y) - gap.y),
        );
        ui.advance_cursor_after_rect(all);
        self.plots_rect = Some(all);
        self.last_labels = labels;
        self.pending_x = None;
        if let Some(v) = new_view {
            self.view = v;
        }
        if interacted {
            self.follow = false;
        }
        if double_clicked {
            self.follow = true;
        }
    }

    /// Whether a smooth trace is drawn as its envelope: zoomed out so far that many of its
    /// columns span several pixels (judged on the last frame's scale).
    fn drawn_as_band(&self, index: usize, d: &Decimated) -> bool {
        let scale = self.y_px_per_unit[index];
        if d.raw || d.band.is_empty() || scale <= 0.0 {
            return false;
        }
        let columns = || {
            d.segments
                .iter()
                .filter(|s| !s.raw)
                .flat_map(|s| &d.band[s.band.clone()])
        };
        let thick = columns()
            .filter(|b| (b.hi - b.lo) * scale > THICK_COLUMN_PX)
            .count();
        thick as f64 > THICK_SHARE * columns().count() as f64
    }

    #[allow(clippy::too_many_arguments)]
    fn one_plot(
        &self,
        ui: &mut egui::Ui,
        index: usize,
        def: &PlotDef,
        session: &Session,
        markers: &[Marker],
        (x0, x1): (f64, f64),
        set_x: bool,
        size: egui::Vec2,
        x_axis: bool,
    ) -> egui_plot::PlotResponse<()> {
        let log = def.is_log();
        let unit = def.unit;
        let plot = Plot::new(def.id)
            .height(size.y)
            .width(size.x)
            .link_axis(egui::Id::unique("adaptune-time"), [true, false])
            .link_cursor(egui::Id::unique("adaptune-cursor"), [true, false])
            .show_background(false)
            .show_axes([x_axis, true])
            .grid_spacing(egui::Rangef::new(ticks::GRID_MIN_PX, 200.0))
            .x_axis_formatter(|m, _| format!("{:.0} s", m.value))
            .custom_y_axes(vec![
                egui_plot::AxisHints::new_y()
                    .label_spacing(ticks::LABEL_MIN_PX..=ticks::LABEL_MIN_PX + 10.0),
            ])
            .y_grid_spacer(if log { ticks::log10 } else { ticks::linear })
            .y_axis_min_width(36.0)
            .allow_boxed_zoom(true)
            // The crosshair readout (`tracker.rs`) replaces egui_plot's own crosshair
            // and hover label, which name one trace in one plot.
            .show_x(!self.tracker)
            .show_y(!self.tracker)
            .show_crosshair(!self.tracker)
            .label_formatter(move |hp: &HoverPosition<'_>| {
                let (name, p) = match hp {
                    HoverPosition::NearDataPoint {
                        plot_name,
                        position,
                        ..
                    } => (*plot_name, *position),
                    HoverPosition::Elsewhere { position } => ("", *position),
                };
                let y = if log { log_label(p.y) } else { sig3(p.y) };
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                Some(if name.is_empty() {
                    format!("t = {:.2} s\n{y}{unit}", p.x)
                } else {
                    format!("t = {:.2} s\n{name} = {y}{unit}", p.x)
                })
            });
        let plot = if log {
            plot.y_axis_formatter(|m, _| ticks::label(10f64.powf(m.value)))
        } else {
            plot
        };
        let cond_warn = def.extra == Extra::CondThreshold
            && session.latest.is_some_and(|s| s.cond_w > COND_W_THRESHOLD);
        let limits = session.scenario.limits;
        let masses = session.scenario.arm.masses_kg;
        plot.show(ui, |pu| {
            if set_x {
                pu.set_plot_bounds_x(x0..=x1);
                pu.set_auto_bounds([false, true]);
            }
            // Envelopes first, all of them, so no line is ever under a band.
            for t in def
                .traces
                .iter()
                .filter(|t| super::twin_view::drawn(t, session))
            {
                let k = t.series as usize;
                let d = &self.bands[k];
                let as_band = t.style == Style::Band || self.drawn_as_band(index, d);
                if self.hidden[k] || d.raw || !as_band {
                    continue;
                }
                let in_bounds = def.extra != Extra::TrueMasses;
                // A smooth trace drawn as a band has no line on top: make it stronger.
                let alpha = if t.style == Style::Band {
                    BAND_ALPHA
                } else {
                    3 * BAND_ALPHA
                };
                let min_px = if t.style == Style::Band { 0.0 } else { 1.5 };
                for seg in d.segments.iter().filter(|s| !s.raw) {
                    let fill = translucent(t.colour, alpha);
                    pu.add(
                        Band::new(t.name, &d.band[seg.band.clone()], fill, in_bounds)
                            .min_thickness(min_px),
                    );
                }
            }
            match def.extra {
                Extra::TrueMasses => {
                    for (j, c) in [(0, JOINT1), (1, JOINT2)] {
                        pu.hline(
                            HLine::new(format!("m{} true", j + 1), masses[j])
                                .color(c.gamma_multiply(0.9))
                                .style(LineStyle::Dashed { length: 10.0 }),
                        );
                    }
                }
                Extra::TorqueLimits => {
                    for (j, c) in [(0, JOINT1), (1, JOINT2)] {
                        let m = limits.tau_max_nm[j];
                        for y in [m, -m] {
                            pu.hline(
                                HLine::new(format!("τ{} limit", j + 1), y)
                                    .color(c.gamma_multiply(0.6))
                                    .style(LineStyle::Dashed { length: 10.0 }),
                            );
                        }
                    }
                }
                Extra::CondThreshold => {
                    pu.hline(
                        HLine::new("threshold 200", COND_W_THRESHOLD.log10())
                            .color(COND_WARN.gamma_multiply(0.8))
                            .style(LineStyle::Dashed { length: 10.0 }),
                    );
                }
                Extra::None | Extra::Log => {}
            }
            // The reference's ghosts under the live lines.
            for t in def.traces.iter().filter(|t| ghost_lines::has_ghost(t)) {
                let k = t.series as usize;
                if self.hidden[k] || self.ghosts[k].is_empty() {
                    continue;
                }
                pu.line(
                    Line::new(
                        format!("{} (reference)", t.name),
                        PlotPoints::Borrowed(&self.ghosts[k]),
                    )
                    .color(ghost_lines::ghost_colour(t.colour))
                    .width(1.0),
                );
            }
            for t in def
                .traces
                .iter()
                .filter(|t| super::twin_view::drawn(t, session))
            {
                let k = t.series as usize;
                if self.hidden[k] {
                    continue;
                }
                let colour = if cond_warn { COND_WARN } else { t.colour };
                let d = &self.bands[k];
                match t.style {
                    Style::Band => {
                        for seg in &d.segments {
                            if seg.raw {
                                // Zoomed in: the samples themselves, thin and light.
                                let pts: Vec<PlotPoint> = d.band[seg.band.clone()]
                                    .iter()
                                    .map(|b| PlotPoint::new(b.t_s, f64::from(b.lo)))
                                    .collect();
                                pu.line(
                                    Line::new(
                                        format!("{} samples", t.name),
                                        PlotPoints::Owned(pts),
                                    )
                                    .color(translucent(colour, 2 * BAND_ALPHA))
                                    .width(1.0)
                                    .allow_hover(false),
                                );
                            }
                            pu.line(
                                Line::new(t.name, PlotPoints::Borrowed(&d.mean[seg.mean.clone()]))
                                    .color(colour)
                                    .width(1.5),
                            );
                        }
                    }
                    Style::Line | Style::Demand | Style::Twin => {
                        // Drawn as its envelope, only an epoch too short for one keeps
                        // its line.
                        let as_band = self.drawn_as_band(index, d);
                        let width = if t.style == Style::Demand { 3.0 } else { 1.5 };
                        for seg in d.segments.iter().filter(|s| s.raw || !as_band) {
                            pu.line(
                                Line::new(t.name, PlotPoints::Borrowed(&d.mean[seg.mean.clone()]))
                                    .color(colour)
                                    .width(width)
                                    .style(super::twin_view::line_style(t.style)),
                            );
                        }
                    }
                }
            }
            markers::vlines(pu, markers);
        })
    }
}

/// The series a legend entry hides (tests click legends by these names).
pub fn legend_name(series: Series) -> Option<String> {
    defs::trace_of(series).map(|(_, t)| format!("▬ {}", t.name))
}
