//! The rows that tell a replay how the session ran, beside the samples: the epoch number at
//! each epoch's first sample, the scenario in force there (TOML), each change of the
//! adaptation law at its sample, and the controller state where a recording starts
//! mid-epoch. Gathered between batches and sent with them.

use super::paths;
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

/// One row: recording time, wall time, value.
type Row<T> = (f64, f64, T);

/// Session rows waiting for the next batch.
#[derive(Debug, Default)]
pub struct SessionRows {
    epochs: Vec<Row<f64>>,
    algorithms: Vec<Row<f64>>,
    scenarios: Vec<Row<String>>,
    controller_states: Vec<Row<String>>,
}

fn times<T>(rows: &[Row<T>]) -> [TimeColumn; 2] {
    [
        TimeColumn::new_duration_secs(paths::TIMELINE_T, rows.iter().map(|r| r.0)),
        TimeColumn::new_timestamp_secs_since_epoch(paths::TIMELINE_WALL, rows.iter().map(|r| r.1)),
    ]
}

impl SessionRows {
    pub fn is_empty(&self) -> bool {
        self.epochs.is_empty()
            && self.algorithms.is_empty()
            && self.scenarios.is_empty()
            && self.controller_states.is_empty()
    }

    /// Epoch `epoch` starts at `t_s`.
    pub fn epoch(&mut self, t_s: f64, wall_s: f64, epoch: u32) {
        self.epochs.push((t_s, wall_s, f64::from(epoch)));
    }

    /// The law with index `index` in `Algorithm::ALL` runs from `t_s`.
    pub fn algorithm(&mut self, t_s: f64, wall_s: f64, index: usize) {
        self.algorithms.push((t_s, wall_s, index as f64));
    }

    /// The scenario `toml` is in force from the epoch that starts at `t_s`.
    pub fn scenario(&mut self, t_s: f64, wall_s: f64, toml: String) {
        self.scenarios.push((t_s, wall_s, toml));
    }

    /// The controller state (as TOML) before the period of the sample at `t_s`.
    pub fn controller_state(&mut self, t_s: f64, wall_s: f64, toml: String) {
        self.controller_states.push((t_s, wall_s, toml));
    }

    /// Sends and empties every list; returns whether anything went.
    pub fn send(&mut self, rec: &RecordingStream) -> RecordingStreamResult<bool> {
        let anything = !self.is_empty();
        for (path, rows) in [
            (paths::SESSION_EPOCH, &mut self.epochs),
            (paths::SESSION_ALGORITHM, &mut self.algorithms),
        ] {
            if rows.is_empty() {
                continue;
            }
            rows.sort_by(|a, b| a.0.total_cmp(&b.0));
            rec.send_columns(
                path,
                times(rows),
                rerun::Scalars::new(rows.iter().map(|r| r.2)).columns_of_unit_batches()?,
            )?;
            rows.clear();
        }
        for (path, rows) in [
            (paths::SESSION_EPOCH_SCENARIO, &mut self.scenarios),
            (paths::SESSION_CONTROLLER_STATE, &mut self.controller_states),
        ] {
            if rows.is_empty() {
                continue;
            }
            let rows = std::mem::take(rows);
            rec.send_columns(
                path,
                times(&rows),
                rerun::TextDocument::update_fields()
                    .with_many_text(rows.iter().map(|r| r.2.clone()))
                    .columns_of_unit_batches()?,
            )?;
        }
        Ok(anything)
    }
}
