//! Benchmarks as a binary (figures go in the README, never into tests):
//! `cargo run --release --bin adaptune-bench -- core`.
//!
//! - `core`: one control step of each law for N = 2 (regressors, filters, W/N, cond(W)),
//!   one RK4 arm step, one whole closed-loop period of the engine (demand, command, clamp,
//!   arm, adapt), and a whole 60 s Table 4 run at 10 kHz, direct and through the backend.
//! - `process [--bin PATH]`: whole `adaptune run` processes, timed from spawn to exit:
//!   Table 3 gradient at 1 kHz and Table 4 novel at 10 kHz (PATH: another build to
//!   compare, e.g. an older one).
//! - `replay [--file PATH]`: reading a recorded session back and replaying its estimator
//!   with another ω1, timed apart (by default a 10-minute 1 kHz recording it makes).
//! - `loop [--seconds S] [--spin-us U] [--busy]`: the real-time loop at 1 kHz on the sim
//!   plant: wake-up error at p50/p99/p99.9/max, the sample count against the wall time,
//!   overruns, the control thread's CPU share, and how long a shutdown of a running loop
//!   takes; `--busy` adds a second process spinning on a core.
//! - `can`: the SYNC rate of a backend idling in real time on the CAN plant; the CAN cycle
//!   latency, SYNC sent → last RPDO sent, over the in-memory bus (controller, CanPlant and
//!   two virtual EPOS drives on the simulated arm), with the drives answering
//!   synchronously and on their own thread; plus the bus-load figure.
//! - `record`: the Rerun recorder: throughput as fast as possible (simulated seconds
//!   recorded per wall second), `.rrd` size per minute at 1 kHz, and the control thread's
//!   loop statistics in real time with the recorder on and off.
//! - `gui`: the whole GUI frame (every panel, egui layout and tessellation, without the
//!   GPU) with 10 minutes of 1 kHz history, in follow mode and zoomed out to all 10
//!   minutes, and the resident memory once that history is stored.
//! - `stability`: one gain at a time swept with the direct engine on the bench preset,
//!   with the discrete-stability figure of each value and whether the run stayed stable
//!   (where the bounds of `control/stability.rs` come from).
//! - `gui-window`: the same in a real window (needs a display, e.g. Xvfb), repainting
//!   continuously, timing frame to frame including the renderer (Mesa llvmpipe here).
//! - `gui-window --soak [--minutes M]`: issue 19 §3's memory soak of the real window (M
//!   minutes, default 20, of the app in real time with a scripted user: Reset, a 1 MB paste
//!   into every gain field, a sweep, a 10-minute recording opened and closed in the replay
//!   view, every minute), resident memory every minute and the verdict against the goal.
//! - `sweep`: a 64-point sweep of the bench preset (60 s at 1 kHz per point) on 1 thread
//!   and on all cores (points/s, scaling), and the whole `adaptune sweep` process.
//! - `tune [--budget N] [--rng-seeds K] [--four-seeds-rng-seeds K] [--jobs N]`: issue 24's
//!   task (10 gains, the bench requirements) by `adaptune tune`'s CMA-ES against the
//!   sweep's Latin hypercube at the same budget: evaluations to the first feasible point,
//!   best feasible objective, wall time; on seed 1 and on seeds 1..4 (worst case).
//! - `identify [--file PATH]`: reading a session and identifying its arm, timed apart, and
//!   the whole `adaptune identify` process (by default a 10-minute 1 kHz session it makes).

#[path = "bench/loop_timing.rs"]
mod loop_timing;

use adaptune::config::load_scenario;
use adaptune::control::{Algorithm, Controller, DemandPoint, Measurement};
use adaptune::engine::sim_engine;
use std::hint::black_box;
use std::time::Instant;

pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The median wall time (s) of `runs` whole `adaptune ARGS` processes (the binary beside
/// this one), output discarded; a failed run is an error.
pub(crate) fn median_process_s<S: AsRef<std::ffi::OsStr>>(
    args: &[S],
    runs: usize,
) -> anyhow::Result<f64> {
    let bin = std::env::current_exe()?.with_file_name("adaptune");
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        let status = std::process::Command::new(&bin)
            .args(args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()?;
        anyhow::ensure!(
            status.success(),
            "adaptune {:?} failed: {status}",
            args[0].as_ref()
        );
        times.push(start.elapsed().as_secs_f64());
    }
    Ok(median(times))
}

/// The median per-item time (ns) of `batches` runs of `items` calls of `f`.
fn per_item_ns(
    batches: usize,
    items: usize,
    mut f: impl FnMut() -> anyhow::Result<()>,
) -> anyhow::Result<f64> {
    let mut per_item = Vec::with_capacity(batches);
    for _ in 0..batches {
        let start = Instant::now();
        for _ in 0..items {
            f()?;
        }
        per_item.push(start.elapsed().as_nanos() as f64 / items as f64);
    }
    Ok(median(per_item))
}

fn bench_core() -> anyhow::Result<()> {
    let scenario = load_scenario("table4")?;
    // Record a realistic trajectory of measurements and demands to replay.
    let (mut engine, _) = sim_engine(&scenario)?;
    let mut inputs: Vec<(Measurement<2>, DemandPoint<2>)> = Vec::with_capacity(10_000);
    for k in 0..10_000u64 {
        let meas = engine.plant().inner().arm().measure();
        inputs.push((meas, engine.demand().at(engine.time_s(k))));
        engine.period()?;
    }
    for algorithm in Algorithm::ALL {
        let (mut ctrl, _) = Controller::new(
            scenario.arm.geometry,
            scenario.gains,
            algorithm,
            scenario.rate_hz,
            scenario.initial.theta_hat_kg,
        )?;
        let mut per_step_ns = Vec::new();
        for _batch in 0..200 {
            ctrl.reset();
            let start = Instant::now();
            for (m, d) in &inputs {
                // The law's two halves, as the engine's period calls them, with the
                // commanded torque as the applied one (nothing clamps here).
                let out = ctrl.command(black_box(m), black_box(d))?;
                ctrl.adapt(&out.tau_nm)?;
                black_box(out);
            }
            per_step_ns.push(start.elapsed().as_nanos() as f64 / inputs.len() as f64);
        }
        println!(
            "control step ({algorithm:>8}, N = 2): median {:.0} ns, best {:.0} ns",
            median(per_step_ns.clone()),
            per_step_ns.iter().copied().fold(f64::INFINITY, f64::min)
        );
    }

    let mut arm = engine.plant().inner().arm().clone();
    let tau = adaptune::model::VecN::<2>::new(5.0, 2.0);
    let mut k = 0u64;
    let rk4_ns = per_item_ns(50, 10_000, || {
        k += 1;
        arm.advance(black_box(&tau), k as f64 * 1e-4, 1e-4)?;
        Ok(())
    })?;
    println!("RK4 arm step (N = 2, 4 dynamics evaluations): median {rk4_ns:.0} ns");

    // One closed-loop period: demand, command, clamp, RK4 arm step, adapt, the sample.
    for (name, rate_hz) in [("table4", 10_000.0), ("table3", 1000.0)] {
        let mut s = load_scenario(name)?;
        s.rate_hz = rate_hz;
        for algorithm in Algorithm::ALL {
            s.algorithm = algorithm;
            let (mut engine, _) = sim_engine(&s)?;
            let ns = per_item_ns(60, 10_000, || {
                black_box(engine.period()?);
                Ok(())
            })?;
            println!(
                "closed-loop period ({name} at {rate_hz} Hz, {algorithm:>8}): median {ns:.0} ns"
            );
        }
    }

    let mut direct = Vec::new();
    let mut backend = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        let out = adaptune::engine::run_direct(&scenario, |s| {
            black_box(s);
            std::ops::ControlFlow::Continue(())
        })?;
        direct.push(start.elapsed().as_secs_f64());
        black_box(out);
        let start = Instant::now();
        let plant = adaptune::plant::SimPlant::from_scenario(&scenario);
        let pacing = adaptune::backend::Pacing::AsFastAsPossible;
        let out = adaptune::run::run_on_plant(&scenario, plant, pacing, None, |_| Ok(()))?;
        backend.push(start.elapsed().as_secs_f64());
        black_box(out);
    }
    println!(
        "whole Table 4 run (60 s at 10 kHz, {} periods, novel): direct engine median {:.3} s, through the backend thread with metrics median {:.3} s",
        scenario.sample_count(),
        median(direct),
        median(backend)
    );
    Ok(())
}

/// Whole `adaptune run` processes, spawn to exit, median of 15.
fn bench_process(args: &[String]) -> anyhow::Result<()> {
    let bin = match args {
        [flag, path] if flag == "--bin" => std::path::PathBuf::from(path),
        [] => std::env::current_exe()?.with_file_name("adaptune"),
        _ => anyhow::bail!("usage: adaptune-bench process [--bin PATH]"),
    };
    let runs: [(&str, &[&str]); 2] = [
        (
            "adaptune run --scenario table3 --algo gradient --rate-hz 1000",
            &[
                "run",
                "--scenario",
                "table3",
                "--algo",
                "gradient",
                "--rate-hz",
                "1000",
            ],
        ),
        (
            "adaptune run --scenario table4 --algo novel (600k periods at 10 kHz)",
            &["run", "--scenario", "table4", "--algo", "novel"],
        ),
    ];
    println!("binary: {}", bin.display());
    for (name, run_args) in runs {
        let mut times = Vec::new();
        for _ in 0..15 {
            let start = Instant::now();
            let status = std::process::Command::new(&bin)
                .args(run_args)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .status()?;
            anyhow::ensure!(status.success(), "{name} failed: {status}");
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
        let best = times.iter().copied().fold(f64::INFINITY, f64::min);
        println!("{name}: median {:.1} ms, best {best:.1} ms", median(times));
    }
    Ok(())
}

#[path = "bench/can_bench.rs"]
mod can_bench;
#[path = "bench/gui_bench.rs"]
mod gui_bench;
#[path = "bench/gui_soak.rs"]
mod gui_soak;
#[path = "bench/identify_bench.rs"]
mod identify_bench;
#[path = "bench/record_bench.rs"]
mod record_bench;
#[path = "bench/replay_bench.rs"]
mod replay_bench;
#[path = "bench/stability.rs"]
mod stability;
#[path = "bench/sweep_bench.rs"]
mod sweep_bench;
#[path = "bench/tune_bench.rs"]
mod tune_bench;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().map(String::as_str).unwrap_or("core");
    match which {
        "core" => bench_core(),
        "loop" => loop_timing::bench_loop(&args[1..]),
        "can" => can_bench::bench(),
        "record" => record_bench::bench_record(),
        "gui" => gui_bench::bench_gui(),
        "gui-window" => match args.get(1).map(String::as_str) {
            Some("--soak") => gui_soak::bench_soak(&args[2..]),
            None => gui_bench::bench_gui_window(),
            Some(other) => anyhow::bail!(
                "unknown gui-window option '{other}'; usage: adaptune-bench gui-window [--soak [--minutes M]]"
            ),
        },
        "process" => bench_process(&args[1..]),
        "sweep" => sweep_bench::bench_sweep(),
        "tune" => tune_bench::bench_tune(&args[1..]),
        "replay" => replay_bench::bench_replay(&args[1..]),
        "stability" => stability::bench_stability(),
        "identify" => identify_bench::bench_identify(&args[1..]),
        other => {
            anyhow::bail!(
                "unknown benchmark '{other}'; the benchmarks are: core, process, replay, loop, can, record, gui, gui-window, sweep, tune, stability, identify"
            )
        }
    }
}
