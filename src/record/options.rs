//! How a recording is made, and what it reports: options, status and summary.

use super::RecordError;
use super::live::LiveStatus;
use super::tee::MemoryCapture;
use crate::backend::{Clock, SystemClock};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// What to record to and how often.
#[derive(Debug, Clone)]
pub struct RecordOptions {
    /// Write an `.rrd` file here (created or truncated at start).
    pub file: Option<PathBuf>,
    /// Stream live to the viewer at this URL (see [`super::DEFAULT_VIEWER_URL`]).
    pub live_url: Option<String>,
    /// Also keep every message in memory (tests).
    pub memory: Option<MemoryCapture>,
    /// While a live viewer is attached, samples wait at most this long before they are
    /// sent (20–50 ms keeps the viewer live).
    pub batch_interval: Duration,
    /// Without a live viewer, the batch interval. Every chunk carries about 2 KB of
    /// overhead per entity, so at 1 kHz 40 ms batches make 63 MB per minute and 250 ms
    /// batches 29 MB; the periodic flush sends the batch anyway, so the durability bound
    /// is the same.
    pub file_batch_interval: Duration,
    /// A batch is sent early once this many samples wait (as-fast-as-possible runs). A
    /// file cut short (a full disk, a crash) keeps the batches before the cut: 1024 samples
    /// (1 s at 1 kHz) bounds the loss, for 6 % more file than 8192.
    pub max_batch_samples: usize,
    /// Buffered file data reaches the OS at least this often (the pending batch is sent
    /// first): a killed process loses about this plus the recorder's lag behind the loop
    /// (150 ms: `tests/reliability_signals.rs` kills a real-time run and checks ≤ 0.5 s is lost
    /// on a loaded machine, where 250 ms lost up to 0.52 s).
    pub file_flush_interval: Duration,
    /// Arm poses per second of run time.
    pub pose_rate_hz: f64,
    /// The window of the moving means logged beside the chattering series (`…/mean`,
    /// centred, s); the GUI passes its own "mean over" setting. 0 logs no means.
    pub mean_window_s: f64,
    /// Finalize (footer, fsync) when the run stops, faults or ends; otherwise only sync
    /// then, and finalize when the recorder is stopped or the backend shuts down.
    pub finalize_on_run_end: bool,
    /// How long to wait for a viewer to accept a TCP connection.
    pub probe_timeout: Duration,
    /// The recorder's telemetry queue, in blocks (10 ms each by default).
    pub telemetry_capacity_blocks: usize,
    /// Ask the backend not to drop samples for the recorder (honoured outside real time:
    /// an as-fast-as-possible run then waits for the recorder).
    pub lossless: bool,
    /// The clock the batch and flush intervals are measured on: the system clock, or a
    /// `ManualClock` in tests (injected, as the backend's pacing clock is).
    pub clock: Arc<dyn Clock>,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self {
            file: None,
            live_url: None,
            memory: None,
            batch_interval: Duration::from_millis(40),
            file_batch_interval: Duration::from_millis(250),
            max_batch_samples: 1024,
            file_flush_interval: Duration::from_millis(150),
            pose_rate_hz: 50.0,
            mean_window_s: 0.1,
            finalize_on_run_end: true,
            probe_timeout: super::live::PROBE_TIMEOUT,
            telemetry_capacity_blocks: 512,
            lossless: true,
            clock: Arc::new(SystemClock::default()),
        }
    }
}

impl RecordOptions {
    /// Record to a file.
    pub fn to_file(path: impl Into<PathBuf>) -> Self {
        Self {
            file: Some(path.into()),
            ..Self::default()
        }
    }

    /// Also (or only) stream to a viewer.
    pub fn with_live(mut self, url: impl Into<String>) -> Self {
        self.live_url = Some(url.into());
        self
    }

    /// Also keep the messages in memory.
    pub fn with_memory(mut self, memory: MemoryCapture) -> Self {
        self.memory = Some(memory);
        self
    }

    /// Measures the batch and flush intervals on `clock`.
    pub fn with_clock(mut self, clock: Arc<dyn Clock>) -> Self {
        self.clock = clock;
        self
    }
}

/// Where the recorder is in its life.
#[derive(Debug, Clone, PartialEq)]
pub enum RecorderState {
    Recording,
    /// Finalized: the file has its footer.
    Finished,
    /// Ended on an error (the file holds what was written before it).
    Failed(RecordError),
}

/// A snapshot for the GUI's status line.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderStatus {
    pub state: RecorderState,
    pub file: Option<PathBuf>,
    /// Bytes the OS has accepted for the file.
    pub file_bytes: u64,
    /// Samples sent to the recording (each becomes a row of every per-sample series).
    pub samples_written: u64,
    /// Samples taken from the backend: those sent plus those waiting for the next batch.
    pub samples_received: u64,
    /// Batches sent (`send_columns` rounds).
    pub batches_sent: u64,
    /// Samples the backend dropped because the recorder fell behind.
    pub samples_dropped: u64,
    /// The `t` of the latest recorded sample (s).
    pub recorded_until_s: f64,
    pub live: Option<LiveStatus>,
    /// The latest error or warning, for display.
    pub last_error: Option<String>,
}

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSummary {
    pub file: Option<PathBuf>,
    pub file_bytes: u64,
    pub samples_written: u64,
    pub batches_sent: u64,
    pub samples_dropped: u64,
    pub recorded_until_s: f64,
    pub live: Option<LiveStatus>,
}
