//! `--objective EXPR`: a weighted sum of metric columns, e.g.
//! `iae_m1_kg + iae_m2_kg + 1e-5*chatter2_nm_s`. Lower is better. A term is a metric
//! name with optional numeric factors (`2*x`, `x*1e-5`, `-x`); a metric a run has no value
//! for (an estimate that never converged) makes its objective +∞, so it ranks after every
//! run that has one.

use super::row::{METRICS, MetricValues};
use std::fmt;

/// The default objective: the summed mass E_IAE.
pub const DEFAULT_OBJECTIVE: &str = "iae_m1_kg + iae_m2_kg";

/// A parsed objective: (weight, metric column) terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    pub terms: Vec<(f64, usize)>,
}

/// Why an objective could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--objective {text}: {message}")]
pub struct ObjectiveError {
    pub text: String,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Plus,
    Minus,
    Times,
}

fn tokens(text: &str) -> Result<Vec<Token>, String> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        match c {
            ' ' | '\t' => i += 1,
            '+' => {
                out.push(Token::Plus);
                i += 1;
            }
            '-' => {
                out.push(Token::Minus);
                i += 1;
            }
            '*' => {
                out.push(Token::Times);
                i += 1;
            }
            '0'..='9' | '.' => {
                let start = i;
                while i < chars.len() {
                    let d = chars[i];
                    let exponent_sign =
                        (d == '-' || d == '+') && i > start && matches!(chars[i - 1], 'e' | 'E');
                    if d.is_ascii_digit() || d == '.' || d == 'e' || d == 'E' || exponent_sign {
                        i += 1;
                    } else {
                        break;
                    }
                }
                let s: String = chars[start..i].iter().collect();
                let x: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
                if !x.is_finite() {
                    return Err(format!("`{s}` is not a finite number"));
                }
                out.push(Token::Number(x));
            }
            c if c.is_ascii_alphabetic() || c == '_' => {
                let start = i;
                while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                    i += 1;
                }
                out.push(Token::Name(chars[start..i].iter().collect()));
            }
            other => {
                return Err(format!(
                    "unexpected `{other}`; write a weighted sum such as {DEFAULT_OBJECTIVE} + 1e-5*chatter2_nm_s"
                ));
            }
        }
    }
    Ok(out)
}

impl Objective {
    /// Parses a weighted sum of metric names.
    pub fn parse(text: &str) -> Result<Objective, ObjectiveError> {
        let err = |message: String| ObjectiveError {
            text: text.to_string(),
            message,
        };
        let toks = tokens(text).map_err(err)?;
        if toks.is_empty() {
            return Err(err(format!(
                "empty; give a weighted sum of metrics such as {DEFAULT_OBJECTIVE}"
            )));
        }
        let mut terms: Vec<(f64, usize)> = Vec::new();
        let mut i = 0;
        while i < toks.len() {
            let mut weight = 1.0;
            // Signs before the term (`-x`, `a - b`, `a + -b`).
            let mut signed = false;
            while let Some(t @ (Token::Plus | Token::Minus)) = toks.get(i) {
                if *t == Token::Minus {
                    weight = -weight;
                }
                signed = true;
                i += 1;
            }
            if i > 0 && !signed {
                return Err(err("terms must be joined by + or -".into()));
            }
            let mut metric: Option<usize> = None;
            loop {
                match toks.get(i) {
                    Some(Token::Number(x)) => weight *= x,
                    Some(Token::Name(name)) => {
                        let Some(col) = METRICS.iter().position(|m| m == name) else {
                            return Err(err(format!(
                                "unknown metric `{name}`; the metrics are {}",
                                METRICS.join(", ")
                            )));
                        };
                        if metric.is_some() {
                            return Err(err(format!(
                                "a term multiplies two metrics (`{name}`); the objective is a weighted sum"
                            )));
                        }
                        metric = Some(col);
                    }
                    _ => return Err(err("expected a number or a metric name".into())),
                }
                i += 1;
                if toks.get(i) == Some(&Token::Times) {
                    i += 1;
                } else {
                    break;
                }
            }
            let Some(col) = metric else {
                return Err(err(
                    "a term without a metric (a constant) does not change the ranking; remove it"
                        .into(),
                ));
            };
            terms.push((weight, col));
        }
        Ok(Objective { terms })
    }

    /// The objective of one run's metrics (+∞ when a metric it uses has no value).
    pub fn eval(&self, metrics: &MetricValues) -> f64 {
        self.terms
            .iter()
            .map(|&(w, col)| match metrics[col] {
                Some(x) => w * x,
                None => f64::INFINITY,
            })
            .sum()
    }

    /// Whether the objective uses metric column `col`.
    pub fn uses(&self, col: usize) -> bool {
        self.terms.iter().any(|&(_, c)| c == col)
    }
}

impl Default for Objective {
    fn default() -> Self {
        Objective {
            terms: vec![(1.0, 0), (1.0, 1)],
        }
    }
}

impl fmt::Display for Objective {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, &(w, col)) in self.terms.iter().enumerate() {
            let (sign, w) = if w < 0.0 { ("-", -w) } else { ("+", w) };
            match (i, sign) {
                (0, "-") => f.write_str("-")?,
                (0, _) => {}
                _ => write!(f, " {sign} ")?,
            }
            if w != 1.0 {
                write!(f, "{w}*")?;
            }
            f.write_str(METRICS[col])?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(pairs: &[(usize, f64)]) -> MetricValues {
        let mut m = [Some(0.0); METRICS.len()];
        for &(i, x) in pairs {
            m[i] = Some(x);
        }
        m
    }

    #[test]
    fn the_default_is_the_summed_mass_error() {
        let o = Objective::parse(DEFAULT_OBJECTIVE).expect("default");
        assert_eq!(o, Objective::default());
        assert_eq!(o.eval(&values(&[(0, 0.25), (1, 0.5), (4, 99.0)])), 0.75);
        assert_eq!(o.to_string(), DEFAULT_OBJECTIVE);
    }

    #[test]
    fn weights_signs_and_exponents() {
        let o = Objective::parse("iae_m1_kg + iae_m2_kg + 1e-5*chatter2_nm_s - 2 * iae_q1_rad")
            .expect("weighted");
        assert_eq!(o.terms, vec![(1.0, 0), (1.0, 1), (1e-5, 5), (-2.0, 2)]);
        let m = values(&[(0, 1.0), (1, 2.0), (5, 1e5), (2, 0.5)]);
        assert_eq!(o.eval(&m), 1.0 + 2.0 + 1.0 - 1.0);
        assert_eq!(
            Objective::parse("chatter1_nm_s*2e-3")
                .expect("factor after")
                .terms,
            vec![(2e-3, 4)]
        );
        assert_eq!(
            Objective::parse("-iae_q2_rad")
                .expect("leading minus")
                .terms,
            vec![(-1.0, 3)]
        );
        let round = Objective::parse(&o.to_string()).expect("its own text parses");
        assert_eq!(round, o);
    }

    #[test]
    fn a_missing_value_makes_the_objective_infinite() {
        let o = Objective::parse("t2pct_m2_s").expect("t2pct");
        let mut m = values(&[]);
        m[9] = None;
        assert_eq!(o.eval(&m), f64::INFINITY);
    }

    #[test]
    fn a_bad_expression_names_the_unknown_metric_and_lists_the_valid_ones() {
        let e = Objective::parse("iae_m1_kg + iae_m3_kg").expect_err("unknown");
        let text = e.to_string();
        assert!(text.contains("unknown metric `iae_m3_kg`"), "{text}");
        for m in METRICS {
            assert!(text.contains(m), "lists {m}: {text}");
        }
        for (bad, needle) in [
            ("", "empty"),
            ("iae_m1_kg iae_m2_kg", "joined by + or -"),
            ("iae_m1_kg * iae_m2_kg", "multiplies two metrics"),
            ("iae_m1_kg + 3", "without a metric"),
            ("iae_m1_kg / 2", "unexpected `/`"),
            ("iae_m1_kg +", "expected a number or a metric"),
            ("1e400*iae_m1_kg", "not a finite number"),
        ] {
            let e = Objective::parse(bad).expect_err(bad);
            assert!(e.to_string().contains(needle), "{bad:?}: {e}");
        }
    }
}
