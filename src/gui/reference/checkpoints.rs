//! Metric checkpoints per epoch: the running metrics every [`CHECKPOINT_S`] of run time,
//! so an A/B comparison reads both runs at the same time into their epochs (E_IAE is an
//! integral: 20 s of one run against 60 s of another would compare nothing).
//!
//! Kept for the live session's recent epochs, and built for a pinned recording.

use crate::control::{Algorithm, Gains};
use crate::metrics::{Metrics, MetricsAccumulator};
use std::collections::VecDeque;

/// Run time between checkpoints (s).
pub const CHECKPOINT_S: f64 = 0.1;
/// The epochs kept (the history's 10 minutes rarely hold more).
const EPOCHS_KEPT: usize = 16;
/// Checkpoints kept over all epochs: about 30 minutes of run time (≈ 8 MB).
const CHECKPOINTS_KEPT: usize = 18_000;

/// One epoch's checkpoints: index i holds the metrics after the first sample at or past
/// i · [`CHECKPOINT_S`]. Comparisons read them on that grid only.
#[derive(Debug, Clone)]
pub struct EpochCheckpoints {
    pub epoch: u32,
    pub at: Vec<MetricsAccumulator<2>>,
    /// Run time of the newest sample (s).
    pub end_s: f64,
    /// The gains, law and rate in force at the newest sample.
    pub gains: Gains<2>,
    pub algorithm: Algorithm,
    pub rate_hz: f64,
}

impl EpochCheckpoints {
    pub fn new(epoch: u32, gains: Gains<2>, algorithm: Algorithm, rate_hz: f64) -> Self {
        Self {
            epoch,
            at: Vec::new(),
            end_s: 0.0,
            gains,
            algorithm,
            rate_hz,
        }
    }

    /// After `acc` took the sample at run time `t_s`: a checkpoint when one is due (and
    /// copies over a gap, e.g. dropped telemetry, so index i stays at i · CHECKPOINT_S).
    pub fn observe(&mut self, t_s: f64, acc: &MetricsAccumulator<2>) {
        // Past [`CHECKPOINTS_KEPT`] an epoch stops growing: comparisons end there.
        while t_s + 1e-9 >= self.at.len() as f64 * CHECKPOINT_S && self.at.len() < CHECKPOINTS_KEPT
        {
            self.at.push(acc.clone());
        }
        self.end_s = t_s;
    }

    /// The run time up to which both this and `other` have checkpoints, on the grid.
    pub fn common_s(&self, other: &Self) -> Option<f64> {
        let n = self.at.len().min(other.at.len());
        (n > 0).then(|| (n - 1) as f64 * CHECKPOINT_S)
    }

    /// The metrics at checkpoint time `t_s` (the last one before it).
    pub fn metrics_at(&self, t_s: f64) -> Option<Metrics> {
        let i = ((t_s / CHECKPOINT_S) + 1e-6).floor().max(0.0) as usize;
        self.at
            .get(i.min(self.at.len().saturating_sub(1)))
            .map(|a| a.finish())
    }
}

/// The live session's recent epochs, newest last.
#[derive(Debug, Default)]
pub struct EpochLog {
    pub epochs: VecDeque<EpochCheckpoints>,
}

impl EpochLog {
    /// After the live accumulator took a sample of `epoch` at run time `t_s`. Never
    /// allocates except at a checkpoint (every [`CHECKPOINT_S`]) or a new epoch.
    pub fn observe(
        &mut self,
        epoch: u32,
        t_s: f64,
        acc: &MetricsAccumulator<2>,
        (gains, algorithm, rate_hz): (&Gains<2>, Algorithm, f64),
    ) {
        if self.epochs.back().is_none_or(|e| e.epoch != epoch) {
            self.epochs
                .push_back(EpochCheckpoints::new(epoch, *gains, algorithm, rate_hz));
            self.trim();
        }
        if let Some(e) = self.epochs.back_mut() {
            e.observe(t_s, acc);
            e.gains = *gains;
            e.algorithm = algorithm;
        }
    }

    pub fn get(&self, epoch: u32) -> Option<&EpochCheckpoints> {
        self.epochs.iter().rev().find(|e| e.epoch == epoch)
    }

    fn trim(&mut self) {
        while self.epochs.len() > EPOCHS_KEPT
            || (self.epochs.len() > 1
                && self.epochs.iter().map(|e| e.at.len()).sum::<usize>() > CHECKPOINTS_KEPT)
        {
            self.epochs.pop_front();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_i_stays_at_i_tenths_of_a_second_across_a_gap() {
        let acc = MetricsAccumulator::<2>::new(1e-3, crate::model::VecN::<2>::zeros());
        let mut e = EpochCheckpoints::new(0, Gains::default(), Algorithm::Novel, 1000.0);
        for t in [0.0, 0.001, 0.05, 0.1, 0.101] {
            e.observe(t, &acc);
        }
        assert_eq!(e.at.len(), 2);
        // 0.25 s of samples lost: the checkpoints in between repeat the last metrics.
        e.observe(0.352, &acc);
        assert_eq!(e.at.len(), 4);
        assert_eq!(e.end_s, 0.352);
        let other = e.clone();
        assert_eq!(e.common_s(&other), Some(0.30000000000000004));
    }
}
