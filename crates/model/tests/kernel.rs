//! The incremental kernel against the network's full block-causal pass. In its own test binary:
//! it draws from burn's process-global random generator (see `common::serial`).

#[allow(dead_code)]
mod common;

use burn::tensor::{Device, Distribution, Tensor, TensorData};
use model::block_causal_mask;
use model::PolicyKernel;

fn rows(t: Tensor<3>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

#[test]
fn every_incremental_step_equals_the_full_pass_on_an_odd_shaped_network() {
    let _serial = common::serial();
    let device = Device::default();
    let mut preset = common::tiny(1);
    // Widths that fill neither the 32-column weight panels nor the 8-wide dot products, several
    // layers (the last one skips the tactile token's feed-forward) and heads.
    preset.model.d_model = 40;
    preset.model.n_heads = 4;
    preset.model.n_layers = 3;
    preset.model.d_ff = 72;
    let (ds, dt, l) = (7, 3, 12);
    let net = model::init_network(&preset, ds, dt, 5, &device);
    let kernel = PolicyKernel::new(&net).unwrap();
    let states = Tensor::<3>::random([1, l, ds], Distribution::Normal(0.0, 1.0), &device);
    let tactile = Tensor::<3>::random([1, l, dt], Distribution::Normal(0.0, 1.0), &device);
    for z in [-0.8f32, 0.4] {
        let zt = Tensor::<2>::from_data(TensorData::new(vec![z], [1, 1]), &device);
        let full = rows(net.forward(states.clone(), tactile.clone(), zt, &block_causal_mask(l, &device)));
        let (sv, tv) = (rows(states.clone()), rows(tactile.clone()));
        let mut cache = kernel.start(&[z]).unwrap();
        assert_eq!(cache.tokens(), 1, "the style token");
        let mut worst = 0.0f32;
        for t in 0..l {
            let a = kernel.step(&mut cache, &sv[t * ds..(t + 1) * ds], &tv[t * dt..(t + 1) * dt], None).unwrap();
            assert_eq!(a.len(), ds);
            for (k, v) in a.iter().enumerate() {
                worst = worst.max((v - full[t * ds + k]).abs());
            }
        }
        assert!(worst < 1e-5, "z {z}: largest difference {worst}");
        assert_eq!(cache.tokens(), 1 + 2 * l);
        assert_eq!(cache.steps(), l);
    }
    // Wrong sizes are errors, not panics.
    let mut cache = kernel.start(&[0.0]).unwrap();
    assert!(matches!(kernel.start(&[0.0, 1.0]), Err(model::ModelError::Dimension { field: "z", .. })));
    assert!(matches!(
        kernel.step(&mut cache, &[0.0; 6], &[0.0; 3], None),
        Err(model::ModelError::Dimension { field: "state", .. })
    ));
    assert!(matches!(
        kernel.step(&mut cache, &[0.0; 7], &[0.0; 4], None),
        Err(model::ModelError::Dimension { field: "tactile", .. })
    ));
    assert_eq!(cache.steps(), 0, "a refused step leaves the cache as it was");
    // A cache belongs to the kernel that started it.
    let mut wider = preset.clone();
    wider.model.d_model = 48;
    let other = PolicyKernel::new(&model::init_network(&wider, ds, dt, 5, &device)).unwrap();
    assert!(matches!(other.step(&mut cache, &[0.0; 7], &[0.0; 3], None), Err(model::ModelError::Checkpoint(_))));
}

#[test]
fn a_policy_without_tactile_readings_has_one_token_per_step_and_the_kernel_still_equals_the_full_pass() {
    let _serial = common::serial();
    let device = Device::default();
    let preset = common::tiny(1);
    let (ds, l) = (7, 9);
    let net = model::init_network(&preset, ds, 0, 5, &device);
    let with = model::init_network(&preset, ds, 3, 5, &device);
    assert_eq!((net.tokens_per_step(), with.tokens_per_step()), (1, 2));
    use burn::module::Module;
    assert!(net.num_params() < with.num_params(), "no tactile encoder");
    let kernel = PolicyKernel::new(&net).unwrap();
    assert_eq!(kernel.tokens_per_step(), 1);
    let states = Tensor::<3>::random([1, l, ds], Distribution::Normal(0.0, 1.0), &device);
    let none = Tensor::<3>::from_data(TensorData::new(Vec::<f32>::new(), [1, l, 0]), &device);
    let zt = Tensor::<2>::from_data(TensorData::new(vec![0.3f32], [1, 1]), &device);
    let mask = model::block_causal_mask_k(l, 1, &device);
    let full = rows(net.forward(states.clone(), none, zt, &mask));
    let sv = rows(states);
    let mut cache = kernel.start(&[0.3]).unwrap();
    let mut worst = 0.0f32;
    for t in 0..l {
        let a = kernel.step(&mut cache, &sv[t * ds..(t + 1) * ds], &[], None).unwrap();
        for (k, v) in a.iter().enumerate() {
            worst = worst.max((v - full[t * ds + k]).abs());
        }
    }
    assert!(worst < 1e-5, "largest difference {worst}");
    assert_eq!(cache.tokens(), 1 + l);
    // Readings given to it are a size error at the kernel (the runner drops them first).
    assert!(matches!(
        kernel.step(&mut cache, &sv[..ds], &[0.0; 3], None),
        Err(model::ModelError::Dimension { field: "tactile", .. })
    ));
}
