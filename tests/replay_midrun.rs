//! A recording started mid-run (the GUI's Record pressed minutes into a run) carries the
//! controller state at its first sample, so its replay with its own gains is exact for
//! every law, and the reader no longer calls its estimator state unknown.

use adaptune::backend::{Command, EndAction, Pacing};
use adaptune::config::load_scenario;
use adaptune::control::{Algorithm, Gain};
use adaptune::gui::Session;
use adaptune::record::{RecordOptions, RecorderHandle, SessionInfo};
use adaptune::recorded::{CsvScenario, Recorded, read_session};
use adaptune::replay::{ReplayOptions, replay};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("replay-midrun-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The largest |Θ̂ replayed − recorded| over every sample (kg).
fn replay_error(rec: &Recorded<2>) -> f64 {
    let replayed = replay(rec, &ReplayOptions::default()).expect("replays");
    assert_eq!(replayed.samples.len(), rec.samples.len());
    rec.samples
        .iter()
        .zip(&replayed.samples)
        .map(|(a, b)| (a.theta_hat_kg - b.theta_hat_kg).amax())
        .fold(0.0, f64::max)
}

/// Runs `algorithm` for 1.7 s (with an ω1 change at 1.5 s), then records 2 s as the
/// window does, and reads the file back.
fn record_from_mid_run(name: &str, algorithm: Algorithm) -> Recorded<2> {
    let path = dir(name).join("late.rrd");
    let mut s = load_scenario("table4").expect("table4");
    s.rate_hz = 1000.0;
    s.duration_s = 3600.0;
    s.algorithm = algorithm;
    let mut session =
        Session::spawn(s.clone(), Pacing::Stepped, EndAction::Continue, None).expect("spawn");
    session.command(Command::Start, "start");
    session.step_backend(1500).expect("steps");
    session.request_gains(vec![(Gain::Omega1.into(), 20.0)]);
    session.step_backend(200).expect("steps");
    session.sync(Duration::from_secs(10)).expect("sync");
    let mut options = RecordOptions::to_file(&path);
    options.finalize_on_run_end = false;
    let info = SessionInfo::from_scenario(&session.scenario, "simulated arm");
    let mut recorder =
        RecorderHandle::attach(session.backend(), s.arm.geometry, info, options).expect("rec");
    session.step_backend(2000).expect("steps");
    session.command(Command::Stop, "stop");
    session.sync(Duration::from_secs(10)).expect("sync");
    let summary = recorder.stop().expect("finalized");
    session.shutdown().expect("a clean shutdown");
    assert_eq!(summary.samples_written, 2000);
    read_session(&path, CsvScenario::Beside).expect("reads")
}

#[test]
fn a_recording_started_mid_run_replays_exactly_for_every_law() {
    for algorithm in Algorithm::ALL {
        let mut rec = record_from_mid_run(&format!("{algorithm:?}"), algorithm);
        assert!(
            rec.samples[0].t_s > 1.6,
            "starts mid-run: {}",
            rec.samples[0].t_s
        );
        assert!(
            !rec.notes.iter().any(|n| n.contains("unknown")),
            "{algorithm:?}: {:?}",
            rec.notes
        );
        assert!(rec.epochs[0].state_at_first.is_some(), "{algorithm:?}");
        let err = replay_error(&rec);
        assert!(err <= 1e-9, "{algorithm:?}: replay off by {err:e} kg");
        // Without the saved state the replay starts from Θ̂(0) and misses: the state is
        // what makes it exact.
        rec.epochs[0].state_at_first = None;
        let without = replay_error(&rec);
        assert!(without > 1e-3, "{algorithm:?}: off by only {without:e} kg");
    }
}
