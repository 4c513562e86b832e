//! Each plot's header row: its title (cond(W)'s with the live value and the excitation
//! warning) and its legend, each trace's name in its colour, click to hide it.

use super::defs::{COND_OK, COND_WARN, Extra, PlotDef, Trace};
use super::{COND_W_THRESHOLD, HEADER_H, PlotsPanel, mean_label, sig3};
use crate::gui::session::Session;
use eframe::egui;
use egui::{Color32, RichText};

impl PlotsPanel {
    /// The title and the legend row: each trace's name in its colour, click to hide it.
    pub(super) fn header(&mut self, ui: &mut egui::Ui, def: &PlotDef, session: &Session) {
        let size = egui::vec2(ui.available_width(), HEADER_H);
        let layout = egui::Layout::right_to_left(egui::Align::Center);
        ui.allocate_ui_with_layout(size, layout, |ui| {
            ui.set_min_size(size);
            // The legend from the right edge, then the title in what is left.
            let mut traces: Vec<&Trace> = def
                .traces
                .iter()
                .filter(|t| crate::gui::twin_view::drawn(t, session))
                .collect();
            traces.sort_by_key(|t| std::cmp::Reverse(t.series as usize));
            for t in traces {
                let k = t.series as usize;
                let shown = !self.hidden[k];
                let colour = if shown {
                    t.colour
                } else {
                    t.colour.gamma_multiply(0.35)
                };
                let mut name = RichText::new(format!("▬ {}", t.name)).small().color(colour);
                if !shown {
                    name = name.strikethrough();
                }
                if ui
                    .add(egui::Button::new(name).frame(false))
                    .on_hover_text(if shown {
                        "click to hide"
                    } else {
                        "click to show"
                    })
                    .clicked()
                {
                    self.hidden[k] = shown;
                }
            }
            let (title, colour) = self.title(def, session);
            let mut text = RichText::new(title).small().strong();
            if let Some(c) = colour {
                text = text.color(c);
            }
            let mean = RichText::new(mean_label(self.mean_window_shown_s))
                .small()
                .weak();
            let gap = ui.spacing().item_spacing.x;
            let title_w = text_width(ui, &text);
            // The title comes first: the "mean over" note (also in the View menu) gives way
            // when both do not fit.
            if def.has_band() && title_w + gap + text_width(ui, &mean) <= ui.available_width() {
                ui.label(mean)
                    .on_hover_text("the light band is the min and max, the line the moving mean");
            }
            if title_w > ui.available_width() + 0.5 {
                self.last_titles_cut.push(def.title);
            }
            ui.with_layout(egui::Layout::left_to_right(egui::Align::Center), |ui| {
                ui.add(egui::Label::new(text).truncate());
            });
        });
    }

    fn title(&self, def: &PlotDef, session: &Session) -> (String, Option<Color32>) {
        if def.extra == Extra::CondThreshold
            && let Some(c) = session.latest.map(|s| s.cond_w)
        {
            let warn = c > COND_W_THRESHOLD;
            let text = format!(
                "{}: now {}{}",
                def.title,
                sig3(c),
                if warn {
                    " > 200: too little excitation"
                } else {
                    " (threshold 200)"
                }
            );
            return (text, Some(if warn { COND_WARN } else { COND_OK }));
        }
        (def.title.to_string(), None)
    }
}

/// The width `text` takes on one line in `ui` (points).
fn text_width(ui: &egui::Ui, text: &RichText) -> f32 {
    egui::WidgetText::from(text.clone())
        .into_galley(
            ui,
            Some(egui::TextWrapMode::Extend),
            f32::INFINITY,
            egui::FontSelection::Default,
        )
        .size()
        .x
}
