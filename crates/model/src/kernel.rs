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

use burn::module::Param;
use burn::nn::{LayerNorm, Linear};
use burn::tensor::Tensor;

use crate::fused::{dot, gelu_in_place, softmax_row};
use crate::net::{time_row, Block, InputMlp, TacStyleNet};
use crate::ModelError;

/// burn's `LayerNormConfig` default, which the network uses.
const LN_EPS: f32 = 1e-5;

fn values<const D: usize>(p: &Param<Tensor<D>>, what: &str) -> Result<Vec<f32>, ModelError> {
    p.val().into_data().try_to_vec::<f32>().map_err(|e| ModelError::Checkpoint(format!("{what}: {e:?}")))
}

/// Output columns per packed panel: four AVX registers per token row.
const PANEL: usize = 32;

/// How the kernel stores the weights of its matrix products (biases, norms and embeddings stay
/// `f32`; every sum is `f32` either way).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WeightPrecision {
    /// The trained weights as they are.
    #[default]
    F32,
    /// Rounded to IEEE half precision (11 significant bits): half the bytes a step streams, at a
    /// relative error of at most 2⁻¹¹ per weight. Its products accumulate with fused
    /// multiply-adds (software ones, slow, on a CPU without FMA).
    F16,
}

impl std::str::FromStr for WeightPrecision {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "f32" => Ok(Self::F32),
            "f16" => Ok(Self::F16),
            other => Err(format!("weight precision `{other}`: expected f32 or f16")),
        }
    }
}

impl std::fmt::Display for WeightPrecision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::F32 => "f32",
            Self::F16 => "f16",
        })
    }
}

/// Packed weights in either precision ([panel][in][PANEL], zero-padded).
enum Packed {
    F32(Vec<f32>),
    /// IEEE half-precision bit patterns.
    F16(Vec<u16>),
}

/// A weight element the portable products read, and how its products accumulate: `f32` weights
/// as a product then a sum (the default kernel's sums do not depend on the CPU having FMA), `f16`
/// weights fused (`mul_add`, as their vectorised path, which requires FMA).
trait Weight: Copy {
    fn accumulate(self, acc: f32, x: f32) -> f32;
}

impl Weight for f32 {
    #[inline(always)]
    fn accumulate(self, acc: f32, x: f32) -> f32 {
        acc + x * self
    }
}

impl Weight for u16 {
    #[inline(always)]
    fn accumulate(self, acc: f32, x: f32) -> f32 {
        x.mul_add(half::f16::from_bits(self).to_f32(), acc)
    }
}

/// x·W + b, with burn's `Linear` weight [in][out] repacked into panels of `PANEL` output columns
/// ([panel][in][PANEL], zero-padded), so that a step streams the weights once, contiguously,
/// while the partial sums of up to three token rows stay in registers.
struct Dense {
    packed: Packed,
    b: Vec<f32>,
    n_in: usize,
    n_out: usize,
}

impl Dense {
    fn from(l: &Linear, what: &str, precision: WeightPrecision) -> Result<Self, ModelError> {
        let [n_in, n_out] = l.weight.val().dims();
        let w = values(&l.weight, what)?;
        let b = match &l.bias {
            Some(b) => values(b, what)?,
            None => vec![0.0; n_out],
        };
        Ok(Self::pack(&w, b, n_in, n_out, precision))
    }

    /// From W [in][out] and the bias.
    fn pack(w: &[f32], b: Vec<f32>, n_in: usize, n_out: usize, precision: WeightPrecision) -> Self {
        let panels = n_out.div_ceil(PANEL);
        let mut packed = vec![0.0; panels * n_in * PANEL];
        for p in 0..panels {
            for i in 0..n_in {
                for j in 0..PANEL.min(n_out - p * PANEL) {
                    packed[(p * n_in + i) * PANEL + j] = w[i * n_out + p * PANEL + j];
                }
            }
        }
        let packed = match precision {
            WeightPrecision::F32 => Packed::F32(packed),
            WeightPrecision::F16 => Packed::F16(packed.iter().map(|&v| half::f16::from_f32(v).to_bits()).collect()),
        };
        Self { packed, b, n_in, n_out }
    }

    fn bytes(&self) -> usize {
        match &self.packed {
            Packed::F32(w) => w.len() * 4,
            Packed::F16(w) => w.len() * 2,
        }
    }

    /// `rows` (at most 3) input rows of `n_in` values → `rows` output rows of `n_out` values.
    fn apply(&self, x: &[f32], rows: usize, out: &mut [f32]) {
        match rows {
            1 => matmul::<1>(self, x, out),
            2 => matmul::<2>(self, x, out),
            _ => matmul::<3>(self, x, out),
        }
    }
}

#[inline(always)]
fn matmul_body<const R: usize, W: Weight>(d: &Dense, packed: &[W], x: &[f32], out: &mut [f32]) {
    let (n_in, n_out) = (d.n_in, d.n_out);
    for (p, panel) in packed.chunks_exact(n_in * PANEL).enumerate() {
        let cols = PANEL.min(n_out - p * PANEL);
        let mut acc = [[0.0f32; PANEL]; R];
        for row in acc.iter_mut() {
            row[..cols].copy_from_slice(&d.b[p * PANEL..p * PANEL + cols]);
        }
        for (i, w) in panel.chunks_exact(PANEL).enumerate() {
            for (r, row) in acc.iter_mut().enumerate() {
                let xv = x[r * n_in + i];
                for (a, &wv) in row.iter_mut().zip(w) {
                    *a = wv.accumulate(*a, xv);
                }
            }
        }
        for (r, row) in acc.iter().enumerate() {
            out[r * n_out + p * PANEL..r * n_out + p * PANEL + cols].copy_from_slice(&row[..cols]);
        }
    }
}

/// The same sums as `matmul_body`, in the same order, eight columns per instruction; `$load`
/// reads eight weights as `f32`, `$acc(acc, x, w)` accumulates as `Weight::accumulate` does.
macro_rules! matmul_simd {
    ($(#[$m:meta])* $name:ident, $elem:ty, $features:literal, $load:expr, $acc:expr) => {
        $(#[$m])*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name<const R: usize>(d: &Dense, packed: &[$elem], x: &[f32], out: &mut [f32]) {
            use std::arch::x86_64::{_mm256_loadu_ps, _mm256_set1_ps, _mm256_storeu_ps};
            let load = $load;
            let accumulate = $acc;
            let (n_in, n_out) = (d.n_in, d.n_out);
            for (p, panel) in packed.chunks_exact(n_in * PANEL).enumerate() {
                let cols = PANEL.min(n_out - p * PANEL);
                let mut buf = [0.0f32; PANEL];
                buf[..cols].copy_from_slice(&d.b[p * PANEL..p * PANEL + cols]);
                let b = buf.as_ptr();
                let mut acc = [[
                    _mm256_loadu_ps(b),
                    _mm256_loadu_ps(b.add(8)),
                    _mm256_loadu_ps(b.add(16)),
                    _mm256_loadu_ps(b.add(24)),
                ]; R];
                let w = panel.as_ptr();
                for i in 0..n_in {
                    let wi = w.add(i * PANEL);
                    let ws = [load(wi), load(wi.add(8)), load(wi.add(16)), load(wi.add(24))];
                    for (r, a) in acc.iter_mut().enumerate() {
                        let xv = _mm256_set1_ps(*x.get_unchecked(r * n_in + i));
                        for (aj, &wj) in a.iter_mut().zip(&ws) {
                            *aj = accumulate(*aj, xv, wj);
                        }
                    }
                }
                for (r, a) in acc.iter().enumerate() {
                    for (j, &aj) in a.iter().enumerate() {
                        _mm256_storeu_ps(buf.as_mut_ptr().add(8 * j), aj);
                    }
                    out[r * n_out + p * PANEL..r * n_out + p * PANEL + cols].copy_from_slice(&buf[..cols]);
                }
            }
        }
    };
}

matmul_simd!(
    /// # Safety
    /// The CPU must have AVX2, `x` must hold `R * n_in` values, `out` `R * n_out` and `packed`
    /// whole panels.
    matmul_avx2_f32,
    f32,
    "avx2",
    |p: *const f32| unsafe { _mm256_loadu_ps(p) },
    |a, x, w| std::arch::x86_64::_mm256_add_ps(a, std::arch::x86_64::_mm256_mul_ps(x, w))
);
matmul_simd!(
    /// # Safety
    /// As `matmul_avx2_f32`, and the CPU must have F16C and FMA.
    matmul_avx2_f16,
    u16,
    "avx2,f16c,fma",
    |p: *const u16| unsafe {
        std::arch::x86_64::_mm256_cvtph_ps(std::arch::x86_64::_mm_loadu_si128(p as *const std::arch::x86_64::__m128i))
    },
    |a, x, w| std::arch::x86_64::_mm256_fmadd_ps(x, w, a)
);

fn matmul<const R: usize>(d: &Dense, x: &[f32], out: &mut [f32]) {
    assert!(x.len() >= R * d.n_in && out.len() >= R * d.n_out, "kernel buffers too small");
    match &d.packed {
        Packed::F32(w) => {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above); the buffers' sizes were asserted
                // and `pack` writes whole panels.
                return unsafe { matmul_avx2_f32::<R>(d, w, x, out) };
            }
            matmul_body::<R, f32>(d, w, x, out)
        }
        Packed::F16(w) => {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("f16c")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: as above, and the CPU has F16C and FMA.
                return unsafe { matmul_avx2_f16::<R>(d, w, x, out) };
            }
            matmul_body::<R, u16>(d, w, x, out)
        }
    }
}

/// One layer's cached keys and values ([token][d] each), as attention reads them.
struct Context<'a> {
    keys: &'a [f32],
    values: &'a [f32],
    d: usize,
    n_heads: usize,
}

/// Attention's work buffers: one score per cached token, one scaled query head.
#[derive(Default)]
struct AttnScratch {
    scores: Vec<f32>,
    query: Vec<f32>,
}

/// Attention of the query rows in `qkv` ([row][q | k | v], 3d each) over every cached token,
/// heads side by side; writes [row][d] into `out`.
#[inline(always)]
fn attend_body(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32], dot: impl Fn(&[f32], &[f32]) -> f32) {
    let (d, dh) = (c.d, c.d / c.n_heads);
    let scale = 1.0 / (dh as f32).sqrt();
    w.scores.resize(c.keys.len() / d, 0.0);
    out.fill(0.0);
    for (row, o) in qkv.chunks_exact(3 * d).zip(out.chunks_exact_mut(d)) {
        for h in 0..c.n_heads {
            let head = h * dh..(h + 1) * dh;
            // As the full pass: q is scaled before the products.
            w.query.clear();
            w.query.extend(row[head.clone()].iter().map(|v| v * scale));
            for (sc, k) in w.scores.iter_mut().zip(c.keys.chunks_exact(d)) {
                *sc = dot(&w.query, &k[head.clone()]);
            }
            softmax_row(&mut w.scores);
            let oh = &mut o[head.clone()];
            for (&p, v) in w.scores.iter().zip(c.values.chunks_exact(d)) {
                for (x, &vv) in oh.iter_mut().zip(&v[head.clone()]) {
                    *x += p * vv;
                }
            }
        }
    }
}

/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn attend_avx2(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32]) {
    // SAFETY: the CPU has AVX2 (this function's contract).
    attend_body(c, qkv, w, out, |a, b| unsafe { dot_avx2(a, b) })
}

/// `fused::dot` with explicit AVX2 (the compiler's version of that loop shuffles lanes through
/// 128-bit registers): the same eight partial sums, the same pairwise reduction.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn dot_avx2(a: &[f32], b: &[f32]) -> f32 {
    use std::arch::x86_64::*;
    let n = a.len().min(b.len());
    let mut acc = _mm256_setzero_ps();
    let mut i = 0;
    while i + 8 <= n {
        let x = _mm256_loadu_ps(a.as_ptr().add(i));
        let y = _mm256_loadu_ps(b.as_ptr().add(i));
        acc = _mm256_add_ps(acc, _mm256_mul_ps(x, y));
        i += 8;
    }
    // [a0+a4, a1+a5, a2+a6, a3+a7], then (a0+a4)+(a1+a5) and (a2+a6)+(a3+a7), then their sum.
    let t = _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps::<1>(acc));
    let t = _mm_hadd_ps(t, t);
    let t = _mm_hadd_ps(t, t);
    let mut s = _mm_cvtss_f32(t);
    while i < n {
        s += a[i] * b[i];
        i += 1;
    }
    s
}

/// `attend_body`, vectorised where the CPU allows; the sums are the same in either case.
fn attend(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above); the body is safe Rust.
        return unsafe { attend_avx2(c, qkv, w, out) };
    }
    attend_body(c, qkv, w, out, dot)
}

struct Norm {
    gamma: Vec<f32>,
    beta: Vec<f32>,
}

impl Norm {
    fn from(l: &LayerNorm, what: &str) -> Result<Self, ModelError> {
        let gamma = values(&l.gamma, what)?;
        let beta = match &l.beta {
            Some(b) => values(b, what)?,
            None => vec![0.0; gamma.len()],
        };
        Ok(Self { gamma, beta })
    }

    /// Normalises each row of `x` into `out`.
    fn apply(&self, x: &[f32], out: &mut [f32]) {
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
struct Mlp {
    norm: Norm,
    fc1: Dense,
    fc2: Dense,
}

impl Mlp {
    fn from(m: &InputMlp, what: &str, precision: WeightPrecision) -> Result<Self, ModelError> {
        Ok(Self {
            norm: Norm::from(&m.norm, what)?,
            fc1: Dense::from(&m.fc1, what, precision)?,
            fc2: Dense::from(&m.fc2, what, precision)?,
        })
    }

    /// `buf` holds the normalised input and the hidden layer between calls (no allocation once
    /// they have grown).
    fn apply(&self, x: &[f32], out: &mut [f32], buf: &mut [Vec<f32>; 2]) {
        let [n, h] = buf;
        n.resize(x.len(), 0.0);
        self.norm.apply(x, n);
        h.resize(self.fc1.n_out, 0.0);
        self.fc1.apply(n, 1, h);
        gelu_in_place(h);
        self.fc2.apply(h, 1, out);
    }
}

struct Layer {
    ln1: Norm,
    qkv: Dense,
    out: Dense,
    ln2: Norm,
    ff1: Dense,
    ff2: Dense,
}

impl Layer {
    fn from(b: &Block, precision: WeightPrecision) -> Result<Self, ModelError> {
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

/// The keys and values of every token fed so far, per layer ([token][d_model] each), and the
/// work buffers of a step.
pub struct KvCache {
    keys: Vec<Vec<f32>>,
    values: Vec<Vec<f32>>,
    steps: usize,
    scratch: Scratch,
    d: usize,
}

#[derive(Default)]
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
    tactile_enc: Mlp,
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
            tactile_dim: net.tactile_enc.fc1.weight.val().dims()[0],
            image_dim: net.image_enc.as_ref().map_or(0, |m| m.fc1.weight.val().dims()[0]),
            state_enc: Mlp::from(&net.state_enc, "state encoder", precision)?,
            tactile_enc: Mlp::from(&net.tactile_enc, "tactile encoder", precision)?,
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

    /// Tokens per time step: state and tactile, plus image features when the model has them.
    pub fn tokens_per_step(&self) -> usize {
        if self.image_enc.is_some() {
            3
        } else {
            2
        }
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
            + mlp(&self.tactile_enc)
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
        self.tactile_enc.apply(tactile, &mut x[d..2 * d], buf);
        if let (Some(enc), Some(img)) = (&self.image_enc, image) {
            // Without features the token is its type and time embedding alone.
            enc.apply(img, &mut x[2 * d..], buf);
        }
        for (j, row) in x.chunks_exact_mut(d).enumerate() {
            let ty: &[f32] = if j < 2 { &self.type_embed[(j + 1) * d..(j + 2) * d] } else { &self.image_type };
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
    use super::*;

    fn dense(n_in: usize, n_out: usize, precision: WeightPrecision) -> Dense {
        // A fixed pseudo-random fill: values of mixed sign and magnitude.
        let v = |k: usize| ((k * 2654435761) % 1000) as f32 / 250.0 - 2.0;
        let w: Vec<f32> = (0..n_in * n_out).map(v).collect();
        let b: Vec<f32> = (0..n_out).map(|k| v(k + 7)).collect();
        Dense::pack(&w, b, n_in, n_out, precision)
    }

    fn portable<const R: usize>(d: &Dense, x: &[f32], out: &mut [f32]) {
        match &d.packed {
            Packed::F32(w) => matmul_body::<R, f32>(d, w, x, out),
            Packed::F16(w) => matmul_body::<R, u16>(d, w, x, out),
        }
    }

    #[test]
    fn the_vectorised_and_portable_products_are_bit_identical_and_right() {
        // f16 weights: each within 2⁻¹¹ relative, so a sum of n_in products of |x| ≤ 1 and
        // |w| ≤ 2 is within n_in·2·2⁻¹¹ of the exact one.
        for precision in [WeightPrecision::F32, WeightPrecision::F16] {
            let rel = match precision {
                WeightPrecision::F32 => 0.0,
                WeightPrecision::F16 => 2.0f64.powi(-11),
            };
            for (n_in, n_out) in [(7, 64), (40, 7), (33, 100), (256, 96)] {
                let d = dense(n_in, n_out, precision);
                let x: Vec<f32> = (0..3 * n_in).map(|k| (k as f32 * 0.37).sin()).collect();
                for rows in 1..=3 {
                    let mut portable_out = vec![0.0; rows * n_out];
                    match rows {
                        1 => portable::<1>(&d, &x, &mut portable_out),
                        2 => portable::<2>(&d, &x, &mut portable_out),
                        _ => portable::<3>(&d, &x, &mut portable_out),
                    }
                    // Against the plain definition, in f64.
                    let v = |k: usize| ((k * 2654435761) % 1000) as f64 / 250.0 - 2.0;
                    let mut worst = 0.0f64;
                    for r in 0..rows {
                        for o in 0..n_out {
                            let exact: f64 =
                                v(o + 7) + (0..n_in).map(|i| x[r * n_in + i] as f64 * v(i * n_out + o)).sum::<f64>();
                            let err = (portable_out[r * n_out + o] as f64 - exact).abs();
                            assert!(err < 1e-3 * (1.0 + exact.abs()) + rel * 2.0 * n_in as f64, "{precision}");
                            worst = worst.max(err);
                        }
                    }
                    if precision == WeightPrecision::F16 && n_in > 32 {
                        assert!(worst > 1e-4, "f16 weights were not rounded");
                    }
                    let mut dispatched = vec![0.0; rows * n_out];
                    d.apply(&x, rows, &mut dispatched);
                    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&portable_out), bits(&dispatched), "{precision} {n_in}×{n_out}, {rows} rows");
                }
            }
        }
        assert_eq!(dense(40, 7, WeightPrecision::F16).bytes() * 2, dense(40, 7, WeightPrecision::F32).bytes());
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
