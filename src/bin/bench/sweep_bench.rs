//! `adaptune-bench sweep`: points per second of a sweep of the bench preset (60 s at
//! 1 kHz per point) on 1 thread and on all cores, the scaling between them, and a whole
//! 64-point `adaptune sweep` process from spawn to exit; and the real-time control loop's
//! statistics at 1 kHz with and without the GUI's sweep job (nice 19, all cores) beside it.

use crate::median;
use crate::record_bench::real_time_stats;
use adaptune::backend::{LoopStats, ThreadTuning};
use adaptune::config::load_scenario;
use adaptune::gui::sweep_job::{BACKGROUND, SweepJob};
use adaptune::sweep::{RunOptions, SweepPlan, Vary, grid, run_sweep};
use std::sync::atomic::AtomicBool;

const BENCH_PRESET: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets/table2.toml");

/// The ω1 × Kr1 plan, `n` × `n` points, on the bench preset.
fn plan(n: usize) -> anyhow::Result<SweepPlan> {
    let base = load_scenario(BENCH_PRESET)?;
    let axes = vec![
        Vary::parse(&format!("omega1=1..80:{n}:log"))?,
        Vary::parse(&format!("kr1=1..20:{n}"))?,
    ];
    let points = grid(&axes)?;
    Ok(SweepPlan {
        seeds: vec![base.seed],
        base,
        axes,
        points,
    })
}

pub fn bench_sweep() -> anyhow::Result<()> {
    let plan = plan(8)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "sweep of the bench preset: {} points, 60 s at 1 kHz each ({} periods per point), {cores} cores",
        plan.points.len(),
        plan.base.sample_count()
    );
    let never = AtomicBool::new(false);
    let mut medians = Vec::new();
    for jobs in [1, cores] {
        let mut times = Vec::new();
        for _ in 0..5 {
            let run = run_sweep(
                &plan,
                RunOptions {
                    jobs: Some(jobs),
                    nice: None,
                    idle: false,
                },
                &never,
                &|_| {},
            )
            .map_err(anyhow::Error::msg)?;
            anyhow::ensure!(run.rows.len() == plan.points.len(), "every point ran");
            times.push(run.elapsed_s);
        }
        let best = times.iter().copied().fold(f64::INFINITY, f64::min);
        let m = median(times);
        println!(
            "{jobs} thread(s): 64 points in median {m:.3} s (best {best:.3} s): {:.1} points/s",
            plan.points.len() as f64 / m
        );
        medians.push(m);
    }
    println!(
        "scaling 1 → {cores} threads: {:.2}×",
        medians[0] / medians[1]
    );
    let whole_s = super::median_process_s(
        &[
            "sweep",
            "--scenario",
            BENCH_PRESET,
            "--vary",
            "omega1=1..80:8:log",
            "--vary",
            "kr1=1..20:8",
        ],
        5,
    )?;
    println!(
        "whole `adaptune sweep` process, 64 points + the baseline run, all cores: median {whole_s:.3} s"
    );
    loop_during_sweep()
}

/// The real-time loop at 1 kHz for 12 s alone, then with a sweep job on all cores (a
/// 900-point plan it cannot finish) beside it, at nice 19 alone and as the window runs it
/// (nice 19 in the idle class), twice each.
fn loop_during_sweep() -> anyhow::Result<()> {
    let seconds = 12.0;
    let nice_only = RunOptions {
        idle: false,
        ..BACKGROUND
    };
    let one_worker = RunOptions {
        jobs: Some(1),
        ..BACKGROUND
    };
    let normal = ThreadTuning::default();
    let fifo = ThreadTuning {
        fifo_priority: Some(50),
        ..normal
    };
    let settings: [(&str, Option<RunOptions>, ThreadTuning); 6] = [
        ("no sweep", None, normal),
        ("sweep at nice 19", Some(nice_only), normal),
        (
            "sweep as the GUI runs it (nice 19, SCHED_IDLE)",
            Some(BACKGROUND),
            normal,
        ),
        ("the same on 1 worker", Some(one_worker), normal),
        ("no sweep, control thread SCHED_FIFO 50", None, fifo),
        (
            "GUI sweep, control thread SCHED_FIFO 50",
            Some(BACKGROUND),
            fifo,
        ),
    ];
    for round in 1..=2 {
        for (label, options, tuning) in settings {
            let job = match options {
                Some(o) => Some(SweepJob::start(plan(30)?, o, None).map_err(anyhow::Error::msg)?),
                None => None,
            };
            let f = real_time_stats(seconds, None, tuning)?;
            let swept = job.as_ref().map(|j| (j.progress(), j.elapsed_s()));
            drop(job); // cancels the pool and joins it
            let col = |g: fn(&LoopStats) -> f64| f.windows.iter().map(g).collect::<Vec<f64>>();
            let worst = |v: Vec<f64>| v.into_iter().fold(0.0, f64::max);
            println!(
                "real time 1 kHz, round {round}, {label}: {} one-second windows: rate median \
                 {:.1} Hz, period p50 median {:.0} µs, p99 median {:.0} / worst {:.0} µs, max \
                 worst {:.0} µs, step p99 median {:.0} µs, overruns {}{}",
                f.windows.len(),
                median(col(|w| w.rate_hz)),
                median(col(|w| w.period_p50_us)),
                median(col(|w| w.period_p99_us)),
                worst(col(|w| w.period_p99_us)),
                worst(col(|w| w.period_max_us)),
                median(col(|w| w.step_p99_us)),
                f.overruns_total,
                swept
                    .map(|(n, s)| format!(
                        "; the sweep ran {n} points in {s:.1} s ({:.1} points/s)",
                        n as f64 / s
                    ))
                    .unwrap_or_default()
            );
        }
    }
    Ok(())
}
