//! The centre plots (egui_plot): tracking, error, masses, torque, cond(W), λmin(W), R and
//! WΘ − N, on linked time axes with follow mode, a frozen view, zoom/pan, legend toggles,
//! and gain changes and resets as labelled vertical markers on every plot.
//!
//! Reads only the [`History`] and the gain log of the [`Session`]; draws decimated,
//! borrowed point slices so a 10-minute window costs about what a 10-second one does.

use super::history::{History, SERIES_COUNT, Series};
use super::session::Session;
use eframe::egui;
use egui::{Align2, Color32, FontId, RichText};
use egui_plot::{
    HLine, HoverPosition, Legend, Line, LineStyle, Plot, PlotPoint, PlotPoints, VLine,
};

/// cond(W) above this means too little excitation (the paper's Fig. 8 reading).
pub const COND_W_THRESHOLD: f64 = 200.0;
/// The default follow window (s).
pub const DEFAULT_WINDOW_S: f64 = 20.0;

pub const JOINT1: Color32 = Color32::from_rgb(80, 160, 255);
pub const JOINT2: Color32 = Color32::from_rgb(255, 140, 60);
const DEMAND1: Color32 = Color32::from_rgb(170, 210, 255);
const DEMAND2: Color32 = Color32::from_rgb(255, 205, 160);
const MARKER: Color32 = Color32::from_rgb(200, 120, 255);
const RESET: Color32 = Color32::from_rgb(150, 150, 150);
const COND_OK: Color32 = Color32::from_rgb(80, 200, 170);
const COND_WARN: Color32 = Color32::from_rgb(240, 80, 70);

struct Trace {
    series: Series,
    name: &'static str,
    colour: Color32,
    dashed: bool,
}

const fn tr(series: Series, name: &'static str, colour: Color32, dashed: bool) -> Trace {
    Trace {
        series,
        name,
        colour,
        dashed,
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Extra {
    None,
    TrueMasses,
    TorqueLimits,
    CondThreshold,
    Log,
}

struct PlotDef {
    id: &'static str,
    title: &'static str,
    traces: &'static [Trace],
    extra: Extra,
}

const PLOTS: [PlotDef; 8] = [
    PlotDef {
        id: "tracking",
        title: "joint tracking q, qd (deg)",
        traces: &[
            tr(Series::Qd1Deg, "qd1", DEMAND1, true),
            tr(Series::Q1Deg, "q1", JOINT1, false),
            tr(Series::Qd2Deg, "qd2", DEMAND2, true),
            tr(Series::Q2Deg, "q2", JOINT2, false),
            tr(Series::QTwin1Deg, "q1 twin", JOINT1, true),
            tr(Series::QTwin2Deg, "q2 twin", JOINT2, true),
        ],
        extra: Extra::None,
    },
    PlotDef {
        id: "error",
        title: "tracking error qd − q (deg)",
        traces: &[
            tr(Series::E1Deg, "e1", JOINT1, false),
            tr(Series::E2Deg, "e2", JOINT2, false),
        ],
        extra: Extra::None,
    },
    PlotDef {
        id: "masses",
        title: "mass estimates (kg), true masses dashed",
        traces: &[
            tr(Series::M1Kg, "m1 estimate", JOINT1, false),
            tr(Series::M2Kg, "m2 estimate", JOINT2, false),
        ],
        extra: Extra::TrueMasses,
    },
    PlotDef {
        id: "torque",
        title: "torque τ (N·m), limits dashed",
        traces: &[
            tr(Series::Tau1Nm, "τ1", JOINT1, false),
            tr(Series::Tau2Nm, "τ2", JOINT2, false),
        ],
        extra: Extra::TorqueLimits,
    },
    PlotDef {
        id: "cond",
        title: "cond(W), log scale",
        traces: &[tr(Series::Log10CondW, "cond(W)", COND_OK, false)],
        extra: Extra::CondThreshold,
    },
    PlotDef {
        id: "lambda",
        title: "λmin(W), log scale",
        traces: &[tr(Series::Log10LambdaMinW, "λmin(W)", COND_OK, false)],
        extra: Extra::Log,
    },
    PlotDef {
        id: "big_r",
        title: "sliding adaptation term R",
        traces: &[
            tr(Series::R1, "R1", JOINT1, false),
            tr(Series::R2, "R2", JOINT2, false),
        ],
        extra: Extra::None,
    },
    PlotDef {
        id: "w_err",
        title: "WΘ − N (parameter error measure)",
        traces: &[
            tr(Series::WErr1, "(WΘ−N)1", JOINT1, false),
            tr(Series::WErr2, "(WΘ−N)2", JOINT2, false),
        ],
        extra: Extra::None,
    },
];

/// A vertical marker on every plot: a gain change or an epoch start.
struct Marker {
    t_s: f64,
    label: String,
    reset: bool,
}

/// The plots and their view state.
pub struct PlotsPanel {
    /// Keep the newest `window_s` in view.
    pub follow: bool,
    pub window_s: f64,
    /// Frozen view: draw only data up to this session time while the run goes on.
    pub frozen_at_s: Option<f64>,
    /// The x range shown last frame (s).
    view: (f64, f64),
    /// Set every plot's x range on the next frame.
    pending_x: Option<(f64, f64)>,
    scratch: Vec<Vec<PlotPoint>>,
    ranges: Vec<Vec<(usize, usize)>>,
    /// Points handed to egui_plot in the last frame (all series).
    pub last_points_drawn: usize,
}

impl Default for PlotsPanel {
    fn default() -> Self {
        Self {
            follow: true,
            window_s: DEFAULT_WINDOW_S,
            frozen_at_s: None,
            view: (0.0, DEFAULT_WINDOW_S),
            pending_x: None,
            scratch: (0..SERIES_COUNT)
                .map(|_| Vec::with_capacity(8192))
                .collect(),
            ranges: (0..SERIES_COUNT).map(|_| Vec::new()).collect(),
            last_points_drawn: 0,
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

    fn toolbar(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.follow, "follow")
                .on_hover_text("Keep the newest window in view (zoom or drag to leave)");
            let l = ui.label("window (s)");
            ui.add(egui::DragValue::new(&mut self.window_s).range(0.5..=3600.0).speed(0.5))
                .labelled_by(l.id);
            let mut frozen = self.frozen_at_s.is_some();
            if ui
                .checkbox(&mut frozen, "freeze view")
                .on_hover_text("Stop the plots moving while the run goes on")
                .changed()
            {
                self.frozen_at_s = frozen.then(|| session.history.latest_t_s());
            }
            if ui.button("show all (10 min)").clicked() {
                self.show_all(&session.history);
            }
            ui.label(
                RichText::new(format!(
                    "history {:.0} s of {:.0} s · {} points drawn · drag to pan, scroll/ctrl+scroll to zoom, double-click to reset",
                    session.history.latest_t_s() - session.history.oldest_t_s(),
                    session.history.capacity() as f64 / super::history::STORED_RATE_HZ,
                    self.last_points_drawn
                ))
                .small()
                .weak(),
            );
        });
    }

    fn markers(session: &Session, x0: f64, x1: f64) -> Vec<Marker> {
        let mut out = Vec::new();
        for m in session.history.epochs().skip(1) {
            if (x0..=x1).contains(&m.offset_s) {
                out.push(Marker {
                    t_s: m.offset_s,
                    label: format!("reset: epoch {}", m.epoch),
                    reset: true,
                });
            }
        }
        for g in &session.gain_log {
            if let Some(t) = session.history.session_time_s(g.epoch, g.t_epoch_s)
                && (x0..=x1).contains(&t)
            {
                out.push(Marker {
                    t_s: t,
                    label: g.summary(),
                    reset: false,
                });
            }
        }
        out
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        self.toolbar(ui, session);
        let history = &session.history;
        let end = self.frozen_at_s.unwrap_or_else(|| history.latest_t_s());
        let (x0, x1) = if self.follow {
            let start = history.oldest_t_s();
            if end - start < self.window_s {
                (start, start + self.window_s)
            } else {
                (end - self.window_s, end)
            }
        } else {
            self.pending_x.unwrap_or(self.view)
        };
        let span = (x1 - x0).max(1e-3);
        // One column per physical pixel of a plot (two plots side by side).
        let columns = ((ui.available_width() / 2.0 * ui.pixels_per_point()).max(100.0)) as usize;
        let (q0, q1) = (x0 - 0.05 * span, (x1 + 0.05 * span).min(end));
        self.last_points_drawn = 0;
        for k in 0..SERIES_COUNT {
            let series = PLOTS
                .iter()
                .flat_map(|p| p.traces.iter())
                .find(|t| t.series as usize == k)
                .map(|t| t.series);
            if let Some(series) = series {
                history.decimate(
                    series,
                    q0,
                    q1,
                    columns,
                    &mut self.scratch[k],
                    &mut self.ranges[k],
                );
                self.last_points_drawn += self.scratch[k].len();
            }
        }
        let markers = Self::markers(session, q0, q1);
        let cond_now = session.latest.map(|s| s.cond_w);
        let row_h = ((ui.available_height() - 4.0 * 22.0) / 4.0).max(90.0);
        let col_w = (ui.available_width() - 8.0) / 2.0;
        let set_x = self.follow || self.pending_x.is_some();
        let mut interacted = false;
        let mut new_view = None;
        let mut double_clicked = false;
        for row in PLOTS.chunks(2) {
            ui.horizontal(|ui| {
                for def in row {
                    ui.vertical(|ui| {
                        ui.set_width(col_w);
                        let mut title = RichText::new(def.title).small().strong();
                        if def.extra == Extra::CondThreshold
                            && let Some(c) = cond_now
                        {
                            let warn = c > COND_W_THRESHOLD;
                            title = RichText::new(format!(
                                "{}: now {}{}",
                                def.title,
                                sig3(c),
                                if warn {
                                    " > 200: too little excitation"
                                } else {
                                    " (threshold 200)"
                                }
                            ))
                            .small()
                            .strong()
                            .color(if warn {
                                COND_WARN
                            } else {
                                COND_OK
                            });
                        }
                        ui.label(title);
                        let resp = self.one_plot(
                            ui,
                            def,
                            session,
                            &markers,
                            cond_now,
                            (x0, x1),
                            set_x,
                            row_h,
                            col_w,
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
                        self.paint_markers(ui, &resp.transform, &markers);
                    });
                }
            });
        }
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

    #[allow(clippy::too_many_arguments)]
    fn one_plot(
        &self,
        ui: &mut egui::Ui,
        def: &PlotDef,
        session: &Session,
        markers: &[Marker],
        cond_now: Option<f64>,
        (x0, x1): (f64, f64),
        set_x: bool,
        height: f32,
        width: f32,
    ) -> egui_plot::PlotResponse<()> {
        let log = matches!(def.extra, Extra::CondThreshold | Extra::Log);
        let mut plot = Plot::new(def.id)
            .height(height)
            .width(width)
            .link_axis(egui::Id::unique("adaptune-time"), [true, false])
            .link_cursor(egui::Id::unique("adaptune-cursor"), [true, false])
            .legend(
                Legend::default()
                    .position(egui_plot::Corner::LeftTop)
                    .background_alpha(0.55)
                    .follow_insertion_order(true)
                    .text_style(egui::TextStyle::Small),
            )
            .x_axis_formatter(|m, _| format!("{:.0} s", m.value))
            .y_axis_min_width(36.0)
            .allow_boxed_zoom(true);
        if log {
            plot = plot
                .y_axis_formatter(|m, _| log_label(m.value))
                .label_formatter(|hp: &HoverPosition<'_>| {
                    let p = match hp {
                        HoverPosition::NearDataPoint { position, .. }
                        | HoverPosition::Elsewhere { position } => *position,
                    };
                    Some(format!("t = {:.2} s\n{}", p.x, log_label(p.y)))
                });
        }
        let scratch = &self.scratch;
        let ranges = &self.ranges;
        let limits = session.scenario.limits;
        let masses = session.scenario.arm.masses_kg;
        plot.show(ui, |pu| {
            if set_x {
                pu.set_plot_bounds_x(x0..=x1);
                pu.set_auto_bounds([false, true]);
            }
            let twin = session
                .latest
                .is_some_and(|s| s.flags & crate::sample::flags::TWIN != 0);
            for t in def.traces {
                if !twin && matches!(t.series, Series::QTwin1Deg | Series::QTwin2Deg) {
                    continue;
                }
                let k = t.series as usize;
                let mut colour = t.colour;
                if def.extra == Extra::CondThreshold
                    && cond_now.is_some_and(|c| c > COND_W_THRESHOLD)
                {
                    colour = COND_WARN;
                }
                for &(a, b) in &ranges[k] {
                    let mut line = Line::new(t.name, PlotPoints::Borrowed(&scratch[k][a..b]))
                        .color(colour)
                        .width(1.5);
                    if t.dashed {
                        line = line.style(LineStyle::Dashed { length: 8.0 });
                    }
                    pu.line(line);
                }
            }
            match def.extra {
                Extra::TrueMasses => {
                    for (j, c) in [(0, JOINT1), (1, JOINT2)] {
                        pu.hline(
                            HLine::new(format!("m{} true", j + 1), masses[j])
                                .color(c)
                                .style(LineStyle::Dashed { length: 6.0 }),
                        );
                    }
                }
                Extra::TorqueLimits => {
                    for (j, c) in [(0, JOINT1), (1, JOINT2)] {
                        let m = limits.tau_max_nm[j];
                        for y in [m, -m] {
                            pu.hline(
                                HLine::new(format!("τ{} limit", j + 1), y)
                                    .color(c.gamma_multiply(0.7))
                                    .style(LineStyle::Dashed { length: 6.0 }),
                            );
                        }
                    }
                }
                Extra::CondThreshold => {
                    pu.hline(
                        HLine::new("threshold 200", COND_W_THRESHOLD.log10())
                            .color(COND_WARN.gamma_multiply(0.8))
                            .style(LineStyle::Dashed { length: 6.0 }),
                    );
                }
                Extra::None | Extra::Log => {}
            }
            for m in markers {
                let (name, colour) = if m.reset {
                    ("resets", RESET)
                } else {
                    ("gain changes", MARKER)
                };
                pu.vline(VLine::new(name, m.t_s).color(colour).width(1.0));
            }
        })
    }

    /// Labels of the markers along the plot's top edge, skipping ones that would overlap.
    fn paint_markers(
        &self,
        ui: &egui::Ui,
        transform: &egui_plot::PlotTransform,
        markers: &[Marker],
    ) {
        let frame = *transform.frame();
        let painter = ui.painter_at(frame);
        let font = FontId::proportional(10.0);
        let mut last_x = f32::NEG_INFINITY;
        let mut lane = 0;
        for m in markers {
            let x = transform.position_from_point_x(m.t_s);
            if !(frame.left()..=frame.right()).contains(&x) {
                continue;
            }
            lane = if x - last_x < 140.0 {
                (lane + 1) % 3
            } else {
                0
            };
            last_x = x;
            let colour = if m.reset { RESET } else { MARKER };
            let pos = egui::pos2(x + 3.0, frame.bottom() - 14.0 - 12.0 * lane as f32);
            painter.text(pos, Align2::LEFT_TOP, &m.label, font.clone(), colour);
        }
    }
}
