//! A sweep running behind the window: a named thread ("adaptune-sweep") drives a rayon
//! pool whose workers run below the control thread's priority (on Linux nice 19 in the
//! idle scheduling class, `SCHED_IDLE`), so the 1 kHz loop and the GUI keep their cores. The window polls [`SweepJob::progress`] and
//! [`SweepJob::try_result`] each frame and never waits; Cancel stops the pool between
//! and inside runs, and what finished comes back.

use crate::sweep::{
    Row, RunOptions, SweepPlan, SweepRun, idle_this_thread, nice_this_thread, run_baseline,
    run_sweep,
};
use crossbeam_channel::{Receiver, RecvTimeoutError, bounded};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How the window runs a sweep: on all cores, at the lowest priority (nice 19, in the
/// idle scheduling class), so the control thread (nice 0) and the window always come
/// first.
pub const BACKGROUND: RunOptions = RunOptions {
    jobs: None,
    nice: Some(19),
    idle: true,
};

/// What a finished (or cancelled) job hands back.
#[derive(Debug, Clone)]
pub struct JobOutcome {
    pub run: SweepRun,
    /// The scenario's own (live) gains with each seed; empty when cancelled first.
    pub baseline: Vec<Row>,
    pub cancelled: bool,
}

/// One sweep under way.
pub struct SweepJob {
    pub total: usize,
    pub threads: usize,
    done: Arc<AtomicUsize>,
    cancel: Arc<AtomicBool>,
    result: Receiver<Result<JobOutcome, String>>,
    thread: Option<JoinHandle<()>>,
    started: Instant,
}

impl SweepJob {
    /// Starts the plan on its own thread; `repaint` is called as runs finish (the window
    /// passes its context's repaint request).
    pub fn start(
        plan: SweepPlan,
        options: RunOptions,
        repaint: Option<Arc<dyn Fn() + Send + Sync>>,
    ) -> Result<SweepJob, String> {
        let total = plan.runs();
        let threads = options.jobs.unwrap_or_else(|| {
            std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
        });
        let done = Arc::new(AtomicUsize::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, result) = bounded(1);
        let (done2, cancel2) = (Arc::clone(&done), Arc::clone(&cancel));
        let thread = std::thread::Builder::new()
            .name("adaptune-sweep".into())
            .spawn(move || {
                // This thread runs the baseline itself: below the control thread too.
                if let Some(n) = options.nice {
                    nice_this_thread(n);
                }
                if options.idle {
                    idle_this_thread();
                }
                let on_row = |_: &Row| {
                    done2.fetch_add(1, Ordering::Relaxed);
                    if let Some(r) = &repaint {
                        r();
                    }
                };
                let options = RunOptions {
                    jobs: Some(threads),
                    ..options
                };
                let outcome = run_sweep(&plan, options, &cancel2, &on_row).map(|run| {
                    let baseline = run_baseline(&plan, &cancel2);
                    JobOutcome {
                        run,
                        baseline,
                        cancelled: cancel2.load(Ordering::Relaxed),
                    }
                });
                // The receiver may be gone (window closed); nothing to tell then.
                let _ = tx.send(outcome);
                if let Some(r) = &repaint {
                    r();
                }
            })
            .map_err(|e| format!("cannot start the sweep thread: {e}"))?;
        Ok(SweepJob {
            total,
            threads,
            done,
            cancel,
            result,
            thread: Some(thread),
            started: Instant::now(),
        })
    }

    /// Runs finished so far.
    pub fn progress(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    /// Seconds since the start.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The estimated seconds left, once a run has finished.
    pub fn eta_s(&self) -> Option<f64> {
        let done = self.progress();
        (done > 0)
            .then(|| self.elapsed_s() / done as f64 * (self.total - done.min(self.total)) as f64)
    }

    /// Asks the pool to stop; the finished runs still come back.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn cancelling(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// The outcome, if the job has ended (never blocks).
    pub fn try_result(&mut self) -> Option<Result<JobOutcome, String>> {
        let r = self.result.try_recv().ok()?;
        self.join();
        Some(r)
    }

    /// Waits up to `timeout` for the outcome (tests and benchmarks; the window never waits).
    pub fn wait(&mut self, timeout: Duration) -> Option<Result<JobOutcome, String>> {
        match self.result.recv_timeout(timeout) {
            Ok(r) => {
                self.join();
                Some(r)
            }
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => {
                self.join();
                Some(Err("the sweep thread ended without a result".into()))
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

impl Drop for SweepJob {
    /// A window closed mid-sweep: stop the pool and let the thread finish.
    fn drop(&mut self) {
        self.cancel();
        self.join();
    }
}
