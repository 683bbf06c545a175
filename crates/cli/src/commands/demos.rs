//! `tacstyle demos wipe|fold`: scripted demonstrations written as a LeRobot v3 dataset, and the
//! per-style summary it prints (also used by `inspect`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use serde::{Deserialize, Serialize};
use sim::{FoldDemoConfig, FoldDemonstrator, FoldSceneConfig, WipeDemoConfig, WipeDemonstrator, WipeSceneConfig};

use crate::ui::{outln, progress};

#[derive(Subcommand)]
pub(crate) enum DemosTask {
    /// The wiping task: five heights, six demonstrations each by default.
    Wipe(DemosArgs),
    /// The folding task: tightness 0.0, 0.5 and 1.0, five demonstrations each by default.
    Fold(DemosArgs),
}

#[derive(Args)]
pub(crate) struct DemosArgs {
    /// Output dataset folder.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Demonstrations per style (default from the config: wipe 6, fold 5).
    #[arg(long)]
    pub per_style: Option<usize>,
    /// TOML file with [scene] and [demo] tables overriding the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Replace an existing dataset folder.
    #[arg(long)]
    pub overwrite: bool,
    /// Each episode's task sentence (`meta/tasks.parquet`, the `task` a lerobot policy reads):
    /// `task`, the task's own sentence for every style; `style`, the style's preference label
    /// ("wipe the surface with firm pressure"), or the task's sentence with the style's values
    /// where the built-in labels have none, so a language-conditioned policy sees the style;
    /// `annotation`, the style's labels in turn, one per demonstration, as an annotator writes a
    /// paraphrase for each (the baselines' training labels).
    #[arg(long, value_enum, default_value_t = TaskText::Task)]
    pub task_text: TaskText,
}

/// What an episode's task sentence says.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum TaskText {
    /// The task's sentence, the same for every style.
    #[default]
    Task,
    /// The style's preference label.
    Style,
    /// The style's labels in turn, one per demonstration.
    Annotation,
}

/// Gives each episode the task sentence `text` asks for (`TaskText::Style`: its style's first
/// built-in preference label, `TaskText::Annotation`: the style's labels in turn over its
/// episodes; else the task's sentence with the style's label in brackets).
pub(crate) fn set_task_text(ds: &mut data::Dataset, text: TaskText) -> Result<()> {
    if text == TaskText::Task {
        return Ok(());
    }
    let task = dataset_task(ds)?;
    let labels = reason::Labels::builtin();
    let one_style = ds.meta.style_axes.is_empty();
    // Episodes of each style seen so far (by the style value's bits).
    let mut seen: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    for e in &mut ds.episodes {
        let of_style = if one_style { labels.for_style(task.name(), e.style_value, 1e-6) } else { Vec::new() };
        let k = seen.entry(e.style_value.to_bits()).or_insert(0);
        let label = match text {
            TaskText::Annotation if !of_style.is_empty() => Some(of_style[*k % of_style.len()]),
            _ => of_style.first().copied(),
        };
        *k += 1;
        e.task = match label {
            Some(l) => l.to_string(),
            None => format!("{} ({})", task.description(), e.style_label),
        };
    }
    Ok(())
}

/// `[scene]` and `[demo]` of a wiping config file.
#[derive(Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub(crate) struct WipeConfigFile {
    pub scene: WipeSceneConfig,
    pub demo: WipeDemoConfig,
}

/// `[scene]` and `[demo]` of a folding config file.
#[derive(Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub(crate) struct FoldConfigFile {
    pub scene: FoldSceneConfig,
    pub demo: FoldDemoConfig,
}

pub(crate) fn load_config<T: Default + serde::de::DeserializeOwned>(path: Option<&Path>) -> Result<T> {
    let Some(path) = path else {
        return Ok(T::default());
    };
    let text = std::fs::read_to_string(path).with_context(|| format!("reading config {}", path.display()))?;
    toml::from_str(&text).with_context(|| format!("parsing config {}", path.display()))
}

pub(crate) fn generate_wipe(
    cfg: &WipeConfigFile,
    seed: u64,
    out: &Path,
    overwrite: bool,
    text: TaskText,
) -> Result<data::Dataset> {
    let demonstrator = WipeDemonstrator::new(cfg.demo.clone());
    let total = demonstrator.total();
    write_demos(total, seed, out, overwrite, text, |p| demonstrator.generate(&cfg.scene, seed, p))
}

pub(crate) fn generate_fold(
    cfg: &FoldConfigFile,
    seed: u64,
    out: &Path,
    overwrite: bool,
    text: TaskText,
) -> Result<data::Dataset> {
    let demonstrator = FoldDemonstrator::new(cfg.demo.clone());
    let total = cfg.demo.levels.len() * cfg.demo.per_style;
    write_demos(total, seed, out, overwrite, text, |p| demonstrator.generate(&cfg.scene, seed, p))
}

/// Runs a demonstrator (with a progress bar over `total` episodes) and writes the dataset.
pub(crate) fn write_demos(
    total: usize,
    seed: u64,
    out: &Path,
    overwrite: bool,
    text: TaskText,
    generate: impl FnOnce(&mut dyn FnMut(usize, usize)) -> Result<Vec<sim::Recording>, sim::SimError>,
) -> Result<data::Dataset> {
    data::Dataset::check_output(out, overwrite)?;
    let bar = progress(total, "demonstrations");
    let t0 = Instant::now();
    let recordings = generate(&mut |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    tracing::info!(episodes = recordings.len(), seconds = t0.elapsed().as_secs_f64(), "generated");
    let mut dataset = data::dataset_from_recordings(&recordings, seed)?;
    set_task_text(&mut dataset, text)?;
    dataset.write(out, overwrite).with_context(|| format!("writing dataset {}", out.display()))?;
    Ok(dataset)
}

/// Per-style summary rows: style value, label, episodes, mean length, mean measured style, the
/// task's tactile summary (`sim::Task::tactile_summary`) and the mean normal force over whole
/// episodes.
#[derive(Serialize)]
pub(crate) struct StyleSummary {
    pub style_value: f64,
    pub label: String,
    pub episodes: usize,
    pub mean_length: f64,
    pub mean_measured_style: f64,
    pub tactile_summary: f64,
    pub mean_tactile_normal_episode: f64,
    /// The task sentence of the style's episodes (`demos --task-text style` gives each style its
    /// own; the first episode's where they differ), and how many different ones they have.
    pub task: String,
    pub task_sentences: usize,
    /// Per style axis of a dataset over several styles: what was asked and the mean measured.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<AxisSummary>,
}

#[derive(Serialize)]
pub(crate) struct AxisSummary {
    pub name: String,
    pub unit: String,
    pub value: f64,
    pub mean_measured: f64,
}

/// The dataset's task (datasets store its name).
pub(crate) fn dataset_task(ds: &data::Dataset) -> Result<sim::Task> {
    ds.meta.task.ok_or_else(|| anyhow::anyhow!("the dataset names no simulated task"))
}

pub(crate) fn episode_normal(task: sim::Task, e: &data::Episode) -> f64 {
    if e.tactile.is_empty() {
        return 0.0;
    }
    let rows = e.tactile.iter().map(|r| task.frame_normal(&r.iter().map(|&v| v as f64).collect::<Vec<_>>()));
    rows.sum::<f64>() / e.tactile.len() as f64
}

/// One row per demonstrated style: episodes of the same style value and label (a dataset over
/// two styles has one row per (height, speed) cell), in increasing style value.
pub(crate) fn summarize(ds: &data::Dataset, task: sim::Task) -> Vec<StyleSummary> {
    // total_cmp: every style value (even a NaN one) finds its own episodes.
    let same = |e: &data::Episode, (v, l): &(f64, &str)| e.style_value.total_cmp(v).is_eq() && e.style_label == *l;
    let mut styles: Vec<(f64, &str)> = Vec::new();
    for e in &ds.episodes {
        if !styles.iter().any(|s| same(e, s)) {
            styles.push((e.style_value, e.style_label.as_str()));
        }
    }
    styles.sort_by(|a, b| a.0.total_cmp(&b.0));
    styles
        .iter()
        .map(|s| {
            let eps: Vec<&data::Episode> = ds.episodes.iter().filter(|e| same(e, s)).collect();
            let n = eps.len() as f64;
            let axes = ds
                .meta
                .style_axes
                .iter()
                .enumerate()
                .map(|(a, info)| AxisSummary {
                    name: info.name.clone(),
                    unit: info.unit.clone(),
                    value: eps.first().and_then(|e| e.axes.get(a)).map_or(f64::NAN, |x| x.value),
                    mean_measured: eps.iter().filter_map(|e| e.axes.get(a)).map(|x| x.measured).sum::<f64>() / n,
                })
                .collect();
            StyleSummary {
                style_value: s.0,
                label: s.1.to_string(),
                axes,
                episodes: eps.len(),
                mean_length: eps.iter().map(|e| e.len() as f64).sum::<f64>() / n,
                mean_measured_style: eps.iter().map(|e| e.style_measured).sum::<f64>() / n,
                tactile_summary: eps.iter().map(|e| e.tactile_summary(task)).sum::<f64>() / n,
                mean_tactile_normal_episode: eps.iter().map(|e| episode_normal(task, e)).sum::<f64>() / n,
                task: eps.first().map(|e| e.task.clone()).unwrap_or_default(),
                task_sentences: eps.iter().map(|e| e.task.as_str()).collect::<std::collections::BTreeSet<_>>().len(),
            }
        })
        .collect()
}

pub(crate) fn print_summary(ds: &data::Dataset, dir: &Path) -> Result<()> {
    let task = dataset_task(ds)?;
    outln!(
        "{}: task {}, {} episodes, {} frames at {} Hz, style unit {}",
        dir.display(),
        base::task_name(ds.meta.task),
        ds.episodes.len(),
        ds.total_frames(),
        ds.fps,
        ds.meta.style_unit
    );
    outln!("tactile summary: {}", task.tactile_summary_name());
    if !ds.meta.style_axes.is_empty() {
        let axes: Vec<String> = ds.meta.style_axes.iter().map(|a| format!("{} ({})", a.name, a.unit)).collect();
        outln!("style axes: {} (per style: asked → mean measured)", axes.join(", "));
    }
    let rows = summarize(ds, task);
    let w = rows.iter().map(|s| s.label.chars().count()).max().unwrap_or(0).max(18);
    outln!(
        "{:>8}  {:<w$} {:>4} {:>7} {:>10} {:>14} {:>14}",
        "style",
        "label",
        "eps",
        "length",
        "measured",
        "tactile N",
        "normal all N"
    );
    for s in &rows {
        outln!(
            "{:>8.3}  {:<w$} {:>4} {:>7.1} {:>10.4} {:>14.3} {:>14.3}",
            s.style_value,
            s.label,
            s.episodes,
            s.mean_length,
            s.mean_measured_style,
            s.tactile_summary,
            s.mean_tactile_normal_episode
        );
        if !s.axes.is_empty() {
            let axes: Vec<String> = s
                .axes
                .iter()
                .map(|a| format!("{} {:.3} → {:.4} {}", a.name, a.value, a.mean_measured, a.unit))
                .collect();
            outln!("{:>10}{}", "", axes.join(", "));
        }
    }
    // Task sentences that tell the styles apart (`--task-text style`): each style's.
    if rows.iter().any(|s| s.task != rows[0].task || s.task_sentences > 1) {
        outln!("task sentences:");
        for s in &rows {
            let others = match s.task_sentences {
                0 | 1 => String::new(),
                2 => " (and 1 other sentence)".to_string(),
                n => format!(" (and {} other sentences)", n - 1),
            };
            outln!("{:>8.3}  {}{others}", s.style_value, s.task);
        }
    }
    Ok(())
}

/// Runs `demos wipe|fold`.
pub(crate) fn run(task: DemosTask) -> Result<()> {
    match task {
        DemosTask::Wipe(args) => {
            let mut cfg: WipeConfigFile = load_config(args.config.as_deref())?;
            if let Some(k) = args.per_style {
                cfg.demo.per_style = k;
            }
            let ds = generate_wipe(&cfg, args.seed, &args.out, args.overwrite, args.task_text)?;
            print_summary(&ds, &args.out)
        }
        DemosTask::Fold(args) => {
            let mut cfg: FoldConfigFile = load_config(args.config.as_deref())?;
            if let Some(k) = args.per_style {
                cfg.demo.per_style = k;
            }
            let ds = generate_fold(&cfg, args.seed, &args.out, args.overwrite, args.task_text)?;
            print_summary(&ds, &args.out)
        }
    }
}
