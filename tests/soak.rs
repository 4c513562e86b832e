//! The 8-simulated-hour soak (issue 14 §4): every algorithm, demand and disturbance at
//! 1 kHz never faults, never goes non-finite and never grows memory (`#[ignore]`d here,
//! run by `.ci/run`: `cargo test --release --test soak -- --ignored`).

mod cli_support;
mod reliability_support;
use reliability_support::TABLE2;

use adaptune::control::Algorithm;
use adaptune::engine::{Outcome, run_direct};
use std::ops::ControlFlow;
use std::time::Instant;

// ---- 4. The soak: 8 simulated hours per algorithm and demand ----

/// The soak's demands: the SR demand, steps, a hold at 20°/24° and at the hanging pose.
const SOAK_DEMANDS: [(&str, &str); 4] = [
    ("sr", "[demand]\ntype = \"sr\""),
    ("steps", "[demand]\ntype = \"steps\""),
    (
        "hold 20°/24°",
        "[demand]\ntype = \"hold\"\nq_deg = [20.0, 24.0]",
    ),
    (
        "hold at q = 0",
        "[demand]\ntype = \"hold\"\nq_deg = [0.0, 0.0]",
    ),
];

#[test]
#[ignore = "8 simulated hours × 24 runs (a few minutes in release on every core); .ci/run runs it"]
fn soak_eight_simulated_hours_never_fault_nor_go_non_finite_nor_grow_memory() {
    use rayon::prelude::*;
    let hours: f64 = std::env::var("ADAPTUNE_SOAK_HOURS")
        .ok()
        .and_then(|h| h.parse().ok())
        .unwrap_or(8.0);
    let mut cases = Vec::new();
    for (name, demand) in SOAK_DEMANDS {
        for algorithm in Algorithm::ALL {
            for disturbance in [false, true] {
                cases.push((name, demand, algorithm, disturbance));
            }
        }
    }
    let rss_before = rss_kb();
    let started = Instant::now();
    let results: Vec<String> = cases
        .par_iter()
        .map(|&(name, demand, algorithm, disturbance)| {
            let text = TABLE2.replace("[demand]\ntype = \"sr\"", demand);
            let mut s = adaptune::config::scenario_from_str(&text, name).expect("scenario");
            s.algorithm = algorithm;
            s.rate_hz = 1000.0;
            s.duration_s = hours * 3600.0;
            s.disturbance.enabled = disturbance;
            let label = format!(
                "{name}, {algorithm}, disturbance {}",
                if disturbance { "on" } else { "off" }
            );
            let mut max_theta = 0.0f64;
            let mut max_e_deg = 0.0f64;
            let mut non_finite = None;
            let mut inf_cond = 0u64;
            let run = run_direct(&s, |sample| {
                let values = sample
                    .q_rad
                    .iter()
                    .chain(sample.qdot_rad_s.iter())
                    .chain(sample.tau_nm.iter())
                    .chain(sample.theta_hat_kg.iter())
                    .chain(sample.big_r.iter())
                    .chain(sample.w_err.iter())
                    .chain(std::iter::once(&sample.lambda_min_w));
                if let Some(v) = values.clone().find(|v| !v.is_finite()) {
                    non_finite = Some((sample.t_s, *v));
                    return ControlFlow::Break(());
                }
                if sample.cond_w.is_nan() {
                    non_finite = Some((sample.t_s, f64::NAN));
                    return ControlFlow::Break(());
                }
                if sample.cond_w.is_infinite() {
                    inf_cond += 1;
                }
                max_theta = max_theta.max(sample.theta_hat_kg.abs().max());
                if sample.t_s > 60.0 {
                    max_e_deg = max_e_deg.max(sample.error_rad().abs().max().to_degrees());
                }
                ControlFlow::Continue(())
            })
            .expect("valid scenario");
            assert!(
                non_finite.is_none(),
                "{label}: non-finite value at {non_finite:?}"
            );
            assert!(
                matches!(run.outcome, Outcome::Complete),
                "{label}: {:?}",
                run.outcome
            );
            format!(
                "{label:<38} max|m̂| {max_theta:6.2} kg, max|e| after 60 s {max_e_deg:6.2}°, cond(W) = ∞ on {inf_cond} samples"
            )
        })
        .collect();
    let wall = started.elapsed().as_secs_f64();
    let rss_after = rss_kb();
    println!(
        "soak: {} runs of {hours} simulated hours at 1 kHz ({:.3e} periods) in {wall:.0} s on {} threads; RSS {rss_before} → {rss_after} kB",
        results.len(),
        results.len() as f64 * hours * 3.6e6,
        rayon::current_num_threads()
    );
    for line in &results {
        println!("  {line}");
    }
    // Memory does not grow with the length of a run: what 24 runs of 8 h leave is what a
    // few threads' stacks and the runs' fixed state take.
    assert!(
        rss_after <= rss_before + 64 * 1024,
        "RSS grew from {rss_before} to {rss_after} kB"
    );
}

/// Resident memory of this process (kB), from /proc.
fn rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}
