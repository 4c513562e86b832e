//! The printed report of a headless run: E_IAE beside the paper's values, then the extras.

use crate::control::Algorithm;
use crate::run::{RunEnd, RunOutcome};
use crate::scenario::{Scenario, paper};
use std::fmt::Write;

fn algo_column(a: Algorithm) -> usize {
    match a {
        Algorithm::Novel => 0,
        Algorithm::Gradient => 1,
        Algorithm::Ls => 2,
    }
}

fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 0.01 && x.abs() < 1e4 {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

/// The human-readable report, as `adaptune run` prints it.
pub fn format_report<const N: usize>(s: &Scenario<N>, outcomes: &[RunOutcome]) -> String {
    let mut o = String::new();
    let table = s.paper_table.and_then(paper::table);
    let title = if s.name.is_empty() {
        "scenario"
    } else {
        &s.name
    };
    let _ = writeln!(o, "{title}");
    let layers = if s.gains.eps_r == 0.0 && s.gains.eps_w == 0.0 {
        "boundary layers off (the paper's law)".to_string()
    } else {
        format!(
            "boundary layers eps_r = {}, eps_w = {}",
            s.gains.eps_r, s.gains.eps_w
        )
    };
    let _ = writeln!(
        o,
        "{} s at {} Hz (dt = {} ms), seed {}, disturbance {}, {layers}",
        s.duration_s,
        s.rate_hz,
        1000.0 / s.rate_hz,
        s.seed,
        if s.disturbance.enabled { "on" } else { "off" },
    );
    let l = &s.limits;
    let list = |v: &[f64], deg: bool| -> String {
        // Short forms: a limit of 1e308 reads `1e308`, not 309 digits.
        let f = |x: &f64| crate::numfmt::num(if deg { x.to_degrees() } else { *x });
        v.iter().map(f).collect::<Vec<_>>().join(", ")
    };
    let ranges: Vec<String> = (0..N)
        .map(|i| {
            format!(
                "q{} in [{}, {}] deg",
                i + 1,
                crate::numfmt::num(l.q_min_rad[i].to_degrees()),
                crate::numfmt::num(l.q_max_rad[i].to_degrees())
            )
        })
        .collect();
    let _ = writeln!(
        o,
        "limits: |tau| <= {} N·m (clamped); {}; |qdot| <= {} deg/s (fault)",
        list(&l.tau_max_nm, false),
        ranges.join(", "),
        list(&l.qdot_max_rad_s, true)
    );
    if let Some(t) = table {
        let _ = writeln!(o, "note: {}", t.note);
    }
    for out in outcomes {
        for w in &out.warnings {
            let _ = writeln!(o, "warning ({}): {w}", out.algorithm);
        }
        for e in &out.metrics.implausible_estimates {
            let _ = writeln!(o, "WARNING ({}): {e}", out.algorithm);
        }
        if let Some(t) = out.metrics.cond_w_infinite_from_s {
            let _ = writeln!(
                o,
                "warning ({}): cond(W) = ∞ from t = {} s ({} samples): W is not positive definite (λmin(W) ≤ 0 or decayed to nothing), so the estimates are not being excited",
                out.algorithm,
                crate::numfmt::num(t),
                out.metrics.cond_w_infinite_samples
            );
        }
        match &out.end {
            RunEnd::Complete => {}
            RunEnd::Interrupted { cause } => {
                let _ = writeln!(
                    o,
                    "stopped ({}): by {cause} at t = {} s; the figures cover 0 to {} s",
                    out.algorithm,
                    crate::numfmt::num(out.metrics.duration_s),
                    crate::numfmt::num(out.metrics.duration_s)
                );
            }
            RunEnd::Fault { .. } => {
                if let Some(text) = out.fault_text() {
                    let _ = writeln!(o, "FAULT ({}): {text}", out.algorithm);
                }
            }
        }
    }
    let _ = writeln!(o);

    // E_IAE table.
    let _ = write!(o, "{:<14}", "E_IAE");
    for out in outcomes {
        let _ = write!(o, "{:>12}", out.algorithm.name());
        if table.is_some() {
            let _ = write!(o, "{:>11}", "(paper)");
        }
    }
    let _ = writeln!(o);
    for row in 0..2 * N {
        let (label, unit) = if row < N {
            (format!("M{}", row + 1), "kg")
        } else {
            (format!("q{}", row - N + 1), "rad")
        };
        let _ = write!(o, "{:<14}", format!("{label} ({unit})"));
        for out in outcomes {
            let m = &out.metrics;
            let v = if row < N {
                m.iae_mass_kg[row]
            } else {
                m.iae_q_rad[row - N]
            };
            let cell = if out.fault().is_some() {
                "fault".to_string()
            } else {
                num(v)
            };
            let _ = write!(o, "{cell:>12}");
            if let Some(t) = table {
                let paper_row = paper::ROWS.iter().position(|r| *r == label);
                let pv = paper_row.map(|r| num(t.values[r][algo_column(out.algorithm)]));
                let _ = write!(o, "{:>11}", pv.unwrap_or_else(|| "-".into()));
            }
        }
        let _ = writeln!(o);
    }
    let _ = writeln!(o);

    // Extra figures.
    let _ = write!(o, "{:<30}", "other figures");
    for out in outcomes {
        let _ = write!(o, "{:>12}", out.algorithm.name());
    }
    let _ = writeln!(o);
    let mut line = |label: String, cell: &dyn Fn(&RunOutcome) -> String| {
        let _ = write!(o, "{label:<30}");
        for out in outcomes {
            let text = if out.fault().is_some() {
                "fault".to_string()
            } else {
                cell(out)
            };
            let _ = write!(o, "{text:>12}");
        }
        let _ = writeln!(o);
    };
    for i in 0..N {
        let truth = s.arm.masses_kg[i];
        line(format!("m̂{} final (true {truth} kg)", i + 1), &|r| {
            format!("{:.4}", r.metrics.final_theta_hat_kg[i])
        });
    }
    for i in 0..N {
        line(format!("m̂{} time to stay in 2% (s)", i + 1), &|r| {
            r.metrics.time_to_2pct_s[i].map_or("never".into(), |t| format!("{t:.2}"))
        });
    }
    line("max cond(W) after 5 s".into(), &|r| {
        let m = &r.metrics;
        if m.cond_w_infinite_from_s
            .is_some_and(|t| t >= crate::metrics::COND_W_AFTER_S)
        {
            "∞".into()
        } else {
            m.max_cond_w_after_5s.map_or("-".into(), num)
        }
    });
    for i in 0..N {
        line(format!("peak |τ{}| (N·m)", i + 1), &|r| {
            num(r.metrics.peak_tau_nm[i])
        });
    }
    for i in 0..N {
        line(format!("chattering τ{} (N·m/s)", i + 1), &|r| {
            num(r.metrics.chattering_nm_per_s[i])
        });
    }
    o
}

/// The metrics as JSON, for scripts.
pub fn report_json<const N: usize>(s: &Scenario<N>, outcomes: &[RunOutcome]) -> String {
    let table = s.paper_table.and_then(paper::table);
    let runs: Vec<serde_json::Value> = outcomes
        .iter()
        .map(|r| {
            let mut v = serde_json::to_value(r).unwrap_or(serde_json::Value::Null);
            if let (Some(t), Some(obj)) = (table, v.as_object_mut()) {
                let col = algo_column(r.algorithm);
                let paper: serde_json::Map<String, serde_json::Value> = paper::ROWS
                    .iter()
                    .enumerate()
                    .map(|(i, row)| (row.to_string(), t.values[i][col].into()))
                    .collect();
                obj.insert("paper".into(), paper.into());
            }
            v
        })
        .collect();
    let doc = serde_json::json!({
        "scenario": s.name,
        "paper_table": s.paper_table,
        "rate_hz": s.rate_hz,
        "duration_s": s.duration_s,
        "seed": s.seed,
        "eps_r": s.gains.eps_r,
        "eps_w": s.gains.eps_w,
        "runs": runs,
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}
