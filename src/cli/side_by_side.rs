//! Two runs' metrics side by side, as `compare` and `replay` print them: A, B, Δ = B − A and
//! Δ%, per row of the run report, with the metrics recomputed from the samples by the
//! same code as `adaptune run` ([`crate::replay::metrics_of`]).

use crate::metrics::Metrics;
use crate::numfmt::num;
use serde_json::json;
use std::fmt::Write;

/// One row: its label and how to read it from the metrics (`None`: not reached).
type Row = (String, Box<dyn Fn(&Metrics) -> Option<f64>>);

fn rows() -> Vec<Row> {
    let mut v: Vec<Row> = Vec::new();
    for i in 0..2 {
        v.push((
            format!("E_IAE M{} (kg)", i + 1),
            Box::new(move |m| m.iae_mass_kg.get(i).copied()),
        ));
    }
    for i in 0..2 {
        v.push((
            format!("E_IAE q{} (rad)", i + 1),
            Box::new(move |m| m.iae_q_rad.get(i).copied()),
        ));
    }
    for i in 0..2 {
        v.push((
            format!("m̂{} time to stay in 2% (s)", i + 1),
            Box::new(move |m| m.time_to_2pct_s.get(i).copied().flatten()),
        ));
    }
    for i in 0..2 {
        v.push((
            format!("m̂{} final (kg)", i + 1),
            Box::new(move |m| m.final_theta_hat_kg.get(i).copied()),
        ));
    }
    v.push((
        "max cond(W) after 5 s".into(),
        Box::new(|m| m.max_cond_w_after_5s),
    ));
    for i in 0..2 {
        v.push((
            format!("peak |τ{}| (N·m)", i + 1),
            Box::new(move |m| m.peak_tau_nm.get(i).copied()),
        ));
    }
    for i in 0..2 {
        v.push((
            format!("chattering τ{} (N·m/s)", i + 1),
            Box::new(move |m| m.chattering_nm_per_s.get(i).copied()),
        ));
    }
    v
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "never".into(), num)
}

/// The table: a header naming A and B, then one line per row.
pub fn table(a_name: &str, a: &Metrics, b_name: &str, b: &Metrics) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<30}{:>14}{:>14}{:>14}{:>10}",
        "", a_name, b_name, "Δ = B − A", "Δ%"
    );
    for (label, get) in rows() {
        let (va, vb) = (get(a), get(b));
        let (delta, pct) = match (va, vb) {
            (Some(x), Some(y)) => {
                let d = y - x;
                let pct = if x != 0.0 {
                    format!("{}%", num(100.0 * d / x.abs()))
                } else if d == 0.0 {
                    "0%".into()
                } else {
                    "-".into()
                };
                (num(d), pct)
            }
            _ => ("-".into(), "-".into()),
        };
        let _ = writeln!(
            o,
            "{label:<30}{:>14}{:>14}{delta:>14}{pct:>10}",
            cell(va),
            cell(vb)
        );
    }
    o
}

/// The same as JSON: `{rows: [{metric, a, b, delta, delta_pct}]}`.
pub fn json_rows(a: &Metrics, b: &Metrics) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = rows()
        .into_iter()
        .map(|(label, get)| {
            let (va, vb) = (get(a), get(b));
            let delta = va.zip(vb).map(|(x, y)| y - x);
            let pct = va
                .zip(delta)
                .and_then(|(x, d)| (x != 0.0).then(|| 100.0 * d / x.abs()));
            json!({"metric": label, "a": va, "b": vb, "delta": delta, "delta_pct": pct})
        })
        .collect();
    json!(rows)
}
