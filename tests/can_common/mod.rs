//! Shared rig for the CAN integration tests: the BERT II scenario at 1 kHz without
//! disturbance, a virtual bench (simulated arm + two virtual EPOS drives) on the
//! in-memory bus, and a CanPlant behind `Limited` on the same bus. Everything runs
//! synchronously on the test thread: no sleeps, no timing dependence.
#![allow(dead_code)]

use adaptune::config::load_scenario;
use adaptune::plant::Limited;
use adaptune::plant::SimArm;
use adaptune::plant::can::settings::{CanSettings, example_bert2};
use adaptune::plant::can::{CanPlant, DriveFaults, MemoryBus, VirtualBench, VirtualDrive};
use adaptune::scenario::Limits;
use adaptune::scenario::Scenario;
use std::sync::{Arc, Mutex};

pub type Plant = Limited<CanPlant<2>, 2>;

/// Table 4's scenario at the bench rate, 10 s, disturbance off (the CAN arm has none).
pub fn scenario() -> Scenario<2> {
    let mut s = load_scenario("table4").expect("CAN test rig");
    s.rate_hz = 1000.0;
    s.duration_s = 10.0;
    s.disturbance.enabled = false;
    s
}

pub fn settings() -> CanSettings<2> {
    example_bert2("mem").validate::<2>().expect("CAN test rig")
}

/// Generous arm limits: the test is about the CAN path, not the limits.
pub fn limits() -> Limits<2> {
    Limits {
        tau_max_nm: [40.0, 25.0],
        q_min_rad: [-170f64.to_radians(); 2],
        q_max_rad: [170f64.to_radians(); 2],
        qdot_max_rad_s: [6.0; 2],
        theta_hat_max_kg: [30.0; 2],
        estimates: adaptune::scenario::plausible::EstimateCheck::default(),
    }
}

pub struct Rig {
    pub bus: MemoryBus,
    pub bench: Arc<Mutex<VirtualBench<2>>>,
    pub plant: Plant,
    pub settings: CanSettings<2>,
}

/// A rig with drives on the joints listed in `present`, each with its faults.
pub fn rig_with(settings: CanSettings<2>, drives: Vec<(usize, DriveFaults)>) -> Rig {
    let s = scenario();
    let arm = SimArm::from_scenario(&s);
    let period = settings.bus.sync_period_secs;
    let drives = drives
        .into_iter()
        .map(|(j, faults)| (j, VirtualDrive::new(settings.joints[j], period, faults, 7)))
        .collect();
    let mut bench = VirtualBench::new(arm, drives, period);
    // Power on before the master is on the bus (its boot-up messages go unheard).
    bench.power_on(&mut Vec::new());
    let bench = Arc::new(Mutex::new(bench));
    let bus = MemoryBus::new(64);
    bus.attach(Arc::clone(&bench));
    let plant = Limited::new(
        CanPlant::new(Box::new(bus.endpoint("master")), settings.clone()),
        limits(),
    );
    Rig {
        bus,
        bench,
        plant,
        settings,
    }
}

pub fn rig(faults: [DriveFaults; 2]) -> Rig {
    let [a, b] = faults;
    rig_with(settings(), vec![(0, a), (1, b)])
}

impl Rig {
    pub fn with_bench<T>(&self, f: impl FnOnce(&mut VirtualBench<2>) -> T) -> T {
        f(&mut self.bench.lock().expect("CAN test rig"))
    }
}

/// What a closed-loop run saw.
#[derive(Debug, Clone, Default)]
pub struct LoopReport {
    pub cycles: u64,
    pub max_abs_e_rad: [f64; 2],
    pub iae_q_rad: [f64; 2],
    pub first_error: Option<String>,
}

/// The paper's controller on `plant` for `cycles`, paced at the SYNC period with absolute
/// deadlines (needed with a wall-clock bench: drive heartbeats come in real time while the
/// master counts cycles). Stops at the first error.
pub fn paced_loop(plant: &mut impl adaptune::plant::Plant<2>, cycles: u64) -> LoopReport {
    let s = scenario();
    let (mut ctrl, _) = s.controller().expect("controller");
    let period = std::time::Duration::from_secs_f64(s.dt_secs());
    let mut next = std::time::Instant::now();
    let mut report = LoopReport::default();
    for k in 0..cycles {
        next += period;
        let m = match plant.read() {
            Ok(m) => m,
            Err(e) => {
                report.first_error = Some(format!("read at cycle {k}: {e}"));
                break;
            }
        };
        let d = s.demand.at(k as f64 * s.dt_secs());
        let out = ctrl.step(&m, &d).expect("controller step");
        if let Err(e) = plant.write(&out.tau_nm) {
            report.first_error = Some(format!("write at cycle {k}: {e}"));
            break;
        }
        for i in 0..2 {
            let e = (d.q_rad[i] - m.q_rad[i]).abs();
            report.max_abs_e_rad[i] = report.max_abs_e_rad[i].max(e);
            report.iae_q_rad[i] += e / cycles as f64;
        }
        report.cycles = k + 1;
        let now = std::time::Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else {
            // Overrun: do not try to catch up.
            next = now;
        }
    }
    report
}

/// Polls `cond` every millisecond for up to `timeout` (for threaded benches only).
pub fn wait_until(timeout: std::time::Duration, mut cond: impl FnMut() -> bool) -> bool {
    let end = std::time::Instant::now() + timeout;
    while std::time::Instant::now() < end {
        if cond() {
            return true;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    cond()
}

/// The example settings with lenient timing for a shared, non-real-time host: a thread can
/// be descheduled for a few ms, so a 100-cycle watchdog keeps a test about the logic.
pub fn lenient_settings(heartbeat_timeout_ms: u16) -> CanSettings<2> {
    let mut file = example_bert2("mem");
    file.bus.tpdo_deadline_ms = 1.0;
    file.bus.watchdog_cycles = 100;
    file.bus.heartbeat_timeout_ms = heartbeat_timeout_ms;
    file.validate::<2>().expect("CAN test rig")
}

/// Two healthy virtual drives on the simulated arm, on their own wall-clock thread, attached
/// to `bus` (as `adaptune virtual-drive` runs them).
pub fn threaded_bench(
    settings: &CanSettings<2>,
    bus: &MemoryBus,
) -> adaptune::plant::can::virtual_bench::BenchThread<2> {
    let period = settings.bus.sync_period_secs;
    let drives = (0..2)
        .map(|j| {
            (
                j,
                VirtualDrive::new(settings.joints[j], period, DriveFaults::default(), 1),
            )
        })
        .collect();
    let bench = VirtualBench::new(SimArm::from_scenario(&scenario()), drives, period);
    adaptune::plant::can::spawn_bench(bench, Box::new(bus.endpoint("bench")), 0.0)
        .expect("bench thread")
}
