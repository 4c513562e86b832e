//! The paper's ordering (SPEC §7): at 10 kHz the novel law beats gradient and LS on every
//! mass and joint E_IAE in Tables 4 and 5, and lands near the paper's own values: within
//! per-row bounds of the paper's, stated below with the reason for each.

use adaptune::config::load_scenario;
use adaptune::control::Algorithm;
use adaptune::run::{RunOutcome, run_scenario};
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

fn check_ordering(name: &str, table: &paper::PaperTable, bounds: [(f64, f64); 4]) {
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
    // Near the paper's own values for the novel law (SPEC §7), row by row.
    let mut outside = Vec::new();
    for (r, row) in paper::ROWS.iter().enumerate() {
        let ratio = novel[r] / table.values[r][0];
        let (lo, hi) = bounds[r];
        if !(lo..=hi).contains(&ratio) {
            outside.push(format!(
                "{row}: novel {:.4e} vs paper {:.4e}, ratio {ratio:.3}, allowed {lo}..{hi}",
                novel[r], table.values[r][0]
            ));
        }
    }
    assert!(outside.is_empty(), "{name}: {}", outside.join("; "));
}

/// Allowed ratio ours / paper for the novel law, per row (M1, M2, q1, q2).
///
/// Table 4 is the paper's own experiment (the SR demand, the same disturbance power and
/// hold); what differs is the noise draw, W(0) and the step size (SPEC §7), so every row
/// stays within a factor of 3. Table 5's step levels are the project's (the paper gives
/// none), so a factor of 5. The mass rows have a known direction: the disturbance leaves
/// a bias W⁻¹·TdN in the estimates (README, "the disturbance biases the estimates"), so
/// ours are not below the paper's; a mass error below it would mean the disturbance no
/// longer reached the estimates. Measured: Table 4 2.59, 2.17, 0.53, 1.67; Table 5 2.15,
/// 4.86, 0.25, 1.25.
const TABLE4_BOUNDS: [(f64, f64); 4] = [(1.0, 3.0), (1.0, 3.0), (1.0 / 3.0, 3.0), (1.0 / 3.0, 3.0)];
const TABLE5_BOUNDS: [(f64, f64); 4] = [(1.0, 5.0), (1.0, 5.0), (0.2, 5.0), (0.2, 5.0)];

#[test]
fn table4_novel_beats_both_baselines_on_every_row() {
    check_ordering("table4", &paper::TABLE4, TABLE4_BOUNDS);
}

#[test]
fn table5_novel_beats_both_baselines_on_every_row() {
    check_ordering("table5", &paper::TABLE5, TABLE5_BOUNDS);
}
