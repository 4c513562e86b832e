//! The plant selector: the simulated arm, the real one over CAN (issue 6), or the virtual
//! CAN arm in process (the same `CanPlant` against in-process virtual EPOS drives, with
//! optional deliberate mismatches to rehearse configuration mistakes).
//!
//! CAN shows the interface, the drives' node ids and profiles (from the preset's `[can]`
//! section, or the `example_bert2` defaults) and a Connect button. Connect first checks
//! what can fail without touching the running backend (the settings, the controller
//! rate against the SYNC rate, the twin's horizon, opening the bus); only then is the
//! simulation's backend shut down and a real-time backend on the [`CanPlant`] (or the
//! [`VirtualCanArm`]) spawned with the sim twin beside it, **not started**. That backend
//! brings the drives up at spawn (NMT, SDO configuration); nothing is enabled until
//! Start. "Back to simulation" shuts the CAN backend down (quick stop, drives disabled)
//! and restores the simulation.
//!
//! Each drive's live state (statusword, CiA 402 and NMT state, last EMCY with its error
//! register, TPDO and heartbeat counts) and the bus counters come from the backend's
//! `Drives` events ([`super::can_drives`]); a failed bring-up also goes to the status bar.

use super::gains_panel::{ERROR_RED, OK_GREEN, PENDING_AMBER, displayable};
use super::session::Session;
use crate::backend::{Command, EndAction, FaultCause, Pacing, RunState};
use crate::config::load_scenario_file;
use crate::model::BERT2_JOINT_NAMES;
use crate::plant::Plant;
use crate::plant::can::settings::example_bert2;
use crate::plant::can::virtual_can::mismatch_text;
use crate::plant::can::{CanBus, CanFile, CanPlant, DriveMismatch, SocketCanBus, VirtualCanArm};
use crate::scenario::Scenario;
use eframe::egui;
use egui::RichText;
use std::sync::Arc;

/// Opens a CAN interface by name; the error in words.
pub type BusOpener = Box<dyn Fn(&str) -> Result<Box<dyn CanBus>, String>>;

/// The default interface when the preset has no `[can]` section.
pub const DEFAULT_IFACE: &str = "can0";
/// The Connect button's label (tests find it by this name).
pub const CONNECT_LABEL: &str = "Connect";
/// The label of the button that restores the simulation.
pub const BACK_TO_SIM_LABEL: &str = "Back to simulation";
/// The radio buttons' labels.
pub const SIM_LABEL: &str = "Simulated BERT II arm (RK4)";
pub const CAN_LABEL: &str = "Real arm over CAN (CANopen, EPOS)";
pub const VIRTUAL_CAN_LABEL: &str = "Virtual CAN arm (in process, no hardware)";

/// The opener of the real thing: a SocketCAN socket on the interface.
pub fn socketcan_opener() -> BusOpener {
    Box::new(|iface| {
        SocketCanBus::open(iface)
            .map(|bus| Box::new(bus) as Box<dyn CanBus>)
            .map_err(|e| e.to_string())
    })
}

/// What "Back to simulation" restores.
type SimToRestore = (Scenario<2>, EndAction, Option<super::session::ArmOverride>);

/// Which plant the user is looking at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantChoice {
    Sim,
    Can,
    /// The CAN plant against in-process virtual drives.
    VirtualCan,
}

impl PlantChoice {
    /// Whether this choice drives a CAN plant (real or virtual).
    pub fn is_can(self) -> bool {
        self != PlantChoice::Sim
    }
}

/// What the session's backend runs, as far as the plant panel knows.
#[derive(Debug, Clone, PartialEq)]
pub enum CanLink {
    /// The session runs the simulation.
    Off,
    /// The CAN backend is bringing the drives up (no Ready event yet).
    BringingUp,
    /// Bring-up done, nothing enabled: "node 1 epos2, node 2 epos4".
    Connected(String),
    /// Bring-up failed: the backend's error, naming the node and object.
    BringUpFailed(String),
}

/// The plant section of the controls.
pub struct PlantPanel {
    pub choice: PlantChoice,
    /// The CAN settings Connect uses (the interface and node ids are editable).
    pub can: CanFile,
    /// Where [`Self::can`] came from, in words.
    pub can_source: String,
    /// Opens the bus on Connect; SocketCAN unless a test injects another.
    pub open_bus: BusOpener,
    /// The pacing of the simulation "Back to simulation" restores.
    pub sim_pacing: Pacing,
    pub link: CanLink,
    /// Why the last Connect did not get as far as a backend (settings, rate, bus).
    pub connect_error: Option<String>,
    /// How often this panel has replaced the session (a new backend): anything that
    /// subscribed to the old one (a recorder) re-subscribes when this changes.
    pub session_swaps: u64,
    /// The virtual drives' deliberate mismatches (virtual CAN arm only).
    pub mismatch: [DriveMismatch; 2],
    /// The overrun-storm fault's limit: missed deadlines in one second (0: never);
    /// `None` is the default, 10% of the rate.
    pub overrun_storm_per_s: Option<u64>,
    /// The simulation to restore: its scenario, end action and arm override ("Use this
    /// arm") when Connect replaced it.
    sim: Option<SimToRestore>,
    can_loaded: bool,
}

impl Default for PlantPanel {
    fn default() -> Self {
        Self {
            choice: PlantChoice::Sim,
            can: example_bert2(DEFAULT_IFACE),
            can_source: "the example_bert2 defaults".into(),
            open_bus: socketcan_opener(),
            sim_pacing: Pacing::RealTime,
            link: CanLink::Off,
            connect_error: None,
            session_swaps: 0,
            mismatch: [DriveMismatch::default(); 2],
            overrun_storm_per_s: None,
            sim: None,
            can_loaded: false,
        }
    }
}

/// Whether `text` names node `node` ("node 1:" but not "node 12").
pub fn mentions_node(text: &str, node: u8) -> bool {
    let needle = format!("node {node}");
    text.match_indices(&needle).any(|(i, m)| {
        !text[i + m.len()..]
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_digit())
    })
}

fn repaint_for(ctx: &egui::Context) -> Option<Arc<dyn Fn() + Send + Sync>> {
    Some(super::repaint::telemetry_waker(ctx))
}

impl PlantPanel {
    /// "node 1 epos2, node 2 epos4".
    pub fn drives_summary(&self) -> String {
        self.can
            .joints
            .iter()
            .map(|j| format!("node {} {:?}", j.node_id, j.profile).to_lowercase())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Takes the `[can]` section of the preset file (name or path), or the
    /// `example_bert2` defaults on `can0` when it has none.
    pub fn load_can_from_preset(&mut self, preset: &str) {
        self.can_loaded = true;
        match load_scenario_file(preset.trim()) {
            Ok((file, origin)) => match file.can {
                Some(can) => {
                    self.can = can;
                    self.can_source = format!("the [can] section of {origin}");
                }
                None => {
                    self.can = example_bert2(DEFAULT_IFACE);
                    self.can_source =
                        format!("the example_bert2 defaults ({origin} has no [can] section)");
                }
            },
            Err(e) => {
                self.can = example_bert2(DEFAULT_IFACE);
                self.can_source = format!("the example_bert2 defaults (preset: {e})");
            }
        }
    }

    /// Takes the `[can]` section of a preset that was loaded (any source); `origin` says
    /// where it came from.
    pub fn set_can(&mut self, can: CanFile, origin: &str) {
        self.can = can;
        self.can_source = origin.to_string();
        self.can_loaded = true;
    }

    /// Follows the CAN backend's bring-up through the session's events; a failed bring-up
    /// also goes to the status bar.
    pub fn observe(&mut self, session: &mut Session) {
        let before = self.link.clone();
        self.observe_link(session);
        if let (CanLink::BringUpFailed(text), false) =
            (&self.link, matches!(before, CanLink::BringUpFailed(_)))
        {
            session.last_error = Some(format!("CAN bring-up failed: {text}"));
        }
    }

    fn observe_link(&mut self, session: &Session) {
        if self.link != CanLink::BringingUp {
            return;
        }
        if session.plant_description.is_empty() {
            // A backend that refused its configuration or crashed never gets to Ready.
            let ended = session.event_log.iter().find(|(_, text)| {
                text.starts_with("spawn refused: ") || text.starts_with("backend crashed: ")
            });
            if let Some((_, text)) = ended {
                self.link = CanLink::BringUpFailed(text.clone());
            }
            return;
        }
        // The backend reports a failed bring-up as a fault before its Ready event.
        self.link = match (&session.fault, session.state) {
            (Some(FaultCause::Plant(text)), RunState::Faulted) => {
                CanLink::BringUpFailed(text.clone())
            }
            (Some(cause), RunState::Faulted) => CanLink::BringUpFailed(cause.to_string()),
            _ => CanLink::Connected(self.drives_summary()),
        };
    }

    /// The plant section: the radio, and for CAN the settings, Connect and drive states.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session, preset_path: &str) {
        self.observe(session);
        ui.label(RichText::new("Plant").strong());
        let can_live = self.link != CanLink::Off;
        let before = self.choice;
        ui.add_enabled_ui(!can_live, |ui| {
            ui.radio_value(&mut self.choice, PlantChoice::Sim, SIM_LABEL)
                .on_disabled_hover_text("Use \"Back to simulation\" to leave the CAN arm");
            ui.radio_value(&mut self.choice, PlantChoice::Can, CAN_LABEL)
                .on_hover_text("A real arm never starts by itself: Connect, then Start");
            ui.radio_value(&mut self.choice, PlantChoice::VirtualCan, VIRTUAL_CAN_LABEL)
                .on_hover_text(
                    "The real CAN plant (codec, bring-up, CiA 402) against in-process virtual EPOS drives: rehearse without a bus",
                );
        });
        if before != self.choice && self.choice.is_can() && !self.can_loaded {
            self.load_can_from_preset(preset_path);
        }
        if self.choice.is_can() || can_live {
            self.can_ui(ui, session, preset_path);
        }
        if !session.plant_description.is_empty() {
            let text = format!("the backend runs: {}", session.plant_description);
            ui.label(RichText::new(displayable(&text)).small().weak());
        }
    }

    fn can_ui(&mut self, ui: &mut egui::Ui, session: &mut Session, preset_path: &str) {
        let editable = self.link == CanLink::Off;
        let is_virtual = self.choice == PlantChoice::VirtualCan;
        ui.add_enabled_ui(editable, |ui| {
            ui.horizontal(|ui| {
                if !is_virtual {
                    let l = ui.label("Interface");
                    ui.add(
                        egui::TextEdit::singleline(&mut self.can.bus.interface).desired_width(90.0),
                    )
                    .labelled_by(l.id);
                }
                if ui
                    .button("Reload [can] from preset")
                    .on_hover_text(format!("Read the [can] section of {}", preset_path.trim()))
                    .clicked()
                {
                    self.load_can_from_preset(preset_path);
                }
            });
        });
        ui.label(
            RichText::new(format!("Settings: {}", displayable(&self.can_source)))
                .small()
                .weak(),
        );
        let states = self.drive_states(session);
        egui::Grid::new("can-drives")
            .striped(true)
            .num_columns(5)
            .show(ui, |ui| {
                ui.label("joint");
                ui.label("node id");
                ui.label("profile");
                ui.label("drive");
                ui.label("CiA 402 state");
                ui.end_row();
                for (i, joint) in self.can.joints.iter_mut().enumerate() {
                    let name = BERT2_JOINT_NAMES.get(i).copied().unwrap_or("joint");
                    ui.label(name);
                    ui.add_enabled(
                        editable,
                        egui::DragValue::new(&mut joint.node_id).range(1..=127),
                    )
                    .accessible_name(format!("node id of the {name}"));
                    ui.label(format!("{:?}", joint.profile).to_lowercase());
                    let (colour, text) = states
                        .get(i)
                        .cloned()
                        .unwrap_or((PENDING_AMBER, String::new()));
                    ui.colored_label(colour, displayable(&text));
                    let live = (self.link != CanLink::Off)
                        .then(|| {
                            super::can_drives::status_of(session.drives.as_ref(), joint.node_id)
                        })
                        .flatten();
                    match live {
                        Some(d) => ui.colored_label(
                            super::can_drives::state_colour(d.state()),
                            d.state_text(),
                        ),
                        None => ui.label("-"),
                    };
                    ui.end_row();
                }
            });
        if is_virtual {
            super::virtual_can_panel::mismatch_ui(ui, &mut self.mismatch, editable);
        }
        super::virtual_can_panel::twin_ui(ui, &mut self.can, editable);
        super::virtual_can_panel::storm_ui(
            ui,
            &mut self.overrun_storm_per_s,
            session.scenario.rate_hz,
            editable,
        );
        let sync_ms = self.can.bus.sync_period_ms;
        let rate_ok = (session.scenario.rate_hz * sync_ms * 1e-3 - 1.0).abs() < 1e-6;
        let rate_text = format!(
            "SYNC every {sync_ms} ms ({} Hz); the scenario runs at {} Hz",
            1e3 / sync_ms,
            session.scenario.rate_hz
        );
        if rate_ok {
            ui.label(RichText::new(rate_text).small().weak());
        } else {
            ui.colored_label(ERROR_RED, format!("{rate_text}: they must be equal"));
        }
        ui.horizontal(|ui| {
            if ui
                .add_enabled(editable, egui::Button::new(CONNECT_LABEL))
                .on_hover_text(
                    "Shut the simulation down, open the bus and bring the drives up; nothing is enabled until Start",
                )
                .clicked()
            {
                let repaint = repaint_for(ui.ctx());
                self.connect_error = self.connect(session, repaint).err();
                if let Some(e) = &self.connect_error {
                    session.last_error = Some(format!("Connect: {e}"));
                }
            }
            if ui
                .button(BACK_TO_SIM_LABEL)
                .on_hover_text("Shut the CAN backend down (drives disabled) and run the simulation")
                .clicked()
            {
                let repaint = repaint_for(ui.ctx());
                self.connect_error = self.back_to_simulation(session, repaint).err();
            }
        });
        self.status_ui(ui, session);
    }

    fn status_ui(&self, ui: &mut egui::Ui, session: &Session) {
        if let Some(e) = &self.connect_error {
            ui.colored_label(ERROR_RED, displayable(e));
        }
        match &self.link {
            CanLink::Off => {
                ui.label(
                    RichText::new("Not connected: the simulation runs until Connect succeeds.")
                        .small()
                        .weak(),
                );
            }
            CanLink::BringingUp => {
                ui.colored_label(PENDING_AMBER, "bringing the drives up…");
            }
            CanLink::Connected(drives) => {
                let drives = if self.choice == PlantChoice::VirtualCan {
                    format!("{drives} (virtual)")
                } else {
                    drives.clone()
                };
                let text = match session.state {
                    RunState::Idle | RunState::Stopped => {
                        format!("connected: {drives} — press Start to enable")
                    }
                    RunState::Running => format!("connected: {drives} — enabled, running"),
                    RunState::Paused => format!("connected: {drives} — disabled (paused)"),
                    RunState::Faulted => {
                        format!("connected: {drives} — quick stop sent (fault); clear it first")
                    }
                };
                ui.colored_label(OK_GREEN, text);
            }
            CanLink::BringUpFailed(text) => {
                ui.colored_label(ERROR_RED, format!("bring-up failed: {}", displayable(text)));
                ui.label(
                    RichText::new("Go back to the simulation, fix the bench or the settings, and Connect again.")
                        .small()
                        .weak(),
                );
            }
        }
        if self.link != CanLink::Off {
            if self.choice == PlantChoice::VirtualCan
                && let Some(m) = mismatch_text(&self.mismatch)
            {
                ui.colored_label(
                    ERROR_RED,
                    format!("REHEARSAL MISMATCH, not a clean run: {m}"),
                );
            }
            super::can_drives::drives_ui(ui, session);
        }
    }

    /// Per joint: the colour and words of its drive's state, as far as the backend says.
    pub fn drive_states(&self, session: &Session) -> Vec<(egui::Color32, String)> {
        // The full texts are below the table (bring-up) and in the toolbar (faults).
        let fault = match &self.link {
            CanLink::BringUpFailed(text) => Some(text.clone()),
            _ => session.fault.as_ref().map(|f| f.to_string()),
        };
        self.can
            .joints
            .iter()
            .map(|j| {
                let named = fault
                    .as_deref()
                    .is_some_and(|f| mentions_node(f, j.node_id));
                match &self.link {
                    CanLink::Off => (PENDING_AMBER, "not connected".into()),
                    CanLink::BringingUp => (PENDING_AMBER, "bringing up…".into()),
                    CanLink::BringUpFailed(_) if named => (ERROR_RED, "bring-up failed".into()),
                    CanLink::BringUpFailed(_) => (ERROR_RED, "not brought up".into()),
                    CanLink::Connected(_) => match session.state {
                        RunState::Running => (OK_GREEN, "enabled".into()),
                        RunState::Faulted if named => (
                            ERROR_RED,
                            "quick stop sent; the fault names this drive".into(),
                        ),
                        RunState::Faulted => (ERROR_RED, "quick stop sent".into()),
                        _ => (PENDING_AMBER, "configured, not enabled".into()),
                    },
                }
            })
            .collect()
    }

    /// Checks the settings and the rate and opens the bus; only then replaces the
    /// simulation's backend by a CAN backend (real time, not started). The error says
    /// what stopped it; before a backend exists the simulation keeps running.
    /// The CAN backend's configuration for `scenario`: real time, stop at the end, and
    /// the overrun-storm limit set here.
    pub fn backend_config(&self, scenario: Scenario<2>) -> crate::backend::BackendConfig<2> {
        let mut config = crate::backend::BackendConfig::new(scenario)
            .with_pacing(Pacing::RealTime)
            .with_end_action(EndAction::Stop);
        if let Some(limit) = self.overrun_storm_per_s {
            config.overrun_storm_per_s = (limit > 0).then_some(limit);
        }
        config
    }

    pub fn connect(
        &mut self,
        session: &mut Session,
        repaint: Option<Arc<dyn Fn() + Send + Sync>>,
    ) -> Result<(), String> {
        if self.link != CanLink::Off {
            return Err("already on the CAN arm; go back to the simulation first".into());
        }
        let settings = self
            .can
            .validate::<2>()
            .map_err(|e| format!("the CAN settings: {e}"))?;
        let mut scenario = session.scenario.clone();
        scenario.gains = session.confirmed;
        settings.bus.check_controller_rate(scenario.rate_hz)?;
        let twin = self
            .can
            .twin_settings(scenario.rate_hz, false)
            .map_err(|e| format!("the sim twin: {e}"))?;
        let sim_arm = session
            .arm_override
            .clone()
            .filter(|o| o.target == super::session::ArmTarget::Sim);
        let sim = (scenario.clone(), session.end_action, sim_arm);
        // The arm over CAN takes no simulated disturbance at first (the virtual arm can
        // have it switched on); a run stops at the scenario's end.
        scenario.disturbance.enabled = false;
        let choice = if self.choice == PlantChoice::VirtualCan {
            PlantChoice::VirtualCan
        } else {
            PlantChoice::Can
        };
        let plant: Box<dyn Plant<2>> = match choice {
            PlantChoice::VirtualCan => {
                Box::new(VirtualCanArm::new(&scenario, settings, self.mismatch))
            }
            _ => {
                let iface = settings.bus.interface.clone();
                let bus = (self.open_bus)(&iface).map_err(|e| {
                    let prefix = format!("CAN interface {iface}: ");
                    let detail = e.strip_prefix(&prefix).unwrap_or(&e);
                    format!("cannot open CAN interface {iface}: {detail}")
                })?;
                Box::new(CanPlant::new(bus, settings))
            }
        };
        self.sim = Some(sim);
        let stopped = session.shutdown();
        let mut config = self.backend_config(scenario);
        config.twin = Some(twin);
        match Session::spawn_configured(config, repaint.clone(), plant) {
            Ok(mut can) => {
                // The A/B reference stays: a simulated run pinned to compare the arm with.
                can.reference = session.reference.take();
                *session = can;
                if let Err(e) = stopped {
                    session.report_error(format!(
                        "the simulation's backend did not shut down cleanly: {e}"
                    ));
                }
                self.session_swaps += 1;
                self.link = CanLink::BringingUp;
                self.choice = choice;
                Ok(())
            }
            Err(e) => {
                self.link = CanLink::BringingUp;
                let restored = self.back_to_simulation(session, repaint);
                Err(format!(
                    "cannot start the CAN backend: {e}{}",
                    match restored {
                        Ok(()) => "; back on the simulation".to_string(),
                        Err(r) => format!("; {r}"),
                    }
                ))
            }
        }
    }

    /// Shuts the CAN backend down (its drives get a quick stop and are disabled) and
    /// runs the simulation again, started as at launch. Without a CAN backend it only
    /// switches the selector back.
    pub fn back_to_simulation(
        &mut self,
        session: &mut Session,
        repaint: Option<Arc<dyn Fn() + Send + Sync>>,
    ) -> Result<(), String> {
        self.choice = PlantChoice::Sim;
        if self.link == CanLink::Off {
            return Ok(());
        }
        let (scenario, end_action, arm) = self
            .sim
            .take()
            .unwrap_or_else(|| (session.scenario.clone(), EndAction::Continue, None));
        let stopped = session.shutdown();
        let mut sim = Session::spawn(scenario, self.sim_pacing, end_action, repaint)
            .map_err(|e| format!("cannot restart the simulation: {e}"))?;
        sim.command(Command::Start, "start");
        sim.reference = session.reference.take();
        sim.arm_override = arm;
        *session = sim;
        if let Err(e) = stopped {
            // The drives' quick stop and disable may not have happened: say so loudly.
            session.report_error(format!(
                "the CAN backend did not shut down cleanly ({e}): check that the drives are disabled"
            ));
        }
        self.session_swaps += 1;
        self.link = CanLink::Off;
        Ok(())
    }
}
