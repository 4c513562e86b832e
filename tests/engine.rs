//! The one engine (SPEC §7): the live backend and the direct engine give the same samples
//! bit for bit, and the estimator's τ filter takes the torque the plant really got.

use adaptune::backend::{Backend, BackendConfig, Command, Event, Pacing, SubscribeOptions};
use adaptune::config::{load_scenario, scenario_from_str};
use adaptune::control::Algorithm;
use adaptune::engine::sim_engine;
use adaptune::gui::session::TABLE2_PRESET;
use adaptune::metrics::MetricsAccumulator;
use adaptune::plant::{Limited, Plant, SimPlant};
use adaptune::sample::flags;
use adaptune::scenario::Scenario;
use std::time::Duration;

/// Every shipped scenario: the paper's three tables and the GUI's bench preset.
fn shipped() -> Vec<(String, Scenario<2>)> {
    let mut out: Vec<(String, Scenario<2>)> = ["table3", "table4", "table5"]
        .iter()
        .map(|n| (n.to_string(), load_scenario(n).expect(n)))
        .collect();
    out.push((
        "presets/table2".into(),
        scenario_from_str(TABLE2_PRESET, "table2").expect("preset"),
    ));
    out
}

#[test]
fn the_backend_and_the_direct_engine_give_bit_identical_samples() {
    for (name, base) in shipped() {
        for algorithm in Algorithm::ALL {
            let mut s = base.clone();
            s.algorithm = algorithm;
            let config = BackendConfig::new(s.clone()).with_pacing(Pacing::AsFastAsPossible);
            let mut backend = Backend::spawn(config, SimPlant::from_scenario(&s)).expect("spawn");
            let rx = backend
                .subscribe(SubscribeOptions {
                    name: "test".into(),
                    capacity_blocks: 64,
                    lossless: true,
                })
                .expect("subscribe");
            backend.send(Command::Start).expect("start");
            let (mut engine, _) = sim_engine(&s).expect("valid");
            let mut compared = 0u64;
            while compared < s.sample_count() {
                let block = rx
                    .recv_timeout(Duration::from_secs(30))
                    .unwrap_or_else(|e| panic!("{name}/{algorithm}: no telemetry: {e}"));
                for live in block.samples() {
                    let direct = engine.period().expect("the direct engine runs");
                    assert_eq!(
                        *live, direct,
                        "{name}/{algorithm}: sample {compared} differs"
                    );
                    compared += 1;
                }
            }
            let complete = backend
                .events()
                .iter()
                .find(|e| matches!(e, Event::RunComplete { .. } | Event::Fault { .. }));
            assert!(
                matches!(complete, Some(Event::RunComplete { k, .. }) if k == s.sample_count()),
                "{name}/{algorithm}: {complete:?}"
            );
            backend.shutdown().expect("shutdown");
        }
    }
}

/// Table 3 (no disturbance) at the bench rate with torque limits the Kr1 term's chatter
/// keeps hitting: (mass E_IAE, fraction of samples clamped) with the τ filter fed the
/// applied torque (the engine) or the commanded one (the old behaviour, by hand).
fn clamped_run(filter_applied: bool) -> ([f64; 2], f64) {
    let mut s = load_scenario("table3").expect("table3");
    s.rate_hz = 1000.0;
    s.limits.tau_max_nm = [14.0, 9.0];
    let mut acc = MetricsAccumulator::new(s.dt_secs(), s.arm.masses_kg);
    let mut clamped = 0u64;
    if filter_applied {
        let (mut engine, _) = sim_engine(&s).expect("valid");
        for _ in 0..s.sample_count() {
            let sample = engine.period().expect("finite");
            clamped += u64::from(sample.flags & flags::SATURATED != 0);
            acc.push(&sample);
        }
    } else {
        let (mut ctrl, _) = s.controller().expect("valid");
        let mut plant = Limited::new(SimPlant::from_scenario(&s), s.limits);
        plant.configure().expect("configure");
        plant.activate().expect("activate");
        for k in 0..s.sample_count() {
            let meas = plant.read().expect("read");
            let demand = s.demand.at(k as f64 / s.rate_hz);
            let out = ctrl.command(&meas, &demand).expect("finite");
            let applied = plant.apply(&out.tau_nm).expect("write");
            clamped += u64::from(applied.saturated);
            ctrl.adapt(&out.tau_nm).expect("finite");
            let sample = adaptune::sample::Sample {
                tau_nm: applied.tau_nm,
                ..adaptune::sample::Sample::from_step(k, k as f64 / s.rate_hz, &meas, &demand, &out)
            };
            acc.push(&sample);
        }
    }
    let m = acc.finish();
    (
        [m.iae_mass_kg[0], m.iae_mass_kg[1]],
        clamped as f64 / s.sample_count() as f64,
    )
}

#[test]
fn the_tau_filter_takes_the_applied_torque_so_a_clamp_does_not_spoil_the_estimates() {
    // SPEC §3: WΘ̂ − N measures the parameter error only if τf filters the torque the arm
    // received. A reference simulation gave E_IAE(M1) = 0.19 kg filtering the applied
    // torque and 7.2 kg (runaway) filtering the commanded one, with the clamp active on
    // about 80% of samples.
    let (applied, fraction) = clamped_run(true);
    let (commanded, _) = clamped_run(false);
    assert!(
        fraction >= 0.05,
        "the clamp acted on {:.1}% of samples",
        fraction * 100.0
    );
    assert!(
        applied[0] < 0.5 && applied[1] < 0.5,
        "filtering the applied torque: E_IAE {applied:?} kg"
    );
    assert!(
        commanded[0] + commanded[1] > 2.0 * (applied[0] + applied[1]),
        "commanded {commanded:?} kg vs applied {applied:?} kg"
    );
}
