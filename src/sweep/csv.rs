//! The sweep's CSV: one row per point and seed, with the columns
//! `<varied names…>, seed, status, message, <METRICS…>, objective, pareto, rank`, and its
//! reader for `--merge`. Numbers are written in Rust's shortest round-trip form, so a
//! merged file ranks bit for bit as the sweep did; a value a run does not have is an empty
//! cell. Text cells are quoted as RFC 4180 says when they hold a comma, quote or newline.

use super::provenance::{PREFIX, Provenance};
use super::row::{METRICS, Row, Status};
use std::fmt::Write as _;
use std::path::Path;

/// The fixed columns after the varied names.
pub fn fixed_columns() -> Vec<&'static str> {
    let mut c = vec!["seed", "status", "message"];
    c.extend(METRICS);
    c.extend(["objective", "pareto", "rank"]);
    c
}

/// The header line's cells for these axis names.
pub fn header(names: &[String]) -> Vec<String> {
    names
        .iter()
        .cloned()
        .chain(fixed_columns().into_iter().map(String::from))
        .collect()
}

pub(crate) fn quote(cell: &str) -> String {
    if cell.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", cell.replace('"', "\"\""))
    } else {
        cell.to_string()
    }
}

fn opt(x: Option<f64>) -> String {
    x.map(|x| x.to_string()).unwrap_or_default()
}

/// The whole file: the provenance line, the header and the rows as given (ranked rows
/// are in rank order).
pub fn to_csv(provenance: &Provenance, names: &[String], rows: &[Row]) -> String {
    let mut out = provenance.line();
    out.push('\n');
    out += &header(names)
        .iter()
        .map(|c| quote(c))
        .collect::<Vec<_>>()
        .join(",");
    out.push('\n');
    for r in rows {
        let mut cells: Vec<String> = r.values.iter().map(|x| x.to_string()).collect();
        cells.push(r.seed.to_string());
        cells.push(r.status.name().into());
        cells.push(quote(&r.message));
        cells.extend(r.metrics.iter().map(|m| opt(*m)));
        cells.push(opt(r.objective));
        cells.push(r.pareto.to_string());
        cells.push(r.rank.to_string());
        let _ = writeln!(out, "{}", cells.join(","));
    }
    out
}

/// Why a sweep CSV could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct CsvError {
    pub origin: String,
    pub line: Option<usize>,
    pub message: String,
}

/// A sweep CSV read back: its provenance (none in a file of an adaptune from before it
/// was written), its axis names and its rows (rank and Pareto as written; a merge ranks
/// them again).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCsv {
    pub provenance: Option<Provenance>,
    pub names: Vec<String>,
    pub rows: Vec<Row>,
}

/// A record's first line and its cells.
pub(crate) type Record = (usize, Vec<String>);

/// Splits CSV text into records of cells (RFC 4180 quoting), with each record's line.
pub(crate) fn records(text: &str) -> Result<Vec<Record>, (usize, String)> {
    let mut out = Vec::new();
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut line = 1;
    let mut start_line = 1;
    let mut chars = text.chars().peekable();
    let mut any = false;
    while let Some(c) = chars.next() {
        any = true;
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    cell.push('"');
                }
                '"' => quoted = false,
                '\n' => {
                    line += 1;
                    cell.push(c);
                }
                _ => cell.push(c),
            }
            continue;
        }
        match c {
            '"' if cell.is_empty() => quoted = true,
            ',' => cells.push(std::mem::take(&mut cell)),
            '\r' => {}
            '\n' => {
                cells.push(std::mem::take(&mut cell));
                out.push((start_line, std::mem::take(&mut cells)));
                line += 1;
                start_line = line;
                any = false;
            }
            _ => cell.push(c),
        }
    }
    if quoted {
        return Err((start_line, "a quoted cell is not closed".into()));
    }
    if any {
        cells.push(cell);
        out.push((start_line, cells));
    }
    Ok(out)
}

/// Reads a sweep CSV as `adaptune sweep --csv` writes it. `origin` names it in errors.
pub fn parse_csv(text: &str, origin: &str) -> Result<SweepCsv, CsvError> {
    let err = |line: Option<usize>, message: String| CsvError {
        origin: origin.to_string(),
        line,
        message,
    };
    // The provenance line and any other `#` lines before the header; line numbers in
    // messages stay those of the file.
    let mut provenance = None;
    let mut body = text;
    let mut skipped = 0;
    while body.starts_with('#') {
        let (line, rest) = body.split_once('\n').unwrap_or((body, ""));
        if line.starts_with(PREFIX) {
            provenance = Some(
                Provenance::parse(line.trim_end_matches('\r'))
                    .map_err(|m| err(Some(skipped + 1), m))?,
            );
        }
        body = rest;
        skipped += 1;
    }
    let recs = records(body).map_err(|(l, m)| err(Some(l + skipped), m))?;
    let mut recs = recs
        .into_iter()
        .filter(|(_, r)| !(r.len() == 1 && r[0].is_empty()));
    let Some((_, head)) = recs.next() else {
        return Err(err(None, "empty; not a sweep CSV".into()));
    };
    let fixed = fixed_columns();
    let seed_at = head.iter().position(|c| c == "seed");
    let Some(seed_at) = seed_at.filter(|&i| head[i..] == fixed[..]) else {
        return Err(err(
            Some(skipped + 1),
            format!(
                "not a sweep CSV: the header must be the varied names, then {}",
                fixed.join(",")
            ),
        ));
    };
    let names: Vec<String> = head[..seed_at].to_vec();
    let mut rows = Vec::new();
    for (line, rec) in recs {
        let at = |m: String| err(Some(line + skipped), m);
        if rec.len() != head.len() {
            return Err(at(format!(
                "{} cells, but the header has {}",
                rec.len(),
                head.len()
            )));
        }
        let number = |i: usize| -> Result<f64, CsvError> {
            rec[i]
                .parse::<f64>()
                .map_err(|_| at(format!("{}: `{}` is not a number", head[i], rec[i])))
        };
        let optional = |i: usize| -> Result<Option<f64>, CsvError> {
            if rec[i].is_empty() {
                Ok(None)
            } else {
                number(i).map(Some)
            }
        };
        let values = (0..seed_at).map(number).collect::<Result<Vec<f64>, _>>()?;
        let seed: u64 = rec[seed_at]
            .parse()
            .map_err(|_| at(format!("seed: `{}` is not a seed", rec[seed_at])))?;
        let status = Status::parse(&rec[seed_at + 1]).ok_or_else(|| {
            at(format!(
                "status: `{}` is not one of ok, fault, rejected",
                rec[seed_at + 1]
            ))
        })?;
        let mut row = Row::new(values, seed, status, rec[seed_at + 2].clone());
        for (m, slot) in row.metrics.iter_mut().enumerate() {
            *slot = optional(seed_at + 3 + m)?;
        }
        if status == Status::Ok && row.metrics[..8].iter().any(Option::is_none) {
            return Err(at(
                "an ok row lacks one of its E_IAE, chattering or peak torque values".into(),
            ));
        }
        let after = seed_at + 3 + METRICS.len();
        row.objective = optional(after)?;
        row.pareto = rec[after + 1] == "true";
        row.rank = rec[after + 2].parse().unwrap_or(0);
        rows.push(row);
    }
    Ok(SweepCsv {
        provenance,
        names,
        rows,
    })
}

/// Reads a sweep CSV file.
pub fn read_csv(path: &Path) -> Result<SweepCsv, CsvError> {
    let origin = path.display().to_string();
    let text = crate::files::input::read_input(path, crate::files::input::InputKind::SweepCsv)
        .map_err(|e| CsvError {
            origin: origin.clone(),
            line: None,
            message: e.reason(),
        })?;
    parse_csv(&text, &origin)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn provenance() -> Provenance {
        Provenance {
            scenario: "table4".into(),
            scenario_hash: "0123456789abcdef".into(),
            rate_hz: 1000.0,
            algorithm: "novel".into(),
            duration_s: 0.5,
            seeds: vec![1],
            objective: "iae_m1_kg".into(),
        }
    }

    #[test]
    fn a_file_reads_back_bit_for_bit() {
        let mut ok = Row::new(vec![0.1 + 0.2, 1e-7], 3, Status::Ok, String::new());
        ok.metrics = [Some(1.0 / 3.0); METRICS.len()];
        ok.metrics[9] = None;
        ok.objective = Some(2.0 / 3.0);
        ok.pareto = true;
        ok.rank = 1;
        let mut bad = Row::new(
            vec![4.0, 5.0],
            1,
            Status::Rejected,
            "κ = 0.0004 s is too small, \"really\"".into(),
        );
        bad.rank = 2;
        let names = vec!["omega1".to_string(), "kappa_s".to_string()];
        let text = to_csv(&provenance(), &names, &[ok.clone(), bad.clone()]);
        assert!(
            text.lines()
                .nth(1)
                .is_some_and(|l| l.starts_with("omega1,kappa_s,seed,status,message,iae_m1_kg,")),
            "{text}"
        );
        let back = parse_csv(&text, "t.csv").expect("reads");
        assert_eq!(back.provenance, Some(provenance()));
        assert_eq!(back.names, names);
        assert_eq!(back.rows, vec![ok, bad]);
    }

    #[test]
    fn a_file_that_is_not_a_sweep_csv_is_refused_with_its_line() {
        let e = parse_csv("t_s,q1_rad\n0,1\n", "run.csv").expect_err("header");
        assert!(
            e.to_string().starts_with("run.csv:1: not a sweep CSV"),
            "{e}"
        );
        let good = to_csv(&provenance(), &["kr1".into()], &[]);
        let e = parse_csv(&format!("{good}2,1,ok\n"), "s.csv").expect_err("short");
        assert!(e.to_string().starts_with("s.csv:3: 3 cells"), "{e}");
        let row = "x,1,ok,,0,0,0,0,0,0,0,0,,,,0,false,1";
        let e = parse_csv(&format!("{good}{row}\n"), "s.csv").expect_err("number");
        assert!(e.to_string().contains("kr1: `x` is not a number"), "{e}");
        let row = "1,1,maybe,,,,,,,,,,,,,,false,1";
        let e = parse_csv(&format!("{good}{row}\n"), "s.csv").expect_err("status");
        assert!(
            e.to_string().contains("not one of ok, fault, rejected"),
            "{e}"
        );
        let e = parse_csv("", "e.csv").expect_err("empty");
        assert!(e.to_string().contains("empty"), "{e}");
    }
}
