//! What a drawing of a scene needs from MuJoCo: where the arm, the cloth and any partner are, and
//! the topology of the cloth.

use std::sync::Arc;

use mujoco_rs::prelude::*;

use crate::arm::Arm;
use crate::env::SceneView;

/// The scene now: `arm`'s chain ending at site `grasp_site`, the flex vertices, and `partners`.
pub(crate) fn scene_view(
    arm: &Arm,
    data: &MjData<Arc<MjModel>>,
    grasp_site: usize,
    partners: Vec<[f64; 3]>,
) -> SceneView {
    SceneView { arm: arm.chain(data, data.site_xpos()[grasp_site]), cloth: data.flexvert_xpos().to_vec(), partners }
}

/// The edges of flex `flex` as pairs of its own vertex indices (the order of MuJoCo's
/// `flexvert_xpos` rows for a scene with one flex); empty for a flex that does not exist.
pub(crate) fn flex_edges(model: &MjModel, flex: usize) -> Vec<[usize; 2]> {
    let (Some(&start), Some(&count)) = (model.flex_edgeadr().get(flex), model.flex_edgenum().get(flex)) else {
        return Vec::new();
    };
    let edges = model.flex_edge();
    let (start, count) = (start.max(0) as usize, count.max(0) as usize);
    edges.iter().skip(start).take(count).map(|e| [e[0].max(0) as usize, e[1].max(0) as usize]).collect()
}
