//! The printed end of a sweep: the requirements and how many points meet them, the top 10
//! beside the scenario's own gains, the Pareto front, the faults and rejections; and the
//! same as JSON for scripts.

use crate::numfmt::num;
use crate::sweep::rank::PointSummary;
use crate::sweep::row::{METRICS, Row, Status};
use crate::sweep::{ParetoAxes, Ranking, pareto_front};
use serde_json::{Map, Value, json};
use std::fmt::Write;

/// How many points the summary lists.
pub const TOP: usize = 10;

fn cell(x: Option<f64>) -> String {
    match x {
        Some(x) => num(x),
        None => "—".into(),
    }
}

fn setting(names: &[String], values: &[f64]) -> String {
    names
        .iter()
        .zip(values)
        .map(|(n, v)| format!("{n} = {}", num(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The human-readable summary.
pub fn print_summary(
    names: &[String],
    ranking: &Ranking,
    points: &[PointSummary],
    baseline: Option<&PointSummary>,
) -> String {
    let objective = &ranking.objective;
    let mut o = String::new();
    let count = |s: Status| points.iter().filter(|p| p.status == s).count();
    let seeds = points.iter().map(|p| p.runs).max().unwrap_or(0);
    let _ = if seeds == 0 {
        writeln!(
            o,
            "objective: {objective} (lower is better; no run finished)"
        )
    } else {
        writeln!(
            o,
            "objective: {objective} (lower is better; {} over {seeds} seed{})",
            if ranking.robust == crate::sweep::Robust::Mean {
                "mean"
            } else {
                "worst"
            },
            if seeds == 1 { "" } else { "s" }
        )
    };
    if !ranking.requirements.is_empty() {
        let reqs: Vec<String> = ranking.requirements.iter().map(|r| r.to_string()).collect();
        let _ = writeln!(
            o,
            "requirements: {}; {} of {} point{} meet them all and rank first",
            reqs.join(", "),
            points.iter().filter(|p| p.feasible).count(),
            points.len(),
            if points.len() == 1 { "" } else { "s" },
        );
    }
    let _ = writeln!(
        o,
        "{} point{}: {} ok, {} fault, {} rejected",
        points.len(),
        if points.len() == 1 { "" } else { "s" },
        count(Status::Ok),
        count(Status::Fault),
        count(Status::Rejected)
    );
    let width = names.iter().map(|n| n.len()).max().unwrap_or(0).max(9);
    let head: Vec<String> = names.iter().map(|n| format!("{n:>width$}")).collect();
    let _ = writeln!(
        o,
        "\n{:<10} {}  {:>10} {:>10} {:>10} {:>10} {:>10} {:>12}  front",
        "rank",
        head.join(" "),
        "objective",
        "E_IAE M1",
        "E_IAE M2",
        "E_IAE q1",
        "E_IAE q2",
        "chatter Σ"
    );
    let line = |o: &mut String, label: &str, p: &PointSummary, front: bool| {
        let vals: Vec<String> = p
            .values
            .iter()
            .map(|v| format!("{:>width$}", num(*v)))
            .collect();
        let m = &p.metrics;
        let tail = match p.status {
            Status::Ok if !p.feasible => format!("  infeasible: Σ miss {}", num(p.violation)),
            Status::Ok if p.pareto && front => "  *".to_string(),
            Status::Ok => String::new(),
            other => format!("  {} (below)", other.name()),
        };
        let _ = writeln!(
            o,
            "{label:<10} {}  {:>10} {:>10} {:>10} {:>10} {:>10} {:>12}{tail}",
            vals.join(" "),
            cell(p.objective),
            cell(m[0]),
            cell(m[1]),
            cell(m[2]),
            cell(m[3]),
            cell(p.chatter_sum()),
        );
    };
    if let Some(b) = baseline {
        line(&mut o, "own gains", b, false);
    }
    for p in points.iter().take(TOP) {
        line(&mut o, &p.rank.to_string(), p, true);
    }
    if let (Some(b), Some(bo)) = (baseline, baseline.and_then(|b| b.objective)) {
        let better = points
            .iter()
            .filter(|p| p.objective.is_some_and(|x| x < bo))
            .count();
        let dominated = b
            .front
            .iter()
            .copied()
            .collect::<Option<Vec<f64>>>()
            .is_some_and(|e| {
                points.iter().any(|p| {
                    p.feasible
                        && p.front
                            .iter()
                            .zip(&e)
                            .all(|(x, y)| x.is_some_and(|x| x <= *y))
                        && p.front
                            .iter()
                            .zip(&e)
                            .any(|(x, y)| x.is_some_and(|x| x < *y))
                })
            });
        let _ = writeln!(
            o,
            "own gains: the scenario's ({}); {better} of {} point{} beat its objective{}",
            setting(names, &b.values),
            points.len(),
            if points.len() == 1 { "" } else { "s" },
            if dominated {
                ", and it is off the Pareto front"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(
        o,
        "chatter Σ: the summed chattering (N·m/s); *: on the Pareto front"
    );
    let front = pareto_front(points);
    let count = format!(
        "{} point{}",
        front.len(),
        if front.len() == 1 { "" } else { "s" }
    );
    if ranking.pareto == ParetoAxes::default() {
        let _ = writeln!(
            o,
            "\nPareto front: summed mass E_IAE (kg) against summed chattering (N·m/s), {count}"
        );
        for p in front {
            let _ = writeln!(
                o,
                "  {:<40} Σ E_IAE(M) {:>10}   chatter Σ {:>10}   rank {}",
                setting(names, &p.values),
                cell(p.iae_mass_sum()),
                cell(p.chatter_sum()),
                p.rank
            );
        }
    } else {
        let axes: Vec<String> = (0..ranking.pareto.axes.len())
            .map(|i| ranking.pareto.name(i))
            .collect();
        let _ = writeln!(o, "\nPareto front: {}, {count}", axes.join(" against "));
        for p in front {
            let cells: Vec<String> = axes
                .iter()
                .zip(&p.front)
                .map(|(a, x)| format!("{a} {:>10}", cell(*x)))
                .collect();
            let _ = writeln!(
                o,
                "  {:<40} {}   rank {}",
                setting(names, &p.values),
                cells.join("   "),
                p.rank
            );
        }
    }
    let failed: Vec<&PointSummary> = points.iter().filter(|p| p.status != Status::Ok).collect();
    if !failed.is_empty() {
        let _ = writeln!(o, "\nnot ranked ({}), e.g.:", failed.len());
        for p in failed.iter().take(3) {
            let _ = writeln!(
                o,
                "  {} ({}): {}",
                setting(names, &p.values),
                p.status.name(),
                p.message
            );
        }
    }
    o
}

fn values_map(names: &[String], values: &[f64]) -> Value {
    let m: Map<String, Value> = names
        .iter()
        .zip(values)
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    Value::Object(m)
}

fn metrics_map(metrics: &[Option<f64>]) -> Value {
    let m: Map<String, Value> = METRICS
        .iter()
        .zip(metrics)
        .map(|(n, v)| (n.to_string(), json!(v)))
        .collect();
    Value::Object(m)
}

fn point_json(names: &[String], ranking: &Ranking, p: &PointSummary) -> Value {
    let figures: Vec<Value> = ranking
        .requirements
        .iter()
        .zip(&p.figures)
        .map(|(r, x)| {
            json!({
                "requirement": r.to_string(),
                "figure": x,
                "violation": r.violation(*x),
            })
        })
        .collect();
    let mut doc = json!({
        "values": values_map(names, &p.values),
        "rank": p.rank,
        "pareto": p.pareto,
        "status": p.status,
        "message": p.message,
        "runs": p.runs,
        "ok_runs": p.ok_runs,
        "objective": p.objective,
        "feasible": p.feasible,
        "violation": p.violation,
        "requirements": figures,
    });
    // The metrics under the name of how the seeds made them: "mean" or "worst".
    doc[ranking.robust.name()] = metrics_map(&p.metrics);
    doc
}

/// The ranked sweep as JSON: the points in rank order, every row, the front and the
/// baseline. A value a run does not have (and a non-finite objective) is `null`.
pub fn summary_json(
    names: &[String],
    ranking: &Ranking,
    rows: &[Row],
    points: &[PointSummary],
    baseline: Option<&PointSummary>,
) -> String {
    let rows: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "values": values_map(names, &r.values),
                "seed": r.seed,
                "status": r.status,
                "message": r.message,
                "metrics": metrics_map(&r.metrics),
                "objective": r.objective,
                "pareto": r.pareto,
                "rank": r.rank,
            })
        })
        .collect();
    let doc = json!({
        "axes": names,
        "objective": ranking.objective.to_string(),
        "rank_by": ranking.robust.name(),
        "requirements": ranking.requirements.iter().map(|r| r.to_string()).collect::<Vec<_>>(),
        "pareto_axes": (0..ranking.pareto.axes.len()).map(|i| ranking.pareto.name(i)).collect::<Vec<_>>(),
        "points": points.iter().map(|p| point_json(names, ranking, p)).collect::<Vec<_>>(),
        "pareto_front": pareto_front(points).iter().map(|p| p.rank).collect::<Vec<_>>(),
        "baseline": baseline.map(|b| point_json(names, ranking, b)),
        "rows": rows,
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}
