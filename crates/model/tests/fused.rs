//! The fused softmax and GELU against burn's own operations: values and gradients, on plain and
//! autodiff tensors, contiguous or not.

use burn::tensor::activation::{gelu, softmax};
use burn::tensor::{Device, Tensor, TensorData};
use model::block_causal_mask;
use model::fused;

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

#[test]
fn seeded_dropout_keeps_its_fraction_scales_them_and_masks_the_gradient_alike() {
    // The only test of this binary that draws from the device's (process-global) generator.
    use burn::nn::DropoutConfig;
    let device = Device::default().autodiff();
    let module = DropoutConfig::new(0.25).init();
    let (rows, cols) = (64, 1000);
    let weights = Tensor::<2>::from_data(TensorData::new(data(rows * cols, 1.0), [rows, cols]), &device);
    let run = || {
        let x = Tensor::<2>::ones([rows, cols], &device).require_grad();
        let y = fused::dropout(&module, x.clone());
        let grads = (y.clone() * weights.clone()).sum().backward();
        (values(y), values(x.grad(&grads).unwrap()))
    };
    device.seed(7);
    let (y, g) = run();
    let dropped = y.iter().filter(|&&v| v == 0.0).count() as f64 / y.len() as f64;
    assert!((dropped - 0.25).abs() < 0.01, "dropped {dropped}");
    let w = data(rows * cols, 1.0);
    for i in 0..y.len() {
        assert!(y[i] == 0.0 || (y[i] - 1.0 / 0.75).abs() < 1e-6, "kept value {}", y[i]);
        let want = if y[i] == 0.0 { 0.0 } else { w[i] / 0.75 };
        assert!((g[i] - want).abs() < 1e-6, "gradient {i}: {} vs {want}", g[i]);
    }
    // Neighbouring elements are not correlated (a counter-based mask could stripe).
    let pairs = y.windows(2).filter(|p| (p[0] == 0.0) && (p[1] == 0.0)).count() as f64 / (y.len() - 1) as f64;
    assert!((pairs - 0.0625).abs() < 0.005, "adjacent dropped pairs {pairs}");
    // The device seed decides the masks; successive calls draw new ones.
    let (y_next, _) = run();
    assert_ne!(y, y_next);
    device.seed(7);
    assert_eq!(run().0, y);
    // Outside training (no autodiff) and at p = 0 it is the identity.
    let plain = Tensor::<2>::ones([2, 3], &Device::default());
    assert_eq!(values(fused::dropout(&module, plain)), vec![1.0; 6]);
    let none = DropoutConfig::new(0.0).init();
    assert_eq!(values(fused::dropout(&none, Tensor::<2>::ones([2, 3], &device))), vec![1.0; 6]);
}
