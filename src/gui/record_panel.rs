//! Recording to Rerun from the GUI: the Record toggle (an `.rrd` file), Stream to Rerun
//! (live to a viewer) and Open in Rerun.
//!
//! A recording attaches a [`RecorderHandle`] to the session's backend with streams of its
//! own, so it never slows the window. One file spans Stop/Start, resets and faults
//! (`finalize_on_run_end` is off): it is finalized when Record is switched off, when the
//! window closes (the panel's `Drop`), or when the backend shuts down.
//!
//! Streaming uses the recording's own recorder (`set_live`) while recording, and a
//! live-only recorder (no file) otherwise. Switching Record on or off while streaming
//! moves the stream over to the new recorder. A missing viewer is reported at once by the
//! recorder's TCP probe ("no Rerun viewer at …"); the probe takes at most
//! [`crate::record::PROBE_TIMEOUT`]. A live-only recorder is stopped on a thread of its
//! own, since closing a stalled viewer's stream can take seconds; switching the stream off
//! during a recording (`set_live(None)`) waits for the viewer to take what is queued (at
//! most about 6 s, only when a viewer is connected but stalled).

use super::gains_panel::{ERROR_RED, OK_GREEN, PENDING_AMBER, displayable};
use super::session::Session;
use crate::record::{
    DEFAULT_VIEWER_URL, LiveState, LiveStatus, RecordError, RecordOptions, RecordSummary,
    RecorderHandle, RecorderStatus, SessionInfo, ViewerTarget, find_rerun, install_hint,
    viewer_command, wait_for_viewer,
};
use crate::scenario::Scenario;
use crossbeam_channel::{Receiver, bounded};
use eframe::egui;
use egui::RichText;
use std::path::{Path, PathBuf};
use std::process::Child;
use std::time::{Duration, SystemTime};

/// The Record toggle's label (tests find it by this name).
pub const RECORD_LABEL: &str = "Record";
/// The Stream to Rerun toggle's label.
pub const STREAM_LABEL: &str = "Stream to Rerun";
/// The Open in Rerun button's label.
pub const OPEN_LABEL: &str = "Open in Rerun";
/// The accessible name of the file name field.
pub const FILE_FIELD: &str = "Recording file";
/// The label of the checkbox that lets Record replace an existing file.
pub const REPLACE_LABEL: &str = "replace an existing file";
/// The accessible name of the viewer URL field.
pub const URL_FIELD: &str = "Viewer URL";
/// How long a viewer started by Open in Rerun gets to start listening.
pub const VIEWER_START_TIMEOUT: Duration = Duration::from_secs(15);

/// `adaptune-YYYYmmdd-HHMMSS.rrd` for the given time (UTC; std has no time zones).
pub fn default_file_name(now: SystemTime) -> String {
    format!("adaptune-{}.rrd", super::files::timestamp(now))
}

/// A recording name no file has yet: [`default_file_name`] in `dir`, with `-2`, `-3`, …
/// if that exists.
pub fn fresh_file_name(dir: &Path, now: SystemTime) -> PathBuf {
    super::files::unique_path(dir, "adaptune", "rrd", now)
}

/// Bytes as megabytes with two decimals.
pub fn megabytes(bytes: u64) -> String {
    format!("{:.2} MB", bytes as f64 / 1e6)
}

/// "saved PATH (N samples, X MB)".
pub fn saved_text(summary: &RecordSummary) -> String {
    let file = summary
        .file
        .as_ref()
        .map_or_else(|| "the recording".to_string(), |f| f.display().to_string());
    format!(
        "saved {file} ({} samples, {})",
        summary.samples_written,
        megabytes(summary.file_bytes)
    )
}

/// The live stream's state in words, with its colour.
pub fn live_text(live: &LiveStatus) -> (String, egui::Color32) {
    match &live.state {
        LiveState::Connecting => (format!("connecting to {}", live.url), PENDING_AMBER),
        LiveState::Connected => (
            format!(
                "streaming to {} ({} messages dropped)",
                live.url, live.messages_dropped
            ),
            OK_GREEN,
        ),
        LiveState::NoViewer { message } | LiveState::Disconnected { message } => {
            (message.clone(), ERROR_RED)
        }
        LiveState::Closed => (format!("stream to {} closed", live.url), PENDING_AMBER),
    }
}

/// A recorder the panel runs, and whether it writes a file.
struct Active {
    handle: RecorderHandle,
    file: Option<PathBuf>,
}

/// What scenario a recorder's session info was made from (gain and algorithm changes are
/// logged by the recorder itself, so they do not count).
struct SessionKey {
    scenario: Scenario<2>,
    plant: String,
}

impl SessionKey {
    fn of(session: &Session) -> Self {
        Self {
            scenario: session.scenario.clone(),
            plant: session.plant_description.clone(),
        }
    }

    /// Whether `session` still runs the scenario and plant this key was made from.
    fn matches(&self, session: &Session) -> bool {
        if self.plant != session.plant_description {
            return false;
        }
        let mut now = session.scenario.clone();
        now.gains = self.scenario.gains;
        now.algorithm = self.scenario.algorithm;
        now == self.scenario
    }
}

/// The Record / Stream / Open controls and the recorder they drive.
pub struct RecordPanel {
    /// Where the next recording goes (relative to the current directory).
    pub file_name: String,
    /// The file name is the proposed one (not typed): each recording then gets a fresh
    /// name, to the second and with a counter, made when Record is switched on.
    pub name_is_auto: bool,
    /// Let Record replace an existing file (off by default; off again after use).
    pub replace_existing: bool,
    /// The clock for fresh names (tests pin it).
    pub now: fn() -> SystemTime,
    /// The window of the `…/mean` series a recording logs (the plots' "mean over").
    pub mean_window_s: f64,
    /// Where Stream to Rerun streams to.
    pub url: String,
    /// Finds the `rerun` executable (default [`find_rerun`]: `$ADAPTUNE_RERUN`, then PATH).
    /// Tests inject one that finds nothing, or a stand-in program.
    pub find_viewer: fn() -> Option<PathBuf>,
    active: Option<Active>,
    /// The user wants a live stream.
    streaming: bool,
    /// The last live status seen, shown after the stream closed.
    live_note: Option<(String, egui::Color32)>,
    /// The outcome of the last recording or action: the text and whether it is an error.
    message: Option<(String, bool)>,
    /// The last finalized file (what Open in Rerun opens).
    last_saved: Option<PathBuf>,
    session_key: Option<SessionKey>,
    /// A viewer started by Open in Rerun: whether it came up listening.
    viewer_wait: Option<Receiver<Result<bool, RecordError>>>,
    viewers: Vec<Child>,
}

impl Default for RecordPanel {
    fn default() -> Self {
        Self {
            file_name: fresh_file_name(Path::new(""), SystemTime::now())
                .display()
                .to_string(),
            name_is_auto: true,
            replace_existing: false,
            now: SystemTime::now,
            mean_window_s: super::plots::DEFAULT_MEAN_WINDOW_S,
            url: DEFAULT_VIEWER_URL.to_string(),
            find_viewer: find_rerun,
            active: None,
            streaming: false,
            live_note: None,
            message: None,
            last_saved: None,
            session_key: None,
            viewer_wait: None,
            viewers: Vec::new(),
        }
    }
}

impl RecordPanel {
    /// Whether a file is being recorded.
    pub fn is_recording(&self) -> bool {
        self.active.as_ref().is_some_and(|a| a.file.is_some())
    }

    /// Whether a live stream is switched on.
    pub fn is_streaming(&self) -> bool {
        self.streaming
    }

    /// The running recorder's status.
    pub fn status(&self) -> Option<RecorderStatus> {
        self.active.as_ref().map(|a| a.handle.status())
    }

    /// The last outcome shown ("saved …", an error, the install hint).
    pub fn message(&self) -> Option<&str> {
        self.message.as_ref().map(|(m, _)| m.as_str())
    }

    /// The last finalized recording.
    pub fn last_saved(&self) -> Option<&PathBuf> {
        self.last_saved.as_ref()
    }

    fn session_info(session: &Session) -> SessionInfo {
        let plant = if session.plant_description.is_empty() {
            "simulated arm"
        } else {
            &session.plant_description
        };
        SessionInfo::from_scenario(&session.scenario, plant)
    }

    fn attach(&mut self, session: &Session, file: Option<PathBuf>) -> Result<(), RecordError> {
        let mut options = match &file {
            Some(path) => RecordOptions::to_file(path),
            None => RecordOptions::default(),
        };
        if self.streaming {
            options = options.with_live(self.url.trim());
        }
        options.finalize_on_run_end = false;
        options.mean_window_s = self.mean_window_s;
        let handle = RecorderHandle::attach(
            session.backend(),
            session.scenario.arm.geometry,
            Self::session_info(session),
            options,
        )?;
        self.session_key = Some(SessionKey::of(session));
        self.active = Some(Active { handle, file });
        Ok(())
    }

    /// Ends the running recorder: a file recorder is finalized here (that is what makes
    /// the file valid), a live-only one on a thread of its own.
    fn finish_active(&mut self) {
        let Some(mut active) = self.active.take() else {
            return;
        };
        if let Some(live) = active.handle.status().live {
            self.live_note = Some(live_text(&live));
        }
        if active.file.is_none() {
            let _ = std::thread::Builder::new()
                .name("adaptune-live-stop".into())
                .spawn(move || drop(active.handle.stop()));
            return;
        }
        self.message = Some(match active.handle.stop() {
            Ok(summary) => {
                self.last_saved = summary.file.clone();
                (saved_text(&summary), false)
            }
            Err(e) => (e.to_string(), true),
        });
        if self.name_is_auto {
            self.file_name = fresh_file_name(Path::new(""), (self.now)())
                .display()
                .to_string();
        }
    }

    /// Record on: a recorder with the file (and the live stream, if on) replaces any
    /// live-only one. On failure the toggle stays off and the error is shown.
    pub fn start_recording(&mut self, session: &Session) {
        if self.name_is_auto {
            self.file_name = fresh_file_name(Path::new(""), (self.now)())
                .display()
                .to_string();
        }
        let path = PathBuf::from(self.file_name.trim());
        if path.as_os_str().is_empty() {
            self.message = Some(("choose a file name for the recording".into(), true));
            return;
        }
        if path.exists() && !self.replace_existing {
            self.message = Some((
                format!(
                    "{} exists: choose another name, or tick \"{REPLACE_LABEL}\"",
                    super::files::absolute(&path).display()
                ),
                true,
            ));
            return;
        }
        self.replace_existing = false;
        self.finish_active();
        self.message = None;
        if let Err(e) = self.attach(session, Some(path)) {
            self.message = Some((e.to_string(), true));
            if self.streaming {
                self.start_live_only(session);
            }
        }
    }

    /// Record off: finalize the file; a live stream goes on in a live-only recorder.
    pub fn stop_recording(&mut self, session: &Session) {
        if !self.is_recording() {
            return;
        }
        self.finish_active();
        if self.streaming {
            self.start_live_only(session);
        }
    }

    fn start_live_only(&mut self, session: &Session) {
        if let Err(e) = self.attach(session, None) {
            self.streaming = false;
            self.message = Some((e.to_string(), true));
        }
    }

    /// Stream on: into the recording if there is one, else a live-only recorder.
    pub fn start_streaming(&mut self, session: &Session) {
        self.streaming = true;
        self.live_note = None;
        let url = self.url.trim().to_string();
        match &self.active {
            Some(active) => {
                if let Err(e) = active.handle.set_live(Some(&url)) {
                    self.streaming = false;
                    self.message = Some((e.to_string(), true));
                }
            }
            None => self.start_live_only(session),
        }
    }

    /// Stream off. During a recording this waits for a connected viewer to take what is
    /// queued (bounded); a live-only recorder is stopped in the background.
    pub fn stop_streaming(&mut self) {
        self.streaming = false;
        match &self.active {
            Some(active) if active.file.is_some() => {
                if let Ok(Some(live)) = active.handle.set_live(None) {
                    self.live_note = Some(live_text(&live));
                }
            }
            Some(_) => self.finish_active(),
            None => {}
        }
    }

    /// Open in Rerun: the last saved file, or (nothing saved yet, or recording now) a
    /// listening viewer that the stream then connects to once it is up.
    pub fn open_in_rerun(&mut self) {
        let target = match &self.last_saved {
            Some(file) if !self.is_recording() && file.is_file() => {
                ViewerTarget::File(file.clone())
            }
            _ => ViewerTarget::Listen,
        };
        let Some(program) = (self.find_viewer)() else {
            self.message = Some((install_hint(), true));
            return;
        };
        match viewer_command(&program, &target).spawn() {
            Ok(child) => {
                self.viewers.push(child);
                self.message = Some(match &target {
                    ViewerTarget::File(f) => (
                        format!("opened {} in Rerun{}", f.display(), exposed_note()),
                        false,
                    ),
                    ViewerTarget::Listen => {
                        let (tx, rx) = bounded(1);
                        let url = self.url.trim().to_string();
                        let _ = std::thread::Builder::new()
                            .name("adaptune-viewer-wait".into())
                            .spawn(move || {
                                let _ = tx.send(wait_for_viewer(&url, VIEWER_START_TIMEOUT));
                            });
                        self.viewer_wait = Some(rx);
                        (
                            format!("started Rerun; waiting for it to listen{}", exposed_note()),
                            false,
                        )
                    }
                });
            }
            Err(e) => {
                self.message = Some((format!("cannot start {}: {e}", program.display()), true));
            }
        }
    }

    /// Per frame: notices a recorder that ended by itself, a scenario change, and a viewer
    /// that came up.
    fn poll(&mut self, session: &Session) {
        if let Some(active) = &self.active
            && !active.handle.is_recording()
        {
            let was_file = active.file.is_some();
            self.finish_active();
            if !was_file {
                self.streaming = false;
            }
        }
        if let Some(active) = &self.active
            && !self
                .session_key
                .as_ref()
                .is_some_and(|k| k.matches(session))
        {
            active.handle.set_session(Self::session_info(session));
            self.session_key = Some(SessionKey::of(session));
        }
        if let Some(rx) = &self.viewer_wait
            && let Ok(result) = rx.try_recv()
        {
            self.viewer_wait = None;
            match result {
                Ok(true) => {
                    if self.streaming {
                        self.stop_streaming();
                    }
                    self.start_streaming(session);
                }
                Ok(false) => {
                    self.message = Some((
                        format!("the Rerun viewer did not start listening at {}", self.url),
                        true,
                    ));
                }
                Err(e) => self.message = Some((e.to_string(), true)),
            }
        }
        self.viewers
            .retain_mut(|child| matches!(child.try_wait(), Ok(None)));
    }

    /// Stops everything (window close): the file is finalized before this returns.
    /// Nobody may be left to read the panel then: errors also go to stderr.
    pub fn shutdown(&mut self) {
        self.streaming = false;
        if let Some(active) = &mut self.active {
            let live_only = active.file.is_none();
            if let Err(e) = active.handle.stop()
                && live_only
            {
                eprintln!("the live stream to Rerun: {e}");
            }
        }
        self.finish_active();
        if let Some((text, true)) = &self.message {
            eprintln!("the recording: {text}");
        }
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        self.poll(session);
        ui.label(RichText::new("Recording (Rerun)").strong());
        let recording = self.is_recording();
        ui.horizontal(|ui| {
            let mut on = recording;
            if ui
                .checkbox(&mut on, RECORD_LABEL)
                .on_hover_text("Record the session to an .rrd file (one file across Stop/Start)")
                .changed()
            {
                if on {
                    self.start_recording(session);
                } else {
                    self.stop_recording(session);
                }
            }
            let edit = ui
                .add_enabled(
                    !recording,
                    egui::TextEdit::singleline(&mut self.file_name)
                        .desired_width(f32::INFINITY)
                        .hint_text("file.rrd"),
                )
                .accessible_name(FILE_FIELD)
                .on_hover_text(
                    "The .rrd file (relative to the current directory). Left as proposed, \
                     each recording gets a new name; an existing file is never replaced \
                     unless you tick the box below",
                );
            if edit.changed() {
                self.name_is_auto = false;
            }
        });
        if !recording && !self.name_is_auto && Path::new(self.file_name.trim()).exists() {
            ui.checkbox(&mut self.replace_existing, REPLACE_LABEL);
        }
        ui.horizontal(|ui| {
            let mut on = self.streaming;
            if ui
                .checkbox(&mut on, STREAM_LABEL)
                .on_hover_text("Stream live to a Rerun viewer (start one with `rerun`)")
                .changed()
            {
                if on {
                    self.start_streaming(session);
                } else {
                    self.stop_streaming();
                }
            }
            let streaming = self.streaming;
            ui.add_enabled(
                !streaming,
                egui::TextEdit::singleline(&mut self.url)
                    .desired_width(f32::INFINITY)
                    .hint_text(DEFAULT_VIEWER_URL),
            )
            .accessible_name(URL_FIELD)
            .on_hover_text(format!("The viewer to stream to: {}", self.url));
        });
        ui.horizontal(|ui| {
            if ui
                .button(OPEN_LABEL)
                .on_hover_text(
                    "Open the last saved recording in the Rerun viewer, or start a viewer \
                     and stream to it",
                )
                .clicked()
            {
                self.open_in_rerun();
            }
            if self.viewer_wait.is_some() {
                ui.spinner();
            }
        });
        if let Some(status) = self.status() {
            if let Some(file) = &status.file {
                ui.label(
                    RichText::new(format!(
                        "recording {}: {} samples · {} · until t = {:.2} s · {} dropped",
                        super::files::absolute(file).display(),
                        status.samples_written,
                        megabytes(status.file_bytes),
                        status.recorded_until_s,
                        status.samples_dropped
                    ))
                    .small(),
                );
            }
            if let Some(live) = &status.live {
                let (text, colour) = live_text(live);
                ui.colored_label(colour, RichText::new(displayable(&text)).small());
            }
            if let Some(e) = &status.last_error {
                ui.colored_label(ERROR_RED, RichText::new(displayable(e)).small());
            }
            // The figures change with the data, whose frames show them; paused, they
            // do not change.
        } else if let Some((text, colour)) = &self.live_note {
            ui.colored_label(*colour, RichText::new(displayable(text)).small());
        }
        if self.viewer_wait.is_some() {
            // Waiting for a viewer to come up (seconds at most).
            ui.ctx().request_repaint_after(Duration::from_millis(200));
        }
        if let Some((text, is_error)) = &self.message {
            let text = RichText::new(displayable(text)).small();
            if *is_error {
                ui.colored_label(ERROR_RED, text);
            } else {
                ui.label(text);
            }
        }
    }
}

impl Drop for RecordPanel {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// Where the viewer listens, shown only when it was exposed to the network deliberately
/// (`--rerun-bind`, `ADAPTUNE_RERUN_BIND`); loopback goes without saying.
fn exposed_note() -> String {
    match crate::record::viewer_bind() {
        Ok(bind) if !bind.is_loopback() => {
            format!("; it listens on {}", crate::record::listen_text(bind))
        }
        _ => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_file_name_has_the_utc_date_and_time() {
        // 2026-12-14 17:16:32 UTC
        let t = std::time::UNIX_EPOCH + Duration::from_secs(1_797_268_592);
        assert_eq!(default_file_name(t), "adaptune-20261214-171632.rrd");
    }
}
