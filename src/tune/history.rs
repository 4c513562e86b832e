//! The tune's history (`--history PATH.csv`): one row per evaluation with its gains, its
//! robust figures and per metric the worst and mean over its runs and which run was the
//! worst; and its reader for `--resume`. The file starts with [`HISTORY_HEADER`] and a
//! line of the settings that decide the evaluations (scenario, axes, requirements,
//! objective, seeds, plant samples, rng seed, population): a history of other settings is
//! refused, since its rows would not be this tune's. Numbers are in Rust's shortest
//! round-trip form, so a resumed tune reads back each evaluation bit for bit.

use super::evaluate::{Evaluation, MetricStat, Problem, RunLabel};
use super::search::{Known, key};
use crate::sweep::csv::{quote, records};
use crate::sweep::row::{METRICS, Status};
use std::fmt::Write as _;

/// The first line of a history, by which the output plan knows it may replace the file.
pub const HISTORY_HEADER: &str = crate::sweep::listed::TUNE_HISTORY_HEADER;
const SETTINGS: &str = "# settings: ";

/// The settings line of a tune: what a resumed tune must share.
pub fn settings(problem: &Problem, rng_seed: u64, population: usize) -> String {
    let b = &problem.base;
    let axes: Vec<String> = problem.axes.iter().map(|a| a.text()).collect();
    let reqs: Vec<String> = problem.requirements.iter().map(|r| r.to_string()).collect();
    let unc: Vec<String> = problem
        .uncertain
        .iter()
        .map(|u| format!("{}={}..{}", u.name, u.lo, u.hi))
        .collect();
    let seeds: Vec<String> = problem.seeds.iter().map(|s| s.to_string()).collect();
    let start: Vec<String> = b
        .gains
        .entries()
        .iter()
        .map(|(id, v)| format!("{}={v}", id.key()))
        .collect();
    format!(
        "scenario={:?} algorithm={} rate_hz={} duration_s={} gains=[{}] vary=[{}] require=[{}] minimize=[{}] seeds=[{}] robust={} uncertain=[{}] samples={} rng_seed={rng_seed} population={population}",
        b.name,
        b.algorithm,
        b.rate_hz,
        b.duration_s,
        start.join(" "),
        axes.join(" "),
        reqs.join("; "),
        problem.objective,
        seeds.join(","),
        problem.robust.name(),
        unc.join(" "),
        if problem.uncertain.is_empty() {
            0
        } else {
            problem.samples.len()
        },
    )
}

fn opt(x: Option<f64>) -> String {
    x.map(|x| x.to_string()).unwrap_or_default()
}

fn header(problem: &Problem) -> Vec<String> {
    let mut h = vec!["evaluation".to_string(), "generation".to_string()];
    h.extend(problem.axes.iter().map(|a| a.name.clone()));
    h.extend(
        [
            "status",
            "feasible",
            "objective",
            "violation",
            "runs",
            "failed_runs",
        ]
        .map(String::from),
    );
    h.extend((1..=problem.requirements.len()).map(|i| format!("require{i}")));
    for m in METRICS {
        for s in ["worst", "mean", "worst_seed", "worst_sample"] {
            h.push(format!("{m}_{s}"));
        }
    }
    h.push("message".into());
    h
}

/// The whole history file.
pub fn to_history(problem: &Problem, settings: &str, evaluations: &[Evaluation]) -> String {
    let mut out = format!("{HISTORY_HEADER}\n{SETTINGS}{settings}\n");
    out.push_str(&header(problem).join(","));
    out.push('\n');
    for e in evaluations {
        let mut cells = vec![(e.index + 1).to_string(), e.generation.to_string()];
        cells.extend(e.values.iter().map(|v| v.to_string()));
        cells.push(e.status.name().into());
        cells.push(e.feasible().to_string());
        cells.push(e.objective.to_string());
        cells.push(e.violation.to_string());
        cells.push(e.runs.to_string());
        cells.push(e.failed_runs.to_string());
        cells.extend(e.figures.iter().map(|x| opt(*x)));
        for s in &e.stats {
            cells.push(opt(s.worst));
            cells.push(opt(s.mean));
            cells.push(s.worst_run.map(|l| l.seed.to_string()).unwrap_or_default());
            cells.push(
                s.worst_run
                    .map(|l| (l.sample + 1).to_string())
                    .unwrap_or_default(),
            );
        }
        cells.push(quote(&e.message));
        let _ = writeln!(out, "{}", cells.join(","));
    }
    out
}

/// Reads a history back as the evaluations it holds, refusing one of other settings.
/// `origin` names the file (`--resume PATH`) in errors.
pub fn parse_history(
    text: &str,
    origin: &str,
    problem: &Problem,
    settings: &str,
) -> Result<Known, String> {
    let mut lines = text.splitn(3, '\n');
    if lines.next().map(str::trim_end) != Some(HISTORY_HEADER) {
        return Err(format!(
            "{origin}: not a tune history (its first line is not `{HISTORY_HEADER}`)"
        ));
    }
    let theirs = lines
        .next()
        .and_then(|l| l.trim_end().strip_prefix(SETTINGS))
        .ok_or_else(|| format!("{origin}: line 2 is not the `{SETTINGS}…` line"))?;
    if theirs != settings {
        let differ: Vec<String> = split_settings(theirs)
            .into_iter()
            .zip(split_settings(settings))
            .filter(|(a, b)| a != b)
            .map(|(a, b)| format!("it has {a}, this tune {b}"))
            .collect();
        return Err(format!(
            "{origin} was written by a tune with other settings ({}); resume with the same scenario, --vary, --require, --minimize, --seeds, --robust, --uncertain, --rng-seed and --population",
            if differ.is_empty() {
                "its settings line differs".to_string()
            } else {
                differ.join("; ")
            }
        ));
    }
    let body = lines.next().unwrap_or("");
    let recs = records(body).map_err(|(line, m)| format!("{origin}: line {}: {m}", line + 2))?;
    let mut recs = recs.into_iter();
    let expected = header(problem);
    match recs.next() {
        Some((_, h)) if h == expected => {}
        _ => return Err(format!("{origin}: line 3 is not this tune's column header")),
    }
    let n = problem.axes.len();
    let r = problem.requirements.len();
    let mut known = Known::new();
    for (line, cells) in recs {
        let line = line + 2;
        if cells.len() == 1 && cells[0].is_empty() {
            continue;
        }
        if cells.len() != expected.len() {
            return Err(format!(
                "{origin}: line {line} has {} cells, the header {}",
                cells.len(),
                expected.len()
            ));
        }
        let bad = |col: usize| {
            format!(
                "{origin}: line {line}, column {}: `{}` is not valid",
                expected[col], cells[col]
            )
        };
        let f = |col: usize| cells[col].parse::<f64>().map_err(|_| bad(col));
        let fo = |col: usize| -> Result<Option<f64>, String> {
            if cells[col].is_empty() {
                Ok(None)
            } else {
                f(col).map(Some)
            }
        };
        let u = |col: usize| cells[col].parse::<usize>().map_err(|_| bad(col));
        let index = u(0)?.saturating_sub(1);
        let generation = u(1)?;
        let values = (0..n)
            .map(|i| f(2 + i))
            .collect::<Result<Vec<f64>, String>>()?;
        let c = 2 + n;
        let status = Status::parse(&cells[c]).ok_or_else(|| bad(c))?;
        let figures = (0..r)
            .map(|i| fo(c + 6 + i))
            .collect::<Result<Vec<_>, _>>()?;
        let mut stats = Vec::with_capacity(METRICS.len());
        let s0 = c + 6 + r;
        for m in 0..METRICS.len() {
            let at = s0 + 4 * m;
            let seed = if cells[at + 2].is_empty() {
                None
            } else {
                Some(cells[at + 2].parse::<u64>().map_err(|_| bad(at + 2))?)
            };
            let sample = if cells[at + 3].is_empty() {
                None
            } else {
                Some(u(at + 3)?.saturating_sub(1))
            };
            stats.push(MetricStat {
                worst: fo(at)?,
                mean: fo(at + 1)?,
                worst_run: seed
                    .zip(sample)
                    .map(|(seed, sample)| RunLabel { seed, sample }),
            });
        }
        let e = Evaluation {
            index,
            generation,
            values,
            status,
            message: cells[expected.len() - 1].clone(),
            runs: u(c + 4)?,
            failed_runs: u(c + 5)?,
            objective: f(c + 2)?,
            figures,
            violation: f(c + 3)?,
            stats,
        };
        known.insert(key(&e.values), e);
    }
    Ok(known)
}

/// The settings line's `key=value` items (values in brackets kept whole).
fn split_settings(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut quoted = false;
    let mut item = String::new();
    for c in s.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' if !quoted => depth += 1,
            ']' if !quoted => depth -= 1,
            ' ' if depth == 0 && !quoted => {
                out.push(std::mem::take(&mut item));
                continue;
            }
            _ => {}
        }
        item.push(c);
    }
    out.push(item);
    out
}
