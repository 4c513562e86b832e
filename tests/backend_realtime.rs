//! The backend in real time, in a test binary of its own so that no CPU-heavy test runs
//! beside it: pacing at 1 kHz, a consumer that stops reading, and shutdown while running.

mod common;

use adaptune::backend::{Backend, BackendConfig, Command, Event, SubscribeOptions};
use adaptune::plant::SimPlant;
use common::*;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

#[test]
fn a_consumer_that_stops_reading_loses_blocks_not_pace_or_memory() {
    let s = scenario_1khz();
    let config = BackendConfig::new(s.clone());
    let backend = Backend::spawn(config, SimPlant::from_scenario(&s)).unwrap();
    let stuck = backend
        .subscribe(SubscribeOptions {
            name: "stuck".into(),
            capacity_blocks: 4,
            lossless: false,
        })
        .unwrap();
    let live = backend
        .subscribe(SubscribeOptions {
            name: "live".into(),
            capacity_blocks: 1000,
            lossless: false,
        })
        .unwrap();
    backend.send(Command::Start).unwrap();
    let started = Instant::now();
    let mut received = 0usize;
    while started.elapsed() < Duration::from_millis(1500) {
        if let Ok(b) = live.recv_timeout(Duration::from_millis(50)) {
            received += b.len;
        }
    }
    let drop_event = backend.events().try_iter().find_map(|e| match e {
        Event::TelemetryDropped {
            consumer,
            dropped_samples_total,
        } => Some((consumer, dropped_samples_total)),
        _ => None,
    });
    let (consumer, dropped) = drop_event.expect("the drops were reported");
    assert_eq!(consumer, "stuck");
    assert!(dropped > 0);
    assert!(
        stuck.len() <= 4,
        "the stuck stream holds at most its capacity"
    );
    // Paced at 1 kHz for 1.5 s: the live consumer saw roughly 1500 samples.
    assert!(
        (1350..=1600).contains(&received),
        "{received} samples in 1.5 s"
    );
    let last = stuck
        .try_iter()
        .last()
        .expect("the first blocks were delivered");
    assert_eq!(
        last.dropped_samples_total, 0,
        "drops are counted from after the full queue"
    );
}

#[test]
fn real_time_at_1khz_for_2s_keeps_the_sample_count_within_1_percent() {
    let s = scenario_1khz();
    let config = BackendConfig::new(s.clone());
    // A plant whose deadlines matter (as a real arm's): short stalls are caught up. (A
    // simulated arm lets its time slip instead; tests/backend.rs checks both on a clock.)
    let mut backend = Backend::spawn(config, ProbePlant::new(&s)).unwrap();
    let rx = backend
        .subscribe(SubscribeOptions {
            name: "count".into(),
            capacity_blocks: 1000,
            lossless: false,
        })
        .unwrap();
    backend.send(Command::Start).unwrap();
    let started = Instant::now();
    std::thread::sleep(Duration::from_secs(2));
    backend.send(Command::Stop).unwrap();
    let elapsed = started.elapsed().as_secs_f64();
    backend.shutdown().unwrap();
    let n: usize = rx.try_iter().map(|b| b.len).sum();
    let expected = elapsed * 1000.0;
    assert!(
        (n as f64 - expected).abs() <= 0.01 * expected,
        "{n} samples in {elapsed:.3} s (expected {expected:.0} ± 1%)"
    );
}

#[test]
fn shutdown_while_running_and_dropping_the_handle_both_join_cleanly() {
    let s = scenario_1khz();
    let config = BackendConfig::new(s.clone());
    let mut backend = Backend::spawn(config, SimPlant::from_scenario(&s)).unwrap();
    backend.send(Command::Start).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    let t = Instant::now();
    backend.shutdown().expect("a clean shutdown");
    assert!(t.elapsed() < Duration::from_secs(1));
    assert!(
        backend
            .events()
            .try_iter()
            .any(|e| matches!(e, Event::ShutdownAck))
    );

    let probe = ProbePlant::new(&s);
    let dropped = probe.dropped.clone();
    let config = BackendConfig::new(s.clone());
    let backend = Backend::spawn(config, probe).unwrap();
    backend.send(Command::Start).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    let t = Instant::now();
    drop(backend);
    assert!(t.elapsed() < Duration::from_secs(1));
    assert!(
        dropped.load(Ordering::SeqCst),
        "the thread ended and released the plant"
    );
}
