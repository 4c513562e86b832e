//! The flags of `adaptune sweep` that choose what its points are judged by and which
//! points it runs besides the grid: `--require`, `--rank mean|worst`, `--pareto`,
//! `--points FILE.csv [--top N]` and `--around PRESET [--span F] [--points-per-axis N]`;
//! and the axes and points they give (the library's [`crate::sweep::listed`] and
//! [`crate::sweep::around`] do the work).

use super::sweep::SweepArgs;
use crate::config::load_scenario_file;
use crate::sweep::around::{around_axis, check_points_per_axis, parse_span};
use crate::sweep::listed::read_points;
use crate::sweep::vary::targets_of;
use crate::sweep::{Objective, ParetoAxes, Point, Ranking, Requirement, Robust, Values, Vary};
use anyhow::{Context, bail};
use std::path::PathBuf;

/// The values per axis of `--around` without `--points-per-axis`.
pub const DEFAULT_POINTS_PER_AXIS: usize = 5;
/// The span of `--around` without `--span`.
pub const DEFAULT_SPAN: &str = "3x";

#[derive(Debug, Clone, clap::Args)]
pub struct SelectArgs {
    /// A requirement on a metric column: 'METRIC <= VALUE' or 'METRIC >= VALUE' (repeat for
    /// more). A point that misses one ranks after every point that meets them all.
    #[arg(
        long = "require",
        value_name = "'METRIC <= VALUE'",
        allow_hyphen_values = true
    )]
    pub require: Vec<String>,
    /// How a point's seeds make its figures: the mean, or each metric's worst seed.
    #[arg(long = "rank", value_enum, default_value_t = RankBy::Mean)]
    pub rank: RankBy,
    /// The Pareto front's axes: 2 or 3 metric columns (or sums a+b), comma separated
    /// (default: iae_m1_kg+iae_m2_kg,chatter1_nm_s+chatter2_nm_s).
    #[arg(long, value_name = "METRIC,METRIC[,METRIC]")]
    pub pareto: Option<String>,
    /// Run again the points of an earlier sweep CSV or tune history, best first.
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["vary", "samples", "around"])]
    pub points: Option<PathBuf>,
    /// With --points: only the file's N best points.
    #[arg(long, value_name = "N", requires = "points", allow_negative_numbers = true, value_parser = super::whole_number::<usize>)]
    pub top: Option<usize>,
    /// A local grid around this preset's gains, for each gain named by a bare --vary NAME.
    #[arg(long, value_name = "PRESET", conflicts_with = "samples")]
    pub around: Option<String>,
    /// With --around: each axis runs from value/F to value·F, log spaced (default 3x).
    #[arg(
        long,
        value_name = "Fx",
        requires = "around",
        allow_hyphen_values = true
    )]
    pub span: Option<String>,
    /// With --around: the values per axis (default 5).
    #[arg(long, value_name = "N", requires = "around", allow_negative_numbers = true, value_parser = super::whole_number::<usize>)]
    pub points_per_axis: Option<usize>,
}

/// `--rank`: how a point's seeds make its figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RankBy {
    Mean,
    Worst,
}

impl SelectArgs {
    /// What the points are ranked by.
    pub fn ranking(&self, objective: Objective) -> anyhow::Result<Ranking> {
        let requirements = self
            .require
            .iter()
            .map(|t| Requirement::parse(t))
            .collect::<Result<Vec<_>, _>>()?;
        let pareto = match &self.pareto {
            Some(text) => ParetoAxes::parse(text)?,
            None => ParetoAxes::default(),
        };
        Ok(Ranking {
            objective,
            requirements,
            robust: match self.rank {
                RankBy::Mean => Robust::Mean,
                RankBy::Worst => Robust::Worst,
            },
            pareto,
        })
    }
}

/// The sweep's axes, and with `--points` its points: `--vary NAME=VALUES` as given, bare
/// `--vary NAME`s around `--around`'s preset, or the gain columns of `--points`' file.
pub fn axes_for(args: &SweepArgs) -> anyhow::Result<(Vec<Vary>, Option<Vec<Point>>)> {
    let select = &args.select;
    // Also said here: clap lets `requires` pass when the required flag conflicts with one given.
    if select.top.is_some() && select.points.is_none() {
        bail!("--top needs --points FILE.csv: it keeps the file's N best points");
    }
    if select.around.is_none() {
        for (flag, given) in [
            ("--span", select.span.is_some()),
            ("--points-per-axis", select.points_per_axis.is_some()),
        ] {
            if given {
                bail!("{flag} needs --around PRESET: it shapes the local grid around the preset");
            }
        }
    }
    if let Some(path) = &select.points {
        if select.top == Some(0) {
            bail!("--top 0: give at least 1 (the file's N best points)");
        }
        let listed = read_points(path, select.top)?;
        eprintln!(
            "--points {}: {} point{} of the {}, best first",
            path.display(),
            listed.points.len(),
            if listed.points.len() == 1 { "" } else { "s" },
            listed.kind
        );
        let axes = listed
            .names
            .iter()
            .map(|n| {
                let targets = targets_of(n).with_context(|| format!("`{n}` is not a gain"))?;
                Ok(Vary {
                    name: n.clone(),
                    targets,
                    values: Values::List(Vec::new()),
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        return Ok((axes, Some(listed.points)));
    }
    let Some(preset) = &select.around else {
        let axes = args
            .vary
            .iter()
            .map(|t| parse_vary(t))
            .collect::<anyhow::Result<_>>()?;
        return Ok((axes, None));
    };
    let span = parse_span(select.span.as_deref().unwrap_or(DEFAULT_SPAN))?;
    let n = select.points_per_axis.unwrap_or(DEFAULT_POINTS_PER_AXIS);
    check_points_per_axis(n)?;
    let (file, origin) = load_scenario_file(preset)?;
    let gains = file.validate(&origin)?.gains;
    let mut axes = Vec::new();
    let mut local = 0;
    for text in &args.vary {
        if text.contains('=') {
            axes.push(Vary::parse(text)?);
            continue;
        }
        let (axis, note) = around_axis(&gains, text.trim(), span, n)?;
        if let Some(note) = note {
            eprintln!("{note}");
        }
        axes.push(axis);
        local += 1;
    }
    if local == 0 {
        bail!(
            "--around {preset}: name the gains to vary around it with a bare --vary NAME (no values), e.g. --vary kr1 --vary omega1"
        );
    }
    Ok((axes, None))
}

fn parse_vary(text: &str) -> anyhow::Result<Vary> {
    if !text.contains('=') {
        bail!(
            "--vary {text}: expected NAME=VALUES (e.g. kr1=1..20:8); a bare NAME is for a local grid with --around PRESET"
        );
    }
    Ok(Vary::parse(text)?)
}
