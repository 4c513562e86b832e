//! The controller state as a small TOML text, for recordings that start mid-run: the
//! filters, W, N, Θ̂ and P before the first recorded sample, written by the recorder and
//! read back by replay, so the replay starts where the live law was. Every number is
//! written in Rust's shortest round-trip form, so the text reads back bit-identical.

use super::law::ControllerState;
use crate::model::{MatN, VecN};
use serde::Deserialize;

/// What the text holds; matrices row by row.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateText {
    theta_hat_kg: Vec<f64>,
    phi_m1_f: Vec<Vec<f64>>,
    phi_m2_f: Vec<Vec<f64>>,
    phi_vg_f: Vec<Vec<f64>>,
    tau_f_nm: Vec<f64>,
    w: Vec<Vec<f64>>,
    n: Vec<f64>,
    ls_p: Vec<Vec<f64>>,
}

fn vector_text<const N: usize>(v: &VecN<N>) -> String {
    let cells: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", cells.join(", "))
}

fn matrix_text<const N: usize>(m: &MatN<N>) -> String {
    let rows: Vec<String> = (0..N)
        .map(|i| vector_text::<N>(&m.row(i).transpose()))
        .collect();
    format!("[{}]", rows.join(", "))
}

/// The state as TOML (one line per field, after a comment naming what it is).
pub fn state_to_text<const N: usize>(state: &ControllerState<N>) -> String {
    [
        "# adaptune controller state before this sample's period".to_string(),
        format!("theta_hat_kg = {}", vector_text(&state.theta_hat)),
        format!("phi_m1_f = {}", matrix_text(&state.phi_m1_f)),
        format!("phi_m2_f = {}", matrix_text(&state.phi_m2_f)),
        format!("phi_vg_f = {}", matrix_text(&state.phi_vg_f)),
        format!("tau_f_nm = {}", vector_text(&state.tau_f)),
        format!("w = {}", matrix_text(&state.w)),
        format!("n = {}", vector_text(&state.n)),
        format!("ls_p = {}", matrix_text(&state.p)),
    ]
    .join("\n")
        + "\n"
}

fn vector_of<const N: usize>(name: &str, v: &[f64]) -> Result<VecN<N>, String> {
    if v.len() != N {
        return Err(format!("{name} has {} entries, not {N}", v.len()));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("{name}[{i}] is not finite"));
    }
    Ok(VecN::<N>::from_fn(|i, _| v[i]))
}

fn matrix_of<const N: usize>(name: &str, m: &[Vec<f64>]) -> Result<MatN<N>, String> {
    if m.len() != N {
        return Err(format!("{name} has {} rows, not {N}", m.len()));
    }
    let rows = m
        .iter()
        .enumerate()
        .map(|(i, row)| vector_of::<N>(&format!("{name} row {}", i + 1), row))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(MatN::<N>::from_fn(|i, j| rows[i][j]))
}

/// Reads [`state_to_text`]'s text back; the error names the bad field.
pub fn state_from_text<const N: usize>(text: &str) -> Result<ControllerState<N>, String> {
    let t: StateText = toml::from_str(text).map_err(|e| e.message().to_string())?;
    Ok(ControllerState {
        theta_hat: vector_of("theta_hat_kg", &t.theta_hat_kg)?,
        phi_m1_f: matrix_of("phi_m1_f", &t.phi_m1_f)?,
        phi_m2_f: matrix_of("phi_m2_f", &t.phi_m2_f)?,
        phi_vg_f: matrix_of("phi_vg_f", &t.phi_vg_f)?,
        tau_f: vector_of("tau_f_nm", &t.tau_f_nm)?,
        w: matrix_of("w", &t.w)?,
        n: vector_of("n", &t.n)?,
        p: matrix_of("ls_p", &t.ls_p)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn odd_state() -> ControllerState<2> {
        let v = |a: f64, b: f64| VecN::<2>::new(a, b);
        let m = |a: f64| MatN::<2>::new(a, a / 3.0, -a * 7.1e-9, a * 1e12);
        ControllerState {
            theta_hat: v(2.349_999_999_999_9, -0.1),
            phi_m1_f: m(0.1),
            phi_m2_f: m(-3.3),
            phi_vg_f: m(1e-300),
            tau_f: v(16.000_000_000_000_4, -0.0),
            w: m(0.01),
            n: v(1.0 / 3.0, 5e-324),
            p: m(15.0),
        }
    }

    #[test]
    fn the_text_reads_back_bit_identical() {
        let s = odd_state();
        let back = state_from_text::<2>(&state_to_text(&s)).expect("reads");
        assert_eq!(back, s);
        // Row-major: the (0, 1) entry is the second number of the first row.
        let text = state_to_text(&s);
        assert!(
            text.contains("w = [[0.01, 0.0033333333333333335]"),
            "{text}"
        );
    }

    #[test]
    fn a_damaged_text_names_the_field() {
        let text = state_to_text(&odd_state());
        let short = text.replace("n = [0.3333333333333333, 5e-324]", "n = [1.0]");
        let err = state_from_text::<2>(&short).expect_err("refused");
        assert!(err.contains("n has 1 entries"), "{err}");
        let missing = text.replace("ls_p", "ls_q");
        assert!(state_from_text::<2>(&missing).is_err());
        let nan = text.replace(", -0.1]", ", nan]");
        let err = state_from_text::<2>(&nan).expect_err("refused");
        assert!(err.contains("theta_hat_kg[1] is not finite"), "{err}");
    }
}
