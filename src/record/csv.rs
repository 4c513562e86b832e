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
    twin: bool,
}

impl<W: Write, const N: usize> CsvWriter<W, N> {
    /// Writes the header line.
    pub fn new(out: W, theta_true: VecN<N>) -> io::Result<Self> {
        Self::with_twin(out, theta_true, false)
    }

    /// [`Self::new`], with the sim twin's columns `q_twin1_rad …` last when `twin` (a run
    /// beside a CAN plant). A sample without the twin's prediction leaves them empty.
    pub fn with_twin(mut out: W, theta_true: VecN<N>, twin: bool) -> io::Result<Self> {
        let mut header = Self::header();
        if twin {
            header.extend((1..=N).map(|i| format!("q_twin{i}_rad")));
        }
        writeln!(out, "{}", header.join(","))?;
        Ok(Self {
            out,
            theta_true,
            twin,
        })
    }

    /// The column names, in order (joints and parameters numbered from 1), without the
    /// twin's.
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
        if self.twin {
            let valid = s.flags & crate::sample::flags::TWIN != 0;
            for x in s.q_twin_rad.iter() {
                if valid {
                    write!(w, ",{x}")?;
                } else {
                    write!(w, ",")?;
                }
            }
        }
        writeln!(w)
    }

    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
