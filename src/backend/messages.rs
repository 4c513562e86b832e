//! Everything that crosses the backend's channels: commands in, events and telemetry out.
//! Plain data, no egui or rerun types.

use crate::control::{Algorithm, ControllerState, GainId, Gains};
use crate::engine::FaultCause;
use crate::plant::can::DriveReport;
use crate::sample::Sample;
use crate::scenario::{DemandSpec, Scenario};
use crossbeam_channel::Sender;

/// How often the drives' counters are reported while nothing else changes (s).
pub const DRIVE_REPORT_INTERVAL_S: f64 = 0.25;

/// The most samples one telemetry block carries (a fixed array, so sending never allocates).
pub const BLOCK_CAPACITY: usize = 100;

/// What the loop is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunState {
    /// Configured, never started (or stopped and not restarted).
    Idle,
    Running,
    /// Stepping suspended; every state kept. The simulated arm is frozen; a real arm is
    /// held at zero torque.
    Paused,
    /// Stopped by the user or at the end of the run; states kept until the next start.
    Stopped,
    /// Zero torque; needs a deliberate `ClearFault`.
    Faulted,
}

/// How the loop is paced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pacing {
    /// Real time at the scenario's rate, on absolute deadlines.
    RealTime,
    /// As fast as possible (headless runs). Lossless subscribers apply back-pressure.
    AsFastAsPossible,
    /// Only `Command::Step(n)` advances the loop (tests; deterministic and sleep-free).
    Stepped,
}

/// What happens when the scenario's duration is reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndAction {
    /// Stop and report `RunComplete`.
    Stop,
    /// Reset and run the scenario again (a new epoch).
    Loop,
    /// Ignore the duration and run until told otherwise.
    Continue,
}

/// One gain change as applied: which, from what, to what.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainChange {
    pub id: GainId,
    pub old: f64,
    pub new: f64,
}

/// Options of one telemetry stream.
#[derive(Debug, Clone)]
pub struct SubscribeOptions {
    /// A name for drop reports ("gui", "recorder").
    pub name: String,
    /// Blocks the stream buffers before the loop drops.
    pub capacity_blocks: usize,
    /// Never drop: the loop waits for this consumer. Honoured only when not in real time;
    /// in real time a lossless stream drops like any other (and says so).
    pub lossless: bool,
}

/// A command to the backend.
#[derive(Debug)]
pub enum Command<const N: usize> {
    Start,
    Pause,
    Resume,
    Stop,
    /// Estimates, filters and (for a simulated arm) the arm back to their initial values.
    Reset,
    /// Any subset of gain entries (switches as 0/1); validated as a whole, applied at the
    /// next period or rejected.
    SetGains(Vec<(GainId, f64)>),
    /// A complete gain set (e.g. reverting to an earlier one).
    SetAllGains(Box<Gains<N>>),
    SetAlgorithm(Algorithm),
    /// A new demand from the next period on; refused (naming the field) if invalid.
    SetDemand(Box<DemandSpec>),
    /// A whole new scenario: gains, demand, disturbance, rate, duration, seed. Resets.
    SetScenario(Box<Scenario<N>>),
    /// Another model for the sim twin beside the plant (an identified arm), from the next
    /// sample on; the run goes on. Refused where no twin runs.
    SetTwinModel(Box<crate::twin::TwinModel<N>>),
    SetDisturbance(bool),
    SetEndAction(EndAction),
    EStop,
    ClearFault,
    /// Stepped pacing only: run this many periods now.
    Step(u64),
    Subscribe(SubscribeOptions, Sender<TelemetryBlock<N>>),
    /// An extra event stream (e.g. for the recorder); events to it are dropped, not waited
    /// for, when it is full.
    SubscribeEvents(Sender<Event<N>>),
    /// Answered by `Event::Pong` once every earlier command has been handled.
    Ping(u64),
    Shutdown,
}

/// Loop-period statistics over the last second of real-time running.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopStats {
    /// Measured rate over the last window (Hz).
    pub rate_hz: f64,
    pub period_p50_us: f64,
    pub period_p99_us: f64,
    pub period_max_us: f64,
    /// Missed deadlines since the backend started.
    pub overruns_total: u64,
    /// Time the step itself took, p99 over the window (µs).
    pub step_p99_us: f64,
}

/// A batch of consecutive samples (about 10 ms worth) for one consumer.
#[derive(Debug, Clone, Copy)]
pub struct TelemetryBlock<const N: usize> {
    /// Incremented at every reset/restart: sample indices restart from 0 in a new epoch.
    pub epoch: u32,
    pub len: usize,
    pub samples: [Sample<N>; BLOCK_CAPACITY],
    /// The controller's state before the first sample's period: where a recording that
    /// starts with this block picks up the law (so its replay is exact).
    pub controller_at_first: ControllerState<N>,
    pub state: RunState,
    pub loop_stats: LoopStats,
    /// Samples this consumer has lost so far (dropped because it was not keeping up).
    pub dropped_samples_total: u64,
}

impl<const N: usize> TelemetryBlock<N> {
    /// The filled samples, in order.
    pub fn samples(&self) -> &[Sample<N>] {
        &self.samples[..self.len.min(BLOCK_CAPACITY)]
    }
}

/// Something the backend reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Event<const N: usize> {
    /// The loop is up; `plant` describes what it drives.
    Ready {
        plant: String,
        rate_hz: f64,
    },
    StateChanged {
        from: RunState,
        to: RunState,
        k: u64,
    },
    /// Gains took effect from sample `k` on (the first sample computed with them);
    /// `changes` names every entry that changed, switches included.
    GainsApplied {
        k: u64,
        epoch: u32,
        changes: Vec<GainChange>,
        warnings: Vec<String>,
    },
    /// Gains were refused; the old ones stay. `id` is the offending entry.
    GainsRejected {
        id: GainId,
        reason: String,
    },
    AlgorithmChanged {
        k: u64,
        algorithm: Algorithm,
    },
    DemandChanged {
        k: u64,
        demand: Box<DemandSpec>,
    },
    DisturbanceChanged {
        k: u64,
        enabled: bool,
    },
    ScenarioChanged {
        name: String,
        rate_hz: f64,
    },
    /// The sim twin took another model (`SetTwinModel`): its predictions from sample `k`
    /// of epoch `epoch` on are the new model's.
    TwinModelChanged {
        k: u64,
        epoch: u32,
    },
    /// Estimates and states back to initial; a new epoch starts at sample 0, run with
    /// `scenario` (its gains, algorithm, rate and initial state are those in force).
    Reset {
        epoch: u32,
        scenario: Box<Scenario<N>>,
    },
    Fault {
        k: u64,
        cause: FaultCause,
    },
    FaultCleared,
    /// The scenario's duration was reached.
    RunComplete {
        k: u64,
        epoch: u32,
    },
    /// A consumer fell behind; `dropped_samples_total` so far (reported at most once a second).
    TelemetryDropped {
        consumer: String,
        dropped_samples_total: u64,
    },
    /// A command that cannot be done now, and why.
    Refused {
        command: String,
        reason: String,
    },
    Pong(u64),
    /// The drives' live state (CAN arm): at once when a statusword, NMT state or EMCY
    /// changes, otherwise at most every [`DRIVE_REPORT_INTERVAL_S`] with the counters.
    Drives(DriveReport<N>),
    /// The thread is exiting cleanly.
    ShutdownAck,
    /// The thread panicked; the message is the panic payload.
    Crashed {
        message: String,
    },
}
