//! The stability guard of gain changes: the discrete-stability check on the gains a
//! change would make, and on a real arm the confirmation ("Send anyway" / "Cancel") a
//! change that brings a new warning waits for.

use super::{GainsPanel, PENDING_AMBER, displayable};
use crate::control::stability::StabilityContext;
use crate::control::{GainId, GainWarning, Gains};
use crate::gui::session::Session;
use crate::scenario::{DemandSpec, Limits, Scenario};
use eframe::egui;
use egui::RichText;

/// A change held back on a real arm until the user confirms the stability warning.
#[derive(Debug, Clone, PartialEq)]
pub struct PendingConfirm {
    pub changes: Vec<(GainId, f64)>,
    /// The warnings the change would bring.
    pub warnings: Vec<String>,
}

/// The label of the confirmation's send button (also its accessible name).
pub const CONFIRM_SEND: &str = "Send anyway";
/// The label of the confirmation's cancel button.
pub const CONFIRM_CANCEL: &str = "Cancel";

/// What the stability context depends on, to recompute it only when the scenario changes.
pub(super) type ContextKey = (crate::model::ArmModel<2>, Limits<2>, DemandSpec, f64);

fn context_key(s: &Scenario<2>) -> ContextKey {
    (s.arm, s.limits, s.demand_spec.clone(), s.duration_s)
}

impl GainsPanel {
    /// The stability context of the session's scenario, with λmax(W) of the latest
    /// sample while a run is live.
    fn stability_context(&mut self, session: &Session) -> StabilityContext<2> {
        let key = context_key(&session.scenario);
        let ctx = match &self.context {
            Some((k, ctx)) if *k == key => *ctx,
            _ => {
                let ctx = session.scenario.stability_context();
                self.context = Some((key, ctx));
                ctx
            }
        };
        let live = (session.state == crate::backend::RunState::Running)
            .then_some(session.latest)
            .flatten()
            .map(|s| s.cond_w * s.lambda_min_w)
            .filter(|l| l.is_finite() && *l > 0.0);
        StabilityContext {
            lambda_max_w: live,
            ..ctx
        }
    }

    /// The discrete-stability warnings these gains would get on the session's scenario.
    pub fn stability_warnings(&mut self, session: &Session, gains: &Gains<2>) -> Vec<GainWarning> {
        let ctx = self.stability_context(session);
        crate::control::stability::check(
            gains,
            session.scenario.algorithm,
            session.scenario.rate_hz,
            &ctx,
        )
    }

    /// Sends `changes`, after the stability check: on a real arm or the CAN arm, a change
    /// that brings a warning the gains in force do not have waits for confirmation
    /// instead, unless every gain of it is within what an earlier confirmation allowed.
    pub fn propose(&mut self, session: &mut Session, changes: Vec<(GainId, f64)>) {
        if changes.is_empty() {
            return;
        }
        let allowed = changes
            .iter()
            .all(|&(id, v)| self.allowance(id).is_some_and(|a| v <= a));
        if (session.real_arm || self.on_can_arm) && !allowed {
            let mut candidate = session.desired;
            for &(id, v) in &changes {
                if candidate.set(id, v).is_err() {
                    // Out of range: the backend refuses it and says why.
                    return session.request_gains(changes);
                }
            }
            let now: Vec<String> = self
                .stability_warnings(session, &session.desired)
                .into_iter()
                .map(|w| w.message)
                .collect();
            let new: Vec<String> = self
                .stability_warnings(session, &candidate)
                .into_iter()
                .map(|w| w.message)
                .filter(|m| !now.contains(m))
                .collect();
            if !new.is_empty() {
                self.confirm = Some(PendingConfirm {
                    changes,
                    warnings: new,
                });
                return;
            }
        }
        self.confirm = None;
        session.request_gains(changes);
    }

    /// The confirmation bar of a held-back change.
    pub(super) fn confirm_ui(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        let Some(pending) = self.confirm.clone() else {
            return;
        };
        egui::Frame::group(ui.style())
            .stroke(egui::Stroke::new(1.5, PENDING_AMBER))
            .show(ui, |ui| {
                let arm = if session.real_arm { "real" } else { "CAN" };
                ui.colored_label(
                    PENDING_AMBER,
                    RichText::new(format!("Not sent yet: the {arm} arm is connected")).strong(),
                );
                for w in &pending.warnings {
                    ui.colored_label(PENDING_AMBER, displayable(w));
                }
                ui.horizontal(|ui| {
                    if ui.button(CONFIRM_SEND).clicked() {
                        self.confirm = None;
                        if self.on_can_arm {
                            // Confirmed: a drag may now go as far as this without asking.
                            for &(id, v) in &pending.changes {
                                self.allow(&[id], v);
                            }
                        }
                        session.request_gains(pending.changes.clone());
                    }
                    if ui.button(CONFIRM_CANCEL).clicked() {
                        self.confirm = None;
                    }
                });
            });
    }
}
