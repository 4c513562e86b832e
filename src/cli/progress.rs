//! A one-line progress indicator on stderr, shown only when stderr is a terminal.

use std::io::{IsTerminal, Write};

pub struct Progress {
    label: String,
    total_s: f64,
    enabled: bool,
    last_percent: Option<u32>,
}

impl Progress {
    pub fn new(label: &str, total_s: f64) -> Self {
        Self {
            label: label.to_string(),
            total_s,
            enabled: std::io::stderr().is_terminal(),
            last_percent: None,
        }
    }

    /// Redraws when the whole percentage changes.
    pub fn update(&mut self, t_s: f64) {
        if !self.enabled || self.total_s <= 0.0 {
            return;
        }
        let percent = ((t_s / self.total_s) * 100.0).clamp(0.0, 100.0) as u32;
        if self.last_percent == Some(percent) {
            return;
        }
        self.last_percent = Some(percent);
        let filled = (percent / 5) as usize;
        let bar: String = "#".repeat(filled) + &" ".repeat(20 - filled);
        let mut err = std::io::stderr();
        let _ = write!(
            err,
            "\r{:>9} [{bar}] {percent:>3}%  {t_s:>7.1} / {:.1} s",
            self.label, self.total_s
        );
        let _ = err.flush();
    }

    pub fn finish(&mut self) {
        if self.enabled && self.last_percent.is_some() {
            let _ = write!(std::io::stderr(), "\r{}\r", " ".repeat(60));
        }
    }
}
