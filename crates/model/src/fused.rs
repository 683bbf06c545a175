//! Fused softmax, GELU and dropout: one pass over each row instead of burn's chain of
//! element-wise tensors (and, for dropout, a hashed mask instead of one generator draw per
//! element), with their own backward passes, and the row functions the inference kernel shares so
//! training and closed-loop steps compute the same activations.
//!
//! The row functions live in `rows` (shared with the kernel).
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

use crate::rows::*;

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
