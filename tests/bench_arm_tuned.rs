//! The shipped robust preset for the bench-realistic arm (issue 24 §4): found by `adaptune
//! tune` (its command in the header), listed in the window, and meeting its requirements
//! on the worst of seeds 1–4 and the tune's four plant samples of masses ±20 % and torque
//! scale 0.9–1.1; on the same arm, Table 2's gains miss them.

use adaptune::config::scenario_from_str;
use adaptune::run::run_scenario;
use adaptune::scenario::Scenario;
use adaptune::tune::Requirement;
use adaptune::tune::uncertain::{Uncertain, sample_scenario, tune_samples};

const PRESET: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/presets/bench-arm-tuned.toml"
);
const BENCH_ARM: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/presets/bert2-bench.toml"
);
const REQUIRE: [&str; 6] = [
    "iae_m1_kg <= 0.6",
    "iae_m2_kg <= 0.45",
    "chatter1_nm_s <= 825",
    "chatter2_nm_s <= 1715",
    "iae_q1_rad <= 0.01",
    "iae_q2_rad <= 0.01",
];

fn load(path: &str) -> (String, Scenario<2>) {
    let text = std::fs::read_to_string(path).expect("preset");
    let s = scenario_from_str(&text, path).expect("loads");
    (text, s)
}

/// Every requirement's miss over seeds 1–4 × the tune's plant samples (0 when all met).
fn worst_misses(base: &Scenario<2>) -> Vec<f64> {
    let params: Vec<Uncertain> = ["masses_scale=0.8..1.2", "torque_scale=0.9..1.1"]
        .iter()
        .map(|t| Uncertain::parse(t, 2).expect("uncertain"))
        .collect();
    let reqs: Vec<Requirement> = REQUIRE
        .iter()
        .map(|r| Requirement::parse(r).expect("requirement"))
        .collect();
    let mut misses = vec![0.0f64; reqs.len()];
    for sample in tune_samples(&params, 4, 1) {
        for seed in 1..=4 {
            let mut s = sample_scenario(base, &params, &sample);
            s.seed = seed;
            let m = run_scenario(&s, |_| Ok(())).expect("runs").metrics;
            let figures = [
                m.iae_mass_kg[0],
                m.iae_mass_kg[1],
                m.chattering_nm_per_s[0],
                m.chattering_nm_per_s[1],
                m.iae_q_rad[0],
                m.iae_q_rad[1],
            ];
            for (i, (r, x)) in reqs.iter().zip(figures).enumerate() {
                misses[i] = misses[i].max(r.violation(Some(x)));
            }
        }
    }
    misses
}

#[test]
fn the_bench_arm_preset_meets_its_requirements_on_every_seed_and_plant_sample() {
    let (text, preset) = load(PRESET);
    assert!(
        text.contains("# Found by: adaptune tune "),
        "its command is in the header"
    );
    assert!(text.contains("--uncertain masses_scale=0.8..1.2 --uncertain torque_scale=0.9..1.1"));
    assert!(
        adaptune::gui::presets::SHIPPED
            .iter()
            .any(|s| s.text == text),
        "the GUI's preset list holds it"
    );
    let (_, arm) = load(BENCH_ARM);
    assert_eq!(preset.effects, arm.effects, "it runs on the bench arm");
    let misses = worst_misses(&preset);
    assert!(misses.iter().all(|m| *m == 0.0), "{:?}", misses);
    // Table 2's gains on the same arm miss the chattering requirements: the tune mattered.
    let table2 = worst_misses(&arm);
    assert!(table2[2] > 0.0 && table2[3] > 0.0, "{table2:?}");
}
