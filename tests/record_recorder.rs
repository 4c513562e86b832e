//! Issue 5 through the library: a recorder attached to a stepped backend. Provenance of a
//! gain change, every way a run can end (stop, fault, e-stop, dropped handle, backend
//! shutdown), batching through the memory sink, durability of an open file, write errors.

#![allow(clippy::unwrap_used)]

mod common;
mod record_support;

use adaptune::backend::{BackendHandle, Command, Event, ManualClock};
use adaptune::control::{Gain, GainId};
use adaptune::plant::{Plant, SimPlant};
use adaptune::record::{
    LiveState, MemoryCapture, RecordError, RecordOptions, RecorderHandle, RecorderState,
    SessionInfo,
};
use common::*;
use record_support::*;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn session(s: &adaptune::scenario::Scenario<2>) -> SessionInfo {
    SessionInfo::from_scenario(s, &SimPlant::from_scenario(s).describe())
}

fn attach(backend: &BackendHandle<2>, options: RecordOptions) -> RecorderHandle {
    let s = scenario_1khz();
    RecorderHandle::attach(backend, s.arm.geometry, session(&s), options).expect("attach")
}

/// Waits for the recorder to finalize by itself (it does at the end of a run).
fn finished(recorder: &mut RecorderHandle) -> adaptune::record::RecordSummary {
    recorder
        .wait_within(Duration::from_secs(10))
        .expect("the recorder finalizes by itself at the end of the run")
        .expect("a good recording")
}

fn assert_complete(path: &Path) -> Recording {
    let rec = read_rrd(path);
    assert!(
        rec.complete,
        "{} decodes to the end: {:?}",
        path.display(),
        rec.decode_error
    );
    assert!(has_footer(path), "{} has its footer", path.display());
    rec
}

#[test]
fn a_gain_change_is_logged_at_the_sample_where_it_took_effect() {
    let s = scenario_1khz();
    let dir = temp_dir("provenance");
    let path = dir.join("gains.rrd");
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    let mut recorder = attach(&backend, RecordOptions::to_file(&path));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(500)).unwrap();
    backend
        .send(Command::SetGains(vec![
            (GainId::from(Gain::Kr2), 8.0),
            (GainId::new(Gain::Gamma, 0), 20.0),
        ]))
        .unwrap();
    backend.send(Command::Step(300)).unwrap();
    backend.send(Command::Stop).unwrap();
    let events = sync(&backend, 1);
    let k = events
        .iter()
        .find_map(|e| match e {
            Event::GainsApplied { k, .. } => Some(*k),
            _ => None,
        })
        .expect("applied");
    assert_eq!(k, 500);
    let summary = finished(&mut recorder);
    assert_eq!(summary.samples_written, 800);
    assert_eq!(drain(&rx).len(), 800);

    let rec = assert_complete(&path);
    let events = rec.events();
    let change = events
        .iter()
        .find(|(_, text)| text.contains("Kr2 5 → 8"))
        .unwrap_or_else(|| panic!("a text entry for the change in {events:?}"));
    assert!(
        change.1.contains("γ1 15 → 20"),
        "both changes in one entry: {}",
        change.1
    );
    assert!(
        (change.0 - 0.5).abs() < 1e-9,
        "at sample 500 = 0.5 s, not {}",
        change.0
    );

    let kr2 = rec.series("/gains/kr2");
    let steps: Vec<(f64, f64)> = kr2
        .t_ns
        .iter()
        .zip(&kr2.scalars)
        .map(|(t, v)| (*t as f64 * 1e-9, v[0]))
        .collect();
    assert_eq!(steps.len(), 3, "start, change, end: {steps:?}");
    assert_eq!(steps[0], (0.0, 5.0));
    assert!(
        (steps[1].0 - 0.5).abs() < 1e-9 && steps[1].1 == 8.0,
        "{steps:?}"
    );
    assert!(
        (steps[2].0 - 0.799).abs() < 1e-9 && steps[2].1 == 8.0,
        "{steps:?}"
    );
    // An unchanged gain has its start and end values only.
    assert_eq!(rec.values("/gains/kr1"), vec![10.0, 10.0]);
    // The torque changes from the reported sample on: the change lines up with the data.
    assert_eq!(rec.values("/joint/shoulder/tau").len(), 800);
}

#[test]
fn a_stopped_run_leaves_a_finalized_file_with_every_sample() {
    let s = scenario_1khz();
    let path = temp_dir("stopped").join("stop.rrd");
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    let mut recorder = attach(&backend, RecordOptions::to_file(&path));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(1234)).unwrap();
    backend.send(Command::Stop).unwrap();
    sync(&backend, 1);
    let summary = finished(&mut recorder);
    assert_eq!(summary.samples_written, 1234);
    assert_eq!(recorder.status().state, RecorderState::Finished);
    let rec = assert_complete(&path);
    let sent = drain(&rx);
    let q = rec.values("/joint/elbow/q");
    let want: Vec<f64> = sent.iter().map(|s| s.q_rad[1]).collect();
    assert_eq!(q, want, "every sample, in order");
    assert!(
        rec.events()
            .iter()
            .any(|(_, t)| t.contains("Running → Stopped"))
    );
}

#[test]
fn a_faulted_run_and_an_estop_each_leave_a_finalized_file_up_to_the_fault() {
    let s = scenario_1khz();
    // A plant that reads NaN from its 301st read on: the loop faults at sample 300.
    let path = temp_dir("fault").join("fault.rrd");
    let probe = ProbePlant::new(&s).failing(300, Failure::NanRead);
    let (backend, _rx) = stepped(&s, probe);
    let mut recorder = attach(&backend, RecordOptions::to_file(&path));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(1000)).unwrap();
    sync(&backend, 1);
    let summary = finished(&mut recorder);
    assert_eq!(summary.samples_written, 300);
    let rec = assert_complete(&path);
    assert_eq!(rec.values("/adapt/cond_w").len(), 300);
    let fault = rec
        .events()
        .into_iter()
        .find(|(_, t)| t.starts_with("FAULT at sample 300"))
        .expect("the fault is in the log");
    assert!((fault.0 - 0.3).abs() < 1e-9, "at 0.3 s, not {}", fault.0);

    let path = temp_dir("estop").join("estop.rrd");
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let mut recorder = attach(&backend, RecordOptions::to_file(&path));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(250)).unwrap();
    backend.send(Command::EStop).unwrap();
    sync(&backend, 1);
    assert_eq!(finished(&mut recorder).samples_written, 250);
    let rec = assert_complete(&path);
    assert!(
        rec.events()
            .iter()
            .any(|(_, t)| t.contains("e-stop pressed"))
    );
}

#[test]
fn a_dropped_handle_and_a_backend_shutdown_each_finalize_the_file() {
    let s = scenario_1khz();
    let path = temp_dir("dropped").join("dropped.rrd");
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let recorder = attach(&backend, RecordOptions::to_file(&path));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(700)).unwrap();
    sync(&backend, 1);
    drop(recorder);
    let rec = assert_complete(&path);
    assert_eq!(rec.values("/joint/shoulder/q").len(), 700);

    let path = temp_dir("shutdown").join("shutdown.rrd");
    let (mut backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let mut recorder = attach(&backend, RecordOptions::to_file(&path));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(420)).unwrap();
    backend.shutdown().unwrap();
    assert_eq!(finished(&mut recorder).samples_written, 420);
    let rec = assert_complete(&path);
    assert_eq!(rec.values("/estimate/m_hat/forearm").len(), 420);
}

#[test]
fn batches_through_the_memory_sink_lose_nothing_and_keep_the_order() {
    let s = scenario_1khz();
    let memory = MemoryCapture::new();
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    let options = RecordOptions {
        max_batch_samples: 1000,
        ..RecordOptions::default().with_memory(memory.clone())
    };
    let mut recorder = attach(&backend, options);
    backend.send(Command::Start).unwrap();
    for _ in 0..10 {
        backend.send(Command::Step(1000)).unwrap();
    }
    backend.send(Command::Step(37)).unwrap();
    backend.send(Command::Stop).unwrap();
    sync(&backend, 1);
    let summary = finished(&mut recorder);
    let sent = drain(&rx);
    assert_eq!(sent.len(), 10_037);
    assert_eq!(summary.samples_written, 10_037);
    let rec = read_messages(memory.take());
    let m_hat = rec.series("/estimate/m_hat/upper_arm");
    assert!(
        m_hat.chunks >= 11,
        "batched in at least 11 chunks: {:?}",
        m_hat.chunk_rows
    );
    assert!(
        m_hat.chunk_rows.iter().all(|&n| n <= 1000),
        "no batch over the limit: {:?}",
        m_hat.chunk_rows
    );
    let want: Vec<f64> = sent.iter().map(|s| s.theta_hat_kg[0]).collect();
    assert_eq!(
        rec.values("/estimate/m_hat/upper_arm"),
        want,
        "all, in order"
    );
    assert!(
        m_hat.t_ns.windows(2).all(|w| w[0] < w[1]),
        "t strictly increasing"
    );
    let want_k: Vec<i64> = sent.iter().map(|s| s.k as i64 * 1_000_000).collect();
    assert_eq!(m_hat.t_ns, want_k, "t is k·dt");
}

/// How long a test waits for the recorder thread to do what it normally does in ms.
const PATIENCE: Duration = Duration::from_secs(30);

/// Polls the recorder's status until `done` holds; fails after [`PATIENCE`].
fn wait_status(
    recorder: &RecorderHandle,
    what: &str,
    done: impl Fn(&adaptune::record::RecorderStatus) -> bool,
) -> adaptune::record::RecorderStatus {
    let deadline = Instant::now() + PATIENCE;
    loop {
        let status = recorder.status();
        if done(&status) {
            return status;
        }
        assert!(
            Instant::now() < deadline,
            "waited {PATIENCE:?} for {what}; status {status:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Once the recorder has acted on its (manual) clock as it reads now, it has sent
/// exactly `written` samples.
fn assert_sent(recorder: &RecorderHandle, written: u64, when: &str) {
    assert!(recorder.sync_within(PATIENCE), "the recorder answers");
    assert_eq!(
        recorder.status().samples_written,
        written,
        "samples sent {when}"
    );
}

/// Steps `n` samples and waits until the recorder has taken them in.
fn step_and_receive(backend: &BackendHandle<2>, recorder: &RecorderHandle, n: u64, id: u64) {
    let before = recorder.status().samples_received;
    backend.send(Command::Step(n)).unwrap();
    sync(backend, id);
    wait_status(recorder, "the stepped samples to arrive", |s| {
        s.samples_received == before + n
    });
    // The thread has also set its batch timer from them (on the clock as it stands).
    assert!(recorder.sync_within(PATIENCE), "the recorder answers");
}

/// Runs five rounds of 100 samples, each sent once `interval` is up on the recorder's
/// (manual) clock and not before; returns the rows per chunk of q.
fn batches_on_a_manual_clock(options: RecordOptions, interval: Duration) -> Vec<usize> {
    let s = scenario_1khz();
    let clock = Arc::new(ManualClock::default());
    let memory = MemoryCapture::new();
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let mut recorder = attach(
        &backend,
        options
            .with_memory(memory.clone())
            .with_clock(clock.clone()),
    );
    backend.send(Command::Start).unwrap();
    let just_short = interval - Duration::from_millis(1);
    for round in 0..5u64 {
        step_and_receive(&backend, &recorder, 100, round + 1);
        clock.advance(just_short);
        assert_sent(
            &recorder,
            100 * round,
            &format!("{just_short:?} after round {round}'s samples arrived"),
        );
        clock.advance(Duration::from_millis(1));
        assert_sent(&recorder, 100 * (round + 1), "once the interval is up");
    }
    backend.send(Command::Stop).unwrap();
    finished(&mut recorder);
    let rec = read_messages(memory.take());
    let q = rec.series("/joint/shoulder/q");
    let period = rec.series("/loop/period_us");
    assert!(
        period.scalars.iter().all(|r| r.len() == 3),
        "p50, p99, max per row"
    );
    q.chunk_rows.clone()
}

#[test]
fn samples_leave_in_batches_on_the_interval() {
    // The live interval (40 ms), here as the file interval; the flush (which sends the
    // batch too) kept out of the way.
    let live = batches_on_a_manual_clock(
        RecordOptions {
            file_batch_interval: Duration::from_millis(40),
            file_flush_interval: Duration::from_secs(3600),
            ..RecordOptions::default()
        },
        Duration::from_millis(40),
    );
    assert_eq!(live, vec![100; 5], "one chunk per 40 ms batch");
    // Without a viewer, a batch every 250 ms: the default file interval. The flush (150 ms
    // by default, so that a killed run loses little) also sends the batch; here it is kept
    // out of the way so the batch interval itself is what the test sees.
    let file = batches_on_a_manual_clock(
        RecordOptions {
            file_flush_interval: Duration::from_secs(3600),
            ..RecordOptions::default()
        },
        Duration::from_millis(250),
    );
    assert_eq!(file, vec![100; 5], "one chunk per 250 ms batch");
}

#[test]
fn an_epoch_after_a_reset_continues_the_timeline_instead_of_overwriting_it() {
    let s = scenario_1khz();
    let memory = MemoryCapture::new();
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let mut recorder = attach(
        &backend,
        RecordOptions::default().with_memory(memory.clone()),
    );
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(200)).unwrap();
    backend.send(Command::Reset).unwrap();
    backend.send(Command::Step(100)).unwrap();
    backend.send(Command::Stop).unwrap();
    sync(&backend, 1);
    finished(&mut recorder);
    let rec = read_messages(memory.take());
    let t = &rec.series("/joint/shoulder/q").t_ns;
    assert_eq!(t.len(), 300);
    assert!(
        t.windows(2).all(|w| w[1] - w[0] == 1_000_000),
        "one period apart throughout"
    );
    let reset = rec
        .events()
        .into_iter()
        .find(|(_, x)| x.starts_with("reset"))
        .expect("the reset is logged");
    assert!(
        (reset.0 - 0.2).abs() < 1e-9,
        "where the new epoch starts: {}",
        reset.0
    );
    // The gains are restated at the new epoch's start.
    assert_eq!(
        rec.series("/gains/kr2").t_ns,
        vec![0, 200_000_000, 299_000_000]
    );
}

#[test]
fn an_open_recording_is_on_disk_within_half_a_second_and_synced_at_a_stop() {
    let s = scenario_1khz();
    let path = temp_dir("durable").join("open.rrd");
    let clock = Arc::new(ManualClock::default());
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let options = RecordOptions {
        finalize_on_run_end: false,
        ..RecordOptions::to_file(&path).with_clock(clock.clone())
    };
    let mut recorder = attach(&backend, options);
    backend.send(Command::Start).unwrap();
    step_and_receive(&backend, &recorder, 200, 1);
    // What a killed process would leave: the file as it is, read while still open.
    let rows_on_disk = || {
        read_rrd(&path)
            .temporal
            .get("/joint/q")
            .map_or(0, |s| s.t_ns.len())
    };
    // The bound is a 250 ms batch plus a 250 ms flush. Half a second later on the
    // recorder's clock every sample is in the file. 200 samples are far less than the
    // file's 256 KiB buffer: without the periodic flush they would sit there until the end.
    clock.advance(Duration::from_millis(500));
    let deadline = Instant::now() + PATIENCE;
    while rows_on_disk() < 200 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(
        rows_on_disk(),
        200,
        "every sample in the file 0.5 s after it arrived (on the recorder's clock)"
    );
    // A stop syncs the file without finalizing it; the recording goes on.
    backend.send(Command::Stop).unwrap();
    sync(&backend, 2);
    assert!(
        recorder.is_recording(),
        "a stop does not end this recording"
    );
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(100)).unwrap();
    sync(&backend, 3);
    let summary = recorder.stop().unwrap();
    assert_eq!(summary.samples_written, 300);
    let rec = assert_complete(&path);
    assert_eq!(rec.values("/joint/shoulder/q").len(), 300);
}

#[test]
fn a_full_disk_at_the_start_is_a_write_error_naming_the_file() {
    assert!(
        Path::new("/dev/full").exists(),
        "this test needs /dev/full (Linux)"
    );
    let s = scenario_1khz();
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    let err = RecorderHandle::attach(
        &backend,
        s.arm.geometry,
        session(&s),
        RecordOptions::to_file("/dev/full"),
    )
    .err()
    .expect("refused");
    match &err {
        RecordError::Write { path, reason } => {
            assert_eq!(path, Path::new("/dev/full"));
            assert!(reason.contains("No space left on device"), "{reason}");
        }
        other => panic!("expected a write error, got {other:?}"),
    }
    assert!(err.to_string().contains("/dev/full"), "{err}");
    // The backend is untouched: it runs as before.
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(100)).unwrap();
    sync(&backend, 1);
    assert_eq!(drain(&rx).len(), 100);
}

#[test]
fn an_unwritable_path_is_refused_at_start_with_the_path_in_the_message() {
    let s = scenario_1khz();
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let err = RecorderHandle::attach(
        &backend,
        s.arm.geometry,
        session(&s),
        RecordOptions::to_file("/nonexistent-dir/x.rrd"),
    )
    .err()
    .expect("refused");
    let text = err.to_string();
    assert!(
        text.starts_with("cannot create the Rerun recording /nonexistent-dir/x.rrd:"),
        "{text}"
    );
}

#[test]
fn a_viewer_that_accepts_but_never_answers_does_not_hang_the_recording() {
    // A TCP listener that accepts and then says nothing: the worst kind of "viewer".
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("rerun+http://{}/proxy", listener.local_addr().unwrap());
    let s = scenario_1khz();
    let path = temp_dir("mute-viewer").join("mute.rrd");
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let mut recorder = attach(&backend, RecordOptions::to_file(&path).with_live(&url));
    backend.send(Command::Start).unwrap();
    for _ in 0..20 {
        backend.send(Command::Step(500)).unwrap();
    }
    backend.send(Command::Stop).unwrap();
    sync(&backend, 1);
    let summary = recorder
        .wait_within(Duration::from_secs(20))
        .expect("finalizes despite the viewer")
        .unwrap();
    assert_eq!(summary.samples_written, 10_000);
    assert_eq!(read_rrd(&path).values("/joint/elbow/q").len(), 10_000);
    drop(listener);
}

#[test]
fn streaming_can_be_switched_on_later_and_reports_a_missing_viewer_at_once() {
    let port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let s = scenario_1khz();
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let memory = MemoryCapture::new();
    let mut recorder = attach(&backend, RecordOptions::default().with_memory(memory));
    // At once: the call itself returns the verdict (the probe is refused, not waited out).
    let live = recorder.set_live(Some(&url)).unwrap().expect("a status");
    match live.state {
        LiveState::NoViewer { message } => {
            assert!(
                message.starts_with(&format!("no Rerun viewer at {url}")),
                "{message}"
            )
        }
        other => panic!("expected NoViewer, got {other:?}"),
    }
    assert!(matches!(
        recorder.set_live(Some("http://not a url")),
        Err(RecordError::InvalidUrl { .. })
    ));
    recorder.stop().unwrap();
}

#[test]
fn looping_runs_lie_end_to_end_on_the_timeline() {
    // EndAction::Loop restarts k within one telemetry block; the recorder splits the
    // epochs by the sample index, not by the block's epoch label.
    let mut s = scenario_1khz();
    // 105 samples an epoch: an epoch ends mid-block (blocks are 10 samples).
    s.duration_s = 0.105;
    let config = adaptune::backend::BackendConfig::new(s.clone())
        .with_pacing(adaptune::backend::Pacing::Stepped)
        .with_end_action(adaptune::backend::EndAction::Loop);
    let backend = adaptune::backend::Backend::spawn(config, SimPlant::from_scenario(&s)).unwrap();
    let memory = MemoryCapture::new();
    let mut recorder = RecorderHandle::attach(
        &backend,
        s.arm.geometry,
        session(&s),
        RecordOptions::default().with_memory(memory.clone()),
    )
    .unwrap();
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(255)).unwrap();
    backend.send(Command::Stop).unwrap();
    sync(&backend, 1);
    assert_eq!(finished(&mut recorder).samples_written, 255);
    let rec = read_messages(memory.take());
    let t = &rec.series("/joint/shoulder/q").t_ns;
    let want: Vec<i64> = (0..255).map(|k| k * 1_000_000).collect();
    assert_eq!(t, &want, "three epochs, one period apart throughout");
    let resets: Vec<f64> = rec
        .events()
        .into_iter()
        .filter(|(_, x)| x.starts_with("reset"))
        .map(|(t, _)| t)
        .collect();
    assert_eq!(resets.len(), 2, "{resets:?}");
    assert!(
        (resets[0] - 0.105).abs() < 1e-9 && (resets[1] - 0.21).abs() < 1e-9,
        "{resets:?}"
    );
}
