//! A recorded session read back from an adaptune `.rrd` recording or CSV file: its
//! samples in order (measured q and q̇, the demand with its derivatives, the applied τ,
//! the estimates and the W figures), its epochs with the scenario in force at each, its
//! gain and law changes at their samples, and whether the file ended early. `replay` and
//! `compare` read sessions only through this.

mod csv_checks;
mod from_csv;
mod from_rrd;
mod rrd;
mod rrd_index;

pub use from_csv::{read_csv, scenario_beside};
pub use from_rrd::{Needs, read_rrd, read_rrd_for};

use crate::control::{Algorithm, ControllerState, GainId};
use crate::model::VecN;
use crate::sample::Sample;
use crate::scenario::Scenario;
use std::path::{Path, PathBuf};

/// Which file format a session came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Rrd,
    Csv,
}

/// One epoch (a run from a reset): where its samples start and what it ran.
#[derive(Debug, Clone, PartialEq)]
pub struct Epoch<const N: usize> {
    pub epoch: u32,
    /// The index of its first sample in [`Recorded::samples`].
    pub first: usize,
    /// The scenario in force at its first sample: gains, law, rate, initial state.
    pub scenario: Scenario<N>,
    /// The controller state before its first sample's period, where the recording started
    /// mid-epoch and saved it; `None` when the epoch starts at its run's start (the
    /// scenario's initial state) or the file does not say.
    pub state_at_first: Option<ControllerState<N>>,
}

/// A change made during the session, at the first sample it applied to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Change {
    Gain { id: GainId, value: f64 },
    Algorithm(Algorithm),
}

/// A session read back.
#[derive(Debug, Clone)]
pub struct Recorded<const N: usize> {
    pub path: PathBuf,
    pub format: Format,
    /// Every whole sample, in order. `t_s` is the recording's time (epochs end to end);
    /// `k` is the index within its epoch.
    pub samples: Vec<Sample<N>>,
    /// At least one; in order of `first`.
    pub epochs: Vec<Epoch<N>>,
    /// Changes within epochs, by sample index, in order.
    pub changes: Vec<(usize, Change)>,
    pub theta_true_kg: VecN<N>,
    /// Whether every sample carries q̇, q̇d and q̈d (files from before they were recorded
    /// do not, and cannot be replayed).
    pub has_replay_inputs: bool,
    /// Whether the epochs' scenarios are the session's own. A CSV with no scenario beside
    /// it gets the defaults at its sample rate: its metrics can be computed, but it cannot
    /// be replayed and its gains are unknown.
    pub scenario_known: bool,
    /// Why the file ended before its end (a crashed session's last batch), if it did.
    pub truncated: Option<String>,
    /// Other things a reader of results should know (gaps, a late start).
    pub notes: Vec<String>,
}

/// Why a file could not be read as a session.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error(transparent)]
    Decode(#[from] rrd::DecodeError),
    /// The OS error is in the message, not chained as a source, so it is printed once.
    #[error("cannot read {path}: {error}")]
    Io { path: String, error: std::io::Error },
    /// Not a regular file within its size limit, or not text (from the one input reader).
    #[error(transparent)]
    Input(#[from] crate::files::input::InputError),
    #[error("{path} is not an adaptune session: {why}")]
    NotASession { path: String, why: String },
    #[error("{path}: {why}")]
    Invalid { path: String, why: String },
}

impl<const N: usize> Recorded<N> {
    /// The epoch that sample `i` belongs to.
    pub fn epoch_of(&self, i: usize) -> &Epoch<N> {
        let at = self.epochs.partition_point(|e| e.first <= i);
        &self.epochs[at.saturating_sub(1)]
    }

    /// The samples of epoch index `e` (into [`Self::epochs`]).
    pub fn epoch_samples(&self, e: usize) -> &[Sample<N>] {
        let start = self.epochs[e].first;
        let end = self
            .epochs
            .get(e + 1)
            .map_or(self.samples.len(), |n| n.first);
        &self.samples[start..end]
    }

    /// The recording's duration covered by samples (s).
    pub fn duration_s(&self) -> f64 {
        match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => b.t_s - a.t_s + 1.0 / self.epochs[0].scenario.rate_hz,
            _ => 0.0,
        }
    }
}

/// The changes that change something: a recording restates every gain at each epoch's
/// first sample and at its end, which sets nothing new.
fn without_no_ops<const N: usize>(
    changes: Vec<(usize, Change)>,
    epochs: &[Epoch<N>],
) -> Vec<(usize, Change)> {
    let mut kept = Vec::with_capacity(changes.len());
    let mut e = 0;
    let mut gains = epochs[0].scenario.gains;
    let mut algorithm = epochs[0].scenario.algorithm;
    for (i, change) in changes {
        while epochs.get(e + 1).is_some_and(|next| next.first <= i) {
            e += 1;
            gains = epochs[e].scenario.gains;
            algorithm = epochs[e].scenario.algorithm;
        }
        let new = match change {
            Change::Gain { id, value } => {
                let new = gains.get(id) != Some(value);
                // A value the table refuses cannot have been in force; keep it visible.
                if gains.set(id, value).is_err() {
                    true
                } else {
                    new
                }
            }
            Change::Algorithm(a) => std::mem::replace(&mut algorithm, a) != a,
        };
        if new {
            kept.push((i, change));
        }
    }
    kept
}

/// Where a CSV's scenario comes from.
#[derive(Debug, Clone, Copy)]
pub enum CsvScenario<'a> {
    /// The one the caller gives.
    Given(&'a Scenario<2>),
    /// The one saved beside it (`PATH.toml`); an error if there is none.
    Beside,
    /// The one saved beside it, or else the defaults at the CSV's sample rate.
    BesideOrDefaults,
}

/// Reads an `.rrd` or a CSV session by its extension.
pub fn read_session(path: &Path, scenario: CsvScenario) -> Result<Recorded<2>, ReadError> {
    read_session_for(path, scenario, Needs::All)
}

/// Reads what `needs` says of a session (an `.rrd` file's other series are not read; a
/// CSV is read whole).
pub fn read_session_for(
    path: &Path,
    scenario: CsvScenario,
    needs: Needs,
) -> Result<Recorded<2>, ReadError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "rrd" => read_rrd_for(path, needs),
        "csv" => read_csv(path, scenario),
        _ => Err(ReadError::NotASession {
            path: path.display().to_string(),
            why: "give an adaptune .rrd recording or .csv file".into(),
        }),
    }
}
