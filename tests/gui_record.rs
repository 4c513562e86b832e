//! The GUI's Record, Stream to Rerun and Open in Rerun controls, driven like a user would
//! (egui_kittest, no display) against a real backend in stepped pacing: a recording is a
//! valid `.rrd` while it runs and finalized when switched off, on e-stop it goes on, on
//! window close it is finalized; an unwritable path, a missing viewer and a missing `rerun`
//! are shown as messages, never a crash or a hang.

#![allow(clippy::unwrap_used)]

mod gui_support;
#[path = "record_support/mod.rs"]
mod record_support;

use adaptune::backend::Command;
use adaptune::gui::AdaptuneApp;
use adaptune::gui::record_panel::{FILE_FIELD, OPEN_LABEL, RECORD_LABEL, STREAM_LABEL, URL_FIELD};
use adaptune::gui::run_panel::ESTOP_LABEL;
use eframe::egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, harness};
use record_support::viewer::StandInViewer;
use record_support::{has_footer, read_rrd, temp_dir};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn set_text(h: &mut Harness<'static, AdaptuneApp>, name: &str, text: &str) {
    h.get_by_role_and_label(Role::TextInput, name)
        .set_text_value_accesskit(text);
    h.run_steps(2);
}

fn click_toggle(h: &mut Harness<'static, AdaptuneApp>, label: &str) {
    h.get_by_role_and_label(Role::CheckBox, label).click();
    h.run_steps(2);
}

/// Runs `n` periods and lets the GUI take in what they produced.
fn step(h: &mut Harness<'static, AdaptuneApp>, n: u64) {
    h.state_mut().session.step_backend(n).expect("steps");
    h.run_steps(1);
}

/// Steps the window until `done` holds (a generous wait: at most [`SYNC`]).
fn wait_until(
    h: &mut Harness<'static, AdaptuneApp>,
    what: &str,
    done: impl Fn(&AdaptuneApp) -> bool,
) {
    let deadline = Instant::now() + SYNC;
    while !done(h.state()) {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(20));
        h.run_steps(1);
    }
}

fn shows(h: &Harness<'static, AdaptuneApp>, text: &str) -> bool {
    h.query_all_by_label_contains(text).next().is_some()
}

fn rrd_in(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}

#[test]
fn record_on_writes_a_decodable_file_and_off_finalizes_it() {
    let dir = temp_dir("gui-record");
    let path = rrd_in(&dir, "session.rrd");
    let mut h = harness(gui_support::app(false));
    set_text(&mut h, FILE_FIELD, path.to_str().unwrap());
    click_toggle(&mut h, RECORD_LABEL);
    assert!(
        h.state().record.is_recording(),
        "{:?}",
        h.state().record.message()
    );
    step(&mut h, 1000);
    wait_until(&mut h, "samples in the file", |app| {
        app.record
            .status()
            .is_some_and(|s| s.samples_written >= 1000 && s.file_bytes > 0)
    });
    assert!(shows(&h, "samples"), "the live status line is shown");
    assert!(shows(&h, &format!("recording {}", path.display())));

    // While it runs the file decodes (up to where it is being written).
    let partial = read_rrd(&path);
    assert!(
        partial.temporal.contains_key("/joint/q"),
        "{:?} {:?}",
        partial.temporal.keys(),
        partial.decode_error
    );

    // Stop/Start keeps the same file.
    h.state_mut().session.command(Command::Stop, "stop");
    h.state_mut().session.command(Command::Start, "start");
    step(&mut h, 500);
    assert!(h.state().record.is_recording());

    click_toggle(&mut h, RECORD_LABEL);
    assert!(!h.state().record.is_recording());
    let message = h.state().record.message().unwrap().to_string();
    assert!(
        message.starts_with(&format!("saved {} (", path.display())),
        "{message}"
    );
    assert!(message.ends_with(" MB)"), "{message}");
    assert!(shows(&h, "saved "), "the saved line is shown");
    assert!(has_footer(&path), "finalized");
    let rec = read_rrd(&path);
    assert!(rec.complete, "{:?}", rec.decode_error);
    let rows = rec.series("/joint/shoulder/q").t_ns.len();
    assert!(rows >= 1500, "both runs in one file: {rows} rows");
    assert!(message.contains(&format!("({rows} samples,")), "{message}");
    assert_eq!(h.state().record.last_saved(), Some(&path));
}

#[test]
fn an_unwritable_path_shows_the_error_and_the_toggle_goes_back_off() {
    let mut h = harness(gui_support::app(false));
    let path = "/proc/forbidden/x.rrd";
    set_text(&mut h, FILE_FIELD, path);
    click_toggle(&mut h, RECORD_LABEL);
    let record = &h.state().record;
    assert!(!record.is_recording());
    let message = record.message().unwrap().to_string();
    assert!(message.contains(path), "{message}");
    assert!(shows(&h, path), "the error is on screen");
    // The window goes on: the run steps and Record can be tried again.
    step(&mut h, 100);
    let dir = temp_dir("gui-record-retry");
    let good = rrd_in(&dir, "retry.rrd");
    set_text(&mut h, FILE_FIELD, good.to_str().unwrap());
    click_toggle(&mut h, RECORD_LABEL);
    assert!(
        h.state().record.is_recording(),
        "{:?}",
        h.state().record.message()
    );
    click_toggle(&mut h, RECORD_LABEL);
    assert!(has_footer(&good));
}

#[test]
fn open_in_rerun_without_the_viewer_shows_the_install_hint() {
    let mut h = harness(gui_support::app(false));
    h.state_mut().record.find_viewer = || None;
    h.get_by_label(OPEN_LABEL).click();
    h.run_steps(2);
    let message = h.state().record.message().unwrap().to_string();
    assert!(
        message.contains("pip install rerun-sdk==0.36.3"),
        "{message}"
    );
    assert!(shows(&h, "pip install rerun-sdk==0.36.3"));
}

#[test]
fn open_in_rerun_opens_the_saved_file_with_the_viewer_it_finds() {
    let dir = temp_dir("gui-record-open");
    let path = rrd_in(&dir, "open.rrd");
    let mut h = harness(gui_support::app(false));
    // A stand-in for `rerun` that accepts any argument and exits.
    h.state_mut().record.find_viewer = || Some(PathBuf::from("/bin/true"));
    set_text(&mut h, FILE_FIELD, path.to_str().unwrap());
    click_toggle(&mut h, RECORD_LABEL);
    step(&mut h, 200);
    click_toggle(&mut h, RECORD_LABEL);
    h.get_by_label(OPEN_LABEL).click();
    h.run_steps(2);
    let message = h.state().record.message().unwrap().to_string();
    assert_eq!(message, format!("opened {} in Rerun", path.display()));
}

#[test]
fn streaming_without_a_viewer_says_so_at_once() {
    // Port 9 (discard) has no viewer on a test machine.
    let url = "rerun+http://127.0.0.1:9/proxy";
    let mut h = harness(gui_support::app(false));
    set_text(&mut h, URL_FIELD, url);
    // At once: the frames of the click itself show it, with no waiting in between (the
    // connection is refused; the probe has nothing to wait for).
    click_toggle(&mut h, STREAM_LABEL);
    assert!(h.state().record.is_streaming());
    assert!(
        shows(&h, &format!("no Rerun viewer at {url}")),
        "{:?}",
        h.state().record.status()
    );
    // Recording while streaming: the stream moves into the recording, the file is written.
    let dir = temp_dir("gui-record-stream");
    let path = rrd_in(&dir, "stream.rrd");
    set_text(&mut h, FILE_FIELD, path.to_str().unwrap());
    click_toggle(&mut h, RECORD_LABEL);
    step(&mut h, 300);
    assert!(h.state().record.is_recording());
    assert!(shows(&h, &format!("no Rerun viewer at {url}")));
    click_toggle(&mut h, RECORD_LABEL);
    assert!(has_footer(&path));
    assert!(h.state().record.is_streaming(), "the stream goes on alone");
    click_toggle(&mut h, STREAM_LABEL);
    assert!(
        !h.state().record.is_streaming(),
        "off in the frame of the click"
    );
    assert!(
        h.state().record.status().is_none(),
        "no recorder left running"
    );
}

#[test]
fn an_estop_keeps_recording_and_closing_the_window_finalizes_the_file() {
    let dir = temp_dir("gui-record-close");
    let path = rrd_in(&dir, "close.rrd");
    let mut h = harness(gui_support::app(false));
    set_text(&mut h, FILE_FIELD, path.to_str().unwrap());
    click_toggle(&mut h, RECORD_LABEL);
    step(&mut h, 300);
    h.get_by_label(ESTOP_LABEL).click();
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(2);
    assert!(h.state().session.fault.is_some(), "faulted");
    assert!(h.state().record.is_recording(), "the file stays open");
    // Closing the window drops the app.
    drop(h);
    assert!(has_footer(&path), "finalized on close");
    let rec = read_rrd(&path);
    assert!(rec.complete, "{:?}", rec.decode_error);
    assert!(
        rec.events()
            .iter()
            .any(|(_, e)| e.contains("FAULT") || e.contains("fault")),
        "{:?}",
        rec.events()
    );
}

#[test]
fn a_scenario_change_updates_the_recordings_session_but_a_gain_change_does_not() {
    let dir = temp_dir("gui-record-session");
    let path = rrd_in(&dir, "session.rrd");
    let mut h = harness(gui_support::app(false));
    set_text(&mut h, FILE_FIELD, path.to_str().unwrap());
    click_toggle(&mut h, RECORD_LABEL);
    step(&mut h, 200);
    h.state_mut().session.request_gains(vec![(
        adaptune::control::GainId::from(adaptune::control::Gain::Kr2),
        8.0,
    )]);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(2);
    step(&mut h, 200);
    let mut scenario = h.state().session.scenario.clone();
    scenario.rate_hz = 500.0;
    h.state_mut()
        .session
        .request_scenario(scenario)
        .expect("a valid scenario");
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(2);
    assert_eq!(h.state().session.scenario.rate_hz, 500.0);
    h.state_mut().session.command(Command::Start, "start");
    step(&mut h, 200);
    click_toggle(&mut h, RECORD_LABEL);
    let rec = read_rrd(&path);
    assert!(rec.complete, "{:?}", rec.decode_error);
    let sessions: Vec<String> = rec
        .events()
        .into_iter()
        .map(|(_, e)| e)
        .filter(|e| e.starts_with("session: "))
        .collect();
    assert_eq!(sessions.len(), 1, "{sessions:?}");
    assert!(sessions[0].ends_with("at 500 Hz)"), "{sessions:?}");
}

#[test]
fn open_in_rerun_without_a_saved_file_starts_a_listening_viewer_and_streams_to_it() {
    // A stand-in viewer on a free port that takes the SDK's gRPC stream and decodes it.
    let viewer = StandInViewer::start();
    let url = viewer.url();
    let mut h = harness(gui_support::app(false));
    h.state_mut().record.find_viewer = || Some(PathBuf::from("/bin/true"));
    set_text(&mut h, URL_FIELD, &url);
    h.get_by_label(OPEN_LABEL).click();
    h.run_steps(2);
    assert_eq!(
        h.state().record.message(),
        Some("started Rerun; waiting for it to listen")
    );
    wait_until(&mut h, "the stream to start", |app| {
        app.record.is_streaming()
    });
    let live = h
        .state()
        .record
        .status()
        .and_then(|s| s.live)
        .expect("live");
    assert_eq!(live.url, url);
    assert!(
        !matches!(live.state, adaptune::record::LiveState::NoViewer { .. }),
        "{live:?}"
    );
    // Rerun messages arrive at the viewer: the session's store, then the samples.
    step(&mut h, 300);
    let rec = viewer.wait_for(SYNC, "300 samples of the shoulder angle", |rec| {
        rec.temporal
            .get("/joint/q")
            .is_some_and(|q| q.t_ns.len() >= 300)
    });
    assert_eq!(rec.recording_stores.len(), 1, "{:?}", rec.recording_stores);
    let t = &rec.series("/joint/shoulder/q").t_ns;
    assert!(
        t.windows(2).all(|w| w[1] - w[0] == 1_000_000),
        "one period apart: {:?}",
        &t[..t.len().min(10)]
    );
    let live = h
        .state()
        .record
        .status()
        .and_then(|s| s.live)
        .expect("live");
    assert!(
        matches!(live.state, adaptune::record::LiveState::Connected),
        "{live:?}"
    );
    assert!(
        rec.blueprint_messages > 0,
        "the blueprint reached the viewer"
    );
}

#[test]
fn a_recording_has_the_moving_means_of_the_chattering_series_at_the_plots_window() {
    let dir = temp_dir("gui-record-means");
    let path = rrd_in(&dir, "means.rrd");
    let mut h = harness(gui_support::app(false));
    h.state_mut().plots.mean_window_s = 0.05;
    h.run_steps(1);
    set_text(&mut h, FILE_FIELD, path.to_str().unwrap());
    click_toggle(&mut h, RECORD_LABEL);
    assert!(
        h.state().record.is_recording(),
        "{:?}",
        h.state().record.message()
    );
    step(&mut h, 2000);
    click_toggle(&mut h, RECORD_LABEL);
    let rec = read_rrd(&path);
    assert!(rec.complete, "{:?}", rec.decode_error);
    // One multi-series entity per quantity, a mean per joint (or link) in each row.
    for p in [
        "/joint/error/mean",
        "/joint/tau/mean",
        "/estimate/m_hat/mean",
        "/adapt/R/mean",
        "/adapt/WthetaN/mean",
    ] {
        let s = rec.temporal.get(p);
        assert!(
            s.is_some_and(|s| s.scalars.iter().all(|row| row.len() == 2)),
            "{p}: {:?}",
            rec.temporal.keys()
        );
        // Each mean series has its static names and colours.
        assert!(rec.statics.contains_key(p), "{p}: {:?}", rec.statics.keys());
    }
    // Each mean is the centred average of the recorded samples around it.
    let tau = rec.series("/joint/shoulder/tau");
    let mean = rec.series("/joint/shoulder/tau/mean");
    assert!(mean.t_ns.len() >= 20, "{} rows", mean.t_ns.len());
    for (t, m) in mean.t_ns.iter().zip(&mean.scalars).skip(2).step_by(7) {
        let half = 25_000_000; // 25 ms
        let around: Vec<f64> = tau
            .t_ns
            .iter()
            .zip(&tau.scalars)
            .filter(|(tt, _)| (**tt - t).abs() <= half)
            .map(|(_, v)| v[0])
            .collect();
        let expected = around.iter().sum::<f64>() / around.len() as f64;
        assert!(
            (m[0] - expected).abs() < 1e-6 * (1.0 + expected.abs()),
            "{} vs {expected}",
            m[0]
        );
    }
}
