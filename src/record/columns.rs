//! Column buffers: samples accumulate here between batches and leave as one
//! `send_columns` chunk per entity, so the recording costs a few calls per batch rather
//! than a call per sample and series. Each per-joint quantity is one entity of N scalars
//! a row (Rerun's multi-series `Scalars`): every entity costs a row id, two times and a
//! chunk header per batch, which made one entity per joint cost 1.5× the file. The moving means of the chattering series
//! (`…/mean`) are computed here too, centred, at a tenth of their window.

use super::paths;
use crate::model::{ArmGeometry, VecN};
use crate::sample::Sample;
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

/// The per-joint (or per-link) quantities, each one entity of N scalars per row.
const SAMPLE_PATHS: [&str; 10] = [
    paths::JOINT_Q,
    paths::JOINT_QDOT,
    paths::JOINT_QD,
    paths::JOINT_QD_DOT,
    paths::JOINT_QD_DDOT,
    paths::JOINT_ERROR,
    paths::JOINT_TAU,
    paths::M_HAT,
    paths::ADAPT_R,
    paths::ADAPT_WTHETA_N,
];

/// The quantities with a moving mean (`<path>/mean`), in the order the means are kept.
pub const MEANED_PATHS: [&str; 5] = [
    paths::JOINT_ERROR,
    paths::JOINT_TAU,
    paths::M_HAT,
    paths::ADAPT_R,
    paths::ADAPT_WTHETA_N,
];

/// Rows of the per-sample series: per quantity (in [`SAMPLE_PATHS`] order), N values per
/// row, row-major.
#[derive(Debug, Default)]
struct SampleRows {
    t_s: Vec<f64>,
    wall_s: Vec<f64>,
    quantities: Vec<Vec<f64>>,
    cond_w: Vec<f64>,
    lambda_min_w: Vec<f64>,
}

/// The sim twin's rows: only the samples a twin ran beside (their own timelines).
#[derive(Debug, Default)]
struct TwinRows {
    t_s: Vec<f64>,
    wall_s: Vec<f64>,
    /// N values per row, row-major.
    q: Vec<f64>,
}

/// Rows logged once per telemetry block.
#[derive(Debug, Default)]
struct BlockRows {
    t_s: Vec<f64>,
    wall_s: Vec<f64>,
    /// p50, p99, max per row, row-major.
    period_us: Vec<f64>,
    overruns: Vec<f64>,
    dropped: Vec<f64>,
}

/// Centred moving means over a window of run time: the samples of the last window are
/// kept, and once it is full the mean is due at its middle sample's time.
#[derive(Debug, Default)]
struct MovingMeans {
    window_s: f64,
    /// Emit a row at most this often (s): the mean changes slowly.
    every_s: f64,
    next_t_s: Option<f64>,
    times: std::collections::VecDeque<(f64, f64)>,
    values: std::collections::VecDeque<Vec<f64>>,
    sums: Vec<f64>,
    /// Rows waiting: times, and per mean series its values.
    t_s: Vec<f64>,
    wall_s: Vec<f64>,
    rows: Vec<Vec<f64>>,
}

impl MovingMeans {
    fn new(window_s: f64, series: usize) -> Self {
        Self {
            window_s,
            every_s: window_s / 10.0,
            sums: vec![0.0; series],
            rows: vec![Vec::new(); series],
            ..Default::default()
        }
    }

    fn restart(&mut self) {
        self.times.clear();
        self.values.clear();
        self.sums.iter_mut().for_each(|s| *s = 0.0);
        self.next_t_s = None;
    }

    fn push(&mut self, t_s: f64, wall_s: f64, values: Vec<f64>) {
        if self.window_s <= 0.0 {
            return;
        }
        if self.times.back().is_some_and(|(last, _)| t_s < *last) {
            // A new epoch: its means start afresh.
            self.restart();
        }
        for (s, v) in self.sums.iter_mut().zip(&values) {
            *s += v;
        }
        self.times.push_back((t_s, wall_s));
        self.values.push_back(values);
        while self
            .times
            .front()
            .is_some_and(|(t0, _)| t_s - t0 > self.window_s + 1e-12)
        {
            self.times.pop_front();
            if let Some(old) = self.values.pop_front() {
                for (s, v) in self.sums.iter_mut().zip(old) {
                    *s -= v;
                }
            }
        }
        let full = self
            .times
            .front()
            .is_some_and(|(t0, _)| t_s - t0 >= self.window_s - 1e-9);
        let (t_mid, wall_mid) = self.times[self.times.len() / 2];
        if full && self.next_t_s.is_none_or(|next| t_mid >= next - 1e-12) {
            let n = self.times.len() as f64;
            self.t_s.push(t_mid);
            self.wall_s.push(wall_mid);
            for (row, s) in self.rows.iter_mut().zip(&self.sums) {
                row.push(s / n);
            }
            self.next_t_s = Some(t_mid + self.every_s);
        }
    }
}

/// Arm poses, decimated to the pose rate.
#[derive(Debug, Default)]
struct PoseRows {
    t_s: Vec<f64>,
    wall_s: Vec<f64>,
    actual: Vec<Vec<[f32; 2]>>,
    desired: Vec<Vec<[f32; 2]>>,
}

/// The samples, block statistics and poses waiting for the next batch.
pub struct ColumnBatch<const N: usize> {
    samples: SampleRows,
    twin: TwinRows,
    blocks: BlockRows,
    poses: PoseRows,
    means: MovingMeans,
    geometry: ArmGeometry<N>,
    pose_period_s: f64,
    next_pose_t_s: Option<f64>,
}

fn timelines(t_s: &[f64], wall_s: &[f64]) -> [TimeColumn; 2] {
    [
        TimeColumn::new_duration_secs(paths::TIMELINE_T, t_s.iter().copied()),
        TimeColumn::new_timestamp_secs_since_epoch(paths::TIMELINE_WALL, wall_s.iter().copied()),
    ]
}

fn send_scalars(
    rec: &RecordingStream,
    path: &str,
    times: &[TimeColumn; 2],
    values: &[f64],
) -> RecordingStreamResult<()> {
    send_wide(rec, path, times, values, 1)
}

/// Sends `values` (`width` per row, row-major) as one chunk of `width` scalars a row.
fn send_wide(
    rec: &RecordingStream,
    path: &str,
    times: &[TimeColumn; 2],
    values: &[f64],
    width: usize,
) -> RecordingStreamResult<()> {
    let rows = values.len() / width.max(1);
    rec.send_columns(
        path,
        times.clone(),
        rerun::Scalars::new(values.iter().copied()).columns(std::iter::repeat_n(width, rows))?,
    )
}

/// The arm as a strip base → joint 2 → … → tip, in Rerun's 2D frame (y down), so the
/// view shows y up as in the model.
fn strip<const N: usize>(geometry: &ArmGeometry<N>, q_rad: &VecN<N>) -> Vec<[f32; 2]> {
    let mut points = Vec::with_capacity(N + 1);
    points.push([0.0, 0.0]);
    for [x, y] in geometry.link_end_points_m(q_rad) {
        points.push([x as f32, -y as f32]);
    }
    points
}

impl<const N: usize> ColumnBatch<N> {
    /// `mean_window_s`: the window of the `…/mean` series (0: none).
    pub fn new(geometry: ArmGeometry<N>, pose_rate_hz: f64, mean_window_s: f64) -> Self {
        let means = MovingMeans::new(mean_window_s, MEANED_PATHS.len() * N);
        Self {
            means,
            samples: SampleRows {
                quantities: vec![Vec::new(); SAMPLE_PATHS.len()],
                ..Default::default()
            },
            twin: TwinRows::default(),
            blocks: BlockRows::default(),
            poses: PoseRows::default(),
            geometry,
            pose_period_s: 1.0 / pose_rate_hz.max(1e-3),
            next_pose_t_s: None,
        }
    }

    /// Rows of per-sample data waiting.
    pub fn pending_samples(&self) -> usize {
        self.samples.t_s.len()
    }

    /// Whether anything at all waits to be sent.
    pub fn is_empty(&self) -> bool {
        self.samples.t_s.is_empty()
            && self.twin.t_s.is_empty()
            && self.blocks.t_s.is_empty()
            && self.poses.t_s.is_empty()
            && self.means.t_s.is_empty()
    }

    /// Adds one sample at recording time `t_s`.
    pub fn push_sample(&mut self, t_s: f64, wall_s: f64, s: &Sample<N>) {
        let rows = &mut self.samples;
        rows.t_s.push(t_s);
        rows.wall_s.push(wall_s);
        let error = s.error_rad();
        let values: [&VecN<N>; 10] = [
            &s.q_rad,
            &s.qdot_rad_s,
            &s.qd_rad,
            &s.qd_dot_rad_s,
            &s.qd_ddot_rad_s2,
            &error,
            &s.tau_nm,
            &s.theta_hat_kg,
            &s.big_r,
            &s.w_err,
        ];
        for (column, v) in rows.quantities.iter_mut().zip(values) {
            column.extend(v.iter());
        }
        rows.cond_w.push(s.cond_w);
        rows.lambda_min_w.push(s.lambda_min_w);
        if s.flags & crate::sample::flags::TWIN != 0 {
            let twin = &mut self.twin;
            twin.t_s.push(t_s);
            twin.wall_s.push(wall_s);
            twin.q.extend(s.q_twin_rad.iter());
        }
        if self.means.window_s > 0.0 {
            let mut meaned = Vec::with_capacity(5 * N);
            meaned.extend(error.iter());
            meaned.extend(s.tau_nm.iter());
            meaned.extend(s.theta_hat_kg.iter());
            meaned.extend(s.big_r.iter());
            meaned.extend(s.w_err.iter());
            self.means.push(t_s, wall_s, meaned);
        }
        // Poses at the pose rate; a time going back (a new epoch) restarts the grid.
        let due = match self.next_pose_t_s {
            None => true,
            Some(next) => t_s >= next - 1e-12 || t_s + self.pose_period_s < next,
        };
        if due {
            self.poses.t_s.push(t_s);
            self.poses.wall_s.push(wall_s);
            self.poses.actual.push(strip(&self.geometry, &s.q_rad));
            self.poses.desired.push(strip(&self.geometry, &s.qd_rad));
            self.next_pose_t_s = Some(t_s + self.pose_period_s);
        }
    }

    /// Adds one block's loop statistics at the time of its last sample.
    pub fn push_block(
        &mut self,
        t_s: f64,
        wall_s: f64,
        stats: &crate::backend::LoopStats,
        dropped_samples_total: u64,
    ) {
        let rows = &mut self.blocks;
        rows.t_s.push(t_s);
        rows.wall_s.push(wall_s);
        rows.period_us.extend([
            stats.period_p50_us,
            stats.period_p99_us,
            stats.period_max_us,
        ]);
        rows.overruns.push(stats.overruns_total as f64);
        rows.dropped.push(dropped_samples_total as f64);
    }

    /// Sends everything waiting, one chunk per entity, and empties the buffers. Returns the
    /// number of per-sample rows sent. `theta_true_kg` goes out once per batch, at the
    /// batch's first and last times.
    pub fn send(
        &mut self,
        rec: &RecordingStream,
        theta_true_kg: &[f64],
    ) -> RecordingStreamResult<usize> {
        let sent = self.samples.t_s.len();
        if sent > 0 {
            self.send_samples(rec, theta_true_kg)?;
        }
        if !self.twin.t_s.is_empty() {
            self.send_twin(rec)?;
        }
        if !self.blocks.t_s.is_empty() {
            self.send_blocks(rec)?;
        }
        if !self.poses.t_s.is_empty() {
            self.send_poses(rec)?;
        }
        if !self.means.t_s.is_empty() {
            self.send_means(rec)?;
        }
        Ok(sent)
    }

    fn send_samples(
        &mut self,
        rec: &RecordingStream,
        theta_true_kg: &[f64],
    ) -> RecordingStreamResult<()> {
        let rows = &mut self.samples;
        let times = timelines(&rows.t_s, &rows.wall_s);
        for (path, values) in SAMPLE_PATHS.iter().zip(rows.quantities.iter_mut()) {
            send_wide(rec, path, &times, values, N)?;
            values.clear();
        }
        send_scalars(rec, paths::COND_W, &times, &rows.cond_w)?;
        send_scalars(rec, paths::LAMBDA_MIN_W, &times, &rows.lambda_min_w)?;
        // The true masses: two rows per batch draw a continuous line at block cost.
        let n = rows.t_s.len();
        let ends = [0, n - 1];
        let end_t: Vec<f64> = ends.iter().map(|&i| rows.t_s[i]).collect();
        let end_wall: Vec<f64> = ends.iter().map(|&i| rows.wall_s[i]).collect();
        let end_times = timelines(&end_t, &end_wall);
        let width = theta_true_kg.len();
        if width > 0 {
            let twice: Vec<f64> = [theta_true_kg, theta_true_kg].concat();
            send_wide(rec, paths::M_TRUE, &end_times, &twice, width)?;
        }
        rows.t_s.clear();
        rows.wall_s.clear();
        rows.cond_w.clear();
        rows.lambda_min_w.clear();
        Ok(())
    }

    fn send_twin(&mut self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        let rows = &mut self.twin;
        let times = timelines(&rows.t_s, &rows.wall_s);
        send_wide(rec, paths::JOINT_Q_TWIN, &times, &rows.q, N)?;
        rows.q.clear();
        rows.t_s.clear();
        rows.wall_s.clear();
        Ok(())
    }

    fn send_means(&mut self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        let m = &mut self.means;
        let times = timelines(&m.t_s, &m.wall_s);
        let n = m.t_s.len();
        for (g, path) in MEANED_PATHS.iter().enumerate() {
            let group = &m.rows[g * N..(g + 1) * N];
            let mut values = Vec::with_capacity(n * N);
            for row in 0..n {
                values.extend(group.iter().map(|column| column[row]));
            }
            send_wide(rec, &paths::mean_of(path), &times, &values, N)?;
        }
        m.rows.iter_mut().for_each(Vec::clear);
        m.t_s.clear();
        m.wall_s.clear();
        Ok(())
    }

    fn send_blocks(&mut self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        let rows = &mut self.blocks;
        let times = timelines(&rows.t_s, &rows.wall_s);
        rec.send_columns(
            paths::LOOP_PERIOD_US,
            times.clone(),
            rerun::Scalars::new(rows.period_us.iter().copied())
                .columns(std::iter::repeat_n(3usize, rows.t_s.len()))?,
        )?;
        send_scalars(rec, paths::LOOP_OVERRUNS, &times, &rows.overruns)?;
        send_scalars(rec, paths::LOOP_RECORDER_DROPPED, &times, &rows.dropped)?;
        *rows = BlockRows::default();
        Ok(())
    }

    fn send_poses(&mut self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        let rows = &mut self.poses;
        let times = timelines(&rows.t_s, &rows.wall_s);
        let n = rows.t_s.len();
        for (path, strips) in [
            (paths::ARM_ACTUAL, &mut rows.actual),
            (paths::ARM_DESIRED, &mut rows.desired),
        ] {
            let strips = std::mem::take(strips);
            rec.send_columns(
                path,
                times.clone(),
                rerun::LineStrips2D::update_fields()
                    .with_strips(strips)
                    .columns(std::iter::repeat_n(1usize, n))?,
            )?;
        }
        rows.t_s.clear();
        rows.wall_s.clear();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::MovingMeans;

    #[test]
    fn the_moving_mean_is_centred_and_starts_afresh_each_epoch() {
        let mut m = MovingMeans::new(0.1, 1);
        // A square wave of ±1 around 3 at 1 kHz, then a new epoch around -2.
        for k in 0..1000u64 {
            let v = 3.0 + if k % 2 == 0 { 1.0 } else { -1.0 };
            m.push(k as f64 * 1e-3, 0.0, vec![v]);
        }
        assert!(!m.t_s.is_empty());
        assert!(
            (m.t_s[0] - 0.05).abs() < 1e-9,
            "the first mean sits mid-window: {}",
            m.t_s[0]
        );
        assert!(
            m.rows[0].iter().all(|v| (v - 3.0).abs() < 0.02),
            "{:?}",
            &m.rows[0][..5]
        );
        // At most one row per tenth of the window.
        assert!(m.t_s.windows(2).all(|w| w[1] - w[0] >= 0.01 - 1e-9));
        let before = m.t_s.len();
        for k in 0..200u64 {
            m.push(k as f64 * 1e-3, 0.0, vec![-2.0]);
        }
        let new = &m.rows[0][before..];
        assert!(
            !new.is_empty() && new.iter().all(|v| (v + 2.0).abs() < 1e-12),
            "{new:?}"
        );
    }
}
