//! Benchmarks as a binary (figures go in the README, never into tests):
//! `cargo run --release --bin adaptune-bench -- core`.
//!
//! - `core`: one control step of the novel law for N = 2 (regressors, filters, W/N,
//!   cond(W)), one RK4 arm step, and a whole 60 s Table 4 run at 10 kHz.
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
//! - `gui-window`: the same in a real window (needs a display, e.g. Xvfb), repainting
//!   continuously, timing frame to frame including the renderer (Mesa llvmpipe here).

#[path = "bench/loop_timing.rs"]
mod loop_timing;

use adaptune::config::load_scenario;
use adaptune::control::{Algorithm, Controller, DemandPoint, Measurement};
use adaptune::sim::Simulation;
use std::hint::black_box;
use std::time::Instant;

pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench_core() -> anyhow::Result<()> {
    let scenario = load_scenario("table4")?;
    // Record a realistic trajectory of measurements and demands to replay.
    let (mut sim, _) = Simulation::new(&scenario)?;
    let mut inputs: Vec<(Measurement<2>, DemandPoint<2>)> = Vec::with_capacity(10_000);
    for k in 0..10_000u64 {
        let t = k as f64 * scenario.dt_secs();
        inputs.push((sim.arm.measure(), sim.demand.at(t)));
        sim.step()?;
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
                black_box(ctrl.step(black_box(m), black_box(d))?);
            }
            per_step_ns.push(start.elapsed().as_nanos() as f64 / inputs.len() as f64);
        }
        println!(
            "control step ({algorithm:>8}, N = 2): median {:.0} ns, best {:.0} ns",
            median(per_step_ns.clone()),
            per_step_ns.iter().copied().fold(f64::INFINITY, f64::min)
        );
    }

    let mut plant_ns = Vec::new();
    for _batch in 0..50 {
        let mut arm = sim.arm.clone();
        let tau = adaptune::model::VecN::<2>::new(5.0, 2.0);
        let start = Instant::now();
        for k in 0..10_000u64 {
            arm.advance(black_box(&tau), k as f64 * 1e-4, 1e-4)?;
        }
        plant_ns.push(start.elapsed().as_nanos() as f64 / 10_000.0);
    }
    println!(
        "RK4 arm step (N = 2, 4 dynamics evaluations): median {:.0} ns",
        median(plant_ns)
    );

    let mut runs = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        let out = adaptune::cli::run_scenario(&scenario, |_| Ok(()))?;
        runs.push(start.elapsed().as_secs_f64());
        black_box(out);
    }
    println!(
        "whole Table 4 run (60 s at 10 kHz, {} steps, novel, with metrics): median {:.3} s",
        scenario.sample_count(),
        median(runs)
    );
    Ok(())
}

#[path = "bench/can_bench.rs"]
mod can_bench;
#[path = "bench/gui_bench.rs"]
mod gui_bench;
#[path = "bench/record_bench.rs"]
mod record_bench;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().map(String::as_str).unwrap_or("core");
    match which {
        "core" => bench_core(),
        "loop" => loop_timing::bench_loop(&args[1..]),
        "can" => can_bench::bench(),
        "record" => record_bench::bench_record(),
        "gui" => gui_bench::bench_gui(),
        "gui-window" => gui_bench::bench_gui_window(),
        other => {
            anyhow::bail!(
                "unknown benchmark '{other}'; the benchmarks are: core, loop, can, record, gui, gui-window"
            )
        }
    }
}
