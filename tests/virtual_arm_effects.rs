//! The virtual CAN arm has the scenario's `[arm_effects]` as the simulated arm has them
//! (#22 §4): friction, reflected inertia, a torque scale, a current-loop lag and a delay,
//! with the drives' own torque unit and encoder counts, and the synchronous RPDO's one
//! period of delay. A closed-loop run over the in-memory CAN bus is compared with the
//! simulated arm with the same effects, and with the virtual arm without them.

mod cli_support;
use cli_support::{adaptune, s, temp_dir};

use std::path::Path;

/// A bench arm: friction, inertia, a torque scale of 0.8 on joint 2 (a drive whose torque
/// constant is 20% low), a 0.2 ms current loop, and the one period of delay a torque sent
/// after a SYNC has over CANopen.
const EFFECTS: &str = "
[arm_effects]
viscous_nm_s_per_rad = [0.5, 0.3]
coulomb_nm = [0.4, 0.3]
rotor_inertia_kg_m2 = [0.05, 0.03]
torque_scale = [1.0, 0.8]
current_lag_s = [0.0002, 0.0002]
delay_periods = 1
";

/// What the rehearsal's `[can]` drives add on a bus, as `[arm_effects]` keys for the
/// simulated arm (`with_bus_effects`; its unit test checks these figures): the EPOS2's
/// 1 mA and the EPOS4's 1 ‰ at the joint, 2048 counts through 160:1, and the master's
/// 100 Hz filtered velocity. The delay is already in [`EFFECTS`].
const BUS: &str = "torque_quantum_nm = [0.004832, 0.02048]
counts_per_rev = [327680, 327680]
velocity_cutoff_hz = 100.0
";

/// The CAN rehearsal scenario (Table 2 gains, SR demand, 1 kHz, no disturbance), 20 s,
/// with `extra` appended.
fn scenario(dir: &Path, name: &str, extra: &str) -> String {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/can/bert2-vcan.toml"),
    )
    .expect("the CAN example");
    let text = base.replace("duration_s = 10.0", "duration_s = 20.0") + extra;
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("scenario");
    s(&path).to_string()
}

/// The run's E_IAE of the masses and the mean m̂ over its second half (kg), per link.
struct Figures {
    iae_mass_kg: [f64; 2],
    mean_late_theta_kg: [f64; 2],
}

fn run(dir: &Path, scenario: &str, plant: &str, tag: &str) -> Figures {
    let csv = dir.join(format!("{tag}.csv"));
    let out = adaptune(&[
        "run",
        "--scenario",
        scenario,
        "--algo",
        "novel",
        "--plant",
        plant,
        "--json",
        "--csv",
        s(&csv),
    ]);
    assert!(
        out.status.success(),
        "{tag}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let metrics = &json["runs"][0]["metrics"];
    let iae = |i: usize| metrics["iae_mass_kg"][i].as_f64().expect("E_IAE");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (t, m1, m2) = (col("t_s"), col("m_hat1_kg"), col("m_hat2_kg"));
    let (mut sum, mut n) = ([0.0; 2], 0.0);
    for line in lines {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().expect("cell")).collect();
        if cells[t] >= 10.0 {
            sum[0] += cells[m1];
            sum[1] += cells[m2];
            n += 1.0;
        }
    }
    Figures {
        iae_mass_kg: [iae(0), iae(1)],
        mean_late_theta_kg: [sum[0] / n, sum[1] / n],
    }
}

#[test]
fn the_virtual_can_arm_moves_like_the_simulated_arm_with_the_same_effects() {
    let dir = temp_dir("virtual-arm-effects");
    let with = scenario(&dir, "effects", EFFECTS);
    let with_bus = scenario(&dir, "effects-bus", &format!("{EFFECTS}{BUS}"));
    let without = scenario(&dir, "ideal", "");
    let sim = run(&dir, &with_bus, "sim", "sim");
    let can = run(&dir, &with, "virtual-can", "can");
    let can_ideal = run(&dir, &without, "virtual-can", "can-ideal");
    eprintln!(
        "E_IAE(M) sim {:?} can {:?} can-ideal {:?}; late m̂ sim {:?} can {:?} can-ideal {:?}",
        sim.iae_mass_kg,
        can.iae_mass_kg,
        can_ideal.iae_mass_kg,
        sim.mean_late_theta_kg,
        can.mean_late_theta_kg,
        can_ideal.mean_late_theta_kg
    );
    for i in 0..2 {
        // The sliding loop is chaotic, so traces decorrelate (see tests/can_end_to_end.rs);
        // the aggregates agree within the rounding's spread (the bus floors a count, the
        // simulated encoder rounds it): measured 0.1 % on E_IAE(M) and 0.002 kg on m̂.
        let (p, c) = (sim.iae_mass_kg[i], can.iae_mass_kg[i]);
        assert!(
            (c - p).abs() <= 0.03 * p + 0.01,
            "link {}: E_IAE(M) CAN {c:.3} vs sim {p:.3} kg",
            i + 1
        );
        let (p, c) = (sim.mean_late_theta_kg[i], can.mean_late_theta_kg[i]);
        assert!(
            (c - p).abs() <= 0.02 * p.abs() + 0.02,
            "link {}: late mean m̂ CAN {c:.3} vs sim {p:.3} kg",
            i + 1
        );
    }
    // The effects are there: joint 2's torque scale of 0.8 and the friction bias m̂2 well
    // away from what the ideal virtual arm gives.
    let shift = (can.mean_late_theta_kg[1] - can_ideal.mean_late_theta_kg[1]).abs();
    assert!(
        shift > 0.3,
        "m̂2 with the effects {:.3} vs without {:.3} kg",
        can.mean_late_theta_kg[1],
        can_ideal.mean_late_theta_kg[1]
    );
}
