//! End to end over the in-memory bus: CanPlant (behind Limited) with two virtual EPOS
//! drives on the simulated BERT II arm, driven by the paper's controller (Table 2 gains,
//! SR demand, 1 kHz, 10 s, no disturbance), compared with the pure simulation of the
//! same scenario with the bus's effects (`with_bus_effects`): one period of transport
//! delay (the drives take a synchronous RPDO's torque at the next SYNC, as CANopen drives
//! do), the drives' torque units, the encoders and the master's velocity filter.

mod can_common;

use adaptune::control::{Algorithm, Controller, Gains};
use adaptune::engine::sim_engine;
use adaptune::plant::Plant;
use adaptune::scenario::sr_demand;
use can_common::*;

struct Run {
    iae_q_rad: [f64; 2],
    theta_final_kg: [f64; 2],
    iae_theta_kg: [f64; 2],
    peak_tau_nm: [f64; 2],
}

fn pure_run() -> Run {
    let mut s = scenario();
    s.effects = adaptune::plant::can::with_bus_effects(&s.effects, &settings());
    let (mut sim, _) = sim_engine(&s).expect("CAN end-to-end run");
    let mut run = Run {
        iae_q_rad: [0.0; 2],
        theta_final_kg: [0.0; 2],
        iae_theta_kg: [0.0; 2],
        peak_tau_nm: [0.0; 2],
    };
    let dt = s.dt_secs();
    for _ in 0..s.sample_count() {
        let sample = sim.period().expect("CAN end-to-end run");
        for i in 0..2 {
            run.iae_q_rad[i] += (sample.q_rad[i] - sample.qd_rad[i]).abs() * dt / s.duration_s;
            run.iae_theta_kg[i] +=
                (sample.theta_hat_kg[i] - s.arm.masses_kg[i]).abs() * dt / s.duration_s;
            run.peak_tau_nm[i] = run.peak_tau_nm[i].max(sample.tau_nm[i].abs());
            run.theta_final_kg[i] = sample.theta_hat_kg[i];
        }
    }
    run
}

fn can_run() -> (Run, adaptune::plant::can::CanCounters) {
    let s = scenario();
    // The same experiment as the pure run: the paper's law, Table 2, the SR demand.
    assert_eq!(s.gains, Gains::default());
    assert_eq!(s.algorithm, Algorithm::Novel);
    let demand = sr_demand();
    assert_eq!(s.demand, demand);
    let mut rig = rig(Default::default());
    rig.plant.configure().expect("CAN end-to-end run");
    rig.plant.activate().expect("CAN end-to-end run");
    let (mut ctrl, _) = Controller::new(
        s.arm.geometry,
        Gains::default(),
        Algorithm::Novel,
        s.rate_hz,
        s.initial.theta_hat_kg,
    )
    .expect("CAN end-to-end run");
    let mut run = Run {
        iae_q_rad: [0.0; 2],
        theta_final_kg: [0.0; 2],
        iae_theta_kg: [0.0; 2],
        peak_tau_nm: [0.0; 2],
    };
    let dt = s.dt_secs();
    for k in 0..s.sample_count() {
        let m = rig.plant.read().expect("CAN end-to-end run");
        let d = demand.at(k as f64 * dt);
        let out = ctrl.step(&m, &d).expect("CAN end-to-end run");
        rig.plant.write(&out.tau_nm).expect("CAN end-to-end run");
        // The true arm (not the quantised measurement) at this sample.
        let q_true = rig.with_bench(|b| b.arm().state().q_rad);
        for i in 0..2 {
            run.iae_q_rad[i] += (q_true[i] - d.q_rad[i]).abs() * dt / s.duration_s;
            run.iae_theta_kg[i] +=
                (out.theta_hat[i] - s.arm.masses_kg[i]).abs() * dt / s.duration_s;
            run.theta_final_kg[i] = out.theta_hat[i];
        }
    }
    run.peak_tau_nm = rig.with_bench(|b| b.peak_tau_nm);
    (run, rig.plant.inner().counters())
}

#[test]
fn can_loop_tracks_like_the_pure_simulation() {
    let pure = pure_run();
    let (can, counters) = can_run();
    eprintln!(
        "pure: iae_q {:?} iae_theta {:?} theta {:?} peak {:?}",
        pure.iae_q_rad, pure.iae_theta_kg, pure.theta_final_kg, pure.peak_tau_nm
    );
    eprintln!(
        "can:  iae_q {:?} iae_theta {:?} theta {:?} peak {:?}",
        can.iae_q_rad, can.iae_theta_kg, can.theta_final_kg, can.peak_tau_nm
    );
    eprintln!("counters: {counters:?}");
    assert_eq!(counters.cycles, 10_000);
    assert_eq!(counters.tpdo_missed, 0);
    assert_eq!(counters.tpdo_late, 0);
    assert_eq!(counters.foreign_frames, 0);
    assert_eq!(counters.garbled_frames, 0);
    // Two drives, a heartbeat every 50 ms each, over 10 s.
    assert!(counters.heartbeats >= 2 * 199, "{counters:?}");

    // Why the two runs differ, and by how much they may.
    //
    // The bench integrates the same arm with the same RK4 step, the same zero-order hold
    // and the same one-period delay as the pure simulation here, and the pure run's
    // sensor and drive quantise as the bus does (`with_bus_effects`):
    // - position: one count is 2π / (2048 · 160) = 1.9e-5 rad (the bus floors a count,
    //   the simulated encoder rounds it);
    // - velocity: the 100 Hz filtered backward difference of the counts, in both;
    // - torque: commands are whole mA (4.8e-3 N·m at the joint) or whole per mille
    //   (0.02 N·m at the joint).
    // Only the rounding differs, by under a count, far below the 1 kHz sliding loop's own
    // chattering (Γ·ω1·dt = 0.6 kg per step on Θ̂, Kr1 = 10 N·m switching on r). The
    // discrete sliding loop is chaotic (SPEC §7), so the traces decorrelate, but
    // aggregates stay within the chattering spread. The bound is 10 % of the pure value
    // plus one count for q and 0.05 kg for Θ. Without the bus's delay in the pure run,
    // E_IAE(q) of joint 1 is 15 % apart.
    let count_rad = std::f64::consts::TAU / (2048.0 * 160.0);
    for i in 0..2 {
        let (p, c) = (pure.iae_q_rad[i], can.iae_q_rad[i]);
        assert!(
            (c - p).abs() <= 0.1 * p + count_rad,
            "joint {i}: E_IAE(q) CAN {c:.5} vs pure {p:.5} rad"
        );
        let (p, c) = (pure.iae_theta_kg[i], can.iae_theta_kg[i]);
        assert!(
            (c - p).abs() <= 0.1 * p + 0.05,
            "link {i}: E_IAE(m) CAN {c:.4} vs pure {p:.4} kg"
        );
        // The final estimates chatter by ±Γ·ω1·dt around the true masses in both runs.
        let (p, c) = (pure.theta_final_kg[i], can.theta_final_kg[i]);
        assert!(
            (c - p).abs() <= 1.2,
            "link {i}: final m̂ CAN {c:.3} vs pure {p:.3} kg"
        );
        // Never a torque beyond the limits (Limited clamps, drives clamp to their current).
        let joint_limit = limits().tau_max_nm[i];
        assert!(
            can.peak_tau_nm[i] <= joint_limit + 1e-9,
            "{:?}",
            can.peak_tau_nm
        );
    }
}
