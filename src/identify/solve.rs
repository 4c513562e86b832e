//! The solve of the identification: instrumental-variable least squares. The rows are
//! weighted per joint by their residual level and the columns scaled to unit norm (so the
//! condition number compares the parameters and not their units). The regressor's
//! condition comes from the singular values of its QR factor R (nalgebra's SVD); the
//! estimate solves `(Zᵀ A) x = Zᵀ y` by SVD, with Z the instruments (the same terms over
//! an earlier stretch, which the disturbance in a window cannot have moved: plain least
//! squares would be biased by it, as the motion in a window carries the disturbance that
//! is its equation error). The covariance comes from the residuals and allows for their
//! correlation in time (a sandwich over contiguous blocks of windows).

use nalgebra::{DMatrix, DVector};

/// The solved fit.
pub struct Solution {
    /// The fitted parameters, in the order of the columns given.
    pub x: Vec<f64>,
    /// Their covariance.
    pub cov: DMatrix<f64>,
    /// The condition number of the weighted, column-scaled regressor.
    pub condition: f64,
    /// The condition number of the scaled Zᵀ A the estimate solves.
    pub iv_condition: f64,
    /// Per row: y − A x (N·m).
    pub residual: Vec<f64>,
}

/// Solves `A x ≈ y` for rows in `a_rows` (each `cols` long), with row `r` in joint
/// `joint[r]` and time block `block[r]`. `None` when a column is identically zero (that
/// parameter does not enter the rows at all).
pub fn solve(
    a_rows: &[Vec<f64>],
    z_rows: &[Vec<f64>],
    y: &[f64],
    joint: &[usize],
    block: &[usize],
    cols: usize,
) -> Option<Solution> {
    let n = y.len();
    let mut weight = [1.0; 2];
    let mut last = None;
    // Two passes: the second weights each joint's rows by 1/(its residual RMS).
    for _pass in 0..2 {
        let sol = weighted(a_rows, z_rows, y, joint, block, cols, &weight)?;
        let mut ss = [0.0; 2];
        let mut count = [0usize; 2];
        for r in 0..n {
            ss[joint[r]] += sol.residual[r] * sol.residual[r];
            count[joint[r]] += 1;
        }
        for i in 0..2 {
            if count[i] > 0 {
                let rms = (ss[i] / count[i] as f64).sqrt();
                weight[i] = if rms > 0.0 { 1.0 / rms } else { 1.0 };
            }
        }
        last = Some(sol);
    }
    last
}

fn weighted(
    a_rows: &[Vec<f64>],
    z_rows: &[Vec<f64>],
    y: &[f64],
    joint: &[usize],
    block: &[usize],
    cols: usize,
    weight: &[f64; 2],
) -> Option<Solution> {
    let n = y.len();
    let col_norms = |rows: &[Vec<f64>]| -> Vec<f64> {
        let mut ss = vec![0.0f64; cols];
        for (r, row) in rows.iter().enumerate() {
            let w = weight[joint[r]];
            for c in 0..cols {
                ss[c] += (w * row[c]).powi(2);
            }
        }
        ss.into_iter().map(f64::sqrt).collect()
    };
    let scale = col_norms(a_rows);
    let z_scale = col_norms(z_rows);
    let bad = |v: &[f64]| v.iter().any(|&s| s.is_nan() || s <= 0.0 || !s.is_finite());
    if bad(&scale) || bad(&z_scale) {
        return None;
    }
    let a = DMatrix::from_fn(n, cols, |r, c| weight[joint[r]] * a_rows[r][c] / scale[c]);
    let z = DMatrix::from_fn(n, cols, |r, c| weight[joint[r]] * z_rows[r][c] / z_scale[c]);
    let b = DVector::from_fn(n, |r, _| weight[joint[r]] * y[r]);
    let cond = |s: &DVector<f64>| {
        let (max, min) = (s.max(), s.min());
        if min > 0.0 { max / min } else { f64::INFINITY }
    };
    let r_factor = a.clone().qr().r();
    let condition = cond(&r_factor.svd(false, false).singular_values);
    let g = z.transpose() * &a;
    let svd = g.svd(true, true);
    let iv_condition = cond(&svd.singular_values);
    let smax = svd.singular_values.max();
    let rhs = z.transpose() * &b;
    let xs = svd.solve(&rhs, smax * 1e-14).ok()?;
    let x: Vec<f64> = (0..cols).map(|c| xs[c] / scale[c]).collect();
    let residual: Vec<f64> = (0..n)
        .map(|r| y[r] - (0..cols).map(|c| a_rows[r][c] * x[c]).sum::<f64>())
        .collect();
    // G⁻¹ of the scaled system, from its SVD: V S⁻¹ Uᵀ.
    let (u, v_t) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
    let inv_s = DMatrix::from_diagonal(
        &svd.singular_values
            .map(|x| if x > smax * 1e-14 { 1.0 / x } else { 0.0 }),
    );
    let g_inv = v_t.transpose() * inv_s * u.transpose();
    // Meat: Σ over blocks of g gᵀ, g = Σ zᵣ eᵣ over the block's weighted rows.
    let blocks = block.iter().copied().max().map_or(0, |m| m + 1);
    let mut gb = DMatrix::<f64>::zeros(blocks, cols);
    for r in 0..n {
        let e = weight[joint[r]] * residual[r];
        for c in 0..cols {
            gb[(block[r], c)] += z[(r, c)] * e;
        }
    }
    let used = (0..blocks)
        .filter(|&k| (0..cols).any(|c| gb[(k, c)] != 0.0))
        .count()
        .max(2) as f64;
    let meat = gb.transpose() * &gb * (used / (used - 1.0));
    let cov_scaled = &g_inv * meat * g_inv.transpose();
    let cov = DMatrix::from_fn(cols, cols, |i, j| {
        cov_scaled[(i, j)] / (scale[i] * scale[j])
    });
    Some(Solution {
        x,
        cov,
        condition,
        iv_condition,
        residual,
    })
}
