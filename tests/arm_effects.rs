//! The simulated arm's joint, drive and sensor effects (`[arm_effects]`, issue #22 §1),
//! each by what it does: friction only removes energy, the reflected inertia and the
//! torque scale by their effect on known trajectories, the drive's unit and the encoder's
//! counts as staircases, the delay as a shift by whole samples, the current loop as a
//! first-order step response; and with every effect off, the paper's arm bit for bit.

use adaptune::config::{load_scenario, scenario_from_str};
use adaptune::engine::run_direct;
use adaptune::model::{
    ArmGeometry, ArmModel, ArmState, JointFriction, JointModel, Stribeck, VecN, bert2,
    rk4_step_joints,
};
use adaptune::plant::{Plant, SimPlant};
use adaptune::scenario::Scenario;
use std::ops::ControlFlow;

/// A 1 kHz scenario without disturbance, with this `[arm_effects]` body.
fn with_effects(body: &str) -> Scenario<2> {
    let text = format!(
        "rate_hz = 1000.0\nduration_s = 1.0\n[disturbance]\nenabled = false\n[arm_effects]\n{body}"
    );
    scenario_from_str(&text, "test").expect("valid effects")
}

fn active(s: &Scenario<2>) -> SimPlant<2> {
    let mut p = SimPlant::from_scenario(s);
    p.configure().expect("configure");
    p.activate().expect("activate");
    p
}

fn v2(a: f64, b: f64) -> VecN<2> {
    VecN::<2>::new(a, b)
}

fn weightless(arm: &ArmModel<2>) -> ArmModel<2> {
    let mut a = *arm;
    a.geometry.gravity_m_s2 = 0.0;
    a
}

fn total_energy_j(arm: &ArmModel<2>, joints: &JointModel<2>, s: &ArmState<2>) -> f64 {
    arm.energy_j(&s.q_rad, &s.qdot_rad_s) + joints.rotor_energy_j(&s.qdot_rad_s)
}

/// Runs the unforced weightless arm for 2 s at 1 kHz; returns the energies at every step
/// and the work friction did (the trapezoid of q̇·τf).
fn coast(joints: &JointModel<2>) -> (Vec<f64>, f64) {
    let arm = weightless(&bert2());
    let mut s = ArmState {
        q_rad: v2(0.4, -0.3),
        qdot_rad_s: v2(2.0, -3.0),
    };
    let (zero, dt) = (VecN::<2>::zeros(), 1e-3);
    let mut energies = vec![total_energy_j(&arm, joints, &s)];
    let mut dissipated = 0.0;
    for _ in 0..2000 {
        let power = |s: &ArmState<2>| s.qdot_rad_s.dot(&joints.friction_nm(&s.qdot_rad_s));
        let p0 = power(&s);
        s = rk4_step_joints(&arm, joints, &s, &zero, &zero, dt).expect("regular");
        dissipated += 0.5 * (p0 + power(&s)) * dt;
        energies.push(total_energy_j(&arm, joints, &s));
    }
    (energies, dissipated)
}

fn frictional() -> JointModel<2> {
    JointModel {
        friction: [
            JointFriction {
                viscous_nm_s_per_rad: 0.05,
                coulomb_nm: 0.1,
                smoothing_rad_s: 0.01,
                stribeck: Some(Stribeck {
                    breakaway_nm: 0.2,
                    velocity_rad_s: 0.1,
                }),
            },
            JointFriction {
                viscous_nm_s_per_rad: 0.02,
                coulomb_nm: 0.05,
                smoothing_rad_s: 0.05,
                stribeck: None,
            },
        ],
        rotor_inertia_kg_m2: [0.01, 0.005],
    }
}

#[test]
fn with_friction_the_unforced_weightless_arm_only_loses_energy_and_the_loss_is_the_friction_work() {
    let joints = frictional();
    let (e, dissipated) = coast(&joints);
    for (k, w) in e.windows(2).enumerate() {
        assert!(
            w[1] <= w[0],
            "step {k}: energy rose from {} to {} J",
            w[0],
            w[1]
        );
    }
    let (first, last) = (e[0], e[e.len() - 1]);
    assert!(
        last < 0.5 * first,
        "friction removed too little: {first} → {last} J"
    );
    let balance = (first - last - dissipated).abs();
    assert!(
        balance < 1e-4 * (first - last),
        "energy lost {} J vs friction work {dissipated} J",
        first - last
    );
}

#[test]
fn without_friction_the_energy_is_conserved_with_or_without_rotor_inertia() {
    for rotor in [[0.0, 0.0], [0.01, 0.005]] {
        let joints = JointModel {
            rotor_inertia_kg_m2: rotor,
            ..JointModel::IDEAL
        };
        let (e, dissipated) = coast(&joints);
        assert_eq!(dissipated, 0.0);
        let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
        assert!(
            drift < 1e-9 * e[0],
            "rotor {rotor:?}: drift {drift} J of {} J",
            e[0]
        );
    }
}

/// A weightless one-link arm under a constant torque, with viscous friction b and rotor
/// inertia J: q̇(t) = (τ/b)(1 − e^{−t/T}), T = (I + J)/b, and q(t) = q0 + (τ/b)(t − T(1 − e^{−t/T})).
#[test]
fn rotor_inertia_and_viscous_friction_follow_the_known_one_link_trajectory() {
    let arm = ArmModel::<1> {
        geometry: ArmGeometry {
            lengths_m: [0.4],
            radii_m: [0.05],
            gravity_m_s2: 0.0,
        },
        masses_kg: VecN::<1>::new(2.0),
    };
    // I = m (c² + (3ρ² + l²)/12) with c = l/2: m (l²/3 + ρ²/4).
    let link_kg_m2 = 2.0 * (0.4f64.powi(2) / 3.0 + 0.05f64.powi(2) / 4.0);
    let (b, tau) = (0.3, 0.6);
    for rotor in [0.0, 0.05, 0.2] {
        let joints = JointModel::<1> {
            friction: [JointFriction {
                viscous_nm_s_per_rad: b,
                ..JointFriction::NONE
            }],
            rotor_inertia_kg_m2: [rotor],
        };
        let big_t = (link_kg_m2 + rotor) / b;
        let mut s = ArmState {
            q_rad: VecN::<1>::new(0.0),
            qdot_rad_s: VecN::<1>::zeros(),
        };
        let (tau_v, zero, dt) = (VecN::<1>::new(tau), VecN::<1>::zeros(), 1e-3);
        for k in 1..=3000 {
            s = rk4_step_joints(&arm, &joints, &s, &tau_v, &zero, dt).expect("regular");
            let t = k as f64 * dt;
            let decay = (-t / big_t).exp();
            let (qd, q) = (
                tau / b * (1.0 - decay),
                tau / b * (t - big_t * (1.0 - decay)),
            );
            assert!(
                (s.qdot_rad_s[0] - qd).abs() < 1e-10 && (s.q_rad[0] - q).abs() < 1e-10,
                "J = {rotor}, t = {t}: q̇ {} vs {qd}, q {} vs {q}",
                s.qdot_rad_s[0],
                s.q_rad[0]
            );
        }
    }
}

#[test]
fn a_delay_of_d_periods_applies_each_command_exactly_d_samples_later() {
    for d in 0..=2 {
        let mut p = active(&with_effects(&format!("delay_periods = {d}\n")));
        let command = |k: usize| v2(0.5 + 0.01 * k as f64, -0.2 * k as f64);
        for k in 0..20 {
            p.write(&command(k)).expect("write");
            let want = if k < d {
                VecN::<2>::zeros()
            } else {
                command(k - d)
            };
            assert_eq!(p.joint_torque_nm(), want, "delay {d}, sample {k}");
        }
    }
}

#[test]
fn the_drive_rounds_the_command_to_whole_units_of_its_torque_quantum() {
    let mut p = active(&with_effects("torque_quantum_nm = [0.05, 0.01]\n"));
    let mut seen = Vec::new();
    for i in 0..=200 {
        let x = -0.1 + 0.001 * i as f64;
        p.write(&v2(x, 3.0 * x)).expect("write");
        let got = p.joint_torque_nm();
        for (j, q) in [0.05, 0.01].into_iter().enumerate() {
            let units = got[j] / q;
            let wanted = [x, 3.0 * x][j];
            assert!(
                (units - units.round()).abs() < 1e-9,
                "not whole units: {got}"
            );
            assert!(
                (got[j] - wanted).abs() <= 0.5 * q + 1e-12,
                "{wanted} → {}",
                got[j]
            );
        }
        seen.push(got[0]);
    }
    // A staircase: only whole steps up, and every level from −0.1 to 0.1 N·m.
    assert!(
        seen.windows(2)
            .all(|w| w[1] == w[0] || (w[1] - w[0] - 0.05).abs() < 1e-12)
    );
    seen.dedup();
    assert_eq!(seen.len(), 5, "levels {seen:?}");
}

#[test]
fn the_current_loop_lag_is_a_first_order_step_response() {
    let (lag, dt) = ([0.01, 0.002], 1e-3);
    let mut p = active(&with_effects("current_lag_s = [0.01, 0.002]\n"));
    let u = v2(1.0, -2.0);
    let mut impulse = VecN::<2>::zeros();
    for k in 1..=50 {
        p.write(&u).expect("write");
        impulse += p.joint_torque_nm() * dt;
        let t = k as f64 * dt;
        for j in 0..2 {
            // ∫ u (1 − e^{−t/T}) dt = u (t − T (1 − e^{−t/T})).
            let want = u[j] * (t - lag[j] * (1.0 - (-t / lag[j]).exp()));
            assert!(
                (impulse[j] - want).abs() < 1e-12,
                "joint {j}, t = {t}: ∫τ = {} vs {want}",
                impulse[j]
            );
        }
    }
    // After 5 time constants the torque is within e⁻⁵ of the command.
    let last = p.joint_torque_nm();
    assert!((last[0] / u[0] - 1.0).abs() < 0.01 && (last[1] / u[1] - 1.0).abs() < 1e-6);
}

#[test]
fn a_torque_scale_moves_the_arm_as_the_ideal_arm_under_the_scaled_torque() {
    let mut scaled = active(&with_effects("torque_scale = [0.8, 1.25]\n"));
    let mut ideal = active(&with_effects(""));
    let mut unscaled = active(&with_effects(""));
    for k in 0..500 {
        let tau = v2(3.0 + (k as f64 * 0.01).sin(), 1.5);
        scaled.write(&tau).expect("write");
        ideal
            .write(&v2(0.8 * tau[0], 1.25 * tau[1]))
            .expect("write");
        unscaled.write(&tau).expect("write");
    }
    let (a, b) = (scaled.read().expect("read"), ideal.read().expect("read"));
    assert_eq!(a, b, "scaled arm vs ideal arm with the scaled torque");
    let c = unscaled.read().expect("read");
    assert!(
        (a.q_rad - c.q_rad).norm() > 1e-2,
        "the scale did nothing: {a:?} vs {c:?}"
    );
}

#[test]
fn rotor_inertia_slows_the_first_step_from_rest_as_m_plus_j_says() {
    let rotor = [0.2, 0.1];
    let s = with_effects("rotor_inertia_kg_m2 = [0.2, 0.1]\n");
    let mut p = active(&s);
    let q0 = p.read().expect("read").q_rad;
    let tau = v2(4.0, 2.0);
    p.write(&tau).expect("write");
    let dt = s.dt_secs();
    let qdd = p.read().expect("read").qdot_rad_s / dt;
    let arm = s.arm;
    let gravity = adaptune::model::LinkTerms::new(&arm.geometry, &q0).gravity(&arm.masses_kg);
    let m = arm.mass_matrix(&q0);
    let mut mj = m;
    mj[(0, 0)] += rotor[0];
    mj[(1, 1)] += rotor[1];
    let want = mj.cholesky().expect("pd").solve(&(tau - gravity));
    let without = m.cholesky().expect("pd").solve(&(tau - gravity));
    assert!(
        (qdd - want).norm() < 1e-2 * want.norm(),
        "q̈ {qdd} vs (M + J)⁻¹ {want}"
    );
    assert!(
        (qdd - without).norm() > 0.05 * want.norm(),
        "as if J were 0: {without}"
    );
}

#[test]
fn the_encoder_reads_whole_counts_and_the_velocity_is_the_can_plants_filter() {
    let counts = [2048.0, 4096.0];
    let s = with_effects("counts_per_rev = [2048, 4096]\nvelocity_cutoff_hz = 100.0\n");
    let mut p = active(&s);
    let dt = s.dt_secs();
    let alpha = (-std::f64::consts::TAU * 100.0 * dt).exp();
    let mut prev = p.read().expect("read");
    assert_eq!(
        prev.qdot_rad_s,
        VecN::<2>::zeros(),
        "the first reading has q̇ = 0"
    );
    let mut moved_counts = [0i64; 2];
    for _ in 0..300 {
        // Zero torque: the arm swings under gravity.
        p.write(&VecN::<2>::zeros()).expect("write");
        let m = p.read().expect("read");
        let exact = p.arm().state().q_rad;
        for j in 0..2 {
            let step = std::f64::consts::TAU / counts[j];
            let c = m.q_rad[j] / step;
            assert!((c - c.round()).abs() < 1e-6, "joint {j}: {c} counts");
            assert!((m.q_rad[j] - exact[j]).abs() <= 0.5 * step + 1e-12);
            moved_counts[j] += ((m.q_rad[j] - prev.q_rad[j]) / step).round().abs() as i64;
            let want =
                alpha * prev.qdot_rad_s[j] + (1.0 - alpha) * (m.q_rad[j] - prev.q_rad[j]) / dt;
            assert!(
                (m.qdot_rad_s[j] - want).abs() < 1e-12,
                "joint {j}: q̇ {} vs {want}",
                m.qdot_rad_s[j]
            );
        }
        prev = m;
    }
    assert!(
        moved_counts.iter().all(|&c| c > 10),
        "the arm hardly moved: {moved_counts:?}"
    );
}

#[test]
fn measurement_noise_is_seeded_and_has_its_standard_deviation() {
    let read_all = |seed: u64| {
        let s = with_effects(&format!(
            "noise_q_rad = [0.001, 0.002]\nnoise_seed = {seed}\n"
        ));
        let mut p = active(&s);
        (0..2000)
            .map(|_| {
                let exact = p.arm().state().q_rad;
                let m = p.read().expect("read").q_rad - exact;
                p.write(&v2(0.0, 0.0)).expect("write");
                m
            })
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (read_all(7), read_all(7), read_all(8));
    assert_eq!(a, b, "the same seed gives the same noise");
    assert_ne!(a, c, "another seed gives other noise");
    for (j, sigma) in [0.001, 0.002].into_iter().enumerate() {
        let rms = (a.iter().map(|e| e[j] * e[j]).sum::<f64>() / a.len() as f64).sqrt();
        assert!(
            (rms / sigma - 1.0).abs() < 0.1,
            "joint {j}: rms {rms} vs σ {sigma}"
        );
    }
}

fn samples(s: &Scenario<2>, count: u64) -> Vec<String> {
    let mut out = Vec::new();
    run_direct(s, |sample| {
        out.push(format!("{sample:?}"));
        if out.len() as u64 >= count {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .expect("runs");
    out
}

const ALL_OFF: &str = "[arm_effects]
viscous_nm_s_per_rad = [0.0, 0.0]
coulomb_nm = [0.0, 0.0]
coulomb_smoothing_rad_s = 0.02
rotor_inertia_kg_m2 = [0.0, 0.0]
torque_scale = [1.0, 1.0]
torque_quantum_nm = [0.0, 0.0]
current_lag_s = [0.0, 0.0]
delay_periods = 0
counts_per_rev = [0, 0]
noise_q_rad = [0.0, 0.0]
noise_qdot_rad_s = [0.0, 0.0]
noise_seed = 5
";

#[test]
fn an_explicit_all_off_section_gives_the_paper_arm_bit_for_bit() {
    for name in ["table3", "table4", "table5"] {
        let text = adaptune::scenario::paper::builtin(name).expect("built in");
        let plain = load_scenario(name).expect(name);
        let explicit = scenario_from_str(&format!("{text}\n{ALL_OFF}"), name).expect("all off");
        assert!(
            explicit.effects.is_ideal(),
            "{name}: {:?}",
            explicit.effects
        );
        let (a, b) = (samples(&plain, 20_000), samples(&explicit, 20_000));
        assert_eq!(a.len(), 20_000);
        let first = a.iter().zip(&b).position(|(x, y)| x != y);
        assert_eq!(first, None, "{name}: samples differ from sample {first:?}");
    }
}

#[test]
fn effects_round_trip_through_the_scenario_writer() {
    let s = with_effects(
        "viscous_nm_s_per_rad = [0.1, 0.2]\ncoulomb_nm = [0.3, 0.4]\nstribeck_breakaway_nm = [0.5, 0.6]\nstribeck_velocity_rad_s = [0.1, 0.2]\nrotor_inertia_kg_m2 = [0.01, 0.02]\ntorque_scale = [0.9, 1.1]\ntorque_quantum_nm = [0.001, 0.002]\ncurrent_lag_s = [0.001, 0.0005]\ndelay_periods = 1\ncounts_per_rev = [2048, 0]\nvelocity_cutoff_hz = 50.0\nnoise_q_rad = [1e-4, 0.0]\nnoise_seed = 3\n",
    );
    let text = adaptune::config::scenario_to_toml(&s);
    let back = scenario_from_str(&text, "written").expect("reads back");
    assert_eq!(back.effects, s.effects, "{text}");
    let ideal = adaptune::config::scenario_to_toml(&load_scenario("table4").expect("t4"));
    assert!(
        !ideal.contains("arm_effects"),
        "an ideal arm writes no section"
    );
}

#[test]
fn bad_effect_values_are_refused_naming_the_field_and_the_range() {
    let cases = [
        (
            "viscous_nm_s_per_rad = [-0.1, 0.0]",
            "arm_effects.viscous_nm_s_per_rad[0]",
            "[0, 100]",
        ),
        (
            "coulomb_nm = [0.0, nan]",
            "arm_effects.coulomb_nm[1]",
            "not a finite number",
        ),
        ("coulomb_nm = [0.1]", "arm_effects.coulomb_nm", "2 joints"),
        (
            "coulomb_smoothing_rad_s = 0.0",
            "arm_effects.coulomb_smoothing_rad_s",
            "(0, 10]",
        ),
        (
            "stribeck_breakaway_nm = [0.1, 0.1]",
            "arm_effects.stribeck_velocity_rad_s",
            "needs both",
        ),
        (
            "stribeck_breakaway_nm = [0.1, 0.1]\nstribeck_velocity_rad_s = [0.1, 0.0]",
            "arm_effects.stribeck_velocity_rad_s[1]",
            "(0, 100]",
        ),
        (
            "rotor_inertia_kg_m2 = [0.0, -1.0]",
            "arm_effects.rotor_inertia_kg_m2[1]",
            "[0, 100]",
        ),
        (
            "torque_scale = [0.0, 1.0]",
            "arm_effects.torque_scale[0]",
            "(0, 10]",
        ),
        (
            "torque_quantum_nm = [inf, 0.0]",
            "arm_effects.torque_quantum_nm[0]",
            "not a finite",
        ),
        (
            "current_lag_s = [2.0, 0.0]",
            "arm_effects.current_lag_s[0]",
            "[0, 1] s",
        ),
        ("delay_periods = 3", "arm_effects.delay_periods", "0 ..= 2"),
        (
            "counts_per_rev = [8, 2048]",
            "arm_effects.counts_per_rev[0]",
            "16 ..= 1073741824",
        ),
        (
            "velocity_cutoff_hz = -1.0",
            "arm_effects.velocity_cutoff_hz",
            "(0, 100000] Hz",
        ),
        (
            "noise_q_rad = [0.5, 0.0]",
            "arm_effects.noise_q_rad[0]",
            "[0, 0.1] rad",
        ),
        ("friction = 1.0", "arm_effects.friction", "unknown field"),
        (
            "delay_periods = -1",
            "arm_effects.delay_periods",
            "invalid value",
        ),
    ];
    for (body, field, range) in cases {
        let text = format!("[arm_effects]\n{body}\n");
        let err = scenario_from_str(&text, "bad.toml").expect_err(body);
        let msg = err.to_string();
        assert_eq!(err.field(), Some(field), "{body}: {msg}");
        assert!(msg.contains(range), "{body}: {msg} does not say {range}");
    }
}

#[test]
fn bad_compensation_values_are_refused_naming_the_field_and_the_range() {
    let cases = [
        (
            "viscous_nm_s_per_rad = [0.1, -1.0]",
            "compensation.viscous_nm_s_per_rad[1]",
            "[0, 100]",
        ),
        (
            "coulomb_nm = [0.1, 0.2, 0.3]",
            "compensation.coulomb_nm",
            "2 joints",
        ),
        (
            "coulomb_smoothing_rad_s = nan",
            "compensation.coulomb_smoothing_rad_s",
            "not a finite",
        ),
        (
            "stribeck_breakaway_nm = [0.1, 0.1]",
            "compensation.stribeck_breakaway_nm",
            "unknown field",
        ),
    ];
    for (body, field, range) in cases {
        let err =
            scenario_from_str(&format!("[compensation]\n{body}\n"), "bad.toml").expect_err(body);
        let msg = err.to_string();
        assert_eq!(err.field(), Some(field), "{body}: {msg}");
        assert!(msg.contains(range), "{body}: {msg} does not say {range}");
    }
}
