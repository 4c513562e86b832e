//! The one reader for every file a command reads (scenario, preset, sidecar, session CSV,
//! Rerun recording, sweep shard): the path must be a regular file of at most its kind's
//! size, checked before it is opened (opening a FIFO blocks until a writer comes, a device
//! such as /dev/zero reads for ever), and text must be UTF-8. Every refusal names the path.

use std::fs::{File, Metadata};
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// What a file is read as: its noun in messages and its size limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// A scenario or preset `.toml`.
    Scenario,
    /// The scenario an adaptune run wrote beside its CSV (`PATH.csv.toml`).
    Sidecar,
    /// A session CSV (`adaptune run --csv`).
    SessionCsv,
    /// A Rerun `.rrd` recording (streamed, never held whole).
    Recording,
    /// A sweep CSV or shard (`adaptune sweep --csv`, `--merge`).
    SweepCsv,
    /// A tune's history (`adaptune tune --resume`).
    TuneHistory,
}

impl InputKind {
    /// The largest file of this kind that is read.
    pub fn max_bytes(self) -> u64 {
        match self {
            InputKind::Scenario | InputKind::Sidecar => crate::config::MAX_SCENARIO_BYTES,
            // About 300 bytes a row: 10 hours at 1 kHz.
            InputKind::SessionCsv => 12_000_000_000,
            InputKind::Recording => 64_000_000_000,
            InputKind::SweepCsv | InputKind::TuneHistory => 1_000_000_000,
        }
    }

    /// The file as a message names it.
    pub fn noun(self) -> &'static str {
        match self {
            InputKind::Scenario => "a scenario file",
            InputKind::Sidecar => "the scenario saved beside a CSV",
            InputKind::SessionCsv => "a session CSV",
            InputKind::Recording => "a Rerun recording",
            InputKind::SweepCsv => "a sweep CSV",
            InputKind::TuneHistory => "a tune history",
        }
    }
}

/// Why an input could not be read: the path and the problem.
#[derive(Debug, thiserror::Error)]
pub struct InputError {
    pub path: PathBuf,
    pub problem: InputProblem,
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.problem {
            // The OS error is in the message (not also a `source`, so it is printed once).
            InputProblem::Io(error) => write!(f, "cannot read {}: {error}", self.path.display()),
            problem => write!(f, "{}: {problem}", self.path.display()),
        }
    }
}

impl InputError {
    /// The problem as a sentence about "it", for messages that name the path already.
    pub fn reason(&self) -> String {
        match &self.problem {
            InputProblem::Io(error) => format!("cannot read it: {error}"),
            problem => problem.to_string(),
        }
    }
}

/// What is wrong with an input, without its path.
#[derive(Debug, thiserror::Error)]
pub enum InputProblem {
    #[error("{0}")]
    Io(std::io::Error),
    #[error("is a directory, not {noun}")]
    Directory { noun: &'static str },
    #[error("is not a regular file (a device, FIFO or socket); give {noun}")]
    NotRegular { noun: &'static str },
    #[error("is {bytes} bytes; {noun} is at most {max_bytes} bytes")]
    TooLarge {
        noun: &'static str,
        bytes: u64,
        max_bytes: u64,
    },
    #[error("grew past {max_bytes} bytes while being read")]
    Grew { max_bytes: u64 },
    #[error("is empty, so it cannot be {noun} (a run killed while writing it?)")]
    Empty { noun: &'static str },
    #[error("is not UTF-8 text (invalid byte at offset {offset}); {noun} is text")]
    NotUtf8 { noun: &'static str, offset: usize },
}

fn error(path: &Path, problem: InputProblem) -> InputError {
    InputError {
        path: path.to_path_buf(),
        problem,
    }
}

/// Checks, without opening it, that `path` is a regular file of at most the kind's size.
pub fn check_input(path: &Path, kind: InputKind) -> Result<Metadata, InputError> {
    let meta = std::fs::metadata(path).map_err(|e| error(path, InputProblem::Io(e)))?;
    let noun = kind.noun();
    if meta.is_dir() {
        return Err(error(path, InputProblem::Directory { noun }));
    }
    if !meta.is_file() {
        return Err(error(path, InputProblem::NotRegular { noun }));
    }
    if meta.len() > kind.max_bytes() {
        return Err(error(
            path,
            InputProblem::TooLarge {
                noun,
                bytes: meta.len(),
                max_bytes: kind.max_bytes(),
            },
        ));
    }
    Ok(meta)
}

/// Opens `path` for reading after [`check_input`]; reads past the size limit stop there.
pub fn open_input(path: &Path, kind: InputKind) -> Result<std::io::Take<File>, InputError> {
    check_input(path, kind)?;
    let file = File::open(path).map_err(|e| error(path, InputProblem::Io(e)))?;
    Ok(file.take(kind.max_bytes() + 1))
}

/// Reads the whole of a text input. A sidecar that holds nothing (or only blanks) is
/// refused: its emptiness would otherwise read as the default scenario.
pub fn read_input(path: &Path, kind: InputKind) -> Result<String, InputError> {
    let mut bytes = Vec::new();
    open_input(path, kind)?
        .read_to_end(&mut bytes)
        .map_err(|e| error(path, InputProblem::Io(e)))?;
    let max_bytes = kind.max_bytes();
    if bytes.len() as u64 > max_bytes {
        return Err(error(path, InputProblem::Grew { max_bytes }));
    }
    let noun = kind.noun();
    let text = String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        error(path, InputProblem::NotUtf8 { noun, offset })
    })?;
    if kind == InputKind::Sidecar && text.trim().is_empty() {
        return Err(error(path, InputProblem::Empty { noun }));
    }
    Ok(text)
}
