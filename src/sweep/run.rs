//! Running a sweep: every (point, seed) is one headless run of the one engine, through
//! the same [`crate::run::run_scenario`] as `adaptune run`, so a row's metrics are bit for
//! bit that command's. The runs go to a rayon pool (named threads, optionally niced below
//! the control thread); a cancel flag stops it between runs and inside a run, and what
//! finished is kept.

use super::points::Point;
use super::row::{Row, Status};
use super::vary::Vary;
use crate::run::{OutputError, RunError, run_scenario};
use crate::scenario::Scenario;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How often a run looks at the cancel flag (samples).
const CANCEL_POLL_SAMPLES: u64 = 4096;

/// What a sweep runs: the scenario, the axes, the points (of this shard) and the seeds.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    /// The scenario with the command line's overrides (duration, rate, algorithm).
    pub base: Scenario<2>,
    pub axes: Vec<Vary>,
    pub points: Vec<Point>,
    pub seeds: Vec<u64>,
}

impl SweepPlan {
    /// Runs in the plan: points × seeds.
    pub fn runs(&self) -> usize {
        self.points.len() * self.seeds.len()
    }

    /// The axis names, the CSV's first columns.
    pub fn names(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.name.clone()).collect()
    }

    /// The scenario's own value of each axis (its first entry, for `gamma` = γ1 and γ2).
    pub fn base_values(&self) -> Vec<f64> {
        self.axes
            .iter()
            .map(|a| {
                a.targets
                    .first()
                    .and_then(|&id| self.base.gains.get(id))
                    .unwrap_or(f64::NAN)
            })
            .collect()
    }
}

/// How the pool runs.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Worker threads; all cores when `None`.
    pub jobs: Option<usize>,
    /// The workers' nice value (Linux), e.g. 10 to stay below the control thread.
    pub nice: Option<i32>,
    /// Put the workers in the idle scheduling class (Linux `SCHED_IDLE`): they run only
    /// when no normal thread wants the core, so a waking control thread preempts them.
    pub idle: bool,
}

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct SweepRun {
    /// The finished rows, in plan order (point by point, seeds in plan order).
    pub rows: Vec<Row>,
    /// Runs that did not finish because the sweep was cancelled.
    pub missing: usize,
    pub elapsed_s: f64,
    pub threads: usize,
}

/// The scenario of one point with one seed, or why its gains are rejected.
pub fn point_scenario(
    base: &Scenario<2>,
    axes: &[Vary],
    values: &[f64],
    seed: u64,
) -> Result<Scenario<2>, String> {
    let mut s = base.clone();
    s.seed = seed;
    for (axis, &value) in axes.iter().zip(values) {
        for &id in &axis.targets {
            s.gains
                .set(id, value)
                .map_err(|e| format!("gains.{}: {e}", id.key()))?;
        }
    }
    s.gains
        .validate(s.rate_hz)
        .map_err(|e| format!("gains.{}: {e}", e.id().key()))?;
    Ok(s)
}

/// Runs one scenario to its end like `adaptune run` and makes its row (`values` only label
/// it); `None` when cancelled before it finished.
pub fn run_row(scenario: &Scenario<2>, values: &[f64], cancel: &AtomicBool) -> Option<Row> {
    let seed = scenario.seed;
    if cancel.load(Ordering::Relaxed) {
        return None;
    }
    let sink = |sample: &crate::sample::Sample<2>| {
        if sample.k.is_multiple_of(CANCEL_POLL_SAMPLES) && cancel.load(Ordering::Relaxed) {
            return Err(OutputError::Cancelled);
        }
        Ok(())
    };
    let row = |status, message: String| Row::new(values.to_vec(), seed, status, message);
    // The check the engine makes before its first period: a refusal is a rejection.
    if let Err(e) = scenario.controller() {
        return Some(row(
            Status::Rejected,
            format!("gains.{}: {e}", e.id().key()),
        ));
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| run_scenario(scenario, sink)));
    Some(match outcome {
        Ok(Ok(run)) => {
            let warnings: Vec<String> = run.warnings.iter().map(|w| w.to_string()).collect();
            let message = if warnings.is_empty() {
                String::new()
            } else {
                format!("warning: {}", warnings.join("; "))
            };
            Row::ok(values.to_vec(), seed, &run.metrics, message)
        }
        Ok(Err(RunError::Output(OutputError::Cancelled))) => return None,
        // Checked above, but the run's own refusal is the same rejection.
        Ok(Err(RunError::Gains(e))) => {
            row(Status::Rejected, format!("gains.{}: {e}", e.id().key()))
        }
        Ok(Err(e)) => row(Status::Fault, e.to_string()),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            row(Status::Fault, format!("the run panicked: {what}"))
        }
    })
}

/// One point with one seed: rejected if its gains are, else run.
pub fn run_point(plan: &SweepPlan, values: &[f64], seed: u64, cancel: &AtomicBool) -> Option<Row> {
    if cancel.load(Ordering::Relaxed) {
        return None;
    }
    match point_scenario(&plan.base, &plan.axes, values, seed) {
        Ok(s) => run_row(&s, values, cancel),
        Err(message) => Some(Row::new(values.to_vec(), seed, Status::Rejected, message)),
    }
}

/// The scenario's own gains with each seed, labelled with [`SweepPlan::base_values`].
pub fn run_baseline(plan: &SweepPlan, cancel: &AtomicBool) -> Vec<Row> {
    let values = plan.base_values();
    plan.seeds
        .iter()
        .filter_map(|&seed| {
            let mut s = plan.base.clone();
            s.seed = seed;
            run_row(&s, &values, cancel)
        })
        .collect()
}

/// Lowers the calling thread's priority (Linux: its own nice value).
pub fn nice_this_thread(nice: i32) {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority on this thread's own id only changes its scheduling weight.
    unsafe {
        let tid = libc::gettid();
        libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, nice);
    }
    #[cfg(not(target_os = "linux"))]
    let _ = nice;
}

/// Moves the calling thread into the idle scheduling class (Linux `SCHED_IDLE`); a
/// lowering, which needs no privilege. Elsewhere a no-op (the nice value still applies).
pub fn idle_this_thread() {
    #[cfg(target_os = "linux")]
    // SAFETY: sched_setscheduler on this thread's own id with a valid, zeroed parameter
    // only changes its scheduling class.
    unsafe {
        let param = libc::sched_param { sched_priority: 0 };
        libc::sched_setscheduler(libc::gettid(), libc::SCHED_IDLE, &param);
    }
}

/// The most worker threads per core a sweep starts: runs are CPU-bound, so more only
/// cost memory and make a stop slower.
pub const MAX_JOBS_PER_CORE: usize = 4;

/// Why a sweep starts fewer threads than asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobsCap {
    /// No more threads than runs.
    Runs(usize),
    /// No more than [`MAX_JOBS_PER_CORE`] per core.
    Cores(usize),
}

/// The worker threads for `runs` runs when `requested` were asked for (all cores when
/// `None`): at most one per run and [`MAX_JOBS_PER_CORE`] per core, and why, if fewer.
pub fn worker_threads(requested: Option<usize>, runs: usize) -> (usize, Option<JobsCap>) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let wanted = requested.unwrap_or(cores).max(1);
    let by_cores = cores * MAX_JOBS_PER_CORE;
    let by_runs = runs.max(1);
    if wanted > by_runs && by_runs <= by_cores {
        (by_runs, requested.map(|_| JobsCap::Runs(by_runs)))
    } else if wanted > by_cores {
        (by_cores, Some(JobsCap::Cores(cores)))
    } else {
        (wanted, None)
    }
}

/// Runs every point of the plan with every seed on a pool of `options.jobs` threads
/// (capped by [`worker_threads`]);
/// `on_row` sees each row as it finishes (from the worker threads). Setting `cancel`
/// stops the sweep: runs not started are skipped, runs under way stop within a few
/// thousand samples, and both count as missing.
pub fn run_sweep(
    plan: &SweepPlan,
    options: RunOptions,
    cancel: &AtomicBool,
    on_row: &(dyn Fn(&Row) + Sync),
) -> Result<SweepRun, String> {
    use rayon::prelude::*;
    let started = Instant::now();
    let (nice, idle) = (options.nice, options.idle);
    let mut builder = rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("adaptune-sweep-{i}"))
        .start_handler(move |_| {
            if let Some(n) = nice {
                nice_this_thread(n);
            }
            if idle {
                idle_this_thread();
            }
        });
    let (threads, _) = worker_threads(options.jobs, plan.runs());
    builder = builder.num_threads(threads);
    let pool = builder
        .build()
        .map_err(|e| format!("cannot start the sweep's threads: {e}"))?;
    let tasks: Vec<(usize, u64)> = (0..plan.points.len())
        .flat_map(|p| plan.seeds.iter().map(move |&s| (p, s)))
        .collect();
    let results: Vec<Option<Row>> = pool.install(|| {
        tasks
            .par_iter()
            .with_max_len(1)
            .map(|&(p, seed)| {
                let row = run_point(plan, &plan.points[p], seed, cancel)?;
                on_row(&row);
                Some(row)
            })
            .collect()
    });
    let missing = results.iter().filter(|r| r.is_none()).count();
    Ok(SweepRun {
        rows: results.into_iter().flatten().collect(),
        missing,
        elapsed_s: started.elapsed().as_secs_f64(),
        threads: pool.current_num_threads(),
    })
}
