//! A finished sweep as the panel shows it: the ranked points, their grid (for the heat
//! map), the live gains it started from (run as the baseline), and the full gain set of
//! any point (what "Apply to live run" sends).

use crate::control::{GainId, Gains};
use crate::numfmt::num;
use crate::sweep::{Objective, PointSummary, Row, Vary, rank};
use std::collections::HashMap;

/// What the plots colour or draw: the objective or one metric column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shown {
    Objective,
    Metric(usize),
}

impl Shown {
    pub fn label(self, objective: &Objective) -> String {
        match self {
            Shown::Objective => format!("objective ({objective})"),
            Shown::Metric(i) => crate::sweep::METRICS[i].to_string(),
        }
    }
}

/// A ranked sweep and what it started from.
#[derive(Debug, Clone)]
pub struct SweepResult {
    pub names: Vec<String>,
    pub axes: Vec<Vary>,
    /// Each axis's grid values, in order.
    pub grid: Vec<Vec<f64>>,
    pub log: Vec<bool>,
    pub objective: Objective,
    /// In rank order.
    pub points: Vec<PointSummary>,
    pub rows: Vec<Row>,
    /// The live gains with the same seeds.
    pub baseline: Option<PointSummary>,
    /// The gains the sweep started from, and the axes' values in them.
    pub base_gains: Gains<2>,
    pub live_values: Vec<f64>,
    /// The scenario's rate when the sweep started (a later change makes the results stale).
    pub rate_hz: f64,
    pub duration_s: f64,
    pub missing: usize,
    pub elapsed_s: f64,
    pub threads: usize,
    index: HashMap<Vec<u64>, usize>,
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|x| x.to_bits()).collect()
}

impl SweepResult {
    /// Ranks the rows and indexes the points by their values.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        axes: Vec<Vary>,
        grid: Vec<Vec<f64>>,
        log: Vec<bool>,
        objective: Objective,
        mut rows: Vec<Row>,
        mut baseline: Vec<Row>,
        base_gains: Gains<2>,
        live_values: Vec<f64>,
        rate_hz: f64,
        duration_s: f64,
        missing: usize,
        elapsed_s: f64,
        threads: usize,
    ) -> Self {
        let points = rank(&mut rows, &objective);
        let baseline = rank(&mut baseline, &objective).into_iter().next();
        let index = points
            .iter()
            .enumerate()
            .map(|(i, p)| (bits(&p.values), i))
            .collect();
        SweepResult {
            names: axes.iter().map(|a| a.name.clone()).collect(),
            axes,
            grid,
            log,
            objective,
            points,
            rows,
            baseline,
            base_gains,
            live_values,
            rate_hz,
            duration_s,
            missing,
            elapsed_s,
            threads,
            index,
        }
    }

    /// The point at grid indices (one per axis), if it ran.
    pub fn point_at(&self, cell: &[usize]) -> Option<usize> {
        let values: Vec<f64> = cell
            .iter()
            .zip(&self.grid)
            .map(|(&i, g)| g.get(i).copied().unwrap_or(f64::NAN))
            .collect();
        self.index.get(&bits(&values)).copied()
    }

    /// A point's grid cell (column, row) in a two-gain sweep.
    pub fn cell_of(&self, p: &PointSummary) -> Option<(usize, usize)> {
        let find = |axis: usize| {
            self.grid[axis]
                .iter()
                .position(|v| v.to_bits() == p.values[axis].to_bits())
        };
        Some((find(0)?, find(1)?))
    }

    /// The axes' values in a gain set (the first entry for `gamma`), NaN where absent.
    pub fn values_in(&self, gains: &Gains<2>) -> Vec<f64> {
        self.axes
            .iter()
            .map(|a| {
                a.targets
                    .first()
                    .and_then(|&id| gains.get(id))
                    .unwrap_or(f64::NAN)
            })
            .collect()
    }

    /// Where the axes' `values` (the live gains) sit on the heat map (cell coordinates),
    /// if inside the ranges.
    pub fn live_cell(&self, values: &[f64]) -> Option<(f64, f64)> {
        let at = |axis: usize| -> Option<f64> {
            let g = &self.grid[axis];
            let v = *values.get(axis)?;
            let (lo, hi) = (*g.first()?, *g.last()?);
            let f = |x: f64| if self.log[axis] { x.ln() } else { x };
            if g.len() < 2 || !(lo..=hi).contains(&v) {
                return None;
            }
            Some((f(v) - f(lo)) / (f(hi) - f(lo)) * (g.len() - 1) as f64 + 0.5)
        };
        Some((at(0)?, at(1)?))
    }

    /// The value the plots show for a point.
    pub fn shown(&self, p: &PointSummary, shown: Shown) -> Option<f64> {
        let v = match shown {
            Shown::Objective => p.objective,
            Shown::Metric(i) => p.metrics[i],
        }?;
        v.is_finite().then_some(v)
    }

    /// The finite range of the shown value over the points.
    pub fn shown_range(&self, shown: Shown) -> (f64, f64) {
        let vals = self.points.iter().filter_map(|p| self.shown(p, shown));
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
    }

    /// "omega1 = 4, kr1 = 2".
    pub fn setting(&self, values: &[f64]) -> String {
        self.names
            .iter()
            .zip(values)
            .map(|(n, v)| format!("{n} = {}", num(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The whole gain set a point ran with.
    pub fn gains_of(&self, p: &PointSummary) -> Gains<2> {
        let mut g = self.base_gains;
        for (axis, &v) in self.axes.iter().zip(&p.values) {
            for &id in &axis.targets {
                // The point ran, so its values are valid; a rejected one is never applied.
                let _ = g.set(id, v);
            }
        }
        g
    }

    /// The entries where a point's gains differ from `live`: what Apply sends.
    pub fn changes_from(&self, p: &PointSummary, live: &Gains<2>) -> Vec<(GainId, f64)> {
        let g = self.gains_of(p);
        g.entries()
            .into_iter()
            .filter(|&(id, v)| live.get(id) != Some(v))
            .collect()
    }
}
