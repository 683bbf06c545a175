//! `tacstyle inspect DIR`: a dataset's episodes and per-style summary, or a checkpoint's
//! training, range, calibration and sweep.

use std::path::Path;

use anyhow::Result;

use super::demos::{dataset_task, print_summary, summarize};
use crate::ui::outln;

pub(crate) fn run(dir: &Path, json: bool) -> Result<()> {
    if dir.join(model::CONFIG_FILE).is_file() && dir.join(model::LATENTS_FILE).is_file() {
        return super::sweep::inspect_checkpoint(dir, json);
    }
    let ours = data::is_own_layout(dir);
    if !ours && dir.join(data::INFO_PATH).is_file() {
        return foreign(dir, json);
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
            "task": base::task_name(ds.meta.task),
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

/// A dataset recorded elsewhere (no TacStyle metadata): its features, episodes and task
/// sentences, read as `train --style-from task` would read it.
fn foreign(dir: &Path, json: bool) -> Result<()> {
    let info: serde_json::Value = serde_json::from_slice(&data::read_regular(&dir.join(data::INFO_PATH))?)?;
    let features: Vec<(String, String, serde_json::Value)> = info
        .get("features")
        .and_then(|f| f.as_object())
        .map(|f| {
            f.iter()
                .map(|(k, v)| {
                    (k.clone(), v.get("dtype").and_then(|d| d.as_str()).unwrap_or("").to_string(), v["shape"].clone())
                })
                .collect()
        })
        .unwrap_or_default();
    // Train's default reads each episode's `style_value` column (a dataset of ours that lerobot's
    // tools rewrote keeps those columns but not our metadata); without it, the task sentences.
    let by_column = data::open(dir, &data::ForeignOptions::default());
    let styles_from_columns = by_column.is_ok();
    let read = by_column
        .or_else(|_| data::open(dir, &data::ForeignOptions { style: data::StyleSource::Task, ..Default::default() }));
    let mut tasks: Vec<(String, usize, usize)> = Vec::new();
    if let Ok(ds) = &read {
        for e in &ds.episodes {
            match tasks.iter_mut().find(|t| t.0 == e.style_label) {
                Some(t) => {
                    t.1 += 1;
                    t.2 += e.len();
                }
                None => tasks.push((e.style_label.clone(), 1, e.len())),
            }
        }
    }
    if json {
        let v = serde_json::json!({
            "layout": "lerobot v3, no TacStyle metadata",
            "features": features.iter().map(|(k, d, s)| serde_json::json!({"name": k, "dtype": d, "shape": s})).collect::<Vec<_>>(),
            "total_episodes": read.as_ref().map(|d| d.episodes.len()).ok(),
            "total_frames": read.as_ref().map(|d| d.total_frames()).ok(),
            "tasks": tasks.iter().map(|(t, n, f)| serde_json::json!({"task": t, "episodes": n, "frames": f})).collect::<Vec<_>>(),
            "trainable": read.as_ref().err().map(|e| e.to_string()).unwrap_or_else(|| if styles_from_columns {
                "yes, styles from the episodes' style_value column (or --style-from task / --style-file / --style-column)".into()
            } else {
                "yes, with --style-from task (or --style-file / --style-column)".into()
            }),
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    outln!("{}: a LeRobot v3 dataset without TacStyle metadata (fps {})", dir.display(), info["fps"]);
    outln!("features:");
    for (k, d, s) in &features {
        outln!("  {k:<28} {d:<8} {s}");
    }
    match &read {
        Ok(ds) => {
            outln!(
                "{} episodes, {} frames; {}:",
                ds.episodes.len(),
                ds.total_frames(),
                if styles_from_columns { "styles (style_label, or the style_value)" } else { "task sentences" }
            );
            for (t, n, f) in &tasks {
                outln!("  {n:>4} episodes {f:>7} frames  {}", crate::ui::untrusted(t));
            }
            outln!(
                "training would use {} [{}] and {} [{}], styles from {}; add --task wipe|fold to roll out in simulation",
                ds.keys.state,
                ds.names.state.len(),
                ds.keys.tactile.as_deref().unwrap_or("no tactile feature"),
                ds.names.tactile.len(),
                if styles_from_columns {
                    "the episodes' style_value column (train's default), or --style-from task / --style-file / --style-column"
                } else {
                    "the task sentences (--style-from task), or --style-file / --style-column"
                }
            );
            let action = features.iter().any(|(k, _, s)| {
                k == data::ACTION && s.as_array().is_some_and(|s| s.len() == 1 && s[0] == ds.names.state.len())
            });
            outln!(
                "the policy learns {}{}",
                ds.keys.action.describe(),
                if action {
                    "; --action-key action --action-kind absolute|delta learns the recorded action instead"
                } else {
                    ""
                }
            );
        }
        Err(e) => outln!("not trainable as it is: {e}"),
    }
    Ok(())
}
