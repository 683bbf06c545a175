//! The z → style map of a trained checkpoint (`tacstyle sweep`, `sweep.json`): closed-loop
//! rollouts on an even z grid over [z_min, z_max], how linear and monotone the achieved style is
//! along it, and the label-free calibration of the style axis measured from the same rollouts.
//!
//! The calibration uses neither style labels nor the task's style measure (a real robot may have
//! neither): the distance between the rollouts of neighbouring grid points — the time-aligned
//! mean distance L_prop uses, on the checkpoint's normalised states, plus the RMS distance of the
//! normalised tactile readings — accumulated along z gives each grid point a position along the
//! axis; equal steps of that position are equal steps of behaviour as the policy's own inputs see
//! it. The style measure is only used to report how well that worked.

use serde::{Deserialize, Serialize};

use crate::{rollout, EvalError, Frame};

/// A local slope below this fraction of the end-to-end (linear) slope counts as "the style does
/// not change there" (`flat_fraction`).
pub const FLAT_SLOPE: f64 = 0.2;

/// Weight of the tactile distance against the state distance in the calibration. 0: the
/// calibration uses the state distance L_prop uses. Measured on wipe models (README, "Calibration"):
/// with the tactile distance at weight 1 the calibrated steps were less even than the linear grid's
/// (contact forces change most at the firm end, so it crowded the positions there); the states
/// alone made them 2–4× more even. The tactile distance is still recorded per point.
pub const TACTILE_WEIGHT: f64 = 0.0;

/// One grid point.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepPoint {
    pub z: f64,
    /// Position along the axis of this z: linear (z − z_min)/(z_max − z_min) on the grid; on the
    /// calibrated grid, the position the calibration was asked for.
    pub position: f64,
    /// The task's style measure (`None`: undefined, e.g. a wipe that never reached the sweep).
    pub achieved_style: Option<f64>,
    /// The task's tactile summary (N).
    pub tactile_summary: f64,
    pub max_tactile_normal: f64,
    /// Trajectory distance to the previous grid point (normalised states; 0 for the first).
    pub state_distance: f64,
    /// RMS distance of the normalised tactile readings to the previous grid point.
    pub tactile_distance: f64,
    /// A latent over several named styles: every axis's style at this point, in the latent's
    /// order (the swept one is `achieved_style`; the others show how independent they are).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axis_styles: Vec<Option<f64>>,
    /// Several rollouts per point (`Sweep::rollouts` > 1): each rollout's style measure, in the
    /// order of their start seeds; `achieved_style` is their mean. Empty for one rollout.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub styles: Vec<Option<f64>>,
}

impl SweepPoint {
    /// Standard error of `achieved_style` over this point's rollouts (`None` below two measured).
    pub fn style_se(&self) -> Option<f64> {
        let v: Vec<f64> = self.styles.iter().flatten().copied().collect();
        (v.len() >= 2).then(|| crate::mean_se(&v).se)
    }
}

/// How the achieved style follows the position along a grid.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MapShape {
    /// Every step moves the style the same way as the whole grid does (strictly).
    pub monotone: bool,
    /// R² of a least-squares line of style against position.
    pub r2: Option<f64>,
    /// Smallest and largest local slope relative to the end-to-end slope (1 = linear).
    pub slope_min_rel: Option<f64>,
    pub slope_max_rel: Option<f64>,
    /// Part of the axis over which the local slope is below `FLAT_SLOPE` of the end-to-end one.
    pub flat_fraction: Option<f64>,
    /// Largest and RMS distance of the achieved styles from the straight line between the two
    /// ends, as a fraction of the style span between the ends.
    pub linearity_error_max: Option<f64>,
    pub linearity_error_rms: Option<f64>,
    /// Achieved style at the two ends of the grid.
    pub style_first: Option<f64>,
    pub style_last: Option<f64>,
    /// The largest step between neighbouring points against the direction of the whole grid, as
    /// a fraction of the style span between the ends (0 for a monotone map).
    #[serde(default)]
    pub largest_reversal: Option<f64>,
}

/// `sweep.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sweep {
    pub task: base::Task,
    pub style_unit: String,
    pub seed: u64,
    /// Rollouts per grid point and the start noise (± m) they were made with: one rollout from
    /// the task's start pose, or the mean over several starts (seeds derived from `seed`).
    #[serde(default = "one")]
    pub rollouts: usize,
    #[serde(default)]
    pub start_noise: f64,
    /// A latent over several named styles: the axis swept (its z dimension runs over the grid,
    /// every other one stays at the middle of its range); its range is `z_min`..`z_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<String>,
    pub z_min: f64,
    pub z_max: f64,
    /// The even z grid.
    pub points: Vec<SweepPoint>,
    pub shape: MapShape,
    /// The calibration measured from `points`.
    pub calibration: model::AxisCalibration,
    /// Rollouts at the calibrated z of an even position grid, and their shape (absent when not
    /// asked for).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibrated_points: Option<Vec<SweepPoint>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibrated_shape: Option<MapShape>,
}

fn one() -> usize {
    1
}

/// What to sweep.
#[derive(Clone, Copy, Debug)]
pub struct SweepOptions {
    /// Grid points (≥ 3).
    pub points: usize,
    /// Environment seed of the first rollout at each point; the others' seeds derive from it.
    pub seed: u64,
    /// Rollouts per point (≥ 1). With more than one, the environment must have start noise
    /// (otherwise every rollout is the same episode and one is made).
    pub rollouts: usize,
    /// The start noise (± m) the environment was built with (`env_for(task, start_noise)`); it
    /// is reported.
    pub start_noise: f64,
    /// Also roll out the calibrated grid.
    pub check_calibration: bool,
    /// A latent over several named styles: the index of the axis to sweep (default the first).
    pub axis: Option<usize>,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self { points: 11, seed: 0, rollouts: 1, start_noise: 0.0, check_calibration: true, axis: None }
    }
}

/// The shape of the style along `positions` (strictly increasing).
pub fn map_shape(positions: &[f64], styles: &[Option<f64>]) -> MapShape {
    let first = styles.first().copied().flatten();
    let last = styles.last().copied().flatten();
    let measured: Option<Vec<f64>> = styles.iter().copied().collect();
    let Some(s) = measured.filter(|s| s.len() >= 2 && s.len() == positions.len()) else {
        return MapShape {
            monotone: false,
            r2: None,
            slope_min_rel: None,
            slope_max_rel: None,
            flat_fraction: None,
            linearity_error_max: None,
            linearity_error_rms: None,
            style_first: first,
            style_last: last,
            largest_reversal: None,
        };
    };
    let p = positions;
    let n = s.len();
    let span = s[n - 1] - s[0];
    let width = p[n - 1] - p[0];
    let sign = span.signum();
    let monotone = span != 0.0 && s.windows(2).all(|w| (w[1] - w[0]) * sign > 0.0);
    let reversal = s.windows(2).map(|w| -(w[1] - w[0]) * sign).fold(0.0, f64::max);
    let mp = p.iter().sum::<f64>() / n as f64;
    let ms = s.iter().sum::<f64>() / n as f64;
    let sxy: f64 = p.iter().zip(&s).map(|(x, y)| (x - mp) * (y - ms)).sum();
    let sxx: f64 = p.iter().map(|x| (x - mp).powi(2)).sum();
    let syy: f64 = s.iter().map(|y| (y - ms).powi(2)).sum();
    let r2 = (sxx > 0.0 && syy > 0.0).then(|| sxy * sxy / (sxx * syy));
    let linear = span / width;
    let rel: Vec<f64> = (0..n - 1).map(|k| (s[k + 1] - s[k]) / (p[k + 1] - p[k]) / linear).collect();
    let ok = span != 0.0 && width > 0.0;
    let flat: f64 =
        (0..n - 1).filter(|&k| rel[k].abs() < FLAT_SLOPE).map(|k| p[k + 1] - p[k]).sum::<f64>() / width + 0.0;
    let dev: Vec<f64> = (0..n).map(|k| ((s[k] - (s[0] + span * (p[k] - p[0]) / width)) / span).abs()).collect();
    MapShape {
        monotone,
        r2,
        slope_min_rel: ok.then(|| rel.iter().copied().fold(f64::INFINITY, f64::min)),
        slope_max_rel: ok.then(|| rel.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
        flat_fraction: ok.then_some(flat),
        linearity_error_max: ok.then(|| dev.iter().copied().fold(0.0, f64::max)),
        linearity_error_rms: ok.then(|| (dev.iter().map(|d| d * d).sum::<f64>() / n as f64).sqrt()),
        style_first: first,
        style_last: last,
        largest_reversal: (span != 0.0).then(|| reversal / span.abs()),
    }
}

/// A rollout's normalised (state, tactile) per frame.
type Trajectory = Vec<(Vec<f32>, Vec<f32>)>;

/// Normalised per-frame state and tactile of a rollout.
fn normalised(meta: &model::CheckpointMeta, frames: &[Frame]) -> Trajectory {
    let n = &meta.normalization;
    frames.iter().map(|f| (n.state_f64(&f.state), n.tactile_f64(&f.tactile))).collect()
}

/// Time-aligned distances between two rollouts of the same length: mean over frames of the
/// Euclidean state distance, and of the RMS tactile distance.
fn distances(a: &[(Vec<f32>, Vec<f32>)], b: &[(Vec<f32>, Vec<f32>)]) -> (f64, f64) {
    let t = a.len().min(b.len()).max(1) as f64;
    let mut ds = 0.0;
    let mut dt = 0.0;
    for ((sa, ta), (sb, tb)) in a.iter().zip(b) {
        ds += sa.iter().zip(sb).map(|(x, y)| ((x - y) as f64).powi(2)).sum::<f64>().sqrt();
        let k = ta.len().max(1) as f64;
        dt += (ta.iter().zip(tb).map(|(x, y)| ((x - y) as f64).powi(2)).sum::<f64>() / k).sqrt();
    }
    (ds / t, dt / t)
}

/// Which z a sweep moves: the whole (one-style) z, or one dimension of a latent over several
/// named styles with the others held.
struct Line<'a> {
    /// The z every point starts from, and the dimension the grid replaces.
    base: Vec<f64>,
    dim: usize,
    /// The named axes (empty for one style) and the index of the swept one.
    names: &'a [String],
}

impl Line<'_> {
    fn z(&self, value: f64) -> Vec<f64> {
        let mut z = self.base.clone();
        z[self.dim] = value;
        z
    }
}

/// The element-wise mean of rollouts' normalised trajectories (all of the same length: the
/// checkpoint's rollout horizon).
fn mean_trajectory(trajs: &[Trajectory]) -> Trajectory {
    let Some(first) = trajs.first() else { return Vec::new() };
    if trajs.len() == 1 {
        return first.clone();
    }
    let n = trajs.len() as f32;
    let len = trajs.iter().map(Vec::len).min().unwrap_or(0);
    (0..len)
        .map(|t| {
            let (s0, t0) = &first[t];
            let mut s = vec![0.0f32; s0.len()];
            let mut k = vec![0.0f32; t0.len()];
            for tr in trajs {
                s.iter_mut().zip(&tr[t].0).for_each(|(a, b)| *a += b / n);
                k.iter_mut().zip(&tr[t].1).for_each(|(a, b)| *a += b / n);
            }
            (s, k)
        })
        .collect()
}

fn mean_of(v: &[Option<f64>]) -> Option<f64> {
    let m: Vec<f64> = v.iter().flatten().copied().collect();
    (!m.is_empty()).then(|| m.iter().sum::<f64>() / m.len() as f64)
}

/// The rollouts of one grid point: their mean style, tactile and (for the distances) their mean
/// normalised trajectory.
#[allow(clippy::too_many_arguments)]
fn roll(
    runner: &mut model::PolicyRunner,
    env: &mut dyn sim::Env,
    line: &Line<'_>,
    z: f64,
    position: f64,
    opts: &SweepOptions,
    previous: Option<&[(Vec<f32>, Vec<f32>)]>,
) -> Result<(SweepPoint, Trajectory), EvalError> {
    // Without start noise every rollout is the same episode (the policy is deterministic).
    let runs = if env.reset_depends_on_seed() { opts.rollouts.max(1) } else { 1 };
    let mut trajs = Vec::with_capacity(runs);
    let mut styles = Vec::with_capacity(runs);
    let mut axis: Vec<Vec<Option<f64>>> = vec![Vec::with_capacity(runs); line.names.len()];
    let (mut tactile, mut max_normal) = (0.0, 0.0);
    for k in 0..runs {
        let seed = if k == 0 { opts.seed } else { base::derive_seed(opts.seed, k as u64) };
        let r = rollout(runner, env, &line.z(z), seed, true)?;
        trajs.push(normalised(&runner.meta, &r.frames));
        for (a, n) in axis.iter_mut().zip(line.names) {
            a.push(env.episode_axis_style(n));
        }
        styles.push(if line.names.is_empty() { r.achieved_style } else { axis[line.dim][k] });
        tactile += r.tactile_summary / runs as f64;
        max_normal += r.max_tactile_normal / runs as f64;
    }
    let traj = mean_trajectory(&trajs);
    let (state_distance, tactile_distance) = previous.map_or((0.0, 0.0), |p| distances(p, &traj));
    Ok((
        SweepPoint {
            z,
            position,
            achieved_style: mean_of(&styles),
            tactile_summary: tactile,
            max_tactile_normal: max_normal,
            state_distance,
            tactile_distance,
            axis_styles: axis.iter().map(|a| mean_of(a)).collect(),
            styles: if runs > 1 { styles } else { Vec::new() },
        },
        traj,
    ))
}

/// The calibration from a grid's neighbour distances: cumulative distance, rescaled to [0, 1].
/// A step of zero distance (the policy ignores z there) still advances by a sliver, so the map
/// stays strictly increasing; a grid whose rollouts never differ gives the linear map.
pub fn calibration_from(points: &[SweepPoint], points_desc: &str) -> model::AxisCalibration {
    let steps: Vec<f64> =
        points.iter().skip(1).map(|p| p.state_distance + TACTILE_WEIGHT * p.tactile_distance).collect();
    let total: f64 = steps.iter().sum();
    let linear = !(total.is_finite() && total > 0.0);
    let floor = if linear { 1.0 } else { 1e-3 * total / steps.len().max(1) as f64 };
    let mut position = vec![0.0];
    for (k, d) in steps.iter().enumerate() {
        let d = if linear || !d.is_finite() { floor } else { d.max(floor) };
        position.push(position[k] + d);
    }
    let end = position.last().copied().unwrap_or(1.0);
    model::AxisCalibration {
        method: if TACTILE_WEIGHT == 0.0 {
            format!("cumulative time-aligned distance of the normalised states along {points_desc}")
        } else {
            format!(
                "cumulative trajectory distance (normalised states + {TACTILE_WEIGHT} × normalised tactile) along {points_desc}"
            )
        },
        z: points.iter().map(|p| p.z).collect(),
        position: position.iter().map(|p| p / end).collect(),
    }
}

/// The demonstrated style groups of `latents` as they lie on the z axis: each group's mean z and
/// the z span of its demonstrations, in increasing z. `None` unless there are at least three
/// groups of at least two demonstrations each whose spans do not overlap (the encoder separated
/// them): only then do the groups say where along z the styles are.
fn separated_groups(latents: &model::Latents, axis: Option<usize>) -> Option<Vec<f64>> {
    let mut groups: Vec<(f64, f64, f64)> = Vec::new();
    let (styles, dim) = match axis {
        Some(a) => (&latents.axes.get(a)?.styles, a),
        None => (&latents.styles, 0),
    };
    for s in styles {
        let z: Vec<f64> = latents
            .demos
            .iter()
            .filter(|d| match axis {
                Some(a) => d.axes.get(a).is_some_and(|v| v.to_bits() == s.style_value.to_bits()),
                None => d.style_label == s.style_label && d.style_value.to_bits() == s.style_value.to_bits(),
            })
            .filter_map(|d| d.z.get(dim).copied())
            .collect();
        let mean = *s.mean_z.get(dim)?;
        if z.len() < 2 || !mean.is_finite() {
            return None;
        }
        let lo = z.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        groups.push((mean, lo, hi));
    }
    if groups.len() < 3 {
        return None;
    }
    groups.sort_by(|a, b| a.0.total_cmp(&b.0));
    groups.windows(2).all(|w| w[0].2 < w[1].1).then(|| groups.iter().map(|g| g.0).collect())
}

/// Puts the demonstrated style groups of `latents` at even positions of the axis: the groups'
/// mean z become knots at 0, 1/(K−1), …, 1 (the axis now ends at the two extreme styles'
/// typical z, not at the most extreme single demonstration), and between two neighbouring groups
/// `distance` (the sweep's trajectory-distance calibration) decides how the position advances.
/// This uses which demonstrations share a style — not the styles' values, labels or the style
/// measure — and assumes the demonstrated styles are evenly spaced, as a person recording
/// "several styles" of one task spaces them. Without separated groups (see `separated_groups`)
/// `distance` is returned unchanged.
pub fn with_style_knots(distance: model::AxisCalibration, latents: &model::Latents) -> model::AxisCalibration {
    with_style_knots_on(distance, latents, None)
}

/// [`with_style_knots`] on one named axis of a latent over several styles (`None`: the
/// one-style latent), its groups being the demonstrations that share a value on that axis.
pub fn with_style_knots_on(
    distance: model::AxisCalibration,
    latents: &model::Latents,
    axis: Option<usize>,
) -> model::AxisCalibration {
    let Some(means) = separated_groups(latents, axis) else { return distance };
    let Ok(c) = reason::Calibration::new(distance.z.clone(), distance.position.clone()) else { return distance };
    let (first, last) = (means[0], means[means.len() - 1]);
    if !(first >= c.z_min() && last <= c.z_max()) {
        return distance;
    }
    let q: Vec<f64> = means.iter().map(|&m| c.position_of(m)).collect();
    let step = 1.0 / (means.len() - 1) as f64;
    let mut z = means.clone();
    let mut position: Vec<f64> = (0..means.len()).map(|k| k as f64 * step).collect();
    for (&zk, &pk) in distance.z.iter().zip(&distance.position) {
        // A knot of the distance calibration strictly between two groups keeps its share of
        // that stretch's trajectory distance.
        let Some(k) = (0..means.len() - 1).find(|&k| zk > means[k] && zk < means[k + 1]) else { continue };
        if q[k + 1] > q[k] {
            z.push(zk);
            position.push((k as f64 + (pk - q[k]) / (q[k + 1] - q[k])) * step);
        }
    }
    let mut knots: Vec<(f64, f64)> = z.into_iter().zip(position).collect();
    knots.sort_by(|a, b| a.0.total_cmp(&b.0));
    knots.dedup_by(|a, b| a.0 == b.0);
    let (z, position): (Vec<f64>, Vec<f64>) = knots.into_iter().unzip();
    if reason::Calibration::new(z.clone(), position.clone()).is_err() {
        return distance;
    }
    model::AxisCalibration {
        method: format!(
            "the {} demonstrated style groups' mean z at even positions, and between them {}",
            means.len(),
            distance.method
        ),
        z,
        position,
    }
}

/// Sweeps `runner`'s checkpoint (a z-conditioned one).
pub fn sweep(
    runner: &mut model::PolicyRunner,
    env: &mut dyn sim::Env,
    opts: &SweepOptions,
) -> Result<Sweep, EvalError> {
    if opts.rollouts == 0 {
        return Err(EvalError::Unsupported("a sweep needs at least one rollout per point".into()));
    }
    if opts.points < 3 {
        return Err(EvalError::Unsupported(format!("a sweep needs at least 3 points, got {}", opts.points)));
    }
    if runner.meta.config.text.is_some() {
        return Err(EvalError::Unsupported(format!(
            "{} is a text-conditioned baseline: it has no style latent to sweep",
            runner.meta.dir.display()
        )));
    }
    let latents = runner.meta.latents.clone();
    let names: Vec<String> = latents.axes.iter().map(|a| a.name.clone()).collect();
    let (axis, line, z_min, z_max) = if names.is_empty() {
        if opts.axis.is_some_and(|a| a > 0) {
            return Err(EvalError::Unsupported("the checkpoint's latent has one style axis".into()));
        }
        (None, Line { base: vec![0.0], dim: 0, names: &names }, latents.z_min, latents.z_max)
    } else {
        let a = opts.axis.unwrap_or(0);
        let Some(ax) = latents.axes.get(a) else {
            return Err(EvalError::Unsupported(format!("the latent has {} style axes, not {}", names.len(), a + 1)));
        };
        let base = latents.axes.iter().map(|x| 0.5 * (x.z_min + x.z_max)).collect();
        (Some(a), Line { base, dim: a, names: &names }, ax.z_min, ax.z_max)
    };
    if z_max.partial_cmp(&z_min) != Some(std::cmp::Ordering::Greater) {
        return Err(EvalError::Unsupported(format!("the latent range [{z_min}, {z_max}] is empty")));
    }
    let n = opts.points;
    let mut points = Vec::with_capacity(n);
    let mut prev: Option<Trajectory> = None;
    for k in 0..n {
        let position = k as f64 / (n - 1) as f64;
        // The ends exactly, in between the even grid.
        let z = if k == n - 1 { z_max } else { z_min + position * (z_max - z_min) };
        let (p, traj) = roll(runner, env, &line, z, position, opts, prev.as_deref())?;
        points.push(p);
        prev = Some(traj);
    }
    let positions: Vec<f64> = points.iter().map(|p| p.position).collect();
    let shape = map_shape(&positions, &points.iter().map(|p| p.achieved_style).collect::<Vec<_>>());
    let calibration =
        with_style_knots_on(calibration_from(&points, &format!("an even {n}-point z grid")), &latents, axis);
    let (calibrated_points, calibrated_shape) = if opts.check_calibration {
        let c = reason::Calibration::new(calibration.z.clone(), calibration.position.clone())
            .map_err(|e| EvalError::Invalid(e.to_string()))?;
        let mut cal = Vec::with_capacity(n);
        let mut prev: Option<Trajectory> = None;
        for &position in &positions {
            let (p, traj) = roll(runner, env, &line, c.z_at(position), position, opts, prev.as_deref())?;
            prev = Some(traj);
            cal.push(p);
        }
        let shape = map_shape(&positions, &cal.iter().map(|p| p.achieved_style).collect::<Vec<_>>());
        (Some(cal), Some(shape))
    } else {
        (None, None)
    };
    Ok(Sweep {
        task: crate::scene_task(runner.meta.config.task)?,
        // An axis's sweep is measured in that axis's unit.
        style_unit: match axis {
            Some(a) => latents.axes[a].unit.clone(),
            None => runner.meta.config.style_unit.clone(),
        },
        seed: opts.seed,
        rollouts: if env.reset_depends_on_seed() { opts.rollouts } else { 1 },
        start_noise: opts.start_noise,
        axis: axis.map(|a| names[a].clone()),
        z_min,
        z_max,
        points,
        shape,
        calibration,
        calibrated_points,
        calibrated_shape,
    })
}

/// A compact text table of a sweep.
pub fn format_sweep(s: &Sweep) -> String {
    let mut out = String::new();
    let unit = &s.style_unit;
    if s.rollouts > 1 {
        out.push_str(&format!(
            "{} rollouts per point from starts ± {:.1} mm (style: their mean ± standard error)\n",
            s.rollouts,
            1000.0 * s.start_noise
        ));
    }
    out.push_str(&format!(
        "{:>9} {:>8} {:>12} {:>8} {:>10} {:>10} {:>9}\n",
        "z",
        "position",
        format!("style {unit}"),
        "± SE",
        "tactile N",
        "traj dist",
        "calib pos"
    ));
    // The calibration's knots are not the grid's z once the style groups are knots: each
    // point's calibrated position is read off the map.
    let cal = reason::Calibration::new(s.calibration.z.clone(), s.calibration.position.clone()).ok();
    for p in &s.points {
        let style = p.achieved_style.map_or("-".to_string(), |v| format!("{v:.4}"));
        let se = p.style_se().map_or("-".to_string(), |v| format!("{v:.4}"));
        let c = cal.as_ref().map_or("-".to_string(), |c| format!("{:.3}", c.position_of(p.z)));
        out.push_str(&format!(
            "{:>9.4} {:>8.3} {:>12} {:>8} {:>10.3} {:>10.4} {:>9}\n",
            p.z,
            p.position,
            style,
            se,
            p.tactile_summary,
            p.state_distance + TACTILE_WEIGHT * p.tactile_distance,
            c
        ));
    }
    out.push_str(&format!("linear z grid: {}\n", describe_shape(&s.shape)));
    if let (Some(points), Some(shape)) = (&s.calibrated_points, &s.calibrated_shape) {
        let styles: Vec<String> =
            points.iter().map(|p| p.achieved_style.map_or("-".to_string(), |v| format!("{v:.4}"))).collect();
        out.push_str(&format!("calibrated grid (even positions): {}\n", styles.join(" ")));
        out.push_str(&format!("calibrated grid: {}\n", describe_shape(shape)));
    }
    out
}

/// One line on a map's shape.
pub fn describe_shape(m: &MapShape) -> String {
    let f = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |v| format!("{v:.d$}"));
    format!(
        "monotone {}, R² {}, local slope {}–{}× linear, flat over {} of the axis, largest distance from the line {} of the span",
        match (m.monotone, m.largest_reversal) {
            (true, _) => "yes".to_string(),
            (false, Some(r)) if r > 0.0 => format!("NO (a step back of {:.1} % of the span)", 100.0 * r),
            (false, _) => "NO".to_string(),
        },
        f(m.r2, 3),
        f(m.slope_min_rel, 2),
        f(m.slope_max_rel, 2),
        m.flat_fraction.map_or("-".to_string(), |v| format!("{:.0} %", v * 100.0)),
        m.linearity_error_max.map_or("-".to_string(), |v| format!("{:.0} %", v * 100.0)),
    )
}

/// Stores `sweep` in the checkpoint folder `dir`: `sweep.json`, and its calibration in
/// `latents.json` (both written atomically; `latents.json` last, so a checkpoint never has a
/// calibration without the sweep it came from).
pub fn save(dir: &std::path::Path, sweep: &Sweep) -> Result<(), EvalError> {
    use model::{read_json, write_json, LATENTS_FILE, SWEEP_FILE};
    let mut latents: model::Latents = read_json(&dir.join(LATENTS_FILE))?;
    if let Some(name) = &sweep.axis {
        // One axis of a latent over several named styles: `sweep-<axis>.json`, and that axis's
        // calibration.
        let Some(a) = latents.axes.iter_mut().find(|a| &a.name == name) else {
            return Err(EvalError::Unsupported(format!("{}: latents.json has no style axis {name}", dir.display())));
        };
        if a.z_min != sweep.z_min || a.z_max != sweep.z_max {
            return Err(EvalError::Unsupported(format!(
                "{}: the sweep of {name} spans [{}, {}], latents.json [{}, {}]",
                dir.display(),
                sweep.z_min,
                sweep.z_max,
                a.z_min,
                a.z_max
            )));
        }
        a.calibration = Some(sweep.calibration.clone());
        write_json(&dir.join(axis_sweep_file(name)), sweep)?;
        write_json(&dir.join(LATENTS_FILE), &latents)?;
        return Ok(());
    }
    if latents.z_min != sweep.z_min || latents.z_max != sweep.z_max {
        return Err(EvalError::Unsupported(format!(
            "{}: the sweep spans [{}, {}], latents.json [{}, {}]",
            dir.display(),
            sweep.z_min,
            sweep.z_max,
            latents.z_min,
            latents.z_max
        )));
    }
    write_json(&dir.join(SWEEP_FILE), sweep)?;
    latents.calibration = Some(sweep.calibration.clone());
    write_json(&dir.join(LATENTS_FILE), &latents)?;
    Ok(())
}

/// The checkpoint's `sweep.json`, if it has one.
pub fn load(dir: &std::path::Path) -> Result<Option<Sweep>, EvalError> {
    load_file(&dir.join(model::SWEEP_FILE))
}

/// The file of the sweep along one named axis of a latent over several styles.
pub fn axis_sweep_file(axis: &str) -> String {
    format!("sweep-{axis}.json")
}

/// The checkpoint's sweep along the named axis `axis`, if it has one.
pub fn load_axis(dir: &std::path::Path, axis: &str) -> Result<Option<Sweep>, EvalError> {
    load_file(&dir.join(axis_sweep_file(axis)))
}

fn load_file(p: &std::path::Path) -> Result<Option<Sweep>, EvalError> {
    if !p.is_file() {
        return Ok(None);
    }
    Ok(Some(model::read_json(p)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(d: &[f64]) -> Vec<SweepPoint> {
        d.iter()
            .enumerate()
            .map(|(k, &dist)| SweepPoint {
                z: k as f64,
                position: k as f64 / (d.len() - 1) as f64,
                achieved_style: None,
                tactile_summary: 0.0,
                max_tactile_normal: 0.0,
                state_distance: dist,
                tactile_distance: 0.0,
                axis_styles: Vec::new(),
                styles: Vec::new(),
            })
            .collect()
    }

    #[test]
    fn shape_of_linear_s_shaped_and_reversing_maps() {
        let p: Vec<f64> = (0..5).map(|k| k as f64 / 4.0).collect();
        let lin = map_shape(&p, &[Some(0.0), Some(1.0), Some(2.0), Some(3.0), Some(4.0)]);
        assert!(lin.monotone);
        assert!((lin.r2.unwrap() - 1.0).abs() < 1e-12);
        assert!((lin.slope_min_rel.unwrap() - 1.0).abs() < 1e-12 && (lin.slope_max_rel.unwrap() - 1.0).abs() < 1e-12);
        assert!(lin.linearity_error_max.unwrap() < 1e-12 && lin.flat_fraction.unwrap() == 0.0);
        // Decreasing is monotone too; an S shape is flat at the ends.
        let s = map_shape(&p, &[Some(4.0), Some(3.9), Some(2.0), Some(0.1), Some(0.0)]);
        assert!(s.monotone);
        assert!((s.flat_fraction.unwrap() - 0.5).abs() < 1e-12);
        assert!((s.slope_max_rel.unwrap() - 1.9).abs() < 1e-9);
        let back = map_shape(&p, &[Some(0.0), Some(1.0), Some(2.0), Some(3.0), Some(2.5)]);
        assert!(!back.monotone);
        assert!(back.slope_min_rel.unwrap() < 0.0);
        // 3.0 → 2.5 against a span of 2.5: a step back of a fifth of it; none on monotone maps.
        assert!((back.largest_reversal.unwrap() - 0.2).abs() < 1e-12);
        assert_eq!((lin.largest_reversal, s.largest_reversal), (Some(0.0), Some(0.0)));
        assert!(!map_shape(&p, &[Some(0.0), None, Some(2.0), Some(3.0), Some(4.0)]).monotone);
    }

    #[test]
    fn several_rollouts_give_their_mean_trajectory_style_and_standard_error() {
        let a = vec![(vec![0.0f32, 2.0], vec![1.0f32]), (vec![4.0, 0.0], vec![3.0])];
        let b = vec![(vec![2.0f32, 0.0], vec![3.0f32]), (vec![0.0, 4.0], vec![1.0])];
        let m = mean_trajectory(&[a.clone(), b]);
        assert_eq!(m, vec![(vec![1.0, 1.0], vec![2.0]), (vec![2.0, 2.0], vec![2.0])]);
        assert_eq!(mean_trajectory(std::slice::from_ref(&a)), a);
        assert_eq!(mean_of(&[Some(1.0), None, Some(3.0)]), Some(2.0));
        assert_eq!(mean_of(&[None]), None);
        let mut p = pts(&[0.0]).remove(0);
        assert_eq!(p.style_se(), None);
        p.styles = vec![Some(1.0), Some(3.0), None];
        // Sample std of (1, 3) is √2; over √2 measured rollouts: 1.
        assert!((p.style_se().unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_table_reads_each_points_calibrated_position_off_the_map() {
        let points = pts(&[0.0, 1.0, 1.0]);
        let positions: Vec<f64> = points.iter().map(|p| p.position).collect();
        let shape = map_shape(&positions, &[None, None, None]);
        // Knots at z 0, 0.5 and 2 (as when style groups are knots), not at the grid's 0, 1, 2.
        let calibration =
            model::AxisCalibration { method: "test".into(), z: vec![0.0, 0.5, 2.0], position: vec![0.0, 0.5, 1.0] };
        let s = Sweep {
            task: base::Task::Wipe,
            style_unit: "m".into(),
            seed: 0,
            rollouts: 1,
            start_noise: 0.0,
            axis: None,
            z_min: 0.0,
            z_max: 2.0,
            points,
            shape,
            calibration,
            calibrated_points: None,
            calibrated_shape: None,
        };
        let table = format_sweep(&s);
        let last: Vec<String> = table
            .lines()
            .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
            .map(|l| l.split_whitespace().last().unwrap_or("").to_string())
            .collect();
        assert_eq!(last, ["0.000", "0.667", "1.000"], "{table}");
    }

    #[test]
    fn calibration_accumulates_distance_and_stays_strictly_increasing() {
        let c = calibration_from(&pts(&[0.0, 1.0, 3.0, 0.0, 4.0]), "test");
        assert_eq!(c.position.first(), Some(&0.0));
        assert!((c.position[4] - 1.0).abs() < 1e-12);
        assert!(c.position.windows(2).all(|w| w[1] > w[0]));
        assert!((c.position[1] - 1.0 / 8.0).abs() < 1e-3 && (c.position[2] - 0.5).abs() < 1e-3);
        reason::Calibration::new(c.z.clone(), c.position.clone()).unwrap();
        // No difference anywhere: the linear map.
        let flat = calibration_from(&pts(&[0.0, 0.0, 0.0]), "test");
        assert_eq!(flat.position, vec![0.0, 0.5, 1.0]);
    }

    /// Latents with demonstrations at `groups` (style value, the z of each demonstration).
    fn latents(groups: &[(f64, &[f64])]) -> model::Latents {
        let mut demos = Vec::new();
        let mut styles = Vec::new();
        for (value, zs) in groups {
            let label = format!("style {value}");
            for &z in *zs {
                demos.push(model::DemoLatent {
                    episode: demos.len(),
                    style_value: *value,
                    style_label: label.clone(),
                    z: vec![z],
                    axes: Vec::new(),
                });
            }
            styles.push(model::StyleLatent {
                style_value: *value,
                style_label: label,
                mean_z: vec![zs.iter().sum::<f64>() / zs.len() as f64],
            });
        }
        let all: Vec<f64> = demos.iter().map(|d| d.z[0]).collect();
        let (lo, hi) =
            (all.iter().copied().fold(f64::INFINITY, f64::min), all.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        model::Latents {
            z_min: lo,
            z_max: hi,
            z_min_label: String::new(),
            z_max_label: String::new(),
            z_min_style: 0.0,
            z_max_style: 1.0,
            z_min_all: vec![lo],
            z_max_all: vec![hi],
            styles,
            demos,
            beta: 1.0,
            calibration: None,
            axes: Vec::new(),
        }
    }

    #[test]
    fn the_demonstrated_style_groups_sit_at_even_positions_with_the_distance_between_them() {
        // Groups at mean z 0, 3 and 4 (the middle one nearer the top end), on a 0..4 grid whose
        // neighbour distances are 1, 1, 2, 1 (z = 0, 1, 2, 3, 4).
        let l = latents(&[(0.0, &[-0.1, 0.1]), (0.5, &[2.9, 3.1]), (1.0, &[3.9, 4.1])]);
        let distance = calibration_from(&pts(&[0.0, 1.0, 1.0, 2.0, 1.0]), "test");
        let c = with_style_knots(distance, &l);
        let r = reason::Calibration::new(c.z.clone(), c.position.clone()).unwrap();
        assert!(c.method.starts_with("the 3 demonstrated style groups"), "{}", c.method);
        // The axis ends at the extreme groups' means, the middle group is its middle.
        assert_eq!((r.z_min(), r.z_max()), (0.0, 4.0));
        assert!((r.z_at(0.5) - 3.0).abs() < 1e-12);
        // Between the first two groups the distance calibration keeps its proportions: the
        // distance from z 0 to 1, 2, 3 is 1, 2, 4 of 4, so z 1 and 2 are at 1/8 and 1/4.
        assert!((r.position_of(1.0) - 0.125).abs() < 1e-12 && (r.position_of(2.0) - 0.25).abs() < 1e-12);
        assert!(c.position.windows(2).all(|w| w[1] > w[0]) && c.z.windows(2).all(|w| w[1] > w[0]));

        // Groups the encoder did not separate, two groups, or a group of one: unchanged.
        let distance = calibration_from(&pts(&[0.0, 1.0, 1.0, 2.0, 1.0]), "test");
        for l in [
            latents(&[(0.0, &[0.0, 2.5]), (0.5, &[2.0, 3.0]), (1.0, &[3.9, 4.0])]),
            latents(&[(0.0, &[0.0, 0.1]), (1.0, &[3.9, 4.0])]),
            latents(&[(0.0, &[0.0, 0.1]), (0.5, &[2.0]), (1.0, &[3.9, 4.0])]),
        ] {
            assert_eq!(with_style_knots(distance.clone(), &l), distance);
        }
    }
}
