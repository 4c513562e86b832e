//! `adaptune-bench tune`: the tuner against the sweep's Latin hypercube on issue 24's task.
//! From the Table 2 gains of the bench preset (60 s at 1 kHz, ideal arm), over the 10
//! gains γ, kFF, κ, ω1, ω2, Kr1, Kr2, Λ, ε_r, ε_w on the gain table's slider ranges, with
//! the bench requirements (mass E_IAE ≤ 0.49 / 0.082 kg, chattering ≤ 825 / 1715 N·m/s,
//! tracking IAE ≤ 0.01 rad per joint): per rng seed, the evaluations to the first feasible
//! point, the best feasible objective at the budget and the wall time, for CMA-ES and for
//! a Latin hypercube of the same budget; on seed 1 alone and on seeds 1..4, worst case.
//!
//! `adaptune-bench tune [--budget N] [--rng-seeds K] [--four-seeds-rng-seeds K] [--jobs N]`

use crate::median;
use adaptune::config::load_scenario;
use adaptune::sweep::row::Row;
use adaptune::sweep::vary::{Values, Vary};
use adaptune::sweep::{Objective, latin_hypercube};
use adaptune::tune::{
    DEFAULT_SIGMA0, Evaluation, Known, Problem, Requirement, Robust, TuneAxis, TuneOptions, tune,
};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

const BENCH_PRESET: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets/table2.toml");

/// The ten gains of the task, on the gain table's slider ranges and scales.
pub const VARY: [&str; 10] = [
    "gamma=0.1..10000:log",
    "k_ff=0.001..100:log",
    "kappa_s=0.0001..10:log",
    "omega1=0..200",
    "omega2=0..20",
    "kr1=0..100",
    "kr2=0.1..1000:log",
    "lambda=0.01..1000:log",
    "eps_r=0..1",
    "eps_w=0..10",
];

/// The bench engineer's requirements of issue 24.
pub const REQUIRE: [&str; 6] = [
    "iae_m1_kg <= 0.49",
    "iae_m2_kg <= 0.082",
    "chatter1_nm_s <= 825",
    "chatter2_nm_s <= 1715",
    "iae_q1_rad <= 0.01",
    "iae_q2_rad <= 0.01",
];

fn problem(seeds: Vec<u64>) -> anyhow::Result<Problem> {
    Ok(Problem {
        base: load_scenario(BENCH_PRESET)?,
        axes: VARY
            .iter()
            .map(|v| TuneAxis::parse(v))
            .collect::<Result<_, _>>()?,
        requirements: REQUIRE
            .iter()
            .map(|r| Requirement::parse(r))
            .collect::<Result<_, _>>()?,
        objective: Objective::default(),
        seeds,
        robust: Robust::Worst,
        uncertain: Vec::new(),
        samples: vec![Vec::new()],
    })
}

/// One method's figures on one rng seed.
struct Trial {
    first_feasible: Option<usize>,
    best_feasible: Option<f64>,
    wall_s: f64,
}

fn cmaes_trial(p: &Problem, budget: usize, jobs: usize, seed: u64) -> anyhow::Result<Trial> {
    let start = p
        .axes
        .iter()
        .map(|a| p.base.gains.get(a.targets[0]).unwrap_or(f64::NAN))
        .collect();
    let options = TuneOptions {
        budget,
        jobs,
        rng_seed: seed,
        population: None,
        sigma0: DEFAULT_SIGMA0,
        start,
        nice: None,
        idle: false,
    };
    let t = Instant::now();
    let out = tune(
        p,
        &options,
        &Known::new(),
        &AtomicBool::new(false),
        &mut |_, _| {},
    )
    .map_err(anyhow::Error::msg)?;
    Ok(Trial {
        first_feasible: out.first_feasible,
        best_feasible: out.best().filter(|b| b.feasible()).map(|b| b.objective),
        wall_s: t.elapsed().as_secs_f64(),
    })
}

fn lhs_trial(p: &Problem, budget: usize, jobs: usize, seed: u64) -> anyhow::Result<Trial> {
    use rayon::prelude::*;
    let axes: Vec<Vary> = p
        .axes
        .iter()
        .map(|a| Vary {
            name: a.name.clone(),
            targets: a.targets.clone(),
            values: Values::Range {
                lo: a.lo,
                hi: a.hi,
                count: None,
                log: a.log,
            },
        })
        .collect();
    let points = latin_hypercube(&axes, budget, seed);
    let labels = p.run_labels();
    let never = AtomicBool::new(false);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let t = Instant::now();
    let evals: Vec<Evaluation> = pool.install(|| {
        points
            .par_iter()
            .enumerate()
            .with_max_len(1)
            .map(|(i, v)| {
                let rows: Vec<Row> = labels
                    .iter()
                    .filter_map(|&l| p.run_one(v, l, &never))
                    .collect();
                p.evaluate(i, 1, v.clone(), &rows)
            })
            .collect()
    });
    let wall_s = t.elapsed().as_secs_f64();
    let feasible = evals.iter().filter(|e| e.feasible());
    Ok(Trial {
        first_feasible: evals.iter().position(|e| e.feasible()).map(|i| i + 1),
        best_feasible: feasible.map(|e| e.objective).reduce(f64::min),
        wall_s,
    })
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("none".into(), |x| format!("{x:.digits$}"))
}

/// The median of the found values, counting a trial that found none as worse than any
/// (so the median is "none" when half or more found none).
fn median_opt(xs: &[Option<f64>]) -> Option<f64> {
    let mut v: Vec<f64> = xs.iter().map(|x| x.unwrap_or(f64::INFINITY)).collect();
    v.sort_by(f64::total_cmp);
    let m = v[v.len() / 2];
    m.is_finite().then_some(m)
}

fn report(label: &str, trials: &[Trial], budget: usize) {
    let firsts: Vec<Option<f64>> = trials
        .iter()
        .map(|t| t.first_feasible.map(|k| k as f64))
        .collect();
    let bests: Vec<Option<f64>> = trials.iter().map(|t| t.best_feasible).collect();
    let walls: Vec<f64> = trials.iter().map(|t| t.wall_s).collect();
    let found = trials.iter().filter(|t| t.first_feasible.is_some()).count();
    println!(
        "  {label:<16} first feasible: median {} evaluations (per seed {}); feasible found on {found}/{} seeds; best feasible objective: median {} (per seed {}); wall: median {:.1} s",
        opt(median_opt(&firsts), 0),
        firsts
            .iter()
            .map(|x| opt(*x, 0))
            .collect::<Vec<_>>()
            .join(", "),
        trials.len(),
        opt(median_opt(&bests), 4),
        bests
            .iter()
            .map(|x| opt(*x, 4))
            .collect::<Vec<_>>()
            .join(", "),
        median(walls),
    );
    let _ = budget;
}

fn arg(args: &[String], flag: &str, default: usize) -> anyhow::Result<usize> {
    match args.iter().position(|a| a == flag) {
        None => Ok(default),
        Some(i) => Ok(args
            .get(i + 1)
            .ok_or_else(|| anyhow::anyhow!("{flag} needs a number"))?
            .parse()?),
    }
}

pub fn bench_tune(args: &[String]) -> anyhow::Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let budget = arg(args, "--budget", 600)?;
    let k = arg(args, "--rng-seeds", 5)?;
    let k4 = arg(args, "--four-seeds-rng-seeds", k)?;
    let jobs = arg(args, "--jobs", cores)?;
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "tune benchmark: bench preset (60 s at 1 kHz, ideal arm), 10 gains, 6 requirements, budget {budget} evaluations, {jobs} threads on {cores} cores; load average before: {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    for (seeds, trials, label) in [
        (vec![1], k, "seed 1"),
        (vec![1, 2, 3, 4], k4, "seeds 1..4, worst"),
    ] {
        if trials == 0 {
            continue;
        }
        let p = problem(seeds)?;
        println!("{label}, rng seeds 1..={trials}:");
        let mut es = Vec::new();
        let mut lhs = Vec::new();
        for s in 1..=trials as u64 {
            es.push(cmaes_trial(&p, budget, jobs, s)?);
            lhs.push(lhs_trial(&p, budget, jobs, s)?);
        }
        report("CMA-ES (tune)", &es, budget);
        report("Latin hypercube", &lhs, budget);
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average after: {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    Ok(())
}
