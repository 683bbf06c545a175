//! The wiping task: the arm drags a cloth held at one edge across the table at a chosen height.
//!
//! Tactile signal: the force the cloth exerts on the gripper's tactile pad, in the pad frame, in
//! newtons: `[normal, shear_tool, shear_lateral]`. The cloth's top edge is pinned to the pad, so this
//! force is obtained from Newton's law for the pad's subtree (pad + cloth): MuJoCo's `force`
//! sensor at the pad mount gives the inertial and gravitational part, and the table's contact
//! forces on the cloth vertices (which that sensor does not see) are added from `mj_contactForce`.
//! `normal` is the pressing force on the pad (positive into it): when the cloth lies on the table
//! and is dragged, friction pulls it back against the trailing finger's pad, so the lower the
//! wiping height the larger this force. `shear_tool` is along the tool axis (the hanging weight).
//! Each reading is the mean over the physics steps of one control period.

use std::sync::Arc;

use mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::arm::{check_physics, id, Arm, Settled};
use crate::env::{Env, JointLimits, Observation, SceneView, SimError};
use crate::ik::Ik;
use crate::math::{mul, transpose_mul, Mat3, Vec3};
use base::Task;

/// The scene template; `{{name}}` placeholders are filled from [`WipeSceneConfig`].
pub const WIPE_XML: &str = include_str!("../assets/wipe.xml");

/// Height of the table top above the floor (m), from the reference scene.
pub const TABLE_TOP: f64 = 0.8636;

/// The reference's home pose (deg). It puts the grasp frame at about (1.433, 0.102, 1.001) m.
pub const HOME_JOINTS_DEG: [f64; 6] = [0.0, -70.0, 90.0, -110.0, -90.0, 30.0];

/// Seed for inverse kinematics: the home pose turned to face the table (elbow up). Every IK
/// solution of the task stays on this branch.
pub const READY_JOINTS_DEG: [f64; 6] = [170.0, -60.0, 90.0, -120.0, -90.0, 80.0];

/// Physical and numerical parameters of the wiping scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WipeSceneConfig {
    /// Physics time step (s); the reference uses 1 ms.
    pub timestep: f64,
    /// Control rate (Hz); each control step runs `1 / (control_hz · timestep)` physics steps.
    pub control_hz: f64,
    pub solver_iterations: u32,
    /// Cloth: side length (m), vertices per side, mass (kg), friction with the table.
    pub cloth_side: f64,
    pub cloth_count: u32,
    pub cloth_mass: f64,
    pub friction: f64,
    /// Membrane elasticity of the cloth (Young's modulus, Pa, and thickness, m).
    pub cloth_young: f64,
    pub cloth_thickness: f64,
    pub cloth_damping: f64,
    /// Contact radius of the cloth (m).
    pub cloth_radius: f64,
    /// Initial tilt of the hanging cloth away from the sweep direction (rad), so that it drapes
    /// behind the gripper when it first touches the table.
    pub cloth_tilt: f64,
    /// Mass of the tactile pad (kg), removed from the tactile reading.
    pub pad_mass: f64,
    /// Joint servo stiffness (N·m/rad) and damping for the shoulder/elbow and the wrist.
    pub kp: f64,
    pub kd: f64,
    pub kp_wrist: f64,
    pub kd_wrist: f64,
    /// Gripper opening (m) while holding the cloth.
    pub grip_opening: f64,
    /// Where a reset puts the grasp frame: x, y (world, m) and height above the table (m).
    pub start: [f64; 3],
    /// Uniform noise (± m) on the start position, drawn from the reset seed.
    pub start_noise: f64,
    /// Physics steps at the start pose before the first observation (lets the cloth settle).
    pub settle_steps: u32,
    /// Restore the state the first settling ended in at every later reset instead of settling
    /// again (only when resets do not depend on the seed; the episodes are bit-identical).
    pub reuse_settled: bool,
}

impl Default for WipeSceneConfig {
    fn default() -> Self {
        Self {
            timestep: 0.001,
            control_hz: 20.0,
            solver_iterations: 20,
            cloth_side: 0.14,
            cloth_count: 5,
            cloth_mass: 0.1,
            friction: 1.0,
            cloth_young: 1e6,
            cloth_thickness: 1e-3,
            cloth_damping: 1e-3,
            cloth_radius: 0.003,
            cloth_tilt: 0.0,
            pad_mass: 0.001,
            kp: 3000.0,
            kd: 150.0,
            kp_wrist: 1000.0,
            kd_wrist: 40.0,
            grip_opening: 0.006,
            start: [0.10, 0.0, 0.20],
            start_noise: 0.0,
            settle_steps: 500,
            reuse_settled: true,
        }
    }
}

impl WipeSceneConfig {
    pub fn validate(&self) -> Result<(), SimError> {
        let positive = [
            ("timestep", self.timestep),
            ("control_hz", self.control_hz),
            ("cloth_side", self.cloth_side),
            ("cloth_mass", self.cloth_mass),
            ("cloth_young", self.cloth_young),
            ("cloth_thickness", self.cloth_thickness),
            ("cloth_radius", self.cloth_radius),
            ("pad_mass", self.pad_mass),
            ("kp", self.kp),
            ("kp_wrist", self.kp_wrist),
        ];
        crate::arm::check_scene_values(&positive, self.start_noise)?;
        if self.cloth_count < 2 {
            return Err(SimError::Config("cloth_count must be at least 2".into()));
        }
        if self.substeps() == 0 {
            return Err(SimError::Config("control_hz is faster than the physics".into()));
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(SimError::Config(format!("friction must be non-negative, got {}", self.friction)));
        }
        Ok(())
    }

    /// Physics steps per control step.
    pub fn substeps(&self) -> usize {
        (1.0 / (self.control_hz * self.timestep)).round() as usize
    }

    /// The MJCF text of the scene.
    pub fn mjcf(&self) -> String {
        let f = |v: f64| format!("{v}");
        let spacing = self.cloth_side / (self.cloth_count - 1) as f64;
        let values: [(&str, String); 24] = [
            ("timestep", f(self.timestep)),
            ("iterations", self.solver_iterations.to_string()),
            ("kp", f(self.kp)),
            ("kd", f(self.kd)),
            ("kp_wrist", f(self.kp_wrist)),
            ("kd_wrist", f(self.kd_wrist)),
            ("friction", f(self.friction)),
            ("pad_mass", f(self.pad_mass)),
            ("nx", self.cloth_count.to_string()),
            ("ny", self.cloth_count.to_string()),
            ("nx_last", (self.cloth_count - 1).to_string()),
            ("spacing", f(spacing)),
            ("half_side", f(self.cloth_side / 2.0)),
            ("cloth_mass", f(self.cloth_mass)),
            ("radius", f(self.cloth_radius)),
            ("young", f(self.cloth_young)),
            ("thickness", f(self.cloth_thickness)),
            ("damping", f(self.cloth_damping)),
            ("edge_damping", f(0.01)),
            ("finger_offset", f(self.grip_opening / 2.0)),
            ("cloth_x", f(self.grip_opening / 2.0 - self.cloth_side / 2.0 * self.cloth_tilt.sin())),
            ("cloth_z", f(self.cloth_side / 2.0 * self.cloth_tilt.cos())),
            ("tilt_x", f(-self.cloth_tilt.sin())),
            ("tilt_z", f(self.cloth_tilt.cos())),
        ];
        let mut xml = WIPE_XML.to_string();
        for (k, v) in values {
            xml = xml.replace(&format!("{{{{{k}}}}}"), &v);
        }
        xml
    }
}

/// Orientation of the grasp frame while wiping: tool z down, fingers closing along world x, so
/// the tactile finger trails the sweep.
pub const WIPE_ORIENTATION: Mat3 = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0];

/// The simulated wiping scene.
pub struct WipeEnv {
    config: WipeSceneConfig,
    model: Arc<MjModel>,
    data: MjData<Arc<MjModel>>,
    ik: Ik,
    grasp_site: usize,
    pad_site: usize,
    pad_sensor_adr: usize,
    cloth_flex: i32,
    arm: Arm,
    command: Vec<f64>,
    substeps: usize,
    expected_time: f64,
    physics_steps: u64,
    physics_time: std::time::Duration,
    /// Grasp positions since the last reset (for the style measure).
    track: Vec<[f64; 3]>,
    /// The settled reset, when resets do not depend on the seed.
    settled: Option<Settled<[f64; 3]>>,
}

impl WipeEnv {
    pub fn new(config: WipeSceneConfig) -> Result<Self, SimError> {
        config.validate()?;
        let model = MjModel::from_xml_string(&config.mjcf())
            .map_err(|e| SimError::Model { task: "wipe", message: e.to_string() })?;
        let model = Arc::new(model);
        let grasp_site = id(&model, MjtObjBase::mjOBJ_SITE, "site", "grasp_frame")?;
        let pad_site = id(&model, MjtObjBase::mjOBJ_SITE, "site", "pad_mount")?;
        let sensor = id(&model, MjtObjBase::mjOBJ_SENSOR, "sensor", "pad_force")?;
        let pad_sensor_adr = model.sensor_adr()[sensor] as usize;
        let cloth_flex = id(&model, MjtObjBase::mjOBJ_FLEX, "flex", "cloth")? as i32;
        let arm = Arm::new(&model, config.grip_opening)?;
        let ik = arm.ik(model.clone(), grasp_site);
        let data = MjData::new(model.clone());
        let substeps = config.substeps();
        let mut env = Self {
            config,
            model,
            data,
            ik,
            grasp_site,
            pad_site,
            pad_sensor_adr,
            cloth_flex,
            arm,
            command: vec![0.0; 7],
            substeps,
            expected_time: 0.0,
            physics_steps: 0,
            physics_time: std::time::Duration::ZERO,
            track: Vec::new(),
            settled: None,
        };
        env.reset(0)?;
        Ok(env)
    }

    /// Physics steps run since creation, and the wall time they took (tactile readout included).
    pub fn physics_counters(&self) -> (u64, std::time::Duration) {
        (self.physics_steps, self.physics_time)
    }

    pub fn config(&self) -> &WipeSceneConfig {
        &self.config
    }

    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// Arm joints that put the grasp frame at `pos` (world) in the wiping orientation.
    pub fn solve_ik(&mut self, seed: &[f64; 6], pos: Vec3) -> Result<[f64; 6], SimError> {
        self.ik.solve(seed, pos, &WIPE_ORIENTATION)
    }

    /// Forward kinematics of the grasp frame.
    pub fn grasp_pose(&mut self, q: &[f64; 6]) -> (Vec3, Mat3) {
        self.ik.forward(q)
    }

    pub fn ready_joints() -> [f64; 6] {
        READY_JOINTS_DEG.map(f64::to_radians)
    }

    /// Current arm joint positions.
    pub fn arm_joints(&self) -> [f64; 6] {
        self.arm.joints_of(&self.data)
    }

    /// The force of the cloth on the pad, in the pad frame: [normal (into the pad), along the
    /// tool axis, lateral]. See the module documentation.
    fn tactile_now(&self) -> [f64; 3] {
        let r = self.data.site_xmat()[self.pad_site];
        let s = &self.data.sensordata()[self.pad_sensor_adr..self.pad_sensor_adr + 3];
        let sensor_world = mul(&r, [s[0], s[1], s[2]]);
        let mut external = [0.0; 3];
        for (i, c) in self.data.contact().iter().enumerate() {
            let sign = if c.flex[1] == self.cloth_flex {
                1.0
            } else if c.flex[0] == self.cloth_flex {
                -1.0
            } else {
                continue;
            };
            let f = self.data.contact_force(i);
            for (a, e) in external.iter_mut().enumerate() {
                *e += sign * (c.frame[a] * f[0] + c.frame[3 + a] * f[1] + c.frame[6 + a] * f[2]);
            }
        }
        let weight = self.config.pad_mass * 9.81;
        let on_pad =
            [external[0] - sensor_world[0], external[1] - sensor_world[1], external[2] - sensor_world[2] + weight];
        let local = transpose_mul(&r, on_pad);
        [-local[0], local[2], local[1]]
    }

    fn observe(&self, tactile: [f64; 3]) -> Observation {
        Observation {
            state: self.arm.state(&self.data),
            tactile: tactile.to_vec(),
            image: None,
            grasp_pos: self.data.site_xpos()[self.grasp_site],
            time: self.data.ffi().time,
        }
    }

    /// Runs `n` physics steps and returns the mean tactile reading over them.
    fn advance(&mut self, n: usize) -> Result<[f64; 3], SimError> {
        let mut sum = [0.0; 3];
        let started = std::time::Instant::now();
        for _ in 0..n {
            self.data.step();
            self.expected_time += self.config.timestep;
            let t = self.tactile_now();
            for k in 0..3 {
                sum[k] += t[k];
            }
        }
        self.physics_time += started.elapsed();
        self.physics_steps += n as u64;
        check_physics(&self.data, self.expected_time, self.config.timestep)?;
        Ok(sum.map(|s| s / n.max(1) as f64))
    }

    /// Joint-position command that would hold the current pose.
    pub fn hold_command(&self) -> Vec<f64> {
        self.arm.hold_command(&self.data)
    }

    /// The world position the reset puts the grasp frame at, for a seed.
    pub fn start_position(&self, seed: u64) -> Vec3 {
        let [x, y, h] = self.config.start;
        let n = self.config.start_noise;
        if n > 0.0 {
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
            [x + rng.random_range(-n..=n), y + rng.random_range(-n..=n), TABLE_TOP + h + rng.random_range(-n..=n)]
        } else {
            [x, y, TABLE_TOP + h]
        }
    }
}

impl Env for WipeEnv {
    fn task(&self) -> Task {
        Task::Wipe
    }

    fn control_dt(&self) -> f64 {
        self.substeps as f64 * self.config.timestep
    }

    fn state_names(&self) -> Vec<String> {
        Arm::state_names()
    }

    fn tactile_names(&self) -> Vec<String> {
        vec!["normal_n".into(), "shear_tool_n".into(), "shear_lateral_n".into()]
    }

    fn limits(&self) -> &JointLimits {
        &self.arm.limits
    }

    fn reset(&mut self, seed: u64) -> Result<Observation, SimError> {
        let tactile = match &self.settled {
            Some(s) => {
                (self.command, self.expected_time, _) = s.restore(&mut self.data)?;
                s.tactile
            }
            None => {
                let start = self.start_position(seed);
                let q = self.solve_ik(&Self::ready_joints(), start)?;
                self.data.reset();
                self.command = self.arm.place(&mut self.data, &q);
                self.data.forward();
                self.expected_time = 0.0;
                let settle = self.config.settle_steps as usize;
                let tactile = if settle > 0 { self.advance(settle)? } else { self.tactile_now() };
                if self.config.reuse_settled && !self.reset_depends_on_seed() {
                    self.settled = Some(Settled::capture(&self.data, &self.command, self.expected_time, tactile));
                }
                tactile
            }
        };
        let obs = self.observe(tactile);
        obs.validate()?;
        self.track.clear();
        self.track.push(obs.grasp_pos);
        Ok(obs)
    }

    fn step(&mut self, command: &[f64]) -> Result<Observation, SimError> {
        let dt = self.control_dt();
        self.command = self.arm.limits.filter(Task::Wipe, &self.command, command, dt)?;
        self.arm.set_controls(&mut self.data, &self.command);
        let tactile = self.advance(self.substeps)?;
        let obs = self.observe(tactile);
        obs.validate()?;
        self.track.push(obs.grasp_pos);
        Ok(obs)
    }

    fn last_command(&self) -> &[f64] {
        &self.command
    }

    fn reset_depends_on_seed(&self) -> bool {
        self.config.start_noise > 0.0
    }

    fn view(&self) -> SceneView {
        crate::view::scene_view(&self.arm, &self.data, self.grasp_site, Vec::new())
    }

    fn table_top(&self) -> Option<f64> {
        Some(TABLE_TOP)
    }

    fn cloth_edges(&self) -> Vec<[usize; 2]> {
        crate::view::flex_edges(&self.model, self.cloth_flex.max(0) as usize)
    }

    fn episode_style(&self) -> Option<f64> {
        let x0 = self.track.first()?[0];
        wipe_style(&self.track, x0, crate::SWEEP_THRESHOLD)
    }

    fn episode_axis_style(&self, axis: &str) -> Option<f64> {
        match axis {
            "height" => self.episode_style(),
            "speed" => wipe_speed(&self.track, self.track.first()?[0], crate::SWEEP_THRESHOLD, self.control_dt()),
            _ => None,
        }
    }
}

/// The wiping style of a rollout: the mean grasp-frame height above the table (m) over the
/// sweep, i.e. over the frames whose grasp x has moved at least `sweep_threshold` past
/// `x_start` toward the robot. `None` when the rollout never swept.
pub fn wipe_style(grasp_positions: &[[f64; 3]], x_start: f64, sweep_threshold: f64) -> Option<f64> {
    let heights: Vec<f64> =
        grasp_positions.iter().filter(|p| p[0] - x_start >= sweep_threshold).map(|p| p[2] - TABLE_TOP).collect();
    if heights.is_empty() {
        None
    } else {
        Some(heights.iter().sum::<f64>() / heights.len() as f64)
    }
}

/// The wiping speed measure: the grasp's mean speed along +x over the middle 80 % of its stroke
/// (m/s), frames `dt` apart. The stroke runs from the first frame past `sweep_threshold` beyond
/// `x_start` to the furthest point reached along +x; the speed is the distance between the first
/// frames at 10 % and at 90 % of that way over the time between them. What happens at rest after
/// the stroke — millimetre jitter, or a drift of a centimetre or two over the following seconds
/// — is not part of it (ending at the furthest frame, or within 1 cm of it, counted a 3 mm/s
/// drift after a 0.14 m/s stroke as a sweep at 0.064 m/s), nor are the stroke's own start and
/// stop. `None` when it never sweeps or never gets `sweep_threshold` past its first sweeping
/// frame.
pub fn wipe_speed(grasp_positions: &[[f64; 3]], x_start: f64, sweep_threshold: f64, dt: f64) -> Option<f64> {
    if dt.is_nan() || dt <= 0.0 {
        return None;
    }
    let first = grasp_positions.iter().position(|p| p[0] - x_start >= sweep_threshold)?;
    let x_first = grasp_positions[first][0];
    let far = grasp_positions[first..].iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    if far.is_nan() || far - x_first <= sweep_threshold {
        return None;
    }
    let span = far - x_first;
    let reached =
        |share: f64| grasp_positions[first..].iter().position(|p| p[0] >= x_first + share * span).map(|k| first + k);
    let (a, b) = (reached(0.1)?, reached(0.9)?);
    // A stroke so fast that one frame covers the middle: measured from the first sweeping frame.
    let a = if b > a { a } else { first };
    if b <= a {
        return None;
    }
    Some((grasp_positions[b][0] - grasp_positions[a][0]) / ((b - a) as f64 * dt))
}
