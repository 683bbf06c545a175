//! The optional image-feature slot of the policy network. In its own test binary: it draws
//! from the device's shared random generator, which the bit-reproducibility tests must not share
//! (within `training.rs` the tests take `common::serial()` for the same reason).

mod common;

use burn::tensor::{Device, Tensor};
use common::{net_values, tiny};
use model::block_causal_mask;

#[test]
fn the_image_slot_costs_nothing_when_absent_and_is_used_when_present() {
    let _serial = common::serial();
    use burn::tensor::{Distribution, TensorData};
    let device = Device::default();
    let plain = tiny(1);
    let mut with_images = tiny(1);
    with_images.model.image_dim = 4;
    let a = model::init_network(&plain, 7, 3, 11, &device);
    let b = model::init_network(&with_images, 7, 3, 11, &device);
    // Absent: two tokens per step, and not a single extra (or different) parameter.
    assert_eq!(a.tokens_per_step(), 2);
    assert_eq!(b.tokens_per_step(), 3);
    // The slot adds exactly its encoder (LayerNorm, two Linear layers: 6 tensors) and its type
    // embedding; without it the network is the one it always was (the code path is skipped).
    let (va, vb) = (net_values(&a), net_values(&b));
    assert_eq!(vb.len(), va.len() + 7);
    let mask2 = block_causal_mask(5, &device);
    assert_eq!(mask2.dims(), [1, 1, 11, 11], "1 + 2L tokens without images");

    // Present: the incremental kernel equals the full block-causal pass, and the image changes the
    // action.
    let l = 6;
    let states = Tensor::<3>::random([1, l, 7], Distribution::Normal(0.0, 1.0), &device);
    let tactile = Tensor::<3>::random([1, l, 3], Distribution::Normal(0.0, 1.0), &device);
    let images = Tensor::<3>::random([1, l, 4], Distribution::Normal(0.0, 1.0), &device);
    let z = Tensor::<2>::from_data(TensorData::new(vec![0.3f32], [1, 1]), &device);
    let mask = model::block_causal_mask_k(l, 3, &device);
    let full = b.forward_with_images(states.clone(), tactile.clone(), Some(images.clone()), z.clone(), &mask);
    let full = full.into_data().try_to_vec::<f32>().unwrap();
    let kernel = model::PolicyKernel::new(&b).unwrap();
    assert_eq!(kernel.tokens_per_step(), 3);
    let rows = |t: Tensor<3>| t.into_data().try_to_vec::<f32>().unwrap();
    let (sv, tv, iv) = (rows(states.clone()), rows(tactile.clone()), rows(images.clone()));
    let mut cache = kernel.start(&[0.3]).unwrap();
    for t in 0..l {
        let step = kernel
            .step(&mut cache, &sv[t * 7..(t + 1) * 7], &tv[t * 3..(t + 1) * 3], Some(&iv[t * 4..(t + 1) * 4]))
            .unwrap();
        for (k, v) in step.iter().enumerate() {
            assert!((v - full[t * 7 + k]).abs() < 1e-4, "step {t}");
        }
    }
    // The plain model's kernel refuses image features.
    let plain_kernel = model::PolicyKernel::new(&a).unwrap();
    let mut c = plain_kernel.start(&[0.3]).unwrap();
    assert!(plain_kernel.step(&mut c, &sv[..7], &tv[..3], Some(&iv[..4])).is_err());
    let other = b.forward_with_images(states, tactile, Some(images.mul_scalar(-1.0)), z, &mask);
    let other = other.into_data().try_to_vec::<f32>().unwrap();
    assert!(full.iter().zip(&other).any(|(x, y)| (x - y).abs() > 1e-4), "the image features must reach the actions");
}
