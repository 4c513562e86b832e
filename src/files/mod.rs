//! The files every command reads and writes, checked in one place so that the CLI, the GUI
//! and any later command keep the same promises:
//! - [`output_plan`]: what may be written where (never over an input, another output, or
//!   a file that is not an earlier adaptune output);
//! - [`atomic`]: small files (sidecars, presets, sweep CSVs) written whole or not at all;
//! - [`exclusive`]: growing files (a run's CSV, a recording) opened under a lock, so a
//!   second process writing the same path is refused;
//! - [`input`]: the one reader, which refuses FIFOs, devices, directories and oversized
//!   files at once, naming the path;
//! - [`whole_rows`]: a CSV cut by a full disk, cut back to its last whole row.

pub mod atomic;
pub mod exclusive;
pub mod input;
pub mod output_plan;
pub mod whole_rows;
