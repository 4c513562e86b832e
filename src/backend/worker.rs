//! The thread body: the paced loop around the engine's one control period, with
//! telemetry batching after the period. Commands are handled in `commands.rs`.

use super::drives::DriveWatch;
use super::messages::{
    BLOCK_CAPACITY, Command, EndAction, Event, Pacing, RunState, SubscribeOptions, TelemetryBlock,
};
use super::stats::PeriodStats;
use super::{BackendConfig, Clock, Exit};
use crate::control::ControllerState;
use crate::engine::{Engine, FaultCause};
use crate::plant::{Limited, Plant};
use crate::sample::Sample;
use crate::scenario::Scenario;
use crate::twin::Twin;
use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::time::Duration;

/// A stall of up to this many periods is caught up (the periods run back to back, so the
/// sample count keeps up with the clock); a longer one re-aligns on the grid.
const MAX_CATCH_UP_PERIODS: u32 = 5;

/// One telemetry stream.
pub(super) struct Consumer<const N: usize> {
    pub options: SubscribeOptions,
    pub tx: Sender<TelemetryBlock<N>>,
    pub dropped_samples: u64,
    /// Sample count at the last drop report (reports at most once a second).
    pub reported_at_k: Option<u64>,
}

pub(super) struct Worker<P: Plant<N>, const N: usize> {
    /// The plant behind its limits, the controller, the demand and the sample index of
    /// this epoch.
    pub engine: Engine<P, N>,
    pub scenario: Scenario<N>,
    pub state: RunState,
    pub epoch: u32,
    pub end_action: EndAction,
    pub pacing: Pacing,
    pub clock: Arc<dyn Clock>,
    pub storm_per_s: Option<u64>,
    pub block_samples: usize,
    pub block: TelemetryBlock<N>,
    pub consumers: Vec<Consumer<N>>,
    pub events: Sender<Event<N>>,
    pub event_subscribers: Vec<Sender<Event<N>>>,
    pub events_dropped: u64,
    pub stats: PeriodStats,
    pub on_telemetry: Option<Arc<dyn Fn() + Send + Sync>>,
    pub shutdown: bool,
    /// Real-time bookkeeping: the next deadline and the previous period's start.
    next_deadline: Duration,
    last_start: Option<Duration>,
    /// The sim twin beside the plant, fed each finished sample (post-period work).
    pub twin: Option<Twin<N>>,
    /// When the drives' live state goes out.
    drive_watch: DriveWatch<N>,
}

fn empty_block<const N: usize>(template: Sample<N>) -> TelemetryBlock<N> {
    TelemetryBlock {
        epoch: 0,
        len: 0,
        samples: [template; BLOCK_CAPACITY],
        controller_at_first: ControllerState::initial(
            crate::model::VecN::<N>::zeros(),
            &crate::control::Gains::default(),
        ),
        state: RunState::Idle,
        loop_stats: Default::default(),
        dropped_samples_total: 0,
    }
}

/// Runs the worker, catching a panic so the handle can report it.
pub(super) fn run_thread<P: Plant<N>, const N: usize>(
    config: BackendConfig<N>,
    plant: Limited<P, N>,
    commands: Receiver<Command<N>>,
    events: Sender<Event<N>>,
    exit: Sender<Exit>,
) {
    let panic_events = events.clone();
    let result = catch_unwind(AssertUnwindSafe(move || {
        // A configuration the controller refuses was reported by `new`; end cleanly.
        let tuning = config.thread_tuning;
        if let Some(mut w) = Worker::new(config, plant, events) {
            w.run(&commands, tuning);
        }
    }));
    let exit_value = match result {
        Ok(()) => None,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic payload".into());
            // A full event queue loses only this copy: the exit channel below carries the
            // message to `check_alive` and `shutdown` (the GUI's status bar shows it).
            if panic_events
                .try_send(Event::Crashed {
                    message: message.clone(),
                })
                .is_err()
            {
                // Reported through the exit value.
            }
            Some(message)
        }
    };
    // The receiver is gone only when the handle was dropped: nobody is left to tell.
    if exit.send(exit_value).is_err() {
        // The handle's own drop reported any problem it saw.
    }
}

impl<P: Plant<N>, const N: usize> Worker<P, N> {
    fn new(
        config: BackendConfig<N>,
        plant: Limited<P, N>,
        events: Sender<Event<N>>,
    ) -> Option<Self> {
        let s = &config.scenario;
        let controller = match s.controller() {
            Ok((c, _)) => c,
            Err(e) => {
                // The event queue is new and empty: these two fit unless its capacity is 1,
                // when the refusal (the news) goes first.
                let refused = Event::Refused {
                    command: "spawn".into(),
                    reason: e.to_string(),
                };
                if events.try_send(refused).is_ok() && events.try_send(Event::ShutdownAck).is_err()
                {
                    // The handle sees the thread end without an acknowledgement.
                }
                return None;
            }
        };
        let default_block = (s.rate_hz * 0.01).round().max(1.0) as usize;
        let block_samples = config
            .block_samples
            .unwrap_or(default_block)
            .clamp(1, BLOCK_CAPACITY);
        let twin = config.twin.map(|settings| Twin::for_scenario(s, settings));
        let drive_watch = DriveWatch::new(s.rate_hz);
        let mut engine = Engine::new(plant, controller, s.demand.clone());
        engine.watch_estimates(std::array::from_fn(|i| s.arm.masses_kg[i]));
        Some(Self {
            twin,
            drive_watch,
            engine,
            scenario: config.scenario,
            state: RunState::Idle,
            epoch: 0,
            end_action: config.end_action,
            pacing: config.pacing,
            clock: config.clock,
            storm_per_s: config.overrun_storm_per_s,
            block_samples,
            block: empty_block(Sample::zero()),
            consumers: Vec::new(),
            events,
            event_subscribers: Vec::new(),
            events_dropped: 0,
            stats: PeriodStats::new(),
            on_telemetry: config.on_telemetry,
            shutdown: false,
            next_deadline: Duration::ZERO,
            last_start: None,
        })
    }

    pub fn period(&self) -> Duration {
        Duration::from_secs_f64(self.engine.controller().dt_secs())
    }

    /// The index of the next sample in this epoch.
    pub fn k(&self) -> u64 {
        self.engine.k()
    }

    /// Sends an event to the handle's stream and every extra event stream, never waiting.
    pub fn emit(&mut self, event: Event<N>) {
        let mut dropped = 0;
        self.event_subscribers
            .retain(|tx| match tx.try_send(event.clone()) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) => {
                    dropped += 1;
                    true
                }
                Err(TrySendError::Disconnected(_)) => false,
            });
        if self.events.try_send(event).is_err() {
            dropped += 1;
        }
        self.events_dropped += dropped;
    }

    fn run(&mut self, commands: &Receiver<Command<N>>, tuning: super::ThreadTuning) {
        if self.pacing == Pacing::RealTime {
            for problem in super::tuning::apply(tuning) {
                self.emit(Event::Refused {
                    command: super::THREAD_TUNING.into(),
                    reason: problem,
                });
            }
        }
        if let Err(e) = self.engine.plant_mut().configure() {
            self.fault(FaultCause::Plant(e.to_string()));
        }
        let plant = self.engine.plant().describe();
        let rate_hz = self.scenario.rate_hz;
        self.emit(Event::Ready { plant, rate_hz });
        // The drives' state after bring-up, after Ready: Ready stays the first event.
        self.report_drives();
        while !self.shutdown {
            let running = self.state == RunState::Running;
            match (self.pacing, running) {
                (Pacing::Stepped, _) | (Pacing::AsFastAsPossible, false) => {
                    match commands.recv() {
                        Ok(cmd) => self.handle(cmd),
                        Err(_) => self.shutdown = true,
                    }
                    continue;
                }
                (Pacing::RealTime, false) => {
                    self.last_start = None;
                    match commands.recv_timeout(self.period().max(Duration::from_millis(1))) {
                        Ok(cmd) => self.handle(cmd),
                        Err(RecvTimeoutError::Timeout) => self.idle_plant(),
                        Err(RecvTimeoutError::Disconnected) => self.shutdown = true,
                    }
                    continue;
                }
                _ => {}
            }
            // Running, real time or fast: take what commands there are, then one period.
            loop {
                match commands.try_recv() {
                    Ok(cmd) => self.handle(cmd),
                    Err(crossbeam_channel::TryRecvError::Empty) => break,
                    Err(crossbeam_channel::TryRecvError::Disconnected) => {
                        self.shutdown = true;
                        break;
                    }
                }
            }
            if self.shutdown || self.state != RunState::Running {
                continue;
            }
            match self.pacing {
                Pacing::RealTime => self.paced_period(),
                _ => self.one_period(),
            }
        }
        self.flush_block();
        self.make_safe();
        self.emit(Event::ShutdownAck);
    }

    /// Keeps a real plant's bus alive between runs; a failure there is a fault too.
    fn idle_plant(&mut self) {
        if let Err(e) = self.engine.plant_mut().idle()
            && self.state != RunState::Faulted
        {
            self.fault(e.into());
        }
        self.report_drives();
    }

    /// Sends the drives' live state when it changed or is due (CAN arm only).
    pub fn report_drives(&mut self) {
        let report = self.engine.plant().drive_report();
        if let Some(report) = self.drive_watch.poll(report) {
            self.emit(Event::Drives(report));
        }
    }

    /// One period on absolute deadlines: counts overruns instead of drifting.
    fn paced_period(&mut self) {
        let period = self.period();
        let start = self.clock.now();
        if self.last_start.is_none() {
            self.next_deadline = start;
        }
        let period_us = self.last_start.map_or(period.as_secs_f64() * 1e6, |prev| {
            (start - prev).as_secs_f64() * 1e6
        });
        self.last_start = Some(start);
        self.one_period();
        let step_us = (self.clock.now() - start).as_secs_f64() * 1e6;
        self.stats.record(period_us, step_us);
        self.next_deadline += period;
        let now = self.clock.now();
        // A simulated arm has no clock of its own: a missed deadline only lets simulated
        // time slip behind the wall clock, so it never bursts to catch up or faults.
        let deadlines_matter = self.engine.plant().deadlines_matter();
        if now > self.next_deadline {
            self.stats.overrun();
            let behind = now - self.next_deadline;
            if !deadlines_matter {
                // The next period starts now: as fast as the machine allows, no burst.
                self.next_deadline = now;
            } else if behind > period * MAX_CATCH_UP_PERIODS {
                // Re-align on the grid instead of bursting through it.
                let skip = (behind.as_secs_f64() / period.as_secs_f64()).ceil() as u32;
                self.next_deadline += period * skip;
            }
            // A short stall on a real arm is caught up: the next periods start at once.
        }
        if let Some(overruns) = self.stats.maybe_close_window(now.as_secs_f64())
            && deadlines_matter
            && let Some(limit) = self.storm_per_s
            && overruns > limit
            && self.state == RunState::Running
        {
            self.fault(FaultCause::OverrunStorm {
                overruns_in_last_s: overruns,
            });
        }
        self.clock.sleep_until(self.next_deadline);
    }

    /// One control period of the engine, then (its torque sent) the post-period work: the
    /// twin's step, the sample into the block, the drives' state when due.
    pub fn one_period(&mut self) {
        if self.block.len == 0 {
            self.block.controller_at_first = *self.engine.controller().state();
        }
        let mut sample = match self.engine.period() {
            Ok(sample) => sample,
            Err(cause) => return self.fault(cause),
        };
        if let Some(twin) = &mut self.twin {
            twin.observe(&mut sample);
        }
        self.report_drives();
        let len = self.block.len;
        self.block.samples[len] = sample;
        self.block.len += 1;
        if self.block.len >= self.block_samples {
            self.flush_block();
        }
        if self.k() >= self.scenario.sample_count() {
            self.end_of_run();
        }
    }

    fn end_of_run(&mut self) {
        match self.end_action {
            EndAction::Continue => {}
            EndAction::Stop => {
                self.flush_block();
                self.deactivate_plant();
                let (k, epoch) = (self.k(), self.epoch);
                self.set_state(RunState::Stopped);
                self.emit(Event::RunComplete { k, epoch });
            }
            EndAction::Loop => {
                // The epoch's tail leaves in its own block, labelled with its own epoch.
                self.flush_block();
                let (k, epoch) = (self.k(), self.epoch);
                self.emit(Event::RunComplete { k, epoch });
                self.reset_states();
            }
        }
    }

    /// Zero torque at once, then the plant inactive. A plant that cannot deactivate is
    /// reported; it was halted first.
    pub fn make_safe(&mut self) {
        self.engine.plant_mut().halt();
        self.deactivate_plant();
    }

    /// The plant inactive (zero torque); a failure is reported as a refusal event.
    pub fn deactivate_plant(&mut self) {
        if let Err(e) = self.engine.plant_mut().deactivate() {
            self.emit(Event::Refused {
                command: "deactivate the plant".into(),
                reason: e.to_string(),
            });
        }
    }

    /// Zero torque, plant inactive, state faulted, and the cause reported.
    pub fn fault(&mut self, cause: FaultCause) {
        self.make_safe();
        self.flush_block();
        let k = self.k();
        self.set_state(RunState::Faulted);
        self.emit(Event::Fault { k, cause });
        self.report_drives();
    }

    pub fn set_state(&mut self, to: RunState) {
        let from = self.state;
        if from != to {
            if from == RunState::Running
                && let Some(twin) = &mut self.twin
            {
                // The arm may move without torques the twin sees (a real arm falls while
                // disabled): the next running sample starts a new horizon.
                twin.restart();
            }
            self.state = to;
            let k = self.k();
            self.emit(Event::StateChanged { from, to, k });
        }
    }

    /// Sends the staged samples to every consumer; never waits in real time.
    pub fn flush_block(&mut self) {
        if self.block.len == 0 {
            return;
        }
        self.block.epoch = self.epoch;
        self.block.state = self.state;
        self.block.loop_stats = self.stats.current();
        let len = self.block.len as u64;
        let rate = self.scenario.rate_hz as u64;
        let may_wait = self.pacing != Pacing::RealTime;
        let mut reports = Vec::new();
        let block = &mut self.block;
        self.consumers.retain_mut(|c| {
            block.dropped_samples_total = c.dropped_samples;
            let sent = if c.options.lossless && may_wait {
                c.tx.send(*block)
                    .map_err(|_| TrySendError::Disconnected(()))
            } else {
                c.tx.try_send(*block).map_err(|e| match e {
                    TrySendError::Full(_) => TrySendError::Full(()),
                    TrySendError::Disconnected(_) => TrySendError::Disconnected(()),
                })
            };
            match sent {
                Ok(()) => true,
                Err(TrySendError::Full(())) => {
                    c.dropped_samples += len;
                    let k = block.samples[0].k;
                    if c.reported_at_k.is_none_or(|at| k >= at + rate) {
                        c.reported_at_k = Some(k);
                        reports.push((c.options.name.clone(), c.dropped_samples));
                    }
                    true
                }
                Err(TrySendError::Disconnected(())) => false,
            }
        });
        self.block.len = 0;
        for (consumer, dropped_samples_total) in reports {
            self.emit(Event::TelemetryDropped {
                consumer,
                dropped_samples_total,
            });
        }
        if let Some(notify) = &self.on_telemetry {
            notify();
        }
    }
}
