//! TOML scenario and preset files: raw serde structs, parsed, then validated into the pure
//! core's typed [`Scenario`]. Every error names the field path (and the line where the
//! parser gives one). The `[gains]` schema is the one gain table's.
//!
//! Owns the file format documented in the README; nothing else reads or writes it.

mod file;
mod gains_file;
mod validate;

pub use file::{ArmFile, DisturbanceFile, InitialFile, LimitsFile, ScenarioFile};
pub use gains_file::{GainFileError, GainValue, GainsFile};
pub use validate::{DURATION_RANGE_S, RATE_RANGE_HZ};

use crate::scenario::{Scenario, paper};
use std::path::{Path, PathBuf};

/// Why a scenario or preset could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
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
    ConfigError::Parse {
        origin: origin.to_string(),
        path: path.to_string(),
        line,
        message: e.message().trim().to_string(),
    }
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
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
        path: path.to_path_buf(),
        source,
    })?;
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
