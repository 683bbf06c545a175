//! The fused softmax and GELU against burn's own operations: values and gradients, on plain and
//! autodiff tensors, contiguous or not.

use burn::tensor::activation::{gelu, softmax};
use burn::tensor::{Device, Tensor, TensorData};
use model::fused;
use model::net::block_causal_mask;

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

fn max_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

/// Deterministic, irregular test data.
fn data(n: usize, scale: f32) -> Vec<f32> {
    (0..n).map(|i| scale * (((i * 2654435761) % 1000) as f32 / 500.0 - 1.0)).collect()
}

#[test]
fn masked_softmax_and_its_gradient_equal_burns_softmax_of_scores_plus_mask() {
    let device = Device::default().autodiff();
    let (b, h, steps) = (2, 3, 6);
    let s = 1 + 2 * steps;
    let mask = block_causal_mask(steps, &device);
    let x = data(b * h * s * s, 3.0);
    let weights = Tensor::<4>::from_data(TensorData::new(data(b * h * s * s, 1.0), [b, h, s, s]), &device);
    let run = |fused_op: bool| {
        let scores = Tensor::<4>::from_data(TensorData::new(x.clone(), [b, h, s, s]), &device).require_grad();
        let y = if fused_op {
            fused::masked_softmax(scores.clone(), mask.clone())
        } else {
            softmax(scores.clone() + mask.clone(), 3)
        };
        let loss = (y.clone() * weights.clone()).sum();
        let grads = loss.backward();
        (values(y), values(scores.grad(&grads).unwrap()))
    };
    let (y_f, g_f) = run(true);
    let (y_b, g_b) = run(false);
    assert!(max_diff(&y_f, &y_b) < 1e-6, "forward {}", max_diff(&y_f, &y_b));
    assert!(max_diff(&g_f, &g_b) < 1e-6, "gradient {}", max_diff(&g_f, &g_b));
    // Masked pairs get no weight and no gradient.
    let masked = (0..s * s).filter(|&i| i % s > 0 && i / s == 0).count();
    assert!(masked > 0);
    for i in 0..s * s {
        if i / s == 0 && i % s > 0 {
            assert!(y_f[i] < 1e-20 && g_f[i].abs() < 1e-20, "style token row, column {}", i % s);
        }
    }
}

#[test]
fn the_fused_ops_read_strided_tensors_and_work_without_autodiff() {
    let device = Device::default();
    let s = 9;
    let mask = Tensor::<4>::zeros([1, 1, s, s], &device);
    let x = Tensor::<4>::from_data(TensorData::new(data(2 * s * s, 2.0), [1, 2, s, s]), &device);
    let xt = x.clone().swap_dims(2, 3); // not contiguous
    let want = values(softmax(xt.clone(), 3));
    assert!(max_diff(&values(fused::masked_softmax(xt.clone(), mask)), &want) < 1e-6);
    let want = values(gelu(xt.clone()));
    assert!(max_diff(&values(fused::gelu(xt)), &want) < 1e-6);
}

#[test]
fn fused_gelu_and_its_gradient_equal_burns() {
    let device = Device::default().autodiff();
    let x = data(3 * 257, 6.0);
    let weights = Tensor::<2>::from_data(TensorData::new(data(3 * 257, 1.0), [3, 257]), &device);
    let run = |fused_op: bool| {
        let t = Tensor::<2>::from_data(TensorData::new(x.clone(), [3, 257]), &device).require_grad();
        let y = if fused_op { fused::gelu(t.clone()) } else { gelu(t.clone()) };
        let grads = (y.clone() * weights.clone()).sum().backward();
        (values(y), values(t.grad(&grads).unwrap()))
    };
    let (y_f, g_f) = run(true);
    let (y_b, g_b) = run(false);
    assert!(max_diff(&y_f, &y_b) < 2e-6, "forward {}", max_diff(&y_f, &y_b));
    assert!(max_diff(&g_f, &g_b) < 2e-6, "gradient {}", max_diff(&g_f, &g_b));
}
