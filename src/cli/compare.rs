//! `adaptune compare A B`: two sessions' metrics side by side (recomputed from their
//! samples), Δ = B − A, and the gains and scenario settings that differ. A and B are
//! adaptune `.rrd` recordings or CSV files.

use super::side_by_side::{json_rows, table};
use crate::config::ScenarioFile;
use crate::control::GainId;
use crate::recorded::{CsvScenario, Recorded, read_session};
use crate::replay::metrics_of;
use crate::scenario::Scenario;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, Clone, clap::Args)]
pub struct CompareArgs {
    /// The first session (.rrd or .csv): the reference, A.
    pub a: PathBuf,
    /// The second session (.rrd or .csv): B. Δ = B − A.
    pub b: PathBuf,
    /// Print the comparison as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The gain entries whose values differ at the start of the two scenarios.
pub fn gains_that_differ(a: &Scenario<2>, b: &Scenario<2>) -> Vec<(GainId, f64, f64)> {
    a.gains.differing(&b.gains)
}

fn flatten(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&path, v, out);
            }
        }
        other => {
            out.insert(prefix.to_string(), other.to_string());
        }
    }
}

/// The scenario settings (other than the gains) that differ: (field, A's, B's).
pub fn settings_that_differ(a: &Scenario<2>, b: &Scenario<2>) -> Vec<(String, String, String)> {
    let fields = |s: &Scenario<2>| {
        let mut out = BTreeMap::new();
        if let Ok(v) = toml::Value::try_from(ScenarioFile::from_scenario(s)) {
            flatten("", &v, &mut out);
        }
        out.retain(|k, _| !k.starts_with("gains.") && k != "name");
        out
    };
    let (fa, fb) = (fields(a), fields(b));
    let mut keys: Vec<&String> = fa.keys().chain(fb.keys()).collect();
    keys.sort();
    keys.dedup();
    let none = "(not set)".to_string();
    keys.into_iter()
        .filter(|k| fa.get(*k) != fb.get(*k))
        .map(|k| {
            (
                k.clone(),
                fa.get(k).unwrap_or(&none).clone(),
                fb.get(k).unwrap_or(&none).clone(),
            )
        })
        .collect()
}

/// A one-line description of a session for headers.
pub fn describe(r: &Recorded<2>) -> String {
    format!(
        "{} ({} samples, {} s, {} epoch{})",
        r.path.display(),
        r.samples.len(),
        crate::numfmt::num(r.duration_s()),
        r.epochs.len(),
        if r.epochs.len() == 1 { "" } else { "s" }
    )
}

/// What a reader must know about a session beside its numbers.
pub fn warnings_of(r: &Recorded<2>) -> Vec<String> {
    let mut w: Vec<String> = r.truncated.iter().cloned().collect();
    w.extend(r.notes.iter().cloned());
    if !r.scenario_known {
        w.push("no scenario is saved beside this CSV: its gains are unknown".into());
    }
    let changes = r.changes.len();
    if changes > 0 {
        w.push(format!(
            "{changes} gain or law settings were recorded during the session (at their samples)"
        ));
    }
    w
}

/// The whole `adaptune compare` command.
pub fn compare_command(args: &CompareArgs) -> anyhow::Result<()> {
    let a = read_session(&args.a, CsvScenario::BesideOrDefaults)?;
    let b = read_session(&args.b, CsvScenario::BesideOrDefaults)?;
    let (ma, mb) = (metrics_of(&a, &a.samples), metrics_of(&b, &b.samples));
    let (sa, sb) = (&a.epochs[0].scenario, &b.epochs[0].scenario);
    let known = a.scenario_known && b.scenario_known;
    let gains = if known {
        gains_that_differ(sa, sb)
    } else {
        Vec::new()
    };
    let settings = if known {
        settings_that_differ(sa, sb)
    } else {
        Vec::new()
    };
    if args.json {
        let doc = json!({
            "a": {"path": a.path, "samples": a.samples.len(), "warnings": warnings_of(&a)},
            "b": {"path": b.path, "samples": b.samples.len(), "warnings": warnings_of(&b)},
            "metrics": json_rows(&ma, &mb),
            "gains_that_differ": gains.iter().map(|(id, x, y)| json!({"gain": id.key(), "a": x, "b": y})).collect::<Vec<_>>(),
            "settings_that_differ": settings.iter().map(|(k, x, y)| json!({"field": k, "a": x, "b": y})).collect::<Vec<_>>(),
            "scenarios_known": known,
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    println!("A: {}", describe(&a));
    for w in warnings_of(&a) {
        println!("   note: {w}");
    }
    println!("B: {}", describe(&b));
    for w in warnings_of(&b) {
        println!("   note: {w}");
    }
    println!();
    print!("{}", table("A", &ma, "B", &mb));
    println!();
    if !known {
        println!("gains and settings: unknown for a CSV with no scenario beside it");
    } else if gains.is_empty() && settings.is_empty() {
        println!("gains and scenario settings at the start: the same");
    } else {
        for (id, x, y) in &gains {
            println!("gain {id}: {} → {}", id.value_text(*x), id.value_text(*y));
        }
        for (field, x, y) in &settings {
            println!("setting {field}: {x} → {y}");
        }
    }
    Ok(())
}
