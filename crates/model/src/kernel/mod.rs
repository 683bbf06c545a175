//! The policy's incremental forward pass on plain `f32` arrays, for closed-loop control.
//!
//! A control step feeds one time step's block of tokens (state, tactile, and image features when
//! the model has them) through the transformer, attending to the keys and values of every earlier
//! token, kept in a [`KvCache`]. burn's tensors cost a few microseconds of bookkeeping per
//! operation, and a batch-1 step is hundreds of small operations; here a step is a handful of
//! loops over the weights, which are read once per step whatever the number of tokens.
//!
//! The arithmetic is the network's ([`TacStyleNet`]'s full block-causal pass, which the tests
//! check this against): pre-norm layers, exact (erf) GELU, LayerNorm ε = 1e-5, the same
//! sinusoidal time embedding. Sums run in a fixed order with no fused multiply-add, so the
//! vectorised and the portable loops give bit-identical results.
//!
//! `dense.rs`: the matrix products, their weight precisions and per-ISA variants; `attention.rs`:
//! attention over the cache, portable and AVX2; `layers.rs`: norms, MLPs and transformer layers
//! built from them; this file: the cache and the kernel that runs a step.

use burn::module::Param;
use burn::tensor::Tensor;

use crate::net::{time_row, TacStyleNet};
use crate::rows::gelu_in_place;
use crate::ModelError;

mod attention;
mod dense;
mod layers;

use attention::{attend, AttnScratch, Context};
use dense::Dense;
pub use dense::WeightPrecision;
use layers::{Layer, Mlp, Norm};

/// burn's `LayerNormConfig` default, which the network uses.
pub(super) const LN_EPS: f32 = 1e-5;

/// A parameter's values; a NaN or infinite one is an error (a corrupt checkpoint), never a
/// silent wrong action (8-bit packing would otherwise turn it into a finite weight).
pub(super) fn values<const D: usize>(p: &Param<Tensor<D>>, what: &str) -> Result<Vec<f32>, ModelError> {
    let v = p.val().into_data().try_to_vec::<f32>().map_err(|e| ModelError::Checkpoint(format!("{what}: {e:?}")))?;
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(ModelError::Checkpoint(format!("{what}: parameter value {i} is {}", v[i]))),
        None => Ok(v),
    }
}

/// The keys and values of every token fed so far, per layer ([token][d_model] each), and the
/// work buffers of a step.
#[derive(Clone)]
pub struct KvCache {
    keys: Vec<Vec<f32>>,
    values: Vec<Vec<f32>>,
    steps: usize,
    scratch: Scratch,
    d: usize,
}

#[derive(Clone, Default)]
struct Scratch {
    norm: Vec<f32>,
    qkv: Vec<f32>,
    attn: Vec<f32>,
    proj: Vec<f32>,
    ff: Vec<f32>,
    attention: AttnScratch,
    /// `Mlp::apply`'s buffers.
    mlp: [Vec<f32>; 2],
}

impl KvCache {
    /// Time steps fed so far (front pad included).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Tokens held (the style token and every step's block).
    pub fn tokens(&self) -> usize {
        self.keys.first().map_or(0, |k| k.len() / self.d.max(1))
    }
}

/// The policy half of a [`TacStyleNet`] as plain arrays: style token, step tokens, layers, head.
pub struct PolicyKernel {
    d: usize,
    n_heads: usize,
    state_dim: usize,
    tactile_dim: usize,
    image_dim: usize,
    state_enc: Mlp,
    /// Absent for a policy trained without tactile readings (no tactile token).
    tactile_enc: Option<Mlp>,
    image_enc: Option<Mlp>,
    image_type: Vec<f32>,
    style_fc1: Dense,
    style_fc2: Dense,
    style_norm: Norm,
    style_base: Vec<f32>,
    /// [3][d]: style, state, tactile.
    type_embed: Vec<f32>,
    layers: Vec<Layer>,
    head: Mlp,
}

impl PolicyKernel {
    /// Copies the policy's weights out of the network.
    pub fn new(net: &TacStyleNet) -> Result<Self, ModelError> {
        Self::with_precision(net, WeightPrecision::F32)
    }

    /// The same with the weights of the per-step matrix products stored at `precision` (the style
    /// token, computed once per rollout, keeps `f32`).
    pub fn with_precision(net: &TacStyleNet, precision: WeightPrecision) -> Result<Self, ModelError> {
        let d = net.d_model;
        let n_heads = net.blocks.first().map_or(1, |b| b.n_heads);
        if d == 0 || n_heads == 0 || !d.is_multiple_of(n_heads) {
            return Err(ModelError::Checkpoint(format!("d_model {d} is not a multiple of {n_heads} heads")));
        }
        let image_enc = net.image_enc.as_ref().map(|m| Mlp::from(m, "image encoder", precision)).transpose()?;
        let image_type = match &net.image_type {
            Some(p) => values(p, "image type embedding")?,
            None => Vec::new(),
        };
        let kernel = Self {
            d,
            n_heads,
            state_dim: net.state_enc.fc1.weight.val().dims()[0],
            tactile_dim: net.tactile_enc.as_ref().map_or(0, |m| m.fc1.weight.val().dims()[0]),
            image_dim: net.image_enc.as_ref().map_or(0, |m| m.fc1.weight.val().dims()[0]),
            state_enc: Mlp::from(&net.state_enc, "state encoder", precision)?,
            tactile_enc: net.tactile_enc.as_ref().map(|m| Mlp::from(m, "tactile encoder", precision)).transpose()?,
            image_enc,
            image_type,
            style_fc1: Dense::from(&net.style_fc1, "style token", WeightPrecision::F32)?,
            style_fc2: Dense::from(&net.style_fc2, "style token", WeightPrecision::F32)?,
            style_norm: Norm::from(&net.style_norm, "style token")?,
            style_base: values(&net.style_base, "style token")?,
            type_embed: values(&net.type_embed, "type embedding")?,
            layers: net.blocks.iter().map(|b| Layer::from(b, precision)).collect::<Result<_, _>>()?,
            head: Mlp {
                norm: Norm::from(&net.head_norm, "action head")?,
                fc1: Dense::from(&net.head_fc1, "action head", precision)?,
                fc2: Dense::from(&net.head_fc2, "action head", precision)?,
            },
        };
        Ok(kernel)
    }

    /// Tokens per time step: state, tactile (when the model reads it) and image features (when
    /// the model has them).
    pub fn tokens_per_step(&self) -> usize {
        1 + usize::from(self.tactile_enc.is_some()) + usize::from(self.image_enc.is_some())
    }

    pub fn style_dim(&self) -> usize {
        self.style_fc1.n_in
    }

    /// Bytes of weights a step reads (every layer, the step encoders and the action head).
    pub fn step_weight_bytes(&self) -> usize {
        let dense = |d: &Dense| d.bytes();
        let mlp = |m: &Mlp| dense(&m.fc1) + dense(&m.fc2);
        let layers: usize =
            self.layers.iter().map(|l| dense(&l.qkv) + dense(&l.out) + dense(&l.ff1) + dense(&l.ff2)).sum();
        layers
            + mlp(&self.state_enc)
            + self.tactile_enc.as_ref().map_or(0, mlp)
            + self.image_enc.as_ref().map_or(0, mlp)
            + mlp(&self.head)
    }

    /// Starts a rollout with style `z`: the cache holds the style token.
    pub fn start(&self, z: &[f32]) -> Result<KvCache, ModelError> {
        if z.len() != self.style_dim() {
            return Err(ModelError::Dimension { field: "z", expected: self.style_dim(), got: z.len() });
        }
        let d = self.d;
        let mut h = vec![0.0; d];
        self.style_fc1.apply(z, 1, &mut h);
        gelu_in_place(&mut h);
        let mut t = vec![0.0; d];
        self.style_fc2.apply(&h, 1, &mut t);
        let mut x = vec![0.0; d];
        self.style_norm.apply(&t, &mut x);
        for ((v, b), ty) in x.iter_mut().zip(&self.style_base).zip(&self.type_embed[..d]) {
            *v += b + ty;
        }
        let n = self.layers.len();
        let mut cache = KvCache {
            keys: vec![Vec::new(); n],
            values: vec![Vec::new(); n],
            steps: 0,
            scratch: Scratch {
                norm: vec![0.0; 3 * d],
                qkv: vec![0.0; 9 * d],
                attn: vec![0.0; 3 * d],
                proj: vec![0.0; 3 * d],
                ff: vec![0.0; 3 * self.layers.first().map_or(0, |l| l.ff1.n_out)],
                attention: AttnScratch::default(),
                mlp: [Vec::new(), Vec::new()],
            },
            d,
        };
        self.run_layers(&mut cache, &mut x, 1);
        Ok(cache)
    }

    /// Feeds one time step (normalised state and tactile, and image features when the model has
    /// them) and returns its normalised action.
    pub fn step(
        &self,
        cache: &mut KvCache,
        state: &[f32],
        tactile: &[f32],
        image: Option<&[f32]>,
    ) -> Result<Vec<f32>, ModelError> {
        if cache.d != self.d || cache.keys.len() != self.layers.len() {
            return Err(ModelError::Checkpoint("the cache was started by another policy kernel".into()));
        }
        let dims = [("state", state.len(), self.state_dim), ("tactile", tactile.len(), self.tactile_dim)];
        for (field, got, expected) in dims {
            if got != expected {
                return Err(ModelError::Dimension { field, expected, got });
            }
        }
        if let Some(img) = image {
            if self.image_enc.is_none() || img.len() != self.image_dim {
                return Err(ModelError::Dimension { field: "image", expected: self.image_dim, got: img.len() });
            }
        }
        let d = self.d;
        let k = self.tokens_per_step();
        let time = time_row(cache.steps, d);
        let mut x = vec![0.0; k * d];
        let buf = &mut cache.scratch.mlp;
        self.state_enc.apply(state, &mut x[..d], buf);
        // Token rows: state, then tactile when the model reads it, then image features.
        let mut types: [&[f32]; 3] = [&self.type_embed[d..2 * d], &[], &[]];
        let mut rows = 1;
        if let Some(enc) = &self.tactile_enc {
            enc.apply(tactile, &mut x[d..2 * d], buf);
            types[rows] = &self.type_embed[2 * d..3 * d];
            rows += 1;
        }
        if let Some(enc) = &self.image_enc {
            if let Some(img) = image {
                // Without features the token is its type and time embedding alone.
                enc.apply(img, &mut x[rows * d..(rows + 1) * d], buf);
            }
            types[rows] = &self.image_type;
        }
        for (row, ty) in x.chunks_exact_mut(d).zip(types) {
            for ((v, t), e) in row.iter_mut().zip(ty).zip(&time) {
                *v = *v + t + e;
            }
        }
        self.run_layers(cache, &mut x, k);
        cache.steps += 1;
        // The action comes from the step's state token.
        let mut a = vec![0.0; self.head.fc2.n_out];
        self.head.apply(&x[..d], &mut a, &mut cache.scratch.mlp);
        Ok(a)
    }

    /// Runs `rows` new tokens `x` ([rows][d]) through every layer, appending their keys and
    /// values. The new tokens attend to every cached token and to each other (one block). In the
    /// last layer only the first token's output is read, so the others stop at their keys and
    /// values.
    fn run_layers(&self, cache: &mut KvCache, x: &mut [f32], rows: usize) {
        let d = self.d;
        let last = self.layers.len().saturating_sub(1);
        let s = &mut cache.scratch;
        for (li, layer) in self.layers.iter().enumerate() {
            let norm = &mut s.norm[..rows * d];
            layer.ln1.apply(&x[..rows * d], norm);
            let qkv = &mut s.qkv[..rows * 3 * d];
            layer.qkv.apply(norm, rows, qkv);
            let (keys, vals) = (&mut cache.keys[li], &mut cache.values[li]);
            for r in 0..rows {
                let row = &qkv[r * 3 * d..(r + 1) * 3 * d];
                keys.extend_from_slice(&row[d..2 * d]);
                vals.extend_from_slice(&row[2 * d..]);
            }
            let live = if li == last { 1 } else { rows };
            let attn = &mut s.attn[..live * d];
            let context = Context { keys, values: vals, d, n_heads: self.n_heads };
            attend(&context, &qkv[..live * 3 * d], &mut s.attention, attn);
            let proj = &mut s.proj[..live * d];
            layer.out.apply(attn, live, proj);
            for (v, p) in x[..live * d].iter_mut().zip(proj.iter()) {
                *v += p;
            }
            let norm = &mut s.norm[..live * d];
            layer.ln2.apply(&x[..live * d], norm);
            let f = layer.ff1.n_out;
            let ff = &mut s.ff[..live * f];
            layer.ff1.apply(norm, live, ff);
            gelu_in_place(ff);
            let proj = &mut s.proj[..live * d];
            layer.ff2.apply(ff, live, proj);
            for (v, p) in x[..live * d].iter_mut().zip(proj.iter()) {
                *v += p;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::attention::*;
    use super::dense::*;
    use super::*;
    use crate::rows::dot;

    fn dense(n_in: usize, n_out: usize, precision: WeightPrecision) -> Dense {
        // A fixed pseudo-random fill: values of mixed sign and magnitude.
        let v = |k: usize| ((k * 2654435761) % 1000) as f32 / 250.0 - 2.0;
        let w: Vec<f32> = (0..n_in * n_out).map(v).collect();
        let b: Vec<f32> = (0..n_out).map(|k| v(k + 7)).collect();
        Dense::pack(&w, b, n_in, n_out, precision)
    }

    /// The products of `rows` rows by every variant this CPU runs, narrowest (portable) first.
    fn every_variant(d: &Dense, precision: WeightPrecision, x: &[f32], rows: usize) -> Vec<(Isa, Vec<f32>)> {
        Isa::available(precision)
            .into_iter()
            .map(|isa| {
                let mut out = vec![0.0; rows * d.n_out];
                match rows {
                    1 => matmul_with::<1>(isa, d, x, &mut out),
                    2 => matmul_with::<2>(isa, d, x, &mut out),
                    _ => matmul_with::<3>(isa, d, x, &mut out),
                }
                (isa, out)
            })
            .collect()
    }

    #[test]
    fn every_products_variant_is_bit_identical_to_the_portable_one_and_right() {
        // f16 weights: each within 2⁻¹¹ relative, so a sum of n_in products of |x| ≤ 1 and
        // |w| ≤ 2 is within n_in·2·2⁻¹¹ of the exact one; i8 weights within max|w|/254 = 2/254
        // absolute each.
        for precision in [WeightPrecision::F32, WeightPrecision::F16, WeightPrecision::I8] {
            let per_input = match precision {
                WeightPrecision::F32 => 0.0,
                WeightPrecision::F16 => 2.0 * 2.0f64.powi(-11),
                WeightPrecision::I8 => 2.0 / 254.0,
            };
            // Panel counts 1 to 8: every grouping and remainder of the vectorised loops.
            for (n_in, n_out) in [(7, 64), (40, 7), (33, 100), (256, 96), (20, 230), (5, 256)] {
                let d = dense(n_in, n_out, precision);
                let x: Vec<f32> = (0..3 * n_in).map(|k| (k as f32 * 0.37).sin()).collect();
                for rows in 1..=3 {
                    let variants = every_variant(&d, precision, &x, rows);
                    let (isa, portable_out) = &variants[0];
                    assert_eq!(*isa, Isa::Portable);
                    // Against the plain definition, in f64.
                    let v = |k: usize| ((k * 2654435761) % 1000) as f64 / 250.0 - 2.0;
                    let mut worst = 0.0f64;
                    for r in 0..rows {
                        for o in 0..n_out {
                            let exact: f64 =
                                v(o + 7) + (0..n_in).map(|i| x[r * n_in + i] as f64 * v(i * n_out + o)).sum::<f64>();
                            let err = (portable_out[r * n_out + o] as f64 - exact).abs();
                            assert!(err < 1e-3 * (1.0 + exact.abs()) + per_input * n_in as f64, "{precision}");
                            worst = worst.max(err);
                        }
                    }
                    if precision != WeightPrecision::F32 && n_in > 32 {
                        assert!(worst > 1e-4, "{precision} weights were not rounded");
                    }
                    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    for (isa, out) in &variants[1..] {
                        assert_eq!(bits(portable_out), bits(out), "{precision} {isa:?} {n_in}×{n_out}, {rows} rows");
                    }
                    let mut dispatched = vec![0.0; rows * n_out];
                    d.apply(&x, rows, &mut dispatched);
                    assert_eq!(bits(portable_out), bits(&dispatched), "{precision} {n_in}×{n_out}, {rows} rows");
                }
            }
        }
        let bytes = |p| dense(40, 7, p).bytes();
        assert_eq!(bytes(WeightPrecision::F16) * 2, bytes(WeightPrecision::F32));
        assert_eq!(bytes(WeightPrecision::I8), 40 * 32 + 32 * 4);
    }

    #[test]
    fn vectorised_attention_equals_the_portable_one_bit_for_bit() {
        // Heads of 64 (the vector paths), 24 (vector products, 24-wide sums) and 12 (portable
        // fallbacks); 21 cached tokens: two groups of eight keys and a remainder.
        for (d, heads) in [(256, 4), (48, 2), (48, 4)] {
            let tokens = 21;
            let v = |k: usize, s: f32| ((k * 2654435761) % 2000) as f32 / 1000.0 * s - s;
            let keys: Vec<f32> = (0..tokens * d).map(|k| v(k, 1.5)).collect();
            let values: Vec<f32> = (0..tokens * d).map(|k| v(k + 11, 2.0)).collect();
            let qkv: Vec<f32> = (0..2 * 3 * d).map(|k| v(k + 5, 3.0)).collect();
            let c = Context { keys: &keys, values: &values, d, n_heads: heads };
            let (mut a, mut b) = (vec![0.0; 2 * d], vec![1.0; 2 * d]);
            attend(&c, &qkv, &mut AttnScratch::default(), &mut a);
            attend_portable(&c, &qkv, &mut AttnScratch::default(), &mut b);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "d {d}, {heads} heads");
            // And the portable pass is attention: row 0, head 0 against its definition in f64.
            let dh = d / heads;
            let q: Vec<f64> = qkv[..dh].iter().map(|&x| x as f64 / (dh as f64).sqrt()).collect();
            let s: Vec<f64> = (0..tokens).map(|t| (0..dh).map(|i| q[i] * keys[t * d + i] as f64).sum()).collect();
            let m = s.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let z: f64 = s.iter().map(|x| (x - m).exp()).sum();
            for i in 0..dh {
                let want: f64 = (0..tokens).map(|t| (s[t] - m).exp() / z * values[t * d + i] as f64).sum();
                assert!((b[i] as f64 - want).abs() < 1e-5, "d {d} column {i}: {} vs {want}", b[i]);
            }
        }
    }

    #[test]
    fn a_non_finite_weight_is_refused_in_every_precision() {
        let device = burn::tensor::Device::default();
        let mut l = burn::nn::LinearConfig::new(3, 4).init(&device);
        assert!(Dense::from(&l, "layer", WeightPrecision::I8).is_ok());
        let mut w = vec![0.5f32; 12];
        w[5] = f32::NAN;
        l.weight = Param::from_tensor(Tensor::from_data(burn::tensor::TensorData::new(w, [3, 4]), &device));
        for precision in [WeightPrecision::F32, WeightPrecision::F16, WeightPrecision::I8] {
            let err = Dense::from(&l, "layer", precision).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(err.contains("layer") && err.contains("NaN"), "{precision}: {err}");
        }
    }

    #[test]
    fn the_explicit_avx2_dot_equals_the_portable_one_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            for n in 0..70 {
                let a: Vec<f32> = (0..n).map(|k| (k as f32 * 0.731).sin() * 3.0).collect();
                let b: Vec<f32> = (0..n).map(|k| (k as f32 * 1.37).cos()).collect();
                // SAFETY: the CPU has AVX2 (checked above).
                let v = unsafe { dot_avx2(&a, &b) };
                assert_eq!(v.to_bits(), dot(&a, &b).to_bits(), "length {n}");
            }
        }
    }
}
