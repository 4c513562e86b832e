//! Plot history: fixed-capacity ring buffers of every plotted series (preallocated, no
//! NaN ever stored), on one monotonic session timeline, with min, max and sum aggregates
//! per chunk of samples, so that per-pixel-column decimation (`decimate.rs`) draws a
//! 10-minute window as fast as a 10-second one.
//!
//! Owns only plot data. Epochs (resets) are kept apart: each epoch continues the session
//! timeline where the last one ended, and lines are drawn per epoch segment, so a reset
//! never draws a line back to the start.

mod decimate;

pub use decimate::{BandPoint, Decimated};

use crate::sample::Sample;
use std::collections::VecDeque;

/// Samples aggregated per min/max/sum chunk.
pub const CHUNK: usize = 64;
/// Ring capacity in samples: 10.24 minutes at 1 kHz (a multiple of [`CHUNK`]).
pub const CAPACITY_SAMPLES: usize = 9600 * CHUNK;
/// The history keeps at most this many samples per second of run time; faster controllers
/// are stored every n-th sample so the history still covers 10 minutes.
pub const STORED_RATE_HZ: f64 = 1000.0;

/// One plotted quantity per sample, in display units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Series {
    Q1Deg,
    Q2Deg,
    Qd1Deg,
    Qd2Deg,
    E1Deg,
    E2Deg,
    M1Kg,
    M2Kg,
    Log10CondW,
    Log10LambdaMinW,
    R1,
    R2,
    WErr1,
    WErr2,
    Tau1Nm,
    Tau2Nm,
    /// The sim twin's q (where no twin runs, q itself).
    QTwin1Deg,
    QTwin2Deg,
}

/// How many series [`Series`] has.
pub const SERIES_COUNT: usize = 18;

/// λmin(W) below this is stored as this (its log would be −∞).
pub const LAMBDA_FLOOR: f64 = 1e-12;

/// The values of every series for one sample, or `None` if any is not finite.
pub fn row(s: &Sample<2>) -> Option<[f32; SERIES_COUNT]> {
    let deg = |x: f64| x.to_degrees();
    let e = s.error_rad();
    let twin = match s.flags & crate::sample::flags::TWIN {
        0 => s.q_rad,
        _ => s.q_twin_rad,
    };
    let vals = [
        deg(s.q_rad[0]),
        deg(s.q_rad[1]),
        deg(s.qd_rad[0]),
        deg(s.qd_rad[1]),
        deg(e[0]),
        deg(e[1]),
        s.theta_hat_kg[0],
        s.theta_hat_kg[1],
        s.cond_w.max(1.0).log10(),
        s.lambda_min_w.max(LAMBDA_FLOOR).log10(),
        s.big_r[0],
        s.big_r[1],
        s.w_err[0],
        s.w_err[1],
        s.tau_nm[0],
        s.tau_nm[1],
        deg(twin[0]),
        deg(twin[1]),
    ];
    let mut out = [0.0f32; SERIES_COUNT];
    for (o, v) in out.iter_mut().zip(vals) {
        let v32 = v as f32;
        if !v32.is_finite() {
            return None;
        }
        *o = v32;
    }
    Some(out)
}

/// Where an epoch starts on the session timeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpochMark {
    pub epoch: u32,
    /// The sequence number (count of samples ever stored) of its first sample.
    pub first_seq: u64,
    /// Session time of its t = 0 (s).
    pub offset_s: f64,
}

/// One stored sample, as [`History::rows`] gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistoryRow {
    pub epoch: u32,
    pub t_epoch_s: f64,
    pub t_session_s: f64,
    /// Indexed by [`Series`].
    pub values: [f32; SERIES_COUNT],
}

/// `n` zeros written out, so their pages are resident from the start: `vec![0.0; n]`
/// maps zero pages lazily, and the window's memory would then grow for 10 minutes as the
/// history fills (about 50 MB), which reads as a leak. Written, it is flat from the start.
fn resident<T: Copy + Default>(n: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    // An opaque fill value: a zero fill could be turned back into a lazy zeroed map.
    v.resize(n, std::hint::black_box(T::default()));
    v
}

/// The ring buffers. Logical index 0 is the oldest stored sample.
pub struct History {
    t_s: Vec<f64>,
    values: Vec<Vec<f32>>,
    chunk_min: Vec<Vec<f32>>,
    chunk_max: Vec<Vec<f32>>,
    chunk_sum: Vec<Vec<f64>>,
    /// Physical index of the next write.
    head: usize,
    len: usize,
    /// Samples ever stored.
    seq: u64,
    epochs: VecDeque<EpochMark>,
    last_t_s: f64,
    dt_s: f64,
    /// Samples refused because a value was not finite.
    pub skipped_non_finite: u64,
}

impl Default for History {
    fn default() -> Self {
        Self::new(CAPACITY_SAMPLES)
    }
}

impl History {
    /// Preallocates `capacity` samples (rounded up to whole chunks).
    pub fn new(capacity: usize) -> Self {
        let cap = capacity.div_ceil(CHUNK).max(1) * CHUNK;
        let chunks = cap / CHUNK;
        Self {
            t_s: resident(cap),
            values: (0..SERIES_COUNT).map(|_| resident(cap)).collect(),
            chunk_min: (0..SERIES_COUNT).map(|_| resident(chunks)).collect(),
            chunk_max: (0..SERIES_COUNT).map(|_| resident(chunks)).collect(),
            chunk_sum: (0..SERIES_COUNT).map(|_| resident(chunks)).collect(),
            head: 0,
            len: 0,
            seq: 0,
            epochs: VecDeque::new(),
            last_t_s: 0.0,
            dt_s: 1e-3,
            skipped_non_finite: 0,
        }
    }

    pub fn capacity(&self) -> usize {
        self.t_s.len()
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The session time of the newest sample (s), or 0 when empty.
    pub fn latest_t_s(&self) -> f64 {
        if self.is_empty() { 0.0 } else { self.last_t_s }
    }

    /// The session time of the oldest stored sample (s).
    pub fn oldest_t_s(&self) -> f64 {
        if self.is_empty() { 0.0 } else { self.t_at(0) }
    }

    /// Drops every sample and epoch (capacity is kept).
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
        self.epochs.clear();
        self.last_t_s = 0.0;
    }

    /// The session time (s) of sample `k` of `epoch` (e.g. a gain change), if that epoch
    /// has started in the history.
    pub fn session_time_s(&self, epoch: u32, t_epoch_s: f64) -> Option<f64> {
        self.epochs
            .iter()
            .rev()
            .find(|m| m.epoch == epoch)
            .map(|m| m.offset_s + t_epoch_s)
    }

    /// The epoch starts still in the history, oldest first.
    pub fn epochs(&self) -> impl Iterator<Item = &EpochMark> {
        self.epochs.iter()
    }

    fn phys(&self, i: usize) -> usize {
        let cap = self.capacity();
        (self.head + cap - self.len + i) % cap
    }

    fn t_at(&self, i: usize) -> f64 {
        self.t_s[self.phys(i)]
    }

    /// Every stored sample with session time in `[t0_s, t1_s]` (of `epoch` only, if
    /// given), oldest first: its epoch, its time within the epoch and on the session
    /// timeline (s), and every series' value (display units, see [`Series`]).
    pub fn rows(
        &self,
        (t0_s, t1_s): (f64, f64),
        epoch: Option<u32>,
    ) -> impl Iterator<Item = HistoryRow> + '_ {
        let oldest_seq = self.seq - self.len as u64;
        let marks: Vec<EpochMark> = self.epochs.iter().copied().collect();
        self.segments()
            .into_iter()
            .filter_map(move |(a, b)| {
                let first_seq = oldest_seq + a as u64;
                let mark = *marks.iter().rev().find(|m| m.first_seq <= first_seq)?;
                if epoch.is_some_and(|e| e != mark.epoch) {
                    return None;
                }
                let i0 = self.lower_bound(a, b, t0_s);
                let i1 = self.lower_bound(i0, b, t1_s + 1e-12);
                Some((mark, i0, i1))
            })
            .flat_map(move |(mark, i0, i1)| {
                (i0..i1).map(move |i| {
                    let p = self.phys(i);
                    let mut values = [0.0f32; SERIES_COUNT];
                    for (k, v) in values.iter_mut().enumerate() {
                        *v = self.values[k][p];
                    }
                    HistoryRow {
                        epoch: mark.epoch,
                        t_epoch_s: self.t_s[p] - mark.offset_s,
                        t_session_s: self.t_s[p],
                        values,
                    }
                })
            })
    }

    /// The stored sample nearest to session time `t_s` (the crosshair's readout), or
    /// `None` when the history is empty.
    pub fn nearest_row(&self, t_s: f64) -> Option<HistoryRow> {
        if self.is_empty() || !t_s.is_finite() {
            return None;
        }
        let i = self.lower_bound(0, self.len, t_s);
        let at = |i: usize| self.t_at(i);
        let best = match i {
            0 => 0,
            i if i >= self.len => self.len - 1,
            i if (at(i) - t_s).abs() < (t_s - at(i - 1)).abs() => i,
            i => i - 1,
        };
        let t = at(best);
        self.rows((t, t), None).next()
    }

    /// The value of `series` at logical index `i`.
    pub fn value(&self, series: Series, i: usize) -> f32 {
        self.values[series as usize][self.phys(i)]
    }

    /// Stores one sample of `epoch`; returns false if it was refused (a non-finite value).
    pub fn push(&mut self, epoch: u32, dt_s: f64, s: &Sample<2>) -> bool {
        let Some(vals) = row(s) else {
            self.skipped_non_finite += 1;
            return false;
        };
        if self.epochs.back().is_none_or(|m| m.epoch != epoch) {
            let offset_s = if self.epochs.is_empty() {
                0.0
            } else {
                self.last_t_s + self.dt_s - s.t_s
            };
            self.epochs.push_back(EpochMark {
                epoch,
                first_seq: self.seq,
                offset_s,
            });
        }
        self.dt_s = dt_s;
        let offset_s = self.epochs.back().map_or(0.0, |m| m.offset_s);
        let t_s = offset_s + s.t_s;
        let cap = self.capacity();
        let p = self.head;
        self.t_s[p] = t_s;
        let c = p / CHUNK;
        let fresh_chunk = p.is_multiple_of(CHUNK);
        for (k, v) in vals.into_iter().enumerate() {
            self.values[k][p] = v;
            if fresh_chunk {
                self.chunk_min[k][c] = v;
                self.chunk_max[k][c] = v;
                self.chunk_sum[k][c] = f64::from(v);
            } else {
                self.chunk_min[k][c] = self.chunk_min[k][c].min(v);
                self.chunk_max[k][c] = self.chunk_max[k][c].max(v);
                self.chunk_sum[k][c] += f64::from(v);
            }
        }
        self.head = (p + 1) % cap;
        self.len = (self.len + 1).min(cap);
        self.seq += 1;
        self.last_t_s = t_s;
        // Forget epochs whose every sample has been overwritten (keep the oldest live one).
        let oldest_seq = self.seq - self.len as u64;
        while self.epochs.len() > 1 && self.epochs[1].first_seq <= oldest_seq {
            self.epochs.pop_front();
        }
        true
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::model::VecN;

    pub(in crate::gui::history) fn sample(k: u64, dt: f64, y: f64) -> Sample<2> {
        Sample {
            k,
            t_s: k as f64 * dt,
            q_rad: VecN::<2>::new(y.to_radians(), 0.0),
            cond_w: 10.0,
            lambda_min_w: 0.1,
            ..Sample::zero()
        }
    }

    #[test]
    fn ring_keeps_the_newest_samples_and_refuses_nan() {
        let mut h = History::new(128);
        for k in 0..300 {
            assert!(h.push(0, 1e-3, &sample(k, 1e-3, k as f64)));
        }
        assert_eq!(h.len(), 128);
        assert!((h.value(Series::Q1Deg, 0) - 172.0).abs() < 1e-3);
        assert!((h.latest_t_s() - 0.299).abs() < 1e-12);
        let mut bad = sample(300, 1e-3, 0.0);
        bad.tau_nm[1] = f64::NAN;
        assert!(!h.push(0, 1e-3, &bad));
        assert_eq!(h.len(), 128);
        assert_eq!(h.skipped_non_finite, 1);
    }

    #[test]
    fn decimation_keeps_extremes_and_bounds_the_point_count() {
        let mut h = History::new(100_000);
        for k in 0..100_000u64 {
            let y = if k == 54_321 {
                1000.0
            } else {
                (k as f64 * 0.01).sin()
            };
            h.push(0, 1e-3, &sample(k, 1e-3, y));
        }
        let mut out = Decimated::default();
        h.decimate_band(Series::Q1Deg, (0.0, 100.0), (500, 1), 0.0, &mut out);
        // One column each; a sample on a column boundary may split one column.
        assert!(out.band.len() <= 500 + 25, "{} columns", out.band.len());
        let max = out.band.iter().map(|b| b.hi).fold(f32::MIN, f32::max);
        assert!((max - 1000.0).abs() < 1e-3, "the spike survives: {max}");
        assert!(
            out.band.windows(2).all(|w| w[0].t_s <= w[1].t_s),
            "time ordered"
        );
    }

    #[test]
    fn the_nearest_row_is_the_sample_closest_in_time_across_epochs() {
        let mut h = History::new(1024);
        for k in 0..100 {
            h.push(0, 1e-3, &sample(k, 1e-3, k as f64));
        }
        for k in 0..50 {
            h.push(1, 1e-3, &sample(k, 1e-3, 1000.0 + k as f64));
        }
        let r = h.nearest_row(0.0426).expect("a row");
        assert!((r.t_session_s - 0.043).abs() < 1e-12, "{}", r.t_session_s);
        assert_eq!(r.values[Series::Q1Deg as usize], 43.0);
        let r = h.nearest_row(0.1024).expect("a row");
        assert_eq!((r.epoch, r.values[Series::Q1Deg as usize]), (1, 1002.0));
        assert_eq!(h.nearest_row(-5.0).map(|r| r.t_session_s), Some(0.0));
        assert!(h.nearest_row(99.0).is_some_and(|r| r.epoch == 1));
        assert!(h.nearest_row(f64::NAN).is_none());
        assert!(History::new(64).nearest_row(0.0).is_none());
    }

    #[test]
    fn a_new_epoch_continues_the_timeline_in_its_own_segment() {
        let mut h = History::new(1024);
        for k in 0..100 {
            h.push(0, 1e-3, &sample(k, 1e-3, 1.0));
        }
        for k in 0..50 {
            h.push(1, 1e-3, &sample(k, 1e-3, 2.0));
        }
        let t1 = h.session_time_s(1, 0.0).expect("epoch 1 known");
        assert!((t1 - 0.1).abs() < 1e-12, "{t1}");
        let mut out = Decimated::default();
        h.decimate_band(Series::Q1Deg, (0.0, 1.0), (100, 1), 0.0, &mut out);
        assert_eq!(out.segments.len(), 2);
        assert_eq!(out.band.len(), 150);
    }
}
