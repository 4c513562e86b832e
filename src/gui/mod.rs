//! The desktop GUI (eframe/egui): live gain tuning with plots, at the bench.
//!
//! One struct per panel, each with a `ui` method; they talk only to the [`Session`],
//! which talks only to the backend handle: commands out, telemetry and events in. Nothing
//! here touches controller state directly. Keyboard: Escape is the E-STOP, from anywhere;
//! F1 (or "?") is the help.
//!
//! The window is drawn for a software renderer too: panels are not filled (the window is
//! cleared to their colour), frames come only when data or input arrive (`repaint.rs`),
//! and the side panels shrink with the window, or fold away, so the plots stay whole.

use eframe::egui;
pub mod arm_override_view;
pub mod arm_view;
pub mod can_drives;
pub mod display;
pub mod drive_log;
pub mod export;
pub mod files;
pub mod gain_history;
pub mod gain_slider;
pub mod gains_panel;
pub mod give_back;
pub mod help;
pub mod history;
pub mod identify_job;
pub mod identify_plots;
pub mod identify_view;
pub mod metrics_panel;
pub mod plant_panel;
pub mod plots;
pub mod presets;
pub mod record_panel;
pub mod reference;
pub mod renderer;
pub mod repaint;
pub mod replay_results;
pub mod replay_view;
pub mod run_panel;
pub mod scenario_panel;
pub mod session;
pub mod status_bar;
pub mod style;
pub mod sweep_job;
pub mod sweep_panel;
pub mod sweep_plots;
pub mod sweep_result;
pub mod tune_fields;
pub mod tune_job;
pub mod tune_panel;
pub mod tune_plots;
pub mod tune_setup;
pub mod twin_allowance;
pub mod twin_view;
pub mod virtual_can_panel;
pub mod window;

pub use session::Session;

use crate::backend::RunState;
use std::time::{Duration, Instant};

/// The side panels' share of the window's width, and their bounds (points).
const CONTROLS_SHARE: f32 = 0.26;
const CONTROLS_WIDTH: (f32, f32) = (290.0, 410.0);
const SIDE_SHARE: f32 = 0.22;
const SIDE_WIDTH: (f32, f32) = (250.0, 340.0);
/// Below this window width the details panel starts folded.
const FOLD_SIDE_BELOW: f32 = 1100.0;

/// Which side panels show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PanelsShown {
    /// The left panel: plant, run settings, gains, scenario.
    pub controls: bool,
    /// The right panel: arm, metrics, history, presets, recording, limits, events.
    pub details: bool,
}

impl Default for PanelsShown {
    fn default() -> Self {
        Self {
            controls: true,
            details: true,
        }
    }
}

/// Where the panels were in the last frame (tests check that the plots stay whole).
#[derive(Debug, Clone, Copy, Default)]
pub struct PanelRects {
    pub controls: Option<egui::Rect>,
    pub details: Option<egui::Rect>,
    pub central: Option<egui::Rect>,
}

/// The whole window: the panels and the session they share.
pub struct AdaptuneApp {
    pub session: Session,
    pub run: run_panel::RunPanel,
    pub plant: plant_panel::PlantPanel,
    pub gains: gains_panel::GainsPanel,
    pub scenario: scenario_panel::ScenarioPanel,
    pub presets: presets::PresetsPanel,
    pub plots: plots::PlotsPanel,
    pub arm: arm_view::ArmView,
    pub metrics: metrics_panel::MetricsPanel,
    pub gain_history: gain_history::GainHistoryPanel,
    pub record: record_panel::RecordPanel,
    pub export: export::ExportPanel,
    pub status: status_bar::StatusBar,
    pub sweep: sweep_panel::SweepPanel,
    pub tune: tune_panel::TunePanel,
    pub help: help::Help,
    pub replay: replay_view::ReplayView,
    pub window: window::WindowState,
    pub panels: PanelsShown,
    pub panel_rects: PanelRects,
    /// The window width the panels were last folded for.
    folded_for: Option<bool>,
    style_installed: bool,
}

impl AdaptuneApp {
    pub fn new(session: Session) -> Self {
        Self {
            session,
            run: Default::default(),
            plant: Default::default(),
            gains: Default::default(),
            scenario: Default::default(),
            presets: Default::default(),
            plots: Default::default(),
            arm: Default::default(),
            metrics: Default::default(),
            gain_history: Default::default(),
            record: Default::default(),
            export: Default::default(),
            status: Default::default(),
            sweep: Default::default(),
            tune: Default::default(),
            help: Default::default(),
            replay: Default::default(),
            window: Default::default(),
            panels: Default::default(),
            panel_rects: Default::default(),
            folded_for: None,
            style_installed: false,
        }
    }

    /// The window title for what runs now.
    pub fn title(&self) -> String {
        window::title(
            self.plant.link != plant_panel::CanLink::Off,
            self.session.state,
            self.session.fault.as_ref(),
        )
    }

    /// One frame: drain the backend, then draw every panel.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let started = Instant::now();
        let ctx = ui.ctx().clone();
        if !self.style_installed {
            // The window installs it before the first frame; this covers any other host.
            style::install(&ctx);
            self.style_installed = true;
        }
        // Backend events wake the window (a new session after a plant swap too).
        self.session.wake_on_events(repaint::event_waker(&ctx));
        let blocks = self.session.poll();
        if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
            // The E-STOP, and nothing typed, staged or held goes with it.
            self.gains.on_estop();
            self.session.estop();
        }
        self.help.handle_keys(&ctx);
        self.window.update(&ctx, self.title());
        self.record.mean_window_s = self.plots.mean_window_s;
        self.export.poll();

        let width = ctx.content_rect().width();
        let narrow = width < FOLD_SIDE_BELOW;
        if self.folded_for != Some(narrow) {
            // Fold the details away on a narrow window (and back when it widens).
            self.panels.details = !narrow;
            self.folded_for = Some(narrow);
        }
        let frame = panel_frame(ui.style());
        let toolbar = egui::Panel::top("toolbar").frame(frame).show(ui, |ui| {
            ui.horizontal(|ui| {
                self.run.toolbar(ui, &mut self.session);
                let can_arm = self.plant.link != plant_panel::CanLink::Off;
                run_panel::RunPanel::pace(ui, &self.session, can_arm);
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    if ui
                        .button(" ? ")
                        .on_hover_text("Help: shortcuts and how to tune (F1)")
                        .clicked()
                    {
                        self.help.open = !self.help.open;
                    }
                    ui.toggle_value(&mut self.panels.details, "Details")
                        .on_hover_text(
                            "Show or fold the right panel (arm, metrics, presets, recording)",
                        );
                    ui.toggle_value(&mut self.panels.controls, "Controls")
                        .on_hover_text("Show or fold the left panel (plant, gains, scenario)");
                    self.tune.toggle_button(ui);
                    self.sweep.toggle_button(ui);
                });
            });
        });
        window::set_toolbar_bottom(&ctx, toolbar.response.rect.bottom());
        egui::Panel::bottom("status")
            .frame(frame)
            .show(ui, |ui| self.status.ui(ui, &self.session));
        self.panel_rects = PanelRects::default();
        if self.panels.controls {
            let w = (CONTROLS_SHARE * width).clamp(CONTROLS_WIDTH.0, CONTROLS_WIDTH.1);
            let r = egui::Panel::left("controls")
                .frame(frame)
                .resizable(true)
                .default_size(w)
                .size_range(CONTROLS_WIDTH.0..=w.max(CONTROLS_WIDTH.0))
                .show(ui, |ui| self.controls_ui(ui));
            self.panel_rects.controls = Some(r.response.rect);
        }
        if self.panels.details {
            let w = (SIDE_SHARE * width).clamp(SIDE_WIDTH.0, SIDE_WIDTH.1);
            let r = egui::Panel::right("side")
                .frame(frame)
                .resizable(true)
                .default_size(w)
                .size_range(SIDE_WIDTH.0..=w.max(SIDE_WIDTH.0))
                .show(ui, |ui| self.details_ui(ui));
            self.panel_rects.details = Some(r.response.rect);
        }
        let central = egui::CentralPanel::default()
            .frame(egui::Frame::central_panel(ui.style()).fill(egui::Color32::TRANSPARENT))
            .show(ui, |ui| {
                let view = self.plots.view_s();
                let rect = self.plots.plots_rect;
                let mut pin = None;
                self.plots.ui(ui, &self.session, |ui, session| {
                    ui.menu_button("Export", |ui| self.export.menu(ui, session, view, rect));
                    ui.menu_button(reference::panel::MENU, |ui| {
                        pin = reference::panel::menu(ui, session);
                    })
                    .response
                    .on_hover_text("Pin a run to compare the live one against");
                    reference::panel::legend(ui, session);
                    if ui
                        .button("Replay…")
                        .on_hover_text(
                            "Open a recording and see what other estimator gains would have done on it",
                        )
                        .clicked()
                    {
                        self.replay.open = true;
                    }
                    if let Some((text, is_error)) = &self.export.message {
                        let text = egui::RichText::new(style::displayable(text)).small();
                        if *is_error {
                            ui.colored_label(gains_panel::ERROR_RED, text);
                        } else {
                            ui.label(text);
                        }
                    }
                });
                if let Some(action) = pin {
                    action.apply(&mut self.session);
                }
            });
        self.panel_rects.central = Some(central.response.rect);
        self.help.show(&ctx);
        let can_arm = self.plant.link != plant_panel::CanLink::Off;
        self.replay.offer(self.record.last_saved());
        self.replay.show(&ctx, &mut self.session, can_arm);
        let on_can = sweep_panel::on_can_arm(&self.plant);
        self.sweep.window(&ctx, &mut self.session, on_can);
        self.tune.window(&ctx, &mut self.session, on_can);
        if blocks > 0 && self.session.state == RunState::Running {
            // Data flow: the next frame one interval on (the backend's callback asks the
            // same); with no data, only input and events repaint.
            ctx.request_repaint_after(repaint::interval());
        }
        self.metrics
            .record_frame_ms(started.elapsed().as_secs_f64() * 1e3);
    }

    fn controls_ui(&mut self, ui: &mut egui::Ui) {
        egui::ScrollArea::vertical()
            .id_salt("controls-scroll")
            .show(ui, |ui| {
                let preset = self.presets.path.clone();
                self.plant.ui(ui, &mut self.session, &preset);
                arm_override_view::ui(ui, &mut self.session);
                ui.add_space(4.0);
                self.run.ui(ui, &mut self.session);
                ui.separator();
                self.gains.on_can_arm = sweep_panel::on_can_arm(&self.plant);
                egui::CollapsingHeader::new("Gains")
                    .default_open(true)
                    .show(ui, |ui| self.gains.ui(ui, &mut self.session));
                egui::CollapsingHeader::new("Scenario")
                    .default_open(true)
                    .show(ui, |ui| self.scenario.ui(ui, &mut self.session));
            });
    }

    fn details_ui(&mut self, ui: &mut egui::Ui) {
        egui::ScrollArea::vertical()
            .id_salt("side-scroll")
            .show(ui, |ui| {
                self.arm.ui(ui, &self.session);
                ui.add_space(4.0);
                self.metrics.ui(ui, &self.session);
                ui.separator();
                self.gain_history.ui(ui, &mut self.session);
                ui.separator();
                self.presets.ui(ui, &mut self.session, &mut self.plant);
                ui.separator();
                self.record.ui(ui, &self.session);
                ui.separator();
                self.scenario.limits_ui(ui, &self.session);
                ui.separator();
                ui.label(egui::RichText::new("Backend events").strong());
                self.status.event_log_ui(ui, &self.session);
            });
    }
}

/// A panel frame without a fill: the window is cleared to the panel colour
/// ([`AdaptuneApp::clear_color`]), so filling every panel again would only shade each
/// pixel twice (a software renderer's frame time is mostly pixels).
pub fn panel_frame(style: &egui::Style) -> egui::Frame {
    egui::Frame::side_top_panel(style).fill(egui::Color32::TRANSPARENT)
}

impl Drop for AdaptuneApp {
    /// Window closed: finalize the recording while the backend still runs, remember
    /// the window's size, and say what was written.
    fn drop(&mut self) {
        self.record.shutdown();
        self.window.save();
        if let Some(path) = self.record.last_saved() {
            eprintln!("the last recording of this session: {}", path.display());
        }
    }
}

impl eframe::App for AdaptuneApp {
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}

/// How often the window's signal watcher looks at the Ctrl-C/SIGTERM/SIGHUP flag.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Closes the window when Ctrl-C, SIGTERM or SIGHUP arrives, as if the user closed it: the app is
/// dropped, so the recording is finalized and the backend stops the arm (a CAN arm's
/// drives get a quick stop, then a disable). A second signal exits at once.
fn watch_signals(ctx: egui::Context, interrupt: crate::run::Interrupt) {
    let spawned = std::thread::Builder::new()
        .name("adaptune-signals".into())
        .spawn(move || {
            while !interrupt.requested() {
                std::thread::sleep(SIGNAL_POLL);
            }
            eprintln!(
                "{}: closing the window (the arm stops, the recording is finalized); press Ctrl-C again to quit at once",
                interrupt.cause()
            );
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            ctx.request_repaint();
        });
    if let Err(e) = spawned {
        eprintln!("cannot watch for Ctrl-C ({e}); close the window to stop");
    }
}

/// Opens the window on the bench default (Table 2 preset, simulated arm, 1 kHz real time):
/// at its last size, or filling the screen.
pub fn run_window() -> Result<(), String> {
    let var = |name: &str| std::env::var(name).ok();
    if let Some(why) = display::missing_display(var) {
        return Err(why);
    }
    let interrupt = crate::run::Interrupt::install()
        .map_err(|e| format!("cannot install the Ctrl-C handler: {e}"))?;
    let mut viewport = egui::ViewportBuilder::default()
        .with_title(window::title(false, RunState::Idle, None))
        .with_min_inner_size(window::MIN_SIZE);
    viewport = match window::saved_size() {
        Some(size) => viewport.with_inner_size(size),
        None => viewport
            .with_inner_size(window::DEFAULT_SIZE)
            .with_maximized(true),
    };
    let options = eframe::NativeOptions {
        viewport,
        ..Default::default()
    };
    eframe::run_native(
        "adaptune",
        options,
        Box::new(|cc| {
            watch_signals(cc.egui_ctx.clone(), interrupt);
            style::install(&cc.egui_ctx);
            if let Some(name) = renderer::configure(cc) {
                eprintln!("software renderer ({name}): lines drawn without anti-aliasing, for speed (\"smooth lines\" in the plots' toolbar)");
            }
            let session = Session::bench_default(Some(repaint::telemetry_waker(&cc.egui_ctx)))?;
            let mut app = AdaptuneApp::new(session);
            app.style_installed = true;
            app.window.manage = true;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| display::window_error(&e.to_string(), var))
}
