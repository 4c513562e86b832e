//! The 2D arm view: the actual pose solid, the desired pose as a ghost, drawn from the
//! latest telemetry sample with `ArmGeometry::link_end_points_m`.
//!
//! Reads only the [`Session`]'s latest sample and the scenario's geometry.

use super::plots::{JOINT1, JOINT2};
use super::session::Session;
use eframe::egui;
use egui::{Color32, Pos2, Sense, Stroke, vec2};

/// The arm drawing.
#[derive(Default)]
pub struct ArmView;

impl ArmView {
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        let size = vec2(ui.available_width(), 210.0);
        let (rect, _) = ui.allocate_exact_size(size, Sense::hover());
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
        let geometry = session.scenario.arm.geometry;
        let reach_m: f64 = geometry.lengths_m.iter().sum();
        let scale = (rect.height().min(rect.width()) as f64 * 0.45 / reach_m) as f32;
        let base = Pos2::new(rect.center().x, rect.top() + rect.height() * 0.5);
        let to_screen =
            |p: [f64; 2]| Pos2::new(base.x + p[0] as f32 * scale, base.y - p[1] as f32 * scale);
        // Gravity points down the screen; q = 0 hangs straight down.
        painter.line_segment(
            [
                Pos2::new(rect.left() + 8.0, base.y),
                Pos2::new(rect.right() - 8.0, base.y),
            ],
            Stroke::new(1.0, Color32::from_gray(70)),
        );
        let Some(s) = session.latest else {
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "waiting for telemetry",
                egui::FontId::proportional(12.0),
                Color32::GRAY,
            );
            return;
        };
        let draw = |q: &crate::model::VecN<2>, alpha: f32, width: f32| {
            let ends = geometry.link_end_points_m(q);
            let mut from = base;
            for (j, end) in ends.iter().enumerate() {
                let to = to_screen(*end);
                let c = if j == 0 { JOINT1 } else { JOINT2 };
                painter.line_segment([from, to], Stroke::new(width, c.gamma_multiply(alpha)));
                painter.circle_filled(
                    from,
                    width * 0.6,
                    Color32::from_gray(200).gamma_multiply(alpha),
                );
                from = to;
            }
            painter.circle_filled(
                from,
                width * 0.5,
                Color32::from_gray(230).gamma_multiply(alpha),
            );
        };
        draw(&s.qd_rad, 0.35, 9.0);
        draw(&s.q_rad, 1.0, 6.0);
        painter.circle_filled(base, 6.0, Color32::from_gray(160));
        painter.text(
            rect.left_top() + vec2(6.0, 4.0),
            egui::Align2::LEFT_TOP,
            format!(
                "q = {:.1}°, {:.1}°   qd = {:.1}°, {:.1}° (ghost)",
                s.q_rad[0].to_degrees(),
                s.q_rad[1].to_degrees(),
                s.qd_rad[0].to_degrees(),
                s.qd_rad[1].to_degrees()
            ),
            egui::FontId::proportional(11.0),
            ui.visuals().text_color(),
        );
    }
}
