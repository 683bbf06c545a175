//! Timing helpers for `tacstyle bench train`: training steps and control steps on synthetic
//! inputs of the wiping task's dimensions (timings do not depend on the values).

use std::time::Instant;

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};
use rand::{Rng, SeedableRng};

use crate::config::Preset;
use crate::kernel::{PolicyKernel, WeightPrecision};
use crate::net::{block_causal_mask, TacStyleNet};
use crate::train::{losses, Batch};
use crate::ModelError;

pub struct Bench {
    preset: Preset,
    state_dim: usize,
    tactile_dim: usize,
    seed: u64,
}

fn random(rng: &mut impl Rng, shape: [usize; 3], device: &Device) -> Tensor<3> {
    let n = shape.iter().product();
    let v: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    Tensor::from_data(TensorData::new(v, shape), device)
}

impl Bench {
    pub fn new(preset: &Preset, state_dim: usize, tactile_dim: usize, seed: u64) -> Result<Self, ModelError> {
        preset.validate()?;
        Ok(Self { preset: preset.clone(), state_dim, tactile_dim, seed })
    }

    /// Mean wall time (ms) of one optimiser step (forward, backward, Adam) on a batch of
    /// `batch` sequences of `t` steps, after one warm-up step.
    pub fn train_step_ms(&self, t: usize, batch: usize, reps: usize) -> Result<f64, ModelError> {
        let device = Device::default().autodiff();
        device.seed(self.seed);
        let mut rng = rand::rngs::StdRng::seed_from_u64(self.seed);
        let mut net = TacStyleNet::new(&self.preset.model, self.state_dim, self.tactile_dim, &device);
        let mut optim = AdamConfig::new().init();
        let mask = block_causal_mask(t, &device);
        let mut total = 0.0;
        for rep in 0..=reps {
            let b = Batch {
                states: random(&mut rng, [batch, t, self.state_dim], &device),
                tactile: random(&mut rng, [batch, t, self.tactile_dim], &device),
                targets: random(&mut rng, [batch, t, self.state_dim], &device),
                distances: Tensor::ones([batch, batch], &device),
                axis_distances: None,
                cond: None,
            };
            let t0 = Instant::now();
            let (loss, _, _) =
                losses(&net, &b, &mask, self.preset.model.pad_len.min(t - 1), self.preset.train.lambda_prop, 0.0);
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(self.preset.train.lr, net, grads);
            // Reading a value forces the step to complete.
            let _ = net.log_beta.val().into_data();
            if rep > 0 {
                total += t0.elapsed().as_secs_f64() * 1e3;
            }
        }
        Ok(total / reps as f64)
    }

    /// Batch-1 latency of the control step after `history` steps: with the key/value cache
    /// (the incremental kernel, the 110th step of `10 × reps` rollouts) and with a full
    /// re-encoding of the history; and what streaming the step's weights alone costs.
    pub fn control_step_ms(&self, history: usize, reps: usize) -> Result<ControlStepTimes, ModelError> {
        let device = Device::default();
        device.seed(self.seed);
        let net = TacStyleNet::new(&self.preset.model, self.state_dim, self.tactile_dim, &device);
        let z = Tensor::<2>::zeros([1, self.preset.model.style_dim], &device);
        let z0 = vec![0.0f32; self.preset.model.style_dim];
        let runs = 10 * reps.max(1);
        let time_cached = |kernel: &PolicyKernel| -> Result<f64, ModelError> {
            let (s0, t0) = (vec![0.0f32; self.state_dim], vec![0.0f32; self.tactile_dim]);
            let mut total = 0.0;
            for _ in 0..runs {
                let mut cache = kernel.start(&z0)?;
                for _ in 0..history - 1 {
                    kernel.step(&mut cache, &s0, &t0, None)?;
                }
                let start = Instant::now();
                let a = kernel.step(&mut cache, &s0, &t0, None)?;
                std::hint::black_box(a);
                total += start.elapsed().as_secs_f64() * 1e3;
            }
            Ok(total / runs as f64)
        };
        let kernel = PolicyKernel::new(&net)?;
        let kernel_f16 = PolicyKernel::with_precision(&net, WeightPrecision::F16)?;
        let kernel_i8 = PolicyKernel::with_precision(&net, WeightPrecision::I8)?;
        let cached = time_cached(&kernel)?;
        let cached_f16 = time_cached(&kernel_f16)?;
        let cached_i8 = time_cached(&kernel_i8)?;
        let mask = block_causal_mask(history, &device);
        let mut full = 0.0;
        for _ in 0..reps {
            let s = Tensor::<3>::zeros([1, history, self.state_dim], &device);
            let t = Tensor::<3>::zeros([1, history, self.tactile_dim], &device);
            let t0 = Instant::now();
            let out = net.forward(s, t, z.clone(), &mask);
            let _ = out.narrow(1, history - 1, 1).into_data();
            full += t0.elapsed().as_secs_f64() * 1e3;
        }
        let weight_bytes = kernel.step_weight_bytes();
        Ok(ControlStepTimes {
            cached,
            cached_f16,
            cached_i8,
            full: full / reps as f64,
            weight_bytes,
            weight_bytes_f16: kernel_f16.step_weight_bytes(),
            weight_bytes_i8: kernel_i8.step_weight_bytes(),
            stream: stream_ms(weight_bytes, runs),
        })
    }
}

/// `Bench::control_step_ms`'s figures.
#[derive(Debug, Clone, Copy)]
pub struct ControlStepTimes {
    /// ms per step with the cache.
    pub cached: f64,
    /// The same with the kernel's weights in half precision (`WeightPrecision::F16`).
    pub cached_f16: f64,
    /// The same with 8-bit weights (`WeightPrecision::I8`).
    pub cached_i8: f64,
    /// ms per step re-encoding the whole history.
    pub full: f64,
    /// Bytes of weights one step reads.
    pub weight_bytes: usize,
    /// The same with half-precision weights.
    pub weight_bytes_f16: usize,
    /// The same with 8-bit weights and their per-column scales.
    pub weight_bytes_i8: usize,
    /// ms to read that many bytes from memory once (fastest of the runs): the floor of a batch-1
    /// step, whose weights do not fit in the core's cache.
    pub stream: f64,
}

fn stream_ms(bytes: usize, runs: usize) -> f64 {
    let v = vec![1.0f32; bytes / 4];
    let mut best = f64::INFINITY;
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        let mut acc = [0.0f32; 16];
        for c in v.chunks_exact(16) {
            for (a, x) in acc.iter_mut().zip(c) {
                *a += x;
            }
        }
        std::hint::black_box(acc);
        best = best.min(start.elapsed().as_secs_f64() * 1e3);
    }
    best
}
