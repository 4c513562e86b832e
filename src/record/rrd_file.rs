//! The `.rrd` file writer: Rerun's own encoder over a buffered, byte-counted file.
//!
//! Rerun's `FileSink` logs a write error on its own thread and stops silently, and writes
//! its footer only when the last `RecordingStream` is dropped. This writer keeps the first
//! error (so the user sees "No space left on device" with the path), counts the bytes that
//! reached the OS, can `fsync`, and writes the footer exactly when [`RrdFile::finish`] is
//! called. After an error or after `finish`, further messages are ignored.

use super::RecordError;
use rerun::external::re_log_encoding::{CrateVersion, Encoder, EncodingOptions};
use rerun::log::LogMsg;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Bytes buffered before they are handed to the OS (a periodic flush bounds the delay).
const BUFFER_BYTES: usize = 256 * 1024;

/// A file handle that counts the bytes the OS accepted.
struct CountingFile {
    file: Arc<File>,
    bytes: Arc<AtomicU64>,
}

impl Write for CountingFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = (&*self.file).write(buf)?;
        self.bytes.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        (&*self.file).flush()
    }
}

type FileEncoder = Encoder<BufWriter<CountingFile>>;

/// One `.rrd` file being written.
pub struct RrdFile {
    path: PathBuf,
    file: Arc<File>,
    encoder: Option<FileEncoder>,
    bytes: Arc<AtomicU64>,
    error: Option<String>,
    finished: bool,
}

impl RrdFile {
    /// Creates (truncates) the file and writes the stream header into the buffer.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let create_error = |e: &dyn std::fmt::Display| RecordError::CreateFile {
            path: path.to_path_buf(),
            reason: e.to_string(),
        };
        let file = crate::files::exclusive::create_locked(path).map_err(|e| match e {
            crate::files::exclusive::CreateError::Busy { .. } => create_error(&e),
            crate::files::exclusive::CreateError::Io { error, .. } => create_error(&error),
        })?;
        let file = Arc::new(file);
        let bytes = Arc::new(AtomicU64::new(0));
        let writer = BufWriter::with_capacity(
            BUFFER_BYTES,
            CountingFile {
                file: file.clone(),
                bytes: bytes.clone(),
            },
        );
        let encoder = Encoder::new_eager(
            CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_COMPRESSED,
            writer,
        )
        .map_err(|e| create_error(&e))?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
            encoder: Some(encoder),
            bytes,
            error: None,
            finished: false,
        })
    }

    /// Bytes the OS has accepted so far.
    pub fn bytes_written(&self) -> u64 {
        self.bytes.load(Ordering::Relaxed)
    }

    /// Whether the footer has been written.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The error of this file as a [`RecordError`].
    pub fn record_error(&self) -> Option<RecordError> {
        self.error.as_ref().map(|reason| RecordError::Write {
            path: self.path.clone(),
            reason: reason.clone(),
        })
    }

    fn fail(&mut self, reason: String) {
        if self.error.is_none() {
            self.error = Some(reason);
        }
        // Take the writer out without finishing: a footer cannot be written either.
        if let Some(encoder) = self.encoder.take() {
            let _ = encoder.into_inner();
        }
    }

    /// Encodes one message (into the buffer; the OS sees it at the next flush or when the
    /// buffer is full).
    pub fn append(&mut self, msg: &LogMsg) {
        let Some(encoder) = self.encoder.as_mut() else {
            return;
        };
        if self.finished {
            return;
        }
        if let Err(e) = encoder.append(msg) {
            self.fail(e.to_string());
        }
    }

    /// Hands everything buffered to the OS: it survives the process being killed.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        if let Some(encoder) = self.encoder.as_mut()
            && let Err(e) = encoder.flush_blocking()
        {
            self.fail(e.to_string());
        }
        self.record_error().map_or(Ok(()), Err)
    }

    /// [`Self::flush`], then asks the OS to put the data on disk.
    pub fn sync(&mut self) -> Result<(), RecordError> {
        self.flush()?;
        if let Err(e) = self.file.sync_data() {
            self.fail(e.to_string());
        }
        self.record_error().map_or(Ok(()), Err)
    }

    /// Writes the footer (the manifest `rerun rrd verify` checks), flushes and syncs.
    /// Idempotent; later messages are ignored.
    pub fn finish(&mut self) -> Result<(), RecordError> {
        if !self.finished
            && let Some(encoder) = self.encoder.as_mut()
        {
            self.finished = true;
            if let Err(e) = encoder.finish() {
                self.fail(e.to_string());
            }
        }
        self.sync()
    }
}
