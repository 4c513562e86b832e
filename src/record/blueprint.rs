//! The viewer's default layout, matching the GUI's panels: tracking, estimates, cond(W),
//! adaptation signals, torques and the arm, with the event log and provenance beside.

use super::paths;
use rerun::blueprint::{
    Blueprint, ContainerLike, Grid, Horizontal, Spatial2DView, Tabs, TextDocumentView, TextLogView,
    TimePanel, TimeSeriesView, Vertical,
};

fn plot(name: &str, contents: &[&str]) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_origin("/")
        .with_contents(contents.iter().map(|c| c.to_string()))
        .into()
}

/// The default blueprint: plots in a 3 × 2 grid, the arm and the logs on the right.
pub fn default_blueprint() -> Blueprint {
    let cond_w = format!("+ /{}", paths::COND_W);
    let lambda_min_w = format!("+ /{}", paths::LAMBDA_MIN_W);
    let plots = Grid::new([
        plot("tracking q, qd (rad)", &["+ /joint/*/q", "+ /joint/*/qd"]),
        plot("estimates m̂, m (kg)", &["+ /estimate/**"]),
        plot("tracking error qd − q (rad)", &["+ /joint/*/error"]),
        plot("cond(W)", &[&cond_w]),
        plot("torques τ (N·m)", &["+ /joint/*/tau"]),
        plot(
            "adaptation R, WΘ̂ − N",
            &["+ /adapt/R/**", "+ /adapt/WthetaN/**"],
        ),
    ])
    .with_grid_columns(2);
    let side = Vertical::new([
        Spatial2DView::new("arm (m)").with_origin("/arm").into(),
        Tabs::new([
            TextLogView::new("events")
                .with_origin(format!("/{}", paths::EVENTS))
                .into(),
            plot("gains", &["+ /gains/**"]),
            plot("loop", &["+ /loop/**"]),
            plot("λmin(W)", &[&lambda_min_w]),
            TextDocumentView::new("session")
                .with_origin(format!("/{}", paths::SESSION_INFO))
                .into(),
            TextDocumentView::new("scenario.toml")
                .with_origin(format!("/{}", paths::SESSION_SCENARIO))
                .into(),
        ])
        .into(),
    ])
    .with_row_shares([1.0, 1.0]);
    Blueprint::new(Horizontal::new([plots.into(), side.into()]).with_column_shares([2.2, 1.0]))
        .with_auto_views(false)
        .with_time_panel(TimePanel::new().with_timeline(paths::TIMELINE_T))
}
