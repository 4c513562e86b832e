//! Metric checkpoints per epoch: the running metrics every [`CHECKPOINT_S`] of run time,
//! so an A/B comparison reads both runs at the same time into their epochs (E_IAE is an
//! integral: 20 s of one run against 60 s of another would compare nothing).
//!
//! Kept for the live session's recent epochs, and built for a pinned recording.

use crate::control::{Algorithm, GainId, Gains};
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
    /// The gains in force from each run time on (s), oldest first; the first from 0.
    pub gains_from: Vec<(f64, Gains<2>)>,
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
            gains_from: vec![(0.0, gains)],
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

    /// The gains in force from run time `t_s` on (a change mid-epoch).
    pub fn set_gains(&mut self, t_s: f64, gains: &Gains<2>) {
        if *gains != self.gains {
            self.gains = *gains;
            self.gains_from.push((t_s, *gains));
        }
    }

    /// Every value `id` had over run time `[0, until_s]`: (from when, value), oldest first.
    pub fn values_of(&self, id: GainId, until_s: f64) -> Vec<(f64, f64)> {
        let mut out: Vec<(f64, f64)> = Vec::new();
        for (t_s, gains) in &self.gains_from {
            let Some(v) = gains.get(id) else { continue };
            if *t_s > until_s + 1e-9 {
                break;
            }
            if out.last().is_none_or(|(_, last)| *last != v) {
                out.push((*t_s, v));
            }
        }
        out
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
            e.set_gains(t_s, gains);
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

/// A gain whose values differ between two runs at some time of a compared stretch.
#[derive(Debug, Clone, PartialEq)]
pub struct GainDifference {
    pub id: GainId,
    /// (from when (s), value) on each side, oldest first.
    pub reference: Vec<(f64, f64)>,
    pub live: Vec<(f64, f64)>,
}

/// The value in force at `t_s` in a (from when, value) list.
fn value_at(values: &[(f64, f64)], t_s: f64) -> Option<f64> {
    values
        .iter()
        .rev()
        .find(|(from, _)| *from <= t_s + 1e-9)
        .map(|(_, v)| *v)
}

/// Every gain that differs between `reference` and `live` at any time of run time
/// `[0, until_s]`, on either side, with the times of their changes: a change made
/// partway through the reference shows even when its end agrees with the live run.
pub fn gain_differences(
    reference: &EpochCheckpoints,
    live: &EpochCheckpoints,
    until_s: f64,
) -> Vec<GainDifference> {
    GainId::all::<2>()
        .into_iter()
        .filter_map(|id| {
            let a = reference.values_of(id, until_s);
            let b = live.values_of(id, until_s);
            let differs = a
                .iter()
                .chain(&b)
                .any(|(t_s, _)| value_at(&a, *t_s) != value_at(&b, *t_s));
            differs.then_some(GainDifference {
                id,
                reference: a,
                live: b,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Gain;

    #[test]
    fn a_gain_changed_inside_the_compared_stretch_differs_though_both_ends_agree() {
        let kr1 = GainId::from(Gain::Kr1);
        let omega1 = GainId::from(Gain::Omega1);
        let base = Gains::<2>::default();
        let mut reference = EpochCheckpoints::new(1, base, Algorithm::Novel, 1000.0);
        let mut doubled = base;
        doubled.set(kr1, 20.0).expect("kr1");
        reference.set_gains(12.5, &doubled);
        reference.set_gains(30.0, &base);
        let mut live_gains = base;
        live_gains.set(omega1, 4.0).expect("omega1");
        let live = EpochCheckpoints::new(2, live_gains, Algorithm::Novel, 1000.0);
        let found = gain_differences(&reference, &live, 40.0);
        let ids: Vec<GainId> = found.iter().map(|d| d.id).collect();
        assert_eq!(ids, vec![omega1, kr1], "{found:?}");
        let kr1_diff = &found[1];
        assert_eq!(
            kr1_diff.reference,
            vec![(0.0, 10.0), (12.5, 20.0), (30.0, 10.0)]
        );
        assert_eq!(kr1_diff.live, vec![(0.0, 10.0)]);
        // Compared only up to 10 s, the Kr1 change lies outside.
        let early: Vec<GainId> = gain_differences(&reference, &live, 10.0)
            .iter()
            .map(|d| d.id)
            .collect();
        assert_eq!(early, vec![omega1]);
    }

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
