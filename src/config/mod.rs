//! TOML scenario and preset files: raw serde structs, parsed, then validated into the pure
//! core's typed [`Scenario`]. Every error names the field path (and the line where the
//! parser gives one). The `[gains]` schema is the one gain table's.
//!
//! Owns the file format documented in the README; nothing else reads or writes it.

pub mod arm_file;
mod compensation_file;
mod effects_file;
mod file;
mod gains_file;
mod validate;

pub use effects_file::{MAX_COUNTS_PER_REV, MIN_COUNTS_PER_REV};
pub use file::{
    ArmEffectsFile, ArmFile, CompensationFile, DisturbanceFile, InitialFile, LimitsFile,
    ScenarioFile,
};
pub use gains_file::{GainFileError, GainValue, GainsFile};
pub use validate::{DURATION_RANGE_S, RATE_RANGE_HZ};

use crate::scenario::{Scenario, paper};
use std::path::{Path, PathBuf};

/// Why a scenario or preset could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The OS error is part of the message (and not also a `source`, so it is printed
    /// once).
    #[error("cannot read {path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{origin}{line}: {field}: {message}", line = line.map(|l| format!(":{l}")).unwrap_or_default(), field = if path.is_empty() { "(top level)" } else { path.as_str() })]
    Parse {
        origin: String,
        /// The dotted field path, e.g. `gains.kappa_s`.
        path: String,
        line: Option<usize>,
        message: String,
    },
    #[error("{origin}: {field}: {message}")]
    Invalid {
        origin: String,
        field: String,
        message: String,
    },
    /// Not a readable regular file of at most [`MAX_SCENARIO_BYTES`] (a FIFO would hang,
    /// a device like /dev/zero would read until memory runs out).
    #[error(transparent)]
    Input(#[from] crate::files::input::InputError),
    #[error("unknown scenario '{0}': give one of table3, table4, table5 or a path to a .toml file")]
    UnknownScenario(String),
}

impl ConfigError {
    /// The field the error is about, if it names one.
    pub fn field(&self) -> Option<&str> {
        match self {
            ConfigError::Parse { path, .. } => Some(path),
            ConfigError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// Parses TOML text into the raw file struct. `origin` names the source in errors.
pub fn parse_file(text: &str, origin: &str) -> Result<ScenarioFile, ConfigError> {
    let de = toml::Deserializer::parse(text).map_err(|e| parse_error(text, origin, "", e))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        parse_error(
            text,
            origin,
            if path == "." { "" } else { &path },
            e.into_inner(),
        )
    })
}

fn parse_error(text: &str, origin: &str, path: &str, e: toml::de::Error) -> ConfigError {
    let line = e
        .span()
        .map(|span| text[..span.start.min(text.len())].matches('\n').count() + 1);
    let mut path = path.to_string();
    let mut message = e.message().trim().to_string();
    // The parser reports a duplicate key at the top level with no path: name the section
    // and the key from the text at its span.
    if path.is_empty()
        && message.starts_with("duplicate key")
        && let Some(span) = e.span()
    {
        let key = text
            .get(span.clone())
            .unwrap_or("")
            .trim()
            .trim_matches('"')
            .to_string();
        let line_start = text[..span.start.min(text.len())]
            .rfind('\n')
            .map_or(0, |i| i + 1);
        if text[line_start..].trim_start().starts_with('[') {
            // A table header given twice: `[gains]` … `[gains]`.
            return ConfigError::Parse {
                origin: origin.to_string(),
                path: key.clone(),
                line,
                message: format!(
                    "the table [{key}] appears twice; give each table once (merge their keys)"
                ),
            };
        }
        let section = section_at(text, span.start);
        path = match (&section, key.is_empty()) {
            (Some(table), false) => format!("{table}.{key}"),
            (None, false) => key.clone(),
            (Some(table), true) => table.clone(),
            (None, true) => String::new(),
        };
        let place = section.map_or("at the top level".to_string(), |t| format!("in [{t}]"));
        message = format!("duplicate key `{key}` {place}; each key may appear only once");
    }
    ConfigError::Parse {
        origin: origin.to_string(),
        path,
        line,
        message,
    }
}

/// The `[table]` header in force at byte `at` of a TOML text, if any.
fn section_at(text: &str, at: usize) -> Option<String> {
    let before = text.get(..at.min(text.len()))?;
    before.lines().rev().find_map(|line| {
        let line = line.trim();
        let inner = line
            .strip_prefix("[[")
            .and_then(|l| l.strip_suffix("]]"))
            .or_else(|| line.strip_prefix('[').and_then(|l| l.split(']').next()))?;
        Some(inner.trim().to_string())
    })
}

/// The largest scenario or preset file read (1 MB; the shipped ones are about 2 KB).
pub const MAX_SCENARIO_BYTES: u64 = 1_000_000;

/// Reads a scenario file through the one input reader: it must be a regular file of at
/// most [`MAX_SCENARIO_BYTES`], in UTF-8.
pub fn read_scenario_text(path: &Path) -> Result<String, ConfigError> {
    use crate::files::input::{InputError, InputKind, InputProblem, read_input};
    read_input(path, InputKind::Scenario).map_err(|e| match e {
        InputError {
            path,
            problem: InputProblem::Io(error),
        } => ConfigError::Io { path, error },
        other => ConfigError::Input(other),
    })
}

/// Parses and validates TOML text into a scenario for the 2-joint BERT II arm.
pub fn scenario_from_str(text: &str, origin: &str) -> Result<Scenario<2>, ConfigError> {
    let file = parse_file(text, origin)?;
    file.validate(origin)
}

/// Reads the raw file of a scenario given by built-in name (`table3`, `table4`, `table5`)
/// or file path; returns it with the origin to name in errors.
pub fn load_scenario_file(name_or_path: &str) -> Result<(ScenarioFile, String), ConfigError> {
    if let Some(text) = paper::builtin(name_or_path) {
        return Ok((parse_file(text, name_or_path)?, name_or_path.to_string()));
    }
    let path = Path::new(name_or_path);
    if path.extension().is_none() && !path.exists() {
        return Err(ConfigError::UnknownScenario(name_or_path.to_string()));
    }
    let text = read_scenario_text(path)?;
    let origin = path.display().to_string();
    Ok((parse_file(&text, &origin)?, origin))
}

/// Loads and validates a scenario by built-in name or file path.
pub fn load_scenario(name_or_path: &str) -> Result<Scenario<2>, ConfigError> {
    let (file, origin) = load_scenario_file(name_or_path)?;
    file.validate(&origin)
}

/// Writes a scenario as TOML in the same format it is read from.
pub fn scenario_to_toml<const N: usize>(scenario: &Scenario<N>) -> String {
    let file = ScenarioFile::from_scenario(scenario);
    toml::to_string_pretty(&file).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
}

#[cfg(test)]
mod tests;
