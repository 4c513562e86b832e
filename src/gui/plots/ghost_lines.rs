//! The pinned A/B reference's ghost lines: which traces get one, their pale colour, and
//! their points over the view, aligned at the current epoch's start.

use super::PlotsPanel;
use super::defs::{PLOTS, Style, Trace};
use crate::gui::history::Series;
use crate::gui::session::Session;
use eframe::egui::Color32;
use egui_plot::PlotPoint;

impl PlotsPanel {
    /// The reference's ghost line of `series` as drawn in the last frame (plot time s, value).
    pub fn ghost_points(&self, series: Series) -> &[PlotPoint] {
        &self.ghosts[series as usize]
    }

    /// The pinned reference's ghost lines over `[q0, q1]`, aligned at the current
    /// epoch's start: about one point per two pixels.
    pub(super) fn ghost_lines(&mut self, session: &Session, (q0, q1): (f64, f64), plot_px: f32) {
        self.ghosts.iter_mut().for_each(Vec::clear);
        self.last_ghost_points = 0;
        let Some(reference) = &session.reference else {
            return;
        };
        let Some(offset_s) = session
            .history
            .epochs()
            .find(|m| m.epoch == session.epoch)
            .map(|m| m.offset_s)
        else {
            return;
        };
        let columns = (plot_px / 2.0).max(2.0) as usize;
        for def in &PLOTS {
            for t in def.traces.iter().filter(|t| has_ghost(t)) {
                let k = t.series as usize;
                reference.ghost.points(
                    t.series,
                    (q0 - offset_s, q1 - offset_s),
                    offset_s,
                    columns,
                    &mut self.ghosts[k],
                );
                self.last_ghost_points += self.ghosts[k].len();
            }
        }
    }
}

/// Whether a trace gets the reference's ghost line: the run's own signals, not the
/// demand (the same for both) nor the twin.
pub(super) fn has_ghost(t: &Trace) -> bool {
    matches!(t.style, Style::Line | Style::Band)
}

/// A ghost line's colour: the trace's own, pale (half way to white) and translucent.
pub(super) fn ghost_colour(c: Color32) -> Color32 {
    let pale = |x: u8| ((u16::from(x) + 255) / 2) as u8;
    Color32::from_rgba_unmultiplied(pale(c.r()), pale(c.g()), pale(c.b()), 190)
}
