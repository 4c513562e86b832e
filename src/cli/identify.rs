//! `adaptune identify SESSION`: the arm identified from a recorded session (the library's
//! [`crate::identify`]), printed as a parameter table with ±2σ, the condition number, R²
//! and the held-out validation, or as JSON; `--out` writes an arm file and `--plot` a PNG
//! of the fit and the validation.

use crate::config::arm_file::arm_file_text;
use crate::files::output_plan::{OutputKind, PlannedInput, PlannedOutput, check_plan};
use crate::identify::{
    Identified, IdentifyOptions, Origin, Param, identify, parse_fit, parse_joints,
};
use crate::numfmt::num;
use crate::recorded::{CsvScenario, Needs, Recorded, read_session_for, scenario_beside};
use crate::scenario::MAX_DELAY_PERIODS;
use anyhow::{Context, bail};
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, Clone, clap::Args)]
pub struct IdentifyArgs {
    /// The session: an adaptune .rrd recording, or a .csv with the scenario `adaptune run`
    /// saved beside it (PATH.csv.toml).
    pub session: PathBuf,
    /// The run's scenario, for a CSV with none saved beside it.
    #[arg(long)]
    pub scenario: Option<String>,
    /// The parameter groups to fit, from masses,viscous,coulomb,torque_scale,inertia,delay
    /// (default: all). The others keep the session's values.
    #[arg(long, value_name = "GROUPS")]
    pub fit: Option<String>,
    /// The joints whose equations are used and parameters fitted (default 1,2).
    #[arg(long, value_name = "LIST")]
    pub joints: Option<String>,
    /// Fit from this recording time (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// Fit up to this recording time (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// The share of the range fitted; the rest validates (0 < x ≤ 1).
    #[arg(long, default_value_t = 0.7, allow_negative_numbers = true)]
    pub validate_split: f64,
    /// The parameter held at the session's value to fix the scale torque and motion cannot
    /// (default: torque_scale of the first joint), e.g. mass1 or torque_scale2.
    #[arg(long, value_name = "PARAM")]
    pub anchor: Option<String>,
    /// The length of the integration windows of the regressor (s).
    #[arg(long, default_value_t = 0.002, allow_negative_numbers = true)]
    pub window_s: f64,
    /// The validation's prediction horizon (s).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub horizon_s: f64,
    /// Write the identified arm here ([arm] and [arm_effects]), for `--arm FILE`.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Draw the fit and the validation here, as a PNG: per joint, the recorded against the
    /// fitted torque, and the held-out q (recorded, identified arm, nominal arm).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

fn options(args: &IdentifyArgs) -> anyhow::Result<IdentifyOptions> {
    let mut o = IdentifyOptions::default();
    if let Some(f) = &args.fit {
        o.fit = parse_fit(f)?;
    }
    if let Some(j) = &args.joints {
        o.joints = parse_joints(j)?;
    }
    o.from_s = args.from;
    o.to_s = args.to;
    o.validate_split = args.validate_split;
    o.window_s = args.window_s;
    o.horizon_s = args.horizon_s;
    if let Some(a) = &args.anchor {
        o.anchor = Some(Param::parse(a).with_context(|| {
            let names: Vec<String> = Param::ALL.iter().map(|p| p.name()).collect();
            format!(
                "--anchor {a}: not a parameter; give one of {}",
                names.join(", ")
            )
        })?);
    }
    o.check()?;
    Ok(o)
}

/// The command's files, checked before any work: the outputs may not overwrite the
/// session, its scenario or a file that is not an earlier output of the same kind.
fn check_outputs(args: &IdentifyArgs) -> anyhow::Result<()> {
    let mut inputs = vec![
        PlannedInput {
            path: args.session.clone(),
            role: "the session this identification reads".into(),
        },
        PlannedInput {
            path: scenario_beside(&args.session),
            role: "the scenario beside the session this identification reads".into(),
        },
    ];
    if let Some(name) = &args.scenario
        && crate::scenario::paper::builtin(name).is_none()
    {
        inputs.push(PlannedInput {
            path: PathBuf::from(name),
            role: "the scenario file this identification reads".into(),
        });
    }
    if let Some(p) = &args.plot
        && !p.extension().is_some_and(|x| x.eq_ignore_ascii_case("png"))
    {
        bail!(
            "--plot {}: the plot is a PNG image; give a file name ending in .png",
            p.display()
        );
    }
    let outputs = PlannedOutput::given(&[
        ("--out", OutputKind::ArmFile, &args.out),
        ("--plot", OutputKind::Plot, &args.plot),
    ]);
    check_plan(&outputs, &inputs)?;
    Ok(())
}

/// The whole `adaptune identify` command.
pub fn identify_command(args: &IdentifyArgs) -> anyhow::Result<()> {
    let opts = options(args)?;
    check_outputs(args)?;
    let given = match &args.scenario {
        Some(name) => Some(crate::config::load_scenario(name)?),
        None => None,
    };
    let source = match &given {
        Some(s) => CsvScenario::Given(s),
        None => CsvScenario::Beside,
    };
    let rec = read_session_for(&args.session, source, Needs::Motion)?;
    let ident = identify(&rec, &opts)?;
    if let Some(out) = &args.out {
        if ident.delay.periods > MAX_DELAY_PERIODS {
            bail!(
                "--out {}: the identified delay is {} periods, and the simulated drive takes at most {MAX_DELAY_PERIODS} (arm_effects.delay_periods); fit with the delay held (--fit without delay) to write an arm file",
                out.display(),
                ident.delay.periods
            );
        }
        let text = arm_text(&rec, &ident);
        crate::files::atomic::write_atomic(out, text.as_bytes())
            .with_context(|| format!("--out {}: cannot write the arm file", out.display()))?;
    }
    if let Some(path) = &args.plot {
        let png = crate::plot::identify_png::identify_png(&rec.path, &ident)
            .with_context(|| format!("--plot {}", path.display()))?;
        crate::files::atomic::write_atomic(path, &png)
            .with_context(|| format!("--plot {}: cannot write the plot", path.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&json_of(&rec, &ident))?);
    } else {
        print!("{}", report(&rec, &ident));
    }
    if let Some(p) = &args.out {
        eprintln!("wrote {} (--out)", p.display());
    }
    if let Some(p) = &args.plot {
        eprintln!("wrote {} (--plot)", p.display());
    }
    Ok(())
}

/// The arm file of an identification, its header naming the session.
pub fn arm_text(rec: &Recorded<2>, ident: &Identified) -> String {
    let s = &rec.epochs[0].scenario;
    let held: Vec<String> = ident
        .estimates
        .iter()
        .filter(|e| e.origin != Origin::Fitted)
        .map(|e| {
            format!(
                "{} = {}{}",
                e.param.name(),
                num(e.value),
                if e.origin == Origin::Anchor {
                    " (anchor)"
                } else {
                    ""
                }
            )
        })
        .collect();
    let comments = vec![
        format!("from the session {}", rec.path.display()),
        format!(
            "fitted over t = {} s to {} s ({} windows of {} s); condition number {}",
            num(ident.fit_from_s),
            num(ident.fit_to_s),
            ident.windows,
            num(ident.window_s),
            num(ident.condition)
        ),
        format!("held at the session's values: {}", held.join(", ")),
        "Use it with `adaptune run --arm FILE` or `adaptune sweep --arm FILE`.".into(),
    ];
    arm_file_text(
        &comments,
        &s.arm_preset,
        &ident.arm(&s.arm),
        &ident.joints(&s.effects.joints),
        &ident.drive(&s.effects.drive),
    )
}

fn origin_word(o: Origin) -> &'static str {
    o.word()
}

/// The printed report.
pub fn report(rec: &Recorded<2>, ident: &Identified) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "identify {}: fitted over t = {} s to {} s, {} windows of {} s",
        rec.path.display(),
        num(ident.fit_from_s),
        num(ident.fit_to_s),
        ident.windows,
        num(ident.window_s)
    );
    for n in &ident.notes {
        let _ = writeln!(out, "   note: {n}");
    }
    let tried: Vec<String> = ident
        .delay
        .residual_rms_nm
        .iter()
        .map(|(d, r)| format!("{d}: {} N·m", num(*r)))
        .collect();
    let _ = writeln!(
        out,
        "delay: {} period(s){}",
        ident.delay.periods,
        if ident.delay.searched {
            format!(" (least residual; residual RMS {})", tried.join(", "))
        } else {
            " (held at the session's)".into()
        }
    );
    let _ = writeln!(
        out,
        "condition number of the scaled regressor: {} (limit {})",
        num(ident.condition),
        num(crate::identify::MAX_CONDITION)
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:<14} {:>12} {:>12} {:>12}  {:<11} how",
        "parameter", "value", "±2σ", "session", "unit"
    );
    for e in &ident.estimates {
        let _ = writeln!(
            out,
            "{:<14} {:>12} {:>12} {:>12}  {:<11} {}",
            e.param.name(),
            num(e.value),
            e.sigma.map_or("—".into(), |s| format!("±{}", num(2.0 * s))),
            num(e.session_value),
            e.param.unit(),
            origin_word(e.origin)
        );
    }
    let _ = writeln!(out);
    for j in &ident.joints {
        let _ = writeln!(
            out,
            "joint {}: R² = {}, residual RMS {} N·m",
            j.joint + 1,
            num(j.r2),
            num(j.residual_rms_nm)
        );
    }
    match &ident.validation {
        Some(v) => {
            let _ = writeln!(
                out,
                "validation on the held-out t = {} s to {} s, q predicted over {} s horizons from the measured state:",
                num(v.from_s),
                num(v.to_s),
                num(v.horizon_s)
            );
            let _ = writeln!(
                out,
                "   RMS q error: identified arm {}°, {}°; nominal arm {}°, {}° (joints 1, 2)",
                num(v.identified_rms_deg[0]),
                num(v.identified_rms_deg[1]),
                num(v.nominal_rms_deg[0]),
                num(v.nominal_rms_deg[1])
            );
        }
        None => {
            let _ = writeln!(out, "no held-out validation");
        }
    }
    out
}

fn json_of(rec: &Recorded<2>, ident: &Identified) -> serde_json::Value {
    let params: Vec<serde_json::Value> = ident
        .estimates
        .iter()
        .map(|e| {
            json!({
                "name": e.param.name(),
                "value": e.value,
                "sigma": e.sigma,
                "two_sigma": e.sigma.map(|s| 2.0 * s),
                "unit": e.param.unit(),
                "origin": origin_word(e.origin),
                "session_value": e.session_value,
            })
        })
        .collect();
    json!({
        "session": rec.path,
        "fit_from_s": ident.fit_from_s,
        "fit_to_s": ident.fit_to_s,
        "windows": ident.windows,
        "window_s": ident.window_s,
        "notes": ident.notes,
        "delay_periods": ident.delay.periods,
        "delay_searched": ident.delay.searched,
        "delay_residual_rms_nm": ident.delay.residual_rms_nm,
        "condition": ident.condition,
        "parameters": params,
        "joints": ident.joints.iter().map(|j| json!({
            "joint": j.joint + 1, "r2": j.r2, "residual_rms_nm": j.residual_rms_nm,
        })).collect::<Vec<_>>(),
        "validation": ident.validation.as_ref().map(|v| json!({
            "from_s": v.from_s,
            "to_s": v.to_s,
            "horizon_s": v.horizon_s,
            "identified_rms_deg": v.identified_rms_deg,
            "nominal_rms_deg": v.nominal_rms_deg,
        })),
    })
}
