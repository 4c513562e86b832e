//! The A/B reference: one run pinned to compare the live one against. Pinned from the
//! current epoch, a past epoch still in the history, or a recording opened in the replay
//! view. Every plot draws it as a thin ghost line aligned at the current epoch's start
//! (`ghost.rs`); the metrics panel shows it beside the live run at the same run time,
//! with Δ coloured better/worse, and the gains that differ (`panel.rs`).

pub mod checkpoints;
pub mod ghost;
pub mod panel;

use super::history::{self, History, SERIES_COUNT};
use crate::control::Algorithm;
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::recorded::Recorded;
use checkpoints::{EpochCheckpoints, EpochLog};
use ghost::Ghost;

/// A pinned run.
#[derive(Debug, Clone)]
pub struct Reference {
    /// What it is, e.g. "epoch 2" or "bench.rrd (epoch 1)".
    pub label: String,
    pub ghost: Ghost,
    pub checkpoints: EpochCheckpoints,
}

impl Reference {
    /// An epoch of the live session: its traces from the history, its metrics from the
    /// epoch log (the current epoch's as far as it has run).
    pub fn from_epoch(history: &History, log: &EpochLog, epoch: u32) -> Result<Self, String> {
        let checkpoints = log
            .get(epoch)
            .cloned()
            .ok_or_else(|| format!("epoch {epoch} is no longer kept; pin a newer one"))?;
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        let len = history.rows(all, Some(epoch)).count();
        if len == 0 || checkpoints.at.is_empty() {
            return Err(format!("epoch {epoch} has no samples yet"));
        }
        let rows = history
            .rows(all, Some(epoch))
            .map(|r| (r.t_epoch_s, r.values));
        Ok(Self {
            label: format!("epoch {epoch}"),
            ghost: Ghost::from_rows(len, rows),
            checkpoints,
        })
    }

    /// The last epoch of a recording (the one the replay view starts from), with its
    /// gains as they changed and the law in force at its end. Its metrics are recomputed from its samples by
    /// the same code as `adaptune run`, on its own run time.
    pub fn from_recording(rec: &Recorded<2>, algorithm: Algorithm) -> Result<Self, String> {
        let last = rec.epochs.last().ok_or("the recording has no epoch")?;
        let rate_hz = last.scenario.rate_hz;
        let dt_s = 1.0 / rate_hz;
        let samples = &rec.samples[last.first.min(rec.samples.len())..];
        if samples.is_empty() {
            return Err("the recording's last epoch has no samples".into());
        }
        let mut acc = MetricsAccumulator::new(dt_s, rec.theta_true_kg);
        let mut in_force = last.scenario.gains;
        let mut checkpoints = EpochCheckpoints::new(last.epoch, in_force, algorithm, rate_hz);
        let mut rows: Vec<(f64, [f32; SERIES_COUNT])> = Vec::with_capacity(samples.len());
        // The epoch's gain changes, by sample index, so the comparison names a change
        // made partway through it.
        let mut changes = rec
            .changes
            .iter()
            .filter(|(i, _)| *i >= last.first)
            .peekable();
        // Run time from the recording's first sample: a recording started mid-run holds
        // no metrics of the part before it, so it is compared from where it starts.
        let k0 = samples[0].k;
        for (i, s) in samples.iter().enumerate() {
            let mut s = *s;
            s.t_s = (s.k - k0) as f64 * dt_s;
            while let Some((_, change)) = changes.next_if(|(at, _)| *at <= last.first + i) {
                if let crate::recorded::Change::Gain { id, value } = *change {
                    // A recorded value is one the backend accepted.
                    let _ = in_force.set(id, value);
                }
            }
            checkpoints.set_gains(s.t_s, &in_force);
            acc.push(&s);
            checkpoints.observe(s.t_s, &acc);
            if let Some(values) = history::row(&s) {
                rows.push((s.t_s, values));
            }
        }
        let name = rec.path.file_name().map_or_else(
            || rec.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let of = if rec.epochs.len() > 1 {
            format!(" of {}", rec.epochs.len())
        } else {
            String::new()
        };
        let from = if k0 > 0 {
            format!(
                ", from {} s into its run",
                crate::numfmt::num(k0 as f64 * dt_s)
            )
        } else {
            String::new()
        };
        Ok(Self {
            label: format!("{name} (epoch {}{of}{from})", last.epoch),
            ghost: Ghost::from_rows(rows.len(), rows.into_iter()),
            checkpoints,
        })
    }

    /// The reference and the live epoch at the same run time: the latest checkpoint both
    /// have (s), with the metrics of each there. `None` before the live epoch's first.
    pub fn compare(&self, live: &EpochCheckpoints) -> Option<(f64, Metrics, Metrics)> {
        let t_s = self.checkpoints.common_s(live)?;
        Some((
            t_s,
            self.checkpoints.metrics_at(t_s)?,
            live.metrics_at(t_s)?,
        ))
    }

    /// The gains that differ from the live epoch's at any time of their first `until_s`
    /// seconds, on either side, with the times of their changes.
    pub fn gains_that_differ(
        &self,
        live: &EpochCheckpoints,
        until_s: f64,
    ) -> Vec<checkpoints::GainDifference> {
        checkpoints::gain_differences(&self.checkpoints, live, until_s)
    }
}
