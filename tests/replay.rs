//! Replay and the session reader: a session recorded by `adaptune run` and one recorded
//! as the GUI records (gain drags, a law change, a reset, a new scenario mid-run) replay
//! to the recorded estimates within 1e-9 at every sample; estimator gains can be replayed
//! with other values, tracking gains are refused; truncated and foreign files get clear
//! answers.

mod cli_support;
use cli_support::adaptune;

use adaptune::backend::{Backend, BackendConfig, Command, EndAction, Pacing};
use adaptune::config::load_scenario;
use adaptune::control::{Algorithm, Gain, GainId};
use adaptune::gui::Session;
use adaptune::plant::{Plant, SimPlant};
use adaptune::record::{CsvWriter, RecordOptions, RecorderHandle, SessionInfo};
use adaptune::recorded::{CsvScenario, Recorded, read_session, scenario_beside};
use adaptune::replay::{ReplayError, ReplayOptions, replay};
use adaptune::run::run_scenario_recorded;
use adaptune::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("replay-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn bench_scenario(seconds: f64) -> Scenario<2> {
    let mut s = load_scenario("table4").expect("table4");
    s.rate_hz = 1000.0;
    s.duration_s = seconds;
    s
}

/// The largest |Θ̂ replayed − recorded| over every sample (kg).
fn replay_error(rec: &Recorded<2>, options: &ReplayOptions) -> f64 {
    let replayed = replay(rec, options).expect("replays");
    assert_eq!(replayed.samples.len(), rec.samples.len());
    rec.samples
        .iter()
        .zip(&replayed.samples)
        .map(|(a, b)| (a.theta_hat_kg - b.theta_hat_kg).amax())
        .fold(0.0, f64::max)
}

/// Records a headless run as `adaptune run --rrd --csv` does: the .rrd, the CSV and the
/// CSV's scenario beside it. Batches of half a second, as a real-time session's.
fn record_run(d: &Path, s: &Scenario<2>) -> (PathBuf, PathBuf) {
    let (rrd, csv) = (d.join("run.rrd"), d.join("run.csv"));
    let file = std::fs::File::create(&csv).expect("csv");
    let mut w = CsvWriter::new(std::io::BufWriter::new(file), s.arm.masses_kg).expect("header");
    let mut options = RecordOptions::to_file(&rrd);
    options.max_batch_samples = 500;
    let (_, recording) =
        run_scenario_recorded(s, Some(options), |x| Ok(w.write(x)?)).expect("runs");
    recording.expect("recorded").expect("finalized");
    w.finish().expect("csv flushed");
    std::fs::write(scenario_beside(&csv), adaptune::config::scenario_to_toml(s)).expect("toml");
    (rrd, csv)
}

#[test]
fn a_headless_run_replays_to_its_recorded_estimates_from_rrd_and_csv() {
    let d = dir("run");
    let s = bench_scenario(10.0);
    let (rrd, csv) = record_run(&d, &s);
    for path in [&rrd, &csv] {
        let rec = read_session(path, CsvScenario::Beside).expect("reads");
        assert_eq!(rec.samples.len(), 10_000, "{}", path.display());
        assert!(
            rec.truncated.is_none() && rec.notes.is_empty(),
            "{:?}",
            rec.notes
        );
        assert!(
            rec.changes.is_empty(),
            "no change during the run: {:?}",
            rec.changes
        );
        let err = replay_error(&rec, &ReplayOptions::default());
        assert!(err <= 1e-9, "{}: off by {err:e} kg", path.display());
    }
    // Other estimator gains change the estimates, and only those.
    let rec = read_session(&rrd, CsvScenario::Beside).expect("reads");
    let omega1 = ReplayOptions {
        overrides: vec![(Gain::Omega1.into(), 4.0)],
        algorithm: None,
    };
    assert!(
        replay_error(&rec, &omega1) > 0.01,
        "ω1 = 4 moves the estimates"
    );
    let gradient = ReplayOptions {
        overrides: vec![],
        algorithm: Some(Algorithm::Gradient),
    };
    assert!(
        replay_error(&rec, &gradient) > 0.01,
        "another law's estimator differs"
    );
}

#[test]
fn tracking_gains_are_refused_with_where_to_try_them() {
    let d = dir("tracking");
    let (rrd, _) = record_run(&d, &bench_scenario(1.0));
    let rec = read_session(&rrd, CsvScenario::Beside).expect("reads");
    for id in [
        GainId::from(Gain::Kr2),
        GainId::new(Gain::Lambda, 1),
        Gain::Kr1.into(),
    ] {
        let err = replay(
            &rec,
            &ReplayOptions {
                overrides: vec![(id, 1.0)],
                algorithm: None,
            },
        )
        .expect_err("refused");
        assert!(matches!(err, ReplayError::TrackingGain { .. }), "{err}");
        let text = err.to_string();
        assert!(
            text.contains("arm's motion") && text.contains("adaptune sweep"),
            "{text}"
        );
    }
}

#[test]
fn a_gui_session_with_changes_mid_run_replays_exactly() {
    // The GUI's session and its way of recording (RecorderHandle::attach on its backend,
    // not finalized at the run's end), with what a user does at the bench: a slider drag
    // (many gain changes), a typed change of two gains at once, a law change, a reset, a
    // new scenario (another rate and Θ̂(0)), and the run going on.
    let d = dir("gui");
    let path = d.join("gui.rrd");
    let s = bench_scenario(3600.0);
    let mut session =
        Session::spawn(s.clone(), Pacing::Stepped, EndAction::Continue, None).expect("spawn");
    let mut options = RecordOptions::to_file(&path);
    options.finalize_on_run_end = false;
    let info = SessionInfo::from_scenario(&s, "simulated arm");
    let mut recorder =
        RecorderHandle::attach(session.backend(), s.arm.geometry, info, options).expect("rec");
    session.command(Command::Start, "start");
    session.step_backend(1500).expect("steps");
    session.gain_drag_active();
    for (i, omega1) in [30.0, 20.0, 12.0, 8.0].into_iter().enumerate() {
        session.request_gains(vec![(Gain::Omega1.into(), omega1)]);
        session.step_backend(40 + i as u64).expect("steps");
    }
    session.gain_drag_ended();
    session.request_gains(vec![
        (GainId::new(Gain::Gamma, 0), 25.0),
        (GainId::from(Gain::Kr2), 7.0),
    ]);
    session.step_backend(1000).expect("steps");
    session.request_algorithm(Algorithm::Ls);
    session.step_backend(800).expect("steps");
    session.command(Command::Reset, "reset");
    session.step_backend(700).expect("steps");
    let mut next = s.clone();
    next.rate_hz = 500.0;
    next.initial.theta_hat_kg = adaptune::model::VecN::<2>::new(1.0, 1.5);
    next.gains.eps_w = 0.5;
    session.request_scenario(next).expect("valid");
    session.step_backend(900).expect("steps");
    session.request_gains(vec![(Gain::KFf.into(), 0.3)]);
    session.step_backend(600).expect("steps");
    session.command(Command::Stop, "stop");
    session.sync(Duration::from_secs(10)).expect("sync");
    let summary = recorder.stop().expect("finalized");
    session.shutdown().expect("a clean shutdown");
    assert_eq!(
        summary.samples_written, 5666,
        "every period stepped was recorded"
    );

    let rec = read_session(&path, CsvScenario::Beside).expect("reads");
    assert_eq!(rec.samples.len() as u64, summary.samples_written);
    assert_eq!(
        rec.epochs.len(),
        3,
        "the start, the reset, the new scenario"
    );
    assert_eq!(rec.epochs[2].scenario.rate_hz, 500.0);
    assert!(rec.truncated.is_none(), "{:?}", rec.truncated);
    let gain_changes = rec
        .changes
        .iter()
        .filter(|(_, c)| matches!(c, adaptune::recorded::Change::Gain { .. }))
        .count();
    assert!(gain_changes >= 7, "{:?}", rec.changes);
    let err = replay_error(&rec, &ReplayOptions::default());
    assert!(err <= 1e-9, "the GUI session replays off by {err:e} kg");
}

#[test]
fn a_truncated_recording_replays_up_to_its_last_whole_sample_and_says_so() {
    let d = dir("truncated");
    let (rrd, csv) = record_run(&d, &bench_scenario(10.0));
    for (whole, cut_name) in [(&rrd, "cut.rrd"), (&csv, "cut.csv")] {
        let bytes = std::fs::read(whole).expect("read");
        let cut = d.join(cut_name);
        std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10 + 7]).expect("write");
        if cut_name.ends_with(".csv") {
            std::fs::copy(scenario_beside(whole), scenario_beside(&cut)).expect("toml");
        }
        let rec = read_session(&cut, CsvScenario::Beside).expect("a crashed session reads");
        let why = rec.truncated.clone().expect("said to be truncated");
        assert!(why.contains("last whole"), "{why}");
        assert!(
            (2000..10_000).contains(&rec.samples.len()),
            "{cut_name}: {} samples",
            rec.samples.len()
        );
        assert!(replay_error(&rec, &ReplayOptions::default()) <= 1e-9);
    }
}

#[test]
fn files_that_are_not_sessions_get_clear_errors() {
    let d = dir("foreign");
    let junk = d.join("junk.rrd");
    std::fs::write(&junk, b"this is not a recording at all").expect("write");
    let err = read_session(&junk, CsvScenario::Beside).expect_err("refused");
    assert!(
        err.to_string().contains("is not a Rerun recording"),
        "{err}"
    );

    // A real Rerun recording that adaptune did not make.
    let other = d.join("other.rrd");
    let rec = rerun::RecordingStreamBuilder::new("someone_else")
        .save(&other)
        .expect("save");
    rec.set_duration_secs("t", 0.5);
    rec.log("points", &rerun::Scalars::single(1.0))
        .expect("log");
    rec.flush_blocking().expect("flush");
    drop(rec);
    let err = read_session(&other, CsvScenario::Beside).expect_err("refused");
    assert!(
        err.to_string().contains("is not an adaptune session"),
        "{err}"
    );

    let csv = d.join("plain.csv");
    std::fs::write(&csv, "a,b\n1,2\n").expect("write");
    let err = read_session(&csv, CsvScenario::Beside).expect_err("refused");
    assert!(err.to_string().contains("not an adaptune session"), "{err}");

    let (_, run_csv) = record_run(&d, &bench_scenario(0.2));
    std::fs::remove_file(scenario_beside(&run_csv)).expect("remove");
    let err = read_session(&run_csv, CsvScenario::Beside).expect_err("no scenario");
    assert!(err.to_string().contains("--scenario"), "{err}");
    let rec = read_session(&run_csv, CsvScenario::BesideOrDefaults).expect("metrics only");
    assert!(!rec.scenario_known);
    assert!(matches!(
        replay(&rec, &ReplayOptions::default()),
        Err(ReplayError::NoScenario { .. })
    ));

    let missing = d.join("missing.rrd");
    let err = read_session(&missing, CsvScenario::Beside).expect_err("missing");
    assert!(err.to_string().contains("missing.rrd"), "{err}");
}

#[test]
fn the_backend_run_is_what_replay_reads_even_when_the_torque_is_clamped() {
    // A stepped backend with low torque limits: the recorded τ is the applied one, and the
    // replay feeds it to the τ filter, so it still matches.
    let d = dir("clamped");
    let path = d.join("clamped.rrd");
    let mut s = bench_scenario(5.0);
    s.limits.tau_max_nm = [14.0, 9.0];
    let plant = SimPlant::from_scenario(&s);
    let info = SessionInfo::from_scenario(&s, &plant.describe());
    let config = BackendConfig::new(s.clone()).with_pacing(Pacing::Stepped);
    let mut backend = Backend::spawn(config, plant).expect("spawn");
    let mut recorder = RecorderHandle::attach(
        &backend,
        s.arm.geometry,
        info,
        RecordOptions::to_file(&path),
    )
    .expect("rec");
    backend.send(Command::Start).expect("start");
    backend.send(Command::Step(5000)).expect("step");
    let summary = recorder
        .wait_within(Duration::from_secs(30))
        .expect("ends with the run")
        .expect("finalized");
    backend.shutdown().expect("shutdown");
    assert_eq!(summary.samples_written, 5000);
    let rec = read_session(&path, CsvScenario::Beside).expect("reads");
    let clamped = rec
        .samples
        .iter()
        .filter(|x| x.tau_nm[0].abs() >= 14.0)
        .count();
    assert!(clamped > 100, "the clamp acted on {clamped} samples");
    assert!(replay_error(&rec, &ReplayOptions::default()) <= 1e-9);
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn compare_gives_zero_deltas_for_the_same_run_and_names_what_differs() {
    let d = dir("compare");
    let (rrd, csv) = record_run(&d, &bench_scenario(5.0));
    let (rrd, csv) = (rrd.to_str().expect("utf-8"), csv.to_str().expect("utf-8"));
    // A file against itself, and the .rrd against the CSV of the same run.
    for (a, b) in [(rrd, rrd), (csv, csv), (rrd, csv)] {
        let out = adaptune(&["compare", a, b, "--json"]);
        assert!(out.status.success(), "{}", stderr(&out));
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        for row in doc["metrics"].as_array().expect("rows") {
            assert!(
                row["delta"].is_null() || row["delta"] == 0.0,
                "{a} vs {b}: {row}"
            );
        }
        assert_eq!(doc["gains_that_differ"].as_array().map(Vec::len), Some(0));
    }
    // The replay with ω1 = 4 written as a CSV differs in ω1 and in the mass estimates.
    let replayed = d.join("omega1.csv");
    let out = adaptune(&[
        "replay",
        rrd,
        "--set",
        "omega1=4",
        "--csv",
        replayed.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("replayed with ω1 = 4 (recorded: 40)"),
        "{text}"
    );
    let out = adaptune(&["compare", rrd, replayed.to_str().expect("utf-8")]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("gain ω1: 40 → 4"), "{text}");
    assert!(text.contains("E_IAE M2 (kg)"), "{text}");
}

#[test]
fn replay_and_compare_refuse_bad_input_naming_it() {
    let d = dir("bad-cli");
    let (rrd, _) = record_run(&d, &bench_scenario(0.5));
    let rrd = rrd.to_str().expect("utf-8");
    // `--algo all` is clap's usage error now (exit 2): tests/help_matches.rs.
    let cases: [(&[&str], &str); 6] = [
        (
            &["replay", rrd, "--set", "omega9=4"],
            "unknown gain 'omega9'",
        ),
        (
            &["replay", rrd, "--set", "omega1=lots"],
            "'lots' is not a number",
        ),
        (
            &["replay", rrd, "--set", "kappa_s=-1"],
            "κ = -1 s is out of range",
        ),
        (&["replay", rrd, "--set", "kr2=9"], "tracking gain"),
        (&["replay", rrd, "--set", "omega1"], "expected NAME=VALUE"),
        (
            &["compare", rrd, "/nonexistent/b.rrd"],
            "/nonexistent/b.rrd",
        ),
    ];
    for (args, needle) in cases {
        let out = adaptune(args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = stderr(&out);
        assert!(
            err.starts_with("error: ") && err.contains(needle),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    // A missing file: the OS error once, not twice.
    let out = adaptune(&["replay", "/nonexistent/a.rrd"]);
    let err = stderr(&out);
    assert_eq!(
        err.matches("No such file or directory").count(),
        1,
        "the OS error printed once: {err}"
    );
}

mod gui_support;

/// Frames until the replay view has nothing running.
fn settle_view(h: &mut egui_kittest::Harness<'static, adaptune::gui::AdaptuneApp>) {
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    loop {
        h.run_steps(1);
        if !h.state().replay.busy() {
            h.run_steps(1);
            return;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the replay view never finished"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn the_gui_replay_view_reruns_on_a_change_and_sends_the_gains_as_one_entry() {
    use egui_kittest::kittest::Queryable as _;
    let d = dir("gui-view");
    let (rrd, _) = record_run(&d, &bench_scenario(10.0));
    let mut h = gui_support::harness(gui_support::app(true));
    h.get_by_label("Replay…").click();
    h.run_steps(3);
    let _ = h.get_by_label(adaptune::gui::replay_view::REPLAY_TITLE);

    // A file that is not there: the error names it, and nothing is loaded.
    h.state_mut().replay.path = d.join("missing.rrd").display().to_string();
    h.state_mut().replay.load();
    settle_view(&mut h);
    let (text, is_error) = h.state().replay.message.clone().expect("told");
    assert!(is_error && text.contains("missing.rrd"), "{text}");
    assert!(h.state().replay.loaded.is_none());

    h.state_mut().replay.path = rrd.display().to_string();
    h.get_by_label("Open").click();
    settle_view(&mut h);
    {
        let l = h.state().replay.loaded.as_ref().expect("loaded");
        assert_eq!(l.rec.samples.len(), 10_000);
        let r = l.result.as_ref().expect("replayed").as_ref().expect("ok");
        for i in 0..2 {
            let (a, b) = (l.recorded_metrics.iae_mass_kg[i], r.metrics.iae_mass_kg[i]);
            assert!(
                (a - b).abs() <= 1e-9,
                "as recorded, E_IAE(M{}) {a} vs {b}",
                i + 1
            );
        }
    }
    let _ = h.get_by_label_contains("replayed as recorded in");

    // ω1 = 4 (the sweep issue's hand-found improvement): a new replay, other estimates.
    let omega1 = GainId::from(Gain::Omega1);
    let refused = h
        .state_mut()
        .replay
        .loaded
        .as_mut()
        .expect("loaded")
        .set_gain(GainId::from(Gain::Kr2), 9.0);
    assert!(refused.expect_err("refused").contains("tracking gain"));
    h.state_mut()
        .replay
        .loaded
        .as_mut()
        .expect("loaded")
        .set_gain(omega1, 4.0)
        .expect("an estimator gain");
    assert!(h.state().replay.busy(), "the change starts a replay");
    settle_view(&mut h);
    {
        let l = h.state().replay.loaded.as_ref().expect("loaded");
        assert_eq!(l.options().overrides, vec![(omega1, 4.0)]);
        let r = l.result.as_ref().expect("replayed").as_ref().expect("ok");
        let (a, b) = (l.recorded_metrics.iae_mass_kg[1], r.metrics.iae_mass_kg[1]);
        assert!((a - b).abs() > 1e-3, "ω1 = 4 changes E_IAE(M2): {a} vs {b}");
    }
    let _ = h.get_by_label("recorded 40");

    // Use these gains: one SetGains, one gain-history entry with ω1 40 → 4.
    let entries = h.state().session.gain_log.len();
    h.get_by_label("Use these gains").click();
    h.run_steps(1);
    h.state_mut()
        .session
        .sync(gui_support::SYNC)
        .expect("backend answers");
    h.run_steps(1);
    let s = &h.state().session;
    assert_eq!(s.gain_log.len(), entries + 1, "one history entry");
    let last = s.gain_log.back().expect("entry");
    assert_eq!(last.source.as_deref(), Some("from replay"));
    assert_eq!(last.changes.len(), 1, "{:?}", last.changes);
    assert_eq!((last.changes[0].id, last.changes[0].new), (omega1, 4.0));
    assert_eq!(s.scenario.gains.omega1, 4.0, "in force in the live run");
}
