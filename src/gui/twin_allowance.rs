//! The sim twin's disturbance allowance in the window: with the disturbance switched on
//! beside a CAN plant, the twin's figures are judged against what the disturbance alone
//! accounts for ([`crate::twin::allowance::calibrate`], 16 simulated runs of the
//! scenario), as `adaptune run` judges them. The calibration runs on its own thread at
//! the lowest priority, once per scenario and twin setting; until it is done the window
//! names no joint and says it is calibrating.

use super::session::Session;
use crate::scenario::Scenario;
use crate::twin::TwinSettings;
use crate::twin::allowance::{TwinAllowance, calibrate};
use crossbeam_channel::{Receiver, bounded};

/// What the twin's figures are judged against now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AllowanceView<'a> {
    /// No twin runs, or the disturbance is off: a clean arm follows its twin closely.
    NotNeeded,
    /// The calibration is running: no joint can be named yet.
    Calibrating,
    Ready(&'a TwinAllowance),
    /// The calibration failed (its simulated runs diverged); the message says why.
    Failed(&'a str),
}

/// The scenario and twin setting an allowance was calibrated for.
type Key = (Scenario<2>, TwinSettings);

/// The allowance for the session's scenario, calibrated in the background.
#[derive(Default)]
pub struct TwinAllowanceJob {
    key: Option<Key>,
    pending: Option<Receiver<Result<Option<TwinAllowance>, String>>>,
    result: Option<Result<TwinAllowance, String>>,
}

impl TwinAllowanceJob {
    /// The allowance for `session` now, starting (or restarting) its calibration when the
    /// scenario or the twin's settings changed. `repaint` is called when it is done.
    pub fn view(
        &mut self,
        session: &Session,
        repaint: impl Fn() + Send + 'static,
    ) -> AllowanceView<'_> {
        let Some(settings) = session.twin_settings else {
            return AllowanceView::NotNeeded;
        };
        if !session.scenario.disturbance.enabled {
            return AllowanceView::NotNeeded;
        }
        let key = (session.scenario.clone(), settings);
        if self.key.as_ref() != Some(&key) {
            self.start(key, repaint);
        }
        if let Some(rx) = &self.pending
            && let Ok(done) = rx.try_recv()
        {
            self.pending = None;
            self.result = match done {
                Ok(Some(a)) => Some(Ok(a)),
                Ok(None) => None,
                Err(e) => Some(Err(e)),
            };
        }
        match (&self.pending, &self.result) {
            (Some(_), _) => AllowanceView::Calibrating,
            (None, Some(Ok(a))) => AllowanceView::Ready(a),
            (None, Some(Err(e))) => AllowanceView::Failed(e),
            (None, None) => AllowanceView::NotNeeded,
        }
    }

    fn start(&mut self, key: Key, repaint: impl Fn() + Send + 'static) {
        let (tx, rx) = bounded(1);
        let (scenario, settings) = key.clone();
        let spawned = std::thread::Builder::new()
            .name("adaptune-twin-allowance".into())
            .spawn(move || {
                crate::sweep::nice_this_thread(19);
                crate::sweep::idle_this_thread();
                let out = calibrate(&scenario, settings).map_err(|e| e.to_string());
                // The window may have moved on (a new key): nobody waits then.
                let _ = tx.send(out);
                repaint();
            });
        self.key = Some(key);
        self.result = None;
        self.pending = match spawned {
            Ok(_) => Some(rx),
            Err(e) => {
                self.result = Some(Err(format!("cannot start the calibration: {e}")));
                None
            }
        };
    }
}
