//! Records a Table 4 session with two gain changes (Kr2 5 → 8 at 15 s, γ 15 → 30 at 30 s)
//! through the API the GUI uses, to `target/tmp/example-session.rrd`. `.ci/run` then runs
//! Rerun's own `rerun rrd verify` on it, and the README's viewer screenshot is taken of it.
//! The backend is stepped, so the 45 s session takes well under a second. The file is read
//! back: every sample, and the two gain steps at the samples where they took effect.

#![allow(clippy::unwrap_used)]

mod record_support;

use adaptune::backend::{Backend, BackendConfig, Command, Pacing};
use adaptune::config::load_scenario;
use adaptune::control::{Gain, GainId};
use adaptune::plant::{Plant, SimPlant};
use adaptune::record::{RecordOptions, RecorderHandle, SessionInfo};
use std::time::Duration;

#[test]
fn a_stepped_session_with_two_gain_changes_is_recorded_for_review() {
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("example-session.rrd");
    let _ = std::fs::remove_file(&path);
    let mut scenario = load_scenario("table4").unwrap();
    scenario.rate_hz = 1000.0;
    scenario.duration_s = 60.0;
    let plant = SimPlant::from_scenario(&scenario);
    let session = SessionInfo::from_scenario(&scenario, &plant.describe());
    let config = BackendConfig::new(scenario.clone()).with_pacing(Pacing::Stepped);
    let mut backend = Backend::spawn(config, plant).unwrap();
    let mut recorder = RecorderHandle::attach(
        &backend,
        scenario.arm.geometry,
        session,
        RecordOptions::to_file(&path),
    )
    .unwrap();
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(15_000)).unwrap();
    backend
        .send(Command::SetGains(vec![(GainId::from(Gain::Kr2), 8.0)]))
        .unwrap();
    backend.send(Command::Step(15_000)).unwrap();
    backend
        .send(Command::SetGains(vec![
            (GainId::new(Gain::Gamma, 0), 30.0),
            (GainId::new(Gain::Gamma, 1), 30.0),
        ]))
        .unwrap();
    backend.send(Command::Step(15_000)).unwrap();
    backend.send(Command::Stop).unwrap();
    let summary = recorder
        .wait_within(Duration::from_secs(30))
        .expect("the recording finishes at the stop")
        .unwrap();
    backend.shutdown().unwrap();
    assert_eq!(summary.samples_written, 45_000);
    assert!(summary.file_bytes > 0);
    assert_eq!(std::fs::metadata(&path).unwrap().len(), summary.file_bytes);

    let rec = record_support::read_rrd(&path);
    assert!(rec.complete, "decodes to the end: {:?}", rec.decode_error);
    assert!(record_support::has_footer(&path), "finalized");
    assert_eq!(rec.series("/joint/shoulder/q").t_ns.len(), 45_000);
    // Each gain is a step series: its value at the start, at each change (at the sample
    // k where the backend applied it), and at the end (the last sample, k = 44 999).
    let steps = |path: &str| -> Vec<(i64, f64)> {
        let s = rec.series(path);
        s.t_ns
            .iter()
            .zip(&s.scalars)
            .map(|(t, v)| (*t, v[0]))
            .collect()
    };
    let ms = 1_000_000i64;
    assert_eq!(
        steps("/gains/kr2"),
        vec![(0, 5.0), (15_000 * ms, 8.0), (44_999 * ms, 8.0)],
        "Kr2 (t in ns, value): 5 from the start, 8 from sample 15 000"
    );
    for path in ["/gains/gamma1", "/gains/gamma2"] {
        assert_eq!(
            steps(path),
            vec![(0, 15.0), (30_000 * ms, 30.0), (44_999 * ms, 30.0)],
            "{path} (t in ns, value): 15 from the start, 30 from sample 30 000"
        );
    }
    assert_eq!(
        steps("/gains/kr1"),
        vec![(0, 10.0), (44_999 * ms, 10.0)],
        "an unchanged gain has its start and end only"
    );
    // The text log names both changes at their times.
    let events = rec.events();
    for (t_s, text) in [(15.0, "Kr2 5 → 8"), (30.0, "γ1 15 → 30")] {
        assert!(
            events
                .iter()
                .any(|(t, e)| (t - t_s).abs() < 1e-9 && e.contains(text)),
            "no {text:?} at {t_s} s in {events:?}"
        );
    }
}
