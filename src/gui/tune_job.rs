//! A tune running behind the window: a named thread ("adaptune-tune") runs
//! [`crate::tune::tune`] with its worker pool below the control thread's priority (nice
//! 19 in the idle scheduling class, `SCHED_IDLE`, as the sweep's runs; the job thread
//! too), so the 1 kHz loop and the GUI keep their cores. After each generation the
//! convergence trace goes to the window over a bounded channel (never blocking the tune:
//! what does not fit waits for the next send); the window polls [`TuneJob::poll`] each
//! frame and never waits. Cancel stops the tune inside runs and keeps the best so far.

use crate::sweep::{idle_this_thread, nice_this_thread};
use crate::tune::{Evaluation, Known, Problem, TuneOptions, TuneOutcome, tune};
use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError, bounded};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The progress messages the channel holds before the tune keeps them back.
const PROGRESS_CAPACITY: usize = 16;

/// One evaluation on the convergence plot: the best so far after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Evaluations done, counted from 1.
    pub evaluations: usize,
    /// The best feasible objective so far (none feasible yet: `None`).
    pub best_feasible: Option<f64>,
    /// The least total violation so far among the points whose runs all finished.
    pub least_violation: Option<f64>,
}

/// The trace of a list of evaluations, continuing from `last`.
pub fn trace(evaluations: &[Evaluation], last: Option<TracePoint>) -> Vec<TracePoint> {
    let mut best = last.and_then(|p| p.best_feasible);
    let mut least = last.and_then(|p| p.least_violation);
    let done = last.map_or(0, |p| p.evaluations);
    evaluations
        .iter()
        .enumerate()
        .map(|(i, e)| {
            if e.feasible() && best.is_none_or(|b| e.objective < b) {
                best = Some(e.objective);
            }
            if e.violation.is_finite() && least.is_none_or(|l| e.violation < l) {
                least = Some(e.violation);
            }
            TracePoint {
                evaluations: done + i + 1,
                best_feasible: best,
                least_violation: least,
            }
        })
        .collect()
}

/// One tune under way.
pub struct TuneJob {
    pub budget: usize,
    pub threads: usize,
    /// The trace received so far, one point per evaluation.
    pub trace: Vec<TracePoint>,
    cancel: Arc<AtomicBool>,
    progress: Receiver<Vec<TracePoint>>,
    result: Receiver<Result<TuneOutcome, String>>,
    thread: Option<JoinHandle<()>>,
    started: Instant,
}

/// Sends the trace of the evaluations not yet sent; keeps what the full channel refused.
struct TraceSender {
    tx: Sender<Vec<TracePoint>>,
    held: Vec<TracePoint>,
    last: Option<TracePoint>,
    sent_evaluations: usize,
}

impl TraceSender {
    fn update(&mut self, evaluations: &[Evaluation]) {
        let new = &evaluations[self.sent_evaluations.min(evaluations.len())..];
        let points = trace(new, self.last);
        self.sent_evaluations = evaluations.len();
        self.last = points.last().copied().or(self.last);
        self.held.extend(points);
        if self.held.is_empty() {
            return;
        }
        match self.tx.try_send(std::mem::take(&mut self.held)) {
            Ok(()) | Err(TrySendError::Disconnected(_)) => {}
            Err(TrySendError::Full(back)) => self.held = back,
        }
    }
}

impl TuneJob {
    /// Starts the tune on its own thread; `repaint` is called after each generation.
    pub fn start(
        problem: Problem,
        options: TuneOptions,
        repaint: Option<Arc<dyn Fn() + Send + Sync>>,
    ) -> Result<TuneJob, String> {
        let (progress_tx, progress) = bounded(PROGRESS_CAPACITY);
        let (tx, result) = bounded(1);
        let cancel = Arc::new(AtomicBool::new(false));
        let cancel2 = Arc::clone(&cancel);
        let (budget, threads) = (options.budget, options.jobs);
        let thread = std::thread::Builder::new()
            .name("adaptune-tune".into())
            .spawn(move || {
                // This thread draws the candidates and ranks them: below the loop too.
                if let Some(n) = options.nice {
                    nice_this_thread(n);
                }
                if options.idle {
                    idle_this_thread();
                }
                let mut sender = TraceSender {
                    tx: progress_tx,
                    held: Vec::new(),
                    last: None,
                    sent_evaluations: 0,
                };
                let mut on_generation = |evals: &[Evaluation], _: Option<&Evaluation>| {
                    sender.update(evals);
                    if let Some(r) = &repaint {
                        r();
                    }
                };
                let outcome = tune(
                    &problem,
                    &options,
                    &Known::new(),
                    &cancel2,
                    &mut on_generation,
                );
                // The receiver may be gone (window closed); nothing to tell then.
                let _ = tx.send(outcome);
                if let Some(r) = &repaint {
                    r();
                }
            })
            .map_err(|e| format!("cannot start the tune thread: {e}"))?;
        Ok(TuneJob {
            budget,
            threads,
            trace: Vec::new(),
            cancel,
            progress,
            result,
            thread: Some(thread),
            started: Instant::now(),
        })
    }

    /// Takes the progress that arrived (never blocks).
    pub fn drain_progress(&mut self) {
        while let Ok(points) = self.progress.try_recv() {
            self.trace.extend(points);
        }
    }

    /// Evaluations done so far (as far as the trace has arrived).
    pub fn progress(&self) -> usize {
        self.trace.last().map_or(0, |p| p.evaluations)
    }

    /// Seconds since the start.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Asks the tune to stop; the best so far still comes back.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn cancelling(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// The progress, and the outcome if the tune has ended (never blocks).
    pub fn poll(&mut self) -> Option<Result<TuneOutcome, String>> {
        self.drain_progress();
        let r = self.result.try_recv().ok()?;
        self.join();
        self.drain_progress();
        Some(r)
    }

    /// Waits up to `timeout` for the outcome (tests; the window never waits).
    pub fn wait(&mut self, timeout: Duration) -> Option<Result<TuneOutcome, String>> {
        let deadline = Instant::now() + timeout;
        loop {
            self.drain_progress();
            let left = deadline.saturating_duration_since(Instant::now());
            match self
                .result
                .recv_timeout(left.min(Duration::from_millis(50)))
            {
                Ok(r) => {
                    self.join();
                    self.drain_progress();
                    return Some(r);
                }
                Err(RecvTimeoutError::Timeout) if left.is_zero() => return None,
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    self.join();
                    return Some(Err("the tune thread ended without a result".into()));
                }
            }
        }
    }

    fn join(&mut self) {
        if let Some(t) = self.thread.take() {
            // The thread has sent its result (or died); its panic is already reported.
            let _ = t.join();
        }
    }
}

impl Drop for TuneJob {
    /// A window closed mid-tune: stop it and let the thread finish.
    fn drop(&mut self) {
        self.cancel();
        // Unblock nothing: the tune never waits on the progress channel.
        self.join();
    }
}
