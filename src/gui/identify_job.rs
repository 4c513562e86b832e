//! An identification running behind the window: a named thread ("adaptune-identify")
//! fits the loaded session ([`crate::identify::identify`]) below the control thread's
//! priority (nice 19, in the idle scheduling class, as the sweep's workers; the threads
//! the fit starts inherit both), so the 1 kHz loop and the window keep their cores. The
//! window polls [`IdentifyJob::try_result`] each frame and never waits.

use crate::identify::{Identified, IdentifyOptions, identify};
use crate::recorded::Recorded;
use crate::scenario::Scenario;
use crate::sweep::{idle_this_thread, nice_this_thread};
use crossbeam_channel::{Receiver, bounded};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// A finished fit and what it needs of the session it came from: not the session itself
/// (a 10-minute one is hundreds of MB, given back when the replay view closes).
#[derive(Debug, Clone)]
pub struct IdentifyOutcome {
    /// The session's file.
    pub path: PathBuf,
    /// The session's first epoch's scenario, which the identified arm is written over.
    pub scenario: Scenario<2>,
    pub ident: Identified,
    /// How long the fit took (ms).
    pub compute_ms: f64,
}

/// One identification under way.
pub struct IdentifyJob {
    result: Receiver<Result<IdentifyOutcome, String>>,
    started: Instant,
}

impl IdentifyJob {
    /// Starts fitting `rec` with `opts` on its own thread; `repaint` is called when it
    /// ends (the window passes its context's repaint request).
    pub fn start(
        rec: Arc<Recorded<2>>,
        opts: IdentifyOptions,
        repaint: Option<Arc<dyn Fn() + Send + Sync>>,
    ) -> Result<IdentifyJob, String> {
        let (tx, result) = bounded(1);
        std::thread::Builder::new()
            .name("adaptune-identify".into())
            .spawn(move || {
                nice_this_thread(19);
                idle_this_thread();
                let started = Instant::now();
                let out = identify(&rec, &opts)
                    .map_err(|e| e.to_string())
                    .and_then(|ident| {
                        let first = rec.epochs.first().ok_or("the session has no epoch")?;
                        Ok(IdentifyOutcome {
                            path: rec.path.clone(),
                            scenario: first.scenario.clone(),
                            ident,
                            compute_ms: started.elapsed().as_secs_f64() * 1e3,
                        })
                    });
                drop(rec);
                // The receiver may be gone (the view closed); nothing to tell then.
                let _ = tx.send(out);
                if let Some(r) = &repaint {
                    r();
                }
            })
            .map_err(|e| format!("cannot start the identification thread: {e}"))?;
        Ok(IdentifyJob {
            result,
            started: Instant::now(),
        })
    }

    /// Seconds since the start.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The outcome once the fit has ended; `None` while it runs. A thread that died
    /// without an answer is reported as an error.
    pub fn try_result(&self) -> Option<Result<IdentifyOutcome, String>> {
        match self.result.try_recv() {
            Ok(out) => Some(out),
            Err(crossbeam_channel::TryRecvError::Empty) => None,
            Err(crossbeam_channel::TryRecvError::Disconnected) => Some(Err(
                "the identification thread ended without an answer".into(),
            )),
        }
    }
}
