//! Ranking a sweep's rows: per point, the mean (or with `--rank worst` the worst) over its
//! seeds of the objective and of each metric; the points whose every seed ran ok and that
//! meet every requirement rank first by that objective, then the other ok points by their
//! total violation (Deb's rules, as the tuner's), then the rest (ties by their values, so
//! the order never depends on which row came first). A point is on the Pareto front when
//! no other feasible point is at least as good on every axis of the front (by default the
//! summed mass E_IAE and the summed chattering) and better on one.
//!
//! Ranking is a function of the set of rows alone: a sharded sweep merged gives the same
//! ranks, flags and row order as the sweep run whole.

use super::objective::Objective;
use super::ranking::Ranking;
use super::require::Bound;
use super::row::{CHATTER, IAE_MASS, METRICS, MetricValues, Row, Status};
use std::cmp::Ordering;
use std::collections::HashMap;

/// One point of a ranked sweep, its seeds taken together.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSummary {
    pub values: Vec<f64>,
    /// How many rows (seeds) the point has, and how many of them ran ok.
    pub runs: usize,
    pub ok_runs: usize,
    /// Ok only when every seed ran ok; otherwise the worst status among its rows.
    pub status: Status,
    /// The first fault or rejection message, if any.
    pub message: String,
    /// Means (or worsts, by the ranking's [`Ranking::robust`]) over the seeds (None
    /// unless every seed ran ok; a metric is None if a seed lacks it).
    pub objective: Option<f64>,
    pub metrics: MetricValues,
    /// Each requirement's figure over the seeds, in the ranking's order.
    pub figures: Vec<Option<f64>>,
    /// The requirements' summed relative miss (0 when all are met; +∞ unless every seed
    /// ran ok).
    pub violation: f64,
    /// Every seed ran ok and every requirement is met.
    pub feasible: bool,
    /// The point on the front's axes.
    pub front: Vec<Option<f64>>,
    pub pareto: bool,
    pub rank: usize,
}

impl PointSummary {
    /// The mean summed mass E_IAE (kg), the front's first axis.
    pub fn iae_mass_sum(&self) -> Option<f64> {
        Some(self.metrics[IAE_MASS[0]]? + self.metrics[IAE_MASS[1]]?)
    }

    /// The mean summed chattering (N·m/s), the front's second axis.
    pub fn chatter_sum(&self) -> Option<f64> {
        Some(self.metrics[CHATTER[0]]? + self.metrics[CHATTER[1]]?)
    }
}

/// Compares two points' values, axis by axis (a total order on the bits).
pub fn cmp_values(a: &[f64], b: &[f64]) -> Ordering {
    for (x, y) in a.iter().zip(b) {
        match x.total_cmp(y) {
            Ordering::Equal => {}
            other => return other,
        }
    }
    a.len().cmp(&b.len())
}

fn key(values: &[f64]) -> Vec<u64> {
    values.iter().map(|x| x.to_bits()).collect()
}

fn severity(s: Status) -> u8 {
    match s {
        Status::Ok => 0,
        Status::Rejected => 1,
        Status::Fault => 2,
    }
}

/// Ranks `rows` in place with `objective` alone (the mean over seeds, the default front):
/// see [`rank_with`].
pub fn rank(rows: &mut [Row], objective: &Objective) -> Vec<PointSummary> {
    rank_with(rows, &Ranking::new(objective.clone()))
}

/// The order of Deb's rules: feasible (0), ok but missing a requirement (1), a failed run (2).
fn class(p: &PointSummary) -> u8 {
    match (p.status == Status::Ok, p.feasible) {
        (true, true) => 0,
        (true, false) => 1,
        (false, _) => 2,
    }
}

/// Ranks `rows` in place by `ranking`: sets each row's objective, its point's rank and
/// Pareto flag, and sorts the rows best point first, seeds in ascending order. Returns
/// the points in rank order.
pub fn rank_with(rows: &mut [Row], ranking: &Ranking) -> Vec<PointSummary> {
    let mut groups: HashMap<Vec<u64>, Vec<usize>> = HashMap::new();
    for (i, row) in rows.iter_mut().enumerate() {
        row.objective = (row.status == Status::Ok).then(|| ranking.objective.eval(&row.metrics));
        groups.entry(key(&row.values)).or_default().push(i);
    }
    let mut points: Vec<PointSummary> = groups
        .values()
        .map(|members| summarize(rows, members, ranking))
        .collect();
    points.sort_by(|a, b| {
        class(a)
            .cmp(&class(b))
            .then_with(|| match (a.objective, b.objective) {
                (Some(x), Some(y)) if class(a) == 0 => x.total_cmp(&y),
                (Some(x), Some(y)) => a.violation.total_cmp(&b.violation).then(x.total_cmp(&y)),
                _ => Ordering::Equal,
            })
            .then_with(|| cmp_values(&a.values, &b.values))
    });
    mark_pareto(&mut points);
    let mut standing: HashMap<Vec<u64>, (usize, bool)> = HashMap::new();
    for (i, p) in points.iter_mut().enumerate() {
        p.rank = i + 1;
        standing.insert(key(&p.values), (p.rank, p.pareto));
    }
    for row in rows.iter_mut() {
        let (rank, pareto) = standing[&key(&row.values)];
        row.rank = rank;
        row.pareto = pareto;
    }
    rows.sort_by(|a, b| a.rank.cmp(&b.rank).then(a.seed.cmp(&b.seed)));
    points
}

fn summarize(rows: &[Row], members: &[usize], ranking: &Ranking) -> PointSummary {
    let first = &rows[members[0]];
    let ok_runs = members
        .iter()
        .filter(|&&i| rows[i].status == Status::Ok)
        .count();
    let worst = members
        .iter()
        .map(|&i| &rows[i])
        .max_by_key(|r| severity(r.status))
        .map(|r| (r.status, r.message.clone()))
        .unwrap_or((Status::Ok, String::new()));
    let all_ok = ok_runs == members.len();
    let over = |get: &dyn Fn(&Row) -> Option<f64>, lower_is_worse: bool| -> Option<f64> {
        if !all_ok {
            return None;
        }
        let xs: Vec<Option<f64>> = members.iter().map(|&i| get(&rows[i])).collect();
        ranking.reduce(&xs, lower_is_worse)
    };
    let mut metrics = [None; METRICS.len()];
    for (col, slot) in metrics.iter_mut().enumerate() {
        *slot = over(&|r: &Row| r.metrics[col], ranking.lower_is_worse(col));
    }
    let figures: Vec<Option<f64>> = ranking
        .requirements
        .iter()
        .map(|req| {
            over(
                &|r: &Row| r.metrics[req.metric],
                req.bound == Bound::AtLeast,
            )
        })
        .collect();
    let violation = if all_ok {
        ranking
            .requirements
            .iter()
            .zip(&figures)
            .map(|(req, &x)| req.violation(x))
            .sum()
    } else {
        f64::INFINITY
    };
    PointSummary {
        values: first.values.clone(),
        runs: members.len(),
        ok_runs,
        status: worst.0,
        message: if all_ok { String::new() } else { worst.1 },
        objective: over(&|r: &Row| r.objective, false),
        front: ranking.pareto.values(&metrics),
        metrics,
        feasible: all_ok && violation == 0.0,
        figures,
        violation,
        pareto: false,
        rank: 0,
    }
}

/// Flags the feasible points that no other feasible point dominates on the front's axes.
fn mark_pareto(points: &mut [PointSummary]) {
    let axes: Vec<Option<Vec<f64>>> = points
        .iter()
        .map(|p| {
            if p.feasible {
                p.front.iter().copied().collect()
            } else {
                None
            }
        })
        .collect();
    for i in 0..points.len() {
        let Some(a) = &axes[i] else { continue };
        let dominated = axes.iter().enumerate().any(|(j, other)| {
            let Some(b) = other else { return false };
            j != i && b.iter().zip(a).all(|(y, x)| y <= x) && b.iter().zip(a).any(|(y, x)| y < x)
        });
        points[i].pareto = !dominated;
    }
}

/// The Pareto front in order of its first axis (by default the summed mass E_IAE: best
/// tracking of the masses first).
pub fn pareto_front(points: &[PointSummary]) -> Vec<&PointSummary> {
    let mut front: Vec<&PointSummary> = points.iter().filter(|p| p.pareto).collect();
    front.sort_by(|a, b| {
        let first = |p: &PointSummary| p.front.first().copied().flatten();
        let x = first(a).unwrap_or(f64::INFINITY);
        let y = first(b).unwrap_or(f64::INFINITY);
        x.total_cmp(&y)
            .then_with(|| cmp_values(&a.values, &b.values))
    });
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(values: &[f64], seed: u64, iae: (f64, f64), chatter: (f64, f64)) -> Row {
        let mut r = Row::new(values.to_vec(), seed, Status::Ok, String::new());
        r.metrics = [Some(0.0); METRICS.len()];
        r.metrics[0] = Some(iae.0);
        r.metrics[1] = Some(iae.1);
        r.metrics[4] = Some(chatter.0);
        r.metrics[5] = Some(chatter.1);
        r
    }

    #[test]
    fn points_rank_by_the_mean_over_seeds_and_failures_rank_last() {
        let mut rows = vec![
            // Point 1: mean objective (0.3 + 0.1) / 2 = 0.2.
            ok(&[1.0], 1, (0.1, 0.2), (10.0, 10.0)),
            ok(&[1.0], 2, (0.05, 0.05), (10.0, 10.0)),
            // Point 2: 0.25 on both seeds.
            ok(&[2.0], 1, (0.1, 0.15), (1.0, 1.0)),
            ok(&[2.0], 2, (0.1, 0.15), (1.0, 1.0)),
            // Point 3 would be best, but one seed faulted.
            ok(&[3.0], 1, (0.0, 0.01), (1.0, 1.0)),
            Row::new(vec![3.0], 2, Status::Fault, "limit hit".into()),
            // Point 0 was rejected.
            Row::new(vec![0.0], 1, Status::Rejected, "κ too small".into()),
        ];
        let points = rank(&mut rows, &Objective::default());
        let order: Vec<f64> = points.iter().map(|p| p.values[0]).collect();
        assert_eq!(
            order,
            vec![1.0, 2.0, 0.0, 3.0],
            "by mean objective, failures last"
        );
        assert!((points[0].objective.expect("mean") - 0.2).abs() < 1e-15);
        assert_eq!(points[3].status, Status::Fault);
        assert_eq!(points[3].message, "limit hit");
        assert_eq!(points[3].objective, None);
        let ranks: Vec<(f64, u64, usize)> =
            rows.iter().map(|r| (r.values[0], r.seed, r.rank)).collect();
        assert_eq!(
            ranks,
            vec![
                (1.0, 1, 1),
                (1.0, 2, 1),
                (2.0, 1, 2),
                (2.0, 2, 2),
                (0.0, 1, 3),
                (3.0, 1, 4),
                (3.0, 2, 4)
            ],
            "rows sorted by rank, then seed"
        );
        assert_eq!(
            rows[5].objective,
            Some(0.01),
            "an ok row keeps its own objective"
        );
    }

    #[test]
    fn the_pareto_front_is_the_set_no_point_dominates() {
        // (summed mass E_IAE, summed chattering)
        let mut rows = vec![
            ok(&[1.0], 1, (0.1, 0.0), (50.0, 0.0)), // front: best E_IAE
            ok(&[2.0], 1, (0.2, 0.0), (20.0, 0.0)), // front
            ok(&[3.0], 1, (0.3, 0.0), (20.0, 0.0)), // dominated by 2 (equal, worse)
            ok(&[4.0], 1, (0.5, 0.0), (5.0, 0.0)),  // front: least chattering
            ok(&[5.0], 1, (0.6, 0.0), (30.0, 0.0)), // dominated
            ok(&[6.0], 1, (0.2, 0.0), (20.0, 0.0)), // equal to 2: neither dominates
            Row::new(vec![7.0], 1, Status::Fault, "x".into()),
        ];
        let points = rank(&mut rows, &Objective::default());
        let mut front: Vec<f64> = pareto_front(&points).iter().map(|p| p.values[0]).collect();
        assert_eq!(
            front,
            vec![1.0, 2.0, 6.0, 4.0],
            "ordered by summed mass E_IAE"
        );
        front.sort_by(f64::total_cmp);
        let flagged: Vec<f64> = rows
            .iter()
            .filter(|r| r.pareto)
            .map(|r| r.values[0])
            .collect();
        let mut flagged_sorted = flagged.clone();
        flagged_sorted.sort_by(f64::total_cmp);
        assert_eq!(flagged_sorted, front, "each row carries its point's flag");
    }

    #[test]
    fn the_ranking_does_not_depend_on_the_order_of_the_rows() {
        let make = || {
            vec![
                ok(&[1.0, 2.0], 1, (0.3, 0.0), (1.0, 0.0)),
                ok(&[1.0, 3.0], 1, (0.3, 0.0), (2.0, 0.0)),
                ok(&[0.5, 3.0], 1, (0.3, 0.0), (3.0, 0.0)),
                ok(&[1.0, 2.0], 2, (0.1, 0.0), (1.0, 0.0)),
                ok(&[1.0, 3.0], 2, (0.1, 0.0), (2.0, 0.0)),
                ok(&[0.5, 3.0], 2, (0.1, 0.0), (3.0, 0.0)),
            ]
        };
        let mut a = make();
        let mut b = make();
        b.reverse();
        let pa = rank(&mut a, &Objective::default());
        let pb = rank(&mut b, &Objective::default());
        assert_eq!(a, b);
        assert_eq!(pa, pb);
        assert_eq!(
            pa[0].values,
            vec![0.5, 3.0],
            "equal objectives: by the values"
        );
    }

    #[test]
    fn a_point_missing_a_requirement_ranks_after_every_feasible_one_by_its_violation() {
        use crate::sweep::ranking::{ParetoAxes, Robust};
        use crate::sweep::require::Requirement;
        let mut rows = vec![
            ok(&[1.0], 1, (0.1, 0.0), (900.0, 0.0)), // best objective, chatter misses by 80%
            ok(&[2.0], 1, (0.2, 0.0), (600.0, 0.0)), // misses by 20%
            ok(&[3.0], 1, (0.4, 0.0), (400.0, 0.0)), // feasible
            ok(&[4.0], 1, (0.3, 0.0), (500.0, 0.0)), // feasible, on the bound
            Row::new(vec![5.0], 1, Status::Fault, "x".into()),
        ];
        let mut ranking = Ranking::new(Objective::default());
        ranking.requirements = vec![Requirement::parse("chatter1_nm_s <= 500").expect("req")];
        let points = rank_with(&mut rows, &ranking);
        let order: Vec<f64> = points.iter().map(|p| p.values[0]).collect();
        assert_eq!(order, vec![4.0, 3.0, 2.0, 1.0, 5.0]);
        let feasible: Vec<bool> = points.iter().map(|p| p.feasible).collect();
        assert_eq!(feasible, vec![true, true, false, false, false]);
        assert!((points[2].violation - 0.2).abs() < 1e-12);
        assert_eq!(points[4].violation, f64::INFINITY);
        assert_eq!(points[0].figures, vec![Some(500.0)]);
        // The front is drawn among the feasible points only: 1 would dominate on E_IAE.
        let front: Vec<f64> = pareto_front(&points).iter().map(|p| p.values[0]).collect();
        assert_eq!(front, vec![4.0, 3.0]);
        // Without the requirement: today's order, by objective.
        let plain: Vec<f64> = rank(&mut rows, &Objective::default())
            .iter()
            .map(|p| p.values[0])
            .collect();
        assert_eq!(plain, vec![1.0, 2.0, 4.0, 3.0, 5.0]);
        // Worst over seeds, and a front on three chosen axes.
        let mut rows = vec![
            ok(&[1.0], 1, (0.1, 0.0), (1.0, 0.0)),
            ok(&[1.0], 2, (0.5, 0.0), (1.0, 0.0)),
            ok(&[2.0], 1, (0.3, 0.0), (1.0, 0.0)),
            ok(&[2.0], 2, (0.3, 0.0), (1.0, 0.0)),
        ];
        ranking.requirements.clear();
        ranking.robust = Robust::Worst;
        ranking.pareto = ParetoAxes::parse("iae_m1_kg,iae_q1_rad,chatter1_nm_s").expect("axes");
        let points = rank_with(&mut rows, &ranking);
        assert_eq!(
            points[0].values,
            vec![2.0],
            "0.3 beats the worst seed's 0.5"
        );
        assert_eq!(points[1].metrics[0], Some(0.5));
        assert_eq!(points[1].objective, Some(0.5));
        assert_eq!(points[0].front, vec![Some(0.3), Some(0.0), Some(1.0)]);
        assert!(points[0].pareto && !points[1].pareto);
    }
}
