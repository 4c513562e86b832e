//! Decimation for drawing: per pixel column, the min and max of a series (its envelope)
//! and its moving mean, from the chunk aggregates of the [`History`], so the cost of a
//! frame depends on the plot's width, not on how much history it shows.
//!
//! Reads the ring only; one output per epoch segment, so a reset never joins two epochs.

use super::{CHUNK, History, Series};
use egui_plot::PlotPoint;
use std::ops::Range;

/// One column of an envelope: its time and the min and max of the series in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandPoint {
    pub t_s: f64,
    pub lo: f32,
    pub hi: f32,
}

/// One epoch's stretch of a [`Decimated`] series.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Its columns in [`Decimated::band`].
    pub band: Range<usize>,
    /// Its points in [`Decimated::mean`].
    pub mean: Range<usize>,
    /// Whether its band holds raw samples (`lo == hi`, drawn as a thin line, not as an
    /// area). Each epoch decides for itself: the last sample or two of an older epoch at
    /// the view's edge never turn a newer epoch's envelope into a line at its minimum.
    pub raw: bool,
}

/// A series decimated for drawing as a light min/max envelope with its moving mean on top.
#[derive(Debug, Default, Clone)]
pub struct Decimated {
    /// Per pixel column (or per sample when zoomed in so far that columns hold at most
    /// one or two samples, then `lo == hi`): the envelope.
    pub band: Vec<BandPoint>,
    /// The moving mean, one point per column (or per sample).
    pub mean: Vec<PlotPoint>,
    /// Per epoch segment, its ranges in `band` and `mean`, and how its band is drawn.
    pub segments: Vec<Segment>,
    /// Whether every segment holds raw samples (zoomed in throughout).
    pub raw: bool,
    /// The window the mean was taken over (s): the asked-for one, or one column when a
    /// column is wider than that.
    pub mean_window_s: f64,
}

impl Decimated {
    pub fn clear(&mut self) {
        self.band.clear();
        self.mean.clear();
        self.segments.clear();
        self.raw = false;
        self.mean_window_s = 0.0;
    }

    /// Points handed to the plot (envelope columns count twice).
    pub fn points(&self) -> usize {
        2 * self.band.len() + self.mean.len()
    }
}

impl History {
    /// The first logical index in `[lo, hi)` whose time is `>= t`.
    pub(super) fn lower_bound(&self, mut lo: usize, mut hi: usize, t: f64) -> usize {
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.t_at(mid) < t {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The logical index ranges of each epoch segment, oldest first.
    pub(super) fn segments(&self) -> Vec<(usize, usize)> {
        let oldest_seq = self.seq - self.len as u64;
        let mut out = Vec::with_capacity(self.epochs.len());
        for (j, m) in self.epochs.iter().enumerate() {
            let start = m.first_seq.max(oldest_seq) - oldest_seq;
            let end = self
                .epochs
                .get(j + 1)
                .map_or(self.len as u64, |n| n.first_seq - oldest_seq);
            if end > start {
                out.push((start as usize, end as usize));
            }
        }
        out
    }

    /// Min and max of `series` over logical `[a, b)`, using chunk aggregates where whole
    /// chunks lie inside.
    fn min_max(&self, k: usize, a: usize, b: usize) -> (f32, f32) {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        let mut i = a;
        while i < b {
            let p = self.phys(i);
            if p.is_multiple_of(CHUNK) && i + CHUNK <= b {
                let c = p / CHUNK;
                lo = lo.min(self.chunk_min[k][c]);
                hi = hi.max(self.chunk_max[k][c]);
                i += CHUNK;
            } else {
                let v = self.values[k][p];
                lo = lo.min(v);
                hi = hi.max(v);
                i += 1;
            }
        }
        (lo, hi)
    }

    /// The sum of `series` over logical `[a, b)`, from chunk sums where whole chunks lie
    /// inside: the range is at most two contiguous physical pieces (the ring wraps once),
    /// each summed as head samples, whole chunks, tail samples.
    fn sum(&self, k: usize, a: usize, b: usize) -> f64 {
        if b <= a {
            return 0.0;
        }
        let cap = self.capacity();
        let start = self.phys(a);
        let n = b - a;
        let first = (start, (start + n).min(cap));
        let second = (0, (start + n).saturating_sub(cap));
        let values = &self.values[k];
        let sum_samples = |p0: usize, p1: usize| -> f64 {
            values[p0..p1].iter().map(|&v| f64::from(v)).sum::<f64>()
        };
        let mut total = 0.0;
        for (p0, p1) in [first, second] {
            if p1 <= p0 {
                continue;
            }
            // A whole chunk inside the range holds only live samples: the chunk being
            // overwritten straddles the head, which is never inside a logical range.
            let c0 = p0.next_multiple_of(CHUNK).min(p1);
            let c1 = (p1 / CHUNK * CHUNK).max(c0);
            total += sum_samples(p0, c0);
            total += self.chunk_sum[k][c0 / CHUNK..c1 / CHUNK]
                .iter()
                .sum::<f64>();
            total += sum_samples(c1, p1);
        }
        total
    }

    /// The mean of `series` over the samples of segment `[a, b)` within `t_s ± half_s`,
    /// at the middle time of those samples (so a window cut short at either end of the
    /// data stays centred on what it averages).
    fn mean_around(&self, k: usize, (a, b): (usize, usize), t_s: f64, half_s: f64) -> PlotPoint {
        let i0 = self.lower_bound(a, b, t_s - half_s);
        let i1 = self.lower_bound(i0, b, t_s + half_s).max(i0 + 1).min(b);
        let i0 = i0.min(i1 - 1);
        let t = 0.5 * (self.t_at(i0) + self.t_at(i1 - 1));
        PlotPoint::new(t, self.sum(k, i0, i1) / (i1 - i0) as f64)
    }

    /// Fills `out` with `series` over `[x0_s, x1_s]` as an envelope (min and max per
    /// column, `columns` of them) and a moving mean over `mean_window_s`, taken
    /// `mean_per_column` times per column, each centred on its point (over a mean column's
    /// width, if that is wider). Zoomed in to at most two samples per column, the envelope
    /// is the samples themselves and the mean is taken around each of them.
    pub fn decimate_band(
        &self,
        series: Series,
        (x0_s, x1_s): (f64, f64),
        (columns, mean_per_column): (usize, usize),
        mean_window_s: f64,
        out: &mut Decimated,
    ) {
        out.clear();
        if self.is_empty() || x1_s <= x0_s {
            return;
        }
        let k = series as usize;
        let columns = columns.max(1);
        let col_w = (x1_s - x0_s) / columns as f64;
        let window_s = mean_window_s.max(0.0);
        for (a, b) in self.segments() {
            let i0 = self.lower_bound(a, b, x0_s).saturating_sub(1).max(a);
            let i1 = (self.lower_bound(a, b, x1_s) + 1).min(b);
            if i1 <= i0 {
                continue;
            }
            let (band_start, mean_start) = (out.band.len(), out.mean.len());
            let raw = i1 - i0 <= 2 * columns;
            if raw {
                out.mean_window_s = out.mean_window_s.max(window_s);
                for i in i0..i1 {
                    let p = self.phys(i);
                    let (t, v) = (self.t_s[p], self.values[k][p]);
                    out.band.push(BandPoint {
                        t_s: t,
                        lo: v,
                        hi: v,
                    });
                    out.mean
                        .push(self.mean_around(k, (a, b), t, 0.5 * window_s));
                }
            } else {
                let mean_cols = columns * mean_per_column.max(1);
                let mean_w = (x1_s - x0_s) / mean_cols as f64;
                let half_s = 0.5 * window_s.max(mean_w);
                out.mean_window_s = out.mean_window_s.max(window_s.max(mean_w));
                let (t_first, t_last) = (self.t_at(i0), self.t_at(i1 - 1));
                let c0 = ((t_first - x0_s) / mean_w).floor().max(0.0) as usize;
                let c1 = (((t_last - x0_s) / mean_w).ceil().max(0.0) as usize).min(mean_cols);
                for c in c0..c1 {
                    let t = (x0_s + (c as f64 + 0.5) * mean_w).clamp(t_first, t_last);
                    out.mean.push(self.mean_around(k, (a, b), t, half_s));
                }
                let mut i = i0;
                // Columns by index, so a sample on a column's edge never makes a column
                // of its own.
                // The samples just outside the range join the first and last columns.
                let mut col = ((self.t_at(i) - x0_s) / col_w).floor().max(0.0);
                let last_col = columns as f64 - 1.0;
                while i < i1 {
                    let col_end = if col >= last_col {
                        f64::INFINITY
                    } else {
                        x0_s + (col + 1.0) * col_w
                    };
                    col += 1.0;
                    let j = self.lower_bound(i, i1, col_end);
                    if j == i {
                        continue;
                    }
                    let (lo, hi) = self.min_max(k, i, j);
                    let t = 0.5 * (self.t_at(i) + self.t_at(j - 1));
                    out.band.push(BandPoint { t_s: t, lo, hi });
                    i = j;
                }
            }
            out.segments.push(Segment {
                band: band_start..out.band.len(),
                mean: mean_start..out.mean.len(),
                raw,
            });
        }
        out.raw = !out.segments.is_empty() && out.segments.iter().all(|s| s.raw);
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::sample;
    use super::*;

    /// A square wave of ±1 around `offset` (a chattering signal), alternating each sample.
    fn chattering(h: &mut History, n: u64, offset: f64) {
        for k in 0..n {
            let y = offset + if k % 2 == 0 { 1.0 } else { -1.0 };
            h.push(0, 1e-3, &sample(k, 1e-3, y));
        }
    }

    #[test]
    fn the_envelope_holds_the_extremes_and_the_mean_the_average() {
        let mut h = History::new(100_000);
        chattering(&mut h, 100_000, 5.0);
        let mut out = Decimated::default();
        h.decimate_band(Series::Q1Deg, (10.0, 30.0), (400, 1), 0.1, &mut out);
        assert!(!out.raw);
        assert!(out.band.len() <= 402, "{} columns", out.band.len());
        assert!(
            out.band.len().abs_diff(out.mean.len()) <= 2,
            "{} {}",
            out.band.len(),
            out.mean.len()
        );
        for (b, m) in out.band.iter().zip(&out.mean) {
            assert!(
                (b.lo - 4.0).abs() < 1e-3 && (b.hi - 6.0).abs() < 1e-3,
                "{b:?}"
            );
            assert!((m.y - 5.0).abs() < 0.02, "mean {} at {}", m.y, m.x);
        }
        assert!((out.mean_window_s - 0.1).abs() < 1e-12);
    }

    /// The samples' own min and max in `[t0, t1)` of one epoch, by brute force.
    fn brute_min_max(h: &History, (a, b): (usize, usize), t0: f64, t1: f64) -> (f32, f32) {
        (a..b)
            .filter(|&i| h.t_at(i) >= t0 && h.t_at(i) < t1)
            .map(|i| h.value(Series::Q1Deg, i))
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    }

    #[test]
    fn after_a_reset_the_new_epochs_envelope_is_the_samples_min_and_max_per_column() {
        // Ten minutes of a quiet epoch, a reset, then 20 s of a signal chattering from
        // -16 to +26 every 64 samples (the report's τ2). The view shows the new epoch and
        // the last sample of the old one at its left edge.
        let mut h = History::new(700_000);
        for k in 0..600_000u64 {
            h.push(0, 1e-3, &sample(k, 1e-3, 0.5));
        }
        for k in 0..20_000u64 {
            let y = if (k / 64) % 2 == 0 { 26.0 } else { -16.0 };
            h.push(1, 1e-3, &sample(k, 1e-3, y));
        }
        let t_reset = h.session_time_s(1, 0.0).expect("epoch 1");
        let columns = 300;
        let (x0, x1) = (t_reset - 0.0005, t_reset + 20.0);
        let mut out = Decimated::default();
        h.decimate_band(Series::Q1Deg, (x0, x1), (columns, 1), 0.1, &mut out);
        assert_eq!(out.segments.len(), 2, "both epochs are in view");
        let (old, new) = (&out.segments[0], &out.segments[1]);
        assert!(old.raw, "the old epoch's edge sample is raw");
        assert!(
            !new.raw,
            "the new epoch is an envelope from its first column"
        );
        assert!(!out.raw, "not every segment is raw");
        let segs = h.segments();
        let col_w = (x1 - x0) / columns as f64;
        let band = &out.band[new.band.clone()];
        assert!(band.len() >= columns - 2, "{} columns", band.len());
        for b in band {
            let col = ((b.t_s - x0) / col_w).floor();
            let (t0, t1) = (x0 + col * col_w, x0 + (col + 1.0) * col_w);
            let (lo, hi) = brute_min_max(&h, segs[1], t0, t1);
            assert!(
                b.lo <= lo && b.hi >= hi && b.lo >= -16.001 && b.hi <= 26.001,
                "column at {}: drawn [{}, {}], samples [{lo}, {hi}]",
                b.t_s,
                b.lo,
                b.hi
            );
        }
        // A column spans 67 samples, so every one holds both levels.
        assert!(
            band.iter()
                .all(|b| (b.lo + 16.0).abs() < 1e-3 && (b.hi - 26.0).abs() < 1e-3)
        );
    }

    #[test]
    fn a_column_wider_than_the_window_takes_the_mean_over_the_column() {
        let mut h = History::new(100_000);
        chattering(&mut h, 100_000, 0.0);
        let mut out = Decimated::default();
        h.decimate_band(Series::Q1Deg, (0.0, 100.0), (100, 1), 0.1, &mut out);
        assert!(
            (out.mean_window_s - 1.0).abs() < 1e-9,
            "{}",
            out.mean_window_s
        );
    }

    #[test]
    fn zoomed_in_the_band_is_the_samples_and_the_mean_is_per_sample() {
        let mut h = History::new(10_000);
        chattering(&mut h, 10_000, 2.0);
        let mut out = Decimated::default();
        h.decimate_band(Series::Q1Deg, (5.0, 5.1), (400, 1), 0.02, &mut out);
        assert!(out.raw);
        assert!(out.band.iter().all(|b| b.lo == b.hi));
        assert!(
            out.mean.iter().all(|m| (m.y - 2.0).abs() < 0.1),
            "{:?}",
            out.mean
        );
    }

    #[test]
    fn the_mean_of_a_ramp_rises_steadily() {
        let mut h = History::new(100_000);
        for k in 0..3000u64 {
            h.push(0, 1e-3, &sample(k, 1e-3, k as f64 * 0.01));
        }
        let mut out = Decimated::default();
        h.decimate_band(Series::Q1Deg, (0.0, 20.0), (94, 1), 0.0, &mut out);
        let ys: Vec<f64> = out.mean.iter().map(|p| p.y).collect();
        let ts: Vec<f64> = out.mean.iter().map(|p| p.x).collect();
        assert!(ys.windows(2).all(|w| w[1] > w[0]), "{ys:?} at {ts:?}");
        for (t, y) in ts.iter().zip(&ys) {
            assert!((y - t * 10.0).abs() < 0.2, "{y} at {t}");
        }
    }

    #[test]
    fn sums_from_chunks_match_sums_of_samples_across_the_wrap() {
        let mut h = History::new(640);
        for k in 0..1000u64 {
            h.push(0, 1e-3, &sample(k, 1e-3, (k % 97) as f64));
        }
        let k = Series::Q1Deg as usize;
        for (a, b) in [
            (0, 640),
            (3, 600),
            (100, 101),
            (359, 361),
            (0, 1),
            (250, 639),
        ] {
            let brute: f64 = (a..b).map(|i| f64::from(h.value(Series::Q1Deg, i))).sum();
            let fast = h.sum(k, a, b);
            assert!(
                (fast - brute).abs() < 1e-6 * brute.abs().max(1.0),
                "[{a}, {b}): {fast} vs {brute}"
            );
        }
    }
}
