//! The virtual bench on its own named thread (wall clock, as `adaptune virtual-drive` runs
//! it) over the in-memory bus, with the CanPlant paced at 1 kHz on the test thread: the
//! same shape as the SocketCAN run in the VM, without the kernel.

mod can_common;

use adaptune::plant::can::{CanPlant, MemoryBus};
use adaptune::plant::{Limited, Plant};
use can_common::*;

#[test]
fn a_threaded_bench_runs_the_closed_loop_and_the_watchdog_trips() {
    let settings = lenient_settings(2000);
    let bus = MemoryBus::new(256);
    let thread = threaded_bench(&settings, &bus);
    let mut plant = Limited::new(
        CanPlant::new(Box::new(bus.endpoint("master")), settings),
        limits(),
    );
    plant.configure().unwrap();
    plant.activate().unwrap();
    let report = paced_loop(&mut plant, 1000);
    assert_eq!(report.first_error, None, "{report:?}");
    // Tracking within a few degrees (the 1 kHz sliding loop chatters at ~1°).
    assert!(report.max_abs_e_rad.iter().all(|e| *e < 0.1), "{report:?}");
    let c = plant.inner().counters();
    assert!(c.heartbeats >= 2 * 15, "{c:?}");
    // A drive that stops answering trips the watchdog on the 100th cycle.
    thread
        .bench()
        .lock()
        .unwrap()
        .drive_mut(1)
        .unwrap()
        .faults_mut()
        .drop_tpdo_fraction = 1.0;
    let report = paced_loop(&mut plant, 400);
    let e = report.first_error.clone().unwrap();
    assert!(e.contains("node 2: no TPDO for 100 cycles"), "{e}");
    assert!(report.cycles <= 100, "{report:?}");
    // The quick stop reaches the other drive too (it runs on another thread: wait for it).
    let stopped = wait_until(std::time::Duration::from_secs(20), || {
        let b = thread.bench().lock().unwrap();
        !b.drive(0).unwrap().enabled() && !b.drive(1).unwrap().enabled()
    });
    assert!(stopped);
    thread.stop().unwrap();
}
