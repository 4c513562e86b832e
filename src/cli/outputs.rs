//! The files `adaptune run` writes, planned and checked before anything runs, so that an
//! output never destroys an input:
//! - an output may not name an input (the scenario file) or another output of the run
//!   (same path, hard link or symlink);
//! - an existing file is replaced only if it is a previous output of the same kind (an
//!   adaptune CSV, a Rerun `.rrd`) or empty; anything else (a scenario, a preset, a
//!   document) is refused;
//! - a directory (`--csv out/`, `--csv .`) gets `<scenario>-<algorithm>.csv` inside it;
//! - a CSV's scenario goes beside it (`PATH.toml`, for replay and compare) under the same
//!   rules: it replaces only a scenario that an earlier run wrote there;
//! - every file is created (or opened) before the first run starts, so a path that
//!   cannot be written fails before any work, and the files this run created are removed
//!   again if they end up holding no samples (a failed or interrupted run).

use crate::control::Algorithm;
use crate::record::CsvWriter;
use anyhow::Context;
use std::fs::{File, OpenOptions};
use std::io::Read;
use std::path::{Path, PathBuf};

/// What an output file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Csv,
    Rrd,
    /// The scenario written beside a CSV (`PATH.toml`).
    ScenarioBeside,
}

/// The first line of a scenario written beside a CSV, by which a later run knows it may
/// replace the file.
pub const BESIDE_HEADER: &str = "# The scenario of an adaptune run, written beside its CSV";

/// The text of the scenario beside `csv`.
pub fn beside_text<const N: usize>(s: &crate::scenario::Scenario<N>, csv: &Path) -> String {
    format!(
        "{BESIDE_HEADER} {}\n{}",
        csv.display(),
        crate::config::scenario_to_toml(s)
    )
}

impl Kind {
    fn ext(self) -> &'static str {
        match self {
            Kind::Csv => "csv",
            Kind::Rrd => "rrd",
            Kind::ScenarioBeside => "toml",
        }
    }

    fn flag(self) -> &'static str {
        match self {
            Kind::Csv => "--csv",
            Kind::Rrd => "--rrd",
            Kind::ScenarioBeside => "--csv (its scenario beside it)",
        }
    }

    /// The output as a message names it.
    fn noun(self) -> &'static str {
        match self {
            Kind::Csv => "the CSV file",
            Kind::Rrd => "the Rerun recording",
            Kind::ScenarioBeside => "the scenario file",
        }
    }

    fn what(self) -> &'static str {
        match self {
            Kind::Csv => "an adaptune CSV",
            Kind::Rrd => "a Rerun recording",
            Kind::ScenarioBeside => "a scenario an adaptune run wrote beside its CSV",
        }
    }

    /// Whether `head` (the first bytes of an existing file) is this kind of output.
    fn recognises(self, head: &[u8]) -> bool {
        match self {
            Kind::Csv => {
                let header = CsvWriter::<std::io::Sink, 2>::header().join(",");
                head.starts_with(b"t_s,")
                    && header
                        .as_bytes()
                        .starts_with(&head[..head.len().min(header.len())])
            }
            // Rerun's stream header: "RRF2" (also "RRF0"/"RRF1" from older versions).
            Kind::Rrd => head.len() >= 4 && &head[..3] == b"RRF",
            Kind::ScenarioBeside => head.starts_with(BESIDE_HEADER.as_bytes()),
        }
    }
}

/// One planned output file.
#[derive(Debug, Clone)]
pub struct Output {
    pub kind: Kind,
    pub algorithm: Algorithm,
    pub path: PathBuf,
    /// Whether this run created the file (and so may remove it again when it stays empty).
    pub created: bool,
    /// Samples written to it.
    pub samples: u64,
}

/// Every output of one `adaptune run`.
#[derive(Debug, Default)]
pub struct Plan {
    pub outputs: Vec<Output>,
}

/// The file of one algorithm: `base` itself for a single algorithm, `<stem>-<algo>.<ext>`
/// beside it for several, and `<dir>/<scenario>-<algo>.<ext>` for a directory.
fn resolve(base: &Path, kind: Kind, algo: Algorithm, several: bool, scenario: &str) -> PathBuf {
    let text = base.as_os_str().to_string_lossy();
    let is_dir = base.is_dir() || text.ends_with('/') || text.is_empty();
    if is_dir {
        return base.join(format!("{scenario}-{algo}.{}", kind.ext()));
    }
    if !several {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    base.with_file_name(format!("{stem}-{algo}.{}", kind.ext()))
}

/// A name for files inside an output directory: the scenario's built-in name or its file
/// stem (`table4`, `my-bench`).
pub fn scenario_stem(scenario_arg: &str) -> String {
    Path::new(scenario_arg)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "run".into())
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

fn same_file(a: &Path, b: &Path) -> bool {
    match (identity(a), identity(b)) {
        (Some(x), Some(y)) => x == y,
        _ => normalised(a) == normalised(b),
    }
}

impl Plan {
    /// Plans and checks every output; `inputs` are the files the run reads.
    pub fn new(
        csv: Option<&Path>,
        rrd: Option<&Path>,
        algorithms: &[Algorithm],
        scenario_arg: &str,
        inputs: &[PathBuf],
    ) -> anyhow::Result<Self> {
        let several = algorithms.len() > 1;
        let stem = scenario_stem(scenario_arg);
        let mut outputs = Vec::new();
        for (kind, base) in [(Kind::Csv, csv), (Kind::Rrd, rrd)] {
            let Some(base) = base else { continue };
            if base.as_os_str().to_string_lossy().ends_with('/') && !base.is_dir() {
                anyhow::bail!(
                    "{} {}: no such directory; create it first or give a file name",
                    kind.flag(),
                    base.display()
                );
            }
            for &algorithm in algorithms {
                let path = resolve(base, kind, algorithm, several, &stem);
                if kind == Kind::Csv {
                    outputs.push(Output {
                        kind: Kind::ScenarioBeside,
                        algorithm,
                        path: crate::recorded::scenario_beside(&path),
                        created: false,
                        samples: 0,
                    });
                }
                outputs.push(Output {
                    kind,
                    algorithm,
                    path,
                    created: false,
                    samples: 0,
                });
            }
        }
        for (i, out) in outputs.iter().enumerate() {
            for input in inputs {
                if same_file(&out.path, input) {
                    anyhow::bail!(
                        "{} {} is the scenario file this run reads; writing there would destroy it, so give another path",
                        out.kind.flag(),
                        out.path.display()
                    );
                }
            }
            for other in &outputs[..i] {
                if same_file(&out.path, &other.path) {
                    anyhow::bail!(
                        "{} {} and {} {} are the same file; give each output its own path",
                        other.kind.flag(),
                        other.path.display(),
                        out.kind.flag(),
                        out.path.display()
                    );
                }
            }
            check_replaceable(out)?;
        }
        let mut plan = Plan { outputs };
        if let Err(e) = plan.create_all() {
            plan.remove_unwritten();
            return Err(e);
        }
        Ok(plan)
    }

    /// Opens (or creates) every output, without truncating, so an unwritable path fails
    /// before the first run.
    fn create_all(&mut self) -> anyhow::Result<()> {
        for out in &mut self.outputs {
            let existed = out.path.exists();
            OpenOptions::new()
                .write(true)
                .create(true)
                .truncate(false)
                .open(&out.path)
                .with_context(|| {
                    format!(
                        "cannot create {} {} ({})",
                        out.kind.noun(),
                        out.path.display(),
                        out.kind.flag()
                    )
                })?;
            out.created = !existed;
        }
        Ok(())
    }

    /// The output of `kind` for `algorithm`, if planned.
    pub fn path(&self, kind: Kind, algorithm: Algorithm) -> Option<&Path> {
        self.find(kind, algorithm).map(|o| o.path.as_path())
    }

    fn find(&self, kind: Kind, algorithm: Algorithm) -> Option<&Output> {
        self.outputs
            .iter()
            .find(|o| o.kind == kind && o.algorithm == algorithm)
    }

    /// Notes how many samples an output received.
    pub fn wrote(&mut self, kind: Kind, algorithm: Algorithm, samples: u64) {
        if let Some(o) = self
            .outputs
            .iter_mut()
            .find(|o| o.kind == kind && o.algorithm == algorithm)
        {
            o.samples = samples;
        }
    }

    /// Removes the files this run created that hold no samples (a failed, faulted at
    /// once or interrupted run), and returns what it did, one line each: removed files,
    /// and pre-existing files left empty.
    pub fn remove_unwritten(&mut self) -> Vec<String> {
        let mut notes = Vec::new();
        for out in &self.outputs {
            if out.samples > 0 {
                continue;
            }
            if out.created {
                match std::fs::remove_file(&out.path) {
                    Ok(()) => notes.push(format!(
                        "removed {} (no samples were written to it)",
                        out.path.display()
                    )),
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => notes.push(format!(
                        "{} holds no samples and could not be removed: {e}",
                        out.path.display()
                    )),
                }
            } else if std::fs::metadata(&out.path).is_ok_and(|m| m.len() > 0) {
                // Opened but not truncated: the previous output is still there.
            } else {
                notes.push(format!("{} holds no samples", out.path.display()));
            }
        }
        notes
    }
}

/// An existing output path must be a regular file that is empty or a previous output of
/// the same kind.
fn check_replaceable(out: &Output) -> anyhow::Result<()> {
    let Ok(meta) = std::fs::metadata(&out.path) else {
        return Ok(());
    };
    if meta.is_dir() {
        return Ok(());
    }
    if !meta.is_file() {
        anyhow::bail!(
            "{} {} is not a regular file (a device, FIFO or socket); give a file path",
            out.kind.flag(),
            out.path.display()
        );
    }
    if meta.len() == 0 {
        return Ok(());
    }
    let mut head = Vec::with_capacity(256);
    File::open(&out.path)
        .and_then(|f| f.take(256).read_to_end(&mut head))
        .with_context(|| format!("cannot read the existing {}", out.path.display()))?;
    if !out.kind.recognises(&head) {
        anyhow::bail!(
            "{} {} already exists and is not {} (it would be replaced); remove it or give another path",
            out.kind.flag(),
            out.path.display(),
            out.kind.what()
        );
    }
    Ok(())
}
