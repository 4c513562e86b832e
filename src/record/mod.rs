//! Recorders fed by telemetry, never called from the control loop: the per-sample CSV and
//! the Rerun recording (live to a viewer and/or to an `.rrd` file).
//!
//! The Rerun recorder runs on its own named thread with its own telemetry and event
//! streams from the backend ([`RecorderHandle::attach`]). It batches samples into
//! `send_columns` chunks every [`RecordOptions::batch_interval`], places them on the `t`
//! (run seconds) and `wall` timelines, logs every gain change at the sample where it took
//! effect, and finalizes the file (footer, fsync) at the end of the run, at a fault, or
//! when stopped or dropped. The entity paths are in [`paths`]. It must not touch the
//! backend's internals or the GUI: it sees only what crosses the backend's channels.

mod blueprint;
mod columns;
mod csv;
mod error;
mod events;
mod handle;
mod live;
mod options;
pub mod paths;
mod rrd_file;
mod session;
mod session_rows;
mod session_time;
mod tee;
mod viewer;
mod worker;

pub use blueprint::default_blueprint;
pub use csv::CsvWriter;
pub use error::RecordError;
pub use handle::{FINALIZE_TIMEOUT, RecorderHandle};
pub use live::{
    DEFAULT_VIEWER_URL, LiveState, LiveStatus, PROBE_TIMEOUT, parse_viewer_url, probe_viewer,
    wait_for_viewer,
};
pub use options::{RecordOptions, RecordSummary, RecorderState, RecorderStatus};
pub use session::{ADAPTUNE_VERSION, SessionInfo, arm_names, format_gain, gain_values};
pub use session_time::SessionTime;
pub use tee::MemoryCapture;
pub use viewer::{
    RERUN_VERSION, ViewerError, ViewerTarget, find_rerun, install_hint, open_in_rerun,
    viewer_command,
};
