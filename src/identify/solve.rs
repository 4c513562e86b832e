//! The solve of the identification: instrumental-variable least squares. The rows are
//! weighted per joint by their residual level and the columns scaled to unit norm (so the
//! condition number compares the parameters and not their units). The regressor's
//! condition comes from the singular values of its QR factor R (nalgebra's SVD; R is
//! accumulated over blocks of rows, so no QR of the whole tall matrix is held); the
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
    /// The rows' weight per joint in the final pass ([`condition`] takes it).
    pub weight: [f64; 2],
    /// The condition number of the scaled Zᵀ A the estimate solves.
    pub iv_condition: f64,
    /// Per row: y − A x (N·m).
    pub residual: Vec<f64>,
}

/// Solves `A x ≈ y` for the columns `cols` of the rows in `a_rows` (instruments `z_rows`),
/// with row `r` in joint `joint[r]` and time block `block[r]`. `None` when a column is
/// identically zero (that parameter does not enter the rows at all).
pub fn solve<const W: usize>(
    a_rows: &[[f64; W]],
    z_rows: &[[f64; W]],
    y: &[f64],
    joint: &[usize],
    block: &[usize],
    cols: &[usize],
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

/// The rows reduced by QR a block at a time: R of the previous blocks stacked on the next
/// block's rows, factored again. The singular values of the last R are the regressor's,
/// without a QR of the whole tall matrix in memory.
const QR_BLOCK: usize = 4096;

fn cond(s: &DVector<f64>) -> f64 {
    let (max, min) = (s.max(), s.min());
    if min > 0.0 { max / min } else { f64::INFINITY }
}

/// The condition number of the regressor's columns `cols`, its rows weighted per joint
/// and its columns scaled to unit norm: from the singular values of its R, accumulated by
/// QR a block of rows at a time. Only the chosen delay's is needed, so it is apart from
/// the solve.
pub fn condition<const W: usize>(
    a_rows: &[[f64; W]],
    joint: &[usize],
    cols: &[usize],
    weight: &[f64; 2],
) -> f64 {
    let (n, k) = (a_rows.len(), cols.len());
    let mut scale = vec![0.0f64; k];
    for (r, row) in a_rows.iter().enumerate() {
        for (c, &col) in cols.iter().enumerate() {
            scale[c] += (weight[joint[r]] * row[col]).powi(2);
        }
    }
    let scale: Vec<f64> = scale.into_iter().map(f64::sqrt).collect();
    let a_at = |r: usize, c: usize| weight[joint[r]] * a_rows[r][cols[c]] / scale[c];
    let mut r_factor = DMatrix::<f64>::zeros(0, k);
    for from in (0..n).step_by(QR_BLOCK) {
        let to = (from + QR_BLOCK).min(n);
        let top = r_factor.nrows();
        let stacked = DMatrix::from_fn(top + to - from, k, |r, c| {
            if r < top {
                r_factor[(r, c)]
            } else {
                a_at(from + r - top, c)
            }
        });
        r_factor = stacked.qr().r();
    }
    cond(&r_factor.svd(false, false).singular_values)
}

fn weighted<const W: usize>(
    a_rows: &[[f64; W]],
    z_rows: &[[f64; W]],
    y: &[f64],
    joint: &[usize],
    block: &[usize],
    cols: &[usize],
    weight: &[f64; 2],
) -> Option<Solution> {
    let n = y.len();
    let k = cols.len();
    let col_norms = |rows: &[[f64; W]]| -> Vec<f64> {
        let mut ss = vec![0.0f64; k];
        for (r, row) in rows.iter().enumerate() {
            let w = weight[joint[r]];
            for (c, &col) in cols.iter().enumerate() {
                ss[c] += (w * row[col]).powi(2);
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
    let a_at = |r: usize, c: usize| weight[joint[r]] * a_rows[r][cols[c]] / scale[c];
    let z_at = |r: usize, c: usize| weight[joint[r]] * z_rows[r][cols[c]] / z_scale[c];
    // G = Zᵀ A and Zᵀ b, accumulated row by row (k × k and k: no n × k matrix is built).
    let mut g = DMatrix::<f64>::zeros(k, k);
    let mut rhs = DVector::<f64>::zeros(k);
    let mut zr = vec![0.0; k];
    let mut ar = vec![0.0; k];
    for r in 0..n {
        for c in 0..k {
            zr[c] = z_at(r, c);
            ar[c] = a_at(r, c);
        }
        let b = weight[joint[r]] * y[r];
        for i in 0..k {
            for j in 0..k {
                g[(i, j)] += zr[i] * ar[j];
            }
            rhs[i] += zr[i] * b;
        }
    }
    let svd = g.svd(true, true);
    let iv_condition = cond(&svd.singular_values);
    let smax = svd.singular_values.max();
    let xs = svd.solve(&rhs, smax * 1e-14).ok()?;
    let x: Vec<f64> = (0..k).map(|c| xs[c] / scale[c]).collect();
    let residual: Vec<f64> = (0..n)
        .map(|r| {
            y[r] - cols
                .iter()
                .zip(&x)
                .map(|(&col, xc)| a_rows[r][col] * xc)
                .sum::<f64>()
        })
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
    let mut gb = DMatrix::<f64>::zeros(blocks, k);
    for r in 0..n {
        let e = weight[joint[r]] * residual[r];
        for c in 0..k {
            gb[(block[r], c)] += z_at(r, c) * e;
        }
    }
    let used = (0..blocks)
        .filter(|&b| (0..k).any(|c| gb[(b, c)] != 0.0))
        .count()
        .max(2) as f64;
    let meat = gb.transpose() * &gb * (used / (used - 1.0));
    let cov_scaled = &g_inv * meat * g_inv.transpose();
    let cov = DMatrix::from_fn(k, k, |i, j| cov_scaled[(i, j)] / (scale[i] * scale[j]));
    Some(Solution {
        x,
        cov,
        weight: *weight,
        iv_condition,
        residual,
    })
}
