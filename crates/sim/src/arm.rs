//! The arm and two-finger gripper shared by every scene: joint handles, the command layout
//! (six joint targets then the gripper opening) and its limits from the robot description.

use std::sync::Arc;

use mujoco_rs::prelude::*;

use crate::env::{JointLimits, SimError};
use crate::ik::Ik;

/// The arm's links from its base to the gripper, in chain order (for drawing it).
pub const ARM_LINKS: [&str; 8] = [
    "base_link",
    "shoulder_link",
    "upperarm_link",
    "forearm_link",
    "wrist1_link",
    "wrist2_link",
    "wrist3_link",
    "gripper_base",
];

/// Arm joint names in command order.
pub const ARM_JOINTS: [&str; 6] = ["j1", "j2", "j3", "j4", "j5", "j6"];

/// Velocity limits of the FR5 joints (rad/s) from its robot description.
pub const ARM_VELOCITY_LIMITS: [f64; 6] = [3.15, 3.15, 3.15, 3.2, 3.2, 3.2];

/// Speed limit of the gripper opening (m/s).
pub const GRIPPER_VELOCITY_LIMIT: f64 = 0.1;

/// The checks every scene configuration shares: each named value finite and positive, the start
/// noise within [0, `MAX_START_NOISE`] m.
pub(crate) fn check_scene_values(positive: &[(&str, f64)], start_noise: f64) -> Result<(), SimError> {
    for &(name, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::Config(format!("{name} must be positive, got {v}")));
        }
    }
    if !(start_noise.is_finite() && (0.0..=crate::MAX_START_NOISE).contains(&start_noise)) {
        return Err(SimError::Config(format!(
            "start_noise must be in [0, {}] m, got {start_noise}",
            crate::MAX_START_NOISE
        )));
    }
    Ok(())
}

/// Looks an element up by name.
pub(crate) fn id(model: &MjModel, kind: MjtObjBase, kind_name: &'static str, name: &str) -> Result<usize, SimError> {
    model.name_to_id(kind, name).ok_or_else(|| SimError::MissingElement { kind: kind_name, name: name.to_string() })
}

/// Handles on the arm's joints and the gripper of a compiled scene.
pub(crate) struct Arm {
    pub joints: [usize; 6],
    pub qpos: [usize; 6],
    pub finger_qpos: [usize; 2],
    /// The opening (m) at which both finger joints are at zero.
    pub grip_opening: f64,
    pub limits: JointLimits,
    /// Body ids of [`ARM_LINKS`].
    pub links: [usize; 8],
}

impl Arm {
    /// Finds the joints `j1`…`j6`, `finger1_joint` and `finger2_joint` of `model`.
    pub fn new(model: &MjModel, grip_opening: f64) -> Result<Self, SimError> {
        let mut joints = [0usize; 6];
        let mut qpos = [0usize; 6];
        let mut lower = Vec::with_capacity(7);
        let mut upper = Vec::with_capacity(7);
        for (k, name) in ARM_JOINTS.iter().enumerate() {
            let j = id(model, MjtObjBase::mjOBJ_JOINT, "joint", name)?;
            joints[k] = j;
            qpos[k] = model.jnt_qposadr()[j] as usize;
            lower.push(model.jnt_range()[j][0]);
            upper.push(model.jnt_range()[j][1]);
        }
        let f1 = id(model, MjtObjBase::mjOBJ_JOINT, "joint", "finger1_joint")?;
        let f2 = id(model, MjtObjBase::mjOBJ_JOINT, "joint", "finger2_joint")?;
        let finger_qpos = [model.jnt_qposadr()[f1] as usize, model.jnt_qposadr()[f2] as usize];
        // Gripper opening: inner-face gap, from fully closed to both fingers at their stops.
        lower.push(grip_opening);
        upper.push(grip_opening + model.jnt_range()[f2][1] - model.jnt_range()[f1][0]);
        let mut velocity: Vec<f64> = ARM_VELOCITY_LIMITS.to_vec();
        velocity.push(GRIPPER_VELOCITY_LIMIT);
        let mut links = [0usize; 8];
        for (k, name) in ARM_LINKS.iter().enumerate() {
            links[k] = id(model, MjtObjBase::mjOBJ_BODY, "body", name)?;
        }
        Ok(Self { joints, qpos, finger_qpos, grip_opening, limits: JointLimits { lower, upper, velocity }, links })
    }

    /// Inverse kinematics of the site `site` over the arm's joints.
    pub fn ik(&self, model: Arc<MjModel>, site: usize) -> Ik {
        Ik::new(model, site, self.joints)
    }

    pub fn joints_of(&self, data: &MjData<Arc<MjModel>>) -> [f64; 6] {
        let q = data.qpos();
        self.qpos.map(|a| q[a])
    }

    pub fn gripper_opening(&self, data: &MjData<Arc<MjModel>>) -> f64 {
        let q = data.qpos();
        self.grip_opening + q[self.finger_qpos[1]] - q[self.finger_qpos[0]]
    }

    /// The link origins in chain order, then `grasp` (for drawing the arm).
    pub fn chain(&self, data: &MjData<Arc<MjModel>>, grasp: [f64; 3]) -> Vec<[f64; 3]> {
        let x = data.xpos();
        self.links.iter().map(|&b| x[b]).chain(std::iter::once(grasp)).collect()
    }

    /// Joint-position command that holds the current pose.
    pub fn hold_command(&self, data: &MjData<Arc<MjModel>>) -> Vec<f64> {
        let mut c = self.joints_of(data).to_vec();
        c.push(self.gripper_opening(data));
        c
    }

    /// Writes a command (already filtered) to the position servos: six joints, then each
    /// finger moves by half the requested change of opening.
    pub fn set_controls(&self, data: &mut MjData<Arc<MjModel>>, command: &[f64]) {
        let ctrl = data.ctrl_mut();
        ctrl[..6].copy_from_slice(&command[..6]);
        let half = (command[6] - self.grip_opening) / 2.0;
        ctrl[6] = -half;
        ctrl[7] = half;
    }

    /// Puts the arm at `q` (no velocity) and the servos on `q` with the gripper at rest.
    pub fn place(&self, data: &mut MjData<Arc<MjModel>>, q: &[f64; 6]) -> Vec<f64> {
        for k in 0..6 {
            data.qpos_mut()[self.qpos[k]] = q[k];
        }
        let mut command = q.to_vec();
        command.push(self.grip_opening);
        self.set_controls(data, &command);
        command
    }

    /// Names of the state dimensions: the six joints (rad) and the gripper opening (m).
    pub fn state_names() -> Vec<String> {
        let mut names: Vec<String> = ARM_JOINTS.iter().map(|j| format!("{j}_rad")).collect();
        names.push("gripper_opening_m".into());
        names
    }

    /// The state vector: joints then gripper opening.
    pub fn state(&self, data: &MjData<Arc<MjModel>>) -> Vec<f64> {
        let mut state: Vec<f64> = self.joints_of(data).to_vec();
        state.push(self.gripper_opening(data));
        state
    }
}

/// Checks the physics after a batch of steps: MuJoCo resets the state on a fatal warning (time
/// jumps back), and a diverging solve shows as non-finite positions.
pub(crate) fn check_physics(data: &MjData<Arc<MjModel>>, expected_time: f64, timestep: f64) -> Result<(), SimError> {
    let time = data.ffi().time;
    if (time - expected_time).abs() > 0.5 * timestep {
        return Err(SimError::Diverged { time: expected_time, detail: "MuJoCo reset the state".into() });
    }
    if let Some(v) = data.qpos().iter().find(|v| !v.is_finite()) {
        return Err(SimError::Diverged { time, detail: format!("qpos value {v}") });
    }
    Ok(())
}

/// A scene right after its settling phase, kept when the reset does not depend on the seed so
/// that the next reset restores it instead of simulating the settling again (`mj_copyData`
/// copies the whole physics state, warm starts included: the episode that follows is
/// bit-identical).
pub(crate) struct Settled<T> {
    pub data: MjData<Arc<MjModel>>,
    pub command: Vec<f64>,
    pub expected_time: f64,
    /// The tactile reading the settling ended with.
    pub tactile: T,
}

impl<T: Copy> Settled<T> {
    /// A copy of the scene as it stands.
    pub fn capture(data: &MjData<Arc<MjModel>>, command: &[f64], expected_time: f64, tactile: T) -> Self {
        Self { data: data.clone(), command: command.to_vec(), expected_time, tactile }
    }

    /// Puts `data` back into the settled state; returns the command and tactile reading to resume
    /// with.
    pub fn restore(&self, data: &mut MjData<Arc<MjModel>>) -> Result<(Vec<f64>, f64, T), SimError> {
        self.data.copy_to(data).map_err(|e| SimError::Config(format!("restoring the settled scene: {e}")))?;
        Ok((self.command.clone(), self.expected_time, self.tactile))
    }
}
