//! `--points FILE.csv [--top N]`: the points of an earlier sweep's CSV (`adaptune sweep
//! --csv`) or a tune's history (`adaptune tune --history`), best first by that file's
//! own order (a sweep's `rank` column; a history's feasibility, objective and violation,
//! Deb's rules as the tune ranked them), to run again (e.g. with more seeds). The file's
//! gain columns define the points; a file whose point columns are not gains is refused,
//! naming the column. Read through [`crate::files::input`].

use super::csv::{CsvError, parse_csv, records};
use super::points::Point;
use super::vary::{targets_of, valid_names};
use crate::files::input::{InputKind, read_input};
use std::cmp::Ordering;
use std::path::Path;

/// The first line of a tune's history (`crate::tune::history::HISTORY_HEADER` is this).
pub const TUNE_HISTORY_HEADER: &str = "# adaptune tune history";

/// The points a file lists, best first.
#[derive(Debug, Clone, PartialEq)]
pub struct Listed {
    /// The gain columns, in the file's order.
    pub names: Vec<String>,
    /// Distinct points, best first.
    pub points: Vec<Point>,
    /// "sweep CSV" or "tune history".
    pub kind: &'static str,
}

/// Why `--points` cannot use a file; every message names the flag and the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--points {path}: {message}")]
pub struct ListedError {
    pub path: String,
    pub message: String,
}

/// A history row's standing: (class of Deb's rules, objective, violation, evaluation).
type Standing = (u8, f64, f64, usize);

/// Reads the points of `path`, best first, at most `top` of them.
pub fn read_points(path: &Path, top: Option<usize>) -> Result<Listed, ListedError> {
    let err = |message: String| ListedError {
        path: path.display().to_string(),
        message,
    };
    let text = read_input(path, InputKind::SweepCsv).map_err(|e| err(e.reason()))?;
    let mut listed = if text.starts_with(TUNE_HISTORY_HEADER) {
        history_points(&text).map_err(err)?
    } else {
        sweep_points(&text, &path.display().to_string()).map_err(|e| err(e.to_string()))?
    };
    if let Some(bad) = listed.names.iter().find(|n| targets_of(n).is_none()) {
        return Err(err(format!(
            "the column `{bad}` is not a gain, so the file's points are not gains to run; the gains are {}",
            valid_names().join(", ")
        )));
    }
    if listed.points.is_empty() {
        return Err(err(format!("the {} lists no point", listed.kind)));
    }
    if let Some(n) = top {
        listed.points.truncate(n);
    }
    Ok(listed)
}

/// A sweep CSV's points in the order of its `rank` column (first row for ties).
fn sweep_points(text: &str, origin: &str) -> Result<Listed, CsvError> {
    let csv = parse_csv(text, origin)?;
    let mut best: Vec<(usize, Point)> = Vec::new();
    for row in csv.rows {
        let rank = if row.rank == 0 { usize::MAX } else { row.rank };
        match best.iter_mut().find(|(_, p)| same(p, &row.values)) {
            Some(entry) => entry.0 = entry.0.min(rank),
            None => best.push((rank, row.values)),
        }
    }
    best.sort_by_key(|(rank, _)| *rank);
    Ok(Listed {
        names: csv.names,
        points: best.into_iter().map(|(_, p)| p).collect(),
        kind: "sweep CSV",
    })
}

fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// A tune history's points in Deb's order: feasible by objective, then ok by violation,
/// then the rest; ties by evaluation.
fn history_points(text: &str) -> Result<Listed, String> {
    let body: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    let recs =
        records(&body).map_err(|(line, m)| format!("after its comments, line {line}: {m}"))?;
    let mut recs = recs
        .into_iter()
        .filter(|(_, r)| !(r.len() == 1 && r[0].is_empty()));
    let Some((_, head)) = recs.next() else {
        return Err("a tune history without its header row".into());
    };
    let col = |name: &str| head.iter().position(|c| c == name);
    let (Some(0), Some(1), Some(status), Some(feasible), Some(objective), Some(violation)) = (
        col("evaluation"),
        col("generation"),
        col("status"),
        col("feasible"),
        col("objective"),
        col("violation"),
    ) else {
        return Err("not a tune history: its header must start evaluation,generation, then the gains, then status,feasible,objective,violation".into());
    };
    let names = head[2..status].to_vec();
    let mut rows: Vec<(Standing, Point)> = Vec::new();
    for (line, rec) in recs {
        let cell = |i: usize| rec.get(i).map(String::as_str).unwrap_or("");
        let number = |i: usize| -> Result<f64, String> {
            cell(i).parse::<f64>().map_err(|_| {
                format!(
                    "row at line {line}: {}: `{}` is not a number",
                    head[i],
                    cell(i)
                )
            })
        };
        let values = (2..status).map(number).collect::<Result<Vec<f64>, _>>()?;
        let class = match (cell(status), cell(feasible)) {
            ("ok", "true") => 0,
            ("ok", _) => 1,
            _ => 2,
        };
        let index = rows.len();
        let standing = (class, number(objective)?, number(violation)?, index);
        rows.push((standing, values));
    }
    rows.sort_by(|(a, _), (b, _)| cmp_standing(a, b));
    let mut points: Vec<Point> = Vec::new();
    for (_, p) in rows {
        if !points.iter().any(|q| same(q, &p)) {
            points.push(p);
        }
    }
    Ok(Listed {
        names,
        points,
        kind: "tune history",
    })
}

fn cmp_standing(a: &Standing, b: &Standing) -> Ordering {
    a.0.cmp(&b.0)
        .then_with(|| match a.0 {
            0 => a.1.total_cmp(&b.1),
            1 => a.2.total_cmp(&b.2).then(a.1.total_cmp(&b.1)),
            _ => Ordering::Equal,
        })
        .then(a.3.cmp(&b.3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_history_lists_feasible_points_first_by_objective_then_by_violation() {
        let text = "# adaptune tune history\n# settings: x\n\
            evaluation,generation,kr1,gamma,status,feasible,objective,violation,runs\n\
            0,0,1,2,ok,false,0.1,0.5,1\n\
            1,1,3,4,ok,true,0.4,0,1\n\
            2,1,5,6,fault,false,inf,inf,1\n\
            3,1,7,8,ok,true,0.2,0,1\n\
            4,2,9,9,ok,false,0.5,0.2,1\n\
            5,2,7,8,ok,true,0.2,0,1\n";
        let listed = history_points(text).expect("history");
        assert_eq!(listed.names, vec!["kr1", "gamma"]);
        assert_eq!(
            listed.points,
            vec![
                vec![7.0, 8.0],
                vec![3.0, 4.0],
                vec![9.0, 9.0],
                vec![1.0, 2.0],
                vec![5.0, 6.0]
            ],
            "feasible by objective, then by violation, failed last, each point once"
        );
        let e = history_points("# x\nevaluation,kr1,status\n1,2,ok\n").expect_err("header");
        assert!(e.contains("not a tune history"), "{e}");
        let e = history_points(&text.replace("0,0,1,2", "0,0,x,2")).expect_err("number");
        assert!(e.contains("kr1: `x` is not a number"), "{e}");
    }
}
