//! The control thread: runs the controller against a plant, takes live commands, and
//! streams telemetry without ever blocking on its consumers.
//!
//! Owns the thread's lifecycle, pacing and channels. It knows no egui or rerun types: the
//! GUI, the recorder and headless runs all talk to it through [`BackendHandle`] (bounded
//! crossbeam channels only). Each period is the engine's ([`crate::engine::Engine`]) on a
//! [`Limited`] plant, so the torque clamp, limits and e-stop apply to every plant alike.

mod clock;
mod commands;
mod drives;
mod messages;
mod stats;
mod tuning;
mod worker;

pub use crate::engine::FaultCause;
pub use clock::{Clock, ManualClock, SystemClock};
pub use messages::{
    BLOCK_CAPACITY, Command, EndAction, Event, GainChange, LoopStats, Pacing, RunState,
    SubscribeOptions, TelemetryBlock,
};

use crate::plant::{Limited, Plant};
use crate::scenario::Scenario;
use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError, bounded};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// The control thread's name (Linux keeps 15 characters of it).
pub const CONTROL_THREAD_NAME: &str = "adaptune-ctrl";

/// Scheduling tweaks applied by the control thread to itself (Linux).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ThreadTuning {
    /// The timer slack (ns) for the thread's sleeps; Linux's default is 50 µs.
    pub timer_slack_ns: Option<u64>,
    /// Ask for SCHED_FIFO at this priority (1–99); needs CAP_SYS_NICE or an rtprio limit.
    pub fifo_priority: Option<i32>,
}

/// The `command` of the `Event::Refused` that reports a scheduling tweak the system
/// refused (best effort: the run goes on without it).
pub const THREAD_TUNING: &str = "thread tuning";

/// The SCHED_FIFO priority `--rt-priority` asked for, for every backend this process
/// starts (0: none).
static DEFAULT_FIFO_PRIORITY: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

/// Makes every control thread started from now on ask for SCHED_FIFO at `priority`
/// (1–99), as `--rt-priority` does; `None` goes back to normal scheduling.
pub fn set_default_fifo_priority(priority: Option<i32>) {
    DEFAULT_FIFO_PRIORITY.store(priority.unwrap_or(0), std::sync::atomic::Ordering::Relaxed);
}

impl Default for ThreadTuning {
    /// 1 µs timer slack; normal scheduling unless `--rt-priority` asked for SCHED_FIFO.
    fn default() -> Self {
        let fifo = DEFAULT_FIFO_PRIORITY.load(std::sync::atomic::Ordering::Relaxed);
        Self {
            timer_slack_ns: Some(1_000),
            fifo_priority: (fifo > 0).then_some(fifo),
        }
    }
}

/// How long a shutdown waits for the thread before giving up on it.
pub const SHUTDOWN_TIMEOUT: Duration = Duration::from_secs(3);

/// Everything the backend needs besides the plant.
pub struct BackendConfig<const N: usize> {
    /// The run, with the safety limits the plant is held to.
    pub scenario: Scenario<N>,
    pub pacing: Pacing,
    pub end_action: EndAction,
    /// The clock for real-time pacing.
    pub clock: Arc<dyn Clock>,
    /// Fault when more deadlines than this are missed within one second (real time only).
    pub overrun_storm_per_s: Option<u64>,
    /// Samples per telemetry block (at most [`BLOCK_CAPACITY`]); `None` = 10 ms worth.
    pub block_samples: Option<usize>,
    pub command_capacity: usize,
    pub event_capacity: usize,
    /// Called after each telemetry block is sent (e.g. to request a GUI repaint).
    pub on_telemetry: Option<Arc<dyn Fn() + Send + Sync>>,
    /// Scheduling tweaks for real-time pacing.
    pub thread_tuning: ThreadTuning,
    /// A sim twin beside the plant (the CAN arm): each sample then carries its prediction.
    pub twin: Option<crate::twin::TwinSettings>,
}

impl<const N: usize> BackendConfig<N> {
    /// Defaults: real time, stop at the end, system clock, storm at 10% missed deadlines.
    pub fn new(scenario: Scenario<N>) -> Self {
        let storm = (scenario.rate_hz / 10.0).ceil() as u64;
        Self {
            scenario,
            pacing: Pacing::RealTime,
            end_action: EndAction::Stop,
            clock: Arc::new(SystemClock::default()),
            overrun_storm_per_s: Some(storm.max(1)),
            block_samples: None,
            command_capacity: 256,
            event_capacity: 4096,
            on_telemetry: None,
            thread_tuning: ThreadTuning::default(),
            twin: None,
        }
    }

    pub fn with_pacing(mut self, pacing: Pacing) -> Self {
        self.pacing = pacing;
        self
    }

    pub fn with_end_action(mut self, end_action: EndAction) -> Self {
        self.end_action = end_action;
        self
    }

    pub fn with_clock(mut self, clock: Arc<dyn Clock>) -> Self {
        self.clock = clock;
        self
    }
}

/// Why the handle could not do what was asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BackendError {
    #[error("the backend's command queue is full; try again")]
    Busy,
    #[error("the backend thread has stopped")]
    Gone,
    #[error("the backend thread panicked: {0}")]
    Panicked(String),
    #[error("the backend thread did not stop within {0:?}")]
    Timeout(Duration),
    #[error("cannot start the backend: {0}")]
    Spawn(String),
}

/// How the thread ended: `None` cleanly, `Some(message)` on a panic.
type Exit = Option<String>;

/// The only way to talk to a running backend.
pub struct BackendHandle<const N: usize> {
    commands: Sender<Command<N>>,
    events: Receiver<Event<N>>,
    exit: Receiver<Exit>,
    thread: Option<JoinHandle<()>>,
    exited: Option<Exit>,
}

/// The control thread's entry point.
pub struct Backend;

impl Backend {
    /// Starts the control thread on `plant`, wrapped in the scenario's safety limits.
    pub fn spawn<P, const N: usize>(
        config: BackendConfig<N>,
        plant: P,
    ) -> Result<BackendHandle<N>, BackendError>
    where
        P: Plant<N> + 'static,
    {
        config
            .scenario
            .limits
            .validate()
            .map_err(|e| BackendError::Spawn(e.to_string()))?;
        let (cmd_tx, cmd_rx) = bounded(config.command_capacity.max(1));
        let (ev_tx, ev_rx) = bounded(config.event_capacity.max(1));
        let (exit_tx, exit_rx) = bounded(1);
        let limited = Limited::new(plant, config.scenario.limits);
        let thread = std::thread::Builder::new()
            .name(CONTROL_THREAD_NAME.into())
            .spawn(move || worker::run_thread(config, limited, cmd_rx, ev_tx, exit_tx))
            .map_err(|e| BackendError::Spawn(e.to_string()))?;
        Ok(BackendHandle {
            commands: cmd_tx,
            events: ev_rx,
            exit: exit_rx,
            thread: Some(thread),
            exited: None,
        })
    }
}

impl<const N: usize> BackendHandle<N> {
    /// Queues a command without blocking.
    pub fn send(&self, command: Command<N>) -> Result<(), BackendError> {
        self.commands.try_send(command).map_err(|e| match e {
            TrySendError::Full(_) => BackendError::Busy,
            TrySendError::Disconnected(_) => BackendError::Gone,
        })
    }

    /// Opens a new telemetry stream of its own bounded capacity.
    pub fn subscribe(
        &self,
        options: SubscribeOptions,
    ) -> Result<Receiver<TelemetryBlock<N>>, BackendError> {
        let (tx, rx) = bounded(options.capacity_blocks.max(1));
        self.send(Command::Subscribe(options, tx))?;
        Ok(rx)
    }

    /// Opens an extra event stream of its own bounded capacity (the recorder's).
    pub fn subscribe_events(&self, capacity: usize) -> Result<Receiver<Event<N>>, BackendError> {
        let (tx, rx) = bounded(capacity.max(1));
        self.send(Command::SubscribeEvents(tx))?;
        Ok(rx)
    }

    /// The event stream (drain it with `try_recv`).
    pub fn events(&self) -> &Receiver<Event<N>> {
        &self.events
    }

    /// `Ok` while the thread runs; the panic message if it died.
    pub fn check_alive(&mut self) -> Result<(), BackendError> {
        if self.exited.is_none()
            && let Ok(exit) = self.exit.try_recv()
        {
            self.exited = Some(exit);
        }
        match &self.exited {
            None => Ok(()),
            Some(None) => Err(BackendError::Gone),
            Some(Some(msg)) => Err(BackendError::Panicked(msg.clone())),
        }
    }

    /// Asks the thread to stop, waits up to `timeout` and joins it.
    pub fn shutdown_within(&mut self, timeout: Duration) -> Result<(), BackendError> {
        // A full command queue must not lose the shutdown: wait for room, within the bound.
        // A gone thread (disconnected) has exited, which the exit channel reports below.
        if let Err(crossbeam_channel::SendTimeoutError::Timeout(_)) =
            self.commands.send_timeout(Command::Shutdown, timeout)
        {
            return Err(BackendError::Timeout(timeout));
        }
        let exit = match self.exited.take() {
            Some(exit) => exit,
            None => match self.exit.recv_timeout(timeout) {
                Ok(exit) => exit,
                // The sender is gone only if the thread ended without reporting.
                Err(RecvTimeoutError::Disconnected) => None,
                Err(RecvTimeoutError::Timeout) => return Err(BackendError::Timeout(timeout)),
            },
        };
        // The thread catches its own panics and reports them on the exit channel; one that
        // escaped (in the catch itself) shows here.
        let exit = match self.thread.take().map(|t| t.join()) {
            Some(Err(_)) if exit.is_none() => Some("the control thread panicked".to_string()),
            _ => exit,
        };
        self.exited = Some(exit.clone());
        match exit {
            None => Ok(()),
            Some(msg) => Err(BackendError::Panicked(msg)),
        }
    }

    /// [`Self::shutdown_within`] with [`SHUTDOWN_TIMEOUT`].
    pub fn shutdown(&mut self) -> Result<(), BackendError> {
        self.shutdown_within(SHUTDOWN_TIMEOUT)
    }
}

impl<const N: usize> Drop for BackendHandle<N> {
    fn drop(&mut self) {
        // Nobody is left to return the error to: say it, so it is not lost.
        if self.thread.is_some()
            && let Err(e) = self.shutdown()
        {
            eprintln!("the control thread did not shut down cleanly: {e}");
        }
    }
}
