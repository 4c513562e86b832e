//! The report of `adaptune tune`: the best feasible point (or the least violating one and
//! each requirement it misses, by how much), its requirements against their bounds, and
//! per metric the worst and mean over its runs with the run that was worst; as text or
//! as JSON.

use crate::numfmt::num;
use crate::sweep::row::METRICS;
use crate::tune::{Evaluation, Problem, TuneOutcome};
use serde_json::{Value, json};
use std::fmt::Write as _;

/// How one requirement stands at a point: its figure, met, and the miss (figure − bound,
/// signed so that positive is a miss) absolute and relative.
fn standing(problem: &Problem, e: &Evaluation, i: usize) -> (Option<f64>, bool, Option<f64>) {
    let r = &problem.requirements[i];
    let x = e.figures.get(i).copied().flatten();
    let met = e.status == crate::sweep::row::Status::Ok && r.violation(x) == 0.0;
    let miss = x.map(|x| match r.bound {
        crate::tune::Bound::AtMost => x - r.value,
        crate::tune::Bound::AtLeast => r.value - x,
    });
    (x, met, miss)
}

fn opt(x: Option<f64>) -> String {
    x.map_or("-".into(), num)
}

/// The text report.
pub fn report_text(problem: &Problem, outcome: &TuneOutcome) -> String {
    let mut s = String::new();
    let runs = problem.seeds.len() * problem.samples.len();
    let _ = writeln!(
        s,
        "{} evaluations of {} run{} each; first feasible: {}",
        outcome.evaluations.len(),
        runs,
        if runs == 1 { "" } else { "s" },
        outcome
            .first_feasible
            .map_or("none".to_string(), |k| format!("evaluation {k}"))
    );
    let Some(best) = outcome.best() else {
        s.push_str("no evaluation finished\n");
        return s;
    };
    if best.feasible() {
        let _ = writeln!(
            s,
            "best feasible point: evaluation {} (generation {}), {} {} = {}",
            best.index + 1,
            best.generation,
            problem.robust.name(),
            problem.objective,
            num(best.objective)
        );
    } else if best.status != crate::sweep::row::Status::Ok {
        let _ = writeln!(
            s,
            "no point ran on every seed and sample; the first failure: {}",
            best.message
        );
    } else {
        let _ = writeln!(
            s,
            "no feasible point; the least violating is evaluation {} (generation {}), total relative miss {}",
            best.index + 1,
            best.generation,
            num(best.violation)
        );
    }
    s.push_str("gains:\n");
    for (a, v) in problem.axes.iter().zip(&best.values) {
        let _ = writeln!(s, "  {:<10} {}", a.name, num(*v));
    }
    if !problem.requirements.is_empty() {
        let _ = writeln!(s, "requirements ({} over the runs):", problem.robust.name());
        for (i, r) in problem.requirements.iter().enumerate() {
            let (x, met, miss) = standing(problem, best, i);
            let verdict = if met {
                "met".to_string()
            } else {
                match miss {
                    Some(m) => format!(
                        "MISSED by {} ({:.1}%)",
                        num(m),
                        100.0 * m / r.value.abs().max(f64::MIN_POSITIVE)
                    ),
                    None => "MISSED (no value)".into(),
                }
            };
            let _ = writeln!(s, "  {:<26} {:>12}  {verdict}", r.to_string(), opt(x));
        }
    }
    let _ = writeln!(
        s,
        "metrics over the runs: {:>12} {:>12}  worst run",
        "worst", "mean"
    );
    for (m, st) in METRICS.iter().zip(&best.stats) {
        let _ = writeln!(
            s,
            "  {:<20} {:>12} {:>12}  {}",
            m,
            opt(st.worst),
            opt(st.mean),
            st.worst_run
                .filter(|_| st.worst.is_some())
                .map_or("-".into(), |l| problem.label_text(l))
        );
    }
    s
}

/// The JSON report.
pub fn report_json(problem: &Problem, outcome: &TuneOutcome) -> String {
    let best = outcome.best().map(|b| {
        let gains: serde_json::Map<String, Value> = problem
            .axes
            .iter()
            .zip(&b.values)
            .map(|(a, v)| (a.name.clone(), json!(v)))
            .collect();
        let reqs: Vec<Value> = problem
            .requirements
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let (x, met, miss) = standing(problem, b, i);
                json!({"requirement": r.to_string(), "figure": x, "met": met, "miss": miss})
            })
            .collect();
        let metrics: serde_json::Map<String, Value> = METRICS
            .iter()
            .zip(&b.stats)
            .map(|(m, st)| {
                (
                    m.to_string(),
                    json!({
                        "worst": st.worst,
                        "mean": st.mean,
                        "worst_run": st.worst_run.map(|l| json!({"seed": l.seed, "sample": l.sample + 1, "label": problem.label_text(l)})),
                    }),
                )
            })
            .collect();
        json!({
            "evaluation": b.index + 1,
            "generation": b.generation,
            "feasible": b.feasible(),
            "status": b.status.name(),
            "message": b.message,
            "gains": gains,
            "objective": b.objective.is_finite().then_some(b.objective),
            "violation": b.violation.is_finite().then_some(b.violation),
            "requirements": reqs,
            "metrics": metrics,
        })
    });
    let v = json!({
        "scenario": problem.base.name,
        "objective": problem.objective.to_string(),
        "robust": problem.robust.name(),
        "seeds": problem.seeds,
        "plant_samples": if problem.uncertain.is_empty() { 0 } else { problem.samples.len() },
        "evaluations": outcome.evaluations.len(),
        "replayed": outcome.replayed,
        "first_feasible": outcome.first_feasible,
        "stopped": outcome.stopped,
        "notes": outcome.notes,
        "elapsed_s": outcome.elapsed_s,
        "best": best,
    });
    serde_json::to_string_pretty(&v).unwrap_or_default()
}
