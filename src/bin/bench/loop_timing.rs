//! The real-time loop benchmark: period error, overruns and CPU share at 1 kHz.

use adaptune::backend::{Backend, BackendConfig, Clock, Command, EndAction, Event, SystemClock};
use adaptune::plant::SimPlant;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The system clock, recording how late each wake-up was (µs).
struct RecordingClock {
    inner: SystemClock,
    late_us: Mutex<Vec<f64>>,
}

impl Clock for RecordingClock {
    fn now(&self) -> Duration {
        self.inner.now()
    }
    fn sleep_until(&self, deadline: Duration) {
        self.inner.sleep_until(deadline);
        let late = self.inner.now().saturating_sub(deadline);
        if let Ok(mut v) = self.late_us.lock() {
            v.push(late.as_secs_f64() * 1e6);
        }
    }
}

fn thread_cpu_ticks(name: &str) -> Option<u64> {
    for entry in std::fs::read_dir("/proc/self/task").ok()?.flatten() {
        let comm = std::fs::read_to_string(entry.path().join("comm")).unwrap_or_default();
        if comm.trim() == name {
            let stat = std::fs::read_to_string(entry.path().join("stat")).ok()?;
            let after = stat.rsplit_once(')')?.1;
            let fields: Vec<&str> = after.split_whitespace().collect();
            let utime: u64 = fields.get(11)?.parse().ok()?;
            let stime: u64 = fields.get(12)?.parse().ok()?;
            return Some(utime + stime);
        }
    }
    None
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

pub fn bench_loop(args: &[String]) -> anyhow::Result<()> {
    let mut seconds = 30.0;
    let mut spin_us = 50u64;
    let mut busy = false;
    let mut tuning = adaptune::backend::ThreadTuning::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--seconds" => seconds = it.next().map_or(Ok(30.0), |v| v.parse())?,
            "--spin-us" => spin_us = it.next().map_or(Ok(50), |v| v.parse())?,
            "--busy" => busy = true,
            "--fifo" => tuning.fifo_priority = Some(50),
            "--default-slack" => tuning.timer_slack_ns = None,
            other => anyhow::bail!(
                "unknown option {other}; use --seconds S, --spin-us U, --busy, --fifo, --default-slack"
            ),
        }
    }
    let mut burner = if busy {
        Some(
            std::process::Command::new("sh")
                .args(["-c", "while :; do :; done"])
                .spawn()?,
        )
    } else {
        None
    };
    let mut scenario = adaptune::config::load_scenario("table4")?;
    scenario.rate_hz = 1000.0;
    let clock = Arc::new(RecordingClock {
        inner: SystemClock::new(Duration::from_micros(spin_us)),
        late_us: Mutex::new(Vec::with_capacity((seconds * 1100.0) as usize)),
    });
    let mut config = BackendConfig::new(scenario.clone())
        .with_end_action(EndAction::Continue)
        .with_clock(clock.clone());
    config.thread_tuning = tuning;
    let mut backend = Backend::spawn(config, SimPlant::from_scenario(&scenario))?;
    let telemetry = backend.subscribe(adaptune::backend::SubscribeOptions {
        name: "bench".into(),
        capacity_blocks: 4096,
        lossless: false,
    })?;
    backend.send(Command::Start)?;
    std::thread::sleep(Duration::from_millis(200));
    while telemetry.try_recv().is_ok() {}
    let ticks0 = thread_cpu_ticks(adaptune::backend::CONTROL_THREAD_NAME).unwrap_or(0);
    let t0 = Instant::now();
    if let Ok(mut v) = clock.late_us.lock() {
        v.clear();
    }
    let mut samples = 0usize;
    let mut last_stats = Default::default();
    while t0.elapsed().as_secs_f64() < seconds {
        if let Ok(b) = telemetry.recv_timeout(Duration::from_millis(100)) {
            samples += b.len;
            last_stats = b.loop_stats;
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let ticks1 = thread_cpu_ticks(adaptune::backend::CONTROL_THREAD_NAME).unwrap_or(0);
    backend.send(Command::Stop)?;
    let faults: Vec<String> = backend
        .events()
        .try_iter()
        .filter_map(|e| match e {
            Event::Fault { cause, .. } => Some(cause.to_string()),
            Event::Refused { command, reason } => Some(format!("{command}: {reason}")),
            _ => None,
        })
        .collect();
    backend.shutdown()?;
    if let Some(b) = burner.as_mut() {
        let _ = b.kill();
        let _ = b.wait();
    }
    let mut late = clock.late_us.lock().map(|v| v.clone()).unwrap_or_default();
    late.sort_by(f64::total_cmp);
    let ticks_per_s = 100.0; // USER_HZ on Linux
    let cpu_share = (ticks1.saturating_sub(ticks0)) as f64 / ticks_per_s / wall;
    println!(
        "real-time loop at 1 kHz for {wall:.1} s ({}; spin {spin_us} µs; {tuning:?}):",
        if busy {
            "a second process spinning"
        } else {
            "machine idle"
        }
    );
    println!(
        "  wake-up error: p50 {:.1} µs, p99 {:.1} µs, p99.9 {:.1} µs, max {:.1} µs ({} periods)",
        percentile(&late, 0.5),
        percentile(&late, 0.99),
        percentile(&late, 0.999),
        late.last().copied().unwrap_or(f64::NAN),
        late.len()
    );
    println!(
        "  samples {samples} (expected {:.0}), overruns {}, loop's own p99 period {:.0} µs, max {:.0} µs, step p99 {:.0} µs",
        wall * 1000.0,
        last_stats.overruns_total,
        last_stats.period_p99_us,
        last_stats.period_max_us,
        last_stats.step_p99_us
    );
    println!(
        "  control thread CPU share: {:.1}% of one core",
        cpu_share * 100.0
    );
    if !faults.is_empty() {
        println!("  faults and refusals: {}", faults.join("; "));
    }
    println!(
        "  shutdown while running (Shutdown sent -> thread joined), 5 runs: {}",
        shutdown_times_ms(&scenario)?
            .iter()
            .map(|ms| format!("{ms:.2} ms"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// How long `shutdown` takes on a loop running in real time (tests/backend_realtime.rs
/// checks that it joins; the time is this figure).
fn shutdown_times_ms(scenario: &adaptune::scenario::Scenario<2>) -> anyhow::Result<Vec<f64>> {
    let mut times = Vec::new();
    for _ in 0..5 {
        let config = BackendConfig::new(scenario.clone()).with_end_action(EndAction::Continue);
        let mut backend = Backend::spawn(config, SimPlant::from_scenario(scenario))?;
        backend.send(Command::Start)?;
        std::thread::sleep(Duration::from_millis(100));
        let t0 = Instant::now();
        backend.shutdown()?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    Ok(times)
}
