//! Records a Table 4 session with two gain changes (Kr2 5 → 8 at 15 s, γ 15 → 30 at 30 s)
//! through the API the GUI uses, to `target/tmp/example-session.rrd`. `.ci/run` then runs
//! Rerun's own `rerun rrd verify` on it, and the README's viewer screenshot is taken of it.
//! The backend is stepped, so the 45 s session takes well under a second.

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
}
