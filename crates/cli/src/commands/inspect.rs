//! `tacstyle inspect DIR`: a dataset's episodes and per-style summary, or a checkpoint's
//! training, range, calibration and sweep.

use std::path::Path;

use anyhow::Result;

use super::demos::{dataset_task, print_summary, summarize};
use crate::ui::outln;

pub(crate) fn run(dir: &Path, json: bool) -> Result<()> {
    if dir.join(model::checkpoint::CONFIG_FILE).is_file() && dir.join(model::checkpoint::LATENTS_FILE).is_file() {
        return super::sweep::inspect_checkpoint(dir, json);
    }
    let ds = data::Dataset::read(dir)?;
    let task = dataset_task(&ds)?;
    if json {
        let episodes: Vec<serde_json::Value> = ds
            .episodes
            .iter()
            .map(|e| {
                serde_json::json!({
                    "episode_index": e.index,
                    "style_value": e.style_value,
                    "style_label": e.style_label,
                    "style_measured": e.style_measured,
                    "length": e.len(),
                    "tactile_summary": e.tactile_summary(task),
                })
            })
            .collect();
        let out = serde_json::json!({
            "task": ds.meta.task,
            "fps": ds.fps,
            "total_episodes": ds.episodes.len(),
            "total_frames": ds.total_frames(),
            "tactile_summary": task.tactile_summary_name(),
            "styles": summarize(&ds, task),
            "episodes": episodes,
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    print_summary(&ds, dir)?;
    outln!();
    outln!("{:>4} {:>8} {:>7} {:>10} {:>14}", "ep", "style", "length", "measured", "tactile N");
    for e in &ds.episodes {
        outln!(
            "{:>4} {:>8.3} {:>7} {:>10.4} {:>14.3}",
            e.index,
            e.style_value,
            e.len(),
            e.style_measured,
            e.tactile_summary(task)
        );
    }
    Ok(())
}
