//! Shared test fixtures: a probe plant that records what the backend did to it and can
//! fail on cue, and helpers to drive a backend through its public handle.

#![allow(dead_code, clippy::unwrap_used)]

use adaptune::backend::{
    Backend, BackendConfig, BackendHandle, Clock, Command, Event, ManualClock, Pacing,
    SubscribeOptions, TelemetryBlock,
};
use adaptune::config::load_scenario;
use adaptune::control::Measurement;
use adaptune::model::VecN;
use adaptune::plant::{Lifecycle, Plant, PlantError, SimPlant};
use adaptune::sample::Sample;
use adaptune::scenario::Scenario;
use crossbeam_channel::Receiver;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// What the probe saw.
#[derive(Debug, Default)]
pub struct ProbeLog {
    pub writes: Vec<VecN<2>>,
    /// The probe's clock at each write, when it has one.
    pub write_times: Vec<Duration>,
    pub halts: usize,
    /// Number of writes when the last halt happened.
    pub writes_at_last_halt: usize,
    pub dropped: bool,
}

/// How the probe misbehaves, from the given read index on.
#[derive(Debug, Clone, Copy)]
pub enum Failure {
    NanRead,
    ReadError,
    Panic,
    /// Each write takes this long on the manual clock.
    SlowWrite(Duration),
    /// The first write takes this long on the manual clock; the others take no time.
    StallOnce(Duration),
}

pub struct ProbePlant {
    pub inner: SimPlant<2>,
    pub log: Arc<Mutex<ProbeLog>>,
    pub failure: Option<(usize, Failure)>,
    pub clock: Option<Arc<ManualClock>>,
    pub dropped: Arc<AtomicBool>,
    /// What `Plant::deadlines_matter` answers: a real arm's (true, the default) or a
    /// simulated arm's.
    pub deadlines_matter: bool,
    reads: usize,
    stalled: bool,
}

impl ProbePlant {
    pub fn new(s: &Scenario<2>) -> Self {
        Self {
            inner: SimPlant::from_scenario(s),
            log: Arc::default(),
            failure: None,
            clock: None,
            dropped: Arc::default(),
            deadlines_matter: true,
            reads: 0,
            stalled: false,
        }
    }
    pub fn failing(mut self, from_read: usize, f: Failure) -> Self {
        self.failure = Some((from_read, f));
        self
    }
}

impl Drop for ProbePlant {
    fn drop(&mut self) {
        self.dropped.store(true, Ordering::SeqCst);
    }
}

impl Plant<2> for ProbePlant {
    fn describe(&self) -> String {
        format!("probe around {}", self.inner.describe())
    }
    fn lifecycle(&self) -> Lifecycle {
        self.inner.lifecycle()
    }
    fn configure(&mut self) -> Result<(), PlantError> {
        self.inner.configure()
    }
    fn activate(&mut self) -> Result<(), PlantError> {
        self.inner.activate()
    }
    fn deactivate(&mut self) -> Result<(), PlantError> {
        self.inner.deactivate()
    }
    fn read(&mut self) -> Result<Measurement<2>, PlantError> {
        self.reads += 1;
        if let Some((from, f)) = self.failure
            && self.reads > from
        {
            match f {
                Failure::NanRead => {
                    return Ok(Measurement {
                        q_rad: VecN::<2>::new(f64::NAN, 0.0),
                        qdot_rad_s: VecN::<2>::zeros(),
                    });
                }
                Failure::ReadError => return Err(PlantError::Hardware("probe: bus silent".into())),
                Failure::Panic => panic!("probe plant panicked on purpose"),
                Failure::SlowWrite(_) | Failure::StallOnce(_) => {}
            }
        }
        self.inner.read()
    }
    fn write(&mut self, tau_nm: &VecN<2>) -> Result<(), PlantError> {
        let mut log = self.log.lock().unwrap();
        if let Some(clock) = &self.clock {
            log.write_times.push(clock.now());
            let started = self.failure.is_some_and(|(from, _)| self.reads > from);
            match self.failure {
                Some((_, Failure::SlowWrite(d))) if started => clock.advance(d),
                Some((_, Failure::StallOnce(d))) if started && !self.stalled => {
                    self.stalled = true;
                    clock.advance(d);
                }
                _ => {}
            }
        }
        log.writes.push(*tau_nm);
        drop(log);
        self.inner.write(tau_nm)
    }
    fn halt(&mut self) {
        let mut log = self.log.lock().unwrap();
        log.halts += 1;
        log.writes_at_last_halt = log.writes.len();
        drop(log);
        self.inner.halt()
    }
    fn reset(&mut self) -> Result<(), PlantError> {
        self.inner.reset()
    }
    fn disturbance_nm(&self) -> VecN<2> {
        self.inner.disturbance_nm()
    }
    fn set_disturbance(&mut self, enabled: bool) -> Result<(), PlantError> {
        self.inner.set_disturbance(enabled)
    }
    fn apply_scenario(&mut self, s: &Scenario<2>) -> Result<(), PlantError> {
        self.inner.apply_scenario(s)
    }
    fn deadlines_matter(&self) -> bool {
        self.deadlines_matter
    }
}

/// The Table 4 scenario at 1 kHz, for short backend runs.
pub fn scenario_1khz() -> Scenario<2> {
    let mut s = load_scenario("table4").expect("table4");
    s.rate_hz = 1000.0;
    s.duration_s = 60.0;
    s
}

/// A stepped backend on the probe, with one lossless telemetry stream.
pub fn stepped<P: Plant<2> + 'static>(
    s: &Scenario<2>,
    plant: P,
) -> (BackendHandle<2>, Receiver<TelemetryBlock<2>>) {
    let config = BackendConfig::new(s.clone()).with_pacing(Pacing::Stepped);
    let backend = Backend::spawn(config, plant).expect("spawn");
    let rx = backend
        .subscribe(SubscribeOptions {
            name: "test".into(),
            capacity_blocks: 100_000,
            lossless: true,
        })
        .expect("subscribe");
    (backend, rx)
}

/// Sends a ping and collects every event up to its pong (so all earlier commands are done).
pub fn sync(backend: &BackendHandle<2>, id: u64) -> Vec<Event<2>> {
    backend.send(Command::Ping(id)).expect("ping");
    let mut seen = Vec::new();
    loop {
        match backend.events().recv_timeout(Duration::from_secs(10)) {
            Ok(Event::Pong(p)) if p == id => return seen,
            Ok(e) => seen.push(e),
            Err(e) => panic!("no pong {id}: {e}; events so far: {seen:?}"),
        }
    }
}

/// All samples received so far, in arrival order.
pub fn drain(rx: &Receiver<TelemetryBlock<2>>) -> Vec<Sample<2>> {
    rx.try_iter().flat_map(|b| b.samples().to_vec()).collect()
}

/// The direct core simulation of the same scenario, `n` samples.
pub fn direct(s: &Scenario<2>, n: usize) -> Vec<Sample<2>> {
    let (mut engine, _) = adaptune::engine::sim_engine(s).expect("valid");
    (0..n).map(|_| engine.period().expect("finite")).collect()
}
