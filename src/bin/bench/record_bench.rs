//! The recorder benchmark: throughput as fast as possible, .rrd size per minute, and the
//! control thread's loop statistics in real time with the recorder on and off.

use adaptune::backend::{Backend, BackendConfig, Command, LoopStats, SubscribeOptions};
use adaptune::config::load_scenario;
use adaptune::plant::{Plant, SimPlant};
use adaptune::record::{RecordOptions, RecorderHandle, SessionInfo};
use std::time::Instant;

use super::median;

/// One as-fast-as-possible run, optionally recorded to `path`: (wall s, file bytes).
fn timed_run(
    scenario: &adaptune::scenario::Scenario<2>,
    path: Option<&std::path::Path>,
) -> anyhow::Result<(f64, u64)> {
    let options = path.map(RecordOptions::to_file);
    let start = Instant::now();
    let (_, recording) = adaptune::run::run_scenario_recorded(scenario, options, |_| Ok(()))?;
    let wall = start.elapsed().as_secs_f64();
    let bytes = match recording {
        Some(r) => r?.file_bytes,
        None => 0,
    };
    Ok((wall, bytes))
}

/// Per-second loop statistics of a real-time run, first (partial) window left out.
pub(crate) struct RealTimeFigures {
    pub(crate) windows: Vec<LoopStats>,
    pub(crate) overruns_total: u64,
    recorded: u64,
    dropped: u64,
}

/// Real time at 1 kHz for `seconds`, optionally recorded.
pub(crate) fn real_time_stats(
    seconds: f64,
    path: Option<&std::path::Path>,
    tuning: adaptune::backend::ThreadTuning,
) -> anyhow::Result<RealTimeFigures> {
    let mut scenario = load_scenario("table4")?;
    scenario.rate_hz = 1000.0;
    scenario.duration_s = seconds + 10.0;
    let mut config = BackendConfig::new(scenario.clone());
    config.thread_tuning = tuning;
    let plant = SimPlant::from_scenario(&scenario);
    let plant_text = plant.describe();
    let mut backend = Backend::spawn(config, plant)?;
    let stats_rx = backend.subscribe(SubscribeOptions {
        name: "bench".into(),
        capacity_blocks: 100_000,
        lossless: false,
    })?;
    let mut recorder = match path {
        Some(p) => Some(RecorderHandle::attach(
            &backend,
            scenario.arm.geometry,
            SessionInfo::from_scenario(&scenario, &plant_text),
            RecordOptions::to_file(p),
        )?),
        None => None,
    };
    backend.send(Command::Start)?;
    std::thread::sleep(std::time::Duration::from_secs_f64(seconds));
    backend.send(Command::Stop)?;
    backend.shutdown()?;
    let mut windows: Vec<LoopStats> = Vec::new();
    let mut overruns_total = 0;
    for block in stats_rx.try_iter() {
        let s = block.loop_stats;
        overruns_total = s.overruns_total;
        let first_t = block.samples().first().map_or(0.0, |x| x.t_s);
        if first_t < 2.0 || s.rate_hz == 0.0 {
            continue;
        }
        let same = |w: &LoopStats| {
            w.period_p99_us == s.period_p99_us
                && w.period_max_us == s.period_max_us
                && w.rate_hz == s.rate_hz
        };
        if !windows.last().is_some_and(same) {
            windows.push(s);
        }
    }
    let (mut dropped, mut recorded) = (0, 0);
    if let Some(r) = recorder.as_mut() {
        let summary = r.stop()?;
        dropped = summary.samples_dropped;
        recorded = summary.samples_written;
    }
    Ok(RealTimeFigures {
        windows,
        overruns_total,
        recorded,
        dropped,
    })
}

pub fn bench_record() -> anyhow::Result<()> {
    let dir = std::env::temp_dir().join(format!("adaptune-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let file = dir.join("bench.rrd");
    for rate_hz in [1000.0, 10_000.0] {
        let mut scenario = load_scenario("table4")?;
        scenario.rate_hz = rate_hz;
        scenario.duration_s = 60.0;
        let mut plain = Vec::new();
        let mut recorded = Vec::new();
        let mut bytes = 0;
        for _ in 0..3 {
            plain.push(timed_run(&scenario, None)?.0);
            let (wall, b) = timed_run(&scenario, Some(&file))?;
            recorded.push(wall);
            bytes = b;
        }
        let (plain, recorded) = (median(plain), median(recorded));
        println!(
            "as fast as possible, 60 s at {rate_hz} Hz: {plain:.3} s without recording, \
             {recorded:.3} s recorded = {:.0} simulated s per wall s ({:.0} samples/s); \
             .rrd {:.1} MB per minute of session",
            60.0 / recorded,
            60.0 * rate_hz / recorded,
            bytes as f64 / 1e6
        );
    }
    // Chunk size decides the file size: real time sends a batch at every 150 ms flush
    // (file only; 40 ms with a viewer), which at 1 kHz is 150 or 40 rows a chunk; as fast
    // as possible sends 1024-row chunks.
    let mut scenario = load_scenario("table4")?;
    scenario.rate_hz = 1000.0;
    scenario.duration_s = 60.0;
    let mut sizes = Vec::new();
    for rows in [40usize, 150, 1024, 8192] {
        let options = RecordOptions {
            max_batch_samples: rows,
            ..RecordOptions::to_file(&file)
        };
        let (_, recording) =
            adaptune::run::run_scenario_recorded(&scenario, Some(options), |_| Ok(()))?;
        let bytes = recording.map_or(Ok(0), |r| r.map(|s| s.file_bytes))?;
        sizes.push(format!(
            "{rows} rows: {:.1} MB ({:.0} B a sample)",
            bytes as f64 / 1e6,
            bytes as f64 / 60_000.0
        ));
    }
    println!(
        ".rrd per minute at 1 kHz by rows per chunk: {}",
        sizes.join(", ")
    );
    let seconds = 12.0;
    for round in 1..=2 {
        for (label, path) in [
            ("recorder off", None),
            ("recorder on ", Some(file.as_path())),
        ] {
            let f = real_time_stats(seconds, path, Default::default())?;
            let col = |g: fn(&LoopStats) -> f64| f.windows.iter().map(g).collect::<Vec<f64>>();
            let worst = |v: Vec<f64>| v.into_iter().fold(0.0, f64::max);
            println!(
                "real time 1 kHz, round {round}, {label}: {} one-second windows: rate median \
                 {:.1} Hz, period p50 median {:.0} µs, p99 median {:.0} / worst {:.0} µs, \
                 max worst {:.0} µs, step p99 median {:.0} µs, overruns {}{}",
                f.windows.len(),
                median(col(|w| w.rate_hz)),
                median(col(|w| w.period_p50_us)),
                median(col(|w| w.period_p99_us)),
                worst(col(|w| w.period_p99_us)),
                worst(col(|w| w.period_max_us)),
                median(col(|w| w.step_p99_us)),
                f.overruns_total,
                if path.is_some() {
                    format!("; {} samples recorded, {} dropped", f.recorded, f.dropped)
                } else {
                    String::new()
                }
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
