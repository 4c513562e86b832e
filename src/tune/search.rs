//! The tune's loop: evaluate the start point, then generation by generation ask CMA-ES
//! for candidates in the unit cube, run them (every seed and plant sample) on a pool of
//! worker threads, rank them by Deb's rules and tell the strategy the order, until the
//! budget of evaluations is spent or a stop is asked for. Results are collected in
//! candidate order and every random draw happens on the calling thread, so the same
//! `rng_seed` gives the same evaluations whatever the number of threads. A resumed tune
//! replays its history: a candidate already in it is read back instead of run.

use super::cmaes::{Cmaes, default_population};
use super::evaluate::{Evaluation, Problem, RunLabel};
use crate::sweep::row::{Row, Status};
use crate::sweep::run::{idle_this_thread, nice_this_thread};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How a tune searches and runs.
#[derive(Debug, Clone)]
pub struct TuneOptions {
    /// The most evaluations (candidates, each on every seed and sample), the start
    /// point's included.
    pub budget: usize,
    /// Worker threads.
    pub jobs: usize,
    pub rng_seed: u64,
    /// Candidates per generation (default 4 + ⌊3 ln n⌋).
    pub population: Option<usize>,
    /// The initial step size in the unit cube.
    pub sigma0: f64,
    /// The start's gain values, one per axis (clamped into the ranges).
    pub start: Vec<f64>,
    pub nice: Option<i32>,
    pub idle: bool,
}

/// The default initial step in the unit cube: a third of each range.
pub const DEFAULT_SIGMA0: f64 = 0.3;

/// What a tune did.
#[derive(Debug, Clone)]
pub struct TuneOutcome {
    /// Every evaluation, in order.
    pub evaluations: Vec<Evaluation>,
    /// The best by Deb's rules (feasible if any is).
    pub best: Option<usize>,
    /// The first feasible evaluation's number, counted from 1.
    pub first_feasible: Option<usize>,
    /// Whether a stop cut the tune short.
    pub stopped: bool,
    /// Said about the start (clamped into a range, or faulted and replaced by the centre).
    pub notes: Vec<String>,
    /// Evaluations read back from `--resume` rather than run.
    pub replayed: usize,
    pub elapsed_s: f64,
    pub threads: usize,
}

impl TuneOutcome {
    pub fn best(&self) -> Option<&Evaluation> {
        self.best.map(|i| &self.evaluations[i])
    }
}

/// The evaluations a history holds, by the bits of their gain values.
pub type Known = HashMap<Vec<u64>, Evaluation>;

/// The key of a candidate in [`Known`].
pub fn key(values: &[f64]) -> Vec<u64> {
    values.iter().map(|x| x.to_bits()).collect()
}

/// The population a tune of `problem` uses with `options`.
pub fn population(problem: &Problem, options: &TuneOptions) -> usize {
    options
        .population
        .unwrap_or_else(|| default_population(problem.axes.len()))
}

/// Runs the tune. `on_generation` sees the evaluations so far after each generation
/// (the start point is generation 0), e.g. to write the history and the progress line.
pub fn tune(
    problem: &Problem,
    options: &TuneOptions,
    known: &Known,
    cancel: &AtomicBool,
    on_generation: &mut dyn FnMut(&[Evaluation], Option<&Evaluation>),
) -> Result<TuneOutcome, String> {
    let started = Instant::now();
    let lambda = population(problem, options);
    let (nice, idle) = (options.nice, options.idle);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .thread_name(|i| format!("adaptune-tune-{i}"))
        .start_handler(move |_| {
            if let Some(n) = nice {
                nice_this_thread(n);
            }
            if idle {
                idle_this_thread();
            }
        })
        .build()
        .map_err(|e| format!("cannot start the tune's threads: {e}"))?;
    let mut out = TuneOutcome {
        evaluations: Vec::new(),
        best: None,
        first_feasible: None,
        stopped: false,
        notes: Vec::new(),
        replayed: 0,
        elapsed_s: 0.0,
        threads: pool.current_num_threads(),
    };
    let start_u: Vec<f64> = problem
        .axes
        .iter()
        .zip(&options.start)
        .map(|(a, &v)| {
            let u = a.unit_of(v);
            if !(a.lo..=a.hi).contains(&v) {
                out.notes.push(format!(
                    "the start's {} = {v} is outside --vary {}; starting from {}",
                    a.name,
                    a.text(),
                    a.value_at(u)
                ));
            }
            u
        })
        .collect();
    let to_values = |u: &[f64]| -> Vec<f64> {
        problem
            .axes
            .iter()
            .zip(u)
            .map(|(a, &x)| a.value_at(x))
            .collect()
    };
    let labels = problem.run_labels();
    // Evaluates candidates (unit-cube points) as the next evaluations; `None` if a stop
    // left one of them unfinished (the finished ones are kept).
    let run_batch = |out: &mut TuneOutcome, generation: usize, candidates: Vec<Vec<f64>>| -> bool {
        use rayon::prelude::*;
        let todo: Vec<(usize, RunLabel)> = candidates
            .iter()
            .enumerate()
            .filter(|(_, v)| !known.contains_key(&key(v)))
            .flat_map(|(c, _)| labels.iter().map(move |&l| (c, l)))
            .collect();
        let rows: Vec<Option<Row>> = pool.install(|| {
            todo.par_iter()
                .with_max_len(1)
                .map(|&(c, label)| problem.run_one(&candidates[c], label, cancel))
                .collect()
        });
        let mut by_candidate: Vec<Vec<Option<Row>>> = vec![Vec::new(); candidates.len()];
        for (&(c, _), row) in todo.iter().zip(rows) {
            by_candidate[c].push(row);
        }
        let mut complete = true;
        for (c, values) in candidates.into_iter().enumerate() {
            let index = out.evaluations.len();
            let e = if let Some(k) = known.get(&key(&values)) {
                out.replayed += 1;
                Evaluation {
                    index,
                    generation,
                    ..k.clone()
                }
            } else {
                let rows: Option<Vec<Row>> =
                    std::mem::take(&mut by_candidate[c]).into_iter().collect();
                match rows {
                    Some(rows) => problem.evaluate(index, generation, values, &rows),
                    None => {
                        complete = false;
                        continue;
                    }
                }
            };
            if e.feasible() && out.first_feasible.is_none() {
                out.first_feasible = Some(index + 1);
            }
            let better = out
                .best()
                .is_none_or(|b| e.cmp_rank(b) == std::cmp::Ordering::Less);
            out.evaluations.push(e);
            if better {
                out.best = Some(index);
            }
        }
        complete
    };

    // The start point, with its gains exactly as given when they are inside the ranges.
    let start_values: Vec<f64> = problem
        .axes
        .iter()
        .zip(&options.start)
        .zip(&start_u)
        .map(|((a, &v), &u)| {
            if (a.lo..=a.hi).contains(&v) {
                v
            } else {
                a.value_at(u)
            }
        })
        .collect();
    if !run_batch(&mut out, 0, vec![start_values]) {
        out.stopped = true;
    }
    let mut mean = start_u.clone();
    if let Some(start) = out.evaluations.first()
        && start.status != Status::Ok
    {
        mean = vec![0.5; problem.axes.len()];
        out.notes.push(format!(
            "the start's own gains do not run ({}: {}); tuning from the centre of the ranges",
            start.status.name(),
            start.message
        ));
    }
    on_generation(&out.evaluations, out.best());
    let mut es = Cmaes::new(&mean, options.sigma0, lambda, options.rng_seed);
    while !out.stopped && out.evaluations.len() < options.budget {
        if cancel.load(Ordering::Relaxed) {
            out.stopped = true;
            break;
        }
        let mut pop = es.ask();
        pop.truncate(options.budget - out.evaluations.len());
        let first = out.evaluations.len();
        let generation = es.generation() + 1;
        let candidates = pop.iter().map(|u| to_values(u)).collect();
        if !run_batch(&mut out, generation, candidates) {
            out.stopped = true;
        }
        let done = &out.evaluations[first..];
        if done.len() == pop.len() {
            let mut order: Vec<usize> = (0..done.len()).collect();
            order.sort_by(|&a, &b| done[a].cmp_rank(&done[b]));
            es.tell(&order);
        }
        on_generation(&out.evaluations, out.best());
    }
    if cancel.load(Ordering::Relaxed) {
        out.stopped = true;
    }
    out.elapsed_s = started.elapsed().as_secs_f64();
    Ok(out)
}
