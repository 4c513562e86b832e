//! The GUI's link to the backend: commands out, telemetry and events in.
//!
//! Owns the [`BackendHandle`], the GUI's picture of what the backend runs (confirmed
//! gains, algorithm, scenario), what the user asked for and is not yet confirmed, the plot
//! history, running metrics, the gain-change log and the event log. It never touches
//! controller state: everything it knows arrives as an event or a telemetry block.

mod arm;
mod events;
mod spawn;

pub use arm::{ArmOverride, ArmParts, ArmTarget, TwinCompare};

use super::history::{History, STORED_RATE_HZ};
use super::reference::Reference;
use super::reference::checkpoints::EpochLog;
use super::style::ARROW;
use crate::backend::GainChange;
use crate::backend::{
    Backend, BackendConfig, BackendError, BackendHandle, Clock, Command, EndAction, Event,
    FaultCause, LoopStats, Pacing, RunState, SubscribeOptions, SystemClock, TelemetryBlock,
};
use crate::control::{Algorithm, GainId, Gains};
use crate::metrics::MetricsAccumulator;
use crate::plant::SimPlant;
use crate::sample::Sample;
use crate::scenario::{DemandSpec, Scenario};
use crossbeam_channel::Receiver;
use std::collections::VecDeque;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The shipped bench preset: Table 2 gains, SR demand with disturbance, 1 kHz.
pub const TABLE2_PRESET: &str = include_str!("../../../assets/presets/table2.toml");
/// Telemetry blocks the GUI's stream buffers (2.5 s at 1 kHz) before the loop drops.
pub const TELEMETRY_CAPACITY_BLOCKS: usize = 256;
/// Backend events kept for the event log.
pub const EVENT_LOG_LEN: usize = 200;
/// Gain changes kept in the history list.
pub const GAIN_LOG_LEN: usize = 1000;
/// Events the window's forwarder holds before the backend's own queue takes over.
pub const EVENT_FORWARD_CAPACITY: usize = 4096;
/// Confirmations arriving this long after a slider drag ends still join its entry (s).
pub const DRAG_MERGE_TAIL_S: f64 = 0.5;

/// Whether every event-log line is also printed to stderr (`adaptune --log-events`).
static ECHO_EVENTS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Prints every line of the window's event log (gain changes, faults, the E-STOP) to
/// stderr as it is logged, with its run-clock time: a lab-notebook trace of the session.
pub fn echo_events_to_stderr(on: bool) {
    ECHO_EVENTS.store(on, std::sync::atomic::Ordering::Relaxed);
}

/// Faults and E-STOPs kept for the plots' markers.
pub const FAULT_LOG_LEN: usize = 200;

/// A fault (the E-STOP included) where it happened, for the plots' markers.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultMark {
    pub epoch: u32,
    /// Run time within the epoch: the faulting sample's k·dt (s).
    pub t_epoch_s: f64,
    pub cause: FaultCause,
}

/// One applied gain change, as the backend confirmed it.
#[derive(Debug, Clone)]
pub struct GainLogEntry {
    /// Seconds since the GUI started, when the confirmation arrived.
    pub wall_s: f64,
    pub epoch: u32,
    /// The first sample computed with the new gains, and its run time k·dt (s).
    pub k: u64,
    pub t_epoch_s: f64,
    pub changes: Vec<GainChange>,
    pub warnings: Vec<String>,
    /// The whole set in force after this change (what "revert" sends back).
    pub gains_after: Gains<2>,
    /// Made by dragging a slider (later steps of the same drag are folded in).
    pub dragged: bool,
    /// Where the change came from when not a slider or field, e.g. "from sweep".
    pub source: Option<String>,
}

impl GainLogEntry {
    /// "Kr2 5 → 8, κ 0.02 → 0.03".
    pub fn summary(&self) -> String {
        if self.changes.is_empty() {
            return self.warnings.join("; ");
        }
        let source = self
            .source
            .as_ref()
            .map(|s| format!("{s}: "))
            .unwrap_or_default();
        source
            + &self
                .changes
                .iter()
                .map(|c| {
                    format!(
                        "{} {} {ARROW} {}",
                        c.id.symbol(),
                        fmt_num(c.old),
                        fmt_num(c.new)
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
    }

    /// When it took effect, on the run clock.
    pub fn at(&self) -> RunClock {
        RunClock {
            epoch: self.epoch,
            t_s: self.t_epoch_s,
        }
    }
}

/// A time on the run clock: seconds into an epoch. The gain history, the event log and
/// the status bar all say when something happened this way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunClock {
    pub epoch: u32,
    pub t_s: f64,
}

impl std::fmt::Display for RunClock {
    /// "t = 58.5 s (epoch 1)".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "t = {:.1} s (epoch {})", self.t_s, self.epoch)
    }
}

/// A number in the shortest readable form: four significant digits at most.
pub fn fmt_num(x: f64) -> String {
    super::style::sig4(x)
}

/// The backend as the GUI sees it.
pub struct Session {
    handle: BackendHandle<2>,
    telemetry: Receiver<TelemetryBlock<2>>,
    /// The backend's pacing clock, and the session's own times (event log, gain history,
    /// the drag merge tail): the system clock, or a `ManualClock` in tests.
    clock: Arc<dyn Clock>,
    /// What the backend runs, as far as events have confirmed it.
    pub scenario: Scenario<2>,
    /// The gains the backend confirmed (GainsApplied).
    pub confirmed: Gains<2>,
    /// The gains the user asked for; differs from `confirmed` while a change is pending.
    pub desired: Gains<2>,
    pub algorithm_desired: Algorithm,
    pub end_action: EndAction,
    pub state: RunState,
    pub fault: Option<FaultCause>,
    pub plant_description: String,
    /// Whether the plant is a real arm (its deadlines matter): gain changes that the
    /// discrete-stability check warns about then ask for confirmation.
    pub real_arm: bool,
    /// The last gain refusal: the gain (if it names one) and the backend's reason.
    pub last_rejection: Option<(Option<GainId>, String)>,
    /// The last refused command or failed send, in words.
    pub last_error: Option<String>,
    pending_scenario: Option<Scenario<2>>,
    pub history: History,
    pub metrics: MetricsAccumulator<2>,
    metrics_epoch: Option<u32>,
    pub latest: Option<Sample<2>>,
    pub epoch: u32,
    pub loop_stats: LoopStats,
    pub dropped_samples_total: u64,
    pub telemetry_drop_reports: u64,
    pub blocks_received: u64,
    pub gain_log: VecDeque<GainLogEntry>,
    pub fault_log: VecDeque<FaultMark>,
    /// Backend events in words, with when they happened on the run clock.
    pub event_log: VecDeque<(RunClock, String)>,
    /// Where events are read from: the backend's stream, or the window's forwarder of it
    /// ([`Self::wake_on_events`]).
    events: Receiver<Event<2>>,
    events_forwarded: bool,
    next_ping: u64,
    /// While a slider is dragged (and shortly after), changes of the same gains merge into
    /// one gain-log entry: the wall time until which they still merge.
    merge_until_s: Option<f64>,
    /// Gains sent with a source label ("from sweep"), until the backend answers them.
    pending_source: Option<(Vec<(GainId, f64)>, String)>,
    /// The CAN drives' live state, as the backend last reported it (CAN arm only).
    pub drives: Option<crate::plant::can::DriveReport<2>>,
    /// The recent epochs' metric checkpoints, for A/B comparisons at equal run time.
    pub epoch_log: EpochLog,
    /// The pinned A/B reference, if any (kept across a plant swap).
    pub reference: Option<Reference>,
    /// The sim twin's settings when one runs beside the plant (a CAN arm).
    pub twin_settings: Option<crate::twin::TwinSettings>,
    /// An arm in force in place of the preset's ("Use this arm"), if any.
    pub arm_override: Option<ArmOverride>,
}

impl Session {
    /// Seconds since the GUI started.
    pub fn wall_s(&self) -> f64 {
        self.clock.now().as_secs_f64()
    }

    fn send(&self, command: Command<2>) -> bool {
        self.handle.send(command).is_ok()
    }

    /// Queues a command; a full queue or a dead backend is reported in the status bar.
    pub fn command(&mut self, command: Command<2>, what: &str) -> bool {
        let ok = self.send(command);
        if !ok {
            self.last_error = Some(format!("{what}: the backend did not take the command"));
        }
        ok
    }

    /// Asks for new values of some gains; shown as pending until the backend confirms.
    pub fn request_gains(&mut self, changes: Vec<(GainId, f64)>) {
        if changes.is_empty() {
            return;
        }
        for &(id, v) in &changes {
            let _ = self.desired.set(id, v);
        }
        if !self.command(Command::SetGains(changes), "set gains") {
            self.desired = self.confirmed;
        }
    }

    /// [`Self::request_gains`] as one change whose gain-history entry names `source`
    /// (e.g. "from sweep").
    pub fn request_gains_from(&mut self, changes: Vec<(GainId, f64)>, source: &str) {
        if changes.is_empty() {
            return;
        }
        self.pending_source = Some((changes.clone(), source.to_string()));
        self.request_gains(changes);
        if self.desired == self.confirmed {
            // Not sent (the queue was full): nothing will answer it.
            self.pending_source = None;
        }
    }

    /// The source of the labelled request these applied changes answer, if they do.
    fn take_source(&mut self, changes: &[GainChange]) -> Option<String> {
        let (sent, _) = self.pending_source.as_ref()?;
        let answers = changes
            .iter()
            .all(|c| sent.iter().any(|&(id, v)| id == c.id && v == c.new));
        if answers {
            self.pending_source.take().map(|(_, source)| source)
        } else {
            None
        }
    }

    /// Sends a whole gain set (revert to an earlier one, reset all to defaults).
    pub fn request_all_gains(&mut self, gains: Gains<2>) {
        self.desired = gains;
        if !self.command(Command::SetAllGains(Box::new(gains)), "set all gains") {
            self.desired = self.confirmed;
        }
    }

    pub fn request_algorithm(&mut self, algorithm: Algorithm) {
        self.algorithm_desired = algorithm;
        self.command(Command::SetAlgorithm(algorithm), "set algorithm");
    }

    pub fn request_end_action(&mut self, action: EndAction) {
        if self.command(Command::SetEndAction(action), "end action") {
            // The backend sends no event for this; it takes it at the next period.
            self.end_action = action;
        }
    }

    pub fn request_disturbance(&mut self, enabled: bool) {
        self.command(Command::SetDisturbance(enabled), "disturbance");
    }

    /// Checks and sends a new demand; the error (naming the field) if it is invalid.
    pub fn request_demand(&mut self, spec: DemandSpec) -> Result<(), String> {
        spec.build::<2>().map_err(|e| e.to_string())?;
        self.command(Command::SetDemand(Box::new(spec)), "set demand");
        Ok(())
    }

    /// Sends a whole scenario (a preset, or a new rate or noise power); the run resets.
    pub fn request_scenario(&mut self, scenario: Scenario<2>) -> Result<(), String> {
        scenario
            .gains
            .validate(scenario.rate_hz)
            .map_err(|e| e.to_string())?;
        if self.command(
            Command::SetScenario(Box::new(scenario.clone())),
            "set scenario",
        ) {
            self.pending_scenario = Some(scenario);
        }
        Ok(())
    }

    /// Whether a scenario change is waiting for the backend.
    pub fn scenario_pending(&self) -> bool {
        self.pending_scenario.is_some()
    }

    /// The e-stop: zero torque and a fault, from any state.
    pub fn estop(&mut self) {
        self.command(Command::EStop, "E-STOP");
        self.log_event("E-STOP requested".into());
    }

    /// A slider is being dragged: the changes it sends form one gain-history entry.
    pub fn gain_drag_active(&mut self) {
        self.merge_until_s = Some(f64::INFINITY);
    }

    /// The drag ended; confirmations still in flight (within 0.5 s) join its entry.
    pub fn gain_drag_ended(&mut self) {
        if self.merge_until_s.is_some() {
            self.merge_until_s = Some(self.wall_s() + DRAG_MERGE_TAIL_S);
        }
    }

    /// Folds `changes` into the newest log entry if it is the same gains in the same epoch
    /// during a drag; returns whether it did.
    fn merge_into_last(&mut self, epoch: u32, changes: &[GainChange]) -> bool {
        let now = self.wall_s();
        let open = self.merge_until_s.is_some_and(|until| now <= until);
        if !open {
            self.merge_until_s = None;
        }
        let Some(last) = self.gain_log.back_mut() else {
            return false;
        };
        let same_ids = last.changes.len() == changes.len()
            && last.changes.iter().zip(changes).all(|(a, b)| a.id == b.id);
        if !(open && last.dragged && same_ids && last.epoch == epoch) {
            return false;
        }
        for (a, b) in last.changes.iter_mut().zip(changes) {
            a.new = b.new;
        }
        last.gains_after = self.confirmed;
        true
    }

    /// Whether this gain's asked-for value still awaits the backend's confirmation.
    pub fn is_pending(&self, id: GainId) -> bool {
        self.desired.get(id) != self.confirmed.get(id)
    }

    /// The run clock now: the newest sample's time in its epoch.
    pub fn now(&self) -> RunClock {
        RunClock {
            epoch: self.epoch,
            t_s: self.latest.map_or(0.0, |s| s.t_s),
        }
    }

    /// The run clock at sample `k` of the current epoch.
    fn at_k(&self, k: u64) -> RunClock {
        RunClock {
            epoch: self.epoch,
            t_s: k as f64 * self.scenario.dt_secs(),
        }
    }

    /// From now on, `wake` is called whenever a backend event arrives (the window asks for
    /// a repaint with it), so a change shows in the next frame without polling. A thread
    /// (`adaptune-gui-events`) forwards the events; it ends with the backend.
    pub fn wake_on_events(&mut self, wake: Arc<dyn Fn() + Send + Sync>) {
        if self.events_forwarded {
            return;
        }
        let (tx, rx) = crossbeam_channel::bounded(EVENT_FORWARD_CAPACITY);
        let from = self.events.clone();
        let spawned = std::thread::Builder::new()
            .name("adaptune-gui-events".into())
            .spawn(move || {
                for event in from.iter() {
                    if tx.send(event).is_err() {
                        break;
                    }
                    wake();
                }
            });
        if spawned.is_ok() {
            self.events = rx;
            self.events_forwarded = true;
        }
    }

    /// Whether events already wake the window ([`Self::wake_on_events`]).
    pub fn wakes_on_events(&self) -> bool {
        self.events_forwarded
    }

    fn log_event(&mut self, text: String) {
        let at = self.now();
        self.log_event_at(at, text);
    }

    fn log_event_at(&mut self, at: RunClock, text: String) {
        if ECHO_EVENTS.load(std::sync::atomic::Ordering::Relaxed) {
            eprintln!("{at}: {text}");
        }
        self.event_log.push_back((at, text));
        while self.event_log.len() > EVENT_LOG_LEN {
            self.event_log.pop_front();
        }
    }

    /// Drains telemetry and events (never blocks); returns how many telemetry blocks
    /// arrived. Call once per frame.
    pub fn poll(&mut self) -> usize {
        let mut blocks = 0;
        while let Ok(block) = self.telemetry.try_recv() {
            self.ingest(&block);
            blocks += 1;
        }
        while let Ok(event) = self.events.try_recv() {
            self.on_event(event);
        }
        if let Err(e) = self.handle.check_alive()
            && self.last_error.as_deref() != Some(&e.to_string())
        {
            self.last_error = Some(e.to_string());
        }
        blocks
    }

    /// Pings the backend and processes everything up to the answer (tests and benchmarks;
    /// the window itself never waits).
    pub fn sync(&mut self, timeout: Duration) -> Result<(), String> {
        let id = self.next_ping;
        self.next_ping += 1;
        if !self.send(Command::Ping(id)) {
            return Err("the backend did not take the ping".into());
        }
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.events.recv_timeout(left) {
                Ok(Event::Pong(p)) if p == id => break,
                Ok(e) => self.on_event(e),
                Err(e) => return Err(format!("no answer from the backend: {e}")),
            }
        }
        while let Ok(block) = self.telemetry.try_recv() {
            self.ingest(&block);
        }
        Ok(())
    }

    /// Stepped pacing only: runs `n` periods and processes what they produced.
    pub fn step_backend(&mut self, n: u64) -> Result<(), String> {
        self.send(Command::Step(n));
        self.sync(Duration::from_secs(30))
    }

    fn ingest(&mut self, block: &TelemetryBlock<2>) {
        self.blocks_received += 1;
        self.loop_stats = block.loop_stats;
        self.dropped_samples_total = block.dropped_samples_total;
        // The run state comes from StateChanged events only: a block is flushed before a
        // transition (e.g. a fault) and would otherwise bring the old state back.
        if self.metrics_epoch != Some(block.epoch) {
            self.metrics = MetricsAccumulator::for_scenario(&self.scenario);
            self.metrics_epoch = Some(block.epoch);
        }
        self.epoch = block.epoch;
        let dt_s = self.scenario.dt_secs();
        let stride = (self.scenario.rate_hz / STORED_RATE_HZ).round().max(1.0) as u64;
        for s in block.samples() {
            if let Some(found) = self.metrics.push(s) {
                self.log_event(format!("WARNING: {found}"));
            }
            let settings = (
                &self.confirmed,
                self.scenario.algorithm,
                self.scenario.rate_hz,
            );
            self.epoch_log
                .observe(block.epoch, s.t_s, &self.metrics, settings);
            if s.k.is_multiple_of(stride) {
                self.history.push(block.epoch, dt_s * stride as f64, s);
            }
            if let Some(c) = self.arm_override.as_mut().and_then(|o| o.twin.as_mut()) {
                c.push(block.epoch, s);
            }
        }
        if let Some(last) = block.samples().last() {
            self.latest = Some(*last);
        }
    }

    /// Pins an epoch of this session (the current one as it is now) as the A/B reference.
    pub fn pin_epoch(&mut self, epoch: u32) {
        match Reference::from_epoch(&self.history, &self.epoch_log, epoch) {
            Ok(r) => self.pin(r),
            Err(e) => self.last_error = Some(format!("cannot pin: {e}")),
        }
    }

    /// Pins `reference` (an epoch or a recording) in place of any other.
    pub fn pin(&mut self, reference: Reference) {
        let text = format!(
            "pinned {} ({:.1} s) as the A/B reference",
            reference.label, reference.checkpoints.end_s
        );
        self.reference = Some(reference);
        self.log_event(text);
    }

    pub fn unpin(&mut self) {
        if let Some(r) = self.reference.take() {
            self.log_event(format!("unpinned {}", r.label));
        }
    }

    /// The backend handle, for consumers with streams of their own (the recorder).
    pub fn backend(&self) -> &BackendHandle<2> {
        &self.handle
    }

    /// Stops the backend thread (a plant swap, the window's close): its plant is made
    /// safe first (a CAN arm's drives quick-stopped and disabled). The error says how it
    /// did not stop cleanly.
    pub fn shutdown(&mut self) -> Result<(), String> {
        self.handle.shutdown().map_err(|e| e.to_string())
    }

    /// An error from outside the backend's own events (e.g. the previous backend's
    /// shutdown): to the status bar and the event log.
    pub fn report_error(&mut self, text: String) {
        self.last_error = Some(text.clone());
        self.log_event(text);
    }
}
