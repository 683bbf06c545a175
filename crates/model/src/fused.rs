//! Fused softmax, GELU and dropout: one pass over each row instead of burn's chain of
//! element-wise tensors (and, for dropout, a hashed mask instead of one generator draw per
//! element), with their own backward passes, and the row functions the inference kernel shares so
//! training and closed-loop steps compute the same activations.
//!
//! The row functions are plain Rust the compiler vectorises; on x86-64 with AVX2 they are
//! compiled a second time for it and picked at run time. Neither copy uses fused multiply-add and
//! every sum runs over the same eight partial sums, so both give bit-identical results.
//!
//! The tensor operations are a burn backend extension: `Flex` runs the row functions on its
//! buffers and `Autodiff` records the fused backward. Tensors on any other backend (the `cuda`
//! feature) take burn's own operations (`masked_softmax` and `gelu` check the device).

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::ops::ActivationOps;
use burn::backend::tensor::FloatTensor;
use burn::backend::{backend_extension, Autodiff, Backend, Dispatch, DispatchDevice, Flex, TensorMetadata};
use burn::nn::Dropout;
use burn::tensor::{Device, Distribution, Int, Tensor, TensorData};

// ---------------------------------------------------------------------------------------------
// Row functions

/// `e^x` to about one ulp (Cephes' single-precision polynomial after a Cody–Waite reduction),
/// branch-free so loops over it vectorise. Exactly 0 below −87 (where `e^x` leaves the normal
/// range), `e^88` above 88 (only non-positive arguments occur here), NaN for NaN.
#[inline(always)]
pub(crate) fn exp(x: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0; // 1.5·2²³: adding it rounds to an integer
    const LN2_HI: f32 = 0.693_359_4; // few mantissa bits: n·LN2_HI is exact
    const LN2_LO: f32 = -2.121_944_4e-4;
    let xc = x.clamp(-87.0, 88.0); // NaN stays NaN
    let t = xc * std::f32::consts::LOG2_E + MAGIC;
    let n = t - MAGIC;
    let r = (xc - n * LN2_HI) - n * LN2_LO;
    let p = (((((1.987_569_1e-4 * r + 1.398_199_9e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r + 0.166_666_65)
        * r
        + 0.5)
        * (r * r)
        + r
        + 1.0;
    // n sits in the low mantissa bits of t; build 2ⁿ from it.
    let n_int = (t.to_bits() as i32).wrapping_sub(0x4B40_0000);
    let scale = f32::from_bits((n_int.wrapping_add(127) << 23) as u32);
    if x < -87.0 {
        0.0
    } else {
        p * scale
    }
}

/// `(1 + erf(x/√2), e^{−x²/2})`: GELU's doubled normal CDF and its unnormalised density.
/// erfc by Abramowitz & Stegun 7.1.26 (absolute error ≤ 1.5e-7), evaluated on |x| so the negative
/// side keeps its small values.
#[inline(always)]
fn gelu_parts(x: f32) -> (f32, f32) {
    const P: f32 = 0.327_591_1;
    const A: [f32; 5] = [0.254_829_6, -0.284_496_74, 1.421_413_8, -1.453_152, 1.061_405_4];
    let u = x * std::f32::consts::FRAC_1_SQRT_2;
    let a = if u < 0.0 { -u } else { u };
    let t = 1.0 / (1.0 + P * a);
    let e = exp(-(u * u));
    let q = t * (A[0] + t * (A[1] + t * (A[2] + t * (A[3] + t * A[4])))) * e;
    (if u >= 0.0 { 2.0 - q } else { q }, e)
}

/// 1/√(2π).
const FRAC_1_SQRT_2PI: f32 = 0.398_942_3;

/// Sum of `a[i]·b[i]` over eight partial sums, added pairwise at the end.
#[inline(always)]
pub(crate) fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for j in 0..8 {
            acc[j] += x[j] * y[j];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// Softmax of one row in place.
#[inline(always)]
pub(crate) fn softmax_row(row: &mut [f32]) {
    let mut m = [f32::NEG_INFINITY; 8];
    let chunks = row.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for j in 0..8 {
            m[j] = if c[j] > m[j] { c[j] } else { m[j] };
        }
    }
    let mut max = f32::NEG_INFINITY;
    for &v in m.iter().chain(rest) {
        max = if v > max { v } else { max };
    }
    // Separate passes: each is a plain element-wise loop the compiler vectorises.
    for v in row.iter_mut() {
        *v = exp(*v - max);
    }
    let mut acc = [0.0f32; 8];
    let chunks = row.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for j in 0..8 {
            acc[j] += c[j];
        }
    }
    let mut sum = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for &v in rest {
        sum += v;
    }
    for v in row.iter_mut() {
        *v /= sum;
    }
}

#[inline(always)]
fn gelu_in_place_body(x: &mut [f32]) {
    for v in x {
        let (c, _) = gelu_parts(*v);
        *v = 0.5 * *v * c;
    }
}

#[inline(always)]
fn add_rows(x: &[f32], bias: &[f32], out: &mut [f32]) {
    for ((o, &a), &b) in out.iter_mut().zip(x).zip(bias) {
        *o = a + b;
    }
}

#[inline(always)]
fn softmax_rows_body(x: &[f32], bias: &[f32], cols: usize, out: &mut [f32]) {
    // Row r of every [S_q, S_k] matrix gets row (r mod S_q) of the bias.
    for (o, xs) in out.chunks_exact_mut(bias.len()).zip(x.chunks_exact(bias.len())) {
        add_rows(xs, bias, o);
        for row in o.chunks_exact_mut(cols) {
            softmax_row(row);
        }
    }
}

#[inline(always)]
fn softmax_grad_body(y: &[f32], g: &[f32], cols: usize, out: &mut [f32]) {
    for ((o, y), g) in out.chunks_exact_mut(cols).zip(y.chunks_exact(cols)).zip(g.chunks_exact(cols)) {
        let d = dot(y, g);
        for ((o, &y), &g) in o.iter_mut().zip(y).zip(g) {
            *o = y * (g - d);
        }
    }
}

#[inline(always)]
fn gelu_body(x: &[f32], out: &mut [f32]) {
    for (o, &v) in out.iter_mut().zip(x) {
        let (c, _) = gelu_parts(v);
        *o = 0.5 * v * c;
    }
}

#[inline(always)]
fn gelu_grad_body(x: &[f32], g: &[f32], out: &mut [f32]) {
    for ((o, &v), &g) in out.iter_mut().zip(x).zip(g) {
        let (c, e) = gelu_parts(v);
        *o = g * (0.5 * c + v * e * FRAC_1_SQRT_2PI);
    }
}

/// Counter-based dropout mask: element `i` is kept when a 32-bit hash of (`seed`, `i`)
/// (MurmurHash3's finaliser) falls below `keep`·2²⁴ in its top 24 bits; kept elements are scaled
/// by `scale`. The same seed gives the same mask, for the forward pass and its backward.
#[inline(always)]
fn dropout_body(x: &[f32], threshold: u32, scale: f32, seed: u64, out: &mut [f32]) {
    let (lo, hi) = (seed as u32, (seed >> 32) as u32);
    for (i, (o, &v)) in out.iter_mut().zip(x).enumerate() {
        let mut h = (i as u32).wrapping_mul(0x9E37_79B9) ^ lo;
        h = h.wrapping_add(hi);
        h ^= h >> 16;
        h = h.wrapping_mul(0x85EB_CA6B);
        h ^= h >> 13;
        h = h.wrapping_mul(0xC2B2_AE35);
        h ^= h >> 16;
        *o = if (h >> 8) < threshold { v * scale } else { 0.0 };
    }
}

/// A row function compiled twice, for AVX2 and portable, picked at run time.
macro_rules! vectorised {
    ($(#[$m:meta])* $name:ident => $body:ident ($($arg:ident: $ty:ty),*)) => {
        $(#[$m])*
        pub(crate) fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) {
                    $body($($arg),*)
                }
                // SAFETY: the CPU has AVX2 (checked just above); the body is safe Rust.
                return unsafe { avx2($($arg),*) };
            }
            $body($($arg),*)
        }
    };
}

vectorised!(
    /// Softmax over rows of `cols` of `x + bias`, `bias` ([S_q, cols]) repeating every S_q rows.
    softmax_rows => softmax_rows_body(x: &[f32], bias: &[f32], cols: usize, out: &mut [f32])
);
vectorised!(
    /// Softmax's backward from its output `y`: `y ⊙ (g − Σ g ⊙ y)` per row of `cols`.
    softmax_grad => softmax_grad_body(y: &[f32], g: &[f32], cols: usize, out: &mut [f32])
);
vectorised!(
    /// GELU of every element.
    gelu_slice => gelu_body(x: &[f32], out: &mut [f32])
);
vectorised!(
    /// Dropout with the mask of `seed` (see `dropout_body`).
    dropout_slice => dropout_body(x: &[f32], threshold: u32, scale: f32, seed: u64, out: &mut [f32])
);
vectorised!(
    /// GELU of every element, in place.
    gelu_in_place => gelu_in_place_body(x: &mut [f32])
);
vectorised!(
    /// GELU's backward: `g ⊙ GELU'(x)`.
    gelu_grad => gelu_grad_body(x: &[f32], g: &[f32], out: &mut [f32])
);

// ---------------------------------------------------------------------------------------------
// The backend extension

/// Softmax of `scores + bias` from burn's operations (backends without the fused kernel).
fn softmax_composite<B: Backend>(scores: FloatTensor<B>, bias: FloatTensor<B>) -> FloatTensor<B> {
    let x = B::float_add(scores, bias);
    let dim = x.shape().num_dims() - 1;
    B::softmax(x, dim)
}

/// Softmax's backward from burn's operations.
fn softmax_grad_composite<B: Backend>(y: FloatTensor<B>, grad: FloatTensor<B>) -> FloatTensor<B> {
    let dim = y.shape().num_dims() - 1;
    let s = B::float_sum_dim(B::float_mul(grad.clone(), y.clone()), dim);
    B::float_mul(y, B::float_sub(grad, s))
}

/// Dropout with burn's Bernoulli mask (one generator draw per element).
fn dropout_composite<B: Backend>(x: FloatTensor<B>, keep: f32) -> FloatTensor<B> {
    let dtype = burn::backend::FloatDType::from(x.dtype());
    let mask = B::float_random(x.shape(), Distribution::Bernoulli(keep as f64), &x.device(), dtype);
    B::float_mul_scalar(B::float_mul(x, mask), (1.0 / keep).into())
}

/// The fused operations as backend methods. Default bodies compose burn's own operations.
#[backend_extension(Flex, Autodiff)]
pub trait FusedOps: Backend {
    /// Softmax over the last dimension of `scores + bias`; `bias` is [1, …, 1, S_q, S_k],
    /// broadcast over the leading dimensions, and receives no gradient.
    fn masked_softmax(scores: FloatTensor<Self>, bias: FloatTensor<Self>) -> FloatTensor<Self> {
        softmax_composite::<Self>(scores, bias)
    }

    /// `y ⊙ (g − Σ_last g ⊙ y)`.
    fn masked_softmax_backward(y: FloatTensor<Self>, grad: FloatTensor<Self>) -> FloatTensor<Self> {
        softmax_grad_composite::<Self>(y, grad)
    }

    /// GELU, erf form.
    fn gelu_exact(x: FloatTensor<Self>) -> FloatTensor<Self> {
        Self::gelu(x)
    }

    /// `g ⊙ GELU'(x)`.
    fn gelu_exact_backward(x: FloatTensor<Self>, grad: FloatTensor<Self>) -> FloatTensor<Self> {
        Self::gelu_backward(x, grad)
    }

    /// Zeroes each element with probability `1 − keep` (the mask a function of `seed`), scales
    /// the others by `1 / keep`. Its own backward: the same call on the gradient. The default
    /// draws burn's Bernoulli mask instead and ignores `seed` (it has no backward of its own, and
    /// the tensor API never routes autodiff tensors of other backends here).
    fn seeded_dropout(x: FloatTensor<Self>, keep: f32, seed: u64) -> FloatTensor<Self> {
        let _ = seed;
        dropout_composite::<Self>(x, keep)
    }
}

/// Runs `f` on the `f32` elements of `inputs` (made contiguous where they are not) and an output
/// buffer of the first input's size, returned as a tensor of its shape; None when an input is not
/// `f32`, for the caller's fallback to burn's operations.
fn map_f32<const N: usize>(
    inputs: [&FlexTensor; N],
    f: impl FnOnce([&[f32]; N], &[usize], &mut [f32]),
) -> Option<FlexTensor> {
    let owned: Vec<FlexTensor> =
        inputs.iter().map(|t| if t.as_slice::<f32>().is_some() { (*t).clone() } else { t.to_contiguous() }).collect();
    let mut slices = [&[][..]; N];
    for (s, t) in slices.iter_mut().zip(&owned) {
        *s = t.as_slice::<f32>()?;
    }
    let dims = owned.first()?.layout().shape().to_vec();
    let mut out = vec![0.0f32; slices[0].len()];
    f(slices, &dims, &mut out);
    Some(FlexTensor::from_data(TensorData::new(out, dims)))
}

impl FusedOps for Flex {
    fn masked_softmax(scores: FlexTensor, bias: FlexTensor) -> FlexTensor {
        let bdims = bias.layout().shape().to_vec();
        let fused = map_f32([&scores, &bias], |[xs, bs], dims, out| {
            let cols = dims.last().copied().unwrap_or(0);
            let rows_q = dims.len().checked_sub(2).map(|i| dims[i]).unwrap_or(1);
            assert!(
                bs.len() == rows_q * cols && bdims.last() == dims.last() && cols > 0 && xs.len() % bs.len() == 0,
                "masked_softmax: bias {bdims:?} does not broadcast over scores {dims:?}"
            );
            softmax_rows(xs, bs, cols, out);
        });
        fused.unwrap_or_else(|| softmax_composite::<Self>(scores, bias))
    }

    fn masked_softmax_backward(y: FlexTensor, grad: FlexTensor) -> FlexTensor {
        let fused = map_f32([&y, &grad], |[ys, gs], dims, out| {
            assert_eq!(ys.len(), gs.len(), "masked_softmax_backward: gradient of another shape");
            softmax_grad(ys, gs, dims.last().copied().unwrap_or(1).max(1), out);
        });
        fused.unwrap_or_else(|| softmax_grad_composite::<Self>(y, grad))
    }

    fn gelu_exact(x: FlexTensor) -> FlexTensor {
        map_f32([&x], |[xs], _, out| gelu_slice(xs, out)).unwrap_or_else(|| Self::gelu(x))
    }

    fn seeded_dropout(x: FlexTensor, keep: f32, seed: u64) -> FlexTensor {
        let threshold = (keep.clamp(0.0, 1.0) as f64 * (1u32 << 24) as f64).round() as u32;
        map_f32([&x], |[xs], _, out| dropout_slice(xs, threshold, 1.0 / keep, seed, out))
            .unwrap_or_else(|| dropout_composite::<Self>(x, keep))
    }

    fn gelu_exact_backward(x: FlexTensor, grad: FlexTensor) -> FlexTensor {
        let fused = map_f32([&x, &grad], |[xs, gs], _, out| {
            assert_eq!(xs.len(), gs.len(), "gelu_exact_backward: gradient of another shape");
            gelu_grad(xs, gs, out);
        });
        fused.unwrap_or_else(|| Self::gelu_backward(x, grad))
    }
}

/// The backward step of a one-input operation whose input gradient is `f(saved, output gradient)`,
/// `saved` being the tensor the forward pass kept (its input or its output).
struct SavedTensorBackward<B: Backend>(fn(FloatTensor<B>, FloatTensor<B>) -> FloatTensor<B>);

impl<B: Backend> std::fmt::Debug for SavedTensorBackward<B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SavedTensorBackward")
    }
}

impl<B: Backend> Backward<B, 1> for SavedTensorBackward<B> {
    type State = FloatTensor<B>;

    fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let [parent] = ops.parents;
        let grad = grads.consume::<B>(&ops.node);
        if let Some(node) = parent {
            grads.register::<B>(node.id, (self.0)(ops.state, grad));
        }
    }
}

impl<B: Backend + FusedOps, C: CheckpointStrategy> FusedOps for Autodiff<B, C> {
    fn seeded_dropout(x: FloatTensor<Self>, keep: f32, seed: u64) -> FloatTensor<Self> {
        #[derive(Debug)]
        struct DropoutBackward;

        impl<B: Backend + FusedOps> Backward<B, 1> for DropoutBackward {
            type State = (f32, u64); // keep, seed: the backward regenerates the mask

            fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
                let [parent] = ops.parents;
                let grad = grads.consume::<B>(&ops.node);
                let (keep, seed) = ops.state;
                if let Some(node) = parent {
                    grads.register::<B>(node.id, B::seeded_dropout(grad, keep, seed));
                }
            }
        }

        match DropoutBackward.prepare::<C>([x.node()]).compute_bound().stateful() {
            OpsKind::Tracked(prep) => prep.finish((keep, seed), B::seeded_dropout(x.into_primitive(), keep, seed)),
            OpsKind::UnTracked(prep) => prep.finish(B::seeded_dropout(x.into_primitive(), keep, seed)),
        }
    }

    fn masked_softmax(scores: FloatTensor<Self>, bias: FloatTensor<Self>) -> FloatTensor<Self> {
        let b = bias.into_primitive();
        // The backward reads the output.
        let step = SavedTensorBackward::<B>(B::masked_softmax_backward);
        match step.prepare::<C>([scores.node()]).compute_bound().stateful() {
            OpsKind::Tracked(prep) => {
                let y = B::masked_softmax(scores.into_primitive(), b);
                prep.finish(y.clone(), y)
            }
            OpsKind::UnTracked(prep) => prep.finish(B::masked_softmax(scores.into_primitive(), b)),
        }
    }

    fn gelu_exact(x: FloatTensor<Self>) -> FloatTensor<Self> {
        // The backward reads the input.
        let step = SavedTensorBackward::<B>(B::gelu_exact_backward);
        match step.prepare::<C>([x.node()]).compute_bound().stateful() {
            OpsKind::Tracked(prep) => {
                let input = x.into_primitive();
                prep.finish(input.clone(), B::gelu_exact(input))
            }
            OpsKind::UnTracked(prep) => prep.finish(B::gelu_exact(x.into_primitive())),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Tensor API

/// Whether tensors on `device` take the fused path: the `Flex` backend, with or without autodiff
/// (the extension is not implemented for the others, which use burn's operations).
fn fused_device(device: &Device) -> bool {
    matches!(device.clone().without_autodiff().as_dispatch(), DispatchDevice::Flex(_))
}

/// Softmax over the last dimension of `scores + bias` (`bias`: [1, 1, S_q, S_k], no gradient).
pub fn masked_softmax(scores: Tensor<4>, bias: Tensor<4>) -> Tensor<4> {
    if !fused_device(&scores.device()) {
        return burn::tensor::activation::softmax(scores + bias, 3);
    }
    Tensor::from_dispatch(<Dispatch as FusedOps>::masked_softmax(scores.into_dispatch(), bias.into_dispatch()))
}

/// burn's `Dropout::forward` with a counter-based mask: the same semantics (only on an autodiff
/// device, only while the module trains, kept values scaled by `1 / (1 − p)`), the mask drawn from
/// one 60-bit seed taken from the device's random generator instead of one generator draw per
/// element (which cost a quarter of a `reference` training step).
pub fn dropout<const D: usize>(module: &Dropout, x: Tensor<D>) -> Tensor<D> {
    if !module.training.is_enabled() || !x.device().is_autodiff() || module.prob == 0.0 {
        return x;
    }
    let device = x.device();
    if !fused_device(&device) {
        return module.forward(x);
    }
    // Two 30-bit draws (the device's integers may be 32-bit).
    let draw = Tensor::<1, Int>::random([2], Distribution::Uniform(0.0, 1_073_741_824.0), &device.without_autodiff());
    let seed = draw.into_data().iter::<i64>().fold(0u64, |acc, v| (acc << 30) ^ (v as u64));
    let keep = (1.0 - module.prob) as f32;
    Tensor::from_dispatch(<Dispatch as FusedOps>::seeded_dropout(x.into_dispatch(), keep, seed))
}

/// GELU (erf form).
pub fn gelu<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    if !fused_device(&x.device()) {
        return burn::tensor::activation::gelu(x);
    }
    Tensor::from_dispatch(<Dispatch as FusedOps>::gelu_exact(x.into_dispatch()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic spread of test values in [lo, hi].
    fn spread(n: usize, lo: f32, hi: f32) -> Vec<f32> {
        (0..n).map(|i| lo + (hi - lo) * ((i * 7919 % n) as f32 / (n - 1) as f32)).collect()
    }

    #[test]
    fn exp_is_within_two_ulp_and_handles_the_edges() {
        let mut worst = 0.0f64;
        for x in spread(20_011, -86.9, 10.0) {
            let want = (x as f64).exp();
            let got = exp(x) as f64;
            worst = worst.max(((got - want) / want).abs());
        }
        assert!(worst < 2.0 * f32::EPSILON as f64, "relative error {worst:e}");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-87.5), 0.0);
        assert_eq!(exp(-1e30), 0.0);
        assert_eq!(exp(f32::NEG_INFINITY), 0.0);
        assert!(exp(f32::NAN).is_nan());
    }

    #[test]
    fn gelu_and_its_gradient_match_the_erf_definition() {
        let xs = spread(4_001, -9.0, 9.0);
        let mut y = vec![0.0; xs.len()];
        gelu_slice(&xs, &mut y);
        let ones = vec![1.0; xs.len()];
        let mut dy = vec![0.0; xs.len()];
        gelu_grad(&xs, &ones, &mut dy);
        for ((&x, &y), &dy) in xs.iter().zip(&y).zip(&dy) {
            let xd = x as f64;
            let want = 0.5 * xd * (1.0 + libm::erf(xd / std::f64::consts::SQRT_2));
            assert!((y as f64 - want).abs() <= 2e-7 * xd.abs().max(1.0), "GELU({x}) = {y}, want {want}");
            let pdf = (-0.5 * xd * xd).exp() / (2.0 * std::f64::consts::PI).sqrt();
            let dwant = 0.5 * (1.0 + libm::erf(xd / std::f64::consts::SQRT_2)) + xd * pdf;
            assert!((dy as f64 - dwant).abs() <= 3e-7 * xd.abs().max(1.0), "GELU'({x}) = {dy}, want {dwant}");
        }
        let mut nan = [f32::NAN, 1.0];
        gelu_in_place(&mut nan);
        assert!(nan[0].is_nan() && (nan[1] - 0.841_344_7).abs() < 1e-6);
    }

    #[test]
    fn softmax_rows_add_the_bias_per_query_row_and_normalise() {
        // Two [3, 11] matrices (11: one 8-wide chunk and a remainder); the bias repeats per matrix.
        let (q, k) = (3, 11);
        let x = spread(2 * q * k, -4.0, 4.0);
        let bias: Vec<f32> = (0..q * k).map(|i| if i % k > i / k + 5 { crate::net::MASKED } else { 0.0 }).collect();
        let mut y = vec![0.0; x.len()];
        softmax_rows(&x, &bias, k, &mut y);
        for r in 0..2 * q {
            let row: Vec<f64> = (0..k).map(|j| (x[r * k + j] + bias[(r % q) * k + j]) as f64).collect();
            let max = row.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let sum: f64 = row.iter().map(|v| (v - max).exp()).sum();
            for j in 0..k {
                let want = (row[j] - max).exp() / sum;
                assert!((y[r * k + j] as f64 - want).abs() < 1e-7, "row {r} col {j}");
            }
        }
        // A NaN score poisons its row only.
        let mut bad = x.clone();
        bad[2] = f32::NAN;
        softmax_rows(&bad, &bias, k, &mut y);
        assert!(y[..k].iter().all(|v| v.is_nan()) && y[k..].iter().all(|v| v.is_finite()));
    }

    #[test]
    fn softmax_grad_matches_finite_differences() {
        let k = 13;
        let x = spread(k, -2.0, 2.0);
        let g = spread(k, -1.0, 1.5);
        let zero = vec![0.0; k];
        let mut y = vec![0.0; k];
        softmax_rows(&x, &zero, k, &mut y);
        let mut dx = vec![0.0; k];
        softmax_grad(&y, &g, k, &mut dx);
        let loss = |x: &[f32]| -> f64 {
            let mut y = vec![0.0; k];
            softmax_rows(x, &zero, k, &mut y);
            y.iter().zip(&g).map(|(a, b)| (*a as f64) * (*b as f64)).sum()
        };
        for i in 0..k {
            let h = 1e-2f32;
            let (mut p, mut m) = (x.clone(), x.clone());
            p[i] += h;
            m[i] -= h;
            let fd = (loss(&p) - loss(&m)) / (2.0 * h as f64);
            assert!((dx[i] as f64 - fd).abs() < 1e-4, "d/dx{i}: {} vs {fd}", dx[i]);
        }
    }

    #[test]
    fn the_vectorised_and_portable_row_functions_are_bit_identical() {
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let x = spread(3 * 37, -30.0, 12.0);
        let bias: Vec<f32> = spread(37, -3.0, 0.0);
        let (mut a, mut b) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        softmax_rows(&x, &bias, 37, &mut a);
        softmax_rows_body(&x, &bias, 37, &mut b);
        assert_eq!(bits(&a), bits(&b));
        let g = spread(x.len(), -1.0, 1.0);
        softmax_grad(&a, &g, 37, &mut b);
        let mut c = vec![0.0; x.len()];
        softmax_grad_body(&a, &g, 37, &mut c);
        assert_eq!(bits(&b), bits(&c));
        gelu_slice(&x, &mut a);
        gelu_body(&x, &mut b);
        assert_eq!(bits(&a), bits(&b));
        gelu_grad(&x, &g, &mut a);
        gelu_grad_body(&x, &g, &mut b);
        assert_eq!(bits(&a), bits(&b));
        dropout_slice(&x, 3 << 22, 4.0 / 3.0, 0x1234_5678_9abc, &mut a);
        dropout_body(&x, 3 << 22, 4.0 / 3.0, 0x1234_5678_9abc, &mut b);
        assert_eq!(bits(&a), bits(&b));
        assert!(a.contains(&0.0) && a.iter().any(|&v| v != 0.0));
    }

    #[test]
    fn dot_handles_remainders() {
        let a: Vec<f32> = (0..19).map(|k| k as f32).collect();
        let b: Vec<f32> = (0..19).map(|k| 1.0 - k as f32 * 0.5).collect();
        let exact: f32 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!((dot(&a, &b) - exact).abs() < 1e-3);
    }
}
