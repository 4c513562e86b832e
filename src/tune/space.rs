//! The search space of a tune: the gains it varies (`--vary NAME=LO..HI[:log]`, or by
//! default every tracking and estimator gain of the law with the gain table's slider
//! range and scale), and the map between a gain's value and its normalised coordinate in
//! [0, 1] (linear, or linear in the logarithm for a log range) that the optimiser moves in.

use crate::control::{Algorithm, GAINS, GainId, Gains, Role, Scale, Shape};
use crate::sweep::vary::{Values, Vary, targets_of};

/// One varied gain: the entries it sets (all to the same value) and its range.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneAxis {
    /// The name as given (`gamma`, `kr1`): the history's and the report's column.
    pub name: String,
    pub targets: Vec<GainId>,
    pub lo: f64,
    pub hi: f64,
    /// Normalised in the logarithm (lo > 0).
    pub log: bool,
}

/// Why a `--vary` of a tune is refused; names the flag and the argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--vary {text}: {message}")]
pub struct AxisError {
    pub text: String,
    pub message: String,
}

impl TuneAxis {
    /// Parses `NAME=LO..HI` or `NAME=LO..HI:log`, inside the gain's allowed range.
    pub fn parse(text: &str) -> Result<TuneAxis, AxisError> {
        let err = |message: String| AxisError {
            text: text.to_string(),
            message,
        };
        let vary = Vary::parse(text).map_err(|e| err(e.message))?;
        let (lo, hi, log) = match vary.values {
            Values::Range {
                lo,
                hi,
                count: None,
                log,
            } => (lo, hi, log),
            Values::Range { count: Some(_), .. } => {
                return Err(err(
                    "a tune takes a range without a point count: LO..HI or LO..HI:log".into(),
                ));
            }
            Values::List(_) => {
                return Err(err(
                    "a tune moves continuously inside a range: give LO..HI or LO..HI:log, not a list"
                        .into(),
                ));
            }
        };
        for id in &vary.targets {
            let def = id.def();
            if def.shape == Shape::Switch {
                return Err(err(format!(
                    "{} is a switch (0 or 1); a tune varies continuous gains",
                    def.key
                )));
            }
            for (end, x) in [("start", lo), ("end", hi)] {
                if !def.contains(x) {
                    return Err(err(format!(
                        "the range's {end} {x} is outside {}'s allowed range {}",
                        id.key(),
                        def.range_text()
                    )));
                }
            }
        }
        Ok(TuneAxis {
            name: vary.name,
            targets: vary.targets,
            lo,
            hi,
            log,
        })
    }

    /// The gain's value at normalised coordinate `u` (clamped to [0, 1]).
    pub fn value_at(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        // The ends exactly as typed (exp(ln 0.1) is 0.10000000000000002).
        if u == 0.0 {
            return self.lo;
        }
        if u == 1.0 {
            return self.hi;
        }
        if self.log {
            (self.lo.ln() + u * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + u * (self.hi - self.lo)
        }
        .clamp(self.lo, self.hi)
    }

    /// The normalised coordinate of `value`, clamped to [0, 1].
    pub fn unit_of(&self, value: f64) -> f64 {
        let u = if self.log {
            (value.max(f64::MIN_POSITIVE).ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (value - self.lo) / (self.hi - self.lo)
        };
        if u.is_nan() { 0.5 } else { u.clamp(0.0, 1.0) }
    }

    /// The argument that gives this axis (`kr1=0..100`, `kr2=0.1..1000:log`).
    pub fn text(&self) -> String {
        format!(
            "{}={}..{}{}",
            self.name,
            self.lo,
            self.hi,
            if self.log { ":log" } else { "" }
        )
    }
}

/// Each axis's value in `gains` (its first entry's, for a vector gain): where a tune
/// starts from; NaN where the gains lack one.
pub fn start_values(axes: &[TuneAxis], gains: &Gains<2>) -> Vec<f64> {
    axes.iter()
        .map(|a| {
            a.targets
                .first()
                .and_then(|&id| gains.get(id))
                .unwrap_or(f64::NAN)
        })
        .collect()
}

/// The default axes for `algorithm`: every tracking and estimator gain it uses (not the
/// switches), a vector gain as one axis over all its entries, over the gain table's slider
/// range and scale.
pub fn default_axes(algorithm: Algorithm) -> Vec<TuneAxis> {
    GAINS
        .iter()
        .filter(|d| {
            d.shape != Shape::Switch
                && matches!(d.role, Role::Tracking | Role::Estimator)
                && d.laws.contains(&algorithm)
        })
        .filter_map(|d| {
            Some(TuneAxis {
                name: d.key.to_string(),
                targets: targets_of(d.key)?,
                lo: d.slider_min,
                hi: d.slider_max,
                log: d.scale == Scale::Log,
            })
        })
        .collect()
}

/// Refuses two axes that set one gain entry, naming both.
pub fn check_distinct(axes: &[TuneAxis]) -> Result<(), AxisError> {
    for (i, a) in axes.iter().enumerate() {
        for b in &axes[..i] {
            if let Some(id) = a.targets.iter().find(|id| b.targets.contains(id)) {
                return Err(AxisError {
                    text: a.text(),
                    message: format!(
                        "{} is already varied by --vary {}; name each gain once",
                        id.key(),
                        b.text()
                    ),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_axis_maps_decades_evenly_and_back() {
        let a = TuneAxis::parse("kr2=0.1..1000:log").expect("log");
        assert_eq!(a.value_at(0.0), 0.1);
        assert_eq!(a.value_at(1.0), 1000.0);
        assert!((a.value_at(0.5) - 10.0).abs() < 1e-12);
        assert!((a.unit_of(1.0) - 0.25).abs() < 1e-12);
        let l = TuneAxis::parse("omega1=0..200").expect("lin");
        assert_eq!(l.value_at(0.25), 50.0);
        assert_eq!(l.unit_of(500.0), 1.0, "clamped");
    }

    #[test]
    fn bad_axes_name_the_flag_and_the_problem() {
        for (text, needle) in [
            ("kr1=5..1", "is empty"),
            ("kr1=0..10:log", "log range must start above 0"),
            ("kr1=1..10:4", "without a point count"),
            ("kr1=1,2", "not a list"),
            ("kappa_s=0..1", "outside kappa_s's allowed range"),
            ("baseline_kr1=0..1", "switch"),
            ("kr9=1..2", "unknown gain"),
        ] {
            let e = TuneAxis::parse(text).expect_err(text);
            let s = e.to_string();
            assert!(s.starts_with("--vary "), "{s}");
            assert!(s.contains(needle), "{text}: {s}");
        }
        let twice = [
            TuneAxis::parse("gamma=1..10").expect("gamma"),
            TuneAxis::parse("gamma2=1..10").expect("gamma2"),
        ];
        let e = check_distinct(&twice).expect_err("twice");
        assert!(e.to_string().contains("gamma2 is already varied"), "{e}");
    }

    #[test]
    fn the_default_axes_are_the_novel_laws_gains() {
        let names: Vec<String> = default_axes(Algorithm::Novel)
            .into_iter()
            .map(|a| a.name)
            .collect();
        for n in [
            "gamma", "k_ff", "kappa_s", "omega1", "kr1", "kr2", "lambda", "eps_r",
        ] {
            assert!(names.contains(&n.to_string()), "{n} in {names:?}");
        }
        assert!(!names.iter().any(|n| n == "baseline_kr1" || n == "ls_p0"));
        check_distinct(&default_axes(Algorithm::Novel)).expect("distinct");
    }
}
