//! The window itself: its title names the plant and the run state, so a taskbar shows it
//! ("adaptune — simulated arm — Running", "adaptune — CAN arm — FAULT: e-stop"); it
//! opens at the size it had last time, or at the screen's size; and it remembers its
//! size in the configuration directory (`window.toml`) when it closes.
//!
//! Sends viewport commands only; size handling is on only for the real window
//! ([`WindowState::manage`]), never in tests.

use super::files::config_dir;
use crate::backend::{FaultCause, RunState};
use eframe::egui;
use std::path::PathBuf;

/// The size the window opens at when nothing is known (points).
pub const DEFAULT_SIZE: [f32; 2] = [1600.0, 1000.0];
/// The smallest size the layout is made for (points).
pub const MIN_SIZE: [f32; 2] = [1024.0, 640.0];

/// What a fault is, in a word or two: "e-stop", "overrun storm".
pub fn fault_short(cause: &FaultCause) -> &'static str {
    match cause {
        FaultCause::EStop => "e-stop",
        FaultCause::NonFinite(_) => "non-finite value",
        FaultCause::Diverged(_) => "diverged",
        FaultCause::LimitHit(_) => "limit hit",
        FaultCause::Plant(_) => "plant error",
        FaultCause::OverrunStorm { .. } => "overrun storm",
    }
}

/// The window title for a plant and run state.
pub fn title(can_arm: bool, state: RunState, fault: Option<&FaultCause>) -> String {
    let plant = if can_arm { "CAN arm" } else { "simulated arm" };
    let state = match (state, fault) {
        (RunState::Faulted, Some(cause)) => format!("FAULT: {}", fault_short(cause)),
        (RunState::Faulted, None) => "FAULT".to_string(),
        (other, _) => format!("{other:?}"),
    };
    format!("adaptune — {plant} — {state}")
}

/// Where this frame's floating windows (Help, Sweep, Replay) may be: the window below
/// the toolbar, so that none ever covers the E-STOP, Start, Stop or Reset.
pub fn floating_area(ctx: &egui::Context) -> egui::Rect {
    let screen = ctx.content_rect();
    let below = ctx
        .data(|d| d.get_temp::<f32>(toolbar_bottom_id()))
        .unwrap_or(screen.top() + 40.0);
    egui::Rect::from_min_max(egui::pos2(screen.left(), below + 2.0), screen.max)
}

/// Records where the toolbar ends this frame (see [`floating_area`]).
pub fn set_toolbar_bottom(ctx: &egui::Context, y: f32) {
    ctx.data_mut(|d| d.insert_temp(toolbar_bottom_id(), y));
}

fn toolbar_bottom_id() -> egui::Id {
    egui::Id::unique("adaptune-toolbar-bottom")
}

fn size_file() -> Option<PathBuf> {
    config_dir().map(|d| d.join("window.toml"))
}

/// The size saved when the window last closed (points), if any.
pub fn saved_size() -> Option<egui::Vec2> {
    let text = std::fs::read_to_string(size_file()?).ok()?;
    let value = |key: &str| -> Option<f32> {
        text.lines()
            .find_map(|l| l.trim().strip_prefix(key)?.trim().strip_prefix('='))?
            .trim()
            .parse()
            .ok()
    };
    let size = egui::vec2(value("width")?, value("height")?);
    (size.x >= MIN_SIZE[0] / 2.0 && size.y >= MIN_SIZE[1] / 2.0).then_some(size)
}

/// Per-frame window bookkeeping.
#[derive(Debug, Default)]
pub struct WindowState {
    /// Size the window to the screen on the first frame (when no size was saved) and
    /// save its size on close. Set for the real window only.
    pub manage: bool,
    /// The title sent last.
    pub title: Option<String>,
    sized: bool,
    inner_size: Option<egui::Vec2>,
}

impl WindowState {
    /// Sends the title when it changed; on the first frames of a managed window without
    /// a saved size, fills the screen.
    pub fn update(&mut self, ctx: &egui::Context, title: String) {
        if self.title.as_deref() != Some(title.as_str()) {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = Some(title);
        }
        let (inner, monitor) = ctx.input(|i| {
            let v = i.viewport();
            (v.inner_rect.map(|r| r.size()), v.monitor_size)
        });
        if inner.is_some() {
            self.inner_size = inner;
        }
        if self.manage && !self.sized {
            self.sized = true;
            if saved_size().is_none()
                && let (Some(inner), Some(monitor)) = (inner, monitor)
                && (inner.x < 0.9 * monitor.x || inner.y < 0.9 * monitor.y)
            {
                // A window manager maximises; without one (Xvfb, some kiosks) resize.
                ctx.send_viewport_cmd(egui::ViewportCommand::OuterPosition(egui::Pos2::ZERO));
                ctx.send_viewport_cmd(egui::ViewportCommand::InnerSize(monitor));
            }
        }
    }

    /// Writes the window's size for next time (managed windows only).
    pub fn save(&self) {
        let (true, Some(size), Some(path)) = (self.manage, self.inner_size, size_file()) else {
            return;
        };
        if let Some(dir) = path.parent() {
            // A failure shows in the write below.
            let _ = std::fs::create_dir_all(dir);
        }
        let written = std::fs::write(
            &path,
            format!(
                "# the adaptune window's size when it last closed (points)\nwidth = {}\nheight = {}\n",
                size.x.round(),
                size.y.round()
            ),
        );
        if let Err(e) = written {
            eprintln!(
                "cannot remember the window's size in {}: {e}",
                path.display()
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_title_names_the_plant_and_the_state() {
        assert_eq!(
            title(false, RunState::Running, None),
            "adaptune — simulated arm — Running"
        );
        assert_eq!(
            title(true, RunState::Faulted, Some(&FaultCause::EStop)),
            "adaptune — CAN arm — FAULT: e-stop"
        );
    }
}
