//! Damped least-squares inverse kinematics of the arm's grasp frame, computed with MuJoCo's own
//! kinematics and Jacobians on a scratch copy of the model, so it always agrees with the scene.

use std::sync::Arc;

use mujoco_rs::prelude::*;

use crate::env::SimError;
use crate::math::{column, cross, norm, solve, Mat3, Vec3};

/// Inverse kinematics for a 6-DoF arm ending in a site.
pub struct Ik {
    data: MjData<Arc<MjModel>>,
    site: usize,
    qpos_adr: [usize; 6],
    dof_adr: [usize; 6],
    lower: [f64; 6],
    upper: [f64; 6],
    nv: usize,
    /// Position tolerance (m) and orientation tolerance (rad) for success.
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Ik {
    pub fn new(model: Arc<MjModel>, site: usize, joints: [usize; 6]) -> Self {
        let mut qpos_adr = [0; 6];
        let mut dof_adr = [0; 6];
        let mut lower = [0.0; 6];
        let mut upper = [0.0; 6];
        for (k, &j) in joints.iter().enumerate() {
            qpos_adr[k] = model.jnt_qposadr()[j] as usize;
            dof_adr[k] = model.jnt_dofadr()[j] as usize;
            lower[k] = model.jnt_range()[j][0];
            upper[k] = model.jnt_range()[j][1];
        }
        let nv = model.ffi().nv as usize;
        let data = MjData::new(model);
        Self { data, site, qpos_adr, dof_adr, lower, upper, nv, tolerance: 1e-6, max_iterations: 300 }
    }

    /// Forward kinematics: the site's world position and orientation for arm joints `q`.
    pub fn forward(&mut self, q: &[f64; 6]) -> (Vec3, Mat3) {
        for k in 0..6 {
            self.data.qpos_mut()[self.qpos_adr[k]] = q[k];
        }
        self.data.kinematics();
        self.data.com_pos();
        (self.data.site_xpos()[self.site], self.data.site_xmat()[self.site])
    }

    fn error(&mut self, q: &[f64; 6], pos: Vec3, rot: &Mat3) -> [f64; 6] {
        let (x, m) = self.forward(q);
        let mut e = [pos[0] - x[0], pos[1] - x[1], pos[2] - x[2], 0.0, 0.0, 0.0];
        for c in 0..3 {
            let w = cross(column(&m, c), column(rot, c));
            for i in 0..3 {
                e[3 + i] += 0.5 * w[i];
            }
        }
        e
    }

    /// Joint angles that put the site at `pos` with orientation `rot`, starting from `seed`
    /// (the solution stays on the seed's branch). Levenberg–Marquardt with a step bound.
    pub fn solve(&mut self, seed: &[f64; 6], pos: Vec3, rot: &Mat3) -> Result<[f64; 6], SimError> {
        let mut q = *seed;
        let mut lambda = 1e-3;
        let mut e = self.error(&q, pos, rot);
        for _ in 0..self.max_iterations {
            let n = norm(&e);
            if n < self.tolerance {
                return Ok(q);
            }
            let (jp, jr) = self.data.jac_site(true, true, self.site);
            let mut j = [[0.0; 6]; 6];
            for i in 0..3 {
                for k in 0..6 {
                    j[i][k] = jp[i * self.nv + self.dof_adr[k]];
                    j[3 + i][k] = jr[i * self.nv + self.dof_adr[k]];
                }
            }
            let mut a = [[0.0; 6]; 6];
            for i in 0..6 {
                for k in 0..6 {
                    a[i][k] = (0..6).map(|l| j[i][l] * j[k][l]).sum();
                }
                a[i][i] += lambda;
            }
            let mut b = e;
            if !solve(&mut a, &mut b) {
                lambda *= 10.0;
                continue;
            }
            let mut dq = [0.0; 6];
            for (k, d) in dq.iter_mut().enumerate() {
                *d = (0..6).map(|i| j[i][k] * b[i]).sum();
            }
            let largest = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let scale = if largest > 0.3 { 0.3 / largest } else { 1.0 };
            let mut candidate = q;
            for k in 0..6 {
                candidate[k] = (q[k] + dq[k] * scale).clamp(self.lower[k], self.upper[k]);
            }
            let ec = self.error(&candidate, pos, rot);
            if norm(&ec) < n {
                q = candidate;
                e = ec;
                lambda = (lambda * 0.3).max(1e-9);
            } else {
                lambda *= 10.0;
                e = self.error(&q, pos, rot);
                if lambda > 1e6 {
                    break;
                }
            }
        }
        let residual = norm(&e);
        if residual < self.tolerance * 100.0 {
            Ok(q)
        } else {
            Err(SimError::Unreachable { target: pos, residual })
        }
    }
}
