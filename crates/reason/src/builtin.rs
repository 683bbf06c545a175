//! The built-in, deterministic reasoner (the offline default).
//!
//! It reads a prompt as evidence about a position `q` on the task's intensity axis, where
//! q = 0 is the least intense style (gentle, loose) and q = 1 the most intense (firm, tight):
//!
//! * **Pole words** ("firmly", "gentle", "taut") pull toward an end; their strength comes from
//!   the lexicon and is scaled by degree modifiers ("very", "slightly", "a bit", "fairly").
//!   Superlatives, "as … as possible" and extreme magnitudes ("maximum pressure") mean the end.
//! * **Magnitude words with an axis noun** ("more pressure", "lower height", "increase the
//!   tension"): the head noun decides whether "more" means more or less intense.
//! * **Midpoint words** ("moderate", "medium", "balanced") mean q = 0.5; "between X and Y" and
//!   mixed descriptions ("a gentle touch with moderate contact") average their parts.
//! * **Negation**: "not firm" leans to the other side, "not too firm" stays on the same side but
//!   close to the middle, "firm but not the firmest" stays just short of the end.
//! * **Words from the labels**: a word that is in only one of the two end labels, and unknown to
//!   the lexicon, pulls toward that label's end (so labels like "close the door slowly" work).
//! * **Several words at once** (`phrases`): ratings on a scale ("3 out of 10", "8/10", "a 7 on a
//!   scale of 1 to 10"), numbers in words ("seventy percent"), shares bounded from one side
//!   ("less than half"), and the lexicon's set phrases ("put your back into it", "take your
//!   time"), read before the words one by one.
//! * **Typing slips**: an unknown word one letter left out, added or swapped from a form of a
//!   pole word ("hardr", "tigher") is read as that form, and the explanation says so.
//!
//! A prompt with a comparative ("firmer", "more gently", "less pressure") together with an anchor
//! ("than before", "again", "still", "even") — or with nothing absolute in it — is **relative**:
//! a step from the previous z of 12 % ("a bit", "slightly"), 20 % (plain) or 35 % ("much", "a lot")
//! of the range. "Again" alone repeats the last step. Prompts asking to keep the style, and prompts
//! with nothing the lexicon knows, are **unchanged**. Which end of the latent range is the intense
//! one is read off the two labels with the same lexicon.

use crate::context::{Decision, DecisionKind, Reasoner, StyleContext};
use crate::history::{
    asks_marked, asks_recall, last_move, marked_styles, marks, names_styles_so_far, recall_at, recall_target,
    step_was_off, undo_count, undo_target, Marked, Recall, CORRECTION_RULE, MARK_RULE, PARTIAL_UNDO_RULE, UNDO_RULE,
};
use crate::lexicon::Lexicon;
use crate::rewrites::{
    between_earlier, between_now_and, between_numbers, cannot_take, corrected, dial_steps, up_to_eleven,
    without_approximation,
};
use crate::tokens::{clause_text, tokenize, CLAUSE};

mod axes;
mod everyday;
mod read;

pub(crate) use read::NOW_SUBJECTS;
use read::{asks_about_now, Reading, Signal};

/// "closer to A than (to) B", "nearer to A than B": the two levels' words (A first), the rest
/// of the prompt left out; `None` unless both are there.
fn closer_to(prompt: &str) -> Option<(String, String)> {
    let toks = tokenize(prompt);
    let i = toks.iter().position(|t| matches!(t.as_str(), "closer" | "nearer"))?;
    if toks.get(i + 1).map(String::as_str) != Some("to") {
        return None;
    }
    let than = i + 2 + toks[i + 2..].iter().take_while(|t| t.as_str() != CLAUSE).position(|t| t == "than")?;
    let near = clause_text(&toks[i + 2..than]);
    let start = if toks.get(than + 1).map(String::as_str) == Some("to") { than + 2 } else { than + 1 };
    let end = toks[start.min(toks.len())..].iter().position(|t| t == CLAUSE).map_or(toks.len(), |k| start + k);
    let far = clause_text(&toks[start.min(end)..end]);
    (!near.is_empty() && !far.is_empty()).then_some((near, far))
}

/// How many prompt-level rewrites one prompt goes through at most ([`BuiltinReasoner::decide_words`]).
const MAX_REWRITES: usize = 8;
/// The rule of a step bounded short of its end ("firmer, but not the firmest").
const SHORT_OF_END_RULE: &str = "a step bounded short of its end (\"firmer, but not the firmest\")";

/// A prompt that is a number alone ("now 4", "maybe a 3?") after an earlier turn named the scale
/// of its rating ("2 on a scale from 1 to 5", "3 out of 5"): the number on that scale, as a prompt
/// that names it, and a note saying so. None where no turn named one, the number is off it, the
/// scale is the one a number alone is read on anyway (0 to 10), or the number is a share ("0.6").
fn on_earlier_scale(ctx: &StyleContext, prompt: &str) -> Option<(String, String)> {
    let toks = tokenize(prompt);
    let (i, v, _) = crate::phrases::only_number(&toks)?;
    if toks[i].contains('.') && v <= 1.0 {
        return None;
    }
    let (a, b) = ctx.history.iter().rev().find_map(|t| crate::phrases::named_scale(&tokenize(&t.prompt)))?;
    if (a, b) == (0.0, 10.0) || !(a..=b).contains(&v) {
        return None;
    }
    Some((format!("{v} on a scale from {a} to {b}"), format!("read {v} on the scale from {a} to {b} named earlier")))
}

/// A sentence embedder for the built-in reasoner's last resort (the baselines' frozen text
/// encoder in `tacstyle`; this crate depends on no model).
pub trait Embedder: Send + Sync {
    /// A unit-length embedding, or why there is none.
    fn embed(&self, text: &str) -> Result<Vec<f32>, String>;
    fn name(&self) -> String;
}

/// How much closer (in cosine similarity) a prompt must be to one end label than to the other
/// before the fallback steps toward it.
pub const SIMILARITY_MARGIN: f64 = 0.05;

/// The deterministic offline reasoner.
#[derive(Clone)]
pub struct BuiltinReasoner {
    pub(crate) lexicon: Lexicon,
    pub(crate) fallback: Option<std::sync::Arc<dyn Embedder>>,
}

impl std::fmt::Debug for BuiltinReasoner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BuiltinReasoner")
            .field("fallback", &self.fallback.as_ref().map(|e| e.name()))
            .finish_non_exhaustive()
    }
}

impl Default for BuiltinReasoner {
    fn default() -> Self {
        Self::new(Lexicon::builtin())
    }
}

fn cosine(a: &[f32], b: &[f32]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| *x as f64 * *y as f64).sum();
    let na: f64 = a.iter().map(|x| (*x as f64).powi(2)).sum::<f64>().sqrt();
    let nb: f64 = b.iter().map(|x| (*x as f64).powi(2)).sum::<f64>().sqrt();
    if na > 0.0 && nb > 0.0 {
        dot / (na * nb)
    } else {
        0.0
    }
}

/// The policy's z as the prompt gives it, clamped into the range, on the context's axis.
pub(crate) fn latent_decision(ctx: &StyleContext, z: f64) -> Decision {
    let clamped = ctx.clamp(z);
    let note = if clamped != z {
        format!(" (outside the latent range [{:.4}, {:.4}]: clamped to {clamped:.4})", ctx.z_min, ctx.z_max)
    } else {
        String::new()
    };
    let axis = ctx.clamp(ctx.to_axis(clamped));
    Decision {
        z: axis,
        kind: DecisionKind::Absolute,
        explanation: format!(
            "absolute (z = {z}): the latent value given, {:.0}% of the way from \"{}\" to \"{}\"{note}",
            ctx.position(axis) * 100.0,
            ctx.label_min,
            ctx.label_max
        ),
        error: None,
        position: None,
        rule: Some("the latent value given (\"z = 0.3\")".into()),
    }
}

impl BuiltinReasoner {
    pub fn new(lexicon: Lexicon) -> Self {
        Self { lexicon, fallback: None }
    }

    /// With a sentence embedder for prompts that hold no word the lexicon knows: such a prompt
    /// is compared with the two end labels and moves a step toward the clearly closer one.
    pub fn with_fallback(mut self, embedder: std::sync::Arc<dyn Embedder>) -> Self {
        self.fallback = Some(embedder);
        self
    }

    /// The last resort for a prompt with no known word: a normal relative step toward the end
    /// label the prompt's embedding is clearly closer to, else unchanged, saying why.
    fn similarity_fallback(
        &self,
        ctx: &StyleContext,
        prompt: &str,
        high_at_max: bool,
        to_q: &dyn Fn(f64) -> f64,
        to_z: &dyn Fn(f64) -> f64,
    ) -> Decision {
        let keep = |explanation: String, rule: &str| Decision {
            z: ctx.current(),
            kind: DecisionKind::Unchanged,
            explanation,
            error: None,
            position: None,
            rule: Some(rule.to_string()),
        };
        let not_understood = format!("found no style words in \"{}\"", prompt.trim());
        // "apply 5 N" where the style is a height: a value asked for that no text likeness can place.
        if let Some(why) = crate::quantity::unplaceable(ctx, prompt) {
            return keep(format!("{not_understood} ({why}); kept the current style"), "a quantity in another unit");
        }
        let Some(embedder) = &self.fallback else {
            return keep(format!("{not_understood}; kept the current style"), "no style words");
        };
        let embedded = (|| -> Result<(f64, f64), String> {
            let p = embedder.embed(prompt)?;
            Ok((cosine(&p, &embedder.embed(&ctx.label_min)?), cosine(&p, &embedder.embed(&ctx.label_max)?)))
        })();
        let (c_min, c_max) = match embedded {
            Ok(c) => c,
            Err(e) => {
                return keep(
                    format!("{not_understood}, and the text encoder failed ({e}); kept the current style"),
                    "no style words",
                )
            }
        };
        let margin = (c_max - c_min).abs();
        if margin < SIMILARITY_MARGIN {
            return keep(
                format!(
                    "{not_understood}; it is about as close to \"{}\" ({c_min:.2}) as to \"{}\" ({c_max:.2}) \
                     in {}'s embedding, so kept the current style",
                    ctx.label_min,
                    ctx.label_max,
                    embedder.name()
                ),
                "no style words; text similarity inconclusive",
            );
        }
        let toward_max = c_max > c_min;
        let direction = if toward_max == high_at_max { 1.0 } else { -1.0 };
        let step = self.lexicon.step_normal;
        let q = (to_q(ctx.current()) + direction * step).clamp(0.0, 1.0);
        let label = if toward_max { &ctx.label_max } else { &ctx.label_min };
        Decision {
            z: to_z(q),
            kind: DecisionKind::Relative,
            explanation: format!(
                "{not_understood}; by {}'s embedding it is closer to \"{label}\" ({:.2} vs {:.2}), so a step of \
                 {:.0}% of the range toward it",
                embedder.name(),
                c_min.max(c_max),
                c_min.min(c_max),
                step * 100.0
            ),
            error: None,
            position: None,
            rule: Some("text similarity to the end labels".into()),
        }
    }

    pub fn lexicon(&self) -> &Lexicon {
        &self.lexicon
    }
}

impl Reasoner for BuiltinReasoner {
    fn name(&self) -> String {
        "builtin".into()
    }

    fn decide_space(&self, space: &crate::StyleSpace, prompt: &str) -> crate::SpaceDecision {
        // (The length is the prompt's, so every axis is kept or none.)
        let kept: Vec<Decision> =
            space.axes.iter().filter_map(|a| crate::context::too_long(&a.context, prompt)).collect();
        if let Some(first) = kept.first() {
            return crate::SpaceDecision { explanation: first.explanation.clone(), axes: kept };
        }
        self.decide_composite(space, prompt)
    }

    fn decide(&self, ctx: &StyleContext, prompt: &str) -> Decision {
        if let Some(d) = crate::context::too_long(ctx, prompt) {
            return d;
        }
        // "firmer, and remember this", "a bit softer, then save it as feather mode": the change
        // read without the request (a name is not a style), and the style remembered (the
        // history finds it again from the turn's prompt, `marked_styles`). A request beside no
        // change ("perfect, remember this one") is read whole below.
        let toks = tokenize(prompt);
        if crate::history::asks_redo(&toks) {
            let (z, kind, explanation) = match crate::history::redo_target(ctx) {
                Ok(z) => (
                    ctx.clamp(z),
                    DecisionKind::Absolute,
                    format!("made the change the last undo took back again (z {:.4})", ctx.shown_z(z)),
                ),
                Err(why) => (ctx.current(), DecisionKind::Unchanged, format!("{why}; kept the current style")),
            };
            return Decision {
                z,
                kind,
                explanation,
                error: None,
                position: None,
                rule: Some(crate::history::REDO_RULE.into()),
            };
        }
        if let Some(m) = crate::history::marks_beside_change(&toks) {
            let mut d = self.decide(ctx, &m.rest);
            if d.kind != DecisionKind::Unchanged {
                let called = if m.name.is_empty() { String::new() } else { format!(" as \"{}\"", m.name.join(" ")) };
                let (which, z) = if m.after { ("the new style", d.z) } else { ("the style before it", ctx.current()) };
                d.explanation = format!("{}; remembered {which} (z {:.4}){called}", d.explanation, ctx.shown_z(z));
                return d;
            }
        }
        // "a 2 on a scale from 1 to 5", then "now 4": on the scale the conversation named.
        if let Some((on_scale, note)) = on_earlier_scale(ctx, prompt) {
            let mut d = self.decide(ctx, &on_scale);
            d.explanation = format!("{note}: {}", d.explanation);
            return d;
        }
        // End labels that speak of another kind of axis ("move slowly" / "move quickly"): read
        // the prompt with that axis's words.
        if let Some((kind, reader)) = self.reader_for_labels(ctx) {
            let mut d = reader.decide(ctx, prompt);
            d.explanation = format!("(the labels are about {kind}) {}", d.explanation);
            return d;
        }
        // One end label also in another axis's words ("stir slowly" / "stir vigorously"): a
        // prompt in that axis's words only ("faster", "too slow", "take your time") is read with
        // them.
        let aligned = self.aligned_reader(ctx);
        if let Some((kind, reader)) = aligned.as_ref().filter(|(_, r)| self.speaks_only(&r.lexicon, prompt)) {
            let mut d = reader.decide_words(ctx, prompt);
            d.explanation = format!("(read with the {kind} words of an end label) {}", d.explanation);
            return d;
        }
        // "firmer and at half speed": the part about speed left out, the rest read.
        if let Some((rest, left_out, kind)) =
            self.without_other_axes(prompt, aligned.as_ref().map(|(kind, _)| kind.as_str()))
        {
            let mut d = self.decide(ctx, &rest);
            d.explanation =
                format!("left out {left_out}, which speaks of {kind} (this style does not set it): {}", d.explanation);
            return d;
        }
        let mut d = self.decide_words(ctx, prompt);
        // "faster", "speed it up", "more speed" where the style is a pressure: another axis's
        // words, which this axis cannot place (neither by its words nor by text similarity).
        if let Some((kind, other)) =
            self.lexicon.other_axes().iter().find(|(_, lex)| self.speaks_only_of_other(lex, prompt))
        {
            let rule = d.rule.as_deref().unwrap_or("");
            let unread = rule.starts_with("no style words") || rule == "text similarity to the end labels";
            if unread || self.said_of_other(other, &toks) {
                return Decision {
                    z: ctx.current(),
                    kind: DecisionKind::Unchanged,
                    explanation: format!(
                        "\"{}\" speaks of {kind}, which this style (from \"{}\" to \"{}\") does not set; kept the current style",
                        prompt.trim(),
                        ctx.label_min,
                        ctx.label_max
                    ),
                    error: None,
                    position: None,
                    rule: Some("another axis's words".into()),
                };
            }
        }
        let typos = if self.typos(&toks, &[]).is_empty() {
            Vec::new()
        } else {
            self.typos(&toks, &self.label_words(ctx, self.orientation(ctx).unwrap_or(true)))
        };
        if !typos.is_empty() {
            let read: Vec<String> = typos.iter().map(|(k, meant)| format!("\"{}\" as \"{meant}\"", toks[*k])).collect();
            d.explanation = format!("read {}: {}", read.join(", "), d.explanation);
        }
        // "press with 5 N" where the style is a height: the words decided, and the value is said
        // to be unused (it cannot be placed on this axis).
        if d.kind != DecisionKind::Unchanged {
            if let Some(why) = crate::quantity::unplaceable(ctx, prompt) {
                d.explanation = format!("{} ({why}: the value was not used)", d.explanation);
            }
        }
        d
    }
}

impl BuiltinReasoner {
    /// "remember this one", "call this soft mode": the style kept and remembered (`MARK_RULE`);
    /// "back to the saved one", "the one I liked", "soft mode": a remembered style again. `None`
    /// for anything else, and for a prompt that also names a style of its own ("remember this
    /// and press harder" is read as the style it names).
    pub(crate) fn remembered(&self, ctx: &StyleContext, toks: &[String]) -> Option<Decision> {
        let decision = |z: f64, kind: DecisionKind, explanation: String, rule: &str| Decision {
            z: ctx.clamp(z),
            kind,
            explanation,
            error: None,
            position: None,
            rule: Some(rule.into()),
        };
        if let Some(name) = marks(toks) {
            // The words but the name say nothing of a style ("save this as soft mode": "soft" is
            // the name's; "save this as soft mode, then press harder" asks for a step).
            let at = (0..toks.len()).find(|&i| !name.is_empty() && toks[i..].starts_with(&name)).unwrap_or(toks.len());
            let mut said: Vec<String> = toks[..at].to_vec();
            said.extend(toks[(at + name.len()).min(toks.len())..].iter().cloned());
            let reading = self.read(&said.join(" "), &[]);
            if reading.signals.is_empty() && !reading.undo && reading.recall.is_none() {
                let z = ctx.current();
                let called = if name.is_empty() { String::new() } else { format!(" as \"{}\"", name.join(" ")) };
                return Some(decision(
                    z,
                    DecisionKind::Unchanged,
                    format!("remembered the current style (z {:.4}){called}; kept it", ctx.shown_z(z)),
                    MARK_RULE,
                ));
            }
        }
        let saved = marked_styles(ctx);
        let names: Vec<Vec<String>> = saved.iter().map(|(_, n)| n.clone()).collect();
        if let Some(which) = asks_marked(toks, &names) {
            const RECALL: &str = "a remembered style (\"back to the saved one\", \"soft mode\")";
            let last_saved = saved.last().map(|(z, _)| *z);
            // The last style remembered or praised while kept ("perfect, keep it like that").
            let liked = ctx
                .history
                .iter()
                .rev()
                .find(|t| {
                    t.rule.as_deref() == Some(MARK_RULE)
                        || t.kind == DecisionKind::Unchanged && self.praises(&tokenize(&t.prompt))
                })
                .map(|t| t.z);
            let found = match &which {
                Marked::Named(n) => saved
                    .iter()
                    .rev()
                    .find(|(_, m)| m == n)
                    .map(|(z, _)| (*z, format!("the style remembered as \"{}\"", n.join(" "))))
                    .or_else(|| {
                        // "my favourite" with no style called so: the last one remembered or liked.
                        (n.as_slice() == ["favourite"])
                            .then(|| {
                                last_saved.or(liked).map(|z| (z, "the last style remembered or liked".to_string()))
                            })
                            .flatten()
                    }),
                Marked::Saved => last_saved.map(|z| (z, "the last style remembered".to_string())),
                Marked::Liked => liked.map(|z| (z, "the last style praised or remembered".to_string())),
            };
            // "softer than my favourite", "soft mode but a bit firmer": a step from that style.
            if let Some((z, what)) = &found {
                let name = match &which {
                    Marked::Named(n) if n.as_slice() != ["favourite"] => n.clone(),
                    _ => Vec::new(),
                };
                let mut keep: Vec<bool> =
                    toks.iter().map(|t| t != CLAUSE && !crate::history::FAVOURITE.contains(&t.as_str())).collect();
                if let Some(at) = (0..toks.len()).find(|&i| !name.is_empty() && toks[i..].starts_with(&name)) {
                    keep[at..at + name.len()].iter_mut().for_each(|k| *k = false);
                }
                let rest: Vec<&str> = toks.iter().zip(&keep).filter(|(_, k)| **k).map(|(t, _)| t.as_str()).collect();
                let rest = rest.join(" ");
                let reading = self.read(&rest, &[]);
                let sum: f64 = reading.signals.iter().map(|s| s.direction).sum();
                if !reading.signals.is_empty() && reading.signals.iter().all(|s| s.comparative) && sum != 0.0 {
                    let mut from = ctx.clone();
                    from.z_prev = Some(*z);
                    from.z_prev_policy = None;
                    let d = self.decide_read(&from, &rest);
                    if d.kind == DecisionKind::Relative {
                        return Some(decision(
                            d.z,
                            DecisionKind::Absolute,
                            format!(
                                "from {what} (z {:.4}): {}",
                                ctx.shown_z(*z),
                                d.explanation.replace("from the previous z", "from it")
                            ),
                            RECALL,
                        ));
                    }
                }
            }
            return Some(match found {
                Some((z, what)) => decision(
                    z,
                    DecisionKind::Absolute,
                    format!("went back to {what} (z {:.4})", ctx.shown_z(z)),
                    RECALL,
                ),
                None => decision(
                    ctx.current(),
                    DecisionKind::Unchanged,
                    "no style has been remembered yet (\"remember this one\" remembers one); kept the current style"
                        .into(),
                    RECALL,
                ),
            });
        }
        None
    }

    /// The first "but" of a prompt's tokens and the end of its clause: (index of "but", index
    /// after the clause), and the prompt without that clause, with `lead` before it ("a bit").
    fn without_but_clause(toks: &[String], lead: &str) -> Option<(usize, usize, String)> {
        let b = toks.iter().position(|t| t == "but")?;
        let end = toks[b + 1..].iter().position(|t| t == CLAUSE).map_or(toks.len(), |k| b + 1 + k);
        let before: Vec<&str> = toks[..b].iter().map(String::as_str).filter(|t| *t != CLAUSE).collect();
        let after: Vec<&str> = toks[end..].iter().map(|t| if t == CLAUSE { "," } else { t.as_str() }).collect();
        let text = format!("{lead} {} {}", before.join(" "), after.join(" "));
        Some((b, end, text.trim().to_string()))
    }

    /// "more pressure but not too much", "firmer, but not too firm", "softer but don't overdo
    /// it": a step limited by what follows "but" is a small step, the prompt rewritten as "a bit
    /// …" without the limit, and the limit's words; `None` unless a step (a comparative, or
    /// "more"/"less") comes before the limit. A level limited so ("firm but not too firm") is read
    /// as it is, a level between the two.
    pub(crate) fn limited_step(&self, prompt: &str) -> Option<(String, String)> {
        let toks = tokenize(prompt);
        let (b, end, text) = Self::without_but_clause(&toks, "a bit")?;
        let rest: Vec<&str> = toks[b + 1..].iter().map(String::as_str).filter(|t| *t != CLAUSE).collect();
        // (What "too" limits is an amount or this axis's own word: "firmer but not too fast" on
        // height and speed limits the speed.)
        let own = |w: Option<&&str>| {
            w.is_none_or(|w| matches!(*w, "much" | "far" | "many") || self.lexicon.pole(w).is_some())
        };
        let limits = match rest.as_slice() {
            ["not" | "dont" | "just" | "only", "too" | "overly" | "excessively", tail @ ..] => own(tail.first()),
            ["not" | "dont", "by" | "that" | "so", "much", ..] => true,
            ["dont" | "not", "overdo" | "overdoing", ..] => true,
            ["not", "a", "lot", ..] | ["only", "a", "little", ..] | ["just", "a", "little", ..] => true,
            _ => false,
        };
        let step = toks[..b].iter().any(|t| {
            matches!(t.as_str(), "more" | "less")
                || self.lexicon.pole(t).is_some_and(|(_, f)| f == crate::lexicon::Form::Comparative)
        });
        if !limits || !step {
            return None;
        }
        Some((text, toks[b..end].join(" ")))
    }

    /// A level before "but" and nothing but a step after it ("loose is good, but a bit tighter",
    /// "medium, but a little firmer", "firm pressure, only softer"): the step from that level.
    fn level_then_step(&self, ctx: &StyleContext, prompt: &str, depth: usize) -> Option<Decision> {
        let toks = tokenize(prompt);
        let b = toks.iter().position(|t| matches!(t.as_str(), "but" | "only" | "just"))?;
        let words = |r: std::ops::Range<usize>| {
            toks[r].iter().map(String::as_str).filter(|t| *t != CLAUSE).collect::<Vec<_>>().join(" ")
        };
        let (level, step) = (words(0..b), words(b + 1..toks.len()));
        if level.is_empty() || step.is_empty() {
            return None;
        }
        let (rl, rs) = (self.read(&level, &[]), self.read(&step, &[]));
        let plain = |r: &Reading| {
            !(r.anchor || r.undo || r.opposite || r.other_end || r.from_midpoint || r.recall.is_some())
                && r.from_level.is_none()
        };
        let levels = !rl.signals.is_empty() && rl.signals.iter().all(|s| !s.comparative) && plain(&rl);
        let steps = !rs.signals.is_empty()
            && rs.signals.iter().all(|s| s.comparative && s.direction != 0.0)
            && rs.signals.iter().map(|s| s.direction).sum::<f64>() != 0.0
            && !rs.by_verbs
            && plain(&rs);
        if !levels || !steps {
            return None;
        }
        let at = self.decide_rewritten(ctx, &level, depth + 1);
        if at.kind != DecisionKind::Absolute {
            return None;
        }
        let mut from = ctx.clone();
        from.z_prev = Some(at.z);
        from.z_prev_policy = None;
        let d = self.decide_rewritten(&from, &step, depth + 1);
        (d.kind == DecisionKind::Relative).then(|| Decision {
            z: d.z,
            kind: DecisionKind::Absolute,
            explanation: format!(
                "\"{level}\" as a level ({:.0}% of the way from \"{}\" to \"{}\"), then \"{step}\" from it: {}",
                ctx.position(at.z) * 100.0,
                ctx.label_min,
                ctx.label_max,
                d.explanation.replace("from the previous z", "from it")
            ),
            error: None,
            position: None,
            rule: Some("a level, then a step from it (\"medium, but a bit firmer\")".into()),
        })
    }

    /// "firmer, but not the firmest", "a bit more but not max", "harder but not all the way",
    /// "firmer but below the maximum", "tighter but not as tight as you can": a step bounded
    /// short of the end it goes toward. Returns the prompt without the bound and the bound's
    /// words; `None` unless a step (a comparative, or "more"/"less") comes before "but" and the
    /// bound names the end on that step's side (or no side: "not all the way", "not to the end").
    fn bounded_short_of_end(&self, prompt: &str) -> Option<(String, String)> {
        const OPENERS: &[&str] = &["not", "dont", "never", "below", "under", "short", "stay", "stop", "just"];
        const FILLERS: &[&str] = &[
            "not", "dont", "never", "below", "under", "beneath", "short", "of", "stay", "stop", "just", "the", "your",
            "its", "to", "go", "going", "all", "way", "quite", "as", "you", "can", "possible", "use", "at", "reach",
            "hit", "it", "a", "of", "pressure", "force", "tension", "level", "setting", "one", "please", "end",
            "limit",
        ];
        if !prompt.as_bytes().windows(3).any(|w| w.eq_ignore_ascii_case(b"but")) {
            return None;
        }
        let toks = tokenize(prompt);
        let (b, end, text) = Self::without_but_clause(&toks, "")?;
        let bound: Vec<&str> = toks[b + 1..end].iter().map(String::as_str).collect();
        if !bound.first().is_some_and(|t| OPENERS.contains(t)) {
            return None;
        }
        // The side of the step before "but" (+1 toward more).
        let before = &toks[..b];
        let step: f64 = before
            .iter()
            .map(|t| match t.as_str() {
                "more" => 1.0,
                "less" => -1.0,
                _ => self
                    .lexicon
                    .pole(t)
                    .filter(|(_, f)| *f == crate::lexicon::Form::Comparative)
                    .map_or(0.0, |(p, _)| p.polarity),
            })
            .sum();
        if step == 0.0 {
            return None;
        }
        // The end the bound names: a superlative ("the firmest", its side), a word of the end
        // ("max", "the minimum"), or the end said without a side ("all the way", "the end", "as
        // … as you can").
        let mut side: Option<f64> = None;
        let mut names_end = false;
        for (k, w) in bound.iter().enumerate() {
            if let Some((p, f)) = self.lexicon.pole(w) {
                match f {
                    crate::lexicon::Form::Superlative => {
                        side = Some(p.polarity);
                        names_end = true;
                    }
                    // ("not as firm as the firmest", "not as tight as you can": the word compared.)
                    crate::lexicon::Form::Base if k > 0 && bound[k - 1] == "as" => {}
                    _ => return None,
                }
            } else if self.lexicon.extreme_more(w) && *w != "all" {
                side = Some(1.0);
                names_end = true;
            } else if self.lexicon.extreme_less(w) && *w != "no" {
                side = Some(-1.0);
                names_end = true;
            } else if matches!(*w, "end" | "limit" | "possible" | "can")
                || *w == "way" && k >= 2 && bound[k - 2] == "all"
            {
                names_end = true;
            } else if !FILLERS.contains(w) {
                return None;
            }
        }
        if !names_end || side.is_some_and(|s| s != step.signum()) {
            return None;
        }
        Some((text, toks[b..end].join(" ")))
    }

    /// "more than medium but less than max", "above light pressure but below medium", "harder
    /// than light but softer than medium": two bounds, each a step from a level named after
    /// "than" or a preposition, on opposite sides of the span between them, are the middle of the
    /// two levels. `None` unless both parts are such bounds and they enclose a span.
    fn bounded_level(&self, ctx: &StyleContext, prompt: &str) -> Option<Decision> {
        let toks = tokenize(prompt);
        let joiner = |t: &String| matches!(t.as_str(), "but" | "yet" | "and" | "though");
        // One joiner between two bounds; each part is read as it is (no rewrite of its own, so a
        // long prompt of many joiners costs no more than one reading per part).
        let b = toks.iter().position(joiner)?;
        if toks[b + 1..].iter().any(joiner) {
            return None;
        }
        // One bound: the level named after its "than" or preposition, and which way of it.
        let bound = |part: &[String]| -> Option<(f64, f64, String)> {
            let k = part.iter().position(|t| matches!(t.as_str(), "than" | "above" | "over" | "below" | "under"))?;
            let named = clause_text(&part[k + 1..]);
            let (whole, level) = (self.decide_read(ctx, &clause_text(part)), self.decide_read(ctx, &named));
            if whole.kind != DecisionKind::Absolute || level.kind != DecisionKind::Absolute {
                return None;
            }
            let (p, l) = (ctx.position(whole.z), ctx.position(level.z));
            ((p - l).abs() > 1e-9).then(|| (l, (p - l).signum(), named))
        };
        let ((l1, d1, n1), (l2, d2, n2)) = (bound(&toks[..b])?, bound(&toks[b + 1..])?);
        if d1 == d2 || (l2 - l1) * d1 <= 0.0 {
            return None;
        }
        let position = 0.5 * (l1 + l2);
        let z = ctx.clamp(ctx.z_min + position * ctx.range());
        Some(Decision {
            z,
            kind: DecisionKind::Absolute,
            explanation: format!(
                "between \"{n1}\" ({:.0}%) and \"{n2}\" ({:.0}%): their middle, {:.0}% of the way from \"{}\" to \"{}\"",
                l1 * 100.0,
                l2 * 100.0,
                ctx.position(z) * 100.0,
                ctx.label_min,
                ctx.label_max
            ),
            error: None,
            position: None,
            rule: Some("between two bounds (\"more than medium but less than max\")".into()),
        })
    }

    /// "firm but gentle", "press hard but carefully", "gentle yet thorough": a level, then after
    /// "but" or "yet" a level on the other side of the middle, is the first level qualified by
    /// the second: a third of the way from the first toward it (an average of the two put the
    /// main level and its qualifier on a par: "firm but gentle" was the middle). A second level on
    /// the same side ("firm but not too firm") is read with the rest.
    fn qualified_level(&self, ctx: &StyleContext, prompt: &str, depth: usize) -> Option<Decision> {
        let toks = tokenize(prompt);
        let b = toks.iter().position(|t| matches!(t.as_str(), "but" | "yet"))?;
        let (first, second) = (clause_text(&toks[..b]), clause_text(&toks[b + 1..]));
        if first.is_empty() || second.is_empty() {
            return None;
        }
        let main = self.decide_rewritten(ctx, &first, depth + 1);
        let qualifier = self.decide_rewritten(ctx, &second, depth + 1);
        if main.kind != DecisionKind::Absolute || qualifier.kind != DecisionKind::Absolute {
            return None;
        }
        let (p, q) = (ctx.position(main.z), ctx.position(qualifier.z));
        if (p - 0.5) * (q - 0.5) >= 0.0 || (p - 0.5).abs() < 0.1 || (q - 0.5).abs() < 0.1 {
            return None;
        }
        let z = ctx.clamp(main.z + (qualifier.z - main.z) / 3.0);
        Some(Decision {
            z,
            kind: DecisionKind::Absolute,
            explanation: format!(
                "\"{first}\" qualified by \"{second}\": a third of the way from {:.0}% toward {:.0}% of the way from \"{}\" to \"{}\", so {:.0}%",
                p * 100.0,
                q * 100.0,
                ctx.label_min,
                ctx.label_max,
                ctx.position(z) * 100.0
            ),
            error: None,
            position: None,
            rule: Some("a level qualified after \"but\" by one on the other side".into()),
        })
    }

    /// A verb of change followed in its clause by "to" ("increase the pressure to medium", "turn
    /// it down to 30%", "lower the pressure to a moderate level"): the prompt with the verb's
    /// words through "to" taken out, and those words; `None` without such a verb.
    fn change_to_level(&self, prompt: &str) -> Option<(String, String)> {
        let toks = tokenize(prompt);
        let lex = &self.lexicon;
        // ("back off to 60"; "back to where we started" is an earlier style.)
        let verb = toks.iter().enumerate().position(|(k, t)| {
            let retreat =
                lex.is_retreat_verb(t) && !(t.as_str() == "back" && toks.get(k + 1).is_some_and(|n| n == "to"));
            lex.change_verb(t).is_some()
                || lex.is_control_verb(t)
                || retreat
                || lex.magnitude(t).is_some_and(|_| !lex.is_absolute_magnitude(t))
                    && !matches!(t.as_str(), "more" | "less" | "most" | "least" | "little" | "all" | "no" | "zero")
        })?;
        let to = verb + 1 + toks[verb + 1..].iter().take_while(|t| t.as_str() != CLAUSE).position(|t| t == "to")?;
        toks.get(to + 1).filter(|t| t.as_str() != CLAUSE)?;
        let text: Vec<&str> =
            toks[..verb].iter().chain(&toks[to + 1..]).map(|t| if t == CLAUSE { "," } else { t.as_str() }).collect();
        Some((text.join(" "), toks[verb..=to].join(" ")))
    }

    /// Another kind of axis whose own words the end labels use more than the intensity words
    /// ("move slowly" / "move quickly": speed), with a reasoner reading that axis's words; `None`
    /// when the labels speak of intensity as much (or are read with an axis's words already).
    fn reader_for_labels(&self, ctx: &StyleContext) -> Option<(String, BuiltinReasoner)> {
        let words: Vec<String> = tokenize(&ctx.label_min).into_iter().chain(tokenize(&ctx.label_max)).collect();
        let strong = |lex: &Lexicon| words.iter().filter(|w| lex.ownership(w) == crate::Ownership::Strong).count();
        let own = strong(&self.lexicon);
        self.lexicon
            .other_axes()
            .iter()
            .map(|(kind, lex)| (strong(lex), kind, lex))
            .filter(|(n, ..)| *n > own)
            .max_by_key(|(n, ..)| *n)
            .map(|(_, kind, lexicon)| {
                (kind.clone(), BuiltinReasoner { lexicon: lexicon.clone(), fallback: self.fallback.clone() })
            })
    }

    /// [`Reasoner::decide`] without the note on typing slips.
    fn decide_words(&self, ctx: &StyleContext, prompt: &str) -> Decision {
        self.decide_rewritten(ctx, prompt, 0)
    }

    /// [`Self::decide_words`] after `depth` rewrites of the prompt. Each rewrite reads what is
    /// left again; after [`MAX_REWRITES`] the prompt is read as it is (a prompt made of hundreds
    /// of such phrases would otherwise take time and stack in proportion to their square).
    fn decide_rewritten(&self, ctx: &StyleContext, prompt: &str, depth: usize) -> Decision {
        if depth < MAX_REWRITES {
            if let Some(d) = self.decide_by_rewrite(ctx, prompt, depth) {
                return d;
            }
        }
        self.decide_read(ctx, prompt)
    }

    /// The decision of a prompt-level rewrite (a correction, a span, a limit, …), if one applies.
    fn decide_by_rewrite(&self, ctx: &StyleContext, prompt: &str, depth: usize) -> Option<Decision> {
        // What is left read again, the rewrite said before its explanation.
        let reread = |rest: &str, why: String| {
            let mut d = self.decide_rewritten(ctx, rest, depth + 1);
            d.explanation = format!("{why}: {}", d.explanation);
            d
        };
        if let Some((rest, marker)) = corrected(prompt) {
            return Some(reread(&rest, format!("read what follows \"{marker}\"")));
        }
        if let Some((rest, said)) = up_to_eleven(prompt) {
            return Some(reread(&rest, format!("read \"{said}\" as past the top of a dial of ten: the most")));
        }
        if let Some((rest, span)) = between_numbers(prompt) {
            return Some(reread(&rest, format!("read \"{span}\" as its middle")));
        }
        // "closer to firm than to medium", "nearer to loose than tight": between the two, a third
        // of the way from the first toward the second (was the first level itself).
        if let Some((near, far)) = closer_to(prompt) {
            let (a, b) = (self.decide_rewritten(ctx, &near, depth + 1), self.decide_rewritten(ctx, &far, depth + 1));
            if a.kind == DecisionKind::Absolute && b.kind == DecisionKind::Absolute && a.z != b.z {
                let z = ctx.clamp(a.z + (b.z - a.z) / 3.0);
                return Some(Decision {
                    z,
                    kind: DecisionKind::Absolute,
                    explanation: format!(
                        "closer to \"{near}\" ({:.0}%) than to \"{far}\" ({:.0}%): a third of the way from the first toward the second, {:.0}% of the way from \"{}\" to \"{}\"",
                        ctx.position(a.z) * 100.0,
                        ctx.position(b.z) * 100.0,
                        ctx.position(z) * 100.0,
                        ctx.label_min,
                        ctx.label_max
                    ),
                    error: None,
                    position: None,
                    rule: Some("closer to one level than to another".into()),
                });
            }
        }
        // "halfway between that and the firmest": the middle of the current style and a level.
        if let Some((level, said)) = between_now_and(prompt) {
            let d = self.decide_rewritten(ctx, &level, depth + 1);
            if d.kind == DecisionKind::Absolute {
                let z = ctx.clamp(0.5 * (ctx.current() + d.z));
                return Some(Decision {
                    z,
                    kind: DecisionKind::Absolute,
                    explanation: format!(
                        "halfway between the current style (z {:.4}) and \"{level}\" ({said}; {})",
                        ctx.current_policy(),
                        d.explanation
                    ),
                    error: None,
                    position: None,
                    rule: Some("between the current style and a level".into()),
                });
            }
        }
        // "split the difference" after a change: the middle of the last two styles (without one,
        // the middle of the range, as the lexicon's phrase).
        let split = tokenize(prompt).windows(3).any(|w| w[0] == "split" && w[1] == "the" && w[2] == "difference");
        let prompt = if split && !ctx.history.is_empty() { "between the last two" } else { prompt };
        // "halfway between the first and the second", "between the last two": the middle of two
        // earlier styles.
        if let Some((a, b, said)) = between_earlier(prompt) {
            let (da, db) = (self.decide_rewritten(ctx, &a, depth + 1), self.decide_rewritten(ctx, &b, depth + 1));
            // ("the last one" is the current style: kept, not gone back to.)
            let found = |d: &Decision, part: &str| {
                d.kind == DecisionKind::Absolute
                    || d.kind == DecisionKind::Unchanged && asks_recall(&tokenize(part)) == Some(Recall::Last)
            };
            if found(&da, &a) && found(&db, &b) {
                return Some(Decision {
                    z: ctx.clamp(0.5 * (da.z + db.z)),
                    kind: DecisionKind::Absolute,
                    explanation: format!(
                        "halfway between \"{a}\" (z {:.4}) and \"{b}\" (z {:.4}) ({said})",
                        ctx.shown_z(da.z),
                        ctx.shown_z(db.z)
                    ),
                    error: None,
                    position: None,
                    rule: Some("between two earlier styles".into()),
                });
            }
        }
        if let Some(rest) = without_approximation(prompt) {
            return Some(reread(&rest, "read \"more or less\" as \"about\"".to_string()));
        }
        if let Some((rest, said)) = cannot_take(prompt) {
            return Some(reread(&rest, format!("read \"{said}\" as a complaint (\"too …\")")));
        }
        if let Some((rest, limit)) = self.limited_step(prompt) {
            return Some(reread(&rest, format!("read \"{limit}\" as a small step")));
        }
        // "firmer, but not the firmest": the step, kept short of the end it goes toward (at most
        // half of the way left to it; was read as the level "not the firmest", 80 %, so from
        // 90 % "firmer but not max" went down).
        if let Some((rest, bound)) = self.bounded_short_of_end(prompt) {
            let d = self.decide_rewritten(ctx, &rest, depth + 1);
            if d.kind == DecisionKind::Relative {
                let (from, to) = (ctx.position(ctx.current()), ctx.position(d.z));
                let end = if to > from { 1.0 } else { 0.0 };
                if (end - from).abs() < 1e-9 || (to - from).abs() < 1e-12 {
                    return Some(Decision {
                        z: ctx.current(),
                        kind: DecisionKind::Unchanged,
                        explanation: format!(
                            "read \"{bound}\" as a bound short of the end the step goes toward, and the current style is at that end already; kept it"
                        ),
                        error: None,
                        position: None,
                        rule: Some(SHORT_OF_END_RULE.into()),
                    });
                }
                let cap = from + 0.5 * (end - from);
                let capped = (to - cap) * (end - from) > 0.0;
                let position = if capped { cap } else { to };
                let explanation = if capped {
                    format!(
                        "read \"{bound}\" as a bound short of that end: {}, kept to half of the way left to the end ({:.0}% of the range)",
                        d.explanation,
                        position * 100.0
                    )
                } else {
                    format!(
                        "read \"{bound}\" as a bound short of that end, which the step stays short of: {}",
                        d.explanation
                    )
                };
                return Some(Decision {
                    z: ctx.clamp(ctx.z_min + position * ctx.range()),
                    kind: DecisionKind::Relative,
                    explanation,
                    error: None,
                    position: None,
                    rule: Some(SHORT_OF_END_RULE.into()),
                });
            }
        }
        // "more than medium but less than max", "above light and below medium": between the
        // two levels named.
        if let Some(d) = self.bounded_level(ctx, prompt) {
            return Some(d);
        }
        // "firm but gentle", "press hard but carefully": a level qualified by the other side.
        if let Some(d) = self.qualified_level(ctx, prompt, depth) {
            return Some(d);
        }
        // "loose is good, but a bit tighter", "medium, but a little firmer": the level, then the
        // step from it (the comparative was read as a level and averaged with it).
        if let Some(d) = self.level_then_step(ctx, prompt, depth) {
            return Some(d);
        }
        // "increase the pressure to medium", "reduce it to the minimum": the level named after
        // "to" (when what follows names one; "reduce it to avoid scratches" is read whole).
        if let Some((rest, change)) = self.change_to_level(prompt) {
            let mut d = self.decide_rewritten(ctx, &rest, depth + 1);
            if d.kind == DecisionKind::Absolute {
                d.explanation = format!("read \"{change}\" as going to the level it names: {}", d.explanation);
                return Some(d);
            }
        }
        // "too much, go to 40%", "too hard, make it a 3": a level said by a number after a
        // complaint or a step is where to go (it was averaged with the step, or left out).
        self.number_after_a_step(ctx, prompt, depth)
    }

    /// The level a number names in a prompt's last clause, when what comes before it is a step
    /// or a complaint ("that's too soft, set it to 7", "a bit much. back off to around 60").
    fn number_after_a_step(&self, ctx: &StyleContext, prompt: &str, depth: usize) -> Option<Decision> {
        let toks = tokenize(prompt);
        let cut = toks.iter().rposition(|t| t == CLAUSE).filter(|&k| k > 0 && k + 1 < toks.len())?;
        let tail = &toks[cut + 1..];
        let numbered = (0..tail.len()).any(|k| tail[k].ends_with('%') || crate::phrases::number_at(tail, k).is_some());
        if !numbered {
            return None;
        }
        let level = self.decide_rewritten(ctx, &clause_text(tail), depth + 1);
        let by_number = level
            .rule
            .as_deref()
            .is_some_and(|r| ["percentage", "number", "rating", "level with no scale"].iter().any(|w| r.contains(w)));
        if level.kind != DecisionKind::Absolute || !by_number {
            return None;
        }
        let head = clause_text(&toks[..cut]);
        (self.decide_rewritten(ctx, &head, depth + 1).kind == DecisionKind::Relative).then(|| Decision {
            explanation: format!("read the level after \"{head}\": {}", level.explanation),
            ..level
        })
    }

    /// [`Self::decide_words`] of a prompt read as it is, word by word.
    fn decide_read(&self, ctx: &StyleContext, prompt: &str) -> Decision {
        let toks = tokenize(prompt);
        if let Some(d) = self.remembered(ctx, &toks) {
            return d;
        }
        // "too much", "not enough" right after a step: of that step (after "a bit softer", "not
        // enough" is softer still); with no step before, of the style ("too much" is too intense).
        if let (Some((over, share)), Some((start, step))) = (step_was_off(&toks), last_move(ctx)) {
            let z = if over { start + step * (1.0 - share) } else { ctx.current() + step * share };
            let (what, rule) = if over {
                (
                    format!("went too far: took back {:.0}% of it", share * 100.0),
                    "a step that went too far, partly taken back",
                )
            } else {
                (
                    format!("did not go far enough: took {:.0}% of it again", share * 100.0),
                    "a step that did not go far enough, taken further",
                )
            };
            return Decision {
                z: ctx.clamp(z),
                kind: DecisionKind::Relative,
                explanation: format!(
                    "the last step (from z {:.4}, {:+.4} in z) {what}",
                    ctx.shown_z(start),
                    ctx.shown_z(start + step) - ctx.shown_z(start)
                ),
                error: None,
                position: None,
                rule: Some(rule.into()),
            };
        }
        // "z = 0.3", "set the latent to -0.2": the policy's z itself.
        if let Some(z) = crate::phrases::latent_value(&toks) {
            return match z.as_slice() {
                [z] => latent_decision(ctx, *z),
                _ => Decision {
                    z: ctx.current(),
                    kind: DecisionKind::Unchanged,
                    explanation: format!(
                        "the latent has one dimension, the prompt gives {} values for z; kept the current style",
                        z.len()
                    ),
                    error: None,
                    position: None,
                    rule: Some("the latent value given (\"z = 0.3\")".into()),
                },
            };
        }
        // "how firm is it now?", "is this the firmest?": a question, not a request.
        if asks_about_now(&toks, &self.lexicon) {
            let at = ctx.position(ctx.current()) * 100.0;
            return Decision {
                z: ctx.current(),
                kind: DecisionKind::Unchanged,
                explanation: format!(
                    "a question about the current style, not a request: kept it ({at:.0}% of the way from \"{}\" to \"{}\")",
                    ctx.label_min, ctx.label_max
                ),
                error: None,
                position: None,
                rule: Some("a question about the current style".into()),
            };
        }
        // "at 8 cm", "0.12 m/s": a value in the unit the end labels are written in.
        if let Some(d) = crate::quantity::decide(ctx, prompt) {
            return d;
        }
        // "-0.3" alone (and not a value of the style): no share, setting or percentage.
        let negative = crate::phrases::only_number(&toks).filter(|(_, v, _)| *v < 0.0 && dial_steps(&toks).is_none());
        if let Some((_, v, _)) = negative {
            return Decision {
                z: ctx.current(),
                kind: DecisionKind::Unchanged,
                explanation: format!(
                    "a negative number alone ({v}) is no share of the range, setting or value of this style; kept \
                     the current style (\"z = {v}\" sets the latent itself)"
                ),
                error: None,
                position: None,
                rule: Some("a negative number alone".into()),
            };
        }
        let by_words = self.orientation(ctx);
        let oriented = by_words.or_else(|| self.amount_orientation(ctx));
        let high_at_max = oriented.unwrap_or(true);
        let to_z = |q: f64| {
            let p = if high_at_max { q } else { 1.0 - q };
            ctx.clamp(ctx.z_min + p.clamp(0.0, 1.0) * ctx.range())
        };
        let to_q = |z: f64| {
            let p = ((z - ctx.z_min) / ctx.range()).clamp(0.0, 1.0);
            if high_at_max {
                p
            } else {
                1.0 - p
            }
        };
        let intense_label = if high_at_max { &ctx.label_max } else { &ctx.label_min };
        // "just a little", "lots" where the end labels are amounts ("pour a little water" /
        // "pour a lot of water"): that amount.
        if let Some((level, words)) = self.amount_alone(&toks, ctx).filter(|_| by_words.is_none() && oriented.is_some())
        {
            return Decision {
                z: to_z(level),
                kind: DecisionKind::Absolute,
                explanation: format!(
                    "absolute (\"{words}\" {level:.2}, an amount as the end labels name them): {:.0}% of the way toward \"{intense_label}\"",
                    level * 100.0
                ),
                error: None,
                position: None,
                rule: Some("an amount alone, where the labels are amounts".into()),
            };
        }
        let orientation_note = if oriented.is_none() {
            " (the labels name no intensity; z_max taken as the more intense end)"
        } else {
            ""
        };
        // Labels that name no intensity name no height either: "up", "higher" are more of it.
        let r = if by_words.is_none() {
            let plain = BuiltinReasoner { lexicon: self.lexicon.without_height(), fallback: None };
            plain.read(prompt, &self.label_words(ctx, high_at_max))
        } else {
            self.read(prompt, &self.label_words(ctx, high_at_max))
        };
        let to_z = |q: f64| to_z(q);
        let unchanged = |why: String, rule: &str| Decision {
            z: ctx.current(),
            kind: DecisionKind::Unchanged,
            explanation: why,
            error: None,
            position: None,
            rule: Some(rule.to_string()),
        };
        let rules = |signals: &[&Signal]| {
            let mut out: Vec<&str> = Vec::new();
            for s in signals {
                if !out.contains(&s.rule.as_str()) {
                    out.push(&s.rule);
                }
            }
            Some(out.join("; "))
        };

        // Of the styles this conversation has had (its start, then every turn's), the one nearest
        // the intense end (`most`) or the gentle one.
        let extreme_tried = |most: bool| {
            let tried = ctx.history.first().map(|t| t.z_before).into_iter().chain(ctx.history.iter().map(|t| t.z));
            let key = |z: f64| if most { to_q(z) } else { -to_q(z) };
            tried.max_by(|a, b| key(*a).total_cmp(&key(*b)))
        };
        // "the firmest you've done so far", "the loosest one yet": of the styles this conversation
        // has had, the one nearest that end.
        let superlative = match r.signals.as_slice() {
            [s] if !s.comparative && (s.q >= 1.0 || s.q <= 0.0) && !ctx.history.is_empty() => Some(s.q >= 1.0),
            _ => None,
        };
        // ("back to the tightest one", "the firmest again": one tried before.)
        let returns = toks.iter().any(|t| matches!(t.as_str(), "back" | "again" | "return" | "returning"));
        if let Some(most) = superlative.filter(|_| names_styles_so_far(&toks) || returns) {
            if let Some(z) = extreme_tried(most) {
                let end = if most { "most" } else { "least" };
                return Decision {
                    z,
                    kind: DecisionKind::Absolute,
                    explanation: format!(
                        "of the styles tried so far, the {end} intense (z {:.4}; \"{}\")",
                        ctx.shown_z(z),
                        r.signals[0].word
                    ),
                    error: None,
                    position: None,
                    rule: Some("the most or least intense style so far".into()),
                };
            }
        }
        // "tighter than you've ever done", "lighter than ever before": a step past the style
        // nearest that end of those tried so far (was a step from the current style).
        // "softer than the firmest so far", "firmer than the gentlest one yet": the end the words
        // after "than" name picks the style the step starts from (was the comparative's end).
        let is_end = |q: f64| q <= 0.0 || q >= 1.0;
        let named_end = r.from_level.as_ref().filter(|(l, _)| is_end(*l)).map(|(l, _)| *l >= 1.0);
        let past_all = match r.signals.as_slice() {
            [s] if s.comparative && s.direction != 0.0 && !ctx.history.is_empty() => {
                Some((s.direction > 0.0, named_end, &s.word))
            }
            [a, b] if !ctx.history.is_empty() && named_end.is_none() => {
                let (c, e) = if a.comparative { (a, b) } else { (b, a) };
                (c.comparative && c.direction != 0.0 && !e.comparative && is_end(e.q)).then_some((
                    c.direction > 0.0,
                    Some(e.q >= 1.0),
                    &c.word,
                ))
            }
            _ => None,
        };
        let than_ever =
            toks.iter().any(|t| t == "than") && (toks.iter().any(|t| t == "ever") || names_styles_so_far(&toks));
        if let Some((up, end, word)) = past_all.filter(|_| than_ever) {
            let from_most = end.unwrap_or(up);
            if let Some(z) = extreme_tried(from_most) {
                let step = self.step_size(&r).0;
                let q = (to_q(z) + if up { step } else { -step }).clamp(0.0, 1.0);
                return Decision {
                    z: to_z(q),
                    kind: DecisionKind::Relative,
                    explanation: format!(
                        "a step of {:.0}% of the range {} the {} intense style tried so far (z {:.4}; \"{}\"), so {:.0}% of the way toward \"{intense_label}\"{orientation_note}",
                        step * 100.0,
                        match (from_most == up, up) {
                            (true, _) => "past",
                            (false, true) => "up in intensity from",
                            (false, false) => "down in intensity from",
                        },
                        if from_most { "most" } else { "least" },
                        ctx.shown_z(z),
                        word,
                        q * 100.0
                    ),
                    error: None,
                    position: None,
                    rule: Some("a step past the styles tried so far".into()),
                };
            }
        }
        // "looser than the first one": a step from that earlier style; "as tight as the first
        // one": that style.
        let mut r = r;
        if let Some((recall, at)) = recall_at(&toks).filter(|_| !r.signals.is_empty()) {
            let near = &toks[at.saturating_sub(3)..at];
            // "like the first one but a bit lighter", "same as the start, only firmer": a step
            // from that style, as after "than".
            let likeness = near.iter().any(|t| t == "like" || t == "same")
                && r.signals.iter().any(|s| s.comparative && s.direction != 0.0);
            let mut than = near.iter().any(|t| t == "than") || likeness;
            let mut as_as = near.iter().any(|t| t == "as") && toks[..at.saturating_sub(3)].iter().any(|t| t == "as");
            // "as tight as the last one but a little looser": a step from that style (was kept:
            // "as the last style").
            if as_as && r.signals.iter().any(|s| s.comparative && s.direction != 0.0) {
                (as_as, than) = (false, true);
            }
            // "as firm as at the start" before any change: the style now.
            if let (true, Err(why)) = (as_as, recall_target(ctx, recall)) {
                return unchanged(
                    format!("{why}; kept the current style"),
                    "an earlier style by its place (\"as tight as the first one\")",
                );
            }
            if let (true, Ok((z, which))) = (than || as_as, recall_target(ctx, recall)) {
                if as_as && recall == Recall::Last {
                    return unchanged(
                        "as the last style, which is the current one: kept it".into(),
                        "an earlier style by its place (\"as tight as the first one\")",
                    );
                }
                if as_as {
                    return Decision {
                        z: ctx.clamp(z),
                        kind: DecisionKind::Absolute,
                        explanation: format!("as {which}: went back to it (z {:.4})", ctx.shown_z(z)),
                        error: None,
                        position: None,
                        rule: Some("an earlier style by its place (\"as tight as the first one\")".into()),
                    };
                }
                r.from_level = Some((to_q(z), which));
            }
        }
        let directional: Vec<&Signal> = r.signals.iter().filter(|s| s.direction != 0.0).collect();
        let comparatives: Vec<&Signal> = directional.iter().copied().filter(|s| s.comparative).collect();
        let absolutes: Vec<&Signal> = r.signals.iter().filter(|s| !s.comparative).collect();
        // Comparatives make a prompt relative when it says "than before"/"again"/"still" or
        // names no absolute style besides; mixed descriptions ("softly, with lighter pressure")
        // are read as absolute.
        let relative = !comparatives.is_empty()
            && (r.anchor || absolutes.is_empty())
            && !r.from_midpoint
            && r.from_level.is_none();
        if let Some((level, named)) = &r.from_level {
            let sum: f64 = comparatives.iter().map(|s| s.direction).sum();
            let step = if sum == 0.0 { 0.0 } else { self.step_size(&r).0 };
            let q = (level + sum.signum() * step).clamp(0.0, 1.0);
            return Decision {
                z: to_z(q),
                kind: DecisionKind::Absolute,
                explanation: format!(
                    "absolute: {:.0}% of the range {} from \"{named}\" ({:.0}% of the way toward \"{intense_label}\"), so {:.0}%{orientation_note}",
                    step * 100.0,
                    if sum > 0.0 { "up in intensity" } else { "down in intensity" },
                    level * 100.0,
                    q * 100.0,
                ),
                error: None,
                position: None,
                rule: Some("a step measured from a named level (\"softer than the maximum\")".into()),
            };
        }
        if r.from_midpoint && !comparatives.is_empty() {
            let sum: f64 = comparatives.iter().map(|s| s.direction).sum();
            let step = if r.small {
                self.lexicon.step_small
            } else if r.large {
                self.lexicon.step_large
            } else {
                self.lexicon.step_normal
            };
            let q = (0.5 + sum.signum() * step).clamp(0.0, 1.0);
            return Decision {
                z: to_z(q),
                kind: DecisionKind::Absolute,
                explanation: format!(
                    "absolute: {:.0}% of the range from the middle toward \"{}\"{orientation_note}",
                    step * 100.0,
                    if sum > 0.0 {
                        intense_label
                    } else if high_at_max {
                        &ctx.label_min
                    } else {
                        &ctx.label_max
                    }
                ),
                error: None,
                position: None,
                rule: Some("comparative measured from the middle (\"than normal\")".into()),
            };
        }

        if r.signals.is_empty() {
            if let Some(recall) = r.recall {
                if recall == Recall::Last {
                    return unchanged(
                        "the last style is the current one: kept it".into(),
                        "an earlier style by its place (\"back to the start\", \"the first one\")",
                    );
                }
                return match recall_target(ctx, recall) {
                    Ok((z, which)) => Decision {
                        z: ctx.clamp(z),
                        kind: DecisionKind::Absolute,
                        explanation: format!("went back to {which} (z {:.4})", ctx.shown_z(z)),
                        error: None,
                        position: None,
                        rule: Some("an earlier style by its place (\"back to the start\", \"the first one\")".into()),
                    },
                    Err(why) => unchanged(format!("{why}; kept the current style"), "an earlier style by its place"),
                };
            }
            if r.undo {
                let count = undo_count(&tokenize(prompt));
                let changes = if count > 1 { format!("last {count} changes") } else { "last change".into() };
                return match undo_target(ctx, count) {
                    // "go back a bit", "go back a little": half of the way back.
                    Some(z) if r.small && !r.large && count == 1 => {
                        let z = ctx.current() + 0.5 * (z - ctx.current());
                        Decision {
                            z: ctx.clamp(z),
                            kind: DecisionKind::Relative,
                            explanation: format!(
                                "went half of the way back to the style before the last change (z {:.4})",
                                ctx.shown_z(z)
                            ),
                            error: None,
                            position: None,
                            rule: Some(PARTIAL_UNDO_RULE.into()),
                        }
                    }
                    Some(z) => Decision {
                        z: ctx.clamp(z),
                        kind: DecisionKind::Absolute,
                        explanation: format!("went back to the style before the {changes} (z {:.4})", ctx.shown_z(z)),
                        error: None,
                        position: None,
                        rule: Some(UNDO_RULE.into()),
                    },
                    None => unchanged("there is no change to take back yet; kept the current style".into(), "undo"),
                };
            }
            if r.other_end {
                let p = ctx.position(ctx.current());
                if (p - 0.5).abs() < 1e-9 {
                    return unchanged(
                        "the current style is the middle of the range, so neither end is the other one; kept it".into(),
                        "the other end of the range",
                    );
                }
                let (z, label) = if p < 0.5 { (ctx.z_max, &ctx.label_max) } else { (ctx.z_min, &ctx.label_min) };
                return Decision {
                    z,
                    kind: DecisionKind::Absolute,
                    explanation: format!(
                        "the other end of the range from the current style ({:.0}% of the way from \"{}\" to \"{}\"): \"{label}\"",
                        p * 100.0,
                        ctx.label_min,
                        ctx.label_max
                    ),
                    error: None,
                    position: None,
                    rule: Some("the other end of the range".into()),
                };
            }
            if r.opposite {
                return match (last_move(ctx), ctx.z_prev) {
                    (Some((start, step)), _) => Decision {
                        z: ctx.clamp(start - step),
                        kind: DecisionKind::Relative,
                        explanation: format!(
                            "took the last step the other way from where it started (z {:.4}, {:+.4} in z)",
                            ctx.shown_z(start),
                            ctx.shown_z(start - step) - ctx.shown_z(start)
                        ),
                        error: None,
                        position: None,
                        rule: Some(CORRECTION_RULE.into()),
                    },
                    (None, Some(z)) => Decision {
                        z: ctx.clamp(ctx.z_min + ctx.z_max - z),
                        kind: DecisionKind::Absolute,
                        explanation: "the opposite: the current style mirrored about the middle of the range".into(),
                        error: None,
                        position: None,
                        rule: Some("the opposite: mirrored about the middle".into()),
                    },
                    (None, None) => {
                        unchanged("there is no style yet to do the opposite of; kept the middle".into(), "opposite")
                    }
                };
            }
            if r.repeat && !r.kept {
                let times = r.times.unwrap_or(1);
                return match last_move(ctx) {
                    Some((_, step)) => {
                        // "a bit more in that direction": a small step that way.
                        let sized = r.that_way && (r.small || r.large || r.step.is_some()) && step != 0.0;
                        let (size, size_name) = self.step_size(&r);
                        let step = if sized { step.signum() * size * ctx.range() } else { step };
                        let z = ctx.clamp(ctx.current() + step * times as f64);
                        let said = if times > 1 { format!(" {times} times") } else { String::new() };
                        let end = if z == ctx.current() { " (already at the end of the range)" } else { "" };
                        let what = if sized {
                            format!("a {size_name} step the way the last step went{said}")
                        } else {
                            format!("repeated the last step{said}")
                        };
                        Decision {
                            z,
                            kind: DecisionKind::Relative,
                            explanation: format!("{what} ({step:+.4} in z){end}"),
                            error: None,
                            position: None,
                            rule: Some("repeat the last step".into()),
                        }
                    }
                    None => unchanged(
                        "there is no step to repeat (the last turn was not a step); kept the current style".into(),
                        "repeat the last step",
                    ),
                };
            }
            if r.unchanged {
                // "I didn't ask for softer" right after a step that way: take it back.
                let intensity = |step: f64| if high_at_max { step } else { -step };
                if let (Some(way), Some((start, step))) = (r.refused, last_move(ctx)) {
                    if intensity(step) * way > 0.0 && r.signals.is_empty() {
                        return Decision {
                            z: ctx.clamp(start),
                            kind: DecisionKind::Absolute,
                            explanation: format!(
                                "the last step ({:+.4} in z) went the way the prompt did not ask for: took it back (z {:.4})",
                                ctx.shown_z(start + step) - ctx.shown_z(start),
                                ctx.shown_z(start)
                            ),
                            error: None,
                            position: None,
                            rule: Some("a step said not to be wanted, taken back".into()),
                        };
                    }
                }
                return unchanged("asked to keep the current style".into(), "keep");
            }
            return self.similarity_fallback(ctx, prompt, high_at_max, &to_q, &to_z);
        }

        if relative {
            let used: Vec<&Signal> = if comparatives.is_empty() { directional.clone() } else { comparatives.clone() };
            let sum: f64 = used.iter().map(|s| s.direction).sum();
            if sum == 0.0 {
                return unchanged(
                    "the prompt asks for both more and less intensity; kept the current style".into(),
                    "contradiction",
                );
            }
            let direction = sum.signum();
            let (step, size) = self.step_size(&r);
            let from = if r.from_midpoint { ctx.midpoint() } else { ctx.current() };
            let q = (to_q(from) + direction * step).clamp(0.0, 1.0);
            let z = to_z(q);
            let words: Vec<&str> = used.iter().map(|s| s.word.as_str()).collect();
            let start = if ctx.z_prev.is_some() { "the previous z" } else { "the midpoint (no previous z)" };
            return Decision {
                z,
                kind: DecisionKind::Relative,
                explanation: format!(
                    "relative ({}): a {size} step of {:.0}% of the range {} intensity from {start}, toward \"{}\"{orientation_note}",
                    words.join(", "),
                    step * 100.0,
                    if direction > 0.0 { "up in" } else { "down in" },
                    if direction > 0.0 { intense_label } else if high_at_max { &ctx.label_min } else { &ctx.label_max },
                ),
                error: None,
                position: None,
                rule: rules(&used),
            };
        }

        // "not firm, gentle", "gentle instead of firm": a style said not to be wanted only counts
        // when nothing says which one is.
        let wanted: Vec<&Signal> = r.signals.iter().filter(|s| !s.rule.ends_with(", negated")).collect();
        let used: Vec<&Signal> = if wanted.is_empty() { r.signals.iter().collect() } else { wanted };
        let q = used.iter().map(|s| s.q).sum::<f64>() / used.len() as f64;
        let words: Vec<String> = used.iter().map(|s| format!("{} {:.2}", s.word, s.q)).collect();
        Decision {
            z: to_z(q),
            kind: DecisionKind::Absolute,
            explanation: format!(
                "absolute ({}): {:.0}% of the way toward \"{intense_label}\"{orientation_note}",
                words.join(", "),
                q * 100.0
            ),
            error: None,
            position: None,
            rule: rules(&used),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokenizer_keeps_words_numbers_and_clauses() {
        assert_eq!(
            tokenize("Don't press, too-hard! 70% 0.5."),
            vec!["dont", "press", "|", "too", "hard", "|", "70%", "0.5"]
        );
        assert!(tokenize("").is_empty());
        // Letters said three or more times: twice, or once where that is a short word of degree.
        assert_eq!(
            tokenize("loooser, veeery moooore 1000 tighterrr"),
            vec!["looser", "|", "very", "more", "1000", "tighterr"]
        );
        // A sign before a number stays on it; a hyphen between words or numbers splits them.
        assert_eq!(tokenize("z=-0.3, +2 −1"), vec!["z", "-0.3", "|", "+2", "-1"]);
        assert_eq!(
            tokenize("a 1-5 scale, low-medium, - 3"),
            vec!["a", "1", "5", "scale", "|", "low", "medium", "|", "3"]
        );
        assert_eq!(tokenize("¡Más fuerte, s'il vous plaît!"), vec!["más", "fuerte", "|", "sil", "vous", "plaît", "|"]);
    }
}
