//! Errors the window would otherwise lose: a backend that does not shut down cleanly at
//! a plant swap reaches the status bar and the event log, not a discarded `Result`.

mod common;
mod gui_support;

use adaptune::backend::{Command, EndAction, Pacing};
use adaptune::gui::{AdaptuneApp, Session};
use common::{Failure, ProbePlant};
use egui_kittest::kittest::Queryable as _;

#[test]
fn a_backend_that_did_not_stop_cleanly_says_so_and_the_window_shows_it() {
    let s = gui_support::table2();
    let plant = ProbePlant::new(&s).failing(3, Failure::Panic);
    let mut session =
        Session::spawn_with_plant(s, Pacing::Stepped, EndAction::Continue, None, plant)
            .expect("spawn");
    session.command(Command::Start, "start");
    // The plant panics on its third read: the step's answer never comes.
    let _ = session.step_backend(10);
    let err = session.shutdown().expect_err("the thread panicked");
    assert!(err.contains("on purpose"), "{err}");

    // What the plant panel does with it after a swap: the status bar and the event log.
    let mut next = Session::spawn(
        gui_support::table2(),
        Pacing::Stepped,
        EndAction::Continue,
        None,
    )
    .expect("spawn");
    next.report_error(format!("the CAN backend did not shut down cleanly ({err})"));
    assert!(
        next.event_log
            .back()
            .is_some_and(|(_, t)| t.contains("did not shut down cleanly"))
    );
    let mut h = gui_support::harness(AdaptuneApp::new(next));
    h.run_steps(2);
    assert!(
        h.query_all_by_label_contains("did not shut down cleanly")
            .count()
            >= 1
    );
}
