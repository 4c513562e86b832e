//! The per-sample CSV: one row per control sample, columns documented in the README. It
//! holds everything a replay needs per sample (measured q and q̇, the demand with its
//! derivatives, the applied τ) and what compare needs (the estimates and the truth).

use crate::model::VecN;
use crate::sample::Sample;
use std::io::{self, Write};

/// Writes samples as CSV rows; values use Rust's shortest round-trip float format.
///
/// Each row is formatted whole and handed to `out` in one `write_all`, so a `BufWriter`
/// below only ever holds, and flushes, whole rows: a process killed between two writes (a
/// second Ctrl-C, SIGKILL) leaves a file that ends on a whole row.
pub struct CsvWriter<W: Write, const N: usize> {
    out: W,
    theta_true: VecN<N>,
    twin: bool,
    /// The row being formatted (reused: no allocation per row once grown).
    row: Vec<u8>,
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
        out.write_all(format!("{}\n", header.join(",")).as_bytes())?;
        Ok(Self {
            out,
            theta_true,
            twin,
            row: Vec::with_capacity(512),
        })
    }

    /// The column names, in order (joints and parameters numbered from 1), without the
    /// twin's: [`crate::sample::csv_columns`].
    pub fn header() -> Vec<String> {
        crate::sample::csv_columns::<N>()
    }

    pub fn write(&mut self, s: &Sample<N>) -> io::Result<()> {
        self.row.clear();
        self.format_row(s)?;
        self.out.write_all(&self.row)
    }

    fn format_row(&mut self, s: &Sample<N>) -> io::Result<()> {
        let w = &mut self.row;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A file that keeps each write it was given, as the OS would see them.
    #[derive(Debug, Default)]
    struct Writes(Vec<Vec<u8>>);

    impl Write for Writes {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.0.push(buf.to_vec());
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_buffered_csv_reaches_the_file_in_whole_rows_only() {
        let sample = Sample::<2>::zero();
        // A buffer that fills every few rows, at a place that is never a row's end.
        let out = io::BufWriter::with_capacity(1000, Writes::default());
        let mut w = CsvWriter::new(out, VecN::<2>::new(2.35, 3.0)).expect("header");
        for k in 0..100 {
            w.write(&Sample {
                k,
                t_s: k as f64 * 1e-3,
                ..sample
            })
            .expect("row");
        }
        let writes = w.finish().expect("flush").into_inner().expect("inner").0;
        assert!(
            writes.len() > 5,
            "the buffer flushed {} times",
            writes.len()
        );
        for (i, bytes) in writes.iter().enumerate() {
            assert_eq!(bytes.last(), Some(&b'\n'), "write {i} ends mid-row");
        }
    }
}
