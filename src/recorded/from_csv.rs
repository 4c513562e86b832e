//! A session from an adaptune CSV (`adaptune run --csv`): one row per sample with the
//! columns the README lists. A CSV holds no gains, so its scenario comes from the file
//! `adaptune run` saves beside it (`PATH.toml`) or from the caller. A last row cut short (a
//! killed run's) is dropped and reported.

use super::csv_checks::{Row, cell, check_times};
use super::{CsvScenario, Epoch, Format, ReadError, Recorded};
use crate::config::scenario_from_str;
use crate::model::VecN;
use crate::numfmt::num;
use crate::sample::{Sample, flags};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Where `adaptune run --csv PATH` saves the run's scenario: `PATH.toml`.
pub fn scenario_beside(csv: &Path) -> PathBuf {
    let mut name = csv.as_os_str().to_owned();
    name.push(".toml");
    PathBuf::from(name)
}

/// Notes, per epoch, samples missing between recorded ones (telemetry the recorder lost).
pub fn with_gap_notes<const N: usize>(mut r: Recorded<N>) -> Recorded<N> {
    for (e, epoch) in r.epochs.iter().enumerate() {
        let dt = 1.0 / epoch.scenario.rate_hz;
        let samples = r.epoch_samples(e);
        let mut missing = 0u64;
        let mut first_at = None;
        for w in samples.windows(2) {
            let gap = ((w[1].t_s - w[0].t_s) / dt).round() as i64 - 1;
            if gap > 0 {
                missing += gap as u64;
                first_at.get_or_insert(w[0].t_s);
            }
        }
        if let Some(t) = first_at {
            r.notes.push(format!(
                "epoch {}: {missing} samples are missing (the first gap at t = {} s); past it the estimator cannot be replayed exactly",
                epoch.epoch,
                num(t)
            ));
        }
    }
    r
}

/// Reads a CSV session, its scenario from where `source` says.
pub fn read_csv(path: &Path, source: CsvScenario) -> Result<Recorded<2>, ReadError> {
    use crate::files::input::{InputKind, read_input};
    let shown = path.display().to_string();
    let text = read_input(path, InputKind::SessionCsv)?;
    // A byte-order mark (a spreadsheet's "CSV UTF-8") is not part of the first column.
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let invalid = |why: String| ReadError::Invalid {
        path: shown.clone(),
        why,
    };
    let mut lines = text.split_inclusive('\n');
    let header: Vec<&str> = lines.next().unwrap_or("").trim_end().split(',').collect();
    if header.first() != Some(&"t_s") {
        return Err(ReadError::NotASession {
            path: shown,
            why: "its first column is not t_s".into(),
        });
    }
    let index: HashMap<&str, usize> = header.iter().enumerate().map(|(i, h)| (*h, i)).collect();
    let column = |name: String| -> Result<usize, ReadError> {
        index
            .get(name.as_str())
            .copied()
            .ok_or_else(|| ReadError::NotASession {
                path: shown.clone(),
                why: format!("it has no {name} column"),
            })
    };
    let pair = |name: &str, unit: &str| -> Result<[usize; 2], ReadError> {
        Ok([
            column(format!("{name}1{unit}"))?,
            column(format!("{name}2{unit}"))?,
        ])
    };
    let t_col = 0;
    let q = pair("q", "_rad")?;
    let qd = pair("qd", "_rad")?;
    let qdot = pair("qdot", "_rad_s")?;
    let tau = pair("tau", "_nm")?;
    let m_hat = pair("m_hat", "_kg")?;
    let m_true = pair("m_true", "_kg")?;
    let (cond_w, lambda_min_w) = (column("cond_w".into())?, column("lambda_min_w".into())?);
    let big_r = pair("R", "")?;
    let w_err = pair("wtheta_n", "")?;
    let qd_dot = pair("qd_dot", "_rad_s").ok();
    let qd_ddot = pair("qd_ddot", "_rad_s2").ok();
    // The sim twin's prediction (a run beside a CAN plant); a row without it has them empty.
    let q_twin = pair("q_twin", "_rad").ok();

    let mut rows: Vec<Row> = Vec::new();
    let mut truncated = None;
    for (n, line) in lines.enumerate() {
        let line_no = n + 2;
        if line.trim().is_empty() {
            continue;
        }
        let whole = line.ends_with('\n');
        let fields: Vec<&str> = line.trim_end().split(',').collect();
        let values: Result<Vec<f64>, String> = fields
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let twin = q_twin.is_some_and(|c| c.contains(&i));
                cell(f, line_no, i, header.get(i).copied().unwrap_or("?"), twin)
            })
            .collect();
        match values {
            _ if !whole => {
                truncated = Some(format!(
                    "its last row (line {line_no}) is cut short; read up to the last whole row"
                ));
            }
            Ok(v) if v.len() == header.len() => rows.push(Row {
                line: line_no,
                values: v,
            }),
            Ok(v) => {
                return Err(invalid(format!(
                    "line {line_no} has {} cells, not the {} of its header",
                    v.len(),
                    header.len()
                )));
            }
            Err(why) => return Err(invalid(why)),
        }
    }
    if rows.is_empty() {
        return Err(invalid("it has no whole sample rows".into()));
    }
    let beside = scenario_beside(path);
    let (scenario, scenario_known) = match source {
        CsvScenario::Given(s) => (s.clone(), true),
        // Anything at the sidecar's path is read (and refused if it is not a scenario):
        // an empty or unreadable one must not pass for "no scenario".
        _ if std::fs::symlink_metadata(&beside).is_ok() => {
            let text = read_input(&beside, InputKind::Sidecar)?;
            let origin = beside.display().to_string();
            (
                scenario_from_str(&text, &origin).map_err(|e| invalid(e.to_string()))?,
                true,
            )
        }
        CsvScenario::Beside => {
            return Err(invalid(format!(
                "a CSV holds no gains, and there is no scenario beside it ({}); give the run's scenario with --scenario FILE",
                beside.display()
            )));
        }
        CsvScenario::BesideOrDefaults => {
            let mut s = scenario_from_str("", "defaults").map_err(|e| invalid(e.to_string()))?;
            // A first step that is not forward is refused by the time checks below.
            if let [a, b, ..] = rows.as_slice()
                && b.values[t_col] > a.values[t_col]
            {
                s.rate_hz = 1.0 / (b.values[t_col] - a.values[t_col]);
            }
            (s, false)
        }
    };
    let rate_from = match source {
        CsvScenario::Given(_) => "the scenario given".to_string(),
        _ if scenario_known => beside.display().to_string(),
        _ => "its first two rows".to_string(),
    };
    check_times(&rows, t_col, scenario.rate_hz, &rate_from).map_err(invalid)?;
    let rows: Vec<Vec<f64>> = rows.into_iter().map(|r| r.values).collect();

    let pick = |row: &[f64], cols: [usize; 2]| VecN::<2>::new(row[cols[0]], row[cols[1]]);
    let zero = VecN::<2>::zeros();
    let mut samples = Vec::with_capacity(rows.len());
    let mut epochs = vec![Epoch {
        epoch: 0,
        first: 0,
        scenario: scenario.clone(),
        state_at_first: None,
    }];
    let mut epoch_first_t = rows[0][t_col];
    for (i, row) in rows.iter().enumerate() {
        if let Some(prev) = samples.last().map(|s: &Sample<2>| s.t_s)
            && row[t_col] <= prev
        {
            // The time went back: a reset started a new epoch.
            epochs.push(Epoch {
                epoch: epochs.len() as u32,
                first: i,
                scenario: scenario.clone(),
                state_at_first: None,
            });
            epoch_first_t = row[t_col];
        }
        let k = ((row[t_col] - epoch_first_t) * scenario.rate_hz).round() as u64;
        let twin = q_twin
            .map(|c| pick(row, c))
            .filter(|q| q.iter().all(|x| x.is_finite()));
        samples.push(Sample {
            k,
            t_s: row[t_col],
            q_rad: pick(row, q),
            qd_rad: pick(row, qd),
            qd_dot_rad_s: qd_dot.map_or(zero, |c| pick(row, c)),
            qd_ddot_rad_s2: qd_ddot.map_or(zero, |c| pick(row, c)),
            qdot_rad_s: pick(row, qdot),
            tau_nm: pick(row, tau),
            td_nm: zero,
            theta_hat_kg: pick(row, m_hat),
            cond_w: row[cond_w],
            lambda_min_w: row[lambda_min_w],
            big_r: pick(row, big_r),
            w_err: pick(row, w_err),
            r: zero,
            q_twin_rad: twin.unwrap_or(zero),
            flags: flags::RUNNING | if twin.is_some() { flags::TWIN } else { 0 },
        });
    }
    let theta_true_kg = pick(&rows[rows.len() - 1], m_true);
    let mut notes = Vec::new();
    if rows[0][t_col] > 0.0 {
        notes.push(format!(
            "the file starts {} s into its run: the estimator state before it is unknown",
            num(rows[0][t_col])
        ));
    }
    Ok(with_gap_notes(Recorded {
        path: path.to_path_buf(),
        format: Format::Csv,
        samples,
        epochs,
        changes: Vec::new(),
        theta_true_kg,
        has_replay_inputs: qd_dot.is_some() && qd_ddot.is_some(),
        scenario_known,
        truncated,
        notes,
    }))
}
