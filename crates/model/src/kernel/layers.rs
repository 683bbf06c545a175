//! The kernel's layers: LayerNorm, the input and feed-forward MLPs, a pre-norm transformer layer.

use burn::nn::LayerNorm;

use super::dense::{Dense, WeightPrecision};
use super::{values, LN_EPS};
use crate::net::{Block, InputMlp};
use crate::rows::gelu_in_place;
use crate::ModelError;

pub(super) struct Norm {
    pub(super) gamma: Vec<f32>,
    pub(super) beta: Vec<f32>,
}

impl Norm {
    pub(super) fn from(l: &LayerNorm, what: &str) -> Result<Self, ModelError> {
        let gamma = values(&l.gamma, what)?;
        let beta = match &l.beta {
            Some(b) => values(b, what)?,
            None => vec![0.0; gamma.len()],
        };
        Ok(Self { gamma, beta })
    }

    /// Normalises each row of `x` into `out`.
    pub(super) fn apply(&self, x: &[f32], out: &mut [f32]) {
        let d = self.gamma.len();
        for (xr, or) in x.chunks_exact(d).zip(out.chunks_exact_mut(d)) {
            let mean = xr.iter().sum::<f32>() / d as f32;
            let var = xr.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / d as f32;
            let inv = 1.0 / (var + LN_EPS).sqrt();
            for (((o, &v), &g), &b) in or.iter_mut().zip(xr).zip(&self.gamma).zip(&self.beta) {
                *o = (v - mean) * inv * g + b;
            }
        }
    }
}

/// LayerNorm → Linear → GELU → Linear, one row: the step encoders and the action head.
pub(super) struct Mlp {
    pub(super) norm: Norm,
    pub(super) fc1: Dense,
    pub(super) fc2: Dense,
}

impl Mlp {
    pub(super) fn from(m: &InputMlp, what: &str, precision: WeightPrecision) -> Result<Self, ModelError> {
        Ok(Self {
            norm: Norm::from(&m.norm, what)?,
            fc1: Dense::from(&m.fc1, what, precision)?,
            fc2: Dense::from(&m.fc2, what, precision)?,
        })
    }

    /// `buf` holds the normalised input and the hidden layer between calls (no allocation once
    /// they have grown).
    pub(super) fn apply(&self, x: &[f32], out: &mut [f32], buf: &mut [Vec<f32>; 2]) {
        let [n, h] = buf;
        n.resize(x.len(), 0.0);
        self.norm.apply(x, n);
        h.resize(self.fc1.n_out, 0.0);
        self.fc1.apply(n, 1, h);
        gelu_in_place(h);
        self.fc2.apply(h, 1, out);
    }
}

pub(super) struct Layer {
    pub(super) ln1: Norm,
    pub(super) qkv: Dense,
    pub(super) out: Dense,
    pub(super) ln2: Norm,
    pub(super) ff1: Dense,
    pub(super) ff2: Dense,
}

impl Layer {
    pub(super) fn from(b: &Block, precision: WeightPrecision) -> Result<Self, ModelError> {
        let w = "transformer layer";
        Ok(Self {
            ln1: Norm::from(&b.ln1, w)?,
            qkv: Dense::from(&b.qkv, w, precision)?,
            out: Dense::from(&b.out, w, precision)?,
            ln2: Norm::from(&b.ln2, w)?,
            ff1: Dense::from(&b.ff1, w, precision)?,
            ff2: Dense::from(&b.ff2, w, precision)?,
        })
    }
}
