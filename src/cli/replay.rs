//! `adaptune replay SESSION`: the estimator re-run open loop on a recorded session with
//! other estimator gains (`--set`) or another law's estimator (`--algo`), printed against
//! the recording in the layout of `compare`, and optionally written as a CSV.

use super::compare::{describe, warnings_of};
use super::side_by_side::{json_rows, table};
use super::sweep::SweepAlgo as OneLaw;
use crate::config::load_scenario;
use crate::control::{Algorithm, GAINS, GainId, Role, check_value};
use crate::record::CsvWriter;
use crate::recorded::{CsvScenario, read_session, scenario_beside};
use crate::replay::{ReplayOptions, metrics_of, replay};
use crate::run::{Interrupt, RunError};
use anyhow::{Context, bail};
use serde_json::json;
use std::io::BufWriter;
use std::path::PathBuf;

#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    /// The session to replay: an adaptune .rrd recording or .csv file.
    pub session: PathBuf,
    /// Hold an estimator gain at VALUE throughout, e.g. `--set omega1=4`; a vector gain's
    /// plain key sets every entry (`gamma=30`), `gamma2=30` one. Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Replay another law's estimator on the same data.
    #[arg(long, value_enum)]
    pub algo: Option<OneLaw>,
    /// The run's scenario, for a CSV with none saved beside it (refused for an .rrd, and
    /// for a CSV whose scenario is beside it: the recording's own would be overridden).
    #[arg(long)]
    pub scenario: Option<String>,
    /// Write the replayed samples here, with the columns of `adaptune run --csv`.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The keys `--set` takes: every estimator gain's key, and each vector entry's.
fn estimator_keys() -> Vec<String> {
    let mut keys = Vec::new();
    for def in GAINS.iter().filter(|d| d.role == Role::Estimator) {
        keys.push(def.key.to_string());
        if def.len(2) > 1 {
            keys.extend((0..def.len(2)).map(|i| GainId::new(def.gain, i).key()));
        }
    }
    keys
}

/// Parses one `--set NAME=VALUE` into the entries it sets.
pub fn parse_set(text: &str) -> anyhow::Result<Vec<(GainId, f64)>> {
    let Some((name, value)) = text.split_once('=') else {
        bail!("--set {text}: expected NAME=VALUE, e.g. --set omega1=4");
    };
    let (name, value) = (name.trim(), value.trim());
    let ids: Vec<GainId> = match GainId::parse::<2>(name) {
        Some(id) => vec![id],
        None => match crate::control::Gain::from_key(name) {
            Some(gain) => (0..gain.def().len(2))
                .map(|i| GainId::new(gain, i))
                .collect(),
            None => bail!(
                "--set {text}: unknown gain '{name}'; the estimator gains are {}",
                estimator_keys().join(", ")
            ),
        },
    };
    let v: f64 = value
        .parse()
        .map_err(|_| anyhow::anyhow!("--set {text}: '{value}' is not a number"))?;
    for id in &ids {
        check_value(*id, v).with_context(|| format!("--set {text}"))?;
    }
    Ok(ids.into_iter().map(|id| (id, v)).collect())
}

fn algorithm_of(choice: Option<OneLaw>) -> anyhow::Result<Option<Algorithm>> {
    Ok(choice.map(Algorithm::from))
}

/// `--scenario` is for a CSV with no scenario beside it: an `.rrd` carries its own, and a
/// sidecar is the run's own, so either would be overridden without a word.
fn check_scenario_flag(session: &std::path::Path) -> anyhow::Result<()> {
    let is_rrd = session
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("rrd"));
    if is_rrd {
        bail!(
            "--scenario: {} is an .rrd recording, which carries its own scenario and gains; --scenario is only for a CSV with no scenario saved beside it",
            session.display()
        );
    }
    let beside = scenario_beside(session);
    if beside.exists() {
        bail!(
            "--scenario: {} has its run's scenario beside it ({}), which the replay uses; --scenario is only for a CSV with none (drop --scenario, or move {} away to replay with another)",
            session.display(),
            beside.display(),
            beside.display()
        );
    }
    Ok(())
}

/// The whole `adaptune replay` command.
pub fn replay_command(args: &ReplayArgs) -> anyhow::Result<()> {
    let mut overrides = Vec::new();
    for text in &args.set {
        overrides.extend(parse_set(text)?);
    }
    let options = ReplayOptions {
        overrides,
        algorithm: algorithm_of(args.algo)?,
    };
    crate::replay::check_options(&options)?;
    let given = match &args.scenario {
        Some(name) => {
            check_scenario_flag(&args.session)?;
            Some(load_scenario(name)?)
        }
        None => None,
    };
    let source = match &given {
        Some(s) => CsvScenario::Given(s),
        None => CsvScenario::Beside,
    };
    // The output is checked before any work: it may not name the session, its scenario
    // or a file that is not an earlier adaptune CSV.
    let input = |path: PathBuf, role: &str| super::outputs::PlannedInput {
        path,
        role: role.into(),
    };
    let mut inputs = vec![
        input(args.session.clone(), "the session this replay reads"),
        input(
            scenario_beside(&args.session),
            "the scenario beside the session this replay reads",
        ),
    ];
    if let Some(name) = &args.scenario
        && crate::scenario::paper::builtin(name).is_none()
    {
        inputs.push(input(
            PathBuf::from(name),
            "the scenario file this replay reads",
        ));
    }
    let mut plan = super::outputs::Plan::new(
        args.csv.as_deref(),
        None,
        &[options.algorithm.unwrap_or(Algorithm::Novel)],
        &args.session.to_string_lossy(),
        &inputs,
    )?;
    let interrupt = Interrupt::install().context("cannot install the Ctrl-C handler")?;
    let result = replay_and_report(args, &options, source, &mut plan, &interrupt);
    for note in plan.remove_unwritten() {
        eprintln!("{note}");
    }
    result
}

fn replay_and_report(
    args: &ReplayArgs,
    options: &ReplayOptions,
    source: CsvScenario,
    plan: &mut super::outputs::Plan,
    interrupt: &Interrupt,
) -> anyhow::Result<()> {
    use super::outputs::Kind;
    let options = options.clone();
    let rec = read_session(&args.session, source)?;
    let replayed = replay(&rec, &options)?;
    // Stopped while reading or replaying: nothing is written, so nothing is half written.
    if interrupt.requested() {
        eprintln!(
            "stopped by {} before anything was written",
            interrupt.cause()
        );
        return Err(RunError::Interrupted(interrupt.cause()).into());
    }
    let (recorded, again) = (
        metrics_of(&rec, &rec.samples),
        metrics_of(&rec, &replayed.samples),
    );
    let max_diff_kg = rec
        .samples
        .iter()
        .zip(&replayed.samples)
        .map(|(a, b)| (a.theta_hat_kg - b.theta_hat_kg).amax())
        .fold(0.0, f64::max);
    let exact_expected = options.overrides.is_empty() && options.algorithm.is_none();
    let mut scenario = rec.epochs[0].scenario.clone();
    for (id, v) in &options.overrides {
        scenario.gains.set(*id, *v)?;
    }
    if let Some(a) = options.algorithm {
        scenario.algorithm = a;
    }
    let algo = options.algorithm.unwrap_or(Algorithm::Novel);
    if let Some(path) = plan.path(Kind::Csv, algo).map(|p| p.to_path_buf()) {
        let path = &path;
        let file = crate::files::exclusive::create_locked(path)
            .with_context(|| format!("cannot create the CSV file {}", path.display()))?;
        let mut w = CsvWriter::new(BufWriter::new(file), rec.theta_true_kg)?;
        for s in &replayed.samples {
            w.write(s)
                .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
        }
        w.finish()
            .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
        plan.wrote(Kind::Csv, algo, replayed.samples.len() as u64);
        let beside = scenario_beside(path);
        crate::files::atomic::write_atomic(
            &beside,
            super::outputs::beside_text(&scenario, path).as_bytes(),
        )
        .with_context(|| format!("cannot write {}", beside.display()))?;
        plan.wrote(Kind::ScenarioBeside, algo, replayed.samples.len() as u64);
        eprintln!(
            "wrote {} ({} samples) and its scenario {}",
            path.display(),
            replayed.samples.len(),
            beside.display()
        );
    }
    let changed: Vec<String> = options
        .overrides
        .iter()
        .map(|(id, v)| {
            let was = rec.epochs[0].scenario.gains.get(*id).unwrap_or(f64::NAN);
            format!(
                "{id} = {} (recorded: {})",
                id.value_text(*v),
                id.value_text(was)
            )
        })
        .chain(options.algorithm.map(|a| format!("the {a} estimator")))
        .collect();
    if args.json {
        let doc = json!({
            "session": rec.path,
            "samples": rec.samples.len(),
            "truncated": rec.truncated,
            "warnings": warnings_of(&rec),
            "replayed_with": changed,
            "max_abs_theta_diff_kg": max_diff_kg,
            "metrics": json_rows(&recorded, &again),
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return faulted(replayed.fault);
    }
    println!("replay of {}", describe(&rec));
    for w in warnings_of(&rec) {
        println!("   note: {w}");
    }
    if changed.is_empty() {
        println!("replayed with the recorded gains and law");
    } else {
        println!("replayed with {}", changed.join(", "));
    }
    if exact_expected {
        println!(
            "largest |Θ̂ replayed − recorded| over every sample: {} kg",
            crate::numfmt::num(max_diff_kg)
        );
    }
    println!();
    print!("{}", table("recorded", &recorded, "replayed", &again));
    faulted(replayed.fault)
}

/// A replay that faulted is an error naming the fault, after its samples were written and
/// its figures printed, as `adaptune run` does.
fn faulted(fault: Option<crate::replay::ReplayFault>) -> anyhow::Result<()> {
    match fault {
        Some(fault) => Err(fault.into()),
        None => Ok(()),
    }
}
