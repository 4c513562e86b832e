//! Small numeric helpers for the law: guarded unit vectors and symmetric eigenvalues.

use crate::model::{MatN, VecN};

/// Below this norm a vector counts as zero for the unit-vector terms (SPEC §2, §5).
pub const ZERO_NORM: f64 = 1e-12;

/// `x/‖x‖` with a documented guard, or `x/max(‖x‖, ε)` with a boundary layer ε > 0.
///
/// - ε = 0 (the paper's law): the unit vector, and exactly zero when `‖x‖ < 1e-12`.
/// - ε > 0: the boundary layer `x/max(‖x‖, ε)`, continuous and zero at zero.
///
/// Never returns NaN for finite input.
pub fn unit_or_zero<const N: usize>(x: &VecN<N>, eps: f64) -> VecN<N> {
    let norm = x.norm();
    let denom = norm.max(eps);
    if denom < ZERO_NORM {
        VecN::<N>::zeros()
    } else {
        x / denom
    }
}

/// The smallest and largest eigenvalue of a symmetric matrix (its symmetric part is used).
/// Closed form for 1×1 and 2×2; cyclic Jacobi rotations (stack-only) otherwise.
pub fn symmetric_extreme_eigenvalues<const N: usize>(a: &MatN<N>) -> (f64, f64) {
    let s = (a + a.transpose()) * 0.5;
    match N {
        1 => (s[(0, 0)], s[(0, 0)]),
        2 => {
            let mean = 0.5 * (s[(0, 0)] + s[(1, 1)]);
            let half_diff = 0.5 * (s[(0, 0)] - s[(1, 1)]);
            let radius = half_diff.hypot(s[(0, 1)]);
            (mean - radius, mean + radius)
        }
        _ => {
            let d = jacobi_eigenvalues(s);
            (d.min(), d.max())
        }
    }
}

/// The eigenvalues of a symmetric matrix by cyclic Jacobi rotations (at most 30 sweeps).
fn jacobi_eigenvalues<const N: usize>(mut a: MatN<N>) -> VecN<N> {
    for _sweep in 0..30 {
        let mut off = 0.0;
        for p in 0..N {
            for q in (p + 1)..N {
                off += a[(p, q)] * a[(p, q)];
            }
        }
        if off <= 1e-30 * (a.norm_squared() + f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..N {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..N {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
            }
        }
    }
    a.diagonal()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_of_zero_vector_is_zero() {
        let z = VecN::<3>::zeros();
        assert_eq!(unit_or_zero(&z, 0.0), z);
        assert_eq!(unit_or_zero(&z, 0.5), z);
    }

    #[test]
    fn unit_vector_has_unit_norm_and_boundary_layer_scales() {
        let x = VecN::<2>::new(3.0, 4.0);
        assert!((unit_or_zero(&x, 0.0).norm() - 1.0).abs() < 1e-15);
        assert!((unit_or_zero(&x, 10.0).norm() - 0.5).abs() < 1e-15);
    }

    #[test]
    fn eigenvalues_match_general_solver() {
        let a = MatN::<2>::new(2.0, 0.5, 0.5, 1.0);
        let (lo, hi) = symmetric_extreme_eigenvalues(&a);
        let ev = a.symmetric_eigenvalues();
        assert!((lo - ev.min()).abs() < 1e-12 && (hi - ev.max()).abs() < 1e-12);
        let b = MatN::<3>::new(4.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 1.0);
        let (lo3, hi3) = symmetric_extreme_eigenvalues(&b);
        let ev3 = b.symmetric_eigenvalues();
        assert!((lo3 - ev3.min()).abs() < 1e-10, "{lo3} vs {}", ev3.min());
        assert!((hi3 - ev3.max()).abs() < 1e-10, "{hi3} vs {}", ev3.max());
    }
}
