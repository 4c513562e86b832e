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

/// Ctrl-C (or SIGTERM) on a run over the CAN arm, as `adaptune run` handles it: the run
/// stops at a period boundary and every drive gets a quick stop, then a disable (CiA 402
/// transitions 11 and 12), before the run returns: nothing is left enabled.
#[test]
fn an_interrupted_can_run_stops_at_a_boundary_and_leaves_every_drive_disabled() {
    use adaptune::backend::{BackendConfig, Pacing};
    use adaptune::plant::can::pdo::Cia402State;
    use adaptune::run::Interrupt;
    use adaptune::run::{RunEnd, run_with_config_until};
    let settings = lenient_settings(2000);
    let bus = MemoryBus::new(256);
    let thread = threaded_bench(&settings, &bus);
    let plant = CanPlant::new(Box::new(bus.endpoint("master")), settings);
    let mut config = BackendConfig::new(scenario()).with_pacing(Pacing::RealTime);
    config.overrun_storm_per_s = None; // a shared test machine misses deadlines
    let stop = Interrupt::never();
    let flag = stop.clone();
    let bench = thread.bench().clone();
    let rows_seen = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let rows_in_run = rows_seen.clone();
    let interrupter = std::thread::Builder::new()
        .name("interrupter".into())
        .spawn(move || {
            // Let the drives get enabled and the run write 300 rows first.
            let wait = std::time::Duration::from_secs(20);
            let enabled = wait_until(wait, || {
                let b = bench.lock().unwrap();
                b.drive(0).unwrap().enabled() && b.drive(1).unwrap().enabled()
            });
            let ran = wait_until(wait, || {
                rows_seen.load(std::sync::atomic::Ordering::Relaxed) >= 300
            });
            flag.request();
            enabled && ran
        })
        .expect("spawn");
    let mut rows = 0u64;
    let (outcome, _) = run_with_config_until(config, plant, None, &stop, |_| {
        rows += 1;
        rows_in_run.store(rows, std::sync::atomic::Ordering::Relaxed);
        Ok(())
    })
    .expect("the run ends cleanly");
    let right_after: Vec<_> = {
        let b = thread.bench().lock().unwrap();
        (0..2)
            .map(|j| (b.drive(j).unwrap().state(), b.drive(j).unwrap().enabled()))
            .collect()
    };
    // Disabled as the run returned, before the master's heartbeat stopped.
    assert!(
        right_after
            .iter()
            .all(|&(state, enabled)| state == Cia402State::SwitchOnDisabled && !enabled),
        "quick stop, then disable: {right_after:?}"
    );
    assert!(
        interrupter.join().unwrap(),
        "the drives were enabled by Start and the run went on"
    );
    assert!(
        matches!(&outcome.end, RunEnd::Interrupted { .. }),
        "{:?}",
        outcome.end
    );
    assert!(
        (300..10_000).contains(&rows),
        "stopped early, on whole samples: {rows}"
    );
    thread.stop().unwrap();
}
