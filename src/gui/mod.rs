//! The desktop GUI (eframe/egui): live gain tuning with plots, at the bench.
//!
//! One struct per panel, each with a `ui` method; they talk only to the [`Session`],
//! which talks only to the backend handle: commands out, telemetry and events in. Nothing
//! here touches controller state directly. Keyboard: Escape is the E-STOP, from anywhere.

use eframe::egui;
pub mod arm_view;
pub mod can_drives;
pub mod drive_log;
pub mod gain_history;
pub mod gains_panel;
pub mod history;
pub mod metrics_panel;
pub mod plant_panel;
pub mod plots;
pub mod record_panel;
pub mod run_panel;
pub mod scenario_panel;
pub mod session;
pub mod status_bar;
pub mod twin_view;
pub mod virtual_can_panel;

pub use session::Session;

use std::sync::Arc;
use std::time::{Duration, Instant};

/// How often the backend's telemetry asks for a repaint at most (about 30 frames/s).
pub const REPAINT_INTERVAL: Duration = Duration::from_millis(33);
/// How often the window polls for events when no telemetry flows (paused, stopped).
pub const IDLE_POLL_INTERVAL: Duration = Duration::from_millis(200);

/// The whole window: the panels and the session they share.
pub struct AdaptuneApp {
    pub session: Session,
    pub run: run_panel::RunPanel,
    pub plant: plant_panel::PlantPanel,
    pub gains: gains_panel::GainsPanel,
    pub scenario: scenario_panel::ScenarioPanel,
    pub plots: plots::PlotsPanel,
    pub arm: arm_view::ArmView,
    pub metrics: metrics_panel::MetricsPanel,
    pub gain_history: gain_history::GainHistoryPanel,
    pub record: record_panel::RecordPanel,
    pub status: status_bar::StatusBar,
}

impl AdaptuneApp {
    pub fn new(session: Session) -> Self {
        Self {
            session,
            run: Default::default(),
            plant: Default::default(),
            gains: Default::default(),
            scenario: Default::default(),
            plots: Default::default(),
            arm: Default::default(),
            metrics: Default::default(),
            gain_history: Default::default(),
            record: Default::default(),
            status: Default::default(),
        }
    }

    /// One frame: drain the backend, then draw every panel.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let started = Instant::now();
        self.session.poll();
        if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
            self.session.estop();
        }
        egui::Panel::top("toolbar").show(ui, |ui| self.run.toolbar(ui, &mut self.session));
        egui::Panel::bottom("status").show(ui, |ui| self.status.ui(ui, &self.session));
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(410.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .id_salt("controls-scroll")
                    .show(ui, |ui| {
                        let preset = self.scenario.preset_path.clone();
                        self.plant.ui(ui, &mut self.session, &preset);
                        ui.add_space(4.0);
                        self.run.ui(ui, &mut self.session);
                        ui.separator();
                        egui::CollapsingHeader::new("Gains")
                            .default_open(true)
                            .show(ui, |ui| self.gains.ui(ui, &mut self.session));
                        egui::CollapsingHeader::new("Scenario")
                            .default_open(true)
                            .show(ui, |ui| self.scenario.ui(ui, &mut self.session));
                    });
            });
        egui::Panel::right("side")
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .id_salt("side-scroll")
                    .show(ui, |ui| {
                        self.arm.ui(ui, &self.session);
                        ui.add_space(4.0);
                        self.metrics.ui(ui, &self.session);
                        ui.separator();
                        self.gain_history.ui(ui, &mut self.session);
                        ui.separator();
                        self.scenario.presets_ui(ui, &mut self.session);
                        ui.separator();
                        self.record.ui(ui, &self.session);
                        ui.separator();
                        self.scenario.limits_ui(ui, &self.session);
                        ui.separator();
                        ui.label(egui::RichText::new("Backend events").strong());
                        self.status.event_log_ui(ui, &self.session);
                    });
            });
        egui::CentralPanel::default().show(ui, |ui| self.plots.ui(ui, &self.session));
        if self.session.state != crate::backend::RunState::Running {
            // No telemetry, so no repaint from the backend: keep draining its events.
            ui.ctx().request_repaint_after(IDLE_POLL_INTERVAL);
        }
        self.metrics
            .record_frame_ms(started.elapsed().as_secs_f64() * 1e3);
    }
}

impl Drop for AdaptuneApp {
    /// Window closed: finalize the recording while the backend still runs.
    fn drop(&mut self) {
        self.record.shutdown();
    }
}

impl eframe::App for AdaptuneApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}

/// Opens the window on the bench default (Table 2 preset, simulated arm, 1 kHz real time).
pub fn run_window() -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1600.0, 1000.0])
            .with_title("adaptune: robust adaptive arm controller tuning"),
        ..Default::default()
    };
    eframe::run_native(
        "adaptune",
        options,
        Box::new(|cc| {
            let ctx = cc.egui_ctx.clone();
            let repaint: Arc<dyn Fn() + Send + Sync> =
                Arc::new(move || ctx.request_repaint_after(REPAINT_INTERVAL));
            let session = Session::bench_default(Some(repaint))?;
            Ok(Box::new(AdaptuneApp::new(session)))
        }),
    )
    .map_err(|e| {
        format!("{e} (no display? `adaptune run --scenario table4` runs without a window)")
    })
}
