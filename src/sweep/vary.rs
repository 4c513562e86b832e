//! `--vary NAME=VALUES`: which gain entries one sweep axis sets, and the values it takes.
//!
//! NAME is a key of the one gain table: a scalar gain's key (`kr1`), a vector gain's
//! entry (`gamma2`), or a vector gain's plain key (`gamma`), which sets every entry to
//! the same value. VALUES is a list `4,10,40`, a linear range `1..80:8` (8 points, ends
//! included) or a logarithmic one `1..80:8:log`. With `--samples` a range needs no count
//! (`1..80`, `1..80:log`): the Latin hypercube draws inside it.

use crate::control::{GAINS, Gain, GainId, Shape};
use std::fmt;

/// The most grid values one axis may list.
pub const MAX_VALUES_PER_AXIS: usize = 100_000;

/// Why a `--vary` could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--vary {text}: {message}")]
pub struct VaryError {
    /// The argument as given.
    pub text: String,
    pub message: String,
}

/// The values of one axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Exactly these values, in this order.
    List(Vec<f64>),
    /// `lo..hi`: `count` points with both ends included (needed for a grid), spaced
    /// evenly, or evenly in log when `log`.
    Range {
        lo: f64,
        hi: f64,
        count: Option<usize>,
        log: bool,
    },
}

/// One sweep axis: a name, the gain entries it sets, and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The name as given (`gamma`, `kr1`): the CSV column.
    pub name: String,
    /// The entries it sets, all to the same value (`gamma` → γ1 and γ2).
    pub targets: Vec<GainId>,
    pub values: Values,
}

/// Every name `--vary` accepts on the 2-joint arm, for error messages.
pub fn valid_names() -> Vec<String> {
    let mut names = Vec::new();
    for def in GAINS {
        names.push(def.key.to_string());
        if matches!(def.shape, Shape::PerLink | Shape::PerJoint) {
            for i in 0..def.len(2) {
                names.push(GainId::new(def.gain, i).key());
            }
        }
    }
    names
}

/// The gain entries `name` sets on the 2-joint arm.
pub fn targets_of(name: &str) -> Option<Vec<GainId>> {
    if let Some(id) = GainId::parse::<2>(name) {
        return Some(vec![id]);
    }
    let gain = Gain::from_key(name)?;
    Some(
        (0..gain.def().len(2))
            .map(|i| GainId::new(gain, i))
            .collect(),
    )
}

impl Vary {
    /// Parses `NAME=VALUES`.
    pub fn parse(text: &str) -> Result<Vary, VaryError> {
        let err = |message: String| VaryError {
            text: text.to_string(),
            message,
        };
        let (name, values) = text.split_once('=').ok_or_else(|| {
            err("expected NAME=VALUES, e.g. omega1=4,10,40 or kr1=1..20:8".into())
        })?;
        let name = name.trim();
        let targets = targets_of(name).ok_or_else(|| {
            err(format!(
                "unknown gain `{name}`; the gains are {}",
                valid_names().join(", ")
            ))
        })?;
        let values = parse_values(values.trim()).map_err(err)?;
        Ok(Vary {
            name: name.to_string(),
            targets,
            values,
        })
    }

    /// The values a grid takes on this axis.
    pub fn grid_values(&self) -> Result<Vec<f64>, VaryError> {
        match &self.values {
            Values::List(v) => Ok(v.clone()),
            Values::Range { lo, hi, count, log } => {
                let n = count.ok_or_else(|| VaryError {
                    text: self.to_string(),
                    message: format!(
                        "a range needs a point count for a grid, e.g. {}..{}:8 (or draw with --samples N)",
                        lo, hi
                    ),
                })?;
                Ok(spaced(*lo, *hi, n, *log))
            }
        }
    }

    /// The value at `u` in [0, 1) of this axis, for the Latin hypercube: inside a range
    /// (log-uniform for a log range), or one of a list's values (the list cut into equal
    /// strata, so a list of switches stays 0 or 1).
    pub fn at_fraction(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match &self.values {
            Values::List(v) => {
                let i = ((u * v.len() as f64) as usize).min(v.len().saturating_sub(1));
                v.get(i).copied().unwrap_or(f64::NAN)
            }
            Values::Range { lo, hi, log, .. } => {
                if *log {
                    (lo.ln() + u * (hi.ln() - lo.ln())).exp()
                } else {
                    lo + u * (hi - lo)
                }
            }
        }
    }
}

impl fmt::Display for Vary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}=", self.name)?;
        match &self.values {
            Values::List(v) => {
                let items: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                f.write_str(&items.join(","))
            }
            Values::Range { lo, hi, count, log } => {
                write!(f, "{lo}..{hi}")?;
                if let Some(n) = count {
                    write!(f, ":{n}")?;
                }
                if *log {
                    f.write_str(":log")?;
                }
                Ok(())
            }
        }
    }
}

/// `n` points from `lo` to `hi`, both included; evenly in log when `log`. The ends are
/// exactly `lo` and `hi`.
pub fn spaced(lo: f64, hi: f64, n: usize, log: bool) -> Vec<f64> {
    if n == 1 {
        return vec![lo];
    }
    let exact = spaced_exact(lo, hi, n, log);
    // Inside points rounded to 3 significant digits (3, not 2.991), or to as few more as
    // keep them apart on a fine grid; the ends stay as typed.
    (GRID_DIGITS..=17)
        .map(|digits| {
            let mut v: Vec<f64> = exact.iter().map(|&x| round_sig(x, digits)).collect();
            v[0] = lo;
            v[n - 1] = hi;
            v
        })
        .find(|v| v.windows(2).all(|w| w[0] != w[1]))
        .unwrap_or(exact)
}

/// The significant digits a grid's inside points keep.
pub const GRID_DIGITS: usize = 3;

/// `x` rounded to `digits` significant decimal digits.
pub fn round_sig(x: f64, digits: usize) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{:.*e}", digits.saturating_sub(1), x)
        .parse()
        .unwrap_or(x)
}

fn spaced_exact(lo: f64, hi: f64, n: usize, log: bool) -> Vec<f64> {
    let steps = (n - 1) as f64;
    (0..n)
        .map(|i| {
            if i == 0 {
                lo
            } else if i == n - 1 {
                hi
            } else if log {
                (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / steps).exp()
            } else {
                // Multiply before dividing, so 0..10:11 gives exactly 0, 1, …, 10.
                lo + (hi - lo) * i as f64 / steps
            }
        })
        .collect()
}

fn number(text: &str, what: &str) -> Result<f64, String> {
    let x: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("{what} `{}` is not a number", text.trim()))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{what} `{}` is not a finite number", text.trim()))
    }
}

fn parse_values(text: &str) -> Result<Values, String> {
    if text.is_empty() {
        return Err("no values after `=`".into());
    }
    let Some((lo, rest)) = text.split_once("..") else {
        let values = text
            .split(',')
            .map(|item| number(item, "value"))
            .collect::<Result<Vec<f64>, String>>()?;
        for (i, x) in values.iter().enumerate() {
            if values[..i].contains(x) {
                return Err(format!("the value {x} is listed twice"));
            }
        }
        if values.len() > MAX_VALUES_PER_AXIS {
            return Err(format!("at most {MAX_VALUES_PER_AXIS} values per axis"));
        }
        return Ok(Values::List(values));
    };
    let lo = number(lo, "the range's start")?;
    let mut parts = rest.split(':');
    let hi = number(parts.next().unwrap_or(""), "the range's end")?;
    let mut count = None;
    let mut log = false;
    let mut spacing: Option<&str> = None;
    for part in parts {
        let part = part.trim();
        if part == "log" || part == "lin" {
            // One spacing, given once: `:log:log` or `:lin:log` is a typo, not a range.
            if let Some(first) = spacing {
                return Err(format!(
                    "`:{part}` after `:{first}`: give the spacing once; a range is LO..HI:COUNT or LO..HI:COUNT:log"
                ));
            }
            spacing = Some(part);
            log = part == "log";
        } else if count.is_none() && spacing.is_none() {
            let n: usize = part
                .parse()
                .map_err(|_| format!("`{part}` is neither a point count (2 or more) nor `log`"))?;
            if !(2..=MAX_VALUES_PER_AXIS).contains(&n) {
                return Err(format!(
                    "a range takes 2 to {MAX_VALUES_PER_AXIS} points, not {n}"
                ));
            }
            count = Some(n);
        } else {
            return Err(format!(
                "unexpected `:{part}`; a range is LO..HI:COUNT or LO..HI:COUNT:log"
            ));
        }
    }
    if hi <= lo {
        return Err(format!(
            "the range {lo}..{hi} is empty: its end must be above its start"
        ));
    }
    if log && lo <= 0.0 {
        return Err(format!(
            "a log range must start above 0, not at {lo}; use a linear range or a list"
        ));
    }
    Ok(Values::Range { lo, hi, count, log })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spacing_given_twice_is_refused() {
        for text in [
            "kr1=1..20:8:log:log",
            "kr1=1..20:8:lin:log",
            "kr1=1..20:log:lin",
        ] {
            let e = Vary::parse(text).expect_err(text);
            assert!(
                e.to_string().contains("give the spacing once"),
                "{text}: {e}"
            );
        }
        assert!(Vary::parse("kr1=1..20:8:lin").is_ok());
    }

    #[test]
    fn a_list_a_linear_and_a_log_range() {
        let v = Vary::parse("omega1=4,10,40").expect("list");
        assert_eq!(v.targets, vec![GainId::new(Gain::Omega1, 0)]);
        assert_eq!(v.grid_values().expect("grid"), vec![4.0, 10.0, 40.0]);

        let v = Vary::parse("kr1=0..10:11").expect("lin");
        let expected: Vec<f64> = (0..=10).map(f64::from).collect();
        assert_eq!(v.grid_values().expect("grid"), expected);
        let v = Vary::parse("kr1=1..8:8").expect("lin");
        assert_eq!(
            v.grid_values().expect("grid"),
            vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
        );

        let v = Vary::parse("kappa_s=0.001..0.1:3:log").expect("log");
        let g = v.grid_values().expect("grid");
        assert_eq!(g[0], 0.001);
        assert!(
            (g[1] - 0.01).abs() < 1e-15,
            "the middle of 1e-3..1e-1 in log: {g:?}"
        );
        assert_eq!(g[2], 0.1);
    }

    #[test]
    fn grid_points_inside_a_range_are_rounded_to_three_significant_digits() {
        let v = Vary::parse("kr2=0.1..1000:13:log").expect("log");
        let g = v.grid_values().expect("grid");
        assert_eq!(g[0], 0.1);
        assert_eq!(g[12], 1000.0);
        for x in &g {
            assert_eq!(*x, round_sig(*x, 3), "{x} in {g:?}");
        }
        assert!(
            g.contains(&0.215) && g.contains(&1.0) && g.contains(&4.64),
            "{g:?}"
        );
        let v = Vary::parse("omega1=0..200:7").expect("lin");
        assert_eq!(
            v.grid_values().expect("grid"),
            vec![0.0, 33.3, 66.7, 100.0, 133.0, 167.0, 200.0]
        );
        // A grid finer than 3 digits keeps as many more as keep its points apart.
        let v = Vary::parse("kr1=1..1.01:11").expect("fine");
        let g = v.grid_values().expect("grid");
        assert!(g.windows(2).all(|w| w[0] < w[1]), "{g:?}");
        assert_eq!(g[1], 1.001);
    }

    #[test]
    fn a_vector_gains_plain_key_sets_every_entry_and_an_indexed_key_one() {
        let both = Vary::parse("gamma=5,15").expect("gamma");
        assert_eq!(
            both.targets,
            vec![GainId::new(Gain::Gamma, 0), GainId::new(Gain::Gamma, 1)]
        );
        let one = Vary::parse("gamma2=5,15").expect("gamma2");
        assert_eq!(one.targets, vec![GainId::new(Gain::Gamma, 1)]);
        let lam = Vary::parse("lambda1=0.5,1").expect("lambda1");
        assert_eq!(lam.targets, vec![GainId::new(Gain::Lambda, 0)]);
    }

    #[test]
    fn bad_axes_are_refused_naming_what_is_wrong() {
        let e = Vary::parse("omega3=1,2").expect_err("unknown");
        assert!(e.to_string().contains("unknown gain `omega3`"), "{e}");
        assert!(
            e.to_string().contains("gamma1") && e.to_string().contains("eps_w"),
            "{e}"
        );
        for (text, needle) in [
            ("kr1", "expected NAME=VALUES"),
            ("kr1=", "no values"),
            ("kr1=1,x", "`x` is not a number"),
            ("kr1=1,1", "listed twice"),
            ("kr1=5..1:4", "is empty"),
            ("kr1=0..10:4:log", "log range must start above 0"),
            ("kr1=1..10:1", "2 to"),
            ("kr1=1..10:4:cubic", "unexpected `:cubic`"),
            ("kr1=1..inf:4", "not a finite number"),
        ] {
            let e = Vary::parse(text).expect_err(text);
            assert!(e.to_string().contains(needle), "{text}: {e}");
        }
    }

    #[test]
    fn a_range_without_a_count_is_for_sampling_only() {
        let v = Vary::parse("kr1=1..10").expect("no count");
        let e = v.grid_values().expect_err("a grid needs a count");
        assert!(e.to_string().contains("--samples"), "{e}");
        assert_eq!(v.at_fraction(0.0), 1.0);
        assert_eq!(v.at_fraction(0.5), 5.5);
        let log = Vary::parse("kr1=1..100:log").expect("log, no count");
        assert!((log.at_fraction(0.5) - 10.0).abs() < 1e-12);
        let list = Vary::parse("baseline_kr1=0,1").expect("switch list");
        assert_eq!(list.at_fraction(0.49), 0.0);
        assert_eq!(list.at_fraction(0.51), 1.0);
        assert_eq!(list.at_fraction(0.999), 1.0);
    }
}
