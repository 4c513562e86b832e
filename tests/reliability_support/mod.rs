//! Shared fixtures of the reliability tests (`tests/reliability_*.rs`): the bench preset
//! with lines replaced (the temporary directory and output helpers are `cli_support`'s).

#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub const TABLE2: &str = include_str!("../../assets/presets/table2.toml");

/// The bench preset with `key = value` lines replaced (each key must be in the preset).
pub fn preset_with(dir: &Path, name: &str, changes: &[(&str, &str)]) -> PathBuf {
    let mut text = TABLE2.to_string();
    for (key, value) in changes {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap_or_else(|| panic!("the preset has no {key}"))
            .to_string();
        text = text.replace(&line, &format!("{key} = {value}"));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write scenario");
    path
}
