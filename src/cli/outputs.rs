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
pub use crate::files::output_plan::PlannedInput;
use crate::files::output_plan::{OutputKind, PlannedOutput, check_plan};
use anyhow::Context;
use std::fs::OpenOptions;
use std::path::{Path, PathBuf};

/// What an output file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Csv,
    Rrd,
    /// The scenario written beside a CSV (`PATH.toml`).
    ScenarioBeside,
}

pub use crate::files::output_plan::BESIDE_HEADER;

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
            Kind::ScenarioBeside => "the scenario beside --csv",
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

    /// The library's kind of this output, whose rules decide what it may replace.
    fn lib(self) -> OutputKind {
        match self {
            Kind::Csv => OutputKind::RunCsv,
            Kind::Rrd => OutputKind::Rrd,
            Kind::ScenarioBeside => OutputKind::ScenarioBeside,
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

impl Plan {
    /// Plans and checks every output; `inputs` are the files the command reads.
    pub fn new(
        csv: Option<&Path>,
        rrd: Option<&Path>,
        algorithms: &[Algorithm],
        scenario_arg: &str,
        inputs: &[PlannedInput],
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
        let planned: Vec<PlannedOutput> = outputs
            .iter()
            .map(|o| PlannedOutput {
                flag: o.kind.flag().to_string(),
                kind: o.kind.lib(),
                path: o.path.clone(),
            })
            .collect();
        check_plan(&planned, inputs)?;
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
