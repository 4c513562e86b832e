//! The points of a sweep: the Cartesian product of the axes' values, or a seeded Latin
//! hypercube inside them, and the share of one shard (`--shard K/N`: every N-th point
//! from K). Every shard generates the same list, so the shards together are the sweep.

use super::vary::{Vary, VaryError};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The most points one sweep may have.
pub const MAX_POINTS: usize = 10_000_000;

/// One point: a value per axis, in the order of the `--vary` arguments.
pub type Point = Vec<f64>;

/// The grid: every combination of the axes' values, the last axis changing fastest.
pub fn grid(axes: &[Vary]) -> Result<Vec<Point>, VaryError> {
    let values: Vec<Vec<f64>> = axes
        .iter()
        .map(Vary::grid_values)
        .collect::<Result<_, _>>()?;
    let total = values
        .iter()
        .try_fold(1usize, |n, v| n.checked_mul(v.len()))
        .filter(|n| *n <= MAX_POINTS);
    let Some(total) = total else {
        return Err(VaryError {
            text: axes
                .iter()
                .map(|a| a.to_string())
                .collect::<Vec<_>>()
                .join(" --vary "),
            message: format!(
                "the grid has more than {MAX_POINTS} points; use fewer values or --samples N"
            ),
        });
    };
    let mut points = Vec::with_capacity(total);
    for mut i in 0..total {
        let mut p = vec![0.0; values.len()];
        for (axis, v) in values.iter().enumerate().rev() {
            p[axis] = v[i % v.len()];
            i /= v.len();
        }
        points.push(p);
    }
    Ok(points)
}

/// `n` Latin-hypercube points drawn with `seed`: each axis is cut into `n` equal strata
/// (in log for a log range) and every stratum holds exactly one point.
pub fn latin_hypercube(axes: &[Vary], n: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut columns: Vec<Vec<f64>> = Vec::with_capacity(axes.len());
    for axis in axes {
        let mut strata: Vec<usize> = (0..n).collect();
        strata.shuffle(&mut rng);
        columns.push(
            strata
                .into_iter()
                .map(|s| axis.at_fraction((s as f64 + rng.random::<f64>()) / n as f64))
                .collect(),
        );
    }
    (0..n)
        .map(|i| columns.iter().map(|c| c[i]).collect())
        .collect()
}

/// One shard of a sweep: `index` of `count`, counted from 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `K/N` with 0 ≤ K < N.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || {
            format!(
                "--shard {text}: expected K/N with 0 <= K < N, e.g. 0/4 … 3/4 (K counts from 0, as SLURM_ARRAY_TASK_ID does with --array=0-3)"
            )
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether point `i` of the whole sweep is this shard's.
    pub fn holds(self, i: usize) -> bool {
        i % self.count == self.index
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes(texts: &[&str]) -> Vec<Vary> {
        texts.iter().map(|t| Vary::parse(t).expect(t)).collect()
    }

    #[test]
    fn the_grid_is_the_cartesian_product_last_axis_fastest() {
        let g = grid(&axes(&["omega1=4,40", "kr1=1..3:3"])).expect("grid");
        assert_eq!(
            g,
            vec![
                vec![4.0, 1.0],
                vec![4.0, 2.0],
                vec![4.0, 3.0],
                vec![40.0, 1.0],
                vec![40.0, 2.0],
                vec![40.0, 3.0],
            ]
        );
        assert_eq!(grid(&[]).expect("no axes"), vec![Vec::<f64>::new()]);
    }

    #[test]
    fn a_grid_past_the_limit_is_refused() {
        let e = grid(&axes(&["kr1=1..2:10000", "kr2=1..2:10000"])).expect_err("too big");
        assert!(e.message.contains("more than"), "{e}");
    }

    #[test]
    fn latin_hypercube_puts_one_point_in_every_stratum_and_repeats_with_its_seed() {
        let a = axes(&["kr1=0..10", "kappa_s=0.001..1:log", "baseline_kr1=0,1"]);
        let n = 20;
        let p = latin_hypercube(&a, n, 7);
        assert_eq!(p.len(), n);
        let mut lin: Vec<usize> = p
            .iter()
            .map(|x| (x[0] / 10.0 * n as f64) as usize)
            .collect();
        lin.sort();
        assert_eq!(
            lin,
            (0..n).collect::<Vec<_>>(),
            "one point per linear stratum"
        );
        let mut log: Vec<usize> = p
            .iter()
            .map(|x| ((x[1].log10() + 3.0) / 3.0 * n as f64) as usize)
            .collect();
        log.sort();
        assert_eq!(
            log,
            (0..n).collect::<Vec<_>>(),
            "one point per decade stratum"
        );
        let ones = p.iter().filter(|x| x[2] == 1.0).count();
        assert!(p.iter().all(|x| x[2] == 0.0 || x[2] == 1.0));
        assert_eq!(ones, n / 2, "a list is split into equal strata");
        assert_eq!(
            p,
            latin_hypercube(&a, n, 7),
            "the same seed, the same points"
        );
        assert_ne!(p, latin_hypercube(&a, n, 8), "another seed, other points");
    }

    #[test]
    fn shards_split_the_points_without_overlap() {
        let s = Shard::parse("1/3").expect("1/3");
        let held: Vec<usize> = (0..10).filter(|&i| s.holds(i)).collect();
        assert_eq!(held, vec![1, 4, 7]);
        let all: usize = (0..3)
            .map(|k| {
                (0..10)
                    .filter(|&i| Shard { index: k, count: 3 }.holds(i))
                    .count()
            })
            .sum();
        assert_eq!(all, 10);
        for bad in ["3/3", "1", "a/3", "0/0", "-1/3"] {
            let e = Shard::parse(bad).expect_err(bad);
            assert!(e.contains("0 <= K < N"), "{bad}: {e}");
        }
    }
}
