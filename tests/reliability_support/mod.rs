//! Shared fixtures of the reliability tests (`tests/reliability_*.rs`): a fresh temporary
//! directory, the bench preset with lines replaced, and output helpers.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Output;

pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("adaptune-rel-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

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
