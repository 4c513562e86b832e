//! Help (F1, or "?" when no field is being typed in, or the toolbar's "?"): the keyboard
//! and mouse shortcuts, and a short guide to tuning: what each gain does and what to watch
//! (from the paper's §4.1 advice, SPEC §6).
//!
//! Plain text; owns only whether it is open.

use eframe::egui;
use egui::RichText;

/// The help window's title (tests find it by this name).
pub const HELP_TITLE: &str = "Help: shortcuts and how to tune";

/// Keyboard and mouse, in the order a newcomer needs them.
pub const SHORTCUTS: &[(&str, &str)] = &[
    (
        "Escape",
        "E-STOP: zero torque and a fault, from anywhere (also while typing)",
    ),
    ("F1 or ?", "this help"),
    ("drag a plot", "pan the time axis (leaves follow mode)"),
    ("scroll, ctrl+scroll", "zoom time, zoom both axes"),
    ("right-drag", "box zoom"),
    ("double-click a plot", "back to follow mode"),
    ("click a legend name", "hide or show that trace"),
    (
        "Enter or leave a field",
        "send a typed gain; an out-of-range value is not sent",
    ),
    (
        "drag a slider",
        "live change; one gain-history entry per drag",
    ),
];

/// What each gain does and what to watch, gain by gain.
pub const TUNING: &[(&str, &str)] = &[
    (
        "κ (filter time constant)",
        "Must be well below 1/kFF, so the filters are faster than W and N learn. Too \
         small and the filtered regressor gets noisy.",
    ),
    (
        "kFF (forgetting factor)",
        "Larger learns faster, but W must stay nonsingular: watch cond(W) (below about \
         200 means enough excitation) and λmin(W) (it must not fall to zero).",
    ),
    (
        "γ1, γ2 (adaptation weights Γ)",
        "Larger converges faster but is oversensitive to the sliding error: the mass \
         estimates' envelopes widen. Watch the estimates against the dashed true masses.",
    ),
    (
        "ω1 (normalised sliding adaptation)",
        "Must be large enough to dominate the disturbance; it drives the finite-time \
         convergence and sets the chattering of R (each step moves the estimates by about Γ·ω1·dt).",
    ),
    (
        "ω2 (linear sliding adaptation)",
        "Smooth pull of WΘ − N towards zero (Θ the estimate); WΘ − N measures the parameter error directly.",
    ),
    (
        "Kr1, Kr2 (tracking gains)",
        "Kr2 is the linear feedback on r, Kr1 the sliding term r/‖r‖. Larger tracks \
         tighter; at 1 kHz a large Kr2 nears the discrete loop's stability limit.",
    ),
    (
        "λ1, λ2 (sliding surface Λ)",
        "How fast the error decays on the surface r = ė + Λe.",
    ),
    (
        "ε (boundary layers)",
        "0 is the paper's law. A small ε replaces x/‖x‖ by x/max(‖x‖, ε) and tames the \
         chattering you see in τ and R, at some cost in accuracy.",
    ),
];

/// What to watch while tuning.
pub const WATCH: &[&str] = &[
    "mass estimates: the means should settle on the dashed true masses (m2 in about 3 s, m1 in under 20 s with the paper's gains)",
    "WΘ − N near zero once the estimates converge; R chatters about ±ω1",
    "tracking error qd − q small; torque within its dashed limits",
    "cond(W) below the red dashed 200 line; the title turns red above it",
    "the metrics beside the arm: E_IAE per mass and joint, when each estimate entered 2%",
];

/// Whether the help is open.
#[derive(Debug, Default)]
pub struct Help {
    pub open: bool,
}

impl Help {
    /// F1 anywhere, or "?" while no text field has the keyboard.
    pub fn handle_keys(&mut self, ctx: &egui::Context) {
        let typing = ctx.memory(|m| m.focused().is_some());
        let (f1, question) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::F1),
                i.events
                    .iter()
                    .any(|e| matches!(e, egui::Event::Text(t) if t == "?")),
            )
        });
        if f1 || (question && !typing) {
            self.open = !self.open;
        }
    }

    pub fn show(&mut self, ctx: &egui::Context) {
        let mut open = self.open;
        egui::Window::new(HELP_TITLE)
            .open(&mut open)
            .default_width(560.0)
            .default_height(520.0)
            .vscroll(true)
            .collapsible(false)
            .constrain_to(super::window::floating_area(ctx))
            .show(ctx, |ui| {
                ui.label(RichText::new("Keyboard and mouse").strong());
                egui::Grid::new("help-keys").num_columns(2).show(ui, |ui| {
                    for (key, what) in SHORTCUTS {
                        ui.label(RichText::new(*key).monospace());
                        ui.label(*what);
                        ui.end_row();
                    }
                });
                ui.add_space(8.0);
                ui.label(RichText::new("How to tune (the paper's §4.1 advice)").strong());
                for (gain, what) in TUNING {
                    ui.label(RichText::new(*gain).strong());
                    ui.label(*what);
                    ui.add_space(2.0);
                }
                ui.add_space(6.0);
                ui.label(RichText::new("What to watch").strong());
                for w in WATCH {
                    ui.label(format!("· {w}"));
                }
            });
        self.open = open;
    }
}
