//! The paper's ordering (SPEC §7): at 10 kHz the novel law beats gradient and LS on every
//! mass and joint E_IAE in Tables 4 and 5, and lands near the paper's own values.

use adaptune::cli::{RunOutcome, run_scenario};
use adaptune::config::load_scenario;
use adaptune::control::Algorithm;
use adaptune::scenario::paper;

fn run_all(name: &str) -> Vec<RunOutcome> {
    let base = load_scenario(name).expect(name);
    Algorithm::ALL
        .iter()
        .map(|&a| {
            let mut s = base.clone();
            s.algorithm = a;
            run_scenario(&s, |_| Ok(())).expect("runs")
        })
        .collect()
}

fn rows(o: &RunOutcome) -> [f64; 4] {
    let m = &o.metrics;
    [
        m.iae_mass_kg[0],
        m.iae_mass_kg[1],
        m.iae_q_rad[0],
        m.iae_q_rad[1],
    ]
}

fn check_ordering(name: &str, table: &paper::PaperTable) {
    let runs = run_all(name);
    let novel = rows(&runs[0]);
    for baseline in &runs[1..] {
        let b = rows(baseline);
        for (r, row) in paper::ROWS.iter().enumerate() {
            assert!(
                novel[r] < b[r],
                "{name} {row}: novel {} is not below {} {}",
                novel[r],
                baseline.algorithm,
                b[r]
            );
        }
    }
    // Same order of magnitude as the paper for the novel law (SPEC §7).
    for (r, row) in paper::ROWS.iter().enumerate() {
        let ratio = novel[r] / table.values[r][0];
        assert!(
            (0.1..10.0).contains(&ratio),
            "{name} {row}: novel {} vs paper {} (ratio {ratio})",
            novel[r],
            table.values[r][0]
        );
    }
}

#[test]
fn table4_novel_beats_both_baselines_on_every_row() {
    check_ordering("table4", &paper::TABLE4);
}

#[test]
fn table5_novel_beats_both_baselines_on_every_row() {
    check_ordering("table5", &paper::TABLE5);
}
