//! Friction and its compensation (issue #22 §3) under Table 3's conditions (SR demand, no
//! disturbance, 10 kHz, 60 s): joint friction the law does not model biases the mass
//! estimates; a `[compensation]` that matches it brings each estimate back within 2 % of
//! its true mass, staying there, as on the ideal arm (the criterion of
//! `novel_estimates_converge_within_two_percent_in_table3`).

use adaptune::config::scenario_from_str;
use adaptune::engine::{Outcome, run_direct};
use adaptune::metrics::{Metrics, MetricsAccumulator};
use adaptune::scenario::{Scenario, paper};
use std::ops::ControlFlow;

const FRICTION: &str = "viscous_nm_s_per_rad = [1.0, 0.5]\ncoulomb_nm = [0.5, 0.3]\n";

fn table3(extra: &str) -> Scenario<2> {
    let text = paper::builtin("table3").expect("table3");
    scenario_from_str(&format!("{text}\n{extra}"), "table3").expect("valid")
}

fn metrics(s: &Scenario<2>) -> Metrics {
    let mut acc = MetricsAccumulator::new(s.dt_secs(), s.arm.masses_kg);
    let run = run_direct(s, |x| {
        acc.push(x);
        ControlFlow::Continue(())
    })
    .expect("runs");
    assert_eq!(run.outcome, Outcome::Complete);
    acc.finish()
}

/// Each estimate entered 2 % of its true mass before 30 s and stayed (Table 3's test).
fn converged(m: &Metrics) -> bool {
    m.time_to_2pct_s.iter().all(|t| t.is_some_and(|t| t < 30.0))
}

#[test]
fn compensation_matching_the_friction_restores_the_ideal_arms_convergence() {
    let report = |what: &str, m: &Metrics| {
        eprintln!(
            "{what}: E_IAE M {:.4}/{:.4} kg, q {:.3e}/{:.3e} rad, within 2 % from {:?} s, final m̂ {:.4}/{:.4} kg",
            m.iae_mass_kg[0],
            m.iae_mass_kg[1],
            m.iae_q_rad[0],
            m.iae_q_rad[1],
            m.time_to_2pct_s,
            m.final_theta_hat_kg[0],
            m.final_theta_hat_kg[1]
        )
    };
    let ideal = metrics(&table3(""));
    report("ideal arm", &ideal);
    assert!(
        converged(&ideal),
        "the ideal arm converges (Table 3's own test)"
    );
    let raw = metrics(&table3(&format!("[arm_effects]\n{FRICTION}")));
    report("friction, no compensation", &raw);
    assert!(
        !converged(&raw),
        "uncompensated friction should bias the estimates past 2 %"
    );
    let comp = metrics(&table3(&format!(
        "[arm_effects]\n{FRICTION}[compensation]\n{FRICTION}"
    )));
    report("friction, matching compensation", &comp);
    assert!(converged(&comp), "compensated: {:?}", comp.time_to_2pct_s);
}
