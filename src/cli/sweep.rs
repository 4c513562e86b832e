//! `adaptune sweep`: vary gains over a grid or a Latin hypercube, run every point headless
//! with the one engine on all cores, rank the points by an objective, flag the Pareto
//! front of mass E_IAE against chattering, and write the rows (CSV), the best point (a
//! preset) and a summary; `--shard`/`--merge` split one sweep over many machines. The
//! flags that choose the ranking and the points besides the grid are `sweep_select`'s.

use super::progress::SweepProgress;
use super::sweep_report::{print_summary, summary_json};
use crate::config::{ConfigError, load_scenario_file};
use crate::control::Algorithm;
use crate::run::{Interrupt, RunError};
use crate::scenario::Scenario;
use crate::sweep::csv::to_csv;
use crate::sweep::provenance::{Provenance, content_hash};
use crate::sweep::run::JobsCap;
use crate::sweep::{
    Objective, PointSummary, Ranking, Row, RunOptions, Shard, SweepPlan, Vary, grid,
    latin_hypercube, parse_seeds, rank_with, run_baseline, run_sweep,
};
use anyhow::{Context, bail};
use std::path::PathBuf;

#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// The scenario to sweep: table3, table4, table5 or a scenario/preset .toml file
    /// (with --merge: optional, for the baseline and --best-preset; with --around: default
    /// the preset around which the grid is).
    #[arg(long, visible_alias = "preset", required_unless_present_any = ["merge", "around"])]
    pub scenario: Option<String>,
    /// A gain and its values: NAME=4,10,40, NAME=1..80:8 (linear, ends included) or
    /// NAME=1..80:8:log. NAME is a gain's key (kr1, kappa_s, gamma1; gamma sets γ1 and γ2).
    /// Repeat for more axes; the points are the Cartesian product. With --around, a bare
    /// NAME gets a local grid around the preset's value.
    #[arg(
        long = "vary",
        value_name = "NAME=VALUES",
        required_unless_present_any = ["merge", "points"]
    )]
    pub vary: Vec<String>,
    /// Draw this many Latin-hypercube points inside the ranges instead of the grid.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = super::whole_number::<usize>)]
    pub samples: Option<usize>,
    /// The seed of the Latin hypercube's draw.
    #[arg(long, value_name = "N", default_value_t = 1, allow_negative_numbers = true, value_parser = super::whole_number::<u64>)]
    pub sample_seed: u64,
    /// Disturbance seeds to repeat every point with: 1,2,3 or 1..8 (default: the
    /// scenario's own). Each seed is a row; the ranking uses the mean (or --rank worst) over seeds.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub seeds: Option<String>,
    /// Override the run length (s).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Override the controller rate (Hz).
    #[arg(long, allow_negative_numbers = true)]
    pub rate_hz: Option<f64>,
    /// The adaptation law; defaults to the scenario's own.
    #[arg(long, value_enum)]
    pub algo: Option<SweepAlgo>,
    /// What to minimise: a weighted sum of metric columns (default:
    /// iae_m1_kg + iae_m2_kg; with --merge, the shards' own).
    #[arg(long, allow_hyphen_values = true)]
    pub objective: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = super::whole_number::<usize>)]
    pub jobs: Option<usize>,
    /// Run only every N-th point, starting at K (0 <= K < N), for a cluster job array.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Write one row per point and seed here.
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// The arm from an arm file (`adaptune identify --out`): its [arm] and [arm_effects]
    /// replace the scenario's for every point.
    #[arg(long, value_name = "FILE")]
    pub arm: Option<PathBuf>,
    /// Print the ranked rows and the front as JSON on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write the best feasible point as a preset (`adaptune run --scenario PATH` and the GUI
    /// load it); with --require and no point meeting them all, write nothing and fail.
    #[arg(long, value_name = "PATH")]
    pub best_preset: Option<PathBuf>,
    /// Combine the CSVs of a sharded sweep and rank them as one sweep.
    #[arg(long, value_name = "CSV", num_args = 1.., conflicts_with_all = ["vary", "samples", "shard", "seeds", "points", "around"])]
    pub merge: Vec<PathBuf>,
    #[command(flatten)]
    pub select: super::sweep_select::SelectArgs,
}

/// The law a sweep runs (one at a time).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepAlgo {
    Novel,
    Gradient,
    Ls,
}

impl From<SweepAlgo> for Algorithm {
    fn from(a: SweepAlgo) -> Self {
        match a {
            SweepAlgo::Novel => Algorithm::Novel,
            SweepAlgo::Gradient => Algorithm::Gradient,
            SweepAlgo::Ls => Algorithm::Ls,
        }
    }
}

/// The scenario with the command line's overrides, validated.
pub(super) fn load_base(args: &SweepArgs, name: &str) -> Result<Scenario<2>, ConfigError> {
    let (mut file, origin) = load_scenario_file(name)?;
    if let Some(d) = args.duration {
        file.duration_s = d;
    }
    if let Some(r) = args.rate_hz {
        file.rate_hz = r;
    }
    if let Some(a) = args.algo {
        file.algorithm = a.into();
    }
    let mut scenario = file.validate(&origin)?;
    if let Some(arm) = &args.arm {
        crate::config::arm_file::apply_arm_file(&mut scenario, arm)?;
    }
    Ok(scenario)
}

/// The plan of the sweep the arguments describe (this shard's points).
pub fn plan_for(args: &SweepArgs) -> anyhow::Result<SweepPlan> {
    let name = args
        .scenario
        .as_deref()
        .or(args.select.around.as_deref())
        .context("--scenario is required (table3, table4, table5 or a .toml file)")?;
    let (axes, listed) = super::sweep_select::axes_for(args)?;
    for (i, a) in axes.iter().enumerate() {
        for b in &axes[..i] {
            if let Some(id) = a.targets.iter().find(|id| b.targets.contains(id)) {
                bail!(
                    "--vary {} and --vary {} both set {}; vary each gain entry once",
                    b.name,
                    a.name,
                    id.key()
                );
            }
        }
    }
    let base = load_base(args, name)?;
    let points = match (listed, args.samples) {
        (Some(points), _) => points,
        (None, Some(0)) => bail!("--samples 0: draw at least 1 point"),
        (None, Some(n)) if n > crate::sweep::points::MAX_POINTS => bail!(
            "--samples {n}: at most {} points",
            crate::sweep::points::MAX_POINTS
        ),
        (None, Some(n)) => latin_hypercube(&axes, n, args.sample_seed),
        (None, None) => grid(&axes)?,
    };
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(anyhow::Error::msg)?,
        None => Shard::ALL,
    };
    let points = points
        .into_iter()
        .enumerate()
        .filter(|(i, _)| shard.holds(*i))
        .map(|(_, p)| p)
        .collect();
    let seeds = match &args.seeds {
        Some(text) => parse_seeds(text)?,
        None => vec![base.seed],
    };
    Ok(SweepPlan {
        base,
        axes,
        points,
        seeds,
    })
}

/// The whole `adaptune sweep` command.
pub fn sweep_command(args: &SweepArgs) -> anyhow::Result<()> {
    let objective_text = args
        .objective
        .as_deref()
        .unwrap_or(crate::sweep::DEFAULT_OBJECTIVE);
    let ranking = args.select.ranking(Objective::parse(objective_text)?)?;
    let objective = &ranking.objective;
    if args.jobs == Some(0) {
        bail!("--jobs 0: give at least 1 worker thread (default: all cores)");
    }
    check_writable(args)?;
    if !args.merge.is_empty() {
        return super::sweep_merge::merge_command(args, ranking);
    }
    let plan = plan_for(args)?;
    let interrupt = Interrupt::install().context("cannot install the Ctrl-C handler")?;
    let cancel = interrupt.flag();
    let total = plan.runs();
    eprintln!(
        "sweep: {} points × {} seed{} = {total} runs of {} s at {} Hz ({}), objective {objective}",
        plan.points.len(),
        plan.seeds.len(),
        if plan.seeds.len() == 1 { "" } else { "s" },
        crate::numfmt::num(plan.base.duration_s),
        crate::numfmt::num(plan.base.rate_hz),
        plan.base.algorithm,
    );
    if let (threads, Some(cap)) = crate::sweep::run::worker_threads(args.jobs, total) {
        let why = match cap {
            JobsCap::Runs(runs) => format!("one per run: this sweep has {runs}"),
            JobsCap::Cores(cores) => format!(
                "at most {} per core on this machine's {cores}",
                crate::sweep::run::MAX_JOBS_PER_CORE
            ),
        };
        eprintln!(
            "--jobs {}: using {threads} thread{} ({why})",
            args.jobs.unwrap_or(0),
            if threads == 1 { "" } else { "s" }
        );
    }
    let progress = SweepProgress::new(total);
    let options = RunOptions {
        jobs: args.jobs,
        nice: None,
        idle: false,
    };
    let run =
        run_sweep(&plan, options, &cancel, &|_| progress.inc()).map_err(anyhow::Error::msg)?;
    progress.finish();
    let baseline = if interrupt.requested() {
        Vec::new()
    } else {
        run_baseline(&plan, &cancel)
    };
    let mut rows = run.rows;
    let points = rank_with(&mut rows, &ranking);
    let mut baseline = baseline;
    let base_point = rank_with(&mut baseline, &ranking).into_iter().next();
    let names = plan.names();
    let provenance = provenance_of(args, &plan.base, &plan.seeds, &ranking);
    finish(
        args,
        &provenance,
        &ranking,
        &names,
        &rows,
        &points,
        base_point.as_ref(),
        Some(&plan.base),
        Some(&plan.axes),
    )?;
    if interrupt.requested() {
        let kept = match &args.csv {
            Some(p) => format!("the {} that finished are in {}", rows.len(), p.display()),
            None => format!("{} finished (no --csv to keep them)", rows.len()),
        };
        // Said here: a stop is not an error, and its exit status is the signal's.
        eprintln!(
            "stopped by {}: {} of {total} runs are missing; {kept}",
            interrupt.cause(),
            run.missing
        );
        return Err(RunError::Interrupted(interrupt.cause()).into());
    }
    eprintln!(
        "ran {} runs in {:.2} s on {} threads ({:.1} runs/s)",
        rows.len(),
        run.elapsed_s,
        run.threads,
        rows.len() as f64 / run.elapsed_s.max(1e-9)
    );
    Ok(())
}

/// Checks --csv and --best-preset against the output plan's rules before any run or
/// merge: neither may be the scenario, a shard or the other, nor replace a file that is
/// not an earlier output of its kind.
fn check_writable(args: &SweepArgs) -> anyhow::Result<()> {
    use crate::files::output_plan::{OutputKind, PlannedInput, PlannedOutput, check_plan};
    let mut inputs: Vec<PlannedInput> = args
        .merge
        .iter()
        .map(|path| PlannedInput {
            path: path.clone(),
            role: "a shard this merge reads".into(),
        })
        .collect();
    if let Some(name) = &args.scenario
        && crate::scenario::paper::builtin(name).is_none()
    {
        inputs.push(PlannedInput {
            path: PathBuf::from(name),
            role: "the scenario file this sweep reads".into(),
        });
    }
    if let Some(arm) = &args.arm {
        inputs.push(PlannedInput {
            path: arm.clone(),
            role: "the arm file this sweep reads (--arm)".into(),
        });
    }
    if let Some(points) = &args.select.points {
        inputs.push(PlannedInput {
            path: points.clone(),
            role: "the CSV whose points this sweep runs (--points)".into(),
        });
    }
    if let Some(name) = &args.select.around
        && crate::scenario::paper::builtin(name).is_none()
    {
        inputs.push(PlannedInput {
            path: PathBuf::from(name),
            role: "the preset this sweep varies around (--around)".into(),
        });
    }
    let outputs = PlannedOutput::given(&[
        ("--csv", OutputKind::SweepCsv, &args.csv),
        ("--best-preset", OutputKind::Preset, &args.best_preset),
    ]);
    check_plan(&outputs, &inputs)?;
    Ok(())
}

/// The provenance line of a sweep of `base` with these seeds, ranked by `ranking`.
pub(super) fn provenance_of(
    args: &SweepArgs,
    base: &Scenario<2>,
    seeds: &[u64],
    ranking: &Ranking,
) -> Provenance {
    let name = args.scenario.as_deref().map_or(base.name.clone(), |s| {
        std::path::Path::new(s)
            .file_stem()
            .map_or(s.to_string(), |f| f.to_string_lossy().into_owned())
    });
    Provenance {
        scenario: name,
        scenario_hash: content_hash(&crate::config::scenario_to_toml(base)),
        rate_hz: base.rate_hz,
        algorithm: base.algorithm.to_string(),
        duration_s: base.duration_s,
        seeds: seeds.to_vec(),
        objective: ranking.objective.to_string(),
    }
}

/// Writes the CSV and the best preset, then prints the summary or the JSON.
#[allow(clippy::too_many_arguments)]
pub(super) fn finish(
    args: &SweepArgs,
    provenance: &Provenance,
    ranking: &Ranking,
    names: &[String],
    rows: &[Row],
    points: &[PointSummary],
    baseline: Option<&PointSummary>,
    base: Option<&Scenario<2>>,
    axes: Option<&[Vary]>,
) -> anyhow::Result<()> {
    if let Some(path) = &args.csv {
        crate::files::atomic::write_atomic(path, to_csv(provenance, names, rows).as_bytes())
            .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
        eprintln!("wrote {} ({} rows)", path.display(), rows.len());
    }
    let preset = match &args.best_preset {
        Some(path) => {
            let (Some(base), Some(axes)) = (base, axes) else {
                bail!(
                    "--best-preset with --merge needs --scenario FILE: the scenario the shards ran"
                );
            };
            super::sweep_best::write_best_preset(path, base, axes, names, points, ranking)
        }
        None => Ok(()),
    };
    let text = if args.json {
        summary_json(names, ranking, rows, points, baseline) + "\n"
    } else {
        print_summary(names, ranking, points, baseline)
    };
    // No feasible point to write is an error, after the summary that shows why.
    write_stdout(&text).and(preset)
}

/// Prints to stdout; a reader that went away (`| head`) is not an error.
pub(super) fn write_stdout(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(anyhow::anyhow!("cannot write to stdout: {e}"))
        }
        _ => Ok(()),
    }
}
