//! `tacstyle ask`, `tacstyle chat` and `tacstyle eval`: the reasoner flags and the wiring from
//! prompts to decisions to rollouts.

use crate::ui::{outln, untrusted};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use reason::{BuiltinReasoner, Conversation, Labels, OpenAiConfig, OpenAiReasoner, Reasoner};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ReasonerKind {
    /// Deterministic, offline (the default).
    Builtin,
    /// Any OpenAI-compatible chat-completions server.
    Openai,
}

/// Which reasoner, and how to reach an LLM server.
#[derive(Args, Clone, Debug)]
pub struct ReasonerArgs {
    #[arg(long, value_enum, default_value = "builtin")]
    pub reasoner: ReasonerKind,
    /// Base URL of the chat-completions API (OpenAI: https://api.openai.com/v1, Ollama:
    /// http://localhost:11434/v1, vLLM: http://localhost:8000/v1, llama.cpp server: http://localhost:8080/v1).
    #[arg(long, default_value = "https://api.openai.com/v1")]
    pub base_url: String,
    /// Model name on that server.
    #[arg(long, default_value = "gpt-4o-mini")]
    pub model: String,
    /// Environment variable holding the API key (none needed for local servers).
    #[arg(long, default_value = "OPENAI_API_KEY")]
    pub api_key_env: String,
    /// Seconds allowed per request.
    #[arg(long, default_value_t = 30.0)]
    pub llm_timeout: f64,
    /// Retries for timeouts, refused connections, 429 and 5xx.
    #[arg(long, default_value_t = 2)]
    pub llm_retries: u32,
    /// Preference-label file (JSON lines {task, style, label}); default: the shipped crates/reason/prompts/labels.jsonl.
    #[arg(long)]
    pub labels: Option<PathBuf>,
    /// `auto`: reason on the checkpoint's calibrated style axis when it has one (`sweep.json`);
    /// `none`: the paper's linear use of [z_min, z_max].
    #[arg(long, value_enum, default_value = "auto")]
    pub calibration: CalibrationArg,
    /// Text-encoder folder: the built-in reasoner's last resort for prompts with no word it
    /// knows, and the baselines' encoder (default: $TACSTYLE_TEXT_ENCODER or
    /// .deps/text-encoder/all-MiniLM-L6-v2).
    #[arg(long)]
    pub text_encoder: Option<PathBuf>,
    /// The built-in reasoner without its text-similarity fallback.
    #[arg(long)]
    pub no_text_fallback: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CalibrationArg {
    Auto,
    None,
}

impl CalibrationArg {
    pub fn choice(self) -> eval::experiment::CalibrationChoice {
        match self {
            Self::Auto => eval::experiment::CalibrationChoice::Auto,
            Self::None => eval::experiment::CalibrationChoice::None,
        }
    }
}

impl ReasonerArgs {
    pub fn build(&self) -> Result<Box<dyn Reasoner + Send + Sync>> {
        match self.reasoner {
            ReasonerKind::Builtin => {
                let r = BuiltinReasoner::default();
                if self.no_text_fallback {
                    return Ok(Box::new(r));
                }
                let fallback = eval::embedder::LazyTextEncoder::new(self.text_encoder.clone());
                Ok(Box::new(r.with_fallback(std::sync::Arc::new(fallback))))
            }
            ReasonerKind::Openai => {
                if !(self.llm_timeout.is_finite() && self.llm_timeout > 0.0 && self.llm_timeout <= 3600.0) {
                    bail!("--llm-timeout must be a number of seconds in (0, 3600], got {}", self.llm_timeout);
                }
                let mut config = OpenAiConfig::new(&self.base_url, &self.model);
                config.api_key = std::env::var(&self.api_key_env).ok().filter(|k| !k.trim().is_empty());
                if config.api_key.is_none() && self.base_url.contains("api.openai.com") {
                    bail!(
                        "the OpenAI API needs a key: set {} (or name another variable with --api-key-env)",
                        self.api_key_env
                    );
                }
                config.timeout = Duration::from_secs_f64(self.llm_timeout);
                config.max_retries = self.llm_retries;
                Ok(Box::new(OpenAiReasoner::new(config)))
            }
        }
    }

    pub fn labels(&self) -> Result<Labels> {
        match &self.labels {
            Some(p) => Ok(Labels::read(p)?),
            None => Ok(Labels::builtin()),
        }
    }
}

#[derive(Args)]
pub struct AskArgs {
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// The request; it may start with a dash ("- a bit firmer").
    #[arg(long, allow_hyphen_values = true)]
    pub prompt: String,
    /// The previous z, for relative prompts ("a bit more gently than before"); for a latent
    /// over several named styles one value per axis, comma-separated ("0.12,-0.4").
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    pub z_prev: Vec<f64>,
    #[command(flatten)]
    pub reasoner: ReasonerArgs,
    #[arg(long)]
    pub json: bool,
}

/// Reasoners choose a learned z; a baseline has none (it embeds the prompt itself).
fn require_latent(meta: &model::CheckpointMeta) -> Result<()> {
    if meta.config.text.is_some() {
        bail!(
            "{} is a text-conditioned baseline: it has no style latent for a reasoner to choose; \
             evaluate it with `tacstyle eval`, which embeds each prompt directly",
            meta.dir.display()
        );
    }
    Ok(())
}

pub fn ask(args: AskArgs) -> Result<()> {
    let meta = model::CheckpointMeta::load(&args.checkpoint)?;
    require_latent(&meta)?;
    let labels = args.reasoner.labels()?;
    if args.z_prev.iter().any(|z| !z.is_finite()) {
        bail!("--z-prev must be finite");
    }
    if !meta.latents.axes.is_empty() {
        return ask_space(&meta, &args);
    }
    let z_prev = match args.z_prev.as_slice() {
        [] => None,
        [z] => Some(*z),
        more => bail!("--z-prev: this checkpoint's latent has one style axis, {} values were given", more.len()),
    };
    let ctx =
        eval::experiment::style_context(&meta, &labels, args.reasoner.calibration.choice())?.with_previous(z_prev);
    let reasoner = args.reasoner.build()?;
    let mut conv = Conversation::new(ctx);
    let d = conv.ask(reasoner.as_ref(), &args.prompt);
    let c = &conv.context;
    if args.json {
        let mut v = serde_json::to_value(&d)?;
        if let Some(o) = v.as_object_mut() {
            o.insert("z_prev".into(), z_prev.into());
            o.insert("z_min".into(), c.z_min.into());
            o.insert("z_max".into(), c.z_max.into());
            o.insert("label_min".into(), c.label_min.clone().into());
            o.insert("label_max".into(), c.label_max.clone().into());
            o.insert("reasoner".into(), reasoner.name().into());
            o.insert("calibrated".into(), c.calibration.is_some().into());
        }
        outln!("{}", serde_json::to_string(&v)?);
    } else {
        let at = match (&c.calibration, d.position) {
            (Some(_), Some(p)) => format!(", {:.0} % along the calibrated axis", p * 100.0),
            _ => String::new(),
        };
        outln!("z = {:.4} ({}) in [{:.4}, {:.4}]{at}", d.z, d.kind.name(), c.z_min, c.z_max);
        outln!("{}", untrusted(&d.explanation));
        if let Some(e) = &d.error {
            eprintln!("warning: {}", untrusted(e));
        }
    }
    Ok(())
}

/// `ask` on a latent over several named styles: one decision per axis.
fn ask_space(meta: &model::CheckpointMeta, args: &AskArgs) -> Result<()> {
    let space = eval::space::style_space(meta, args.reasoner.calibration.choice())?;
    let mut conv = reason::SpaceConversation::new(space);
    if !args.z_prev.is_empty() {
        if args.z_prev.len() != conv.space.axes.len() {
            bail!(
                "--z-prev: this checkpoint's latent has {} style axes ({}), {} values were given",
                conv.space.axes.len(),
                conv.space.axes.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", "),
                args.z_prev.len()
            );
        }
        conv.set_z(&args.z_prev);
    }
    let reasoner = args.reasoner.build()?;
    let d = conv.ask(reasoner.as_ref(), &args.prompt);
    if args.json {
        let axes: Vec<serde_json::Value> = conv
            .space
            .axes
            .iter()
            .zip(&d.axes)
            .map(|(a, d)| {
                serde_json::json!({
                    "name": a.name, "unit": a.unit, "z": d.z, "kind": d.kind.name(), "position": d.position,
                    "rule": d.rule, "error": d.error, "z_min": a.context.z_min, "z_max": a.context.z_max,
                    "label_min": a.context.label_min, "label_max": a.context.label_max,
                    "calibrated": a.context.calibration.is_some(),
                })
            })
            .collect();
        let v = serde_json::json!({
            "z": d.z(), "z_prev": (!args.z_prev.is_empty()).then_some(&args.z_prev), "axes": axes,
            "explanation": d.explanation, "reasoner": reasoner.name(),
        });
        outln!("{}", serde_json::to_string(&v)?);
    } else {
        for (a, x) in conv.space.axes.iter().zip(&d.axes) {
            outln!(
                "{}: z = {:.4} ({}) in [{:.4}, {:.4}]",
                a.name,
                x.z,
                x.kind.name(),
                a.context.z_min,
                a.context.z_max
            );
        }
        outln!("{}", untrusted(&d.explanation));
        if let Some(e) = d.error() {
            eprintln!("warning: {}", untrusted(e));
        }
    }
    Ok(())
}

#[derive(Args)]
pub struct ChatArgs {
    #[arg(long, required_unless_present = "remote", conflicts_with = "remote")]
    pub checkpoint: Option<PathBuf>,
    /// Ask a policy server's reasoner and take every action from it (the scene runs here).
    #[command(flatten)]
    pub remote: super::serve::RemoteArgs,
    #[command(flatten)]
    pub reasoner: ReasonerArgs,
    /// First rollout's environment seed (each turn adds one).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Session log (JSON lines, one per turn, appended and flushed as they happen);
    /// default: chat-<unix time>.jsonl next to the checkpoint.
    #[arg(long)]
    pub session: Option<PathBuf>,
    /// Start from this z (e.g. a style from an earlier session); for a latent over several named
    /// styles one value per axis, comma-separated.
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    pub z_prev: Vec<f64>,
    /// Go on with the conversation of `--session FILE` (a log this command wrote): its turns are
    /// put back, so "undo", "the first one" and styles remembered in it work, and new turns are
    /// appended. A local checkpoint only (a server keeps its own conversation).
    #[arg(long, requires = "session", conflicts_with = "z_prev")]
    pub resume: bool,
}

/// Who answers in a chat: a reasoner and a policy here (over one style or several named ones),
/// or a server's.
enum ChatPolicy {
    Local {
        runner: Box<model::PolicyRunner>,
        conv: Box<Conversation>,
        reasoner: Box<dyn Reasoner + Send + Sync>,
    },
    Space {
        runner: Box<model::PolicyRunner>,
        conv: Box<reason::SpaceConversation>,
        reasoner: Box<dyn Reasoner + Send + Sync>,
    },
    Remote(Box<serve::RemotePolicy>),
}

/// One turn's decision: the z before it, what the reasoner said (as logged) and the new z.
struct ChatTurn {
    before: Vec<f64>,
    decision: serde_json::Value,
    z: Vec<f64>,
    /// "absolute", "relative", … per axis, comma-separated where there are several.
    kind: String,
    explanation: String,
    error: Option<String>,
}

impl ChatPolicy {
    /// The conversations of each axis (one for one style); none for a server's.
    fn contexts(&self) -> Vec<&reason::StyleContext> {
        match self {
            Self::Local { conv, .. } => vec![&conv.context],
            Self::Space { conv, .. } => conv.space.axes.iter().map(|a| &a.context).collect(),
            Self::Remote(_) => Vec::new(),
        }
    }

    /// Puts back the turns of a session log written by `chat` (`--resume`); how many.
    fn resume(&mut self, log: &Path) -> Result<u64> {
        let text =
            std::fs::read_to_string(log).with_context(|| format!("reading the session log {}", log.display()))?;
        let mut contexts: Vec<&mut reason::StyleContext> = match self {
            Self::Local { conv, .. } => vec![&mut conv.context],
            Self::Space { conv, .. } => conv.space.axes.iter_mut().map(|a| &mut a.context).collect(),
            Self::Remote(_) => bail!("--resume needs a local checkpoint: a policy server keeps its own conversation"),
        };
        let mut n = 0u64;
        for (k, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let at = || format!("{} line {}", log.display(), k + 1);
            let v: serde_json::Value = serde_json::from_str(line).with_context(|| format!("{}: not JSON", at()))?;
            let Some(turns) = v.get("turns").and_then(|t| t.as_array()) else {
                bail!("{}: no \"turns\" (a log written before chat recorded them cannot be resumed)", at());
            };
            if turns.len() != contexts.len() {
                bail!("{}: {} style axes in the log, {} in this checkpoint", at(), turns.len(), contexts.len());
            }
            for (c, t) in contexts.iter_mut().zip(turns) {
                c.restore_logged(t).map_err(|e| anyhow::anyhow!("{}: {e}", at()))?;
            }
            n += 1;
        }
        Ok(n)
    }

    fn decide(&mut self, prompt: &str) -> Result<ChatTurn> {
        let text = |d: &serde_json::Value, k: &str| d.get(k).and_then(|v| v.as_str()).map(String::from);
        match self {
            Self::Local { conv, reasoner, .. } => {
                let before = vec![conv.current_z()];
                let d = conv.ask(reasoner.as_ref(), prompt);
                let (kind, explanation, error) = (d.kind.name().to_string(), d.explanation.clone(), d.error.clone());
                Ok(ChatTurn { before, decision: serde_json::to_value(&d)?, z: vec![d.z], kind, explanation, error })
            }
            Self::Space { conv, reasoner, .. } => {
                let before = conv.current_z();
                let d = conv.ask(reasoner.as_ref(), prompt);
                let kind = conv
                    .space
                    .axes
                    .iter()
                    .zip(&d.axes)
                    .map(|(a, x)| format!("{} {}", a.name, x.kind.name()))
                    .collect::<Vec<_>>()
                    .join(", ");
                let (explanation, error) = (d.explanation.clone(), d.error().map(String::from));
                Ok(ChatTurn { before, decision: serde_json::to_value(&d)?, z: d.z(), kind, explanation, error })
            }
            Self::Remote(r) => {
                let before = r.last_z.clone();
                let reply = r.prompt(prompt)?;
                let d = reply.decision.unwrap_or_default();
                if reply.z.is_empty() {
                    bail!("the server sent no z");
                }
                // A server over several named styles answers one decision per axis.
                let per_axis: Vec<serde_json::Value> = d["axes"].as_array().cloned().unwrap_or_default();
                let kind = if per_axis.is_empty() {
                    text(&d, "kind").unwrap_or_default()
                } else {
                    let names = remote_axes(&r.metadata);
                    let name = |i: usize| names.get(i).map_or(format!("axis {i}"), |a| a.0.clone());
                    let each = per_axis
                        .iter()
                        .enumerate()
                        .map(|(i, a)| format!("{} {}", name(i), a["kind"].as_str().unwrap_or("?")));
                    each.collect::<Vec<_>>().join(", ")
                };
                let error = text(&d, "error").or_else(|| per_axis.iter().find_map(|a| text(a, "error")));
                let explanation = text(&d, "explanation").unwrap_or_default();
                Ok(ChatTurn { before, decision: d, z: reply.z, kind, explanation, error })
            }
        }
    }

    fn controller(&mut self) -> &mut dyn eval::Controller {
        match self {
            Self::Local { runner, .. } | Self::Space { runner, .. } => runner.as_mut(),
            Self::Remote(r) => r.as_mut(),
        }
    }

    /// The named style axes of a latent over several styles (empty for one style).
    fn axes(&self) -> Vec<(String, String)> {
        match self {
            Self::Space { conv, .. } => conv.space.axes.iter().map(|a| (a.name.clone(), a.unit.clone())).collect(),
            Self::Local { .. } => Vec::new(),
            Self::Remote(r) => remote_axes(&r.metadata).into_iter().map(|a| (a.0, a.1)).collect(),
        }
    }
}

/// A server's named style axes from its metadata (`style_axes`): name, unit, z range, end labels.
fn remote_axes(m: &serde_json::Value) -> Vec<(String, String, f64, f64, String, String)> {
    let s = |a: &serde_json::Value, k: &str| a[k].as_str().unwrap_or("").to_string();
    let f = |a: &serde_json::Value, k: &str| a[k].as_f64().unwrap_or(f64::NAN);
    m["style_axes"]
        .as_array()
        .map(|axes| {
            axes.iter()
                .map(|a| {
                    (s(a, "name"), s(a, "unit"), f(a, "z_min"), f(a, "z_max"), s(a, "label_min"), s(a, "label_max"))
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The chat's first line: the latent's range and end labels (per axis where there are several).
fn chat_header(name: &str, ends: &[(String, f64, f64, String, String)]) -> String {
    let axes: Vec<String> = ends
        .iter()
        .map(|(axis, lo, hi, l_lo, l_hi)| {
            let which = if axis.is_empty() { String::new() } else { format!("{axis}: ") };
            format!("{which}z in [{lo:.4}, {hi:.4}], z_min = \"{}\", z_max = \"{}\"", untrusted(l_lo), untrusted(l_hi))
        })
        .collect();
    format!("chat with {name}: {}", axes.join("; "))
}

pub fn chat(args: ChatArgs) -> Result<()> {
    super::set_threads(1)?;
    if args.z_prev.iter().any(|z| !z.is_finite()) {
        bail!("--z-prev must be finite");
    }
    // The policy and reasoner: here, or the server's.
    let (mut policy, task, unit, ends, name, log_dir) = match args.remote.connect()? {
        Some(r) => {
            let m = r.metadata.clone();
            let s = |k: &str| m[k].as_str().unwrap_or("").to_string();
            let f = |k: &str| m[k].as_f64().unwrap_or(f64::NAN);
            let named: Vec<_> =
                remote_axes(&m).into_iter().map(|(n, _, lo, hi, l_lo, l_hi)| (n, lo, hi, l_lo, l_hi)).collect();
            let ends = if named.is_empty() {
                vec![(String::new(), f("z_min"), f("z_max"), s("z_min_label"), s("z_max_label"))]
            } else {
                named
            };
            let name = format!("server {}", args.remote.remote.clone().unwrap_or_default());
            let task: Option<sim::Task> = m["task"].as_str().and_then(|t| t.parse().ok());
            (ChatPolicy::Remote(Box::new(r)), task, s("style_unit"), ends, name, PathBuf::from("."))
        }
        None => {
            let Some(ck) = &args.checkpoint else { bail!("--checkpoint or --remote is needed") };
            let runner = model::PolicyRunner::load(ck)?;
            require_latent(&runner.meta)?;
            let reasoner = args.reasoner.build()?;
            let (task, unit) = (runner.meta.config.task, runner.meta.config.style_unit.clone());
            let name = format!("{} ({})", ck.display(), reasoner.name());
            let dir = ck.parent().unwrap_or(Path::new(".")).to_path_buf();
            if runner.meta.latents.axes.is_empty() {
                let z_prev = match args.z_prev.as_slice() {
                    [] => None,
                    [z] => Some(*z),
                    more => {
                        bail!("--z-prev: this checkpoint's latent has one style axis, {} values were given", more.len())
                    }
                };
                let labels = args.reasoner.labels()?;
                let ctx = eval::experiment::style_context(&runner.meta, &labels, args.reasoner.calibration.choice())?
                    .with_previous(z_prev);
                let ends = vec![(String::new(), ctx.z_min, ctx.z_max, ctx.label_min.clone(), ctx.label_max.clone())];
                let conv = Box::new(Conversation::new(ctx));
                (ChatPolicy::Local { runner: Box::new(runner), conv, reasoner }, task, unit, ends, name, dir)
            } else {
                let space = eval::space::style_space(&runner.meta, args.reasoner.calibration.choice())?;
                let mut conv = Box::new(reason::SpaceConversation::new(space));
                if !args.z_prev.is_empty() {
                    let n = conv.space.axes.len();
                    if args.z_prev.len() != n {
                        bail!(
                            "--z-prev: this checkpoint's latent has {n} style axes, {} values were given",
                            args.z_prev.len()
                        );
                    }
                    conv.set_z(&args.z_prev);
                }
                let ends = conv
                    .space
                    .axes
                    .iter()
                    .map(|a| {
                        let c = &a.context;
                        (a.name.clone(), c.z_min, c.z_max, c.label_min.clone(), c.label_max.clone())
                    })
                    .collect();
                (ChatPolicy::Space { runner: Box::new(runner), conv, reasoner }, task, unit, ends, name, dir)
            }
        }
    };
    if let (ChatPolicy::Remote(r), false) = (&mut policy, args.z_prev.is_empty()) {
        r.set_z(&args.z_prev)?;
    }
    let axes = policy.axes();
    let mut env = eval::env_for(task, 0.0)?;
    let session = match &args.session {
        Some(p) => p.clone(),
        None => {
            let t =
                std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
            log_dir.join(format!("chat-{t}.jsonl"))
        }
    };
    let mut turn = 0u64;
    if args.resume {
        turn = policy.resume(&session)?;
        eprintln!("resumed {turn} turns of {}", session.display());
    }
    let mut log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&session)
        .with_context(|| format!("opening the session log {}", session.display()))?;
    eprintln!("{}. Empty line or Ctrl-D ends; log: {}", chat_header(&name, &ends), session.display());
    let stdin = std::io::stdin();
    loop {
        eprint!("> ");
        let _ = std::io::stderr().flush();
        let mut line = String::new();
        if stdin.lock().read_line(&mut line).context("reading a prompt")? == 0 {
            break;
        }
        let prompt = line.trim();
        if prompt.is_empty() || prompt == "quit" || prompt == "exit" {
            break;
        }
        let t = policy.decide(prompt)?;
        let seed = args.seed + turn;
        let r = eval::rollout(policy.controller(), env.as_mut(), &t.z, seed, false)?;
        // Per named axis, the rollout's own measure of it; one style: the task's style measure.
        let achieved_axes: Vec<(String, String, Option<f64>)> =
            axes.iter().map(|(n, u)| (n.clone(), u.clone(), env.episode_axis_style(n))).collect();
        let achieved = if achieved_axes.is_empty() {
            r.achieved_style.map_or("no sweep".to_string(), |s| format!("{s:.4} {unit}"))
        } else {
            achieved_axes
                .iter()
                .map(|(n, u, v)| v.map_or(format!("{n} not measured"), |v| format!("{n} {v:.4} {u}")))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let z_text = t.z.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", ");
        outln!(
            "z {z_text} ({}) → achieved {achieved}, tactile {:.3} N — {}",
            t.kind,
            r.tactile_summary,
            untrusted(&t.explanation)
        );
        if let Some(e) = &t.error {
            eprintln!("warning: {}", untrusted(e));
        }
        let one = |v: &[f64]| match v {
            [] => serde_json::Value::Null,
            [x] => serde_json::json!(x),
            more => serde_json::json!(more),
        };
        let mut record = serde_json::json!({
            "turn": turn,
            "prompt": prompt,
            "z_before": one(&t.before),
            "decision": t.decision,
            "seed": seed,
            "achieved_style": r.achieved_style,
            "style_unit": unit,
            "mean_tactile_normal": r.tactile_summary,
            "reasoner": name,
        });
        let contexts = policy.contexts();
        if let (false, Some(o)) = (contexts.is_empty(), record.as_object_mut()) {
            o.insert("turns".into(), contexts.iter().map(|c| c.logged_turn()).collect::<Vec<_>>().into());
        }
        if let (false, Some(o)) = (achieved_axes.is_empty(), record.as_object_mut()) {
            o.insert("z".into(), serde_json::json!(t.z));
            let by_axis: serde_json::Map<String, serde_json::Value> =
                achieved_axes.iter().map(|(n, _, v)| (n.clone(), serde_json::json!(v))).collect();
            o.insert("achieved_axes".into(), by_axis.into());
        }
        writeln!(log, "{record}").and_then(|_| log.flush()).context("writing the session log")?;
        turn += 1;
    }
    eprintln!("{turn} turns saved to {}", session.display());
    Ok(())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Table,
    Json,
}

#[derive(Args)]
pub struct EvalArgs {
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// Prompt file (JSON lines); default: the shipped corpus of the checkpoint's task.
    #[arg(long)]
    pub prompts: Option<PathBuf>,
    #[command(flatten)]
    pub reasoner: ReasonerArgs,
    /// Rollouts per decision.
    #[arg(long, default_value_t = 3)]
    pub rollouts: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Start each rollout from a position perturbed uniformly by up to this many metres per
    /// axis, drawn from the rollout's seed (0: every rollout starts from the same pose, so
    /// `--rollouts` repeats one rollout).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub start_noise: f64,
    /// Write the full results as JSON.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Baseline checkpoints: the "Relative Baseline" variant, which appends a description of the
    /// previously achieved style to relative prompts.
    #[arg(long)]
    pub relative_baseline: bool,
    /// How the policy kernel stores its per-step weights: `f32`, `f16` or `i8` (see `rollout`).
    #[arg(long, default_value = "f32")]
    pub kernel_weights: model::WeightPrecision,
}

pub fn eval_cmd(args: EvalArgs) -> Result<()> {
    super::set_threads(1)?;
    if let Some(p) = &args.out {
        super::check_output_file(p, "--out")?;
    }
    let mut runner = model::PolicyRunner::load_with(&args.checkpoint, args.kernel_weights)?;
    let task = runner.meta.config.task;
    if !runner.meta.latents.axes.is_empty() {
        return eval_space(&args, &mut runner);
    }
    let lines = match &args.prompts {
        Some(p) => reason::read_prompts(p)?,
        None => {
            let Some(text) = reason::builtin_prompts(base::task_name(task)) else {
                bail!("no shipped prompts for task `{}`; pass --prompts", base::task_name(task));
            };
            reason::parse_prompts(text, "prompts")?
        }
    };
    let labels = args.reasoner.labels()?;
    let mut env = eval::env_for(task, args.start_noise)?;
    let reasoner = args.reasoner.build()?;
    let encoder;
    let conditioner = if runner.meta.config.text.is_some() {
        encoder = text::TextEncoder::load(&text::resolve_dir(args.reasoner.text_encoder.as_deref())?)?;
        eval::experiment::Conditioner::Text { encoder: &encoder, describe: args.relative_baseline.then_some(&labels) }
    } else {
        if args.relative_baseline {
            bail!("--relative-baseline is for baseline checkpoints");
        }
        let context = eval::experiment::style_context(&runner.meta, &labels, args.reasoner.calibration.choice())?;
        eval::experiment::Conditioner::Latent { reasoner: reasoner.as_ref(), context }
    };
    let opts =
        eval::experiment::EvalOptions { rollouts: args.rollouts, seed: args.seed, start_noise: args.start_noise };
    let bar = crate::ui::progress(1, "evaluating");
    let report = eval::experiment::evaluate(&mut runner, env.as_mut(), &conditioner, &lines, &opts, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    emit_report(&args, &report, || eval::experiment::format_table(&report))
}

/// An evaluation's report: to `--out` (atomically) and to standard output as JSON or as the
/// table, which repeats the prompts of the file and so is shown with control characters escaped.
fn emit_report<T: serde::Serialize>(args: &EvalArgs, report: &T, table: impl FnOnce() -> String) -> Result<()> {
    let text = serde_json::to_string_pretty(report)?;
    if let Some(p) = &args.out {
        base::write_atomic(p, text.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    match args.format {
        Format::Json => outln!("{text}"),
        Format::Table => crate::ui::out_text(&untrusted(&table()))?,
    }
    Ok(())
}

/// `eval` on a latent over several named styles: the composite prompts, per-axis results.
fn eval_space(args: &EvalArgs, runner: &mut model::PolicyRunner) -> Result<()> {
    if args.relative_baseline {
        bail!("--relative-baseline is for baseline checkpoints");
    }
    let task = runner.meta.config.task;
    let space = eval::space::style_space(&runner.meta, args.reasoner.calibration.choice())?;
    let lines = match &args.prompts {
        Some(p) => reason::read_space_prompts(p)?,
        None => {
            let names: Vec<&str> = space.axes.iter().map(|a| a.name.as_str()).collect();
            let Some(text) = reason::builtin_space_prompts(base::task_name(task), &names) else {
                bail!(
                    "no shipped composite prompts for task `{}` over ({}); pass --prompts",
                    base::task_name(task),
                    names.join(", ")
                );
            };
            reason::parse_space_prompts(text, "prompts")?
        }
    };
    let mut env = eval::env_for(task, args.start_noise)?;
    let reasoner = args.reasoner.build()?;
    let opts =
        eval::experiment::EvalOptions { rollouts: args.rollouts, seed: args.seed, start_noise: args.start_noise };
    let bar = crate::ui::progress(1, "evaluating");
    let report =
        eval::space::evaluate_space(runner, env.as_mut(), reasoner.as_ref(), &space, &lines, &opts, |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })?;
    bar.finish_and_clear();
    emit_report(args, &report, || eval::space::format_space_report(&report))
}
