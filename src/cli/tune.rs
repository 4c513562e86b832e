//! `adaptune tune`: the command line of the tuner in [`crate::tune`]: parse and check the
//! flags (each refusal naming its flag), load the scenario, plan the outputs, run the
//! tune with a progress line, and write the history, the best preset and the report.

use super::progress::TuneProgress;
use super::tune_report::{report_json, report_text};
use crate::config::{load_scenario_file, scenario_to_toml};
use crate::files::output_plan::{OutputKind, PlannedInput, PlannedOutput, check_plan, same_file};
use crate::run::{Interrupt, RunError};
use crate::scenario::Scenario;
use crate::sweep::{Objective, parse_seeds};
use crate::tune::history::{parse_history, settings, to_history};
use crate::tune::uncertain::{self, Uncertain};
use crate::tune::{
    DEFAULT_SIGMA0, Known, Problem, Requirement, Robust, TuneAxis, TuneOptions, TuneOutcome,
    default_axes, population, space, tune,
};
use anyhow::{Context, bail};
use std::path::{Path, PathBuf};

/// The default budget of evaluations.
pub const DEFAULT_BUDGET: usize = 400;

#[derive(Debug, Clone, clap::Args)]
pub struct TuneArgs {
    /// The scenario to tune on: table3, table4, table5 or a scenario/preset .toml file.
    #[arg(long, visible_alias = "preset")]
    pub scenario: String,
    /// The arm from an arm file (`adaptune identify --out`): its [arm] and [arm_effects]
    /// replace the scenario's for every evaluation (and --uncertain varies around it).
    #[arg(long, value_name = "FILE")]
    pub arm: Option<PathBuf>,
    /// A gain and its range: NAME=LO..HI or NAME=LO..HI:log (normalised in the log).
    /// Repeat for more gains. Default: every tracking and estimator gain of the law over
    /// the gain table's slider range.
    #[arg(long = "vary", value_name = "NAME=LO..HI[:log]")]
    pub vary: Vec<String>,
    /// A requirement on a metric column: 'METRIC <= VALUE' or 'METRIC >= VALUE'. Repeat.
    #[arg(
        long = "require",
        value_name = "'METRIC <= VALUE'",
        allow_hyphen_values = true
    )]
    pub require: Vec<String>,
    /// What to minimise among the feasible points: a weighted sum of metric columns.
    #[arg(long, default_value = crate::sweep::DEFAULT_OBJECTIVE, allow_hyphen_values = true)]
    pub minimize: String,
    /// Disturbance seeds every candidate runs on: 1,2,3 or 1..4 (default: the scenario's).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub seeds: Option<String>,
    /// How a candidate's runs make its figures: the worst run's, or the mean.
    #[arg(long, value_enum, default_value_t = RobustArg::Worst)]
    pub robust: RobustArg,
    /// An uncertain arm or actuator parameter and its range, e.g. 'mass1_kg=1.88..2.82'
    /// or 'torque_scale=0.9..1.1'. Repeat; every candidate runs on the samples.
    #[arg(long = "uncertain", value_name = "'NAME=LO..HI'")]
    pub uncertain: Vec<String>,
    /// How many Latin-hypercube samples of the --uncertain parameters (default 4).
    #[arg(long, value_name = "K", allow_negative_numbers = true, value_parser = super::whole_number::<usize>)]
    pub uncertain_samples: Option<usize>,
    /// The most evaluations (candidates; each runs on every seed and sample), the start
    /// point included.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_BUDGET, allow_negative_numbers = true, value_parser = super::whole_number::<usize>)]
    pub budget: usize,
    /// Candidates per generation (default 4 + 3 ln(gains)).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = super::whole_number::<usize>)]
    pub population: Option<usize>,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = super::whole_number::<usize>)]
    pub jobs: Option<usize>,
    /// The seed of the optimiser's draws and of the plant samples.
    #[arg(long, value_name = "S", default_value_t = 1, allow_negative_numbers = true, value_parser = super::whole_number::<u64>)]
    pub rng_seed: u64,
    /// Start from this preset's gains instead of the scenario's own.
    #[arg(long = "from", value_name = "PRESET")]
    pub from: Option<String>,
    /// Override the run length (s).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Override the controller rate (Hz).
    #[arg(long, allow_negative_numbers = true)]
    pub rate_hz: Option<f64>,
    /// Write one row per evaluation here (rewritten after every generation).
    #[arg(long, value_name = "PATH.csv")]
    pub history: Option<PathBuf>,
    /// Continue the tune of this history (same settings): its evaluations are read back,
    /// not run. The history goes on in the same file unless --history says otherwise.
    #[arg(long, value_name = "PATH.csv")]
    pub resume: Option<PathBuf>,
    /// Write the best feasible point as a preset, with the command that found it.
    #[arg(long, value_name = "PATH")]
    pub best_preset: Option<PathBuf>,
    /// Print the result as JSON on stdout instead of the report.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RobustArg {
    Worst,
    Mean,
}

/// The scenario a tune runs on, with the command line's overrides, validated. The one
/// place the arm is decided: an `--arm FILE` override belongs here, before validation.
pub fn base_scenario(args: &TuneArgs) -> anyhow::Result<Scenario<2>> {
    let (mut file, origin) = load_scenario_file(&args.scenario)?;
    if let Some(d) = args.duration {
        file.duration_s = d;
    }
    if let Some(r) = args.rate_hz {
        file.rate_hz = r;
    }
    let mut base = file.validate(&origin)?;
    if let Some(arm) = &args.arm {
        crate::config::arm_file::apply_arm_file(&mut base, arm)?;
    }
    if let Some(from) = &args.from {
        let preset =
            crate::config::load_scenario(from).with_context(|| format!("--from {from}"))?;
        base.gains = preset.gains;
    }
    Ok(base)
}

/// The problem and options the arguments describe, every flag checked.
pub fn plan_for(args: &TuneArgs) -> anyhow::Result<(Problem, TuneOptions)> {
    let objective = Objective::parse(&args.minimize)
        .map_err(|e| anyhow::anyhow!("--minimize {}: {}", e.text, e.message))?;
    let requirements = args
        .require
        .iter()
        .map(|r| Requirement::parse(r))
        .collect::<Result<Vec<_>, _>>()?;
    if args.jobs == Some(0) {
        bail!("--jobs 0: give at least 1 worker thread (default: all cores)");
    }
    let base = base_scenario(args)?;
    let axes = if args.vary.is_empty() {
        default_axes(base.algorithm)
    } else {
        args.vary
            .iter()
            .map(|v| TuneAxis::parse(v))
            .collect::<Result<Vec<_>, _>>()?
    };
    space::check_distinct(&axes)?;
    let uncertain = args
        .uncertain
        .iter()
        .map(|u| Uncertain::parse(u, 2))
        .collect::<Result<Vec<_>, _>>()?;
    uncertain::check_distinct(&uncertain)?;
    let k = match (args.uncertain_samples, uncertain.is_empty()) {
        (Some(_), true) => bail!("--uncertain-samples needs at least one --uncertain parameter"),
        (Some(0), false) => bail!("--uncertain-samples 0: give at least 1 sample"),
        (Some(k), false) if k > 1000 => bail!("--uncertain-samples {k}: at most 1000"),
        (Some(k), false) => k,
        (None, _) => 4,
    };
    // The samples draw from their own stream, so the optimiser's draws do not shift them.
    let samples = uncertain::tune_samples(&uncertain, k, args.rng_seed);
    let seeds = match &args.seeds {
        Some(text) => parse_seeds(text)?,
        None => vec![base.seed],
    };
    let start = crate::tune::space::start_values(&axes, &base.gains);
    let problem = Problem {
        base,
        axes,
        requirements,
        objective,
        seeds,
        robust: match args.robust {
            RobustArg::Worst => Robust::Worst,
            RobustArg::Mean => Robust::Mean,
        },
        uncertain,
        samples,
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let options = TuneOptions {
        budget: args.budget,
        jobs: args
            .jobs
            .unwrap_or(cores)
            .min(cores * crate::sweep::run::MAX_JOBS_PER_CORE),
        rng_seed: args.rng_seed,
        population: args.population,
        sigma0: DEFAULT_SIGMA0,
        start,
        nice: None,
        idle: false,
    };
    if let Some(p) = args.population
        && p < 4
    {
        bail!("--population {p}: give at least 4 candidates a generation");
    }
    let lambda = population(&problem, &options);
    if args.budget < lambda + 1 {
        bail!(
            "--budget {}: below one generation; give at least {} (the start point and one generation of {lambda} candidates)",
            args.budget,
            lambda + 1
        );
    }
    Ok((problem, options))
}

/// The history path a tune writes: --history, else the --resume file it continues.
fn history_path(args: &TuneArgs) -> Option<&Path> {
    args.history.as_deref().or(args.resume.as_deref())
}

/// Checks --history and --best-preset against the output plan before any run.
fn check_outputs(args: &TuneArgs) -> anyhow::Result<()> {
    let mut inputs = Vec::new();
    for (name, role) in [
        (Some(&args.scenario), "the scenario file this tune reads"),
        (args.from.as_ref(), "the --from preset this tune reads"),
    ] {
        if let Some(name) = name
            && crate::scenario::paper::builtin(name).is_none()
        {
            inputs.push(PlannedInput {
                path: PathBuf::from(name),
                role: role.into(),
            });
        }
    }
    if let Some(arm) = &args.arm {
        inputs.push(PlannedInput {
            path: arm.clone(),
            role: "the arm file this tune reads (--arm)".into(),
        });
    }
    if let Some(resume) = &args.resume
        && !history_path(args).is_some_and(|h| same_file(h, resume))
    {
        inputs.push(PlannedInput {
            path: resume.clone(),
            role: "the history this tune resumes".into(),
        });
    }
    let mut outputs = Vec::new();
    if let Some(h) = history_path(args) {
        outputs.push(PlannedOutput {
            flag: if args.history.is_some() {
                "--history"
            } else {
                "--resume"
            }
            .into(),
            kind: OutputKind::TuneHistory,
            path: h.to_path_buf(),
        });
    }
    if let Some(p) = &args.best_preset {
        outputs.push(PlannedOutput {
            flag: "--best-preset".into(),
            kind: OutputKind::Preset,
            path: p.clone(),
        });
    }
    check_plan(&outputs, &inputs)?;
    Ok(())
}

/// The command line as typed, quoted for a shell where needed.
fn command_line() -> String {
    std::env::args()
        .enumerate()
        .map(|(i, a)| {
            let a = if i == 0 { "adaptune".to_string() } else { a };
            if !a.is_empty()
                && a.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
            {
                a
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The whole `adaptune tune` command.
pub fn tune_command(args: &TuneArgs) -> anyhow::Result<()> {
    let (problem, options) = plan_for(args)?;
    check_outputs(args)?;
    let lambda = population(&problem, &options);
    let settings = settings(&problem, options.rng_seed, lambda);
    let known: Known = match &args.resume {
        Some(path) => {
            let text =
                crate::files::input::read_input(path, crate::files::input::InputKind::TuneHistory)?;
            let origin = format!("--resume {}", path.display());
            let known =
                parse_history(&text, &origin, &problem, &settings).map_err(anyhow::Error::msg)?;
            eprintln!("{origin}: {} evaluations to read back", known.len());
            known
        }
        None => Known::new(),
    };
    let runs = problem.seeds.len() * problem.samples.len();
    eprintln!(
        "tune: {} gains, budget {} evaluations ({lambda} a generation) × {runs} run{} each of {} s at {} Hz, {} requirement{}, minimising {} ({} over the runs), {} thread{}",
        problem.axes.len(),
        options.budget,
        if runs == 1 { "" } else { "s" },
        crate::numfmt::num(problem.base.duration_s),
        crate::numfmt::num(problem.base.rate_hz),
        problem.requirements.len(),
        if problem.requirements.len() == 1 {
            ""
        } else {
            "s"
        },
        problem.objective,
        problem.robust.name(),
        options.jobs,
        if options.jobs == 1 { "" } else { "s" },
    );
    let interrupt = Interrupt::install().context("cannot install the Ctrl-C handler")?;
    let cancel = interrupt.flag();
    let progress = TuneProgress::new(options.budget);
    let history = history_path(args).map(Path::to_path_buf);
    let mut write_error: Option<anyhow::Error> = None;
    let mut on_generation = |evals: &[crate::tune::Evaluation],
                             best: Option<&crate::tune::Evaluation>| {
        progress.update(evals.len(), best);
        if let Some(path) = &history
            && write_error.is_none()
            && let Err(e) = crate::files::atomic::write_atomic(
                path,
                to_history(&problem, &settings, evals).as_bytes(),
            )
        {
            write_error = Some(anyhow::anyhow!(
                "cannot write the history {}: {e}",
                path.display()
            ));
            interrupt.request();
        }
    };
    let outcome = tune(&problem, &options, &known, &cancel, &mut on_generation)
        .map_err(anyhow::Error::msg)?;
    progress.finish();
    if let Some(e) = write_error {
        return Err(e);
    }
    for note in &outcome.notes {
        eprintln!("note: {note}");
    }
    if let Some(path) = &history {
        eprintln!(
            "wrote {} ({} evaluations)",
            path.display(),
            outcome.evaluations.len()
        );
    }
    finish(args, &problem, &outcome, &interrupt)
}

/// Writes the best preset, prints the report, and decides the exit.
fn finish(
    args: &TuneArgs,
    problem: &Problem,
    outcome: &TuneOutcome,
    interrupt: &Interrupt,
) -> anyhow::Result<()> {
    let best = outcome.best();
    let feasible = best.is_some_and(|b| b.feasible());
    if let (Some(path), Some(b)) = (&args.best_preset, best) {
        if feasible {
            write_best_preset(path, problem, outcome, b)?;
        } else {
            eprintln!(
                "--best-preset {}: not written, no point met every requirement",
                path.display()
            );
        }
    }
    let text = if args.json {
        report_json(problem, outcome) + "\n"
    } else {
        report_text(problem, outcome)
    };
    super::sweep::write_stdout(&text)?;
    eprintln!(
        "ran {} evaluations ({} read back) in {:.2} s on {} threads",
        outcome.evaluations.len(),
        outcome.replayed,
        outcome.elapsed_s,
        outcome.threads
    );
    if interrupt.requested() {
        eprintln!(
            "stopped by {} after {} of {} evaluations; the best so far is above{}",
            interrupt.cause(),
            outcome.evaluations.len(),
            args.budget,
            match history_path(args) {
                Some(p) => format!(", the history in {}", p.display()),
                None => String::new(),
            }
        );
        return Err(RunError::Interrupted(interrupt.cause()).into());
    }
    if !feasible {
        bail!(
            "no point met every requirement in {} evaluations (the least violating is reported above)",
            outcome.evaluations.len()
        );
    }
    Ok(())
}

fn write_best_preset(
    path: &Path,
    problem: &Problem,
    outcome: &TuneOutcome,
    best: &crate::tune::Evaluation,
) -> anyhow::Result<()> {
    let mut s = problem
        .scenario_with(&best.values)
        .map_err(|e| anyhow::anyhow!("the best point's gains: {e}"))?;
    let setting: Vec<String> = problem
        .axes
        .iter()
        .zip(&best.values)
        .map(|(a, v)| format!("{} = {}", a.name, crate::numfmt::num(*v)))
        .collect();
    s.name = format!("{}, tuned ({})", problem.base.name, setting.join(", "));
    let reqs: Vec<String> = problem.requirements.iter().map(|r| r.to_string()).collect();
    let header = format!(
        "{} to requirements: evaluation {} of {}, {} {} over {} run(s) = {}.\n# Requirements met ({} over seeds {:?}{}): {}.\n# Found by: {}\n# adaptune run --scenario {} runs it with seed {}.\n",
        crate::files::output_plan::TUNE_PRESET_HEADER,
        best.index + 1,
        outcome.evaluations.len(),
        problem.objective,
        problem.robust.name(),
        best.runs,
        best.objective,
        problem.robust.name(),
        problem.seeds,
        if problem.uncertain.is_empty() {
            String::new()
        } else {
            format!(" and {} plant samples", problem.samples.len())
        },
        if reqs.is_empty() {
            "none given".to_string()
        } else {
            reqs.join(", ")
        },
        command_line(),
        path.display(),
        s.seed,
    );
    let text = format!("{header}{}", scenario_to_toml(&s));
    crate::config::scenario_from_str(&text, &path.display().to_string())
        .context("the best preset does not read back (a bug: please report it)")?;
    crate::files::atomic::write_atomic(path, text.as_bytes())
        .with_context(|| format!("cannot write the preset {}", path.display()))?;
    eprintln!("wrote {} ({})", path.display(), setting.join(", "));
    Ok(())
}
