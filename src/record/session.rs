//! What a recording says about itself: the provenance written once at the start (version,
//! algorithm, seed, rate, plant, gains, the scenario as a loadable TOML) and the static
//! names and colours of every series.

use super::paths;
use crate::control::{Algorithm, GainId, Gains};
use crate::model::BERT2_JOINT_NAMES;
use crate::model::BERT2_LINK_NAMES;
use crate::scenario::Scenario;
use rerun::components::InterpolationMode;
use rerun::{RecordingStream, RecordingStreamResult};
use std::fmt::Write as _;

/// The adaptune version written into every recording.
pub const ADAPTUNE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Everything a recording states about the session it records. Plain data, so the GUI
/// can build it from what it has and send an updated one after a scenario change.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionInfo {
    /// The recording's name in the viewer, e.g. `table4 novel`.
    pub recording_name: String,
    pub scenario_name: String,
    /// The scenario as a preset file (`adaptune run --scenario FILE` reproduces it).
    pub scenario_toml: String,
    pub algorithm: Algorithm,
    pub seed: u64,
    pub rate_hz: f64,
    pub duration_s: f64,
    pub disturbance_on: bool,
    /// What the backend drives (`Plant::describe`).
    pub plant: String,
    pub joint_names: Vec<String>,
    pub link_names: Vec<String>,
    /// Link lengths, joint to joint (m), for the arm view's scale.
    pub link_lengths_m: Vec<f64>,
    /// The true link masses of the simulated arm (kg).
    pub masses_true_kg: Vec<f64>,
    /// Every gain entry at the start of the session, in table order (switches as 0/1).
    pub gains: Vec<(GainId, f64)>,
}

/// Joint and link names: the BERT II names for that preset, `joint1`… otherwise.
pub fn arm_names(arm_preset: &str, n: usize) -> (Vec<String>, Vec<String>) {
    if arm_preset == "bert2" && n == BERT2_JOINT_NAMES.len() {
        (
            BERT2_JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
            BERT2_LINK_NAMES.iter().map(|s| s.to_string()).collect(),
        )
    } else {
        (
            (1..=n).map(|i| format!("joint{i}")).collect(),
            (1..=n).map(|i| format!("link{i}")).collect(),
        )
    }
}

/// Every gain entry's value, in table order.
pub fn gain_values<const N: usize>(gains: &Gains<N>) -> Vec<(GainId, f64)> {
    gains.entries()
}

impl SessionInfo {
    /// The description of a scenario run on `plant` (a `Plant::describe` text).
    pub fn from_scenario<const N: usize>(scenario: &Scenario<N>, plant: &str) -> Self {
        let (joint_names, link_names) = arm_names(&scenario.arm_preset, N);
        Self {
            recording_name: format!("{} {}", scenario.name, scenario.algorithm),
            scenario_name: scenario.name.clone(),
            scenario_toml: crate::config::scenario_to_toml(scenario),
            algorithm: scenario.algorithm,
            seed: scenario.seed,
            rate_hz: scenario.rate_hz,
            duration_s: scenario.duration_s,
            disturbance_on: scenario.disturbance.enabled,
            plant: plant.to_string(),
            joint_names,
            link_names,
            link_lengths_m: scenario.arm.geometry.lengths_m.to_vec(),
            masses_true_kg: scenario.arm.masses_kg.iter().copied().collect(),
            gains: gain_values(&scenario.gains),
        }
    }

    /// The provenance as markdown.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# {}\n", self.recording_name);
        let _ = writeln!(md, "| | |\n|---|---|");
        let rows: [(&str, String); 8] = [
            ("adaptune", ADAPTUNE_VERSION.to_string()),
            ("scenario", self.scenario_name.clone()),
            ("algorithm", self.algorithm.to_string()),
            ("seed", self.seed.to_string()),
            ("controller rate", format!("{} Hz", self.rate_hz)),
            ("duration", format!("{} s", self.duration_s)),
            (
                "disturbance",
                if self.disturbance_on { "on" } else { "off" }.into(),
            ),
            ("plant", self.plant.clone()),
        ];
        for (k, v) in rows {
            let _ = writeln!(md, "| {k} | {v} |");
        }
        let _ = writeln!(
            md,
            "\n## Gains at the start\n\n| gain | value | unit |\n|---|---|---|"
        );
        for (id, value) in &self.gains {
            let _ = writeln!(md, "| {} | {} | {} |", id.symbol(), value, id.def().unit);
        }
        let masses: Vec<String> = self
            .link_names
            .iter()
            .zip(&self.masses_true_kg)
            .map(|(l, m)| format!("{l} {m} kg"))
            .collect();
        let _ = writeln!(md, "\nTrue link masses: {}.", masses.join(", "));
        let _ = writeln!(
            md,
            "\nThe scenario file is at `{}`; time `t` is run seconds.",
            paths::SESSION_SCENARIO
        );
        md
    }
}

/// A short text for a gain value: `5`, `0.02`, `1e-4`.
pub fn format_gain(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn series(
    rec: &RecordingStream,
    path: &str,
    name: String,
    colour: [u8; 3],
    width: f32,
) -> RecordingStreamResult<()> {
    rec.log_static(
        path,
        &rerun::SeriesLines::new()
            .with_names([name])
            .with_colors([colour])
            .with_widths([width]),
    )
}

/// Names, colours and widths of a multi-series entity: one series per joint or link,
/// named `name(joint or link)`, coloured by index (lighter for references).
fn multi_series(
    rec: &RecordingStream,
    path: &str,
    names: &[String],
    name: impl Fn(&str) -> String,
    reference: bool,
    width: f32,
) -> RecordingStreamResult<()> {
    let colour = |i| {
        if reference {
            paths::reference_colour(i)
        } else {
            paths::series_colour(i)
        }
    };
    rec.log_static(
        path,
        &rerun::SeriesLines::new()
            .with_names(names.iter().map(|n| name(n)))
            .with_colors((0..names.len()).map(colour))
            .with_widths(std::iter::repeat_n(width, names.len())),
    )
}

/// The element names `1`, `2`, … of the numbered series (R, WΘ̂ − N).
fn numbered(n: usize) -> Vec<String> {
    (1..=n).map(|i| i.to_string()).collect()
}

/// The names and colours of the `…/mean` series (static), which say their window:
/// "shoulder τ, mean over 0.1 s (N·m)". Nothing without a window.
pub fn log_mean_names(
    rec: &RecordingStream,
    info: &SessionInfo,
    window_s: f64,
) -> RecordingStreamResult<()> {
    if window_s <= 0.0 {
        return Ok(());
    }
    let over = format!("mean over {} s", format_gain(window_s));
    let (joints, links) = (&info.joint_names, &info.link_names);
    let elements = numbered(links.len());
    let mean = |p: &str| paths::mean_of(p);
    multi_series(
        rec,
        &mean(paths::JOINT_ERROR),
        joints,
        |j| format!("{j} error, {over} (rad)"),
        false,
        2.0,
    )?;
    multi_series(
        rec,
        &mean(paths::JOINT_TAU),
        joints,
        |j| format!("{j} τ, {over} (N·m)"),
        false,
        2.0,
    )?;
    multi_series(
        rec,
        &mean(paths::M_HAT),
        links,
        |l| format!("{l} m̂, {over} (kg)"),
        false,
        2.0,
    )?;
    multi_series(
        rec,
        &mean(paths::ADAPT_R),
        &elements,
        |i| format!("R{i}, {over} (N·m/(kg·s))"),
        false,
        2.0,
    )?;
    multi_series(
        rec,
        &mean(paths::ADAPT_WTHETA_N),
        &elements,
        |i| format!("(WΘ̂−N){i}, {over} ((N·m)²/kg)"),
        false,
        2.0,
    )
}

/// Logs the static header: provenance documents, and the name, colour and width of every
/// series (once, static, so they hold on every timeline).
pub fn log_header(rec: &RecordingStream, info: &SessionInfo) -> RecordingStreamResult<()> {
    log_provenance(rec, info)?;
    let (joints, links) = (&info.joint_names, &info.link_names);
    let per_joint: [(&str, &str, bool, f32); 8] = [
        (paths::JOINT_Q, "q (rad)", false, 1.5),
        (paths::JOINT_QD, "qd (rad)", true, 1.0),
        (paths::JOINT_QDOT, "q̇ (rad/s)", false, 1.0),
        (paths::JOINT_QD_DOT, "q̇d (rad/s)", true, 1.0),
        (paths::JOINT_QD_DDOT, "q̈d (rad/s²)", true, 1.0),
        (paths::JOINT_Q_TWIN, "q twin (rad)", true, 1.0),
        (paths::JOINT_ERROR, "error (rad)", false, 1.0),
        (paths::JOINT_TAU, "τ (N·m)", false, 1.0),
    ];
    for (path, what, reference, width) in per_joint {
        multi_series(
            rec,
            path,
            joints,
            |j| format!("{j} {what}"),
            reference,
            width,
        )?;
    }
    multi_series(
        rec,
        paths::M_HAT,
        links,
        |l| format!("{l} m̂ (kg)"),
        false,
        1.5,
    )?;
    multi_series(
        rec,
        paths::M_TRUE,
        links,
        |l| format!("{l} m true (kg)"),
        true,
        1.0,
    )?;
    let elements = numbered(links.len());
    multi_series(
        rec,
        paths::ADAPT_R,
        &elements,
        |i| format!("R{i}"),
        false,
        1.0,
    )?;
    multi_series(
        rec,
        paths::ADAPT_WTHETA_N,
        &elements,
        |i| format!("(WΘ̂−N){i}"),
        false,
        1.0,
    )?;
    series(rec, paths::COND_W, "cond(W)".into(), [230, 85, 13], 1.5)?;
    series(
        rec,
        paths::LAMBDA_MIN_W,
        "λmin(W)".into(),
        [49, 130, 189],
        1.0,
    )?;
    rec.log_static(
        paths::LOOP_PERIOD_US,
        &rerun::SeriesLines::new()
            .with_names(["period p50 (µs)", "period p99 (µs)", "period max (µs)"])
            .with_colors([[49, 163, 84], [230, 85, 13], [214, 39, 40]]),
    )?;
    series(
        rec,
        paths::LOOP_OVERRUNS,
        "overruns (count)".into(),
        [214, 39, 40],
        1.0,
    )?;
    series(
        rec,
        paths::LOOP_RECORDER_DROPPED,
        "samples dropped for the recorder (count)".into(),
        [148, 103, 189],
        1.0,
    )?;
    for (i, (id, _)) in info.gains.iter().enumerate() {
        let unit = id.def().unit;
        let name = if unit.is_empty() {
            id.symbol()
        } else {
            format!("{} ({unit})", id.symbol())
        };
        rec.log_static(
            paths::gain(*id),
            &rerun::SeriesLines::new()
                .with_names([name])
                .with_colors([paths::series_colour(i)])
                .with_interpolation_mode(InterpolationMode::StepAfter),
        )?;
    }
    rec.log_static(
        paths::ARM_ACTUAL,
        &rerun::LineStrips2D::update_fields()
            .with_colors([[31, 119, 180]])
            .with_radii([0.012f32])
            .with_draw_order(20.0),
    )?;
    let reach_m = info.link_lengths_m.iter().sum::<f64>() as f32;
    let circle: Vec<[f32; 2]> = (0..=72)
        .map(|i| {
            let a = i as f32 * std::f32::consts::TAU / 72.0;
            [reach_m * a.cos(), reach_m * a.sin()]
        })
        .collect();
    let base = vec![[-0.06f32, -0.03], [0.06, -0.03], [0.0, 0.0], [-0.06, -0.03]];
    rec.log_static(
        paths::ARM_REACH,
        &rerun::LineStrips2D::new([circle, base])
            .with_colors([[90, 90, 90], [160, 160, 160]])
            .with_radii([0.002f32, 0.004]),
    )?;
    rec.log_static(
        paths::ARM_DESIRED,
        &rerun::LineStrips2D::update_fields()
            .with_colors([[230, 230, 230]])
            .with_radii([0.004f32])
            .with_draw_order(40.0),
    )?;
    Ok(())
}

/// Logs (or replaces) the provenance documents.
pub fn log_provenance(rec: &RecordingStream, info: &SessionInfo) -> RecordingStreamResult<()> {
    rec.log_static(
        paths::SESSION_INFO,
        &rerun::TextDocument::from_markdown(info.markdown()),
    )?;
    rec.log_static(
        paths::SESSION_SCENARIO,
        &rerun::TextDocument::new(info.scenario_toml.clone()),
    )
}
