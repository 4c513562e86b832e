//! The CAN arm behind the backend thread in real-time pacing: the bus stays alive while
//! the loop is idle (SYNC and the master heartbeat go on, so the drives do not fault on a
//! silent master), Start enables and drives the arm and it tracks the demand, the e-stop
//! quick-stops both drives, and a shutdown with no e-stop disables them.
//!
//! The backend paces on a `ManualClock` and the virtual drives answer synchronously on
//! the in-memory bus, keeping time by SYNCs: no figure here depends on how fast this
//! machine is. The SYNC rate of a backend idling in real time is a benchmark figure
//! (`cargo run --release --bin adaptune-bench -- can`).

mod can_common;

use adaptune::backend::{
    Backend, BackendConfig, BackendHandle, Command, EndAction, Event, FaultCause, ManualClock,
    RunState, SubscribeOptions,
};
use adaptune::plant::SimArm;
use adaptune::plant::can::pdo::Cia402State;
use adaptune::plant::can::{CanPlant, DriveFaults, MemoryBus, VirtualBench, VirtualDrive};
use adaptune::sample::Sample;
use can_common::*;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How long the test waits for something that normally takes milliseconds.
const PATIENCE: Duration = Duration::from_secs(30);

type Bench = Arc<Mutex<VirtualBench<2>>>;

fn drive_states(bench: &Bench) -> [Cia402State; 2] {
    let b = bench.lock().expect("bench");
    [0, 1].map(|j| b.drive(j).expect("drive").state())
}

fn drives_enabled(bench: &Bench) -> [bool; 2] {
    let b = bench.lock().expect("bench");
    [0, 1].map(|j| b.drive(j).expect("drive").enabled())
}

/// Every event until `last` accepts one (which is included); fails after [`PATIENCE`].
fn events_until(backend: &BackendHandle<2>, last: impl Fn(&Event<2>) -> bool) -> Vec<Event<2>> {
    let mut seen = Vec::new();
    loop {
        match backend.events().recv_timeout(PATIENCE) {
            Ok(e) => {
                let done = last(&e);
                seen.push(e);
                if done {
                    return seen;
                }
            }
            Err(e) => panic!("no such event within {PATIENCE:?}: {e}; events: {seen:?}"),
        }
    }
}

/// The largest and the mean |qd − q| per joint (rad).
fn tracking(samples: &[Sample<2>]) -> ([f64; 2], [f64; 2]) {
    let (mut max, mut mean) = ([0.0f64; 2], [0.0f64; 2]);
    for x in samples {
        for j in 0..2 {
            let e = (x.qd_rad[j] - x.q_rad[j]).abs();
            max[j] = max[j].max(e);
            mean[j] += e / samples.len() as f64;
        }
    }
    (max, mean)
}

fn no_fault(events: &[Event<2>]) {
    assert!(
        !events.iter().any(|e| matches!(e, Event::Fault { .. })),
        "{events:?}"
    );
}

fn running(e: &Event<2>) -> bool {
    matches!(
        e,
        Event::StateChanged {
            to: RunState::Running,
            ..
        }
    )
}

#[test]
fn the_backend_keeps_the_bus_alive_when_idle_and_runs_the_arm_over_can() {
    let settings = settings();
    let mut s = scenario();
    s.limits = limits();
    let period = settings.bus.sync_period_secs;
    let drives = (0..2)
        .map(|j| {
            let drive = VirtualDrive::new(settings.joints[j], period, DriveFaults::default(), 1);
            (j, drive)
        })
        .collect();
    let mut bench = VirtualBench::new(SimArm::from_scenario(&s), drives, period);
    bench.power_on(&mut Vec::new());
    let bench: Bench = Arc::new(Mutex::new(bench));
    let bus = MemoryBus::new(256);
    bus.attach(Arc::clone(&bench));
    let plant = CanPlant::new(Box::new(bus.endpoint("master")), settings.clone());
    let config = BackendConfig::new(s.clone())
        .with_clock(Arc::new(ManualClock::default()))
        .with_end_action(EndAction::Continue);
    let mut backend = Backend::spawn(config, plant).unwrap();
    let telemetry = backend
        .subscribe(SubscribeOptions {
            name: "t".into(),
            capacity_blocks: 1000,
            lossless: false,
        })
        .unwrap();

    // Idle for 1000 SYNCs, far over the drives' heartbeat timeout: nobody may fault.
    let hb_timeout_syncs = f64::from(settings.bus.heartbeat_timeout_ms) * 1e-3 / period;
    assert!(hb_timeout_syncs < 500.0, "{hb_timeout_syncs}");
    wait_until(PATIENCE, || bench.lock().expect("bench").syncs() >= 1000);
    let idle: Vec<Event<2>> = backend.events().try_iter().collect();
    no_fault(&idle);
    assert!(
        matches!(idle.first(), Some(Event::Ready { .. })),
        "{idle:?}"
    );
    assert_eq!(
        drives_enabled(&bench),
        [false; 2],
        "nothing enabled before Start"
    );
    assert_eq!(
        drive_states(&bench),
        [Cia402State::SwitchOnDisabled; 2],
        "the drives heard the master throughout: no heartbeat fault"
    );

    // Start enables both drives and the arm tracks the demand (SR, Table 2 gains).
    backend.send(Command::Start).unwrap();
    no_fault(&events_until(&backend, running));
    let mut samples: Vec<Sample<2>> = Vec::new();
    while samples.len() < 10_000 {
        let block = telemetry
            .recv_timeout(PATIENCE)
            .expect("telemetry from the CAN arm");
        samples.extend_from_slice(block.samples());
    }
    assert_eq!(
        drives_enabled(&bench),
        [true; 2],
        "both drives enabled by Start"
    );
    let ks: Vec<u64> = samples.iter().map(|x| x.k).collect();
    assert_eq!(
        ks,
        (0..ks.len() as u64).collect::<Vec<_>>(),
        "no sample lost"
    );
    // Over the scenario's 10 s it tracks as the pure simulation of the same scenario does
    // (SPEC §7 without the CAN path, with the bus's effects: one period of delay, as the
    // drives take a synchronous RPDO at the next SYNC, the torque units, the encoders and
    // the velocity filter): E_IAE(q) within 5 % of the simulation's, as
    // can_end_to_end requires of the CAN path, and the largest |qd − q| after 0.5 s within
    // 25 % (the simulation's is about 1.4° and 2.3°). The loop is chaotic (SPEC §7), so
    // aggregates, not traces.
    let mut delayed = s.clone();
    delayed.effects = adaptune::plant::can::with_bus_effects(&s.effects, &settings);
    let (mut sim, _) = adaptune::engine::sim_engine(&delayed).expect("the pure simulation");
    let pure: Vec<Sample<2>> = (0..10_000).map(|_| sim.period().expect("finite")).collect();
    let (can_max, _) = tracking(&samples[500..10_000]);
    let (pure_max, _) = tracking(&pure[500..10_000]);
    let (_, can_mean) = tracking(&samples[..10_000]);
    let (_, pure_mean) = tracking(&pure);
    for j in 0..2 {
        assert!(
            can_max[j] <= 1.25 * pure_max[j]
                && (can_mean[j] - pure_mean[j]).abs() <= 0.05 * pure_mean[j],
            "joint {j}: max |e| after 0.5 s {:.3}° and E_IAE {:.4}° over CAN; the pure \
             simulation's {:.3}° and {:.4}°",
            can_max[j].to_degrees(),
            can_mean[j].to_degrees(),
            pure_max[j].to_degrees(),
            pure_mean[j].to_degrees()
        );
    }

    // The e-stop quick-stops both drives.
    backend.send(Command::EStop).unwrap();
    let stopped = events_until(&backend, |e| matches!(e, Event::Fault { .. }));
    assert!(
        matches!(
            stopped.last(),
            Some(Event::Fault {
                cause: FaultCause::EStop,
                ..
            })
        ),
        "{stopped:?}"
    );
    assert!(
        wait_until(PATIENCE, || drives_enabled(&bench) == [false; 2]),
        "the e-stop quick-stopped both drives: {:?}",
        drive_states(&bench)
    );

    // Cleared and started again; then a shutdown with no e-stop disables both drives.
    backend.send(Command::ClearFault).unwrap();
    backend.send(Command::Start).unwrap();
    no_fault(&events_until(&backend, running));
    assert!(
        wait_until(PATIENCE, || drives_enabled(&bench) == [true; 2]),
        "enabled again: {:?}",
        drive_states(&bench)
    );
    backend.shutdown().unwrap();
    assert_eq!(
        drives_enabled(&bench),
        [false; 2],
        "the shutdown disabled both drives: {:?}",
        drive_states(&bench)
    );
    let b = bench.lock().expect("bench");
    for j in 0..2 {
        assert_eq!(b.drive(j).expect("drive").tau_nm(), 0.0, "joint {j} torque");
    }
}
