//! The CAN arm behind the backend thread in real time: the bus stays alive while the loop
//! is idle (SYNC and the master heartbeat go on, so the drives do not fault on a silent
//! master), Start enables and drives the arm, the e-stop quick-stops both drives, and
//! shutdown disables them.

mod can_common;

use adaptune::backend::{Backend, BackendConfig, Command, Event, RunState, SubscribeOptions};
use adaptune::plant::can::{CanPlant, MemoryBus};
use can_common::*;
use std::time::{Duration, Instant};

fn events_until(backend: &adaptune::backend::BackendHandle<2>, wait: Duration) -> Vec<Event<2>> {
    let end = Instant::now() + wait;
    let mut out = Vec::new();
    while let Some(left) = end.checked_duration_since(Instant::now()) {
        if let Ok(e) = backend.events().recv_timeout(left) {
            out.push(e);
        }
    }
    out
}

#[test]
fn the_backend_keeps_the_bus_alive_when_idle_and_runs_the_arm_over_can() {
    let settings = lenient_settings(300);
    let mut s = scenario();
    s.limits = limits();
    let bus = MemoryBus::new(256);
    let thread = threaded_bench(&settings, &bus);
    let plant = CanPlant::new(Box::new(bus.endpoint("master")), settings);
    let mut backend = Backend::spawn(BackendConfig::new(s.clone()), plant).unwrap();
    let telemetry = backend
        .subscribe(SubscribeOptions {
            name: "t".into(),
            capacity_blocks: 1000,
            lossless: false,
        })
        .unwrap();

    // Idle for well over the drives' heartbeat timeout: nobody may fault.
    let idle = events_until(&backend, Duration::from_millis(1000));
    assert!(
        !idle.iter().any(|e| matches!(e, Event::Fault { .. })),
        "{idle:?}"
    );
    {
        let b = thread.bench().lock().unwrap();
        assert!(
            !b.drive(0).unwrap().enabled() && !b.drive(1).unwrap().enabled(),
            "nothing enabled before Start"
        );
        // SYNC (and with it the master heartbeat) went on at about 1 kHz while idle.
        assert!(b.syncs() > 300, "{} SYNCs in 1 s of idling", b.syncs());
    }

    backend.send(Command::Start).unwrap();
    let running = events_until(&backend, Duration::from_millis(600));
    assert!(
        running.iter().any(|e| matches!(
            e,
            Event::StateChanged {
                to: RunState::Running,
                ..
            }
        )),
        "{running:?}"
    );
    assert!(
        !running.iter().any(|e| matches!(e, Event::Fault { .. })),
        "{running:?}"
    );
    {
        let b = thread.bench().lock().unwrap();
        assert!(
            b.drive(0).unwrap().enabled() && b.drive(1).unwrap().enabled(),
            "both drives enabled by Start"
        );
    }
    let n: usize = telemetry.try_iter().map(|b| b.len).sum();
    assert!(n > 300, "{n} samples in 600 ms at 1 kHz");

    backend.send(Command::EStop).unwrap();
    let stopped = wait_until(Duration::from_millis(500), || {
        let b = thread.bench().lock().unwrap();
        !b.drive(0).unwrap().enabled() && !b.drive(1).unwrap().enabled()
    });
    assert!(stopped, "the e-stop quick-stopped both drives");
    backend.shutdown().unwrap();
    thread.stop().unwrap();
}
