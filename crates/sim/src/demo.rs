//! Scripted demonstrators and the recordings they produce.

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use base::{derive_seed, Recording, StyleAxis};

use crate::env::{Env, Observation, SimError};
use crate::wipe::{wipe_speed, wipe_style, WipeEnv, WipeSceneConfig, TABLE_TOP};

/// Records observations and commands of a running episode.
pub struct Recorder {
    rec: Recording,
}

impl Recorder {
    pub fn new(env: &dyn Env, seed: u64, style_value: f64, style_label: String) -> Self {
        Self {
            rec: Recording {
                task: env.task(),
                style_value,
                style_label,
                style_measured: f64::NAN,
                seed,
                fps: 1.0 / env.control_dt(),
                state_names: env.state_names(),
                tactile_names: env.tactile_names(),
                states: Vec::new(),
                tactile: Vec::new(),
                grasp_pos: Vec::new(),
                commands: Vec::new(),
                axes: Vec::new(),
            },
        }
    }

    /// Adds a frame: what was observed and the command then sent.
    pub fn push(&mut self, obs: &Observation, command: &[f64]) {
        self.rec.states.push(obs.state.clone());
        self.rec.tactile.push(obs.tactile.clone());
        self.rec.grasp_pos.push(obs.grasp_pos);
        self.rec.commands.push(command.to_vec());
    }

    pub fn finish(mut self, style_measured: f64) -> Recording {
        self.rec.style_measured = style_measured;
        self.rec
    }
}

/// How the wiping demonstrations are made (defaults follow the reference).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WipeDemoConfig {
    /// Base wiping heights: grasp-frame height above the table (m).
    pub heights: Vec<f64>,
    pub per_style: usize,
    /// Uniform noise (± m) on each demonstration's height.
    pub height_noise: f64,
    /// The descent also moves this far along +x (m), so the cloth lands behind the gripper.
    pub approach_dx: f64,
    /// Length of the sweep along +x (m).
    pub sweep_length: f64,
    /// Tool speed (m/s) of the descent and the sweep.
    pub speed: f64,
    /// Sweep speeds (m/s) of a demonstration over two styles: with any, every height is
    /// demonstrated at every speed (`per_style` each), the sweep runs at that speed (the descent
    /// at `speed`), and each episode records both axes, `height` and `speed`. Empty: one style.
    pub speeds: Vec<f64>,
    /// Uniform noise (± m/s) on each demonstration's sweep speed (with `speeds`).
    pub speed_noise: f64,
    /// Fewest control steps of one straight-line move (the reference's 10).
    pub min_steps: usize,
    /// How far past the start the grasp must be for a frame to count as sweeping (m).
    pub sweep_threshold: f64,
}

impl Default for WipeDemoConfig {
    fn default() -> Self {
        Self {
            heights: vec![0.05, 0.075, 0.10, 0.125, 0.15],
            per_style: 6,
            height_noise: 0.01,
            approach_dx: 0.0,
            sweep_length: 0.25,
            speed: 0.1,
            speeds: Vec::new(),
            speed_noise: 0.0,
            min_steps: 10,
            sweep_threshold: 0.01,
        }
    }
}

/// Runs `one(style, episode seed)` `per_style` times for each style, in style order; episode `i`
/// of the dataset gets `derive_seed(seed, i)`. Reports `(done, total)` after each.
pub fn each_style(
    styles: &[f64],
    per_style: usize,
    seed: u64,
    progress: &mut impl FnMut(usize, usize),
    mut one: impl FnMut(f64, u64) -> Result<Recording, SimError>,
) -> Result<Vec<Recording>, SimError> {
    let total = styles.len() * per_style;
    let mut out = Vec::with_capacity(total);
    for (si, &style) in styles.iter().enumerate() {
        for k in 0..per_style {
            out.push(one(style, derive_seed(seed, (si * per_style + k) as u64))?);
            progress(out.len(), total);
        }
    }
    Ok(out)
}

/// Label of a wiping height.
pub fn wipe_label(height: f64) -> String {
    format!("height {height:.3} m")
}

/// Label of a sweep speed.
pub fn wipe_speed_label(speed: f64) -> String {
    format!("speed {speed:.3} m/s")
}

/// The scripted wiping demonstrator: from the start pose, descend in a straight line to the
/// wiping height, then sweep `sweep_length` along +x at constant height, with joint targets
/// from inverse kinematics at every control step.
pub struct WipeDemonstrator {
    pub config: WipeDemoConfig,
}

impl WipeDemonstrator {
    pub fn new(config: WipeDemoConfig) -> Self {
        Self { config }
    }

    /// Waypoints (world) of one demonstration at height `h` above the table, starting at `start`.
    pub fn waypoints(&self, env: &WipeEnv, start: [f64; 3], h: f64) -> Vec<[f64; 3]> {
        self.waypoints_at(env, start, h, self.config.speed)
    }

    /// [`Self::waypoints`] with the sweep at `sweep_speed` (m/s); the descent keeps `speed`.
    pub fn waypoints_at(&self, env: &WipeEnv, start: [f64; 3], h: f64, sweep_speed: f64) -> Vec<[f64; 3]> {
        let mut points = Vec::new();
        let line = |from: [f64; 3], to: [f64; 3], speed: f64, points: &mut Vec<[f64; 3]>| {
            let step = speed * env.control_dt();
            let d = ((to[0] - from[0]).powi(2) + (to[1] - from[1]).powi(2) + (to[2] - from[2]).powi(2)).sqrt();
            let n = ((d / step).floor() as usize).max(self.config.min_steps);
            for k in 1..=n {
                let a = k as f64 / n as f64;
                points.push([0, 1, 2].map(|i| from[i] + a * (to[i] - from[i])));
            }
        };
        let low = [start[0] + self.config.approach_dx, start[1], TABLE_TOP + h];
        let end = [low[0] + self.config.sweep_length, start[1], TABLE_TOP + h];
        line(start, low, self.config.speed, &mut points);
        line(low, end, sweep_speed, &mut points);
        points
    }

    /// One demonstration at base height `base` (noise drawn from `seed`).
    pub fn demonstrate(&self, env: &mut WipeEnv, base: f64, seed: u64) -> Result<Recording, SimError> {
        self.demonstrate_styles(env, base, None, seed)
    }

    /// One demonstration at base height `base` and, with `base_speed`, that sweep speed (both
    /// axes recorded); noise drawn from `seed`.
    pub fn demonstrate_styles(
        &self,
        env: &mut WipeEnv,
        base: f64,
        base_speed: Option<f64>,
        seed: u64,
    ) -> Result<Recording, SimError> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let noise = self.config.height_noise;
        let h = if noise > 0.0 { base + rng.random_range(-noise..=noise) } else { base };
        let reset_seed = rng.random::<u64>();
        let sweep_speed = match base_speed {
            Some(v) if self.config.speed_noise > 0.0 => {
                let n = self.config.speed_noise;
                v + rng.random_range(-n..=n)
            }
            Some(v) => v,
            None => self.config.speed,
        };
        let mut obs = env.reset(reset_seed)?;
        let start = obs.grasp_pos;
        let label = match base_speed {
            Some(v) => format!("{}, {}", wipe_label(base), wipe_speed_label(v)),
            None => wipe_label(base),
        };
        let mut recorder = Recorder::new(env, seed, base, label);
        let mut q = env.arm_joints();
        let grip = env.config().grip_opening;
        for p in self.waypoints_at(env, start, h, sweep_speed) {
            q = env.solve_ik(&q, p)?;
            let mut command = q.to_vec();
            command.push(grip);
            recorder.push(&obs, &command);
            obs = env.step(&command)?;
        }
        let hold = env.last_command().to_vec();
        recorder.push(&obs, &hold);
        let positions = &recorder.rec.grasp_pos;
        let x_start = start[0] + self.config.approach_dx;
        let measured = wipe_style(positions, x_start, self.config.sweep_threshold).unwrap_or(f64::NAN);
        if let Some(v) = base_speed {
            let speed = wipe_speed(positions, x_start, self.config.sweep_threshold, env.control_dt());
            recorder.rec.axes = vec![
                StyleAxis { name: "height".into(), unit: "m".into(), value: base, label: wipe_label(base), measured },
                StyleAxis {
                    name: "speed".into(),
                    unit: "m/s".into(),
                    value: v,
                    label: wipe_speed_label(v),
                    measured: speed.unwrap_or(f64::NAN),
                },
            ];
        }
        Ok(recorder.finish(measured))
    }

    /// All demonstrations: `per_style` for each height, seeded from `seed`, in style order.
    pub fn generate(
        &self,
        scene: &WipeSceneConfig,
        seed: u64,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Vec<Recording>, SimError> {
        if self.config.heights.is_empty() || self.config.per_style == 0 {
            return Err(SimError::Config("no heights or zero demonstrations per style".into()));
        }
        let c = &self.config;
        // A zero or non-finite speed would make a straight-line move of unbounded length.
        if !(c.speed.is_finite() && c.speed > 0.0) {
            return Err(SimError::Config(format!("speed {} m/s: it must be positive", c.speed)));
        }
        if let Some(v) = c.speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(SimError::Config(format!("sweep speed {v} m/s: speeds must be positive")));
        }
        if !(c.speed_noise.is_finite() && c.speed_noise >= 0.0) || c.speeds.iter().any(|v| v - c.speed_noise <= 0.0) {
            return Err(SimError::Config(format!(
                "speed noise {} m/s: it must be at least 0 and leave every speed positive",
                c.speed_noise
            )));
        }
        let mut env = WipeEnv::new(scene.clone())?;
        if c.speeds.is_empty() {
            return each_style(&c.heights, c.per_style, seed, &mut progress, |h, s| self.demonstrate(&mut env, h, s));
        }
        // Every (height, speed) cell is one style, heights outermost: episode `i` still gets
        // `derive_seed(seed, i)`.
        let cells: Vec<(f64, f64)> = c.heights.iter().flat_map(|&h| c.speeds.iter().map(move |&v| (h, v))).collect();
        let index: Vec<f64> = (0..cells.len()).map(|i| i as f64).collect();
        each_style(&index, c.per_style, seed, &mut progress, |i, s| {
            let (h, v) = cells[i as usize];
            self.demonstrate_styles(&mut env, h, Some(v), s)
        })
    }

    /// How many demonstrations [`Self::generate`] makes.
    pub fn total(&self) -> usize {
        self.config.heights.len() * self.config.speeds.len().max(1) * self.config.per_style
    }
}

/// How the folding demonstrations are made (defaults follow the reference).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FoldDemoConfig {
    /// Tightness levels (0 loosest … 1 tightest).
    pub levels: Vec<f64>,
    pub per_style: usize,
    /// Standard deviation (m) of the Gaussian noise on each demonstration's end target, per axis.
    pub target_noise: f64,
    /// Peak standard deviation (m) of the per-waypoint noise of the translation, σ·sin(απ).
    pub waypoint_noise: f64,
    /// How far the gripper turns about the vertical during the rotation phase (rad).
    pub rotation: f64,
}

impl Default for FoldDemoConfig {
    fn default() -> Self {
        Self {
            levels: crate::fold::FOLD_LEVELS.to_vec(),
            per_style: 5,
            target_noise: 0.005,
            waypoint_noise: 0.003,
            rotation: std::f64::consts::FRAC_PI_2,
        }
    }
}

/// Label of a folding tightness.
pub fn fold_label(tightness: f64) -> String {
    format!("tightness {tightness:.2}")
}

/// The scripted folding demonstrator, the reference's motion: turn the gripper about the
/// vertical at the start position (the partner waits), then translate in a straight line toward
/// the partner to the level's end target (the partner lowers its corner and steps back), with
/// joint targets from inverse kinematics at every control step. The phase lengths are the
/// scene's partner schedule, so both move together.
pub struct FoldDemonstrator {
    pub config: FoldDemoConfig,
}

impl FoldDemonstrator {
    pub fn new(config: FoldDemoConfig) -> Self {
        Self { config }
    }

    /// One demonstration at `tightness` (noise drawn from `seed`).
    pub fn demonstrate(&self, env: &mut crate::FoldEnv, tightness: f64, seed: u64) -> Result<Recording, SimError> {
        use rand_distr::{Distribution, Normal};
        if !(tightness.is_finite() && (-0.5..=1.5).contains(&tightness)) {
            return Err(SimError::Config(format!("tightness {tightness} is outside the folding scale")));
        }
        let gauss = |sigma: f64| {
            Normal::new(0.0, sigma.max(0.0)).map_err(|e| SimError::Config(format!("noise σ {sigma}: {e}")))
        };
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let offset = env.config().offset_for(tightness);
        let target_noise = gauss(self.config.target_noise)?;
        let reset_seed = rng.random::<u64>();
        let noise: [f64; 3] = [0; 3].map(|_| target_noise.sample(&mut rng));
        let mut obs = env.reset(reset_seed)?;
        let start = env.start_position(reset_seed);
        let target = [0, 1, 2].map(|i| start[i] + offset[i] + noise[i]);
        let mut recorder = Recorder::new(env, seed, tightness, fold_label(tightness));
        let mut q = env.arm_joints();
        let grip = env.config().grip_opening;
        let rotate = env.config().partner_wait_steps as usize;
        let translate = env.config().partner_move_steps as usize;
        let mut send = |env: &mut crate::FoldEnv, q: [f64; 6], obs: &mut Observation| -> Result<(), SimError> {
            let mut command = q.to_vec();
            command.push(grip);
            recorder.push(obs, &command);
            *obs = env.step(&command)?;
            Ok(())
        };
        let mut rot = crate::fold::fold_orientation(0.0);
        for i in 1..=rotate {
            rot = crate::fold::fold_orientation(self.config.rotation * i as f64 / rotate as f64);
            q = env.solve_ik(&q, start, &rot)?;
            send(env, q, &mut obs)?;
        }
        for i in 1..=translate {
            let a = i as f64 / translate as f64;
            let jitter = gauss(self.config.waypoint_noise * (a * std::f64::consts::PI).sin())?;
            let p = [0, 1, 2].map(|k| start[k] + a * (target[k] - start[k]) + jitter.sample(&mut rng));
            q = env.solve_ik(&q, p, &rot)?;
            send(env, q, &mut obs)?;
        }
        let hold = env.last_command().to_vec();
        recorder.push(&obs, &hold);
        let measured = env.episode_style().unwrap_or(f64::NAN);
        Ok(recorder.finish(measured))
    }

    /// All demonstrations: `per_style` for each level, seeded from `seed`, in style order.
    pub fn generate(
        &self,
        scene: &crate::FoldSceneConfig,
        seed: u64,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Vec<Recording>, SimError> {
        if self.config.levels.is_empty() || self.config.per_style == 0 {
            return Err(SimError::Config("no tightness levels or zero demonstrations per style".into()));
        }
        let mut env = crate::FoldEnv::new(scene.clone())?;
        each_style(&self.config.levels, self.config.per_style, seed, &mut progress, |t, s| {
            self.demonstrate(&mut env, t, s)
        })
    }
}

/// What a task's scene holds, in words (for benchmarks and logs).
pub fn scene_summary(task: base::Task) -> &'static str {
    match task {
        base::Task::Wipe => "wipe (arm + gripper + 5x5 flexcomp cloth + table)",
        base::Task::Fold => "fold (arm + gripper + clamp on 15 taxels + 7x5 flexcomp cloth + partner)",
    }
}

/// Runs `task`'s default demonstrator in its default scene, `per_style` demonstrations for each
/// default style with the episode seeds of a dataset with seed `seed`, and calls
/// `each(style, physics steps, physics time)` after every episode with what the scene's own
/// counters say it spent on the physics (`tacstyle bench sim`).
pub fn time_default_demonstrations(
    task: base::Task,
    per_style: usize,
    seed: u64,
    mut each: impl FnMut(f64, u64, std::time::Duration),
) -> Result<(), SimError> {
    // One episode at a time, bracketed by the scene's physics counters.
    fn timed<E>(
        env: &mut E,
        styles: &[f64],
        per_style: usize,
        seed: u64,
        counters: fn(&E) -> (u64, std::time::Duration),
        mut demonstrate: impl FnMut(&mut E, f64, u64) -> Result<Recording, SimError>,
        each: &mut impl FnMut(f64, u64, std::time::Duration),
    ) -> Result<(), SimError> {
        each_style(styles, per_style, seed, &mut |_, _| {}, |style, s| {
            let (steps, time) = counters(env);
            let r = demonstrate(env, style, s)?;
            let (steps_after, time_after) = counters(env);
            each(style, steps_after - steps, time_after - time);
            Ok(r)
        })?;
        Ok(())
    }
    match task {
        base::Task::Wipe => {
            let demo = WipeDemonstrator::new(WipeDemoConfig { per_style, ..Default::default() });
            let mut env = WipeEnv::new(WipeSceneConfig::default())?;
            let styles = demo.config.heights.clone();
            timed(
                &mut env,
                &styles,
                per_style,
                seed,
                WipeEnv::physics_counters,
                |e, h, s| demo.demonstrate(e, h, s),
                &mut each,
            )?;
        }
        base::Task::Fold => {
            let demo = FoldDemonstrator::new(FoldDemoConfig { per_style, ..Default::default() });
            let mut env = crate::FoldEnv::new(crate::FoldSceneConfig::default())?;
            let styles = demo.config.levels.clone();
            timed(
                &mut env,
                &styles,
                per_style,
                seed,
                crate::FoldEnv::physics_counters,
                |e, t, s| demo.demonstrate(e, t, s),
                &mut each,
            )?;
        }
    }
    Ok(())
}
