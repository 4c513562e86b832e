//! Linux scheduling tweaks the control thread applies to itself: timer slack and SCHED_FIFO.

use super::ThreadTuning;

/// Applies what it can; returns a sentence for each tweak the system refused.
pub fn apply(tuning: ThreadTuning) -> Vec<String> {
    let mut problems = Vec::new();
    if let Some(ns) = tuning.timer_slack_ns {
        // SAFETY: prctl(PR_SET_TIMERSLACK) takes a plain integer and only affects this thread.
        let rc = unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, ns as libc::c_ulong, 0, 0, 0) };
        if rc != 0 {
            problems.push(format!(
                "timer slack {ns} ns refused: {}",
                std::io::Error::last_os_error()
            ));
        }
    }
    if let Some(priority) = tuning.fifo_priority {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: pid 0 is the calling thread; `param` lives for the call.
        let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
        if rc != 0 {
            problems.push(format!(
                "SCHED_FIFO priority {priority} refused ({}); running with normal priority",
                std::io::Error::last_os_error()
            ));
        }
    }
    problems
}
