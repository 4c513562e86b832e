//! The backend's real-time pacing. The pacing logic runs on an injected `ManualClock`, so
//! these tests hold on a loaded machine: a consumer that stops reading loses blocks, not
//! pace; shutdown and dropping the handle join a running loop. One smoke test runs the
//! loop on the system clock and checks only that it runs. How well it keeps 1 kHz on this
//! machine, and how long a shutdown takes, are benchmark figures
//! (`cargo run --release --bin adaptune-bench -- loop`), not test assertions.

mod common;

use adaptune::backend::{
    Backend, BackendConfig, BackendHandle, Clock, Command, EndAction, Event, ManualClock, RunState,
    SubscribeOptions, TelemetryBlock,
};
use adaptune::plant::SimPlant;
use common::*;
use crossbeam_channel::Receiver;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

/// How long a test waits for something that normally takes milliseconds.
const PATIENCE: Duration = Duration::from_secs(30);

fn subscribe(
    backend: &BackendHandle<2>,
    name: &str,
    capacity_blocks: usize,
) -> Receiver<TelemetryBlock<2>> {
    backend
        .subscribe(SubscribeOptions {
            name: name.into(),
            capacity_blocks,
            lossless: false,
        })
        .expect("subscribe")
}

/// Every event up to and including the first that `last` accepts.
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

#[test]
fn a_consumer_that_stops_reading_loses_blocks_not_pace_or_memory() {
    let mut s = scenario_1khz();
    s.duration_s = 2.0;
    let clock = Arc::new(ManualClock::default());
    let config = BackendConfig::new(s.clone()).with_clock(clock.clone());
    let mut backend = Backend::spawn(config, SimPlant::from_scenario(&s)).unwrap();
    let stuck = subscribe(&backend, "stuck", 4);
    let live = subscribe(&backend, "live", 1000);
    backend.send(Command::Start).unwrap();
    let events = events_until(&backend, |e| matches!(e, Event::RunComplete { .. }));

    // The live consumer got every sample, in order, and the loop kept its pace: 2000
    // periods are 2 s on the clock, with no deadline missed.
    let blocks: Vec<TelemetryBlock<2>> = live.try_iter().collect();
    let ks: Vec<u64> = blocks
        .iter()
        .flat_map(|b| b.samples().iter().map(|x| x.k))
        .collect();
    assert_eq!(
        ks,
        (0..2000).collect::<Vec<u64>>(),
        "every sample, in order"
    );
    assert_eq!(clock.now(), Duration::from_secs(2), "2000 periods of 1 ms");
    let stats = blocks.last().expect("telemetry").loop_stats;
    assert_eq!(stats.overruns_total, 0, "{stats:?}");
    assert_eq!(
        (stats.period_p50_us, stats.period_max_us),
        (1000.0, 1000.0),
        "{stats:?}"
    );

    // The stuck one holds its 4 blocks (its capacity), the first 40 samples, and no more.
    let held: Vec<TelemetryBlock<2>> = stuck.try_iter().collect();
    assert_eq!(held.len(), 4, "the stuck stream holds exactly its capacity");
    assert_eq!(held[0].samples()[0].k, 0);
    assert!(
        held.iter().all(|b| b.dropped_samples_total == 0),
        "drops are counted from after the full queue"
    );
    // Its drops are reported by name, at the first drop and then once a second of run.
    let drops: Vec<(String, u64)> = events
        .iter()
        .filter_map(|e| match e {
            Event::TelemetryDropped {
                consumer,
                dropped_samples_total,
            } => Some((consumer.clone(), *dropped_samples_total)),
            _ => None,
        })
        .collect();
    assert_eq!(
        drops,
        vec![("stuck".to_string(), 10), ("stuck".to_string(), 1010)],
        "drop reports (consumer, samples dropped so far)"
    );
    backend.shutdown().unwrap();
}

#[test]
fn shutdown_while_running_and_dropping_the_handle_both_join_cleanly() {
    let s = scenario_1khz();
    let running = |clock: &Arc<ManualClock>| {
        BackendConfig::new(s.clone())
            .with_clock(clock.clone())
            .with_end_action(EndAction::Continue)
    };
    let clock = Arc::new(ManualClock::default());
    let mut backend = Backend::spawn(running(&clock), SimPlant::from_scenario(&s)).unwrap();
    let rx = subscribe(&backend, "t", 1000);
    backend.send(Command::Start).unwrap();
    rx.recv_timeout(PATIENCE).expect("the loop runs");
    backend.shutdown().expect("a clean shutdown");
    let events: Vec<Event<2>> = backend.events().try_iter().collect();
    assert!(
        events.iter().any(|e| matches!(
            e,
            Event::StateChanged {
                to: RunState::Running,
                ..
            }
        )),
        "it was running: {events:?}"
    );
    assert!(
        matches!(events.last(), Some(Event::ShutdownAck)),
        "{events:?}"
    );
    assert_eq!(
        backend.send(Command::Start),
        Err(adaptune::backend::BackendError::Gone)
    );

    let probe = ProbePlant::new(&s);
    let dropped = probe.dropped.clone();
    let clock = Arc::new(ManualClock::default());
    let backend = Backend::spawn(running(&clock), probe).unwrap();
    let rx = subscribe(&backend, "t", 1000);
    backend.send(Command::Start).unwrap();
    rx.recv_timeout(PATIENCE).expect("the loop runs");
    drop(backend);
    assert!(
        dropped.load(Ordering::SeqCst),
        "dropping the handle ended the thread and released the plant"
    );
}

#[test]
fn the_loop_runs_in_real_time_on_the_system_clock() {
    // The one test on the real clock: the loop starts, runs and stops. No figure about
    // its timing is asserted (that is the loop benchmark's job).
    let s = scenario_1khz();
    let config = BackendConfig::new(s.clone());
    let mut backend = Backend::spawn(config, SimPlant::from_scenario(&s)).unwrap();
    let rx = subscribe(&backend, "smoke", 1000);
    backend.send(Command::Start).unwrap();
    let mut next_k = 0u64;
    while next_k < 200 {
        let block = rx
            .recv_timeout(PATIENCE)
            .expect("telemetry from the real-time loop");
        for x in block.samples() {
            assert_eq!(x.k, next_k, "consecutive samples");
            assert!((x.t_s - x.k as f64 * 1e-3).abs() < 1e-12, "t = k·dt");
            next_k += 1;
        }
        assert_eq!(block.state, RunState::Running);
    }
    backend.send(Command::Stop).unwrap();
    events_until(&backend, |e| {
        matches!(
            e,
            Event::StateChanged {
                to: RunState::Stopped,
                ..
            }
        )
    });
    backend.shutdown().expect("a clean shutdown");
}
