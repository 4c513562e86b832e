//! `--require 'METRIC <= VALUE'` (or `>=`): a bound on one metric column of the sweep's
//! CSV, and how far a figure misses it. The miss is measured relative to the bound
//! (|VALUE|, or 1 for a bound of 0) so that requirements in kg, rad and N·m/s add up into
//! one violation; a run without a value for the metric misses by [`MISSING_VIOLATION`].
//! Shared by `adaptune sweep --require` and `adaptune tune` (re-exported as
//! `crate::tune::require`).

use super::row::METRICS;

/// The relative miss of a run that has no value for a required metric (an estimate that
/// never stayed in its 2% band): worse than any plausible real miss.
pub const MISSING_VIOLATION: f64 = 1e3;

/// Which side of the bound is allowed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    AtMost,
    AtLeast,
}

impl Bound {
    pub fn symbol(self) -> &'static str {
        match self {
            Bound::AtMost => "<=",
            Bound::AtLeast => ">=",
        }
    }
}

/// One requirement on one metric column.
#[derive(Debug, Clone, PartialEq)]
pub struct Requirement {
    /// The metric's column in [`METRICS`].
    pub metric: usize,
    pub bound: Bound,
    pub value: f64,
}

/// Why a `--require` is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--require {text}: {message}")]
pub struct RequireError {
    pub text: String,
    pub message: String,
}

impl Requirement {
    /// Parses `METRIC <= VALUE` or `METRIC >= VALUE` (spaces optional).
    pub fn parse(text: &str) -> Result<Requirement, RequireError> {
        let err = |message: String| RequireError {
            text: format!("'{text}'"),
            message,
        };
        let (name, bound, value) = if let Some((n, v)) = text.split_once("<=") {
            (n, Bound::AtMost, v)
        } else if let Some((n, v)) = text.split_once(">=") {
            (n, Bound::AtLeast, v)
        } else {
            return Err(err(
                "expected METRIC <= VALUE or METRIC >= VALUE, e.g. 'iae_q1_rad <= 0.01'".into(),
            ));
        };
        let name = name.trim();
        let metric = METRICS.iter().position(|m| *m == name).ok_or_else(|| {
            err(format!(
                "unknown metric `{name}`; the metrics are {}",
                METRICS.join(", ")
            ))
        })?;
        let value: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|x: &f64| x.is_finite())
            .ok_or_else(|| err(format!("`{}` is not a finite number", value.trim())))?;
        Ok(Requirement {
            metric,
            bound,
            value,
        })
    }

    pub fn name(&self) -> &'static str {
        METRICS[self.metric]
    }

    /// How far `x` misses the bound, relative to it; 0 when met.
    pub fn violation(&self, x: Option<f64>) -> f64 {
        let Some(x) = x.filter(|x| x.is_finite()) else {
            return MISSING_VIOLATION;
        };
        let scale = if self.value == 0.0 {
            1.0
        } else {
            self.value.abs()
        };
        let excess = match self.bound {
            Bound::AtMost => x - self.value,
            Bound::AtLeast => self.value - x,
        };
        (excess / scale).max(0.0)
    }

    /// Whether `a` is a worse figure than `b` for this requirement.
    pub fn worse(&self, a: f64, b: f64) -> bool {
        match self.bound {
            Bound::AtMost => a > b,
            Bound::AtLeast => a < b,
        }
    }
}

impl std::fmt::Display for Requirement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {} {}", self.name(), self.bound.symbol(), self.value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_parses_and_measures_its_miss_relative_to_itself() {
        let r = Requirement::parse("iae_m2_kg <= 0.082").expect("le");
        assert_eq!(r.metric, 1);
        assert_eq!(r.violation(Some(0.08)), 0.0);
        assert!((r.violation(Some(0.123)) - 0.5).abs() < 1e-12);
        assert_eq!(r.violation(None), MISSING_VIOLATION);
        let g = Requirement::parse("peak_tau1_nm>=2").expect("ge");
        assert_eq!(g.bound, Bound::AtLeast);
        assert!((g.violation(Some(1.0)) - 0.5).abs() < 1e-12);
        assert!(g.worse(1.0, 2.0));
        assert_eq!(Requirement::parse(&r.to_string()).expect("round trip"), r);
    }

    #[test]
    fn a_bad_requirement_names_the_flag() {
        for (text, needle) in [
            ("iae_m3_kg <= 1", "unknown metric `iae_m3_kg`"),
            ("iae_m1_kg < 1", "expected METRIC <= VALUE"),
            ("iae_m1_kg <= x", "`x` is not a finite number"),
            ("iae_m1_kg <= inf", "not a finite number"),
        ] {
            let e = Requirement::parse(text).expect_err(text).to_string();
            assert!(e.starts_with("--require"), "{e}");
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
