//! The CAN cycle benchmark: SYNC sent → last RPDO sent over the in-memory bus, and the bus load.

use super::median;
use adaptune::config::load_scenario;
use adaptune::engine::Engine;
use adaptune::plant::SimArm;
use adaptune::plant::can::settings::example_bert2;
use adaptune::plant::can::{
    BusError, CanBus, CanFrame, CanPlant, DriveFaults, MemoryBus, VirtualBench, VirtualDrive,
    spawn_bench,
};
use adaptune::plant::{Limited, Plant};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Records when SYNC and the last drive's RPDO1 leave the master.
struct Timed<B> {
    inner: B,
    last_rpdo_id: u16,
    sync_at: Option<Instant>,
    latencies_ns: Arc<Mutex<Vec<f64>>>,
}

impl<B: CanBus> CanBus for Timed<B> {
    fn send(&mut self, frame: &CanFrame) -> Result<(), BusError> {
        if frame.id == 0x080 {
            self.sync_at = Some(Instant::now());
        }
        let r = self.inner.send(frame);
        if frame.id == self.last_rpdo_id
            && let Some(t0) = self.sync_at.take()
            && let Ok(mut v) = self.latencies_ns.lock()
        {
            v.push(t0.elapsed().as_nanos() as f64);
        }
        r
    }
    fn recv_timeout(&mut self, t: Duration) -> Result<Option<CanFrame>, BusError> {
        self.inner.recv_timeout(t)
    }
    fn describe(&self) -> String {
        self.inner.describe()
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted.get(i).copied().unwrap_or(f64::NAN)
}

fn run(threaded: bool, cycles: u64) -> anyhow::Result<Vec<f64>> {
    let mut s = load_scenario("table4")?;
    s.rate_hz = 1000.0;
    s.disturbance.enabled = false;
    let mut file = example_bert2("mem");
    if threaded {
        // Not a real-time host: do not let a descheduled thread trip the watchdog.
        file.bus.tpdo_deadline_ms = 1.0;
        file.bus.watchdog_cycles = 100;
        file.bus.heartbeat_timeout_ms = 2000;
    }
    let settings = file.validate::<2>()?;
    let period = settings.bus.sync_period_secs;
    let drives = (0..2)
        .map(|j| {
            (
                j,
                VirtualDrive::new(settings.joints[j], period, DriveFaults::default(), 1),
            )
        })
        .collect();
    let bench = VirtualBench::new(SimArm::from_scenario(&s), drives, period);
    let bus = MemoryBus::new(256);
    let thread = if threaded {
        Some(spawn_bench(bench, Box::new(bus.endpoint("bench")), 0.0)?)
    } else {
        let mut bench = bench;
        bench.power_on(&mut Vec::new());
        bus.attach(bench);
        None
    };
    let latencies_ns = Arc::new(Mutex::new(Vec::with_capacity(cycles as usize)));
    let timed = Timed {
        inner: bus.endpoint("master"),
        last_rpdo_id: 0x200 + u16::from(settings.joints[1].node.get()),
        sync_at: None,
        latencies_ns: Arc::clone(&latencies_ns),
    };
    let mut plant = Limited::new(CanPlant::new(Box::new(timed), settings), s.limits);
    plant.configure()?;
    plant.activate()?;
    let (ctrl, _) = s.controller()?;
    // The one period of every run: read, demand, command, clamp and write, adapt.
    let mut engine = Engine::new(plant, ctrl, s.demand.clone());
    let mut next = Instant::now();
    for _ in 0..cycles {
        engine.period()?;
        if threaded {
            // Paced at 1 kHz like the backend (the drives' heartbeats are real time).
            next += Duration::from_millis(1);
            if let Some(wait) = next.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
    }
    if let Some(t) = thread {
        t.stop()?;
    }
    let mut v = latencies_ns
        .lock()
        .map_err(|_| anyhow::anyhow!("poisoned"))?
        .clone();
    v.sort_by(f64::total_cmp);
    Ok(v)
}

/// Worst-case bits of a classic CAN 2.0A data frame with `n` data bytes: 47 + 8n
/// fixed bits, plus stuff bits over the 34 + 8n bits from SOF to the CRC, at most
/// ⌊(34 + 8n − 1) / 4⌋.
pub fn frame_bits_worst(n: u32) -> u32 {
    47 + 8 * n + (34 + 8 * n - 1) / 4
}

/// SYNCs per second a backend in real-time pacing sends while idle (not running), on the
/// CAN plant with synchronous virtual drives: what keeps the drives from faulting on a
/// silent master (tests/can_backend.rs checks that they do not; the rate is this figure).
fn idle_sync_rate(seconds: f64) -> anyhow::Result<f64> {
    let mut s = load_scenario("table4")?;
    s.rate_hz = 1000.0;
    s.disturbance.enabled = false;
    let settings = example_bert2("mem").validate::<2>()?;
    let period = settings.bus.sync_period_secs;
    let drives = (0..2)
        .map(|j| {
            (
                j,
                VirtualDrive::new(settings.joints[j], period, DriveFaults::default(), 1),
            )
        })
        .collect();
    let mut bench = VirtualBench::new(SimArm::from_scenario(&s), drives, period);
    bench.power_on(&mut Vec::new());
    let bench = Arc::new(Mutex::new(bench));
    let bus = MemoryBus::new(256);
    bus.attach(Arc::clone(&bench));
    let plant = CanPlant::new(Box::new(bus.endpoint("master")), settings);
    let mut backend =
        adaptune::backend::Backend::spawn(adaptune::backend::BackendConfig::new(s.clone()), plant)?;
    // Let bring-up finish, then count.
    std::thread::sleep(Duration::from_millis(500));
    let syncs = || bench.lock().map(|b| b.syncs()).unwrap_or(0);
    let (n0, t0) = (syncs(), Instant::now());
    std::thread::sleep(Duration::from_secs_f64(seconds));
    let rate = (syncs() - n0) as f64 / t0.elapsed().as_secs_f64();
    backend.shutdown()?;
    Ok(rate)
}

/// A headless `adaptune run --plant virtual-can` through the backend (as fast as the
/// synchronous virtual drives answer): wall time per period, with and without the sim twin.
fn virtual_can_run(seconds: f64, twin: bool) -> anyhow::Result<f64> {
    use adaptune::backend::{BackendConfig, EndAction, Pacing};
    use adaptune::plant::can::{DriveMismatch, VirtualCanArm};
    let mut s = load_scenario("table4")?;
    s.rate_hz = 1000.0;
    s.duration_s = seconds;
    s.disturbance.enabled = false;
    let settings = example_bert2("mem").validate::<2>()?;
    let plant = VirtualCanArm::new(&s, settings, [DriveMismatch::default(); 2]);
    let mut config = BackendConfig::new(s.clone())
        .with_pacing(Pacing::AsFastAsPossible)
        .with_end_action(EndAction::Stop);
    config.twin = twin.then(adaptune::twin::TwinSettings::default);
    let start = Instant::now();
    let (outcome, _) = adaptune::run::run_with_config(config, plant, None, |_| Ok(()))?;
    let elapsed = start.elapsed().as_secs_f64();
    anyhow::ensure!(
        outcome.metrics.twin_rms_rad.is_some() == twin,
        "the twin ran?"
    );
    Ok(elapsed * 1e9 / s.sample_count() as f64)
}

pub fn bench() -> anyhow::Result<()> {
    for twin in [false, true] {
        let ns = median(
            (0..3)
                .map(|_| virtual_can_run(60.0, twin))
                .collect::<Result<_, _>>()?,
        );
        println!(
            "virtual CAN arm, headless run of 60 s at 1 kHz through the backend{}: {:.2} us per period, median of 3 ({:.0}x real time)",
            if twin {
                " with the sim twin"
            } else {
                ", no twin"
            },
            ns / 1e3,
            1e6 / ns
        );
    }
    println!(
        "SYNC while the backend idles in real time (synchronous drives, 5 s): {:.0} per second (nominal 1000)",
        idle_sync_rate(5.0)?
    );
    for (name, threaded, cycles) in [
        ("synchronous drives (in send)", false, 60_000),
        ("drives on their own thread", true, 10_000),
    ] {
        let v = run(threaded, cycles)?;
        println!(
            "CAN cycle SYNC sent -> last RPDO sent, {name}, {} cycles: p50 {:.1} us, p99 {:.1} us, max {:.1} us",
            v.len(),
            percentile(&v, 0.5) / 1e3,
            percentile(&v, 0.99) / 1e3,
            v.last().copied().unwrap_or(f64::NAN) / 1e3
        );
    }
    let (sync, rpdo, tpdo, hb) = (
        frame_bits_worst(0),
        frame_bits_worst(4),
        frame_bits_worst(8),
        frame_bits_worst(1),
    );
    let per_ms = sync + 2 * rpdo + 2 * tpdo;
    let hb_per_ms = 3.0 * f64::from(hb) / 50.0;
    println!(
        "bus load at 1 Mbit/s, 1 ms SYNC, 2 drives, worst-case stuffing: SYNC {sync} + 2 x RPDO {rpdo} + 2 x TPDO {tpdo} = {per_ms} bits/ms = {:.1} %; with 3 heartbeats per 50 ms ({hb} bits each) {:.1} %",
        f64::from(per_ms) / 10.0,
        (f64::from(per_ms) + hb_per_ms) / 10.0
    );
    Ok(())
}
