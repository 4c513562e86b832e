//! What each plot shows: its title with the y unit, its traces (colour, style, name) and
//! its extras (true masses, torque limits, the cond(W) threshold, a log scale).
//!
//! Units follow SPEC §2–5 with Θ in kg and τ in N·m: φ is in N·m/kg, so W (φfᵀφf) and
//! λmin(W) are in (N·m/kg)², N and WΘ̂ − N (φfᵀτf) in (N·m)²/kg, and R, which Γ turns
//! into a rate of change of Θ̂ (kg/s), in N·m/(kg·s). Plain data, no drawing.
//!
//! Texts here avoid combining marks (the hat of Θ̂): the GUI's fonts cannot draw them.

use super::super::history::Series;
use eframe::egui::Color32;

pub const JOINT1: Color32 = Color32::from_rgb(80, 160, 255);
pub const JOINT2: Color32 = Color32::from_rgb(255, 140, 60);
pub const DEMAND1: Color32 = Color32::from_rgb(150, 190, 235);
pub const DEMAND2: Color32 = Color32::from_rgb(235, 190, 150);
pub const GAIN_MARK: Color32 = Color32::from_rgb(200, 120, 255);
pub const RESET_MARK: Color32 = Color32::from_rgb(150, 150, 150);
pub const FAULT_MARK: Color32 = Color32::from_rgb(240, 60, 60);
pub const COND_OK: Color32 = Color32::from_rgb(80, 200, 170);
pub const COND_WARN: Color32 = Color32::from_rgb(240, 80, 70);

/// How a trace is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A plain line (smooth signals: angles, cond(W), λmin(W)).
    Line,
    /// A demand: a wider, lighter line under the measured one, so both stay visible
    /// where they coincide.
    Demand,
    /// A chattering signal: its min/max envelope drawn lightly, its moving mean on top.
    Band,
    /// The sim twin's prediction: dashed, and drawn only while a twin runs beside the
    /// plant (the CAN arm; see `gui::twin_view`).
    Twin,
}

/// One series in a plot.
#[derive(Debug, Clone, Copy)]
pub struct Trace {
    pub series: Series,
    /// The legend text.
    pub name: &'static str,
    pub colour: Color32,
    pub style: Style,
}

const fn tr(series: Series, name: &'static str, colour: Color32, style: Style) -> Trace {
    Trace {
        series,
        name,
        colour,
        style,
    }
}

/// Something a plot draws besides its traces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extra {
    None,
    /// The true masses as dashed lines, and a y-range that keeps them and both mean
    /// estimates in view (the envelopes may run off the edge).
    TrueMasses,
    TorqueLimits,
    /// Log scale with the excitation threshold.
    CondThreshold,
    /// Log scale.
    Log,
}

/// One plot.
#[derive(Debug, Clone, Copy)]
pub struct PlotDef {
    pub id: &'static str,
    /// The title, naming the y unit.
    pub title: &'static str,
    /// The y unit alone (hover labels).
    pub unit: &'static str,
    pub traces: &'static [Trace],
    pub extra: Extra,
}

impl PlotDef {
    pub fn is_log(&self) -> bool {
        matches!(self.extra, Extra::CondThreshold | Extra::Log)
    }

    pub fn has_band(&self) -> bool {
        self.traces.iter().any(|t| t.style == Style::Band)
    }
}

/// The unit of W and λmin(W).
pub const W_UNIT: &str = "(N·m/kg)²";
/// The unit of N and WΘ̂ − N.
pub const W_ERR_UNIT: &str = "(N·m)²/kg";
/// The unit of R.
pub const R_UNIT: &str = "N·m/(kg·s)";

/// The plots, in reading order (two per row).
pub const PLOTS: [PlotDef; 8] = [
    PlotDef {
        id: "tracking",
        title: "joint angles q, qd (deg)",
        unit: "deg",
        traces: &[
            tr(Series::Qd1Deg, "qd1", DEMAND1, Style::Demand),
            tr(Series::Qd2Deg, "qd2", DEMAND2, Style::Demand),
            tr(Series::Q1Deg, "q1", JOINT1, Style::Line),
            tr(Series::Q2Deg, "q2", JOINT2, Style::Line),
            tr(Series::QTwin1Deg, "q1 twin", JOINT1, Style::Twin),
            tr(Series::QTwin2Deg, "q2 twin", JOINT2, Style::Twin),
        ],
        extra: Extra::None,
    },
    PlotDef {
        id: "error",
        title: "tracking error qd − q (deg)",
        unit: "deg",
        traces: &[
            tr(Series::E2Deg, "e2", JOINT2, Style::Band),
            tr(Series::E1Deg, "e1", JOINT1, Style::Band),
        ],
        extra: Extra::None,
    },
    PlotDef {
        id: "masses",
        title: "mass estimates (kg), true dashed",
        unit: "kg",
        traces: &[
            tr(Series::M2Kg, "m2", JOINT2, Style::Band),
            tr(Series::M1Kg, "m1", JOINT1, Style::Band),
        ],
        extra: Extra::TrueMasses,
    },
    PlotDef {
        id: "torque",
        title: "torque τ (N·m), limits dashed",
        unit: "N·m",
        traces: &[
            tr(Series::Tau2Nm, "τ2", JOINT2, Style::Band),
            tr(Series::Tau1Nm, "τ1", JOINT1, Style::Band),
        ],
        extra: Extra::TorqueLimits,
    },
    PlotDef {
        id: "cond",
        title: "cond(W), log",
        unit: "",
        traces: &[tr(Series::Log10CondW, "cond(W)", COND_OK, Style::Line)],
        extra: Extra::CondThreshold,
    },
    PlotDef {
        id: "lambda",
        title: "λmin(W) ((N·m/kg)², log)",
        unit: W_UNIT,
        traces: &[tr(Series::Log10LambdaMinW, "λmin(W)", COND_OK, Style::Line)],
        extra: Extra::Log,
    },
    PlotDef {
        id: "big_r",
        title: "sliding term R (N·m/(kg·s))",
        unit: R_UNIT,
        traces: &[
            tr(Series::R2, "R2", JOINT2, Style::Band),
            tr(Series::R1, "R1", JOINT1, Style::Band),
        ],
        extra: Extra::None,
    },
    PlotDef {
        id: "w_err",
        title: "WΘ − N ((N·m)²/kg)",
        unit: W_ERR_UNIT,
        traces: &[
            tr(Series::WErr2, "(WΘ−N)2", JOINT2, Style::Band),
            tr(Series::WErr1, "(WΘ−N)1", JOINT1, Style::Band),
        ],
        extra: Extra::None,
    },
];

/// The plot definition a series is drawn in, and its trace.
pub fn trace_of(series: Series) -> Option<(&'static PlotDef, &'static Trace)> {
    PLOTS
        .iter()
        .find_map(|p| p.traces.iter().find(|t| t.series == series).map(|t| (p, t)))
}
