//! The plots' toolbar: one row at the bench's sizes (follow, the window, freeze, show
//! all, the View menu, then the window's own buttons) and the View menu with the moving
//! mean's window, the crosshair readout, smooth lines, the frame-rate cap and the history line.

use super::PlotsPanel;
use crate::gui::session::Session;
use eframe::egui;
use egui::RichText;

/// The plots' View menu (the moving mean, smooth lines, the frame rate).
pub const VIEW_MENU_LABEL: &str = "View ▾";

impl PlotsPanel {
    pub(super) fn toolbar(
        &mut self,
        ui: &mut egui::Ui,
        session: &Session,
        extra: impl FnOnce(&mut egui::Ui, &Session),
    ) {
        // One row at the bench's sizes: what a run needs at hand, then the View menu with
        // the rest, then the window's own buttons (`extra`). Wider windows show the
        // history line too.
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.follow, "follow")
                .on_hover_text("Keep the newest window in view (zoom or drag to leave)");
            ui.add(
                egui::DragValue::new(&mut self.window_s)
                    .range(0.5..=3600.0)
                    .speed(0.5)
                    .prefix("window ")
                    .suffix(" s"),
            )
            .on_hover_text("The time span the plots follow (s)");
            let mut frozen = self.frozen_at_s.is_some();
            if ui
                .checkbox(&mut frozen, "freeze view")
                .on_hover_text("Stop the plots moving while the run goes on")
                .changed()
            {
                self.frozen_at_s = frozen.then(|| session.history.latest_t_s());
            }
            if ui
                .button("show all")
                .on_hover_text("The whole stored history, up to 10 minutes")
                .clicked()
            {
                self.show_all(&session.history);
            }
            ui.menu_button(VIEW_MENU_LABEL, |ui| self.view_menu(ui, session))
                .response
                .on_hover_text("The moving mean, smooth lines, the frame rate, the history");
            extra(ui, session);
            if ui.available_width() > 360.0 {
                ui.label(self.history_text(session).small().weak())
                    .on_hover_text(format!("{} points drawn", self.last_points_drawn));
            }
        });
    }

    /// "history 11 s of 614 s · drag to pan, scroll to zoom, double-click to follow".
    fn history_text(&self, session: &Session) -> RichText {
        RichText::new(format!(
            "history {:.0} s of {:.0} s · drag to pan, scroll to zoom, double-click to follow",
            session.history.latest_t_s() - session.history.oldest_t_s(),
            session.history.capacity() as f64 / crate::gui::history::STORED_RATE_HZ,
        ))
    }

    /// The View menu: the moving mean's window, smooth lines, the frame-rate cap and the
    /// history line.
    fn view_menu(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.horizontal(|ui| {
            let l = ui.label("mean over (s)");
            ui.add(
                egui::DragValue::new(&mut self.mean_window_s)
                    .range(0.0..=60.0)
                    .speed(0.01)
                    .max_decimals(3),
            )
            .labelled_by(l.id)
            .on_hover_text(
                "The line drawn over a chattering signal is its moving mean over this \
                 window (centred); the light band is its min and max",
            );
        });
        ui.checkbox(&mut self.tracker, "crosshair readout")
            .on_hover_text(
                "Over any plot: a line at that time on every plot, with each trace's value \
             at the sample there",
            );
        let ctx = ui.ctx().clone();
        let mut smooth = crate::gui::renderer::smooth_lines(&ctx);
        if ui
            .checkbox(&mut smooth, "smooth lines")
            .on_hover_text(
                "Anti-aliased edges. A software renderer (llvmpipe, over VNC or in a VM) \
                 draws the plots about 10% faster without; off there by default",
            )
            .changed()
        {
            crate::gui::renderer::set_smooth_lines(&ctx, smooth);
        }
        ui.horizontal(|ui| {
            let mut hz = crate::gui::repaint::max_hz();
            let l = ui.label("max frames/s");
            if ui
                .add(egui::DragValue::new(&mut hz).range(crate::gui::repaint::MAX_HZ_RANGE))
                .labelled_by(l.id)
                .on_hover_text(
                    "While data arrive the window redraws at most this often; paused or \
                     stopped it redraws only on input",
                )
                .changed()
            {
                crate::gui::repaint::set_max_hz(hz);
            }
        });
        ui.label(self.history_text(session).small().weak());
        ui.label(
            RichText::new(format!("{} points drawn", self.last_points_drawn))
                .small()
                .weak(),
        );
    }
}
