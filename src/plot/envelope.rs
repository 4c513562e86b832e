//! Many samples drawn honestly in few pixels: a series reduced to its least and greatest
//! value per pixel column (its envelope), so a spike or a chattering band stays as wide
//! as it is, where keeping every Nth sample would drop it. Pure.

/// One pixel column of an envelope: its centre and the range of the samples in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Column {
    pub x: f64,
    pub min: f64,
    pub max: f64,
}

/// The envelope of `points` over `columns` equal columns from `x0` to `x1`, split into
/// runs of adjacent columns that hold samples: a column with none (a gap in the data)
/// ends a run, so the drawing does not bridge it. Points outside `[x0, x1]` and
/// non-finite values are left out.
pub fn envelope(
    points: impl IntoIterator<Item = (f64, f64)>,
    x0: f64,
    x1: f64,
    columns: usize,
) -> Vec<Vec<Column>> {
    let span = x1 - x0;
    if columns == 0 || span.is_nan() || span <= 0.0 {
        return Vec::new();
    }
    let width = span / columns as f64;
    let mut cells: Vec<Option<(f64, f64)>> = vec![None; columns];
    for (x, y) in points {
        if !(x.is_finite() && y.is_finite()) || x < x0 || x > x1 {
            continue;
        }
        let c = (((x - x0) / width) as usize).min(columns - 1);
        cells[c] = Some(match cells[c] {
            Some((lo, hi)) => (lo.min(y), hi.max(y)),
            None => (y, y),
        });
    }
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (c, cell) in cells.into_iter().enumerate() {
        match cell {
            Some((min, max)) => run.push(Column {
                x: x0 + (c as f64 + 0.5) * width,
                min,
                max,
            }),
            None if !run.is_empty() => runs.push(std::mem::take(&mut run)),
            None => {}
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_spike_among_many_samples_keeps_its_height() {
        // 100 000 samples of zero with one spike of 5, into 100 columns: every-Nth-sample
        // decimation (N = 1000) would miss it.
        let pts = (0..100_000).map(|i| (i as f64, if i == 12_345 { 5.0 } else { 0.0 }));
        let runs = envelope(pts, 0.0, 100_000.0, 100);
        assert_eq!(runs.len(), 1);
        let cols = &runs[0];
        assert_eq!(cols.len(), 100);
        let highest = cols.iter().map(|c| c.max).fold(f64::MIN, f64::max);
        assert_eq!(highest, 5.0);
        assert_eq!(cols.iter().filter(|c| c.max > 0.0).count(), 1);
        assert!(cols.iter().all(|c| c.min == 0.0));
    }

    #[test]
    fn a_chattering_signal_is_a_band_and_a_gap_splits_the_runs() {
        // ±1 alternating each sample, with no samples in x ∈ [40, 60).
        let pts = (0..100)
            .filter(|i| !(40..60).contains(i))
            .map(|i| (i as f64, if i % 2 == 0 { 1.0 } else { -1.0 }));
        let runs = envelope(pts, 0.0, 100.0, 10);
        assert_eq!(runs.len(), 2, "{runs:?}");
        assert_eq!(runs[0].len(), 4);
        assert_eq!(runs[1].len(), 4);
        for c in runs.iter().flatten() {
            assert_eq!((c.min, c.max), (-1.0, 1.0));
        }
        assert_eq!(runs[1][0].x, 65.0);
    }

    #[test]
    fn non_finite_values_and_an_empty_span_are_left_out() {
        let pts = vec![(0.5, f64::NAN), (1.5, 2.0), (f64::INFINITY, 1.0)];
        let runs = envelope(pts.clone(), 0.0, 2.0, 2);
        assert_eq!(
            runs,
            vec![vec![Column {
                x: 1.5,
                min: 2.0,
                max: 2.0
            }]]
        );
        assert!(envelope(pts, 1.0, 1.0, 10).is_empty());
    }
}
