//! The control law against SPEC §2–5: the filtered identity, NaN-free steps, bumpless gain
//! changes, and convergence of the finite-time estimates.

use adaptune::config::load_scenario;
use adaptune::control::{Algorithm, Controller, DemandPoint, Gains, Measurement};
use adaptune::engine::{Engine, sim_engine};
use adaptune::model::VecN;
use adaptune::plant::SimArm;
use adaptune::plant::SimPlant;

#[test]
fn filtered_identity_holds_without_disturbance_from_rest() {
    // SPEC §3: with Td = 0 and the arm starting at rest, φf Θ_true − τf stays near zero.
    let mut s = load_scenario("table3").expect("table3");
    s.duration_s = 5.0;
    let (mut sim, _) = sim_engine(&s).expect("valid");
    let theta_true = s.arm.masses_kg;
    let mut worst_residual: f64 = 0.0;
    let mut largest_tau_f: f64 = 0.0;
    for _ in 0..s.sample_count() {
        let meas = sim.plant().inner().arm().measure();
        let demand = sim.demand().at(sim.time_s(sim.k()));
        let out = sim
            .controller()
            .clone()
            .step(&meas, &demand)
            .expect("finite");
        worst_residual = worst_residual.max((out.phi_f * theta_true - out.tau_f).norm());
        largest_tau_f = largest_tau_f.max(out.tau_f.norm());
        sim.period().expect("finite");
    }
    assert!(
        largest_tau_f > 5.0,
        "the arm was driven: |τf| up to {largest_tau_f} N·m"
    );
    // Forward-Euler filters at dt = 0.1 ms leave an O(dt) error only.
    assert!(
        worst_residual < 0.01 * largest_tau_f,
        "max |φfΘ − τf| = {worst_residual} N·m against |τf| up to {largest_tau_f} N·m"
    );
}

#[test]
fn the_first_step_from_rest_on_the_demand_is_nan_free() {
    // At t = 0, Θ̂ = 0 and N = 0, so WΘ̂ − N = 0 and R takes the unit vector of zero.
    let s = load_scenario("table4").expect("table4");
    let (mut sim, _) = sim_engine(&s).expect("valid");
    let first = sim.period().expect("finite");
    assert_eq!(first.w_err, VecN::<2>::zeros());
    assert_eq!(first.big_r, VecN::<2>::zeros());
    assert!(first.tau_nm.iter().all(|x| x.is_finite()));
    assert!(first.cond_w.is_finite() && (first.cond_w - 1.0).abs() < 1e-12);
    // Holding still on a hold demand, r = 0 too: r/‖r‖ is the unit vector of zero.
    let mut hold = s.clone();
    hold.demand = adaptune::scenario::Demand::hold([0.0, 0.0]);
    hold.initial.q_rad = None;
    let (mut sim, _) = sim_engine(&hold).expect("valid");
    let first = sim.period().expect("finite");
    assert_eq!(first.r, VecN::<2>::zeros());
    assert_eq!(
        first.tau_nm,
        VecN::<2>::zeros(),
        "hanging at rest with Θ̂ = 0 needs no torque"
    );
}

#[test]
fn a_nan_measurement_is_an_error_and_leaves_the_state_alone() {
    let s = load_scenario("table4").expect("table4");
    let arm = SimArm::from_scenario(&s);
    let (mut ctrl, _) = Controller::new(
        s.arm.geometry,
        s.gains,
        Algorithm::Novel,
        s.rate_hz,
        VecN::<2>::zeros(),
    )
    .expect("valid");
    let demand = s.demand.at(0.0);
    ctrl.step(&arm.measure(), &demand).expect("finite");
    let before = *ctrl.state();
    let bad = Measurement {
        q_rad: VecN::<2>::new(f64::NAN, 0.0),
        qdot_rad_s: VecN::<2>::zeros(),
    };
    let err = ctrl.step(&bad, &demand).unwrap_err();
    assert_eq!(err.what, "measurement");
    assert_eq!(*ctrl.state(), before);
    let bad_demand = DemandPoint {
        qddot_rad_s2: VecN::<2>::new(0.0, f64::INFINITY),
        ..demand
    };
    assert_eq!(
        ctrl.step(&arm.measure(), &bad_demand).unwrap_err().what,
        "demand"
    );
    assert_eq!(*ctrl.state(), before);
}

/// Table 4 after 0.5 s, and the same simulation with Kr2 5 → 8 and γ 15 → 30 applied.
fn before_and_after_a_gain_change(
    s: &adaptune::scenario::Scenario<2>,
) -> (
    Engine<SimPlant<2>, 2>,
    Engine<SimPlant<2>, 2>,
    Gains<2>,
    Gains<2>,
) {
    let (mut sim, _) = sim_engine(s).expect("valid");
    for _ in 0..5000 {
        sim.period().expect("finite");
    }
    let unchanged = sim.clone();
    let before = *sim.controller().state();
    let old = *sim.controller().gains();
    let mut new = old;
    new.kr2 = 8.0;
    new.gamma = [30.0, 30.0];
    sim.controller_mut().set_gains(new).expect("valid");
    assert_eq!(
        *sim.controller().state(),
        before,
        "filters, W, N and Θ̂ carry over"
    );
    (sim, unchanged, old, new)
}

#[test]
fn a_gain_change_is_bumpless() {
    // Bumpless: a change acts through the gains only. The integrated states carry over,
    // so the step after the change differs from the same step without it by exactly what
    // the new gains do with the present r, φᵀr and R. A reset of the filters, W, N or Θ̂
    // would instead move τ by up to the whole φΘ̂ (about 10 N·m here).
    let s = load_scenario("table4").expect("table4");
    let (mut sim, mut unchanged, old, new) = before_and_after_a_gain_change(&s);
    let theta_k = sim.controller().state().theta_hat;
    let with = sim.period().expect("finite");
    let without = unchanged.period().expect("finite");
    assert_eq!(with.theta_hat_kg, without.theta_hat_kg, "Θ̂_k carried over");
    let jump = with.tau_nm - without.tau_nm;
    let want = (new.kr2 - old.kr2) * without.r;
    assert!(
        (jump - want).norm() <= 1e-9 * without.tau_nm.norm(),
        "τ after the change − τ without it = {jump} N·m; expected ΔKr2·r = {want} N·m"
    );
    // Θ̂ then moves by one Euler step of the new Γ: ΔΘ̂_k+1 = dt·ΔΓ·(φᵀr − R).
    let dt = s.dt_secs();
    let (next_with, next_without) = (
        sim.controller().state().theta_hat,
        unchanged.controller().state().theta_hat,
    );
    for i in 0..2 {
        let rate = (next_without[i] - theta_k[i]) / (dt * old.gamma[i]);
        let want = dt * (new.gamma[i] - old.gamma[i]) * rate;
        let got = next_with[i] - next_without[i];
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-6),
            "m̂{} one step after the change: {got} kg from the run without it; \
             one Euler step of ΔΓ gives {want} kg",
            i + 1
        );
    }
    let mut rejected = new;
    rejected.kappa_s = -1.0;
    assert!(sim.controller_mut().set_gains(rejected).is_err());
    assert_eq!(
        *sim.controller().gains(),
        new,
        "a rejected set keeps the gains in force"
    );
}

#[test]
fn after_a_gain_change_the_run_leaves_the_unchanged_one_smoothly() {
    // Without the sliding terms (Kr1 = 0, ω1 = 0) the loop is smooth and the two runs can
    // be compared step by step (SPEC §7). Their torque difference D starts at ΔKr2·r and
    // then moves no faster from one step to the next than τ itself does: no delayed bump.
    let mut s = load_scenario("table4").expect("table4");
    s.gains.kr1 = 0.0;
    s.gains.omega1 = 0.0;
    let (mut sim, mut unchanged, old, new) = before_and_after_a_gain_change(&s);
    let mut prev: Option<(VecN<2>, VecN<2>)> = None;
    let (mut largest_tau_step, mut largest_d_step): (f64, f64) = (0.0, 0.0);
    for step in 0..1000 {
        let with = sim.period().expect("finite");
        let without = unchanged.period().expect("finite");
        let d = with.tau_nm - without.tau_nm;
        if step == 0 {
            let want = (new.kr2 - old.kr2) * without.r;
            assert!(
                (d - want).norm() <= 1e-9 * without.tau_nm.norm(),
                "D at the change = {d} N·m; expected ΔKr2·r = {want} N·m"
            );
        }
        if let Some((prev_tau, prev_d)) = prev {
            largest_tau_step = largest_tau_step.max((without.tau_nm - prev_tau).norm());
            largest_d_step = largest_d_step.max((d - prev_d).norm());
        }
        prev = Some((without.tau_nm, d));
    }
    assert!(
        largest_tau_step > 0.0,
        "the arm moves: τ changes from step to step"
    );
    eprintln!("largest step of D {largest_d_step} N·m, of τ {largest_tau_step} N·m");
    assert!(
        largest_d_step <= largest_tau_step,
        "over 0.1 s after the change the difference jumped by {largest_d_step} N·m in one \
         step; τ itself changes by at most {largest_tau_step} N·m a step"
    );
}

#[test]
fn novel_estimates_converge_within_two_percent_in_table3() {
    let s = load_scenario("table3").expect("table3");
    let outcome = adaptune::run::run_scenario(&s, |_| Ok(())).expect("runs");
    let m = &outcome.metrics;
    for i in 0..2 {
        let t = m.time_to_2pct_s[i];
        assert!(
            t.is_some_and(|t| t < 30.0),
            "m̂{} entered and stayed within 2% at {t:?} s; final {} kg vs true {} kg",
            i + 1,
            m.final_theta_hat_kg[i],
            m.theta_true_kg[i]
        );
    }
}
