//! CanPlant over a real SocketCAN interface through `socketcan::CanSocket`. Needs a kernel
//! with CAN, so every test here is `#[ignore]`d: `cargo test` lists them as ignored, never
//! as passed. `tests/vcan/run-vm.sh` boots a small VM, creates `vcan0` and runs them with
//! `--ignored` and `ADAPTUNE_CAN_IFACE=vcan0`; run without that variable, each one fails
//! saying what it needs.
//!
//! `ADAPTUNE_CAN_DRIVES=external` means `adaptune virtual-drive` is already answering on
//! the interface (the VM script runs it as a separate process); otherwise the test runs
//! the virtual bench on a thread over its own socket. `external-emcy` means the drive
//! process sends an EMCY; only the EMCY test runs against it, and it needs that mode.

mod can_common;

use adaptune::plant::SimArm;
use adaptune::plant::can::settings::{CanSettings, example_bert2};
use adaptune::plant::can::{
    CanPlant, DriveFaults, SocketCanBus, VirtualBench, VirtualDrive, spawn_bench,
};
use adaptune::plant::{Limited, Plant};
use can_common::*;
use std::time::Duration;

const NEEDS_VCAN: &str = "needs vcan: tests/vcan/run-vm.sh runs them";

/// The CAN interface to test on; a test that needs one fails without it.
fn iface() -> String {
    match std::env::var("ADAPTUNE_CAN_IFACE") {
        Ok(i) if !i.is_empty() => i,
        _ => panic!(
            "set ADAPTUNE_CAN_IFACE=vcan0 on a kernel with CAN ({NEEDS_VCAN} with --ignored)"
        ),
    }
}

/// These tests need healthy drives: not the EMCY-sending drive process.
fn assert_healthy_drives() {
    assert!(
        !emcy_drives(),
        "this test needs healthy drives, not ADAPTUNE_CAN_DRIVES=external-emcy"
    );
}

fn drives_mode() -> String {
    std::env::var("ADAPTUNE_CAN_DRIVES").unwrap_or_default()
}

fn external_drives() -> bool {
    drives_mode() == "external"
}

/// `ADAPTUNE_CAN_DRIVES=external-emcy`: the external drives were started with
/// `--fault-node 2 --emcy-at-s 0.5`; only the EMCY test runs.
fn emcy_drives() -> bool {
    drives_mode() == "external-emcy"
}

/// Lenient timing: the VM is emulated (TCG), far slower than a real-time host.
fn vm_settings(iface: &str) -> CanSettings<2> {
    let mut file = example_bert2(iface);
    file.bus.tpdo_deadline_ms = 1.0;
    file.bus.watchdog_cycles = 100;
    file.bus.heartbeat_timeout_ms = 2000;
    file.bus.sdo_timeout_ms = 500.0;
    file.validate::<2>().expect("settings")
}

#[test]
#[ignore = "needs vcan: tests/vcan/run-vm.sh runs them"]
fn can_plant_runs_the_closed_loop_over_socketcan() {
    let iface = iface();
    assert_healthy_drives();
    let settings = vm_settings(&iface);
    let period = settings.bus.sync_period_secs;
    let thread = if external_drives() {
        None
    } else {
        let drives = (0..2)
            .map(|j| {
                (
                    j,
                    VirtualDrive::new(settings.joints[j], period, DriveFaults::default(), 1),
                )
            })
            .collect();
        let bench = VirtualBench::new(SimArm::from_scenario(&scenario()), drives, period);
        let bus = SocketCanBus::open(&iface).expect("bench socket");
        Some(spawn_bench(bench, Box::new(bus), 0.0).expect("bench thread"))
    };
    let bus = SocketCanBus::open(&iface).expect("master socket");
    let mut plant = Limited::new(CanPlant::new(Box::new(bus), settings), vm_limits());
    plant.configure().expect("bring-up over SocketCAN");
    plant.activate().expect("enable over SocketCAN");
    let report = paced_loop(&mut plant, 2000);
    let c = plant.inner().counters();
    eprintln!("SocketCAN run: {report:?}\n{c:?}");
    assert_eq!(report.first_error, None, "{report:?}");
    assert!(report.max_abs_e_rad.iter().all(|e| *e < 0.1), "{report:?}");
    assert!(c.heartbeats > 0, "{c:?}");
    // E-stop: every drive quick-stopped, writes refused; then cleared and re-enabled.
    plant.estop();
    if let Some(t) = &thread {
        let stopped = wait_until(Duration::from_secs(2), || {
            let b = t.bench().lock().expect("bench");
            !b.drive(0).expect("drive").enabled() && !b.drive(1).expect("drive").enabled()
        });
        assert!(stopped, "the e-stop did not reach the drives");
    }
    assert!(plant.write(&adaptune::model::VecN::<2>::zeros()).is_err());
    plant.clear_estop();
    plant.activate().expect("enable again after the e-stop");
    let report = paced_loop(&mut plant, 200);
    assert_eq!(report.first_error, None, "{report:?}");
    // A drive that stops answering trips the watchdog, over the real socket too.
    if let Some(t) = thread {
        t.bench()
            .lock()
            .expect("bench")
            .drive_mut(1)
            .expect("drive")
            .faults_mut()
            .drop_tpdo_fraction = 1.0;
        let report = paced_loop(&mut plant, 500);
        let e = report.first_error.clone().expect("a watchdog fault");
        assert!(e.contains("node 2: no TPDO for 100 cycles"), "{e}");
        let stopped = wait_until(Duration::from_secs(2), || {
            let b = t.bench().lock().expect("bench");
            !b.drive(0).expect("drive").enabled() && !b.drive(1).expect("drive").enabled()
        });
        assert!(
            stopped,
            "the watchdog's quick stop did not reach the drives"
        );
        t.stop().expect("bench thread");
    }
}

#[test]
#[ignore = "needs vcan: tests/vcan/run-vm.sh runs them"]
fn bring_up_fails_clearly_when_a_node_is_missing_on_socketcan() {
    let iface = iface();
    assert_healthy_drives();
    let mut file = example_bert2(&iface);
    file.joints[1].node_id = 9; // nobody answers for node 9
    file.bus.boot_timeout_ms = 300.0;
    let settings = file.validate::<2>().expect("settings");
    let bus = SocketCanBus::open(&iface).expect("master socket");
    let thread = if external_drives() {
        None
    } else {
        let s = vm_settings(&iface);
        let drive = VirtualDrive::new(s.joints[0], 1e-3, DriveFaults::default(), 1);
        let bench = VirtualBench::new(SimArm::from_scenario(&scenario()), vec![(0, drive)], 1e-3);
        Some(
            spawn_bench(
                bench,
                Box::new(SocketCanBus::open(&iface).expect("socket")),
                0.0,
            )
            .expect("thread"),
        )
    };
    let mut plant = CanPlant::new(Box::new(bus), settings);
    let e = plant
        .configure()
        .expect_err("node 9 is missing")
        .to_string();
    assert!(
        e.starts_with("node 9: no boot-up message (COB-ID 0x709)"),
        "{e}"
    );
    if let Some(t) = thread {
        t.stop().expect("bench thread");
    }
}

#[test]
#[ignore = "needs vcan: tests/vcan/run-vm.sh runs them"]
fn an_emcy_from_the_virtual_drive_process_quick_stops_the_plant() {
    let iface = iface();
    assert!(
        emcy_drives(),
        "needs a virtual-drive process sending an EMCY (ADAPTUNE_CAN_DRIVES=external-emcy; \
         {NEEDS_VCAN})"
    );
    let bus = SocketCanBus::open(&iface).expect("master socket");
    let mut plant = Limited::new(
        CanPlant::new(Box::new(bus), vm_settings(&iface)),
        vm_limits(),
    );
    plant.configure().expect("bring-up");
    plant.activate().expect("enable");
    let report = paced_loop(&mut plant, 3000);
    let e = report
        .first_error
        .clone()
        .expect("the EMCY faults the plant");
    assert!(
        e.contains("node 2: EMCY error code 0x4210 (temperature)"),
        "{e}"
    );
    // SYNC 500 is at 0.5 s of SYNC time; allow for a few missed cycles under TCG.
    assert!((495..=505).contains(&report.cycles), "{report:?}");
    assert_eq!(plant.lifecycle(), adaptune::plant::Lifecycle::Inactive);
    assert!(plant.inner().fault().is_some());
}

/// The rig's limits with a lenient velocity limit: under the emulated VM a late TPDO can
/// make the filtered difference spike past 6 rad/s for a cycle (seen once at 6.2 rad/s).
/// These tests are about the SocketCAN path; the velocity fault is tested in can_faults.
fn vm_limits() -> adaptune::scenario::Limits<2> {
    adaptune::scenario::Limits {
        qdot_max_rad_s: [20.0; 2],
        ..limits()
    }
}
