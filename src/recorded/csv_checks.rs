//! The checks a session CSV's rows must pass before they are believed: every cell a finite
//! number (an empty q_twin cell is a run with no twin), and a time column that rises one
//! sample at a time on the rate's grid, at the rate of the scenario saved beside it. Each
//! refusal names the line and column.

use crate::numfmt::num;

/// One whole row as read: its line in the file and its numbers.
pub struct Row {
    pub line: usize,
    pub values: Vec<f64>,
}

/// Parses one cell; `empty_ok` for the columns a run without a twin leaves empty.
pub fn cell(
    text: &str,
    line: usize,
    column: usize,
    name: &str,
    empty_ok: bool,
) -> Result<f64, String> {
    if empty_ok && text.is_empty() {
        return Ok(f64::NAN);
    }
    let at = || format!("line {line}, column {} ({name})", column + 1);
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!(
            "{}: `{text}` is not a finite number; a recorded value is always finite",
            at()
        )),
        Err(_) => Err(format!("{}: `{text}` is not a number", at())),
    }
}

/// How far from the grid a time may sit, in periods (rounding in the file's digits).
const GRID_TOLERANCE: f64 = 0.01;

/// The typical (median) forward step between rows (s) and a line it ends on: one row off
/// the grid does not move it, a file at another rate does.
fn typical_step(rows: &[Row], t_col: usize) -> Option<(f64, usize)> {
    let mut steps: Vec<(f64, usize)> = rows
        .windows(2)
        .map(|w| (w[1].values[t_col] - w[0].values[t_col], w[1].line))
        .filter(|(step, _)| *step > 0.0)
        .collect();
    steps.sort_by(|a, b| a.0.total_cmp(&b.0));
    steps.get(steps.len() / 2).copied()
}

/// Checks the time column (`t_col`) of `rows` against `rate_hz`: the rows one period apart
/// at the rate said in `rate_from` (the scenario beside the CSV), none twice, none out of
/// order (a return to t = 0 is a reset, which starts a new epoch), each on the grid.
pub fn check_times(
    rows: &[Row],
    t_col: usize,
    rate_hz: f64,
    rate_from: &str,
) -> Result<(), String> {
    let dt = 1.0 / rate_hz;
    // Rows typically closer than a period, or two or more apart: another rate.
    if let Some((step, line)) = typical_step(rows, t_col)
        && ((step * rate_hz) < 1.0 - GRID_TOLERANCE || (step * rate_hz).round() >= 2.0)
    {
        return Err(format!(
            "its rows are typically {} s apart (as on line {line}: {} Hz), but {rate_from} says {} Hz: the CSV was recorded at another rate than its scenario says",
            num(step),
            num(1.0 / step),
            num(rate_hz)
        ));
    }
    for (i, row) in rows.iter().enumerate() {
        let t = row.values[t_col];
        let at = format!("line {}, column {} (t_s)", row.line, t_col + 1);
        let periods = t * rate_hz;
        if (periods - periods.round()).abs() > GRID_TOLERANCE {
            return Err(format!(
                "{at}: t = {} s is not on the {} Hz grid of {rate_from} (a multiple of {} s)",
                num(t),
                num(rate_hz),
                num(dt)
            ));
        }
        let Some(prev) = i.checked_sub(1).map(|j| &rows[j]) else {
            continue;
        };
        let before = prev.values[t_col];
        let step = t - before;
        if step.abs() < GRID_TOLERANCE * dt {
            return Err(format!(
                "{at}: t = {} s again: line {} duplicates line {}",
                num(t),
                row.line,
                prev.line
            ));
        }
        if step < 0.0 && t.abs() >= GRID_TOLERANCE * dt {
            return Err(format!(
                "{at}: t = {} s comes after t = {} s on line {}: the rows are out of time order",
                num(t),
                num(before),
                prev.line
            ));
        }
    }
    Ok(())
}
