//! Records a Table 4 session with two gain changes to an `.rrd` file, through the same
//! API the GUI uses: `cargo run --release --example record_session -- session.rrd`.
//!
//! Used for the README's viewer screenshot. The backend is stepped, so the session takes
//! well under a second however long it is in run time.

use adaptune::backend::{Backend, BackendConfig, Command, Pacing};
use adaptune::config::load_scenario;
use adaptune::control::GainId;
use adaptune::plant::{Plant, SimPlant};
use adaptune::record::{RecordOptions, RecorderHandle, SessionInfo};
use std::time::Duration;

fn main() -> anyhow::Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "session.rrd".into());
    let mut scenario = load_scenario("table4")?;
    scenario.rate_hz = 1000.0;
    scenario.duration_s = 60.0;
    let plant = SimPlant::from_scenario(&scenario);
    let session = SessionInfo::from_scenario(&scenario, &plant.describe());
    let config = BackendConfig::new(scenario.clone(), scenario.limits).with_pacing(Pacing::Stepped);
    let mut backend = Backend::spawn(config, plant)?;
    let mut recorder = RecorderHandle::attach(
        &backend,
        scenario.arm.geometry,
        session,
        RecordOptions::to_file(&path),
    )?;
    backend.send(Command::Start)?;
    backend.send(Command::Step(15_000))?;
    backend.send(Command::SetGains(vec![(GainId::Kr2, 8.0)]))?;
    backend.send(Command::Step(15_000))?;
    backend.send(Command::SetGains(vec![
        (GainId::Gamma(0), 30.0),
        (GainId::Gamma(1), 30.0),
    ]))?;
    backend.send(Command::Step(15_000))?;
    backend.send(Command::Stop)?;
    let summary = recorder
        .wait_within(Duration::from_secs(30))
        .ok_or_else(|| anyhow::anyhow!("the recording did not finish"))??;
    backend.shutdown()?;
    println!(
        "wrote {path}: {} samples, {:.1} MB",
        summary.samples_written,
        summary.file_bytes as f64 / 1e6
    );
    Ok(())
}
