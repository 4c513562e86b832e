//! `adaptune-bench stability`: sweeps one gain at a time with the direct engine on the
//! bench preset (Table 2 gains, SR demand with disturbance, 1 kHz, 30 s) and prints, for
//! each value, the stability figure the discrete-stability check uses for it, and whether
//! the run stayed stable. These sweeps are where the bounds in `control/stability.rs`
//! come from (the README shows their output).
//!
//! "Unstable" means: a fault (diverged estimate, state bound, limit hit), or a tracking
//! error above 5° after the first 5 s, or the torque clamped on more than 20% of samples.

use adaptune::config::scenario_from_str;
use adaptune::control::{Controller, Gain, GainId, stability, symmetric_extreme_eigenvalues};
use adaptune::engine::{Engine, FaultCause};
use adaptune::gui::session::TABLE2_PRESET;
use adaptune::plant::{Limited, Plant, SimPlant};
use adaptune::sample::flags;
use adaptune::scenario::Scenario;

/// How one run went.
struct Verdict {
    fault: Option<(f64, FaultCause)>,
    max_err_deg: f64,
    saturated_fraction: f64,
    max_lambda_w: f64,
    max_abs_theta_kg: f64,
    /// The largest λmax(P) seen (LS).
    max_lambda_p: f64,
}

impl Verdict {
    fn stable(&self) -> bool {
        self.fault.is_none() && self.max_err_deg <= 5.0 && self.saturated_fraction <= 0.2
    }

    fn text(&self) -> String {
        let head = if self.stable() {
            "stable  "
        } else {
            "UNSTABLE"
        };
        let fault = match &self.fault {
            Some((t, cause)) => format!("; fault at {t:.2} s: {cause}"),
            None => String::new(),
        };
        format!(
            "{head} max|e| {:7.2}°  clamped {:5.1}%  max λ(W) {:9.3e}  max|m̂| {:8.2} kg  max λ(P) {:9.3e}{fault}",
            self.max_err_deg,
            100.0 * self.saturated_fraction,
            self.max_lambda_w,
            self.max_abs_theta_kg,
            self.max_lambda_p,
        )
    }
}

/// Runs `s` for its duration with the gains as given (range-checked only, so values past
/// the rate limits can be tried).
fn run(s: &Scenario<2>) -> anyhow::Result<Verdict> {
    let controller = Controller::new_unchecked_rate(
        s.arm.geometry,
        s.gains,
        s.algorithm,
        s.rate_hz,
        s.initial.theta_hat_kg,
    )?;
    let mut plant = Limited::new(SimPlant::from_scenario(s), s.limits);
    plant.configure()?;
    plant.activate()?;
    let mut engine = Engine::new(plant, controller, s.demand.clone());
    let mut v = Verdict {
        fault: None,
        max_err_deg: 0.0,
        saturated_fraction: 0.0,
        max_lambda_w: 0.0,
        max_abs_theta_kg: 0.0,
        max_lambda_p: 0.0,
    };
    let total = s.sample_count();
    let mut saturated = 0u64;
    while engine.k() < total {
        let t = engine.time_s(engine.k());
        match engine.period() {
            Ok(sample) => {
                if sample.flags & flags::SATURATED != 0 {
                    saturated += 1;
                }
                if t >= 5.0 {
                    let e = sample.error_rad().abs().max().to_degrees();
                    v.max_err_deg = v.max_err_deg.max(e);
                }
                let lambda_max = if sample.cond_w.is_finite() {
                    sample.cond_w * sample.lambda_min_w
                } else {
                    0.0
                };
                v.max_lambda_w = v.max_lambda_w.max(lambda_max);
                v.max_abs_theta_kg = v.max_abs_theta_kg.max(sample.theta_hat_kg.abs().max());
                let p = engine.controller().state().p;
                v.max_lambda_p = v.max_lambda_p.max(symmetric_extreme_eigenvalues(&p).1);
            }
            Err(cause) => {
                v.fault = Some((t, cause));
                break;
            }
        }
    }
    v.saturated_fraction = saturated as f64 / engine.k().max(1) as f64;
    Ok(v)
}

/// γ·ω2·λmax(W)·dt with λmax(W) estimated as the check does at validation.
fn estimator_figure(s: &Scenario<2>) -> String {
    let f = stability::figures(&s.gains, s.algorithm, s.rate_hz, &s.stability_context());
    format!("γ·ω2·λ(W)·dt = {:9.3e}", f.estimator)
}

fn bench_preset() -> anyhow::Result<Scenario<2>> {
    let mut s = scenario_from_str(TABLE2_PRESET, "assets/presets/table2.toml")?;
    s.duration_s = 30.0;
    Ok(s)
}

/// Sweeps one gain entry over `values` at `rate_hz`, printing the figure `figure` gives.
fn sweep(
    title: &str,
    base: &Scenario<2>,
    id: GainId,
    values: &[f64],
    figure: impl Fn(&Scenario<2>) -> String,
) -> anyhow::Result<()> {
    println!("\n{title}");
    for &value in values {
        let mut s = base.clone();
        s.gains.set(id, value)?;
        let v = run(&s)?;
        println!(
            "  {} = {value:<10} {}  {}",
            id.symbol(),
            figure(&s),
            v.text()
        );
    }
    Ok(())
}

pub fn bench_stability() -> anyhow::Result<()> {
    if std::env::args().any(|a| a == "--ls-tables") {
        for name in ["table3", "table4", "table5"] {
            let mut s = adaptune::config::load_scenario(name)?;
            s.algorithm = adaptune::control::Algorithm::Ls;
            println!("{name} LS: {}", run(&s)?.text());
        }
        return Ok(());
    }
    let base = bench_preset()?;
    let ctx = base.stability_context();
    let m_min = ctx.inertia_min;
    println!(
        "bench preset, 30 s, seed 1; smallest effective inertia λmin(M) over the joint range = {m_min:.4} kg·m² ({} loop); λmax(φᵀφ) along the SR demand: max {:.3}, of the mean {:.3}",
        stability::joint_name(ctx.inertia_joint, 2),
        ctx.phi_sq_max,
        ctx.phi_sq_mean
    );
    let kappa = GainId::from(Gain::Kappa);
    for rate_hz in [1000.0, 10_000.0] {
        let mut s = base.clone();
        s.rate_hz = rate_hz;
        let dt = 1.0 / rate_hz;
        let values: Vec<f64> = [2.0, 1.9, 1.75, 1.5, 1.25, 1.0, 0.75, 0.5]
            .iter()
            .map(|ratio| dt / ratio)
            .collect();
        sweep(
            &format!("κ at {rate_hz} Hz (the filter's Euler step needs dt/κ < 2)"),
            &s,
            kappa,
            &values,
            |s| format!("dt/κ = {:5.3}", s.dt_secs() / s.gains.kappa_s),
        )?;
    }
    let kr2 = GainId::from(Gain::Kr2);
    for rate_hz in [1000.0, 10_000.0] {
        let mut s = base.clone();
        s.rate_hz = rate_hz;
        let scale = rate_hz / 1000.0;
        let values: Vec<f64> = [
            5.0, 20.0, 25.0, 30.0, 32.0, 34.0, 36.0, 38.0, 40.0, 45.0, 50.0, 100.0, 400.0,
        ]
        .iter()
        .map(|v| v * scale)
        .collect();
        sweep(
            &format!("Kr2 at {rate_hz} Hz (the velocity loop's Euler step: Kr2·dt/λmin(M))"),
            &s,
            kr2,
            &values,
            |s| format!("Kr2·dt/λmin(M) = {:5.3}", s.gains.kr2 * s.dt_secs() / m_min),
        )?;
    }
    let omega2 = GainId::from(Gain::Omega2);
    sweep(
        "ω2 at 1 kHz (the estimator's linear term: γ·ω2·λmax(W)·dt)",
        &base,
        omega2,
        &[1.0, 5.0, 7.0, 10.0, 12.0, 15.0, 20.0, 30.0, 100.0, 1e3, 1e4],
        estimator_figure,
    )?;
    let w0 = GainId::from(Gain::W0K);
    sweep(
        "k of W(0) at 1 kHz (γ·ω2·λmax(W)·dt at the start)",
        &base,
        w0,
        &[0.01, 1.0, 10.0, 50.0, 100.0, 133.0, 200.0, 1e3],
        estimator_figure,
    )?;
    let mut ls = base.clone();
    ls.algorithm = adaptune::control::Algorithm::Ls;
    sweep(
        "LS P0 at 1 kHz (the Riccati Euler step: P0·λmax(φᵀφ)·dt)",
        &ls,
        GainId::from(Gain::LsP0),
        &[15.0, 100.0, 1e3, 1e4, 1e5, 1e6],
        |s| {
            let f = stability::figures(&s.gains, s.algorithm, s.rate_hz, &s.stability_context());
            format!("P0·λmax(φᵀφ)·dt = {:9.3e}", f.ls)
        },
    )?;
    let gamma = GainId::new(Gain::Gamma, 0);
    let mut both = base.clone();
    both.gains.gamma = [15.0, 15.0];
    sweep(
        "γ1 at 1 kHz",
        &both,
        gamma,
        &[15.0, 100.0, 300.0, 1e3, 3e3, 1e4],
        |s| format!("γ1·dt = {:8.3e}", s.gains.gamma[0] * s.dt_secs()),
    )?;
    Ok(())
}
