//! One output plan for every file a command writes (`run`, `sweep`, `sweep --merge`,
//! `replay`, the GUI's exports), checked before any work:
//! - an output may not be an input of the command (the scenario, a shard, the session),
//!   by path, hard link or symlink;
//! - two outputs may not be the same file;
//! - an existing file is replaced only if it is empty or an earlier adaptune output of the
//!   same kind (an adaptune CSV, a Rerun recording, a sidecar, a sweep CSV, a sweep's
//!   preset, an identified arm, a plot); anything else (a scenario, a document, a PNG
//!   from elsewhere) is refused, naming the path;
//! - a device, FIFO, socket or directory is never an output file.

use std::fs::File;
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// The first line of a scenario written beside a CSV, by which a later run knows it may
/// replace the file.
pub const BESIDE_HEADER: &str = "# The scenario of an adaptune run, written beside its CSV";

/// The first line of a preset `adaptune sweep --best-preset` writes.
pub const PRESET_HEADER: &str = "# Written by adaptune sweep";

/// The first line of a preset `adaptune tune --best-preset` writes.
pub const TUNE_PRESET_HEADER: &str = "# Written by adaptune tune";

/// The `Software` text chunk of a plot adaptune writes (`identify --plot`), by which a
/// later run knows it may replace the PNG.
pub const PLOT_SOFTWARE: &str = "adaptune identify";

/// The first line of a sweep CSV: its provenance (`crate::sweep::provenance`).
pub const SWEEP_PROVENANCE_PREFIX: &str = "# adaptune sweep provenance:";

/// The eight bytes every PNG file starts with.
const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";

/// What an output file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// One row per control sample (`run --csv`, `replay --csv`).
    RunCsv,
    /// A Rerun recording.
    Rrd,
    /// The scenario written beside a run CSV (`PATH.csv.toml`).
    ScenarioBeside,
    /// One row per sweep point and seed (`sweep --csv`).
    SweepCsv,
    /// The best point of a sweep or a tune (`sweep`/`tune --best-preset`).
    Preset,
    /// An identified arm (`identify --out`).
    ArmFile,
    /// One row per evaluation of a tune (`tune --history`).
    TuneHistory,
    /// A PNG plot (`identify --plot`).
    Plot,
}

impl OutputKind {
    /// What an existing file must be to be replaced.
    pub fn what(self) -> &'static str {
        match self {
            OutputKind::RunCsv => "an adaptune CSV",
            OutputKind::Rrd => "a Rerun recording",
            OutputKind::ScenarioBeside => "a scenario an adaptune run wrote beside its CSV",
            OutputKind::SweepCsv => "an adaptune sweep CSV",
            OutputKind::Preset => "a preset adaptune sweep or tune wrote",
            OutputKind::ArmFile => "an arm file adaptune identify wrote",
            OutputKind::TuneHistory => "an adaptune tune history",
            OutputKind::Plot => "a plot adaptune identify wrote",
        }
    }

    /// Whether `head` (the first bytes of an existing file) is this kind of output.
    pub fn recognises(self, head: &[u8]) -> bool {
        let first_line = head.split(|b| *b == b'\n').next().unwrap_or(&[]);
        match self {
            OutputKind::RunCsv => {
                let header = crate::sample::csv_columns::<2>().join(",");
                head.starts_with(b"t_s,")
                    && header
                        .as_bytes()
                        .starts_with(&first_line[..first_line.len().min(header.len())])
            }
            // Rerun's stream header: "RRF2" (also "RRF0"/"RRF1" from older versions).
            OutputKind::Rrd => head.len() >= 4 && &head[..3] == b"RRF",
            OutputKind::ScenarioBeside => head.starts_with(BESIDE_HEADER.as_bytes()),
            OutputKind::SweepCsv => {
                let mut lines = head.split(|b| *b == b'\n');
                let mut header = lines.next().unwrap_or(&[]);
                if header.starts_with(SWEEP_PROVENANCE_PREFIX.as_bytes()) {
                    header = lines.next().unwrap_or(&[]);
                }
                let line = String::from_utf8_lossy(header);
                line.contains("seed,status,message,") && line.trim_end().ends_with(",rank")
            }
            OutputKind::Preset => {
                head.starts_with(PRESET_HEADER.as_bytes())
                    || head.starts_with(TUNE_PRESET_HEADER.as_bytes())
            }
            OutputKind::ArmFile => {
                head.starts_with(crate::config::arm_file::ARM_FILE_HEADER.as_bytes())
            }
            OutputKind::TuneHistory => {
                head.starts_with(crate::tune::history::HISTORY_HEADER.as_bytes())
            }
            // The Software chunk comes right after the image header, in the first bytes.
            OutputKind::Plot => {
                let chunk = format!("tEXtSoftware\0{PLOT_SOFTWARE}");
                head.starts_with(PNG_SIGNATURE)
                    && head.windows(chunk.len()).any(|w| w == chunk.as_bytes())
            }
        }
    }
}

/// One file a command will write.
#[derive(Debug, Clone)]
pub struct PlannedOutput {
    /// The flag that named it, as messages show it (`--csv`, `--best-preset`).
    pub flag: String,
    pub kind: OutputKind,
    pub path: PathBuf,
}

impl PlannedOutput {
    /// The outputs among `(flag, kind, path)` whose path was given.
    pub fn given(list: &[(&str, OutputKind, &Option<PathBuf>)]) -> Vec<PlannedOutput> {
        list.iter()
            .filter_map(|(flag, kind, path)| {
                path.as_ref().map(|path| PlannedOutput {
                    flag: (*flag).into(),
                    kind: *kind,
                    path: path.clone(),
                })
            })
            .collect()
    }
}

/// One file a command reads, with how messages name it ("the scenario file this sweep
/// reads").
#[derive(Debug, Clone)]
pub struct PlannedInput {
    pub path: PathBuf,
    pub role: String,
}

/// Why an output path is refused.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{flag} {path} is {role}; writing there would destroy it, so give another path")]
    IsAnInput {
        flag: String,
        path: PathBuf,
        role: String,
    },
    #[error(
        "{first_flag} {first} and {flag} {path} are the same file; give each output its own path"
    )]
    SameFile {
        first_flag: String,
        first: PathBuf,
        flag: String,
        path: PathBuf,
    },
    #[error("{flag} {path} is not a regular file (a device, FIFO or socket); give a file path")]
    NotRegular { flag: String, path: PathBuf },
    #[error("{flag} {path} is a directory; give a file name")]
    Directory { flag: String, path: PathBuf },
    #[error("{flag} {path}: the directory {dir} does not exist")]
    NoDirectory {
        flag: String,
        path: PathBuf,
        dir: PathBuf,
    },
    #[error(
        "{flag} {path} already exists and is not {what} (it would be replaced); remove it or give another path"
    )]
    NotAnOutput {
        flag: String,
        path: PathBuf,
        what: &'static str,
    },
    #[error("cannot read the existing {path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
}

/// (device, inode) of an existing file, to see through hard links and symlinks.
fn identity(path: &Path) -> Option<(u64, u64)> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        None
    }
}

/// The absolute, lexically normalised form of `path` (its parent resolved where it
/// exists), for comparing paths of files that do not exist yet.
fn normalised(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    match (path.parent(), path.file_name()) {
        (Some(parent), Some(name)) => {
            let parent = if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            };
            parent
                .canonicalize()
                .map(|p| p.join(name))
                .unwrap_or_else(|_| path.to_path_buf())
        }
        _ => path.to_path_buf(),
    }
}

/// Whether two paths name one file (the same path, a hard link or a symlink).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (identity(a), identity(b)) {
        (Some(x), Some(y)) => x == y,
        _ => normalised(a) == normalised(b),
    }
}

/// Checks every output against the inputs, the other outputs and what is there now.
pub fn check_plan(outputs: &[PlannedOutput], inputs: &[PlannedInput]) -> Result<(), OutputError> {
    for (i, out) in outputs.iter().enumerate() {
        if let Some(input) = inputs.iter().find(|inp| same_file(&out.path, &inp.path)) {
            return Err(OutputError::IsAnInput {
                flag: out.flag.clone(),
                path: out.path.clone(),
                role: input.role.clone(),
            });
        }
        if let Some(other) = outputs[..i].iter().find(|o| same_file(&out.path, &o.path)) {
            return Err(OutputError::SameFile {
                first_flag: other.flag.clone(),
                first: other.path.clone(),
                flag: out.flag.clone(),
                path: out.path.clone(),
            });
        }
        check_replaceable(out)?;
    }
    Ok(())
}

/// An output path must be in an existing directory and, if it exists, be a regular file
/// that is empty or an earlier output of the same kind.
pub fn check_replaceable(out: &PlannedOutput) -> Result<(), OutputError> {
    let (flag, path) = (|| out.flag.clone(), || out.path.clone());
    let Ok(meta) = std::fs::metadata(&out.path) else {
        let dir = out.path.parent().filter(|d| !d.as_os_str().is_empty());
        if let Some(dir) = dir
            && !dir.is_dir()
        {
            return Err(OutputError::NoDirectory {
                flag: flag(),
                path: path(),
                dir: dir.to_path_buf(),
            });
        }
        return Ok(());
    };
    if meta.is_dir() {
        return Err(OutputError::Directory {
            flag: flag(),
            path: path(),
        });
    }
    if !meta.is_file() {
        return Err(OutputError::NotRegular {
            flag: flag(),
            path: path(),
        });
    }
    if meta.len() == 0 {
        return Ok(());
    }
    let mut head = Vec::with_capacity(4096);
    File::open(&out.path)
        .and_then(|f| f.take(4096).read_to_end(&mut head))
        .map_err(|error| OutputError::Io {
            path: path(),
            error,
        })?;
    if !out.kind.recognises(&head) {
        return Err(OutputError::NotAnOutput {
            flag: flag(),
            path: path(),
            what: out.kind.what(),
        });
    }
    Ok(())
}
