//! How a sweep's points are judged: the objective, the requirements (`--require`), how a
//! point's seeds make its figures (`--rank mean|worst`, shared with the tuner's
//! `--robust`) and the axes of its Pareto front (`--pareto`). The default — the objective
//! alone, the mean over seeds, the front of summed mass E_IAE against summed chattering —
//! is the sweep as it always ranked.

use super::objective::Objective;
use super::require::{Bound, Requirement};
use super::row::{CHATTER, IAE_MASS, METRICS, MetricValues};

/// How the runs (seeds, plant samples) of one point make its figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Robust {
    /// The worst run's figure, per metric, requirement and for the objective.
    Worst,
    /// The mean over the runs.
    Mean,
}

impl Robust {
    pub fn name(self) -> &'static str {
        match self {
            Robust::Worst => "worst",
            Robust::Mean => "mean",
        }
    }
}

/// The most axes a Pareto front takes.
pub const MAX_PARETO_AXES: usize = 3;

/// The axes of a Pareto front, each a sum of metric columns; lower is better on each.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParetoAxes {
    pub axes: Vec<Vec<usize>>,
}

/// Why a `--pareto` is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--pareto {text}: {message}")]
pub struct ParetoError {
    pub text: String,
    pub message: String,
}

impl Default for ParetoAxes {
    /// Summed mass E_IAE against summed chattering.
    fn default() -> Self {
        ParetoAxes {
            axes: vec![IAE_MASS.to_vec(), CHATTER.to_vec()],
        }
    }
}

impl ParetoAxes {
    /// Parses `METRIC,METRIC[,METRIC]`; an axis may be a sum `iae_m1_kg+iae_m2_kg`.
    pub fn parse(text: &str) -> Result<ParetoAxes, ParetoError> {
        let err = |message: String| ParetoError {
            text: text.to_string(),
            message,
        };
        let mut axes = Vec::new();
        for axis in text.split(',') {
            let mut columns = Vec::new();
            for name in axis.split('+').map(str::trim) {
                let col = METRICS.iter().position(|m| *m == name).ok_or_else(|| {
                    err(format!(
                        "unknown metric `{name}`; the metrics are {}",
                        METRICS.join(", ")
                    ))
                })?;
                if columns.contains(&col) {
                    return Err(err(format!("`{name}` is twice in one axis")));
                }
                columns.push(col);
            }
            if axes.contains(&columns) {
                return Err(err(format!("the axis `{}` is given twice", axis.trim())));
            }
            axes.push(columns);
        }
        if !(2..=MAX_PARETO_AXES).contains(&axes.len()) {
            return Err(err(format!(
                "{} axis/axes; give 2 or {MAX_PARETO_AXES}, comma separated (e.g. iae_m1_kg+iae_m2_kg,iae_q1_rad+iae_q2_rad)",
                axes.len()
            )));
        }
        Ok(ParetoAxes { axes })
    }

    /// An axis's name: its metrics joined by `+`.
    pub fn name(&self, axis: usize) -> String {
        let names: Vec<&str> = self.axes[axis].iter().map(|&c| METRICS[c]).collect();
        names.join("+")
    }

    /// A point's values on the axes (`None` where it lacks a metric).
    pub fn values(&self, metrics: &MetricValues) -> Vec<Option<f64>> {
        self.axes
            .iter()
            .map(|cols| {
                let mut cols = cols.iter();
                let first = metrics[*cols.next()?]?;
                cols.try_fold(first, |sum, &c| Some(sum + metrics[c]?))
            })
            .collect()
    }
}

impl std::fmt::Display for ParetoAxes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<String> = (0..self.axes.len()).map(|i| self.name(i)).collect();
        f.write_str(&names.join(","))
    }
}

/// Everything a sweep ranks its points by.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    pub objective: Objective,
    pub requirements: Vec<Requirement>,
    pub robust: Robust,
    pub pareto: ParetoAxes,
}

impl Ranking {
    /// The sweep's default ranking with `objective`: no requirement, the mean over seeds,
    /// the default front.
    pub fn new(objective: Objective) -> Ranking {
        Ranking {
            objective,
            requirements: Vec::new(),
            robust: Robust::Mean,
            pareto: ParetoAxes::default(),
        }
    }

    /// Whether the smallest value of metric column `col` is its worst: when a `>=`
    /// requirement bounds it, or (unrequired) the objective weighs it negatively.
    pub fn lower_is_worse(&self, col: usize) -> bool {
        let mut required = self.requirements.iter().filter(|r| r.metric == col);
        match required.next() {
            Some(r) => r.bound == Bound::AtLeast,
            None => self
                .objective
                .terms
                .iter()
                .any(|&(w, c)| c == col && w < 0.0),
        }
    }

    /// Reduces one figure over a point's runs: the mean, or the worst (the largest, or the
    /// smallest when `lower_is_worse`). `None` if a run lacks it.
    pub fn reduce(&self, xs: &[Option<f64>], lower_is_worse: bool) -> Option<f64> {
        let xs: Vec<f64> = xs.iter().copied().collect::<Option<_>>()?;
        match self.robust {
            Robust::Mean => {
                let mut sum = 0.0;
                for x in &xs {
                    sum += x;
                }
                Some(sum / xs.len() as f64)
            }
            Robust::Worst => xs.into_iter().reduce(|a, b| {
                let b_worse = if lower_is_worse { b < a } else { b > a };
                if b_worse { b } else { a }
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_axes_parse_sums_and_refuse_what_is_not_a_front() {
        let p = ParetoAxes::parse("iae_m1_kg+iae_m2_kg, iae_q1_rad+iae_q2_rad,chatter2_nm_s")
            .expect("three axes");
        assert_eq!(p.axes, vec![vec![0, 1], vec![2, 3], vec![5]]);
        assert_eq!(ParetoAxes::parse(&p.to_string()).expect("round trip"), p);
        let mut m = [Some(1.0); METRICS.len()];
        m[3] = None;
        assert_eq!(p.values(&m), vec![Some(2.0), None, Some(1.0)]);
        assert_eq!(
            ParetoAxes::default().to_string(),
            "iae_m1_kg+iae_m2_kg,chatter1_nm_s+chatter2_nm_s"
        );
        for (bad, needle) in [
            ("iae_m1_kg,iae_m3_kg", "unknown metric `iae_m3_kg`"),
            ("iae_m1_kg", "1 axis/axes; give 2 or 3"),
            ("a_b,c", "unknown metric `a_b`"),
            ("iae_m1_kg,iae_m1_kg", "given twice"),
            ("iae_m1_kg+iae_m1_kg,iae_q1_rad", "twice in one axis"),
            (
                "iae_m1_kg,iae_m2_kg,iae_q1_rad,iae_q2_rad",
                "4 axis/axes; give 2 or 3",
            ),
        ] {
            let e = ParetoAxes::parse(bad).expect_err(bad).to_string();
            assert!(e.starts_with("--pareto"), "{e}");
            assert!(e.contains(needle), "{bad}: {e}");
        }
    }

    #[test]
    fn worst_takes_the_direction_of_the_requirement_or_the_objective() {
        let mut r = Ranking::new(Objective::parse("iae_m1_kg - peak_tau1_nm").expect("obj"));
        assert!(!r.lower_is_worse(0));
        assert!(r.lower_is_worse(6), "negative weight: lower is worse");
        r.requirements = vec![Requirement::parse("iae_m1_kg >= 0.1").expect("req")];
        assert!(r.lower_is_worse(0), ">= requirement: lower is worse");
        let xs = [Some(1.0), Some(3.0), Some(2.0)];
        assert_eq!(r.reduce(&xs, false), Some(2.0), "mean");
        r.robust = Robust::Worst;
        assert_eq!(r.reduce(&xs, false), Some(3.0));
        assert_eq!(r.reduce(&xs, true), Some(1.0));
        assert_eq!(r.reduce(&[Some(1.0), None], false), None);
    }
}
