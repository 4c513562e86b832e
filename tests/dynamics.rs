//! Properties of the arm dynamics (SPEC §1): M symmetric positive definite, Ṁ − 2V
//! skew-symmetric, the regressor reproducing M a + V b + G, and energy conservation of the
//! unforced arm under RK4, for the 2-link BERT II preset and a 3-link chain.

use adaptune::control::symmetric_extreme_eigenvalues;
use adaptune::model::{
    ArmGeometry, ArmModel, ArmState, LinkTerms, MatN, VecN, bert2, rk4_step, rk4_step_generic,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn three_link() -> ArmModel<3> {
    ArmModel {
        geometry: ArmGeometry {
            lengths_m: [0.3, 0.25, 0.2],
            radii_m: [0.04, 0.035, 0.03],
            gravity_m_s2: 9.81,
        },
        masses_kg: VecN::<3>::new(2.0, 1.5, 1.0),
    }
}

fn random_vec<const N: usize>(rng: &mut ChaCha8Rng, scale: f64) -> VecN<N> {
    VecN::<N>::from_fn(|_, _| rng.random_range(-scale..scale))
}

fn check_properties<const N: usize>(arm: &ArmModel<N>, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for case in 0..500 {
        let q = random_vec::<N>(&mut rng, std::f64::consts::PI);
        let qd = random_vec::<N>(&mut rng, 3.0);
        let a = random_vec::<N>(&mut rng, 5.0);
        let b = random_vec::<N>(&mut rng, 3.0);
        let terms = LinkTerms::new(&arm.geometry, &q);
        let theta = &arm.masses_kg;
        let m = terms.mass_matrix(theta);

        // M symmetric positive definite.
        assert!(
            (m - m.transpose()).norm() < 1e-12,
            "case {case}: M not symmetric\n{m}"
        );
        let (min_eig, _) = symmetric_extreme_eigenvalues(&m);
        assert!(m.cholesky().is_some(), "case {case}: no Cholesky factor");
        assert!(
            min_eig > 1e-6,
            "case {case}: M not positive definite, λmin = {min_eig}"
        );

        // Ṁ equals the numeric derivative of M along q̇.
        let h = 1e-6;
        let m_plus = LinkTerms::new(&arm.geometry, &(q + qd * h)).mass_matrix(theta);
        let m_minus = LinkTerms::new(&arm.geometry, &(q - qd * h)).mass_matrix(theta);
        let numeric = (m_plus - m_minus) / (2.0 * h);
        let mdot = terms.mass_matrix_dot(theta, &qd);
        assert!(
            (numeric - mdot).norm() < 1e-6,
            "case {case}: Ṁ\n{mdot}\nvs numeric\n{numeric}"
        );

        // Ṁ − 2V skew-symmetric (property 1).
        let v = terms.coriolis(theta, &qd);
        let s: MatN<N> = mdot - v * 2.0;
        assert!(
            (s + s.transpose()).norm() < 1e-10,
            "case {case}: Ṁ − 2V not skew\n{s}"
        );

        // φ(q, q̇, a, b)Θ = M a + V b + G (property 2).
        let phi = terms.regressor(&qd, &a, &b);
        let direct = m * a + v * b + terms.gravity(theta);
        assert!(
            (phi * theta - direct).norm() < 1e-10,
            "case {case}: regressor mismatch"
        );

        // The four controller regressors agree with their definitions.
        let reg = terms.regressors(&qd, &b, &a);
        assert!((reg.phi - terms.regressor(&qd, &a, &b)).norm() < 1e-12);
        assert!((reg.phi_m1 * theta - m * qd).norm() < 1e-10);
        assert!((reg.phi_m2 * theta + mdot * qd).norm() < 1e-10);
        assert!((reg.phi_vg * theta - (v * qd + terms.gravity(theta))).norm() < 1e-10);
    }
}

#[test]
fn two_link_bert2_dynamics_properties() {
    check_properties(&bert2(), 1);
}

#[test]
fn three_link_chain_dynamics_properties() {
    check_properties(&three_link(), 2);
}

/// The largest absolute difference, relative to the larger magnitude (at least 1).
fn rel_diff<const R: usize, const C: usize>(
    a: &nalgebra::SMatrix<f64, R, C>,
    b: &nalgebra::SMatrix<f64, R, C>,
) -> f64 {
    (a - b).amax() / a.amax().max(b.amax()).max(1.0)
}

#[test]
fn the_two_link_closed_form_equals_the_generic_model() {
    // The hot path for N = 2 is a closed form behind the same API; it must be the
    // generic unit-term model to 1e-12 over random states, for random geometry too.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for case in 0..2000 {
        let arm = if case % 2 == 0 {
            bert2()
        } else {
            ArmModel {
                geometry: ArmGeometry {
                    lengths_m: [rng.random_range(0.1..1.0), rng.random_range(0.1..1.0)],
                    radii_m: [rng.random_range(0.01..0.1), rng.random_range(0.01..0.1)],
                    gravity_m_s2: 9.81,
                },
                masses_kg: VecN::<2>::new(rng.random_range(0.5..10.0), rng.random_range(0.5..10.0)),
            }
        };
        let q = random_vec::<2>(&mut rng, 2.0 * std::f64::consts::PI);
        let qd = random_vec::<2>(&mut rng, 6.0);
        let u = random_vec::<2>(&mut rng, 6.0);
        let ud = random_vec::<2>(&mut rng, 20.0);
        let tau = random_vec::<2>(&mut rng, 40.0);
        let td = random_vec::<2>(&mut rng, 5.0);

        let fast = arm.geometry.regressors(&q, &qd, &u, &ud);
        let generic = LinkTerms::new(&arm.geometry, &q).regressors(&qd, &u, &ud);
        for (name, a, b) in [
            ("φ", fast.phi, generic.phi),
            ("φm1", fast.phi_m1, generic.phi_m1),
            ("φm2", fast.phi_m2, generic.phi_m2),
            ("φvg", fast.phi_vg, generic.phi_vg),
        ] {
            assert!(
                rel_diff(&a, &b) < 1e-12,
                "case {case}: {name}\n{a}\nvs generic\n{b}"
            );
        }

        let state = ArmState {
            q_rad: q,
            qdot_rad_s: qd,
        };
        let fast = arm.acceleration(&state, &tau, &td).expect("M > 0");
        let generic = arm.acceleration_generic(&state, &tau, &td).expect("M > 0");
        assert!(
            rel_diff(&fast, &generic) < 1e-12,
            "case {case}: q̈ {fast} vs {generic}"
        );

        // One RK4 step at the bench and the paper's rates, and a large one.
        for dt in [1e-3, 1e-4, 0.05] {
            let fast = rk4_step(&arm, &state, &tau, &td, dt).expect("finite");
            let generic = rk4_step_generic(&arm, &state, &tau, &td, dt).expect("finite");
            assert!(
                rel_diff(&fast.q_rad, &generic.q_rad) < 1e-12
                    && rel_diff(&fast.qdot_rad_s, &generic.qdot_rad_s) < 1e-12,
                "case {case}, dt {dt}: {fast:?} vs {generic:?}"
            );
        }
    }
}

fn energy_drift<const N: usize>(arm: &ArmModel<N>, q0: VecN<N>, seconds: f64, dt: f64) -> f64 {
    let mut s = ArmState {
        q_rad: q0,
        qdot_rad_s: VecN::<N>::zeros(),
    };
    let zero = VecN::<N>::zeros();
    let e0 = arm.energy_j(&s.q_rad, &s.qdot_rad_s);
    let mut worst: f64 = 0.0;
    let steps = (seconds / dt).round() as usize;
    for _ in 0..steps {
        s = rk4_step(arm, &s, &zero, &zero, dt).expect("unforced arm stays regular");
        worst = worst.max((arm.energy_j(&s.q_rad, &s.qdot_rad_s) - e0).abs());
    }
    worst
}

#[test]
fn unforced_two_link_arm_conserves_energy_within_rk4_error() {
    let arm = bert2();
    let q0 = VecN::<2>::new(1.2, -0.8);
    let drift = energy_drift(&arm, q0, 10.0, 1e-3);
    // The arm swings through about 20 J of potential energy.
    assert!(drift < 1e-5, "energy drift {drift} J");
    // And the error shrinks as dt⁴: halving dt cuts it by about 16.
    let finer = energy_drift(&arm, q0, 10.0, 5e-4);
    assert!(
        finer < drift / 8.0,
        "dt/2 drift {finer} J vs dt drift {drift} J"
    );
}

#[test]
fn unforced_three_link_arm_conserves_energy_within_rk4_error() {
    let drift = energy_drift(&three_link(), VecN::<3>::new(1.0, -0.5, 0.7), 10.0, 1e-3);
    assert!(drift < 1e-5, "energy drift {drift} J");
}

#[test]
fn the_arm_falls_the_right_way() {
    // Held at 90° and released, the shoulder accelerates back towards hanging (q → 0).
    let arm = bert2();
    let s = ArmState {
        q_rad: VecN::<2>::new(std::f64::consts::FRAC_PI_2, 0.0),
        qdot_rad_s: VecN::<2>::zeros(),
    };
    let acc = arm
        .acceleration(&s, &VecN::<2>::zeros(), &VecN::<2>::zeros())
        .expect("regular");
    assert!(acc[0] < 0.0, "shoulder acceleration {}", acc[0]);
}

#[test]
fn the_two_link_closed_form_with_joint_friction_and_rotor_inertia_equals_the_generic_model() {
    use adaptune::model::{
        JointFriction, JointModel, Stribeck, rk4_step_joints, rk4_step_joints_generic,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let arm = bert2();
    for case in 0..1000 {
        let friction = |rng: &mut ChaCha8Rng| JointFriction {
            viscous_nm_s_per_rad: rng.random_range(0.0..1.0),
            coulomb_nm: rng.random_range(0.0..2.0),
            smoothing_rad_s: rng.random_range(0.001..0.5),
            stribeck: (case % 3 == 0).then(|| Stribeck {
                breakaway_nm: rng.random_range(0.0..3.0),
                velocity_rad_s: rng.random_range(0.01..1.0),
            }),
        };
        let joints = JointModel {
            friction: [friction(&mut rng), friction(&mut rng)],
            rotor_inertia_kg_m2: [rng.random_range(0.0..0.5), rng.random_range(0.0..0.5)],
        };
        let state = ArmState {
            q_rad: random_vec::<2>(&mut rng, std::f64::consts::PI),
            qdot_rad_s: random_vec::<2>(&mut rng, 3.0),
        };
        let tau = random_vec::<2>(&mut rng, 40.0);
        let td = random_vec::<2>(&mut rng, 5.0);
        for dt in [1e-3, 1e-4] {
            let fast = rk4_step_joints(&arm, &joints, &state, &tau, &td, dt).expect("finite");
            let generic =
                rk4_step_joints_generic(&arm, &joints, &state, &tau, &td, dt).expect("finite");
            assert!(
                rel_diff(&fast.q_rad, &generic.q_rad) < 1e-12
                    && rel_diff(&fast.qdot_rad_s, &generic.qdot_rad_s) < 1e-12,
                "case {case}, dt {dt}: {fast:?} vs {generic:?}"
            );
        }
        // Ideal joints take the paper's step itself, bit for bit.
        let ideal = rk4_step_joints(&arm, &JointModel::IDEAL, &state, &tau, &td, 1e-3);
        assert_eq!(ideal, rk4_step(&arm, &state, &tau, &td, 1e-3));
    }
}
