//! The folding task: the arm and a partner hold a t-shirt-sized cloth by its two top corners
//! (the shoulders); the style is the fold's tightness, set by where the robot brings its grasp
//! relative to the partner (loose: the cloth sags between them; tight: it is stretched).
//!
//! Scene (`assets/fold.xml`): the wiping scene's arm and gripper; a flexcomp cloth
//! ([`FoldSceneConfig::cloth_width`] × [`FoldSceneConfig::cloth_height`]) whose robot-side corner
//! is pinned to a clamp plate held between the fingers; the partner is a scripted mocap body joined
//! to the opposite corner by an equality constraint. The partner waits while the robot turns its
//! gripper, then lowers its corner and steps back along the fold line, the same way in every
//! episode; the robot's own motion decides the tightness.
//!
//! Tactile signal: 15 taxels, a 3 × 5 grid of spheres on finger1's inner face. The clamp plate
//! (a slide joint along the pad normal and two tilt hinges) rests on them, pressed by the grip
//! spring ([`FoldSceneConfig::grip_force`]); the cloth's pull adds to that. Each taxel reads the
//! normal force of its contacts with the plate, in newtons (`mj_contactForce`), averaged over the
//! physics steps of a control period. Rows run across the pad, columns along the finger from its
//! base to its tip; the cloth hangs from the tip side, so its pull also tilts the plate.
//!
//! Style measure ([`fold_style`]): the separation of the two grasp points (the robot's grasp frame
//! and the partner) at the end of the episode over the cloth's rest width, mapped piecewise
//! linearly onto the tightness scale through the separations that the three demonstrated
//! tightness levels aim for (0.0, 0.5, 1.0), extrapolated beyond them.

use std::sync::Arc;

use mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::arm::{check_physics, id, Arm, Settled};
use crate::env::{Env, JointLimits, Observation, SceneView, SimError};
use crate::ik::Ik;
use crate::math::{Mat3, Vec3};
use crate::wipe::WIPE_ORIENTATION;
use base::Task;

/// The scene template; `{{name}}` placeholders are filled from [`FoldSceneConfig`].
pub const FOLD_XML: &str = include_str!("../assets/fold.xml");

/// The reference's home pose of the folding task (deg); inverse kinematics starts from it, and
/// every solution of the task stays on its branch.
pub const FOLD_HOME_JOINTS_DEG: [f64; 6] = [0.0, -60.0, -100.0, -110.0, 90.0, 0.0];

/// Taxel grid: rows across the pad, columns along the finger.
pub const TAXEL_ROWS: usize = 3;
pub const TAXEL_COLS: usize = 5;
pub const TAXELS: usize = TAXEL_ROWS * TAXEL_COLS;

/// Tightness of the three demonstrated styles.
pub const FOLD_LEVELS: [f64; 3] = [0.0, 0.5, 1.0];

/// Physical and numerical parameters of the folding scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FoldSceneConfig {
    /// Physics time step (s).
    pub timestep: f64,
    /// Control rate (Hz).
    pub control_hz: f64,
    pub solver_iterations: u32,
    /// Cloth: rest width between the held corners (m), hanging height (m), vertices along the
    /// width and the height, mass (kg), membrane elasticity (Pa, m), damping, contact radius.
    pub cloth_width: f64,
    pub cloth_height: f64,
    pub cloth_count: [u32; 2],
    pub cloth_mass: f64,
    pub cloth_young: f64,
    pub cloth_thickness: f64,
    pub cloth_damping: f64,
    pub cloth_radius: f64,
    /// Joint servo stiffness (N·m/rad) and damping for the shoulder/elbow and the wrist.
    pub kp: f64,
    pub kd: f64,
    pub kp_wrist: f64,
    pub kd_wrist: f64,
    /// Gap between the fingers (m) while holding the clamp.
    pub grip_opening: f64,
    /// Force (N) with which the grip spring presses the clamp onto the taxels, and its stiffness (N/m).
    pub grip_force: f64,
    pub grip_stiffness: f64,
    /// Taxel pitch across the pad and along the finger (m), and taxel radius (m).
    pub taxel_pitch: [f64; 2],
    pub taxel_radius: f64,
    /// Where a reset puts the grasp frame (world, m): the reference's start TCP.
    pub start: [f64; 3],
    /// Uniform noise (± m) on the start position, drawn from the reset seed.
    pub start_noise: f64,
    /// The partner's corner starts this far from the robot's along −y (m).
    pub partner_distance: f64,
    /// How far the partner's corner moves (world, m) while the robot translates.
    pub partner_travel: [f64; 3],
    /// Control steps the partner waits (the robot's rotation phase), then moves (the translation).
    pub partner_wait_steps: u32,
    pub partner_move_steps: u32,
    /// Where the robot's grasp ends (world offset from the start, m) for the tightness levels
    /// 0.0, 0.5 and 1.0: the reference's real-robot targets in the world frame.
    pub style_offsets: [[f64; 3]; 3],
    /// Physics steps at the start pose before the first observation (the partner takes its
    /// corner to its start during the first half).
    pub settle_steps: u32,
    /// Restore the state the first settling ended in at every later reset instead of settling
    /// again (only when resets do not depend on the seed; the episodes are bit-identical).
    pub reuse_settled: bool,
}

impl Default for FoldSceneConfig {
    fn default() -> Self {
        Self {
            timestep: 0.001,
            control_hz: 20.0,
            solver_iterations: 20,
            cloth_width: 0.5,
            cloth_height: 0.35,
            cloth_count: [7, 5],
            cloth_mass: 0.15,
            cloth_young: 1e6,
            cloth_thickness: 1e-3,
            cloth_damping: 1e-3,
            cloth_radius: 0.005,
            kp: 3000.0,
            kd: 150.0,
            kp_wrist: 1000.0,
            kd_wrist: 40.0,
            grip_opening: 0.012,
            grip_force: 1.0,
            grip_stiffness: 500.0,
            taxel_pitch: [0.007, 0.006],
            taxel_radius: 0.002,
            start: [0.553, 0.102, 1.2396],
            start_noise: 0.0,
            partner_distance: 0.42,
            partner_travel: [0.03, -0.31, -0.287],
            partner_wait_steps: 25,
            partner_move_steps: 50,
            style_offsets: [[0.012, -0.356, -0.286], [0.030, -0.295, -0.289], [0.030, -0.213, -0.287]],
            settle_steps: 500,
            reuse_settled: true,
        }
    }
}

impl FoldSceneConfig {
    pub fn validate(&self) -> Result<(), SimError> {
        let positive = [
            ("timestep", self.timestep),
            ("control_hz", self.control_hz),
            ("cloth_width", self.cloth_width),
            ("cloth_height", self.cloth_height),
            ("cloth_mass", self.cloth_mass),
            ("cloth_young", self.cloth_young),
            ("cloth_thickness", self.cloth_thickness),
            ("cloth_radius", self.cloth_radius),
            ("kp", self.kp),
            ("kp_wrist", self.kp_wrist),
            ("grip_opening", self.grip_opening),
            ("grip_stiffness", self.grip_stiffness),
            ("taxel_radius", self.taxel_radius),
            ("taxel_pitch[0]", self.taxel_pitch[0]),
            ("taxel_pitch[1]", self.taxel_pitch[1]),
            ("partner_distance", self.partner_distance),
        ];
        crate::arm::check_scene_values(&positive, self.start_noise)?;
        if !(self.grip_force.is_finite() && self.grip_force >= 0.0) {
            return Err(SimError::Config(format!("grip_force must be non-negative, got {}", self.grip_force)));
        }
        if self.cloth_count.iter().any(|&n| n < 2) {
            return Err(SimError::Config("cloth_count needs at least 2 vertices each way".into()));
        }
        if self.substeps() == 0 {
            return Err(SimError::Config("control_hz is faster than the physics".into()));
        }
        if self.partner_move_steps == 0 {
            return Err(SimError::Config("partner_move_steps must be at least 1".into()));
        }
        // The clamp must fit between the fingers.
        if self.grip_opening < self.clamp_x() + CLAMP_HALF_THICKNESS + 0.001 {
            return Err(SimError::Config(format!(
                "grip_opening {} m is too narrow for the clamp on the taxels",
                self.grip_opening
            )));
        }
        let r = self.anchor_ratios();
        if !(r[0] < r[1] && r[1] < r[2]) {
            return Err(SimError::Config(format!(
                "style_offsets must give separations that grow with tightness, got ratios {r:?}"
            )));
        }
        Ok(())
    }

    /// Physics steps per control step.
    pub fn substeps(&self) -> usize {
        (1.0 / (self.control_hz * self.timestep)).round() as usize
    }

    /// Index of the cloth vertex the partner holds (the far top corner).
    pub fn partner_vertex(&self) -> usize {
        ((self.cloth_count[0] - 1) * self.cloth_count[1]) as usize
    }

    /// The clamp plate's centre along the pad normal, in finger1's frame (m).
    fn clamp_x(&self) -> f64 {
        TAXEL_EMBED + 2.0 * self.taxel_radius + CLAMP_HALF_THICKNESS
    }

    /// The partner's corner at the start (before it moves), for the robot starting at `start`.
    pub fn partner_start(&self, start: Vec3) -> Vec3 {
        [start[0], start[1] - self.partner_distance, start[2]]
    }

    /// The partner's position after `step` control steps since the reset.
    pub fn partner_at(&self, start: Vec3, step: f64) -> Vec3 {
        let p0 = self.partner_start(start);
        let a = ((step - self.partner_wait_steps as f64) / self.partner_move_steps as f64).clamp(0.0, 1.0);
        [0, 1, 2].map(|i| p0[i] + a * self.partner_travel[i])
    }

    /// Grasp-point separation over the rest width that each demonstrated level aims for.
    pub fn anchor_ratios(&self) -> [f64; 3] {
        let start = self.start;
        let partner_end = self.partner_at(start, f64::INFINITY);
        self.style_offsets.map(|o| {
            let g = [start[0] + o[0], start[1] + o[1], start[2] + o[2]];
            distance(g, partner_end) / self.cloth_width
        })
    }

    /// The robot's end offset (world, from the start) for any tightness: piecewise linear
    /// through [`FoldSceneConfig::style_offsets`].
    pub fn offset_for(&self, tightness: f64) -> Vec3 {
        let o = &self.style_offsets;
        let (a, b, t) = if tightness <= FOLD_LEVELS[1] {
            (o[0], o[1], (tightness - FOLD_LEVELS[0]) / (FOLD_LEVELS[1] - FOLD_LEVELS[0]))
        } else {
            (o[1], o[2], (tightness - FOLD_LEVELS[1]) / (FOLD_LEVELS[2] - FOLD_LEVELS[1]))
        };
        [0, 1, 2].map(|i| a[i] + t * (b[i] - a[i]))
    }

    /// The MJCF text of the scene, with the partner body placed at `partner` (world).
    pub fn mjcf(&self, partner: Vec3) -> String {
        let f = |v: f64| format!("{v}");
        let [nx, ny] = self.cloth_count;
        let mut taxels = String::new();
        for i in 0..TAXEL_ROWS {
            for j in 0..TAXEL_COLS {
                let y = (i as f64 - (TAXEL_ROWS as f64 - 1.0) / 2.0) * self.taxel_pitch[0];
                let z = CLAMP_Z + (j as f64 - (TAXEL_COLS as f64 - 1.0) / 2.0) * self.taxel_pitch[1];
                taxels.push_str(&format!(
                    "                      <geom name=\"taxel_{i}_{j}\" type=\"sphere\" size=\"{}\" pos=\"{} {y} {z}\" \
                     contype=\"2\" conaffinity=\"2\" rgba=\"0.1 0.8 0.3 1\"/>\n",
                    self.taxel_radius,
                    TAXEL_EMBED + self.taxel_radius
                ));
            }
        }
        let values: [(&str, String); 36] = [
            ("timestep", f(self.timestep)),
            ("iterations", self.solver_iterations.to_string()),
            ("kp", f(self.kp)),
            ("kd", f(self.kd)),
            ("kp_wrist", f(self.kp_wrist)),
            ("kd_wrist", f(self.kd_wrist)),
            ("finger_offset", f(self.grip_opening / 2.0)),
            ("taxels", taxels),
            ("clamp_x", f(self.clamp_x())),
            ("grip_stiffness", f(self.grip_stiffness)),
            ("grip_springref", f(-self.grip_force / self.grip_stiffness)),
            ("clamp_damping", f(2.0)),
            ("clamp_tilt_stiffness", f(0.05)),
            ("clamp_tilt_damping", f(0.01)),
            ("clamp_mass", f(0.005)),
            ("clamp_half_thickness", f(CLAMP_HALF_THICKNESS)),
            ("taxel_solref", f(0.005)),
            ("nx", nx.to_string()),
            ("ny", ny.to_string()),
            ("sx", f(self.cloth_width / (nx - 1) as f64)),
            ("sy", f(self.cloth_height / (ny - 1) as f64)),
            ("cloth_x", f(0.0)),
            ("cloth_cy", f(self.cloth_width / 2.0)),
            ("cloth_cz", f(self.cloth_height / 2.0 + CLOTH_TIP_OFFSET)),
            ("cloth_mass", f(self.cloth_mass)),
            ("radius", f(self.cloth_radius)),
            ("young", f(self.cloth_young)),
            ("thickness", f(self.cloth_thickness)),
            ("damping", f(self.cloth_damping)),
            ("edge_damping", f(0.01)),
            ("pin_id", "0".into()),
            ("partner_x", f(partner[0])),
            ("partner_y", f(partner[1])),
            ("partner_z", f(partner[2])),
            ("partner_vertex_body", format!("cloth_{}", self.partner_vertex())),
            ("partner_solref", f(0.01)),
        ];
        let mut xml = FOLD_XML.to_string();
        for (k, v) in values {
            xml = xml.replace(&format!("{{{{{k}}}}}"), &v);
        }
        xml
    }
}

/// Taxel centres sit this far plus one radius off finger1's inner face (m).
const TAXEL_EMBED: f64 = -0.0005;
/// Half thickness of the clamp plate (m).
const CLAMP_HALF_THICKNESS: f64 = 0.002;
/// Height of the pad centre in finger1's frame (m): the grasp frame.
const CLAMP_Z: f64 = 0.06;
/// The cloth's corner hangs from the clamp this far toward the finger tip (m).
const CLOTH_TIP_OFFSET: f64 = 0.012;

fn distance(a: Vec3, b: Vec3) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The grasp orientation after turning by `angle` (rad) about the world vertical from the start
/// orientation (tool down, fingers closing along world x). At 90° the fingers close along y,
/// finger1 (the taxels) on the partner's side.
pub fn fold_orientation(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let rz: Mat3 = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0];
    let r0 = WIPE_ORIENTATION;
    let mut out = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            out[i * 3 + j] = (0..3).map(|k| rz[i * 3 + k] * r0[k * 3 + j]).sum();
        }
    }
    out
}

/// The folding style of a grasp-point separation ratio (separation over the rest width): 0 at
/// the ratio the loosest level aims for, 0.5 at the middle one, 1 at the tightest, linear in
/// between and extrapolated beyond.
pub fn fold_style(ratio: f64, anchors: [f64; 3]) -> f64 {
    let (a, b, la, lb) = if ratio <= anchors[1] {
        (anchors[0], anchors[1], FOLD_LEVELS[0], FOLD_LEVELS[1])
    } else {
        (anchors[1], anchors[2], FOLD_LEVELS[1], FOLD_LEVELS[2])
    };
    la + (ratio - a) / (b - a) * (lb - la)
}

/// The simulated folding scene.
pub struct FoldEnv {
    config: FoldSceneConfig,
    model: Arc<MjModel>,
    data: MjData<Arc<MjModel>>,
    ik: Ik,
    arm: Arm,
    grasp_site: usize,
    plate_geom: i32,
    /// Taxel index of each geom id (`None` for other geoms).
    taxel_of_geom: Vec<Option<usize>>,
    command: Vec<f64>,
    substeps: usize,
    expected_time: f64,
    /// Control steps since the reset, and where that reset put the grasp frame.
    step_count: u64,
    start: Vec3,
    /// Grasp-point separation at the last observation (m).
    last_separation: f64,
    physics_steps: u64,
    physics_time: std::time::Duration,
    /// The settled reset, when resets do not depend on the seed.
    settled: Option<Settled<[f64; TAXELS]>>,
}

impl FoldEnv {
    pub fn new(config: FoldSceneConfig) -> Result<Self, SimError> {
        config.validate()?;
        let compile = |partner: Vec3| {
            MjModel::from_xml_string(&config.mjcf(partner))
                .map_err(|e| SimError::Model { task: "fold", message: e.to_string() })
        };
        // The equality constraint joins the partner to the cloth corner where the two are in the
        // model's reference configuration; compile once to find that corner, then put the partner
        // body exactly there, so the partner holds the corner itself, not a point beside it.
        let probe = Arc::new(compile([0.0; 3])?);
        let mut probe_data = MjData::new(probe.clone());
        probe_data.forward();
        let corner = probe_data.flexvert_xpos()[config.partner_vertex()];
        let model = Arc::new(compile(corner)?);
        let grasp_site = id(&model, MjtObjBase::mjOBJ_SITE, "site", "grasp_frame")?;
        let plate_geom = id(&model, MjtObjBase::mjOBJ_GEOM, "geom", "clamp_plate")? as i32;
        let mut taxel_of_geom = vec![None; model.ffi().ngeom as usize];
        for i in 0..TAXEL_ROWS {
            for j in 0..TAXEL_COLS {
                let g = id(&model, MjtObjBase::mjOBJ_GEOM, "geom", &format!("taxel_{i}_{j}"))?;
                taxel_of_geom[g] = Some(i * TAXEL_COLS + j);
            }
        }
        let arm = Arm::new(&model, config.grip_opening)?;
        let ik = arm.ik(model.clone(), grasp_site);
        let data = MjData::new(model.clone());
        let substeps = config.substeps();
        let start = config.start;
        let mut env = Self {
            config,
            model,
            data,
            ik,
            arm,
            grasp_site,
            plate_geom,
            taxel_of_geom,
            command: vec![0.0; 7],
            substeps,
            expected_time: 0.0,
            step_count: 0,
            start,
            last_separation: f64::NAN,
            physics_steps: 0,
            physics_time: std::time::Duration::ZERO,
            settled: None,
        };
        env.reset(0)?;
        Ok(env)
    }

    pub fn config(&self) -> &FoldSceneConfig {
        &self.config
    }

    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// Physics steps run since creation, and the wall time they took (tactile readout included).
    pub fn physics_counters(&self) -> (u64, std::time::Duration) {
        (self.physics_steps, self.physics_time)
    }

    /// The separation ratios the three demonstrated levels aim for (the style measure's anchors).
    pub fn anchors(&self) -> [f64; 3] {
        self.config.anchor_ratios()
    }

    /// Arm joints that put the grasp frame at `pos` (world) with orientation `rot`.
    pub fn solve_ik(&mut self, seed: &[f64; 6], pos: Vec3, rot: &Mat3) -> Result<[f64; 6], SimError> {
        self.ik.solve(seed, pos, rot)
    }

    pub fn grasp_pose(&mut self, q: &[f64; 6]) -> (Vec3, Mat3) {
        self.ik.forward(q)
    }

    pub fn home_joints() -> [f64; 6] {
        FOLD_HOME_JOINTS_DEG.map(f64::to_radians)
    }

    pub fn arm_joints(&self) -> [f64; 6] {
        self.arm.joints_of(&self.data)
    }

    /// The partner's current position (world).
    pub fn partner_pos(&self) -> Vec3 {
        self.data.mocap_pos()[0]
    }

    /// The grasp position a reset with `seed` starts from.
    pub fn start_position(&self, seed: u64) -> Vec3 {
        let [x, y, z] = self.config.start;
        let n = self.config.start_noise;
        if n > 0.0 {
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
            [x + rng.random_range(-n..=n), y + rng.random_range(-n..=n), z + rng.random_range(-n..=n)]
        } else {
            [x, y, z]
        }
    }

    /// Current grasp-point separation over the cloth's rest width.
    pub fn separation_ratio(&self) -> f64 {
        self.last_separation / self.config.cloth_width
    }

    fn taxels_now(&self, out: &mut [f64; TAXELS]) {
        for (i, c) in self.data.contact().iter().enumerate() {
            let other = if c.geom[0] == self.plate_geom {
                c.geom[1]
            } else if c.geom[1] == self.plate_geom {
                c.geom[0]
            } else {
                continue;
            };
            if let Some(k) = usize::try_from(other).ok().and_then(|g| self.taxel_of_geom.get(g).copied().flatten()) {
                out[k] += self.data.contact_force(i)[0];
            }
        }
    }

    /// Runs `n` physics steps, moving the partner linearly from `from` to `to`, and returns the
    /// mean taxel forces over them.
    fn advance(&mut self, n: usize, from: Vec3, to: Vec3) -> Result<[f64; TAXELS], SimError> {
        let mut sum = [0.0; TAXELS];
        let started = std::time::Instant::now();
        for s in 1..=n {
            let a = s as f64 / n as f64;
            self.data.mocap_pos_mut()[0] = [0, 1, 2].map(|i| from[i] + a * (to[i] - from[i]));
            self.data.step();
            self.expected_time += self.config.timestep;
            self.taxels_now(&mut sum);
        }
        self.physics_time += started.elapsed();
        self.physics_steps += n as u64;
        check_physics(&self.data, self.expected_time, self.config.timestep)?;
        Ok(sum.map(|v| v / n.max(1) as f64))
    }

    fn observe(&mut self, tactile: [f64; TAXELS]) -> Observation {
        let grasp_pos = self.data.site_xpos()[self.grasp_site];
        self.last_separation = distance(grasp_pos, self.partner_pos());
        Observation {
            state: self.arm.state(&self.data),
            tactile: tactile.to_vec(),
            image: None,
            grasp_pos,
            time: self.data.ffi().time,
        }
    }
}

impl Env for FoldEnv {
    fn task(&self) -> Task {
        Task::Fold
    }

    fn control_dt(&self) -> f64 {
        self.substeps as f64 * self.config.timestep
    }

    fn state_names(&self) -> Vec<String> {
        Arm::state_names()
    }

    fn tactile_names(&self) -> Vec<String> {
        (0..TAXEL_ROWS).flat_map(|i| (0..TAXEL_COLS).map(move |j| format!("taxel_r{i}_c{j}_n"))).collect()
    }

    fn limits(&self) -> &JointLimits {
        &self.arm.limits
    }

    fn reset(&mut self, seed: u64) -> Result<Observation, SimError> {
        let start = self.start_position(seed);
        if let Some(s) = &self.settled {
            let tactile;
            (self.command, self.expected_time, tactile) = s.restore(&mut self.data)?;
            self.start = start;
            self.step_count = 0;
            let obs = self.observe(tactile);
            obs.validate()?;
            return Ok(obs);
        }
        let q = self.solve_ik(&Self::home_joints(), start, &fold_orientation(0.0))?;
        self.data.reset();
        self.command = self.arm.place(&mut self.data, &q);
        self.data.forward();
        self.expected_time = 0.0;
        self.start = start;
        self.step_count = 0;
        // The partner takes the corner where it lies and carries it to its start.
        let corner = self.data.flexvert_xpos()[self.config.partner_vertex()];
        self.data.mocap_pos_mut()[0] = corner;
        let settle = self.config.settle_steps as usize;
        let p0 = self.config.partner_start(start);
        let ramp = settle / 2;
        let mut tactile = [0.0; TAXELS];
        if ramp > 0 {
            self.advance(ramp, corner, p0)?;
        }
        if settle > ramp {
            tactile = self.advance(settle - ramp, p0, p0)?;
        } else {
            self.data.mocap_pos_mut()[0] = p0;
            self.data.forward();
            self.taxels_now(&mut tactile);
        }
        if self.config.reuse_settled && !self.reset_depends_on_seed() {
            self.settled = Some(Settled::capture(&self.data, &self.command, self.expected_time, tactile));
        }
        let obs = self.observe(tactile);
        obs.validate()?;
        Ok(obs)
    }

    fn step(&mut self, command: &[f64]) -> Result<Observation, SimError> {
        let dt = self.control_dt();
        self.command = self.arm.limits.filter(Task::Fold, &self.command, command, dt)?;
        self.arm.set_controls(&mut self.data, &self.command);
        let from = self.config.partner_at(self.start, self.step_count as f64);
        let to = self.config.partner_at(self.start, (self.step_count + 1) as f64);
        let tactile = self.advance(self.substeps, from, to)?;
        self.step_count += 1;
        let obs = self.observe(tactile);
        obs.validate()?;
        Ok(obs)
    }

    fn last_command(&self) -> &[f64] {
        &self.command
    }

    fn reset_depends_on_seed(&self) -> bool {
        self.config.start_noise > 0.0
    }

    fn view(&self) -> SceneView {
        crate::view::scene_view(&self.arm, &self.data, self.grasp_site, vec![self.partner_pos()])
    }

    fn cloth_edges(&self) -> Vec<[usize; 2]> {
        crate::view::flex_edges(&self.model, 0)
    }

    fn side_axis(&self) -> usize {
        1
    }

    fn tactile_grid(&self) -> Option<[usize; 2]> {
        Some([TAXEL_ROWS, TAXEL_COLS])
    }

    fn episode_style(&self) -> Option<f64> {
        if self.step_count == 0 || !self.last_separation.is_finite() {
            return None;
        }
        Some(fold_style(self.separation_ratio(), self.anchors()))
    }
}
