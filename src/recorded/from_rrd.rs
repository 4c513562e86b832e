//! A session from an adaptune `.rrd` recording: the per-sample series aligned into
//! samples (format 2's multi-series entities, `joint/q` with a scalar per joint, or format
//! 1's one entity per joint, `joint/<name>/q`), epochs from `session/epoch` with `session/epoch_scenario`, gain changes from
//! `gains/<key>` and law changes from `session/algorithm`, each at the first sample it
//! applied to.

use super::rrd::{Decoded, Series, decode};
use super::{Change, Epoch, Format, ReadError, Recorded};
use crate::config::scenario_from_str;
use crate::control::{Algorithm, GainId};
use crate::model::VecN;
use crate::record::{arm_names, paths};
use crate::sample::{Sample, flags};
use crate::scenario::Scenario;
use std::path::Path;

/// One joint's (or link's) values of a quantity: a series and its column in the rows
/// (0 in a format 1 recording's one-series entities, the joint's index in a multi-series
/// one).
#[derive(Clone, Copy)]
struct Column<'a> {
    series: &'a Series,
    col: usize,
}

impl Column<'_> {
    fn at(&self, i: usize) -> f64 {
        self.series.scalars[i * self.series.width.max(1) + self.col]
    }
}

/// The per-sample series of one recording, by quantity and joint (or link).
struct Columns<'a> {
    q: Vec<Column<'a>>,
    tau: Vec<Column<'a>>,
    /// The controller's series: absent when only the motion was read ([`Needs::Motion`]).
    controller: Option<Controller<'a>>,
    /// Present in recordings made since replay exists.
    qdot: Option<Vec<Column<'a>>>,
    qd_dot: Option<Vec<Column<'a>>>,
    qd_ddot: Option<Vec<Column<'a>>>,
}

struct Controller<'a> {
    qd: Vec<Column<'a>>,
    m_hat: Vec<Column<'a>>,
    big_r: Vec<Column<'a>>,
    w_err: Vec<Column<'a>>,
    cond_w: Column<'a>,
    lambda_min_w: Column<'a>,
}

/// What of a recording is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Needs {
    /// Every series (replay, compare, the replay view).
    All,
    /// Only the measured motion and the applied torque (q, q̇, τ) with the session's
    /// scenario and epochs, through the file's footer where it has one (identify).
    Motion,
}

/// Whether an entity is one [`Needs::Motion`] reads: the session's documents and epochs,
/// and the joints' q, q̇ and τ (format 2's `joint/q`, or format 1's `joint/<name>/q`
/// whatever the arm's joint names).
fn motion_entity(path: &str) -> bool {
    let joint = |leaf: &str| {
        path.strip_prefix("/joint/")
            .and_then(|rest| rest.strip_suffix(leaf))
            .is_some_and(|name| !name.is_empty() && !name.contains('/'))
    };
    let wide = [paths::JOINT_Q, paths::JOINT_QDOT, paths::JOINT_TAU]
        .iter()
        .any(|p| path.strip_prefix('/') == Some(*p));
    path.starts_with("/session/") || wide || joint("/q") || joint("/qdot") || joint("/tau")
}

fn entity(path: &str) -> String {
    format!("/{path}")
}

fn get<'a>(d: &'a Decoded, path: &str) -> Result<&'a Series, String> {
    d.temporal
        .get(&entity(path))
        .ok_or_else(|| format!("it has no /{path} series"))
}

/// A multi-series entity's columns, one per joint or link (format 2).
fn wide<'a>(d: &'a Decoded, path: &str, n: usize) -> Result<Vec<Column<'a>>, String> {
    let series = get(d, path)?;
    if series.width < n {
        return Err(format!(
            "its /{path} series has {} scalars a row, not {n}",
            series.width
        ));
    }
    Ok((0..n).map(|col| Column { series, col }).collect())
}

/// One-series entities, one per joint or link (format 1).
fn narrow<'a>(d: &'a Decoded, paths: Vec<String>) -> Result<Vec<Column<'a>>, String> {
    paths
        .iter()
        .map(|p| get(d, p).map(|series| Column { series, col: 0 }))
        .collect()
}

fn single<'a>(d: &'a Decoded, path: &str) -> Result<Column<'a>, String> {
    get(d, path).map(|series| Column { series, col: 0 })
}

impl<'a> Columns<'a> {
    fn find(
        d: &'a Decoded,
        joints: &[String],
        links: &[String],
        needs: Needs,
    ) -> Result<Self, String> {
        if d.temporal.contains_key(&entity(paths::JOINT_Q)) {
            let (nj, nl) = (joints.len(), links.len());
            let controller = match needs {
                Needs::Motion => None,
                Needs::All => Some(Controller {
                    qd: wide(d, paths::JOINT_QD, nj)?,
                    m_hat: wide(d, paths::M_HAT, nl)?,
                    big_r: wide(d, paths::ADAPT_R, nl)?,
                    w_err: wide(d, paths::ADAPT_WTHETA_N, nl)?,
                    cond_w: single(d, paths::COND_W)?,
                    lambda_min_w: single(d, paths::LAMBDA_MIN_W)?,
                }),
            };
            let optional = |path: &str| match needs {
                Needs::Motion if path != paths::JOINT_QDOT => None,
                _ => Some(wide(d, path, nj)),
            };
            return Ok(Self {
                q: wide(d, paths::JOINT_Q, nj)?,
                tau: wide(d, paths::JOINT_TAU, nj)?,
                controller,
                qdot: optional(paths::JOINT_QDOT).transpose()?,
                qd_dot: optional(paths::JOINT_QD_DOT).transpose()?,
                qd_ddot: optional(paths::JOINT_QD_DDOT).transpose()?,
            });
        }
        use paths::v1;
        let all = |names: &[String], f: fn(&str) -> String| names.iter().map(|n| f(n)).collect();
        let numbered = |f: fn(usize) -> String| (0..links.len()).map(f).collect();
        let controller = match needs {
            Needs::Motion => None,
            Needs::All => Some(Controller {
                qd: narrow(d, all(joints, v1::joint_qd))?,
                m_hat: narrow(d, all(links, v1::m_hat))?,
                big_r: narrow(d, numbered(v1::adapt_r))?,
                w_err: narrow(d, numbered(v1::adapt_wtheta_n))?,
                cond_w: single(d, paths::COND_W)?,
                lambda_min_w: single(d, paths::LAMBDA_MIN_W)?,
            }),
        };
        Ok(Self {
            q: narrow(d, all(joints, v1::joint_q))?,
            tau: narrow(d, all(joints, v1::joint_tau))?,
            controller,
            qdot: narrow(d, all(joints, v1::joint_qdot)).ok(),
            qd_dot: narrow(d, all(joints, v1::joint_qd_dot)).ok(),
            qd_ddot: narrow(d, all(joints, v1::joint_qd_ddot)).ok(),
        })
    }

    /// Every series the samples are read from (a multi-series entity once).
    fn every(&self) -> Vec<&'a Series> {
        let mut v: Vec<&Series> = Vec::new();
        let controller = self.controller.as_ref();
        let groups = [
            Some(&self.q),
            Some(&self.tau),
            controller.map(|c| &c.qd),
            controller.map(|c| &c.m_hat),
            controller.map(|c| &c.big_r),
            controller.map(|c| &c.w_err),
            self.qdot.as_ref(),
            self.qd_dot.as_ref(),
            self.qd_ddot.as_ref(),
        ];
        let singles: Vec<&Column> = controller
            .map(|c| vec![&c.cond_w, &c.lambda_min_w])
            .unwrap_or_default();
        let columns = groups.into_iter().flatten().flatten().chain(singles);
        for c in columns {
            if !v.iter().any(|s| std::ptr::eq(*s, c.series)) {
                v.push(c.series);
            }
        }
        v
    }
}

fn vector<const N: usize>(columns: &[Column], i: usize) -> VecN<N> {
    VecN::<N>::from_fn(|j, _| columns[j].at(i))
}

fn parse_scenario(toml: &str, origin: &str) -> Result<Scenario<2>, String> {
    scenario_from_str(toml, origin).map_err(|e| e.to_string())
}

/// The index of the first sample at or after `t_ns`.
fn sample_at(times: &[i64], t_ns: i64) -> usize {
    times.partition_point(|t| *t < t_ns)
}

/// Reads an adaptune `.rrd` recording.
pub fn read_rrd(path: &Path) -> Result<Recorded<2>, ReadError> {
    read_rrd_for(path, Needs::All)
}

/// Reads what `needs` says of an adaptune `.rrd` recording; the series not read are zero
/// in the samples.
pub fn read_rrd_for(path: &Path, needs: Needs) -> Result<Recorded<2>, ReadError> {
    let shown = path.display().to_string();
    let not_session = |why: String| ReadError::NotASession {
        path: shown.clone(),
        why,
    };
    // Looked at before it is opened: a FIFO would block, a device read for ever.
    crate::files::input::check_input(path, crate::files::input::InputKind::Recording)?;
    // Only the motion: through the footer when the file has one.
    let d = match needs {
        Needs::Motion => match super::rrd_index::decode_only(path, &motion_entity) {
            Some(d) => d,
            None => decode(path)?,
        },
        Needs::All => decode(path)?,
    };
    let scenario_toml = d
        .statics
        .get(&entity(paths::SESSION_SCENARIO))
        .and_then(|v| v.last())
        .ok_or_else(|| match &d.stopped {
            Some(cut) => ReadError::Invalid {
                path: shown.clone(),
                why: format!("it is truncated before its first whole sample ({cut})"),
            },
            None => not_session(format!("it has no /{} document", paths::SESSION_SCENARIO)),
        })?;
    let session = parse_scenario(
        scenario_toml,
        &format!("{shown} /{}", paths::SESSION_SCENARIO),
    )
    .map_err(|e| not_session(format!("its scenario does not load: {e}")))?;
    let (joints, links) = arm_names(&session.arm_preset, 2);
    let cols = match Columns::find(&d, &joints, &links, needs) {
        Ok(cols) => cols,
        Err(why) if d.stopped.is_some() => {
            return Err(ReadError::Invalid {
                path: shown,
                why: format!("it is truncated before its first whole sample ({why})"),
            });
        }
        Err(why) => return Err(not_session(why)),
    };
    let every = cols.every();
    let n = every
        .iter()
        .map(|s| s.t_ns.len().min(s.scalars.len() / s.width.max(1)))
        .min()
        .unwrap_or(0);
    let times = &cols.q[0].series.t_ns[..n];
    if let Some(bad) = every.iter().find(|s| s.t_ns[..n] != *times) {
        let at = bad
            .t_ns
            .iter()
            .zip(times)
            .position(|(a, b)| a != b)
            .unwrap_or(0);
        return Err(ReadError::Invalid {
            path: shown,
            why: format!("its per-sample series disagree on the time of sample {at}"),
        });
    }
    let mut truncated = d.stopped.as_ref().map(|e| {
        format!("truncated: the file ends mid-message ({e}); read up to the last whole sample")
    });
    if truncated.is_none() && every.iter().any(|s| s.t_ns.len() > n) {
        truncated = Some(
            "truncated: the last batch was cut short; read up to the last whole sample".into(),
        );
    }

    // Epochs, each with the scenario the backend ran it with.
    let epoch_rows = d.temporal.get(&entity(paths::SESSION_EPOCH));
    let scenario_rows = d.temporal.get(&entity(paths::SESSION_EPOCH_SCENARIO));
    let mut epochs = Vec::new();
    let mut notes = Vec::new();
    match epoch_rows {
        Some(rows) => {
            for (t, e) in rows.t_ns.iter().zip(&rows.scalars) {
                let first = sample_at(times, *t);
                if first >= n {
                    continue;
                }
                let scenario = match scenario_rows.and_then(|s| {
                    let at = s.t_ns.partition_point(|x| x <= t);
                    at.checked_sub(1).and_then(|i| s.texts.get(i))
                }) {
                    Some(toml) => {
                        parse_scenario(toml, &format!("{shown} epoch {e}")).map_err(|why| {
                            ReadError::Invalid {
                                path: shown.clone(),
                                why,
                            }
                        })?
                    }
                    None => session.clone(),
                };
                epochs.retain(|x: &Epoch<2>| x.first != first);
                epochs.push(Epoch {
                    epoch: *e as u32,
                    first,
                    scenario,
                    state_at_first: None,
                });
            }
        }
        None => notes.push(format!(
            "the recording has no /{} rows (it is older than replay): read as one epoch",
            paths::SESSION_EPOCH
        )),
    }
    if epochs.first().is_none_or(|e| e.first != 0) {
        epochs.insert(
            0,
            Epoch {
                epoch: 0,
                first: 0,
                scenario: session.clone(),
                state_at_first: None,
            },
        );
    }

    // The samples, with k counted within their epoch.
    let mut samples = Vec::with_capacity(n);
    let zero = VecN::<2>::zeros();
    let optional = |group: &Option<Vec<Column>>, i: usize| match group {
        Some(g) => vector::<2>(g, i),
        None => zero,
    };
    let mut epoch_index = 0;
    for (i, t_ns) in times.iter().enumerate() {
        while epochs.get(epoch_index + 1).is_some_and(|e| e.first <= i) {
            epoch_index += 1;
        }
        let c = cols.controller.as_ref();
        samples.push(Sample {
            k: (i - epochs[epoch_index].first) as u64,
            t_s: *t_ns as f64 / 1e9,
            q_rad: vector(&cols.q, i),
            qd_rad: c.map_or(zero, |c| vector(&c.qd, i)),
            qd_dot_rad_s: optional(&cols.qd_dot, i),
            qd_ddot_rad_s2: optional(&cols.qd_ddot, i),
            qdot_rad_s: optional(&cols.qdot, i),
            tau_nm: vector(&cols.tau, i),
            td_nm: zero,
            theta_hat_kg: c.map_or(zero, |c| vector(&c.m_hat, i)),
            cond_w: c.map_or(0.0, |c| c.cond_w.at(i)),
            lambda_min_w: c.map_or(0.0, |c| c.lambda_min_w.at(i)),
            big_r: c.map_or(zero, |c| vector(&c.big_r, i)),
            w_err: c.map_or(zero, |c| vector(&c.w_err, i)),
            r: zero,
            // The twin's rows (joint/<n>/q_twin) are not read back: replay does not use them.
            q_twin_rad: zero,
            flags: flags::RUNNING,
        });
    }

    // Gain and law changes at the first sample they applied to.
    let mut changes = Vec::new();
    for id in GainId::all::<2>() {
        if let Some(rows) = d.temporal.get(&entity(&paths::gain(id))) {
            for (t, v) in rows.t_ns.iter().zip(&rows.scalars) {
                let i = sample_at(times, *t);
                if i < n {
                    changes.push((i, Change::Gain { id, value: *v }));
                }
            }
        }
    }
    if let Some(rows) = d.temporal.get(&entity(paths::SESSION_ALGORITHM)) {
        for (t, v) in rows.t_ns.iter().zip(&rows.scalars) {
            let i = sample_at(times, *t);
            if let (true, Some(a)) = (i < n, Algorithm::ALL.get(*v as usize)) {
                changes.push((i, Change::Algorithm(*a)));
            }
        }
    }
    changes.sort_by_key(|(i, _)| *i);
    let changes = super::without_no_ops(changes, &epochs);

    let theta_true_kg = VecN::<2>::from_fn(|j, _| {
        let last = |s: &Series, col: usize| {
            let w = s.width.max(1);
            let rows = s.scalars.len() / w;
            (col < w && rows > 0).then(|| s.scalars[(rows - 1) * w + col])
        };
        match d.temporal.get(&entity(paths::M_TRUE)) {
            Some(s) => last(s, j),
            None => d
                .temporal
                .get(&entity(&paths::v1::m_true(&links[j])))
                .and_then(|s| last(s, 0)),
        }
        .unwrap_or(session.arm.masses_kg[j])
    });
    read_controller_states(&d, times, &mut epochs, &mut notes);
    if let Some(first) = samples.first()
        && first.t_s > 0.0
        && epochs[0].state_at_first.is_none()
    {
        notes.push(format!(
            "the recording starts {} s into its run: the estimator state before it is unknown",
            crate::numfmt::num(first.t_s)
        ));
    }
    let recorded = Recorded {
        path: path.to_path_buf(),
        format: Format::Rrd,
        samples,
        epochs,
        changes,
        theta_true_kg,
        has_replay_inputs: cols.qdot.is_some() && cols.qd_dot.is_some() && cols.qd_ddot.is_some(),
        scenario_known: true,
        truncated,
        notes,
    };
    Ok(super::from_csv::with_gap_notes(recorded))
}

/// Gives each epoch the controller state saved at its first sample (a recording started
/// mid-epoch saves one); a state that does not read is a note, and replay starts that
/// epoch from the scenario's initial state.
fn read_controller_states(
    d: &Decoded,
    times: &[i64],
    epochs: &mut [Epoch<2>],
    notes: &mut Vec<String>,
) {
    let Some(rows) = d.temporal.get(&entity(paths::SESSION_CONTROLLER_STATE)) else {
        return;
    };
    for (t, text) in rows.t_ns.iter().zip(&rows.texts) {
        let i = sample_at(times, *t);
        let Some(epoch) = epochs.iter_mut().find(|e| e.first == i) else {
            continue;
        };
        match crate::control::state_from_text::<2>(text) {
            Ok(state) => epoch.state_at_first = Some(state),
            Err(why) => notes.push(format!(
                "the controller state saved at t = {} s does not read ({why}): the estimator state before it is unknown",
                crate::numfmt::num(*t as f64 / 1e9)
            )),
        }
    }
}
