//! The reference's traces for the ghost lines: every plotted series as bucket means over
//! the reference's epoch, at most [`GHOST_BUCKETS`] buckets however long it ran, so a
//! pinned 10-minute epoch costs about a megabyte and draws in about a column per pixel.

use crate::gui::history::{SERIES_COUNT, Series};
use egui_plot::PlotPoint;

/// Buckets per reference (20 ms each for 10 minutes, the sample itself below 12 s).
pub const GHOST_BUCKETS: usize = 30_000;

/// Bucket means of every series on the reference's run time.
#[derive(Debug, Clone, Default)]
pub struct Ghost {
    /// Each bucket's mean run time (s), increasing.
    t_s: Vec<f64>,
    /// Each bucket's means, indexed by [`Series`].
    values: Vec<[f32; SERIES_COUNT]>,
}

impl Ghost {
    /// From rows of (run time s, series values) in time order, `len` of them at most
    /// (to choose the bucket size up front).
    pub fn from_rows(len: usize, rows: impl Iterator<Item = (f64, [f32; SERIES_COUNT])>) -> Self {
        let per = len.div_ceil(GHOST_BUCKETS).max(1);
        let mut ghost = Ghost {
            t_s: Vec::with_capacity(len.div_ceil(per)),
            values: Vec::with_capacity(len.div_ceil(per)),
        };
        let (mut n, mut t_sum, mut sums) = (0usize, 0.0f64, [0.0f64; SERIES_COUNT]);
        let mut flush = |n: &mut usize, t_sum: &mut f64, sums: &mut [f64; SERIES_COUNT]| {
            if *n == 0 {
                return;
            }
            let mut means = [0.0f32; SERIES_COUNT];
            for (m, s) in means.iter_mut().zip(sums.iter()) {
                *m = (*s / *n as f64) as f32;
            }
            ghost.t_s.push(*t_sum / *n as f64);
            ghost.values.push(means);
            (*n, *t_sum, *sums) = (0, 0.0, [0.0; SERIES_COUNT]);
        };
        for (t, v) in rows {
            n += 1;
            t_sum += t;
            for (s, x) in sums.iter_mut().zip(v) {
                *s += f64::from(x);
            }
            if n == per {
                flush(&mut n, &mut t_sum, &mut sums);
            }
        }
        flush(&mut n, &mut t_sum, &mut sums);
        ghost
    }

    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Run time of the last bucket (s).
    pub fn end_s(&self) -> f64 {
        self.t_s.last().copied().unwrap_or(0.0)
    }

    /// The series over run time `[t0_s, t1_s]`, shifted by `offset_s` onto the plots'
    /// time axis, as at most about `columns` points (means of neighbouring buckets).
    pub fn points(
        &self,
        series: Series,
        (t0_s, t1_s): (f64, f64),
        offset_s: f64,
        columns: usize,
        out: &mut Vec<PlotPoint>,
    ) {
        out.clear();
        let i0 = self.t_s.partition_point(|&t| t < t0_s);
        let i1 = self.t_s.partition_point(|&t| t <= t1_s);
        if i1 <= i0 {
            return;
        }
        let k = series as usize;
        let step = (i1 - i0).div_ceil(columns.max(1)).max(1);
        for start in (i0..i1).step_by(step) {
            let end = (start + step).min(i1);
            let n = (end - start) as f64;
            let t = self.t_s[start..end].iter().sum::<f64>() / n;
            let v = self.values[start..end]
                .iter()
                .map(|v| f64::from(v[k]))
                .sum::<f64>()
                / n;
            out.push(PlotPoint::new(t + offset_s, v));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(n: usize) -> impl Iterator<Item = (f64, [f32; SERIES_COUNT])> {
        (0..n).map(|i| {
            let mut v = [0.0f32; SERIES_COUNT];
            v[Series::M2Kg as usize] = if i % 2 == 0 { 2.0 } else { 4.0 };
            (i as f64 * 1e-3, v)
        })
    }

    #[test]
    fn a_long_reference_is_bucketed_and_a_chattering_series_draws_as_its_mean() {
        let g = Ghost::from_rows(600_000, rows(600_000));
        assert!(g.t_s.len() <= GHOST_BUCKETS, "{}", g.t_s.len());
        let mut out = Vec::new();
        g.points(Series::M2Kg, (10.0, 20.0), 5.0, 400, &mut out);
        assert!(out.len() <= 400 && out.len() >= 200, "{}", out.len());
        assert!(out.iter().all(|p| (p.y - 3.0).abs() < 1e-6));
        assert!((out[0].x - 15.0).abs() < 0.05, "{}", out[0].x);
    }

    #[test]
    fn a_short_reference_keeps_every_sample() {
        let g = Ghost::from_rows(1000, rows(1000));
        assert_eq!(g.t_s.len(), 1000);
        let mut out = Vec::new();
        g.points(Series::M2Kg, (0.0, 0.0105), 0.0, 100, &mut out);
        assert_eq!(out.len(), 11);
        assert_eq!(out[1].y, 4.0);
    }
}
