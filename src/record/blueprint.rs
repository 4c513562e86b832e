//! The viewer's default layout, matching the GUI's panels: tracking, estimates, cond(W),
//! adaptation signals, torques and the arm, with the gains, event log and provenance.

use super::paths;
use super::session::SessionInfo;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel, Spatial2DView,
    Tabs, TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

fn plot(name: &str, contents: impl IntoIterator<Item = String>) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_origin("/")
        .with_contents(contents)
        .into()
}

/// `+ /<path>` for every path.
fn each(paths: &[&str]) -> Vec<String> {
    paths.iter().map(|p| format!("+ /{p}")).collect()
}

/// The default blueprint: eight plots in a 2 × 4 grid, the arm and the logs on the right,
/// the viewer following the latest data.
pub fn default_blueprint(_session: &SessionInfo) -> Blueprint {
    let mean = |p: &str| format!("+ /{}", paths::mean_of(p));
    let tracking = each(&[paths::JOINT_Q, paths::JOINT_QD, paths::JOINT_Q_TWIN]);
    let mut estimates = each(&[paths::M_HAT, paths::M_TRUE]);
    estimates.push(mean(paths::M_HAT));
    let mut errors = each(&[paths::JOINT_ERROR]);
    errors.push(mean(paths::JOINT_ERROR));
    let mut torques = each(&[paths::JOINT_TAU]);
    torques.push(mean(paths::JOINT_TAU));
    let one = |p: &str| vec![format!("+ /{p}")];
    let plots = Grid::new([
        plot("tracking q, qd, q twin (rad)", tracking),
        plot("estimates m̂, m (kg)", estimates),
        plot("tracking error qd − q (rad)", errors),
        plot("cond(W)", one(paths::COND_W)),
        plot("torques τ (N·m)", torques),
        plot("gains", one("gains/**")),
        plot("adaptation R", one("adapt/R/**")),
        plot("adaptation WΘ̂ − N", one("adapt/WthetaN/**")),
    ])
    .with_grid_columns(2);
    let side = Vertical::new([
        Spatial2DView::new("arm (m): measured, demanded")
            .with_origin("/arm")
            .into(),
        Tabs::new([
            TextLogView::new("events")
                .with_origin(format!("/{}", paths::EVENTS))
                .into(),
            TextDocumentView::new("session")
                .with_origin(format!("/{}", paths::SESSION_INFO))
                .into(),
            TextDocumentView::new("scenario.toml")
                .with_origin(format!("/{}", paths::SESSION_SCENARIO))
                .into(),
            plot("λmin(W)", one(paths::LAMBDA_MIN_W)),
            plot("loop", one("loop/**")),
        ])
        .into(),
    ])
    .with_row_shares([1.1, 1.0]);
    Blueprint::new(Horizontal::new([plots.into(), side.into()]).with_column_shares([2.3, 1.0]))
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_state(PanelState::Collapsed)
                .with_timeline(paths::TIMELINE_T)
                .with_play_state(PlayState::Following),
        )
}
