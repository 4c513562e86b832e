//! Vertical markers on every plot: gain changes (violet), epoch starts (grey), and the
//! E-STOP and faults (red), with their labels along the plot's top edge.
//!
//! Labels are thinned: each goes in the first of three lanes where it overlaps nothing,
//! faults first, then gain changes, then resets; one that fits nowhere is left out (its
//! line stays). A label that would run past the right edge is put left of its line, so
//! none is cut. Reads the [`Session`] only.

use super::super::session::Session;
use super::defs::{FAULT_MARK, GAIN_MARK, RESET_MARK};
use crate::backend::FaultCause;
use eframe::egui;
use egui::{Align2, Color32, FontId, Rect};
use egui_plot::{PlotTransform, PlotUi, VLine};

/// What a marker marks, in order of label priority.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum MarkKind {
    Fault,
    Gain,
    Reset,
}

impl MarkKind {
    pub fn colour(self) -> Color32 {
        match self {
            MarkKind::Fault => FAULT_MARK,
            MarkKind::Gain => GAIN_MARK,
            MarkKind::Reset => RESET_MARK,
        }
    }
}

/// One marker, at a session time.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub t_s: f64,
    pub label: String,
    pub kind: MarkKind,
}

/// Label text size (px); the plot labels follow the GUI's smallest text.
pub const LABEL_SIZE: f32 = 11.0;
/// Lanes of labels along the top edge.
pub const LANES: usize = 3;
/// Longest label (characters); longer ones end in "…".
const MAX_LABEL_CHARS: usize = 40;

/// The short words of a fault for a marker or the window title: "E-STOP",
/// "FAULT: overrun storm".
pub fn fault_words(cause: &FaultCause) -> String {
    match cause {
        FaultCause::EStop => "E-STOP".into(),
        FaultCause::NonFinite(_) => "FAULT: non-finite value".into(),
        FaultCause::LimitHit(_) => "FAULT: limit hit".into(),
        FaultCause::Plant(_) => "FAULT: plant error".into(),
        FaultCause::OverrunStorm { .. } => "FAULT: overrun storm".into(),
    }
}

fn shorten(text: String) -> String {
    if text.chars().count() <= MAX_LABEL_CHARS {
        return text;
    }
    let mut s: String = text.chars().take(MAX_LABEL_CHARS - 1).collect();
    s.push('…');
    s
}

/// The markers within `[x0, x1]` (session time, s), in time order.
pub fn collect(session: &Session, x0: f64, x1: f64) -> Vec<Marker> {
    let mut out = Vec::new();
    let history = &session.history;
    for m in history.epochs().skip(1) {
        if (x0..=x1).contains(&m.offset_s) {
            out.push(Marker {
                t_s: m.offset_s,
                label: format!("reset: epoch {}", m.epoch),
                kind: MarkKind::Reset,
            });
        }
    }
    for g in &session.gain_log {
        if let Some(t) = history.session_time_s(g.epoch, g.t_epoch_s)
            && (x0..=x1).contains(&t)
        {
            out.push(Marker {
                t_s: t,
                label: shorten(g.summary()),
                kind: MarkKind::Gain,
            });
        }
    }
    for f in &session.fault_log {
        // A fault in an epoch with no stored sample (an E-STOP while idle) has no place.
        if let Some(t) = history.session_time_s(f.epoch, f.t_epoch_s)
            && (x0..=x1).contains(&t)
        {
            out.push(Marker {
                t_s: t,
                label: fault_words(&f.cause),
                kind: MarkKind::Fault,
            });
        }
    }
    out.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    out
}

/// The vertical lines, inside the plot (under nothing, over the traces).
pub fn vlines(pu: &mut PlotUi<'_>, markers: &[Marker]) {
    for m in markers {
        let (name, width) = match m.kind {
            MarkKind::Fault => ("faults", 1.5),
            MarkKind::Gain => ("gain changes", 1.0),
            MarkKind::Reset => ("resets", 1.0),
        };
        pu.vline(VLine::new(name, m.t_s).color(m.kind.colour()).width(width));
    }
}

/// Places and paints the labels of `markers` along the top of the plot frame; returns
/// the labels drawn with their rectangles.
pub fn paint_labels(
    ui: &egui::Ui,
    transform: &PlotTransform,
    markers: &[Marker],
) -> Vec<(String, Rect)> {
    let frame = *transform.frame();
    let painter = ui.painter_at(frame);
    let font = FontId::proportional(LABEL_SIZE);
    let mut order: Vec<&Marker> = markers.iter().collect();
    order.sort_by_key(|m| m.kind);
    let mut lanes: [Vec<Rect>; LANES] = Default::default();
    let mut drawn = Vec::new();
    for m in order {
        let x = transform.position_from_point_x(m.t_s);
        if !(frame.left()..=frame.right()).contains(&x) {
            continue;
        }
        let galley = painter.layout_no_wrap(m.label.clone(), font.clone(), m.kind.colour());
        let size = galley.size();
        if size.x + 6.0 > frame.width() {
            continue;
        }
        // Right of the line, or left of it near the right edge; never outside the frame.
        let mut left = x + 3.0;
        if left + size.x > frame.right() - 2.0 {
            left = x - 3.0 - size.x;
        }
        left = left.clamp(frame.left() + 2.0, frame.right() - 2.0 - size.x);
        let lane = (0..LANES).find(|&lane| {
            let rect = label_rect(frame, left, lane, size);
            lanes[lane]
                .iter()
                .all(|r| !r.expand2(egui::vec2(4.0, 0.0)).intersects(rect))
        });
        let Some(lane) = lane else {
            continue;
        };
        let rect = label_rect(frame, left, lane, size);
        if rect.bottom() > frame.bottom() {
            continue;
        }
        lanes[lane].push(rect);
        painter.galley(rect.min, galley, m.kind.colour());
        drawn.push((m.label.clone(), rect));
    }
    drawn
}

fn label_rect(frame: Rect, left: f32, lane: usize, size: egui::Vec2) -> Rect {
    let top = frame.top() + 2.0 + lane as f32 * (size.y + 1.0);
    Align2::LEFT_TOP.anchor_size(egui::pos2(left, top), size)
}
