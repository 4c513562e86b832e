//! Recorders fed by telemetry, never called from the control loop: the per-sample CSV.

mod csv;

pub use csv::CsvWriter;
