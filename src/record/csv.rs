//! The per-sample CSV: one row per control sample, columns documented in the README. It
//! holds everything a replay needs per sample (measured q and q̇, the demand with its
//! derivatives, the applied τ) and what compare needs (the estimates and the truth).

use crate::model::VecN;
use crate::sample::Sample;
use std::io::{self, Write};

/// Writes samples as CSV rows; values use Rust's shortest round-trip float format.
pub struct CsvWriter<W: Write, const N: usize> {
    out: W,
    theta_true: VecN<N>,
}

impl<W: Write, const N: usize> CsvWriter<W, N> {
    /// Writes the header line.
    pub fn new(mut out: W, theta_true: VecN<N>) -> io::Result<Self> {
        writeln!(out, "{}", Self::header().join(","))?;
        Ok(Self { out, theta_true })
    }

    /// The column names, in order (joints and parameters numbered from 1).
    pub fn header() -> Vec<String> {
        let mut h = vec!["t_s".to_string()];
        let per = |h: &mut Vec<String>, name: &str, unit: &str| {
            for i in 1..=N {
                h.push(format!("{name}{i}{unit}"));
            }
        };
        per(&mut h, "q", "_rad");
        per(&mut h, "qd", "_rad");
        per(&mut h, "qdot", "_rad_s");
        per(&mut h, "tau", "_nm");
        per(&mut h, "m_hat", "_kg");
        per(&mut h, "m_true", "_kg");
        h.push("cond_w".into());
        h.push("lambda_min_w".into());
        per(&mut h, "R", "");
        per(&mut h, "wtheta_n", "");
        per(&mut h, "qd_dot", "_rad_s");
        per(&mut h, "qd_ddot", "_rad_s2");
        h
    }

    pub fn write(&mut self, s: &Sample<N>) -> io::Result<()> {
        let w = &mut self.out;
        write!(w, "{}", s.t_s)?;
        for v in [
            &s.q_rad,
            &s.qd_rad,
            &s.qdot_rad_s,
            &s.tau_nm,
            &s.theta_hat_kg,
            &self.theta_true,
        ] {
            for x in v.iter() {
                write!(w, ",{x}")?;
            }
        }
        write!(w, ",{},{}", s.cond_w, s.lambda_min_w)?;
        for v in [&s.big_r, &s.w_err, &s.qd_dot_rad_s, &s.qd_ddot_rad_s2] {
            for x in v.iter() {
                write!(w, ",{x}")?;
            }
        }
        writeln!(w)
    }

    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
