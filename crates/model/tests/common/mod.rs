//! Helpers shared by the model's test binaries.

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::Tensor;
use model::Preset;
use model::TacStyleNet;

/// The default preset, shrunk for fast tests.
pub fn tiny(epochs: usize) -> Preset {
    let mut p = Preset::load("default").unwrap();
    p.model.d_model = 32;
    p.model.n_layers = 1;
    p.model.d_ff = 64;
    p.model.gru_hidden = 16;
    p.train.set_epochs(epochs);
    p.train.checkpoint_every = 2;
    p
}

/// Every parameter's values as bits, in visiting order.
pub fn net_values(net: &TacStyleNet) -> Vec<Vec<u32>> {
    struct All(Vec<Vec<u32>>);
    impl ModuleVisitor for All {
        fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
            let v = p.val().into_data().try_to_vec::<f32>().unwrap();
            self.0.push(v.iter().map(|x| x.to_bits()).collect());
        }
    }
    let mut all = All(Vec::new());
    net.visit(&mut all);
    all.0
}

/// burn's device random generator is process-global and parameters are initialised lazily, so
/// tests of one binary that build or train networks at the same time perturb each other's
/// random draws. Each such test holds this guard for its whole run.
pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}
