//! `adaptune sweep --best-preset PATH`: the best feasible point's gains written into the
//! scenario as a preset; with requirements and no point meeting them all, nothing is
//! written and the error names what the least violating point misses, and by how much.

use crate::config::scenario_to_toml;
use crate::numfmt::num;
use crate::scenario::Scenario;
use crate::sweep::{PointSummary, Ranking, Status, Vary, point_scenario};
use anyhow::{Context, bail};
use std::path::Path;

fn setting(names: &[String], values: &[f64]) -> String {
    let parts: Vec<String> = names
        .iter()
        .zip(values)
        .map(|(n, v)| format!("{n} = {v}"))
        .collect();
    parts.join(", ")
}

/// What `point` misses: each unmet requirement, its figure and the miss.
pub fn misses(ranking: &Ranking, point: &PointSummary) -> Vec<String> {
    ranking
        .requirements
        .iter()
        .zip(&point.figures)
        .filter(|(r, x)| r.violation(**x) > 0.0)
        .map(|(r, x)| match x {
            Some(x) => format!(
                "`{r}`: its {} is {} (off by {}, {}%)",
                ranking.robust.name(),
                num(*x),
                num((x - r.value).abs()),
                num(100.0 * r.violation(Some(*x)))
            ),
            None => format!("`{r}`: a seed has no value for it"),
        })
        .collect()
}

/// Writes the best feasible point's gains into the scenario as a preset, and checks it loads.
pub fn write_best_preset(
    path: &Path,
    base: &Scenario<2>,
    axes: &[Vary],
    names: &[String],
    points: &[PointSummary],
    ranking: &Ranking,
) -> anyhow::Result<()> {
    let Some(best) = points.first().filter(|p| p.feasible) else {
        let least = points.iter().find(|p| p.status == Status::Ok);
        match least {
            Some(p) if !ranking.requirements.is_empty() => bail!(
                "--best-preset {}: no point meets every --require, so none is written; the least violating (rank {}: {}) misses {}",
                path.display(),
                p.rank,
                setting(names, &p.values),
                misses(ranking, p).join("; ")
            ),
            _ => bail!(
                "--best-preset {}: no point ran ok, so there is no best point to write",
                path.display()
            ),
        }
    };
    let mut s = point_scenario(base, axes, &best.values, base.seed)
        .map_err(|e| anyhow::anyhow!("the best point's gains: {e}"))?;
    let setting = setting(names, &best.values);
    s.name = format!("{}, best of sweep ({setting})", base.name);
    let meeting = if ranking.requirements.is_empty() {
        String::new()
    } else {
        let reqs: Vec<String> = ranking.requirements.iter().map(|r| r.to_string()).collect();
        format!(" meeting {}", reqs.join(", "))
    };
    let header = format!(
        "# Written by adaptune sweep: the best of {} points{meeting} by {} ({} {} over {} seed(s)).\n# adaptune run --scenario {} runs it with seed {}.\n",
        points.len(),
        ranking.objective,
        ranking.robust.name(),
        best.objective.unwrap_or(f64::NAN),
        best.runs,
        path.display(),
        s.seed
    );
    let text = format!("{header}{}", scenario_to_toml(&s));
    crate::config::scenario_from_str(&text, &path.display().to_string())
        .context("the best preset does not read back (a bug: please report it)")?;
    crate::files::atomic::write_atomic(path, text.as_bytes())
        .with_context(|| format!("cannot write the preset {}", path.display()))?;
    eprintln!("wrote {} (rank 1: {setting})", path.display());
    Ok(())
}
