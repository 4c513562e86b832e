//! `adaptune sweep --merge A.csv B.csv …`: the shards of one sweep ranked as one. Shards
//! of different sweeps are refused, naming the difference (their provenance lines:
//! scenario, rate, law, duration, seeds, objective), and so is a shard without one
//! (written by an adaptune from before it); without `--objective` the merge ranks with
//! the shards' own objective.

use super::sweep::{SweepArgs, finish, load_base};
use crate::run::Interrupt;
use crate::sweep::csv::read_csv;
use crate::sweep::provenance::Provenance;
use crate::sweep::{Objective, Ranking, Row, SweepPlan, Vary, rank_with, run_baseline};
use anyhow::{Context, bail};
use std::collections::HashMap;
use std::path::PathBuf;

/// The shards' rows, axis names and provenance, checked to be of one sweep.
fn read_shards(args: &SweepArgs) -> anyhow::Result<(Vec<String>, Vec<Row>, Provenance)> {
    let mut first: Option<(Vec<String>, Provenance, PathBuf)> = None;
    let mut rows: Vec<Row> = Vec::new();
    let mut seen: HashMap<(Vec<u64>, u64), PathBuf> = HashMap::new();
    for path in &args.merge {
        let csv = read_csv(path)?;
        let Some(prov) = csv.provenance else {
            bail!(
                "{} has no provenance line (the scenario, rate, law, duration, seeds and objective of its sweep; adaptune writes it first in every sweep CSV since issue 21), so it cannot be checked to be a shard of the same sweep; run that shard again",
                path.display()
            );
        };
        match &first {
            None => first = Some((csv.names.clone(), prov, path.clone())),
            Some((n, p0, f)) => {
                if *n != csv.names {
                    bail!(
                        "{} varies {} but {} varies {}: merge the shards of one sweep",
                        path.display(),
                        csv.names.join(", "),
                        f.display(),
                        n.join(", ")
                    );
                }
                let diff = p0.differences(&prov);
                if !diff.is_empty() {
                    bail!(
                        "{} and {} are shards of different sweeps: {}; merge the shards of one sweep",
                        f.display(),
                        path.display(),
                        diff.join("; ")
                    );
                }
            }
        }
        for row in csv.rows {
            let key = (row.values.iter().map(|x| x.to_bits()).collect(), row.seed);
            if let Some(other) = seen.insert(key, path.clone()) {
                bail!(
                    "{} and {} both hold the point {:?} with seed {}: give each shard once",
                    other.display(),
                    path.display(),
                    row.values,
                    row.seed
                );
            }
            rows.push(row);
        }
    }
    let (names, prov, _) = first.context("--merge needs at least one CSV")?;
    Ok((names, rows, prov))
}

/// `--merge A.csv B.csv …`: the shards' rows ranked as one sweep; `ranking` is the
/// command line's, whose objective is replaced by the shards' when `--objective` is not
/// given.
pub fn merge_command(args: &SweepArgs, ranking: Ranking) -> anyhow::Result<()> {
    let (names, mut rows, mut prov) = read_shards(args)?;
    let ranking = match &args.objective {
        Some(_) => ranking,
        None => args.select.ranking(
            Objective::parse(&prov.objective)
                .with_context(|| format!("the shards' objective `{}`", prov.objective))?,
        )?,
    };
    prov.objective = ranking.objective.to_string();
    let points = rank_with(&mut rows, &ranking);
    let (base, axes, baseline) = match &args.scenario {
        Some(name) => {
            let base = load_base(args, name)?;
            let axes = names
                .iter()
                .map(|n| {
                    crate::sweep::vary::targets_of(n)
                        .map(|targets| Vary {
                            name: n.clone(),
                            targets,
                            values: crate::sweep::Values::List(Vec::new()),
                        })
                        .with_context(|| format!("the CSVs vary `{n}`, which is not a gain"))
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            let plan = SweepPlan {
                base: base.clone(),
                axes: axes.clone(),
                points: Vec::new(),
                seeds: prov.seeds.clone(),
            };
            let mut b = run_baseline(&plan, &Interrupt::never().flag());
            let bp = rank_with(&mut b, &ranking).into_iter().next();
            (Some(base), Some(axes), bp)
        }
        None => (None, None, None),
    };
    eprintln!(
        "merged {} rows ({} points) from {} files, objective {}",
        rows.len(),
        points.len(),
        args.merge.len(),
        ranking.objective
    );
    finish(
        args,
        &prov,
        &ranking,
        &names,
        &rows,
        &points,
        baseline.as_ref(),
        base.as_ref(),
        axes.as_deref(),
    )
}
