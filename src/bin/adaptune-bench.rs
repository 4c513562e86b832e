//! Benchmarks as a binary (figures go in the README, never into tests):
//! `cargo run --release --bin adaptune-bench -- core`.
//!
//! - `core`: one control step of the novel law for N = 2 (regressors, filters, W/N,
//!   cond(W)), one RK4 arm step, and a whole 60 s Table 4 run at 10 kHz.

use adaptune::config::load_scenario;
use adaptune::control::{Algorithm, Controller, DemandPoint, Measurement};
use adaptune::sim::Simulation;
use std::hint::black_box;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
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

fn main() -> anyhow::Result<()> {
    let which = std::env::args().nth(1).unwrap_or_else(|| "core".into());
    match which.as_str() {
        "core" => bench_core(),
        other => anyhow::bail!("unknown benchmark '{other}'; the benchmarks are: core"),
    }
}
