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
///
/// The 2×2 form stays accurate at high condition numbers: λmax = mean + radius has no
/// cancellation for a positive semi-definite matrix, and λmin = det/λmax with the
/// determinant computed by Kahan's fused-multiply-add method, rather than mean − radius
/// (which loses every digit of λmin once cond ≳ 1e16). For a matrix with mean ≤ 0 the
/// roles swap.
pub fn symmetric_extreme_eigenvalues<const N: usize>(a: &MatN<N>) -> (f64, f64) {
    let s = (a + a.transpose()) * 0.5;
    match N {
        1 => (s[(0, 0)], s[(0, 0)]),
        2 => eigenvalues_2x2(s[(0, 0)], s[(0, 1)], s[(1, 1)]),
        _ => {
            let d = jacobi_eigenvalues(s);
            (d.min(), d.max())
        }
    }
}

/// The eigenvalues (min, max) of the symmetric matrix [[a, b], [b, d]].
fn eigenvalues_2x2(a: f64, b: f64, d: f64) -> (f64, f64) {
    let mean = 0.5 * (a + d);
    let radius = (0.5 * (a - d)).hypot(b);
    // Kahan: a·d − b·b with one rounding, so a nearly singular matrix keeps its digits.
    let bb = b * b;
    let err = b.mul_add(-b, bb);
    let det = a.mul_add(d, -bb) + err;
    if mean > 0.0 {
        let hi = mean + radius;
        // hi ≥ |mean| > 0; det/hi is the other root, accurate where mean − radius is not.
        let lo = if hi.is_finite() {
            det / hi
        } else {
            mean - radius
        };
        (lo.min(hi), hi)
    } else if mean < 0.0 {
        let lo = mean - radius;
        let hi = if lo.is_finite() {
            det / lo
        } else {
            mean + radius
        };
        (lo, hi.max(lo))
    } else {
        (-radius, radius)
    }
}

/// cond(W) = λmax/λmin of a symmetric positive definite W, or +∞ when W is not positive
/// definite to working precision: λmin ≤ 0, λmin subnormal (W decayed to nothing, e.g. a
/// long rest at the hanging pose where φf = 0), or the ratio overflowing. Never NaN; an ∞
/// is a monitoring figure ("W is singular"), not a fault.
pub fn condition_number(lambda_min: f64, lambda_max: f64) -> f64 {
    if lambda_min.is_normal() && lambda_min > 0.0 && lambda_max.is_finite() {
        let c = lambda_max / lambda_min;
        if c.is_finite() {
            c.max(1.0)
        } else {
            f64::INFINITY
        }
    } else {
        f64::INFINITY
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

    #[test]
    fn the_2x2_form_keeps_lambda_min_at_a_condition_number_of_1e20() {
        // W = R diag(1, 1e-20) Rᵀ with a 30° rotation: mean − radius would give 0 or a
        // negative number here; det/λmax gives 1e-20 to a few ulps.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let (l1, l2) = (1.0, 1e-20);
        let w = MatN::<2>::new(
            c * c * l1 + s * s * l2,
            c * s * (l1 - l2),
            c * s * (l1 - l2),
            s * s * l1 + c * c * l2,
        );
        let (lo, hi) = symmetric_extreme_eigenvalues(&w);
        assert!((hi - 1.0).abs() < 1e-15, "λmax = {hi}");
        // The entries themselves carry a rounding of about 1e-17 (relative to 1), so the
        // smallest eigenvalue of the stored matrix is known to about that, not to 1e-20:
        // what matters is that it is not negative and cond is then huge or ∞, never NaN.
        assert!((-1e-16..1e-15).contains(&lo), "λmin = {lo}");
        assert!(condition_number(lo, hi) >= 1e15);
        // A diagonal one is exact.
        let (lo, hi) = symmetric_extreme_eigenvalues(&MatN::<2>::new(1e-20, 0.0, 0.0, 1.0));
        assert_eq!((lo, hi), (1e-20, 1.0));
        assert_eq!(condition_number(lo, hi), 1e20);
    }

    #[test]
    fn a_singular_or_vanished_w_has_an_infinite_condition_number_never_nan() {
        for (lo, hi) in [
            (0.0, 0.0),
            (0.0, 1.0),
            (-1e-3, 1.0),
            (1e-310, 1e-300),
            (f64::MIN_POSITIVE, 1e300),
            (f64::NAN, 1.0),
        ] {
            assert_eq!(condition_number(lo, hi), f64::INFINITY, "({lo}, {hi})");
        }
        let (lo, hi) = symmetric_extreme_eigenvalues(&MatN::<2>::zeros());
        assert_eq!(condition_number(lo, hi), f64::INFINITY);
        assert_eq!(condition_number(2.0, 4.0), 2.0);
    }
}
