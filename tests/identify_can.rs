//! `identify` on sessions the integrated-window regressor could not fit (#23): one
//! recorded on the virtual CAN arm (encoder-quantised q, the drive's 100 Hz filtered q̇,
//! the torque acting one period late), and one of an arm with no friction at all (whose
//! chattering crosses zero velocity in most periods); and the motion-only read of an
//! `.rrd` that `identify` uses.

mod cli_support;
use cli_support::{adaptune, s, temp_dir};

use adaptune::identify::{IdentifyOptions, Origin, Param, identify};
use adaptune::model::VecN;
use adaptune::recorded::{CsvScenario, read_session};
use std::path::{Path, PathBuf};

/// The true arm on the bus: masses 20% above BERT II's, friction, reflected inertia, a
/// torque scale of 0.8 on joint 2 and the bus's one period of delay.
const TRUE_ARM: &str = "
[arm]
preset = \"bert2\"
masses_kg = [2.82, 3.6]

[arm_effects]
viscous_nm_s_per_rad = [0.5, 0.3]
coulomb_nm = [0.4, 0.3]
rotor_inertia_kg_m2 = [0.05, 0.03]
torque_scale = [1.0, 0.8]
delay_periods = 1
";

fn asset(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).expect(path)
}

fn record(dir: &Path, name: &str, scenario: &str, args: &[&str]) -> PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, scenario).expect("scenario");
    let csv = dir.join(format!("{name}.csv"));
    let mut all = vec!["run", "--scenario", s(&file), "--csv", s(&csv)];
    all.extend_from_slice(args);
    let o = adaptune(&all);
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    csv
}

fn identified(path: &Path) -> adaptune::identify::Identified {
    let rec = read_session(path, CsvScenario::Beside).expect("session");
    identify(&rec, &IdentifyOptions::default()).expect("identified")
}

/// The CAN rehearsal scenario (Table 2 gains, SR demand, 1 kHz, the disturbance off), 60 s,
/// on the true arm, seeds 1–4. What is met and asserted: the delay exact, the masses and
/// the torque scale within 3%. Not met (see docs/identify.md): viscous and Coulomb
/// friction, which the chattering makes one effect, and the intervals' cover.
#[test]
fn a_virtual_can_session_gives_the_delay_masses_and_torque_scale() {
    let dir = temp_dir("identify-can");
    let scenario = asset("assets/can/bert2-vcan.toml")
        .replace("duration_s = 10.0", "duration_s = 60.0")
        + TRUE_ARM;
    for seed in 1..=4u64 {
        let seed_text = seed.to_string();
        let name = format!("can{seed}");
        let args = ["--plant", "virtual-can", "--seed", &seed_text];
        let id = identified(&record(&dir, &name, &scenario, &args));
        let figures: Vec<String> = id
            .estimates
            .iter()
            .map(|e| {
                format!(
                    "{} {:.4} ±{:.4}",
                    e.param.name(),
                    e.value,
                    2.0 * e.sigma.unwrap_or(0.0)
                )
            })
            .collect();
        eprintln!("seed {seed}: delay {} {figures:?}", id.delay.periods);
        assert!(
            id.notes
                .iter()
                .any(|n| n.contains("not the arm's velocity")),
            "seed {seed}: {:?}",
            id.notes
        );
        assert_eq!(id.delay.periods, 1, "seed {seed}: the delay {:?}", id.delay);
        for (p, truth) in [
            (Param::Mass(0), 2.82),
            (Param::Mass(1), 3.6),
            (Param::TorqueScale(1), 0.8),
        ] {
            let e = id.estimates[p.index()];
            assert_eq!(e.origin, Origin::Fitted);
            let rel = (e.value - truth).abs() / truth;
            assert!(
                rel <= 0.03,
                "seed {seed}: {} = {} against {truth}",
                p.name(),
                e.value
            );
        }
    }
}

/// The same with the paper's disturbance on (σ 2.2 N·m held 20 ms), seeds 1–4: what holds
/// and is asserted is that the identified arm predicts the held-out part better than the
/// nominal one (measured 8–26×). Not met (see docs/identify.md): the delay (the 60 ms
/// kernel makes one period of shift a small change, which the disturbance swamps: 3, 0, 3
/// and 3 periods were chosen) and the 3% on the masses.
#[test]
fn a_disturbed_virtual_can_session_still_predicts_better_than_the_nominal_arm() {
    let dir = temp_dir("identify-can-disturbed");
    let scenario = asset("assets/can/bert2-vcan.toml")
        .replace("duration_s = 10.0", "duration_s = 60.0")
        .replace("enabled = false", "enabled = true")
        + TRUE_ARM;
    for seed in 1..=4u64 {
        let seed_text = seed.to_string();
        let name = format!("cand{seed}");
        let args = ["--plant", "virtual-can", "--seed", &seed_text];
        let id = identified(&record(&dir, &name, &scenario, &args));
        let v = id.validation.as_ref().expect("validated");
        for i in 0..2 {
            assert!(
                v.identified_rms_deg[i] * 3.0 < v.nominal_rms_deg[i],
                "seed {seed}: {v:?}"
            );
        }
    }
}

/// The bench preset with no `[arm_effects]` (no friction, an exact drive), the
/// disturbance off: Coulomb friction is held at 0 with a note, the rest is found, and
/// the viscous friction comes out as zero within its interval.
#[test]
fn a_frictionless_arm_identifies_with_coulomb_held_and_says_so() {
    let dir = temp_dir("identify-frictionless");
    let scenario = asset("assets/presets/table2.toml").replace("enabled = true", "enabled = false");
    let id = identified(&record(&dir, "ideal", &scenario, &["--duration", "30"]));
    assert!(
        id.notes
            .iter()
            .any(|n| n.contains("Coulomb friction not fitted")),
        "{:?}",
        id.notes
    );
    assert_eq!(id.delay.periods, 0);
    for i in 0..2 {
        assert_eq!(id.estimates[Param::Coulomb(i).index()].origin, Origin::Held);
        let b = id.estimates[Param::Viscous(i).index()];
        let sigma = b.sigma.expect("fitted");
        assert!(
            b.value.abs() <= 2.0 * sigma + 0.01,
            "viscous{} = {} ± {}",
            i + 1,
            b.value,
            2.0 * sigma
        );
    }
    for (p, truth) in [
        (Param::Mass(0), 2.35),
        (Param::Mass(1), 3.0),
        (Param::TorqueScale(1), 1.0),
    ] {
        let e = id.estimates[p.index()].value;
        assert!(
            (e - truth).abs() <= 0.03 * truth,
            "{} = {e} against {truth}",
            p.name()
        );
    }
}

/// `identify` reads only q, q̇, τ and the session's documents of an `.rrd` (through its
/// footer): the samples' motion and the epochs are those of the whole read; a file cut
/// short (no footer) is read whole, up to the cut, and says so.
#[test]
fn the_motion_read_of_an_rrd_is_the_whole_reads_motion_and_a_cut_file_still_reads() {
    use adaptune::recorded::{Needs, read_session_for};
    let dir = temp_dir("identify-motion-read");
    let scenario = asset("assets/presets/table2.toml");
    let file = dir.join("s.toml");
    std::fs::write(&file, &scenario).expect("scenario");
    let rrd = dir.join("s.rrd");
    let o = adaptune(&[
        "run",
        "--scenario",
        s(&file),
        "--rrd",
        s(&rrd),
        "--duration",
        "3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: &Path, needs| read_session_for(p, CsvScenario::Beside, needs).expect("read");
    let (all, motion) = (read(&rrd, Needs::All), read(&rrd, Needs::Motion));
    assert_eq!(all.samples.len(), 3000);
    assert_eq!(motion.samples.len(), all.samples.len());
    assert_eq!(motion.epochs, all.epochs);
    assert!(motion.truncated.is_none());
    for (a, m) in all.samples.iter().zip(&motion.samples) {
        assert_eq!((a.k, a.t_s), (m.k, m.t_s));
        assert_eq!(
            (a.q_rad, a.qdot_rad_s, a.tau_nm),
            (m.q_rad, m.qdot_rad_s, m.tau_nm)
        );
    }
    // What the motion read leaves out is not made up: zero, not another series.
    assert!(
        motion
            .samples
            .iter()
            .all(|m| m.theta_hat_kg == VecN::<2>::zeros())
    );
    let bytes = std::fs::read(&rrd).expect("rrd");
    let cut = dir.join("cut.rrd");
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 4]).expect("cut");
    let c = read(&cut, Needs::Motion);
    assert!(c.truncated.is_some(), "the cut is said");
    assert!(
        c.samples.len() > 1000 && c.samples.len() < 3000,
        "{}",
        c.samples.len()
    );
    for (a, m) in all.samples.iter().zip(&c.samples) {
        assert_eq!(
            (a.q_rad, a.qdot_rad_s, a.tau_nm),
            (m.q_rad, m.qdot_rad_s, m.tau_nm)
        );
    }
}
