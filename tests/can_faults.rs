//! Fault injection over the in-memory bus. Each fault must lead to the documented safe
//! state within the documented number of cycles: every drive quick-stopped (no torque on
//! the arm from the next period), the plant Inactive with a latched, named
//! `PlantError::Hardware` fault, and never a torque beyond the limits.
//!
//! | fault                        | detected                                  |
//! |------------------------------|-------------------------------------------|
//! | TPDOs of a drive stop        | on the 3rd missed cycle (watchdog_cycles) |
//! | TPDOs delayed past deadline  | on the 3rd cycle (late ones discarded)    |
//! | EMCY                         | in the cycle it arrives                   |
//! | drive heartbeat stops        | heartbeat_timeout_ms (150 cycles) after the last one |
//! | encoder frozen               | ≥ frozen_encoder_cycles (200) unchanged, once the mean command over them is ≥ 15 % of the limit |
//! | e-stop (Limited::estop)      | at once: drives quick-stopped before the next SYNC |

mod can_common;

use adaptune::plant::can::DriveFaults;
use adaptune::plant::{Lifecycle, Plant, PlantError};
use can_common::*;

struct Outcome {
    /// The cycle (1-based: the k-th read) whose read returned the fault.
    fault_cycle: u64,
    message: String,
}

/// Runs the controller loop until a read fails (or `max_cycles`), calling `at(k, rig)`
/// before each read.
fn run(rig: &mut Rig, max_cycles: u64, mut at: impl FnMut(u64, &mut Rig)) -> Option<Outcome> {
    let s = scenario();
    rig.plant.configure().expect("configure");
    rig.plant.activate().expect("activate");
    let (mut ctrl, _) = s.controller().expect("controller");
    for k in 0..max_cycles {
        at(k, rig);
        match rig.plant.read() {
            Ok(m) => {
                let out = ctrl
                    .step(&m, &s.demand.at(k as f64 * s.dt_secs()))
                    .expect("step");
                if let Err(e) = rig.plant.write(&out.tau_nm) {
                    return Some(Outcome {
                        fault_cycle: k + 1,
                        message: format!("write: {e}"),
                    });
                }
            }
            Err(PlantError::Hardware(message)) => {
                return Some(Outcome {
                    fault_cycle: k + 1,
                    message,
                });
            }
            Err(e) => {
                return Some(Outcome {
                    fault_cycle: k + 1,
                    message: format!("other: {e}"),
                });
            }
        }
    }
    None
}

/// The safe state: no drive enabled, the plant Inactive with the fault latched, the arm
/// taking zero torque from the next period on, writes refused, peak torque within limits.
fn assert_safe_state(rig: &mut Rig, expected: &str) {
    assert_stopped_and_latched(rig, expected);
    // Keep cycling: the arm gets no torque.
    for _ in 0..5 {
        let _ = rig.plant.read();
        rig.with_bench(|b| assert_eq!(b.last_tau_nm, adaptune::model::VecN::<2>::zeros()));
    }
}

/// The safe state at the plant and the drives: Inactive with the fault latched, writes
/// refused, no drive enabled and none producing torque, peak torque within the limits.
fn assert_stopped_and_latched(rig: &mut Rig, expected: &str) {
    assert_eq!(rig.plant.lifecycle(), Lifecycle::Inactive);
    let latched = rig
        .plant
        .inner()
        .fault()
        .expect("fault latched")
        .to_string();
    assert!(latched.contains(expected), "{latched}");
    rig.with_bench(|b| {
        for j in 0..2 {
            let drive = b.drive(j).expect("drive");
            assert!(!drive.enabled(), "joint {j} still enabled");
            assert_eq!(drive.tau_nm(), 0.0, "joint {j}'s drive still makes torque");
        }
    });
    let refused = rig.plant.write(&adaptune::model::VecN::<2>::new(1.0, 1.0));
    assert!(
        matches!(refused, Err(PlantError::Hardware(ref m)) if m.contains("faulted")),
        "{refused:?}"
    );
    let peak = rig.with_bench(|b| b.peak_tau_nm);
    for j in 0..2 {
        assert!(peak[j] <= limits().tau_max_nm[j] + 1e-9, "{peak:?}");
        assert!(
            peak[j] <= rig.settings.joints[j].max_tau_nm() + 1e-9,
            "{peak:?}"
        );
    }
}

#[test]
fn lost_tpdos_trip_the_watchdog_on_the_third_cycle() {
    let mut rig = rig(Default::default());
    let out = run(&mut rig, 2000, |k, rig| {
        if k == 500 {
            rig.with_bench(|b| {
                b.drive_mut(1)
                    .expect("drive")
                    .faults_mut()
                    .drop_tpdo_fraction = 1.0
            });
        }
    })
    .expect("a fault");
    assert_eq!(out.fault_cycle, 503, "{}", out.message);
    assert!(
        out.message.starts_with("node 2: no TPDO for 3 cycles"),
        "{}",
        out.message
    );
    assert_eq!(rig.plant.inner().counters().tpdo_missed, 3);
    assert_safe_state(&mut rig, "node 2: no TPDO for 3 cycles");
}

#[test]
fn a_few_dropped_tpdos_are_tolerated_and_counted() {
    let faults = DriveFaults {
        drop_tpdo_fraction: 0.02,
        ..Default::default()
    };
    let mut rig = rig([DriveFaults::default(), faults]);
    let out = run(&mut rig, 1000, |_, _| {});
    assert!(
        out.is_none(),
        "{}",
        out.map(|o| o.message).unwrap_or_default()
    );
    let missed = rig.plant.inner().counters().tpdo_missed;
    assert!((5..=40).contains(&missed), "{missed}");
}

#[test]
fn delayed_tpdos_are_discarded_as_late_and_trip_the_watchdog() {
    let mut rig = rig(Default::default());
    let out = run(&mut rig, 2000, |k, rig| {
        if k == 300 {
            rig.with_bench(|b| b.drive_mut(0).expect("drive").faults_mut().delay_tpdo_ms = 2.0);
        }
    })
    .expect("a fault");
    assert_eq!(out.fault_cycle, 303, "{}", out.message);
    assert!(
        out.message.starts_with("node 1: no TPDO for 3 cycles"),
        "{}",
        out.message
    );
    assert!(rig.plant.inner().counters().tpdo_late >= 2);
    assert_safe_state(&mut rig, "node 1: no TPDO");
}

#[test]
fn an_emcy_quick_stops_every_drive_in_the_same_cycle() {
    let faults = DriveFaults {
        emcy_at_secs: Some(0.5),
        ..Default::default()
    };
    let mut rig = rig([faults, DriveFaults::default()]);
    let out = run(&mut rig, 2000, |_, _| {}).expect("a fault");
    // SYNC number 500 is at t = 0.5 s; the EMCY comes with it.
    assert_eq!(out.fault_cycle, 500, "{}", out.message);
    assert!(
        out.message
            .starts_with("node 1: EMCY error code 0x4210 (temperature), error register 0x01"),
        "{}",
        out.message
    );
    assert_safe_state(&mut rig, "EMCY error code 0x4210");
}

#[test]
fn a_lost_drive_heartbeat_faults_after_the_timeout() {
    let faults = DriveFaults {
        stop_heartbeat_at_secs: Some(0.5),
        ..Default::default()
    };
    let mut rig = rig([DriveFaults::default(), faults]);
    let out = run(&mut rig, 2000, |_, _| {}).expect("a fault");
    // Last heartbeat at 450 ms (every 50 ms); 150 ms timeout; detected at 601.
    assert_eq!(out.fault_cycle, 601, "{}", out.message);
    assert!(
        out.message
            .starts_with("node 2: heartbeat lost: none for 151 ms (timeout 150 ms)"),
        "{}",
        out.message
    );
    assert_safe_state(&mut rig, "heartbeat lost");
}

#[test]
fn the_drive_faults_when_the_master_goes_silent() {
    // The drives consume the master's heartbeat (0x1016): stop cycling with the drives
    // enabled and the drive's clock running, and they fault with EMCY 0x8130.
    let mut rig = rig(Default::default());
    assert!(run(&mut rig, 100, |_, _| {}).is_none());
    let mut out = Vec::new();
    rig.with_bench(|b| {
        for ms in 100..400 {
            b.set_now_ms(f64::from(ms));
            b.poll(&mut out);
        }
        assert_eq!(
            b.drive(0).expect("drive").state(),
            adaptune::plant::can::pdo::Cia402State::Fault
        );
    });
    let emcy: Vec<_> = out
        .iter()
        .filter(|f| (0x081..=0x0FF).contains(&f.id))
        .collect();
    assert_eq!(emcy.len(), 2, "{out:?}");
    assert_eq!(emcy[0].data[..2], [0x30, 0x81]);
}

#[test]
fn a_frozen_encoder_under_a_large_command_faults() {
    let faults = DriveFaults {
        freeze_encoder_at_secs: Some(0.5),
        ..Default::default()
    };
    // With Table 2's gains the frozen shoulder commands about 9 % of its current limit
    // on average (over a CANopen bus's one period of delay the 1 kHz loop chatters about
    // half as hard as without), so the threshold is set below that here: the test is of
    // the detection, not of the default 15 %.
    let mut settings = settings();
    settings.bus.frozen_encoder_command_fraction = 0.05;
    let mut rig = rig_with(settings, vec![(0, faults), (1, DriveFaults::default())]);
    let out = run(&mut rig, 10_000, |_, _| {}).expect("a fault");
    eprintln!("frozen: cycle {} {}", out.fault_cycle, out.message);
    // Frozen from SYNC 500: it trips once the count has been unchanged for at least 200
    // cycles and the mean command over them has reached 5 % of the limit.
    assert!(
        (700..=1000).contains(&out.fault_cycle),
        "{}",
        out.fault_cycle
    );
    assert!(
        out.message
            .starts_with("node 1: encoder frozen: position unchanged for"),
        "{}",
        out.message
    );
    assert_safe_state(&mut rig, "encoder frozen");
}

#[test]
fn an_estop_quick_stops_every_drive_before_the_next_sync() {
    let mut rig = rig(Default::default());
    let out = run(&mut rig, 400, |k, rig| {
        if k == 300 {
            rig.plant.estop();
            // The quick stop went by SDO: no drive is enabled any more, with no SYNC since.
            let syncs = rig.with_bench(|b| {
                assert!(
                    !b.drive(0).expect("drive").enabled() && !b.drive(1).expect("drive").enabled()
                );
                b.syncs()
            });
            assert_eq!(syncs, 300);
        }
    });
    // The loop's next write is refused by the latched e-stop.
    let out = out.expect("the write after the e-stop is refused");
    assert_eq!(out.fault_cycle, 301);
    assert!(out.message.contains("e-stop"), "{}", out.message);
    rig.with_bench(|b| assert_eq!(b.last_tau_nm, adaptune::model::VecN::<2>::zeros()));
    assert_eq!(rig.plant.lifecycle(), Lifecycle::Inactive);
}

#[test]
fn activating_again_clears_the_fault_and_resets_the_drive() {
    let faults = DriveFaults {
        emcy_at_secs: Some(0.1),
        ..Default::default()
    };
    let mut rig = rig([faults, DriveFaults::default()]);
    assert!(run(&mut rig, 500, |_, _| {}).is_some());
    rig.plant.activate().expect("fault reset and enable");
    assert!(rig.plant.inner().fault().is_none());
    rig.with_bench(|b| assert!(b.drive(0).expect("drive").enabled()));
    assert!(rig.plant.read().is_ok());
}

/// An endpoint whose controller goes bus-off once `fail_at_sync` SYNCs were sent.
struct BusOffAfter {
    inner: adaptune::plant::can::MemoryEndpoint,
    syncs: u64,
    fail_at_sync: u64,
}

impl adaptune::plant::can::CanBus for BusOffAfter {
    fn send(
        &mut self,
        f: &adaptune::plant::can::CanFrame,
    ) -> Result<(), adaptune::plant::can::BusError> {
        if f.id == 0x080 {
            self.syncs += 1;
        }
        self.inner.send(f)
    }
    fn recv_timeout(
        &mut self,
        t: std::time::Duration,
    ) -> Result<Option<adaptune::plant::can::CanFrame>, adaptune::plant::can::BusError> {
        if self.syncs >= self.fail_at_sync {
            return Err(adaptune::plant::can::BusError::BusOff {
                iface: "can0".into(),
            });
        }
        self.inner.recv_timeout(t)
    }
    fn describe(&self) -> String {
        "bus-off test endpoint".into()
    }
}

#[test]
fn a_bus_off_controller_quick_stops_and_latches_a_fault() {
    let mut rig = rig(Default::default());
    let bus = BusOffAfter {
        inner: rig.bus.endpoint("master-bus-off"),
        syncs: 0,
        fail_at_sync: 200,
    };
    rig.plant = adaptune::plant::Limited::new(
        adaptune::plant::can::CanPlant::new(Box::new(bus), rig.settings.clone()),
        limits(),
    );
    let out = run(&mut rig, 1000, |_, _| {}).expect("a fault");
    assert_eq!(out.fault_cycle, 200, "{}", out.message);
    assert!(
        out.message
            .starts_with("CAN interface can0: the controller is bus-off"),
        "{}",
        out.message
    );
    // The full safe state: the fault latched, writes refused, both drives quick-stopped
    // (the quick stop still goes out on the sending side) and making no torque.
    assert_stopped_and_latched(&mut rig, "the controller is bus-off");
    // No SYNC goes out on a bus-off controller (the cycle fails on receiving, before its
    // SYNC), so the arm's periods are not integrated; each read names the bus-off again.
    for _ in 0..5 {
        match rig.plant.read() {
            Err(PlantError::Hardware(m)) => assert!(m.contains("bus-off"), "{m}"),
            other => panic!("a read on a bus-off controller gave {other:?}"),
        }
        assert!(rig.with_bench(|b| !b.drive(0).expect("drive").enabled()));
        assert!(rig.with_bench(|b| !b.drive(1).expect("drive").enabled()));
    }
}

/// An endpoint whose master is descheduled after every SYNC: it looks at the bus only once
/// the TPDO deadline has passed (the TPDOs of the synchronous drives are queued by then,
/// behind a frame another node sent just before the SYNC went out).
struct LooksLate {
    inner: adaptune::plant::can::MemoryEndpoint,
    other_node: adaptune::plant::can::MemoryEndpoint,
    after_sync: bool,
    late_by: std::time::Duration,
}

impl adaptune::plant::can::CanBus for LooksLate {
    fn send(
        &mut self,
        f: &adaptune::plant::can::CanFrame,
    ) -> Result<(), adaptune::plant::can::BusError> {
        if f.id == 0x080 {
            self.after_sync = true;
            // TIME from another node, on the bus just ahead of the SYNC.
            let time = adaptune::plant::can::CanFrame::new(0x100, &[1, 2, 3]).expect("TIME");
            self.other_node.send(&time)?;
        }
        self.inner.send(f)
    }
    fn recv_timeout(
        &mut self,
        t: std::time::Duration,
    ) -> Result<Option<adaptune::plant::can::CanFrame>, adaptune::plant::can::BusError> {
        if std::mem::take(&mut self.after_sync) {
            std::thread::sleep(self.late_by);
        }
        self.inner.recv_timeout(t)
    }
    fn describe(&self) -> String {
        "descheduled master endpoint".into()
    }
}

#[test]
fn a_master_that_looks_late_still_takes_the_tpdos_that_came_in_time() {
    // Both TPDOs are in the queue before the deadline, behind another node's frame; the
    // master only reads after the deadline. They came in time: none is missed, none is
    // late, the watchdog stays quiet.
    let mut rig = rig(Default::default());
    let deadline = std::time::Duration::from_secs_f64(rig.settings.bus.tpdo_deadline_secs);
    let bus = LooksLate {
        inner: rig.bus.endpoint("master-late"),
        other_node: rig.bus.endpoint("other node"),
        after_sync: false,
        late_by: deadline + std::time::Duration::from_millis(1),
    };
    rig.plant = adaptune::plant::Limited::new(
        adaptune::plant::can::CanPlant::new(Box::new(bus), rig.settings.clone()),
        limits(),
    );
    let out = run(&mut rig, 50, |_, _| {});
    assert!(
        out.is_none(),
        "faulted: {}",
        out.map(|o| format!("cycle {}: {}", o.fault_cycle, o.message))
            .unwrap_or_default()
    );
    let c = rig.plant.inner().counters();
    assert_eq!((c.tpdo_missed, c.tpdo_late), (0, 0), "{c:?}");
    assert_eq!(c.foreign_frames, 50, "{c:?}");
}
