//! The twin beside the simulated arm: with the same model and no disturbance it predicts
//! the arm exactly (the same RK4 step on the same torques); the disturbance, which no
//! model knows, makes it part; wrong masses make it part; each horizon restarts it.

use super::*;
use crate::config::load_scenario;
use crate::engine::sim_engine;
use crate::scenario::Scenario;

fn scenario(disturbance: bool) -> Scenario<2> {
    let mut s = load_scenario("table4").expect("table4");
    s.rate_hz = 1000.0;
    s.duration_s = 5.0;
    s.disturbance.enabled = disturbance;
    s
}

/// RMS of q − q_twin per joint over a run, and the samples.
fn run(s: &Scenario<2>, model: ArmModel<2>, settings: TwinSettings) -> ([f64; 2], Vec<Sample<2>>) {
    run_model(s, TwinModel::nominal(model), settings)
}

fn run_model(
    s: &Scenario<2>,
    model: TwinModel<2>,
    settings: TwinSettings,
) -> ([f64; 2], Vec<Sample<2>>) {
    let (mut engine, _) = sim_engine(s).expect("engine");
    let mut twin = Twin::of_model(model, settings, s.rate_hz);
    let mut samples = Vec::new();
    let mut sq = [0.0; 2];
    for _ in 0..s.sample_count() {
        let mut sample = engine.period().expect("period");
        twin.observe(&mut sample);
        let e = sample.twin_error_rad().expect("the twin ran");
        for j in 0..2 {
            sq[j] += e[j] * e[j];
        }
        samples.push(sample);
    }
    let n = samples.len() as f64;
    (sq.map(|x| (x / n).sqrt()), samples)
}

#[test]
fn the_same_model_without_disturbance_predicts_the_simulated_arm_exactly() {
    let s = scenario(false);
    let (rms, samples) = run(&s, s.arm, TwinSettings::default());
    assert_eq!(rms, [0.0, 0.0], "the same RK4 on the same torques");
    assert!(samples.iter().all(|x| x.flags & flags::TWIN != 0));
}

#[test]
fn the_disturbance_and_wrong_masses_make_the_twin_part_and_each_horizon_restarts_it() {
    let s = scenario(true);
    let (noisy, samples) = run(&s, s.arm, TwinSettings::default());
    assert!(
        noisy.iter().all(|&r| r > 1e-4),
        "the unmodelled disturbance shows: {noisy:?} rad"
    );
    // The reset: at each horizon's start the twin is back on the measured q.
    for x in samples.iter().filter(|x| x.k % 1000 == 0) {
        assert_eq!(x.q_rad, x.q_twin_rad, "k = {}", x.k);
    }
    let clean = scenario(false);
    let mut heavy = clean.arm;
    heavy.masses_kg *= 1.2;
    let (off, _) = run(&clean, heavy, TwinSettings::default());
    assert!(
        off.iter().all(|&r| r > 1e-3),
        "20% heavier links show: {off:?} rad"
    );
    // A shorter horizon leaves the wrong model less time to drift.
    let short = TwinSettings {
        horizon_s: 0.1,
        ..TwinSettings::default()
    };
    let (less, _) = run(&clean, heavy, short);
    assert!(
        less[0] < 0.2 * off[0] && less[1] < 0.2 * off[1],
        "{less:?} vs {off:?}"
    );
}

#[test]
fn a_horizon_outside_its_range_is_refused_naming_the_field() {
    let e = TwinSettings::validate(0.0, TwinMasses::Nominal, 1000.0, "can.twin_horizon_s")
        .expect_err("zero");
    assert_eq!(
        e.to_string(),
        "can.twin_horizon_s = 0: must be in [0.001, 600] s (at least one control period)"
    );
    for bad in [f64::NAN, f64::INFINITY, -1.0, 601.0, 0.0005] {
        assert!(
            TwinSettings::validate(bad, TwinMasses::Nominal, 1000.0, "x").is_err(),
            "{bad}"
        );
    }
    assert!(TwinSettings::validate(0.001, TwinMasses::Estimates, 1000.0, "x").is_ok());
}

/// The bench arm's effects (issue 23's test arm): friction, reflected inertia, a torque
/// scale of 0.8 on joint 2 and a delay of one period.
fn bench_effects(s: &mut Scenario<2>) {
    use crate::model::JointFriction;
    for (i, (b, fc)) in [(0.5, 0.4), (0.3, 0.3)].into_iter().enumerate() {
        s.effects.joints.friction[i] = JointFriction {
            viscous_nm_s_per_rad: b,
            coulomb_nm: fc,
            ..s.effects.joints.friction[i]
        };
    }
    s.effects.joints.rotor_inertia_kg_m2 = [0.05, 0.03];
    s.effects.drive.torque_scale = [1.0, 0.8];
    s.effects.drive.delay_periods = 1;
}

#[test]
fn a_twin_of_the_arm_with_its_effects_predicts_it_ten_times_better_than_the_nominal_one() {
    let mut s = scenario(false);
    bench_effects(&mut s);
    let (nominal, _) = run(&s, s.arm, TwinSettings::default());
    let (whole, _) = run_model(&s, TwinModel::of_scenario(&s), TwinSettings::default());
    for j in 0..2 {
        assert!(
            whole[j] * 10.0 <= nominal[j],
            "joint {}: {} rad with the effects against {} rad without",
            j + 1,
            whole[j],
            nominal[j]
        );
    }
    // Each effect matters: the twin without the delay, or without the scale, is worse.
    let mut no_delay = TwinModel::of_scenario(&s);
    no_delay.delay_periods = 0;
    let mut no_scale = TwinModel::of_scenario(&s);
    no_scale.torque_scale = [1.0, 1.0];
    for (what, m) in [("the delay", no_delay), ("the scale", no_scale)] {
        let (worse, _) = run_model(&s, m, TwinSettings::default());
        assert!(
            worse[1] > 2.0 * whole[1],
            "without {what}: {worse:?} against {whole:?}"
        );
    }
}

#[test]
fn the_twin_beside_a_bus_takes_the_bus_delay_even_for_an_ideal_scenario() {
    let s = scenario(false);
    let twin = Twin::for_scenario(&s, TwinSettings::default());
    assert_eq!(twin.model().delay_periods, BUS_DELAY_PERIODS);
    let mut two = s.clone();
    two.effects.drive.delay_periods = 2;
    let twin = Twin::for_scenario(&two, TwinSettings::default());
    assert_eq!(twin.model().delay_periods, 2, "a longer delay is kept");
}
