//! The networks: per-step token encoders, the GRU style encoder and the block-causal transformer
//! policy with a prepended style token (training and the full-sequence pass; closed-loop steps
//! run on the same weights in `kernel`).

use burn::module::{Module, Param};
use burn::nn::{Dropout, DropoutConfig, Gru, GruConfig, LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::tensor::{Device, Int, Tensor, TensorData};

use crate::config::{ModelConfig, StylePool};
use crate::fused::{dropout, gelu, masked_softmax};

/// LayerNorm → Linear(d → 2D) → GELU → Dropout → Linear(2D → D).
#[derive(Module, Debug)]
pub struct InputMlp {
    pub(crate) norm: LayerNorm,
    pub(crate) fc1: Linear,
    pub(crate) fc2: Linear,
    pub(crate) dropout: Dropout,
}

impl InputMlp {
    fn new(d_in: usize, d: usize, p: f64, device: &Device) -> Self {
        Self {
            norm: LayerNormConfig::new(d_in).init(device),
            fc1: LinearConfig::new(d_in, 2 * d).init(device),
            fc2: LinearConfig::new(2 * d, d).init(device),
            dropout: DropoutConfig::new(p).init(),
        }
    }

    fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        self.fc2.forward(dropout(&self.dropout, gelu(self.fc1.forward(self.norm.forward(x)))))
    }
}

/// One pre-norm transformer layer.
#[derive(Module, Debug)]
pub struct Block {
    pub(crate) ln1: LayerNorm,
    pub(crate) qkv: Linear,
    pub(crate) out: Linear,
    pub(crate) ln2: LayerNorm,
    pub(crate) ff1: Linear,
    pub(crate) ff2: Linear,
    pub(crate) dropout: Dropout,
    pub(crate) n_heads: usize,
}

impl Block {
    fn new(cfg: &ModelConfig, device: &Device) -> Self {
        let d = cfg.d_model;
        Self {
            ln1: LayerNormConfig::new(d).init(device),
            qkv: LinearConfig::new(d, 3 * d).init(device),
            out: LinearConfig::new(d, d).init(device),
            ln2: LayerNormConfig::new(d).init(device),
            ff1: LinearConfig::new(d, cfg.d_ff).init(device),
            ff2: LinearConfig::new(cfg.d_ff, d).init(device),
            dropout: DropoutConfig::new(cfg.dropout).init(),
            n_heads: cfg.n_heads,
        }
    }

    /// Splits [B, S, 3D] into q, k, v of [B, H, S, D/H].
    fn heads(&self, qkv: Tensor<3>) -> [Tensor<4>; 3] {
        let [b, s, d3] = qkv.dims();
        let d = d3 / 3;
        let h = self.n_heads;
        let split = |i: usize| qkv.clone().narrow(2, i * d, d).reshape([b, s, h, d / h]).swap_dims(1, 2);
        [split(0), split(1), split(2)]
    }

    fn attend(&self, q: Tensor<4>, k: Tensor<4>, v: Tensor<4>, mask: &Tensor<4>) -> Tensor<3> {
        let [b, h, s, dh] = q.dims();
        // Scaling q ([S, D/H]) instead of the scores ([S, S]) saves a pass over the largest
        // tensor of the step, forward and backward.
        let scores = q.mul_scalar(1.0 / (dh as f64).sqrt()).matmul(k.swap_dims(2, 3));
        let w = dropout(&self.dropout, masked_softmax(scores, mask.clone()));
        w.matmul(v).swap_dims(1, 2).reshape([b, s, h * dh])
    }

    fn feed_forward(&self, x: Tensor<3>) -> Tensor<3> {
        let y = self.ff2.forward(dropout(&self.dropout, gelu(self.ff1.forward(self.ln2.forward(x.clone())))));
        x + dropout(&self.dropout, y)
    }

    /// Full-sequence pass with an additive mask [1, 1, S, S].
    fn forward(&self, x: Tensor<3>, mask: &Tensor<4>) -> Tensor<3> {
        let [q, k, v] = self.heads(self.qkv.forward(self.ln1.forward(x.clone())));
        let a = self.out.forward(self.attend(q, k, v, mask));
        self.feed_forward(x + dropout(&self.dropout, a))
    }
}

/// Style encoder and policy, trained together.
#[derive(Module, Debug)]
pub struct TacStyleNet {
    pub(crate) state_enc: InputMlp,
    /// The tactile token's encoder (absent for a policy trained without tactile readings).
    pub(crate) tactile_enc: Option<InputMlp>,
    pub(crate) action_fc: Linear,
    pub(crate) action_norm: LayerNorm,
    pub(crate) fuse_fc: Linear,
    pub(crate) fuse_norm: LayerNorm,
    pub(crate) gru: Gru,
    pub(crate) z_norm: LayerNorm,
    pub(crate) z_fc1: Linear,
    pub(crate) z_fc2: Linear,
    pub(crate) style_fc1: Linear,
    pub(crate) style_fc2: Linear,
    pub(crate) style_norm: LayerNorm,
    pub(crate) style_base: Param<Tensor<1>>,
    pub(crate) type_embed: Param<Tensor<2>>,
    pub(crate) blocks: Vec<Block>,
    pub(crate) head_norm: LayerNorm,
    pub(crate) head_fc1: Linear,
    pub(crate) head_fc2: Linear,
    pub(crate) input_dropout: Dropout,
    /// log β of the proportionality loss: one per named style axis (`ModelConfig::style_axes`),
    /// else one.
    pub log_beta: Param<Tensor<1>>,
    /// The optional image-feature token: encoder and type embedding (absent when image_dim = 0).
    pub(crate) image_enc: Option<InputMlp>,
    pub(crate) image_type: Option<Param<Tensor<1>>>,
    pub(crate) stride: usize,
    pub(crate) d_model: usize,
    /// The style encoder's pooling is the mean over steps (`StylePool::Mean`), not the last state.
    pub(crate) pool_mean: bool,
}

/// Sinusoidal embedding of step index `t`: d values, sin half first.
pub fn time_row(t: usize, d: usize) -> Vec<f32> {
    let h = d / 2;
    let mut v = vec![0.0f32; d];
    for k in 0..h {
        let f = (-(k as f64) * (10000f64).ln() / (h.max(2) - 1) as f64).exp();
        let a = t as f64 * f;
        v[k] = a.sin() as f32;
        v[h + k] = a.cos() as f32;
    }
    v
}

/// Sinusoidal embedding of step indices `start..start + len`: [len, d].
pub fn time_embedding(start: usize, len: usize, d: usize, device: &Device) -> Tensor<2> {
    let v: Vec<f32> = (start..start + len).flat_map(|t| time_row(t, d)).collect();
    Tensor::from_data(TensorData::new(v, [len, d]), device)
}

/// Additive score of a masked pair. Large enough that its softmax weight (< 1e-26 relative) is
/// nothing in f32, small enough that `exp` never underflows (the slow path of `expf`).
pub const MASKED: f32 = -60.0;

/// Additive block-causal mask for `[STYLE, S_0, T_0, S_1, T_1, …]`: [1, 1, 1 + 2L, 1 + 2L].
pub fn block_causal_mask(steps: usize, device: &Device) -> Tensor<4> {
    block_causal_mask_k(steps, 2, device)
}

/// The same with `k` tokens per step (3 with image features).
pub fn block_causal_mask_k(steps: usize, k: usize, device: &Device) -> Tensor<4> {
    let k = k.max(1);
    let s = 1 + k * steps;
    let step = |i: usize| if i == 0 { None } else { Some((i - 1) / k) };
    let mut v = vec![0.0f32; s * s];
    for i in 0..s {
        for j in 0..s {
            let allowed = match (step(i), step(j)) {
                (None, None) => true,
                (None, Some(_)) => false,
                (Some(_), None) => true,
                (Some(a), Some(b)) => b <= a,
            };
            if !allowed {
                v[i * s + j] = MASKED;
            }
        }
    }
    Tensor::from_data(TensorData::new(v, [1, 1, s, s]), device)
}

impl TacStyleNet {
    pub fn new(cfg: &ModelConfig, state_dim: usize, tactile_dim: usize, device: &Device) -> Self {
        let d = cfg.d_model;
        let lin = |i: usize, o: usize| LinearConfig::new(i, o).init(device);
        let ln = |n: usize| LayerNormConfig::new(n).init(device);
        let normal = |shape: Vec<usize>| -> Vec<f32> {
            let n: usize = shape.iter().product();
            let t = Tensor::<1>::random([n], burn::tensor::Distribution::Normal(0.0, 0.02), device);
            t.into_data().try_to_vec::<f32>().unwrap_or_else(|_| vec![0.0; n])
        };
        let mut net = Self {
            state_enc: InputMlp::new(state_dim, d, cfg.dropout, device),
            tactile_enc: (tactile_dim > 0).then(|| InputMlp::new(tactile_dim, d, cfg.dropout, device)),
            action_fc: lin(state_dim, d),
            action_norm: ln(d),
            fuse_fc: lin(if tactile_dim > 0 { 3 * d } else { 2 * d }, d),
            fuse_norm: ln(d),
            gru: GruConfig::new(d, cfg.gru_hidden, true).init(device),
            z_norm: ln(cfg.gru_hidden),
            z_fc1: lin(cfg.gru_hidden, 64),
            z_fc2: lin(64, cfg.style_dim),
            style_fc1: lin(cfg.style_dim, d),
            style_fc2: lin(d, d),
            style_norm: ln(d),
            style_base: Param::from_tensor(Tensor::from_data(TensorData::new(normal(vec![d]), [d]), device)),
            type_embed: Param::from_tensor(Tensor::from_data(TensorData::new(normal(vec![3, d]), [3, d]), device)),
            blocks: (0..cfg.n_layers).map(|_| Block::new(cfg, device)).collect(),
            head_norm: ln(d),
            head_fc1: lin(d, d),
            head_fc2: lin(d, state_dim),
            input_dropout: DropoutConfig::new(cfg.dropout).init(),
            log_beta: Param::from_tensor(Tensor::zeros([cfg.style_axes.len().max(1)], device)),
            image_enc: None,
            image_type: None,
            stride: cfg.stride,
            d_model: d,
            pool_mean: cfg.pool() == StylePool::Mean,
        };
        // Only when asked for: a model without images has exactly the parameters it always had.
        if cfg.image_dim > 0 {
            net.image_enc = Some(InputMlp::new(cfg.image_dim, d, cfg.dropout, device));
            net.image_type = Some(Param::from_tensor(Tensor::from_data(TensorData::new(normal(vec![d]), [d]), device)));
        }
        net
    }

    /// Tokens per time step: state, tactile (when the model reads it) and image features (when
    /// the model has them).
    pub fn tokens_per_step(&self) -> usize {
        1 + usize::from(self.tactile_enc.is_some()) + usize::from(self.image_enc.is_some())
    }

    /// z of whole demonstrations: states, tactile and actions [B, L, ·] → [B, style_dim].
    pub fn encode_style(&self, states: Tensor<3>, tactile: Tensor<3>, actions: Tensor<3>) -> Tensor<2> {
        let [b, l, _] = states.dims();
        let device = states.device();
        let idx: Vec<i64> = (0..l).step_by(self.stride).map(|i| i as i64).collect();
        let n = idx.len();
        let idx = Tensor::<1, Int>::from_data(TensorData::new(idx, [n]), &device);
        let s = self.state_enc.forward(states.select(1, idx.clone()));
        let t = self.tactile_enc.as_ref().map(|enc| enc.forward(tactile.select(1, idx.clone())));
        let a = self.action_norm.forward(gelu(self.action_fc.forward(actions.select(1, idx))));
        let parts = match t {
            Some(t) => vec![s, t, a],
            None => vec![s, a],
        };
        let fused = self.fuse_norm.forward(gelu(self.fuse_fc.forward(Tensor::cat(parts, 2))));
        let hidden = self.gru.forward(fused, None);
        let [_, _, hd] = hidden.dims();
        let summary = if self.pool_mean {
            hidden.mean_dim(1).reshape([b, hd])
        } else {
            hidden.narrow(1, n - 1, 1).reshape([b, hd])
        };
        self.z_fc2.forward(gelu(self.z_fc1.forward(self.z_norm.forward(summary))))
    }

    /// The style token for z [B, style_dim] → [B, 1, D].
    pub fn style_token(&self, z: Tensor<2>) -> Tensor<3> {
        let [b, _] = z.dims();
        let d = self.d_model;
        let tok = self.style_norm.forward(self.style_fc2.forward(gelu(self.style_fc1.forward(z))));
        let base = self.style_base.val().reshape([1, d]);
        let ty = self.type_embed.val().narrow(0, 0, 1);
        (tok + base + ty).reshape([b, 1, d])
    }

    /// Per-step tokens of steps `0..L`: [B, kL, D], interleaved state, tactile (and
    /// image features when the model has them; missing features give a zero feature token).
    fn step_tokens(&self, states: Tensor<3>, tactile: Tensor<3>, images: Option<Tensor<3>>) -> Tensor<3> {
        let [b, l, _] = states.dims();
        let d = self.d_model;
        let device = states.device();
        let time = time_embedding(0, l, d, &device).reshape([1, l, d]);
        let ty = self.type_embed.val();
        let s = self.state_enc.forward(states) + ty.clone().narrow(0, 1, 1).reshape([1, 1, d]) + time.clone();
        let mut tokens = vec![s];
        if let Some(enc) = &self.tactile_enc {
            tokens.push(enc.forward(tactile) + ty.narrow(0, 2, 1).reshape([1, 1, d]) + time.clone());
        }
        if let (Some(enc), Some(image_type)) = (&self.image_enc, &self.image_type) {
            let features = match images {
                Some(i) => enc.forward(i),
                None => Tensor::zeros([b, l, d], &device),
            };
            tokens.push(features + image_type.val().reshape([1, 1, d]) + time);
        }
        let k = tokens.len();
        Tensor::stack::<4>(tokens, 2).reshape([b, k * l, d])
    }

    fn head(&self, x: Tensor<3>) -> Tensor<3> {
        self.head_fc2.forward(gelu(self.head_fc1.forward(self.head_norm.forward(x))))
    }

    /// Next-action predictions for every step in one pass: [B, L, state_dim].
    pub fn forward(&self, states: Tensor<3>, tactile: Tensor<3>, z: Tensor<2>, mask: &Tensor<4>) -> Tensor<3> {
        self.forward_with_images(states, tactile, None, z, mask)
    }

    /// `forward` with per-step image features [B, L, image_dim] (mask from
    /// `block_causal_mask_k(L, tokens_per_step())`).
    pub fn forward_with_images(
        &self,
        states: Tensor<3>,
        tactile: Tensor<3>,
        images: Option<Tensor<3>>,
        z: Tensor<2>,
        mask: &Tensor<4>,
    ) -> Tensor<3> {
        let [b, l, _] = states.dims();
        let d = self.d_model;
        let k = self.tokens_per_step();
        let mut x = self
            .input_dropout
            .forward(Tensor::cat(vec![self.style_token(z), self.step_tokens(states, tactile, images)], 1));
        for block in &self.blocks {
            x = block.forward(x, mask);
        }
        let steps = x.narrow(1, 1, k * l).reshape([b, l, k, d]).narrow(2, 0, 1).reshape([b, l, d]);
        self.head(steps)
    }

    pub fn n_layers(&self) -> usize {
        self.blocks.len()
    }
}
