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
    asks_recall, asks_undo, felt_no_change, last_move, names_styles_so_far, recall_at, recall_target, step_was_off,
    times_said, undo_count, undo_target, Recall, CORRECTION_RULE, PARTIAL_UNDO_RULE, UNDO_RULE,
};
use crate::lexicon::{Form, Lexicon};
use crate::rewrites::{
    between_earlier, between_now_and, between_numbers, cannot_take, corrected, dial_steps, inclusive_bounds,
    modal_negation, range_segments, signed_steps, signs, surface_distance, up_to_eleven, without_approximation,
};
use crate::tokens::{clause_start, clause_text, tokenize, CLAUSE};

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

/// One piece of evidence about the intensity.
#[derive(Clone, Debug, PartialEq)]
struct Signal {
    /// Target q in [0, 1] this piece of evidence points at (absolute reading).
    q: f64,
    /// Direction (+1 more intense, −1 less) for a relative reading; 0 for midpoint evidence.
    direction: f64,
    comparative: bool,
    word: String,
    /// Which rule read it ("pole word", "WordNet synonym of \"taut\"", "phrasal verb", …).
    rule: String,
}

impl Signal {
    /// A relative step in `direction` (+1 more intense), pointing 60 % of the way to that end
    /// when read as an absolute.
    fn step(direction: f64, word: String, rule: String) -> Self {
        Signal { q: q_of(direction, 0.6), direction, comparative: true, word, rule }
    }
}

/// What a prompt says, before deciding.
#[derive(Clone, Debug, Default)]
struct Reading {
    signals: Vec<Signal>,
    verbs: Vec<Signal>,
    anchor: bool,
    unchanged: bool,
    repeat: bool,
    small: bool,
    large: bool,
    /// "than normal/average/usual": a comparative measured from the middle, not from z_prev.
    from_midpoint: bool,
    /// "softer than the maximum", "a notch above the lightest": the level (q) a step is measured
    /// from, and the words that name it.
    from_level: Option<(f64, String)>,
    /// "undo that", "go back to how it was": the style before the last change.
    undo: bool,
    /// "the opposite", "no, the other way": the last step taken the other way from where it
    /// started (a correction of its direction), or the style mirrored about the middle of the range.
    opposite: bool,
    /// "the other extreme", "the opposite end": the end of the range farther from the current style.
    other_end: bool,
    /// A step size the prompt gives as a share of the range ("10% firmer", "by a third").
    step: Option<f64>,
    /// A set phrase that keeps the style was said ("keep doing that"): its "keep" repeats no step.
    kept: bool,
    /// "back to the start", "like the first one": an earlier style by its place.
    recall: Option<Recall>,
    /// "twice", "three more times": how many times to repeat the last step.
    times: Option<usize>,
    /// "not softer", "I didn't ask for softer": the way of a comparative said not to be wanted
    /// (+1 more intense).
    refused: Option<f64>,
}

impl Reading {
    /// One comparative said again, for emphasis ("harder, harder!", "more more more").
    fn repeated_comparative(&self) -> bool {
        let words: Vec<&str> = self.signals.iter().filter(|s| s.comparative).map(|s| s.word.as_str()).collect();
        words.iter().enumerate().any(|(k, w)| words[k + 1..].contains(w))
    }
}

/// "times" after a count ("3 times", "two more times") counts repeats of a step, whatever an
/// axis's lexicon makes of "time".
fn counts_repeats(w: &str) -> bool {
    w == "times"
}

/// Whether a word is any word of a lexicon's axis (owned, related to its poles, its noun, a
/// verb of change or an amount): a prompt with one says something of that axis.
fn names_of_axis(lex: &Lexicon, w: &str) -> bool {
    lex.ownership(w) != crate::Ownership::None
        || lex.pole(w).is_some()
        || lex.noun(w).is_some()
        || lex.change_verb(w).is_some()
        || lex.magnitude(w).is_some()
}

/// Words that open the place after a preposition ("a spot on the corner", "crumbs on it").
const PLACE_DETERMINERS: &[&str] =
    &["the", "it", "this", "that", "my", "your", "his", "her", "its", "their", "our", "a"];

/// How many prompt-level rewrites one prompt goes through at most ([`BuiltinReasoner::decide_words`]).
const MAX_REWRITES: usize = 8;

/// A negation before a pole word.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Negation {
    None,
    /// "not firm", "don't press hard".
    Plain,
    /// "not too firm".
    Too,
    /// "not so hard", "not as tight".
    Comparison,
}

/// Pole words that, said of "it", describe the thing handled rather than how it is handled ("be
/// gentle, it's delicate"): a reason for that style, not a complaint about it.
const OF_THE_THING: &[&str] = &["delicate", "tender", "fragile", "sensitive"];
/// Words that may open a clause before its subject ("hmm, it's tight", "but it's loose").
const INTERJECTIONS: &[&str] =
    &["but", "and", "now", "oh", "hmm", "ugh", "wow", "well", "hey", "ok", "okay", "man", "honestly"];
/// Subjects that begin a description of what the robot is doing now ("you're rushing").
pub(crate) const NOW_SUBJECTS: &[&str] = &["youre", "its", "theyre"];
/// Auxiliaries of such a description ("the cloth is barely moving").
const NOW_AUX: &[&str] = &["is", "are", "was", "were"];

/// Words that follow a verb rather than an adjective ("set the …", "set it …", "set to …").
const VERB_OBJECTS: &[&str] = &["the", "it", "to", "this", "that", "my", "your", "its", "them", "a", "an"];
const SKIP_BEFORE_NOUN: &[&str] =
    &["the", "a", "an", "some", "of", "your", "my", "its", "that", "this", "amount", "level", "bit", "lot", "much"];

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

/// A share written as a word, in percent: "half", "a third", "two thirds", "a quarter",
/// "three quarters" (`prev` is the word before).
fn fraction_word(prev: Option<&str>, w: &str) -> Option<f64> {
    let one = matches!(prev, Some("a" | "one"));
    match w {
        "half" => Some(50.0),
        "third" if one => Some(100.0 / 3.0),
        "thirds" if prev == Some("two") => Some(200.0 / 3.0),
        "quarter" if one => Some(25.0),
        "quarters" if prev == Some("three") => Some(75.0),
        _ => None,
    }
}

/// A share of the range at `i`: "70%", "30 percent", "seventy five percent", "half", "a third";
/// its value in percent, the index of its first word and the index after its last.
fn share_at(toks: &[String], i: usize) -> Option<(f64, usize, usize)> {
    let w = toks[i].as_str();
    let prev = i.checked_sub(1).map(|j| toks[j].as_str());
    let next = toks.get(i + 1).map(String::as_str);
    if let Some(p) = w.strip_suffix('%').and_then(|n| n.parse::<f64>().ok()) {
        return Some((p, i, i + 1));
    }
    // A number word inside a longer one ("five" of "seventy five") is not a share of its own.
    let inside = i.checked_sub(1).and_then(|j| crate::phrases::number_at(toks, j)).is_some_and(|(_, len)| len == 2);
    if let Some((v, len)) = crate::phrases::number_at(toks, i).filter(|_| !inside) {
        if toks.get(i + len).is_some_and(|t| t == "percent") {
            return Some((v, i, i + len + 1));
        }
    }
    // ("half as hard" is a step, read at its pole word.)
    let p = (next != Some("as")).then(|| fraction_word(prev, w)).flatten()?;
    let start = if matches!(prev, Some("a" | "one" | "two" | "three")) { i - 1 } else { i };
    Some((p, start, i + 1))
}

/// Whether a prompt only asks how the style is now: it opens with a question word ("how firm is
/// it now?", "what pressure are you using", "is this the firmest?", "are you pressing hard?"),
/// has one clause, and neither asks for something ("how about firmer?", "is it possible to press
/// harder?", "can you …") nor complains ("is it too hard?", "why so gentle?").
fn asks_about_now(toks: &[String], lexicon: &Lexicon) -> bool {
    let first = toks.first().map(String::as_str).unwrap_or("");
    let second = toks.get(1).map(String::as_str).unwrap_or("");
    // ("do it harder" is a request; "do you …" a question.)
    // ("what a weak wipe" is an exclamation.)
    let question = matches!(first, "how" | "whats" | "which" | "is" | "are" | "was")
        || first == "what" && !matches!(second, "a" | "an")
        || first == "do" && matches!(second, "you" | "we" | "i" | "they")
        // ("do it three times" is a request; "does it …" a question.)
        || first == "does" && matches!(second, "it" | "that" | "this");
    // A comparative or a change in a question suggests it ("is firmer better?", "does it need
    // more pressure?").
    let suggests = toks.iter().any(|t| {
        matches!(t.as_str(), "more" | "less" | "better" | "need" | "needs" | "should")
            || lexicon.pole(t).is_some_and(|(_, f)| f == Form::Comparative)
    });
    let one_clause = toks.iter().filter(|t| t.as_str() != CLAUSE).count() > 1
        && toks.iter().position(|t| t == CLAUSE).is_none_or(|k| k == toks.len() - 1);
    let asks = toks.iter().any(|t| {
        matches!(
            t.as_str(),
            "about"
                | "if"
                | "possible"
                | "able"
                | "can"
                | "could"
                | "would"
                | "please"
                | "mind"
                | "too"
                | "again"
                | "maybe"
                | "try"
                // rhetorical: "are you even pressing?", "is it not too soft?"
                | "even"
                | "not"
                | "barely"
                | "hardly"
                | "still"
                | "anymore"
                | "really"
        )
    });
    // A set phrase in question form is the phrase ("what's the rush?").
    let phrase = !crate::phrases::set_phrases(toks, lexicon.idioms()).is_empty();
    question && one_clause && !asks && !suggests && !phrase
}

/// A subject (or subject and auxiliary) that says what the robot is doing now: "that's",
/// "it's", "you're", "this is", "it was".
fn says_now(subject: Option<&str>) -> bool {
    matches!(subject, Some(w) if NOW_SUBJECTS.contains(&w) || NOW_AUX.contains(&w) || w == "thats")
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

fn q_of(direction: f64, strength: f64) -> f64 {
    (0.5 + 0.5 * direction * strength.clamp(0.0, 1.0)).clamp(0.0, 1.0)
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

    /// A pole word, from the lexicon or else a WordNet adjective related to one, with the rule
    /// that found it; an axis noun ("tightness") is not read as its adjective's stem.
    /// After a share at `i` ("30%", "a quarter"): the end it is a share of — "of the way to
    /// gentle" (−1), "of full pressure" (+1), "of the way from gentle to firm" (+1) — and the
    /// words that said so. A pole word after "from" is where the way starts.
    fn fraction_toward(&self, toks: &[String], i: usize) -> Option<(f64, Vec<usize>)> {
        let mut from: Option<(f64, usize)> = None;
        let mut after_from = false;
        for (j, w) in toks.iter().enumerate().take(i + 8).skip(i + 1) {
            let w = w.as_str();
            if w == CLAUSE {
                break;
            }
            let polarity = match self.pole_word(w) {
                Some((pole, ..)) => Some(pole.polarity),
                None if self.lexicon.is_extreme(w) => self.lexicon.magnitude(w),
                None => None,
            };
            match (polarity, w) {
                (Some(p), _) if after_from && from.is_none() => {
                    from = Some((p, j));
                    after_from = false;
                }
                (Some(p), _) => return Some((p, from.iter().map(|f| f.1).chain([j]).collect())),
                (None, "from") => after_from = true,
                (None, "of" | "the" | "way" | "to" | "toward" | "towards" | "up" | "a" | "an" | "and") => {}
                (None, _) if self.lexicon.noun(w).is_some() => {}
                _ => break,
            }
        }
        // "a quarter of the way from gentle": away from that end.
        from.map(|(p, j)| (-p, vec![j]))
    }

    /// Whether "to" follows the word at `j` (within two words) and a style word follows it
    /// ("… up to max", "… down to medium", "… to 30%").
    fn names_target_after_to(&self, toks: &[String], j: usize) -> bool {
        let lex = &self.lexicon;
        let Some(to) = (j + 1..toks.len().min(j + 3)).find(|&k| toks[k] == "to") else { return false };
        toks.iter().skip(to + 1).take(3).take_while(|t| t.as_str() != CLAUSE).any(|t| {
            let t = t.as_str();
            self.pole_word(t).is_some()
                || lex.is_midpoint(t)
                || lex.is_extreme(t)
                || t.strip_suffix('%').is_some_and(|n| n.parse::<f64>().is_ok())
        })
    }

    /// "more", "less" or a pole word in its comparative form ("firmer", "looser").
    fn comparative_word(&self, w: &str) -> bool {
        matches!(w, "more" | "less") || self.pole_word(w).is_some_and(|(_, f, _)| f == Form::Comparative)
    }

    fn pole_word(&self, w: &str) -> Option<(crate::lexicon::Pole, Form, String)> {
        if !(self.lexicon.is_exact_pole(w) || self.lexicon.noun(w).is_none()) {
            return None;
        }
        if let Some((p, f)) = self.lexicon.pole(w) {
            return Some((p, f, "pole word".into()));
        }
        // A word of step size or degree ("noticeably", "considerably") says how much, even where
        // WordNet relates it to a pole ("noticeable" is similar to "powerful").
        if self.lexicon.is_large_step(w) || self.lexicon.is_small_step(w) || self.lexicon.degree(w).is_some() {
            return None;
        }
        // A verb form ("tightened") is a change verb, not an adjective.
        if self.lexicon.change_verb(w).is_some()
            && !self.lexicon.related_adjective(w).is_some_and(|(_, f)| f == Form::Base)
        {
            return None;
        }
        self.lexicon.related_adjective(w).map(|(r, f)| (r.pole, f, r.describe()))
    }

    /// Degree factor from the up to two words before `i` (stopping at a clause end).
    fn degree_before(&self, toks: &[String], i: usize) -> f64 {
        let mut factor = 1.0;
        for back in 1..=2 {
            let Some(j) = i.checked_sub(back) else { break };
            let w = toks[j].as_str();
            if w == CLAUSE {
                break;
            }
            if let Some(f) = self.lexicon.degree(w) {
                factor *= f;
            } else if self.lexicon.is_midpoint(w) && back == 1 {
                // "moderately firm", "medium-firm"
                factor *= 0.55;
            } else if !matches!(w, "a" | "of" | "more" | "less" | "much" | "yet" | "even" | "but") {
                break;
            }
        }
        factor
    }

    /// The negation among the three words before `i` (five past a verb's object: "don't pull it so
    /// tight"): "not too"/"not overly" (a moderate,
    /// same-side reading), "not so"/"not as" (a comparison: less of it than now), or plain.
    fn negation_before(&self, toks: &[String], i: usize) -> Negation {
        let mut kind = Negation::Plain;
        // "don't pull it so tight", "don't push the cloth so hard": past the verb's object.
        let object =
            (1..=3).any(|b| i.checked_sub(b).is_some_and(|j| matches!(toks[j].as_str(), "it" | "them" | "the")));
        let reach = if object { 5 } else { 3 };
        for back in 1..=reach {
            let Some(j) = i.checked_sub(back) else { break };
            let w = toks[j].as_str();
            if w == CLAUSE {
                break;
            }
            // "not too firm", "not crazy firm", "not super tight": not excessively so.
            if matches!(w, "too" | "overly" | "excessively") || self.lexicon.degree(w).is_some_and(|f| f >= 1.4) {
                kind = Negation::Too;
            } else if (matches!(w, "so" | "as") || w == "that" && back == 1) && kind == Negation::Plain {
                // "that" right before the word is a degree: "don't push that hard".
                kind = Negation::Comparison;
            }
            if self.lexicon.is_negation(w) {
                return kind;
            }
        }
        Negation::None
    }

    /// Whether a verb that changes the level ("soften", "loosen", "reduce", "tighten") comes
    /// earlier in the clause of `i`. The particle of an intensity verb ("press down", "bear
    /// down") is part of that verb, not a change downward: "push down a bit more" is more force.
    fn changes_before(&self, toks: &[String], i: usize) -> bool {
        let lex = &self.lexicon;
        let start = clause_start(toks, i);
        (start..i).rev().any(|k| {
            let t = toks[k].as_str();
            let particle = t == "down" && k > start && lex.verb(&toks[k - 1]).is_some();
            lex.change_verb(t).is_some()
                || (lex.magnitude(t).is_some()
                    && !particle
                    && !lex.is_absolute_magnitude(t)
                    && !matches!(t, "more" | "less" | "little" | "most" | "least"))
        })
    }

    /// Whether the "up" or "down" at `i` completes a verb that gives it no direction ("wipe down
    /// the table", "clean it up", "the cloth is bunching up"): such a verb up to three words
    /// before it in its clause, with no word of the style between them.
    fn neutral_particle(&self, toks: &[String], i: usize) -> bool {
        let lex = &self.lexicon;
        let start = clause_start(toks, i).max(i.saturating_sub(3));
        (start..i).rev().find(|&k| lex.is_neutral_verb(&toks[k])).is_some_and(|k| {
            toks[k + 1..i].iter().all(|t| {
                lex.verb(t).is_none()
                    && lex.change_verb(t).is_none()
                    && !lex.is_control_verb(t)
                    && !lex.is_retreat_verb(t)
                    && self.pole_word(t).is_none()
                    && lex.magnitude(t).is_none()
            })
        })
    }

    /// A phrasal verb at `i` ("crank it up", "dial it back a notch", "back off", "ease up"):
    /// its direction (+1 more intense), the particle's index, and the rule.
    fn phrasal(&self, toks: &[String], i: usize) -> Option<(f64, usize, String)> {
        let lex = &self.lexicon;
        let w = toks[i].as_str();
        let retreat = lex.is_retreat_verb(w);
        // Intensity verbs ("press down", "push down") keep their own reading: the particle is
        // literal there. One that is also a verb of retreat ("pull") retreats with its particle
        // ("pull away", "pull back"), and keeps its reading without one ("pull it tight").
        if lex.verb(w).is_some() && !retreat {
            return None;
        }
        let own = lex.change_verb(w).map(|r| (r.pole.polarity, r.describe())).or_else(|| {
            lex.magnitude(w).filter(|_| !lex.is_spatial(w) && w != "all").map(|m| (m, "magnitude verb".to_string()))
        });
        let control = lex.is_control_verb(w);
        if own.is_none() && !retreat && !control {
            return None;
        }
        let mut noun = 1.0;
        for (j, t) in toks.iter().enumerate().skip(i + 1).take(7) {
            let t = t.as_str();
            if t == CLAUSE {
                return None;
            }
            // "chill out", "let it out a bit" (as a seam is let out): less.
            if t == "out" && retreat && matches!(w, "let" | "chill" | "calm") {
                return Some((-1.0, j, format!("phrasal verb \"{w} … out\" (retreat)")));
            }
            if let Some(p) = lex.particle(t) {
                let (direction, why) = match &own {
                    // "ease up", "loosen up", "tighten it up": the particle completes the verb
                    Some((d, why)) => (*d * noun, format!("phrasal verb \"{w} … {t}\" ({why})")),
                    None if retreat && (p < 0.0 || t == "up") => (-1.0, format!("phrasal verb \"{w} {t}\" (retreat)")),
                    None if control => (p * noun, format!("phrasal verb \"{w} … {t}\" (level set by the particle)")),
                    None => return None,
                };
                return Some((direction, j, why));
            }
            if let Some(n) = lex.noun(t) {
                noun = n;
            } else if self.pole_word(t).is_some() || lex.magnitude(t).is_some() && !matches!(t, "little" | "all") {
                return None;
            }
        }
        None
    }

    /// Whether "enough" follows the word at `i` within two words ("not firm enough", "not
    /// pressing hard enough").
    fn enough_after(toks: &[String], i: usize) -> bool {
        toks.iter().skip(i + 1).take(2).take_while(|t| t.as_str() != CLAUSE).any(|t| t == "enough")
    }

    /// Whether the word at `i` says what the robot is doing now rather than what to do: it
    /// follows a subject or an auxiliary ("you're barely touching it", "it barely touches",
    /// "that barely made contact", "the cloth is hardly moving", "there's hardly any pressure"),
    /// not a causative verb's object ("make it barely touch the table").
    fn describes_now(toks: &[String], i: usize) -> bool {
        let Some(j) = i.checked_sub(1) else { return false };
        if Self::asks_for(toks, i) {
            return false;
        }
        let before = j.checked_sub(1).map(|k| toks[k].as_str());
        match toks[j].as_str() {
            w if NOW_SUBJECTS.contains(&w) || NOW_AUX.contains(&w) => true,
            "thats" | "theres" | "has" | "have" | "had" | "been" | "am" | "im" => true,
            // "I can barely see it touching", "we could hardly feel it".
            "can" | "could" => matches!(before, Some("i" | "we")),
            "you" | "it" | "that" | "this" | "they" => !matches!(
                before,
                Some("make" | "let" | "have" | "get" | "keep" | "leave" | "allow" | "help" | "want" | "need" | "see")
            ),
            _ => false,
        }
    }

    /// Whether the clause before `i` asks for what follows rather than saying what is ("make
    /// sure it's barely touching", "I'd like it pressing harder").
    fn asks_for(toks: &[String], i: usize) -> bool {
        let start = clause_start(toks, i);
        (start..i).any(|k| match toks[k].as_str() {
            "sure" | "ensure" | "until" | "want" | "wanna" | "prefer" | "keep" => true,
            // "I'd like it pressing harder", not "it feels like you're barely touching it".
            "like" => k > 0 && matches!(toks[k - 1].as_str(), "id" | "would" | "wed" | "i" | "we"),
            _ => false,
        })
    }

    /// Whether the verb at `i` says, in the progressive, what the robot is doing now ("you're
    /// rushing", "it's crushing the cloth", "you are crawling"): said without praise, a complaint.
    fn in_progress(&self, toks: &[String], i: usize) -> bool {
        // "like you're scrubbing a burnt pan", "as if it's dusting": a likeness asked for.
        let likeness = i.checked_sub(2).is_some_and(|k| matches!(toks[k].as_str(), "like" | "if" | "though"));
        !likeness
            && !Self::asks_for(toks, i)
            && toks[i].ends_with("ing")
            && i.checked_sub(1).is_some_and(|j| {
                let w = toks[j].as_str();
                NOW_SUBJECTS.contains(&w) || NOW_AUX.contains(&w)
            })
            && !self.praises(toks)
    }

    /// Whether the verb at `i`, in the progressive, is said not to happen now: "you're not
    /// pressing at all", "it isn't even scrubbing", "you aren't pressing", and the doubting
    /// question "are you even pressing?".
    fn not_doing(&self, toks: &[String], i: usize) -> bool {
        if !toks[i].ends_with("ing") || Self::asks_for(toks, i) || self.praises(toks) {
            return false;
        }
        let w = |k: usize| toks[k].as_str();
        let mut k = i;
        let mut even = false;
        while k > 0 && matches!(w(k - 1), "even" | "really" | "actually") {
            even |= w(k - 1) == "even";
            k -= 1;
        }
        let Some(j) = k.checked_sub(1) else { return false };
        let subject_before = |j: usize| j > 0 && (NOW_SUBJECTS.contains(&w(j - 1)) || NOW_AUX.contains(&w(j - 1)));
        match w(j) {
            "isnt" | "arent" | "wasnt" | "werent" => true,
            "not" | "never" => subject_before(j),
            "you" | "it" => even && j > 0 && matches!(w(j - 1), "are" | "is"),
            _ => false,
        }
    }

    /// Whether the prompt praises or asks to keep ("good", "perfect"): a description in it is then
    /// not a complaint.
    fn praises(&self, toks: &[String]) -> bool {
        (0..toks.len()).any(|k| self.praise_at(toks, k))
    }

    /// Whether the word at `k` praises or asks to keep: "good", "perfect", but not as an
    /// adjective after an article ("give it a good scrub", "a nice firm wipe").
    fn praise_at(&self, toks: &[String], k: usize) -> bool {
        // "nicely", "perfectly": the adverb of a word of praise.
        let adverb = toks[k].strip_suffix("ly").is_some_and(|b| b.len() > 2 && self.lexicon.is_unchanged(b));
        (self.lexicon.is_unchanged(&toks[k]) || adverb)
            && !(k >= 1
                && matches!(toks[k - 1].as_str(), "a" | "an")
                && toks.get(k + 1).is_some_and(|t| t.as_str() != CLAUSE))
    }

    /// "that's not gentle", "it isn't tight", "you're not being gentle": a plain negation of the
    /// word at `i` right after a subject that says what the robot does now (not a request: "make
    /// sure it's not tight" asks for loose), with only "being"/"very"-like words between.
    fn negated_description(&self, toks: &[String], i: usize) -> bool {
        let start = clause_start(toks, i);
        let Some(n) = (start..i)
            .rev()
            .find(|&k| matches!(toks[k].as_str(), "not" | "isnt" | "arent" | "wasnt" | "doesnt" | "didnt"))
        else {
            return false;
        };
        let degree = |t: &String| matches!(t.as_str(), "being" | "very" | "really" | "exactly");
        if matches!(toks[n].as_str(), "doesnt" | "didnt") {
            // "it doesn't feel firm", "the fold doesn't look tight": how it seems now.
            let seems = toks.get(n + 1).is_some_and(|t| matches!(t.as_str(), "feel" | "seem" | "look" | "sound"))
                && toks[n + 2..i].iter().all(degree);
            let subject = matches!(toks[start].as_str(), "it" | "that" | "this" | "the" | "your" | "my");
            return seems && subject && n > start && !Self::asks_for(toks, i) && !self.praises(toks);
        }
        let between_ok = toks[n + 1..i].iter().all(degree);
        let subject = if toks[n] == "not" { n.checked_sub(1).map(|k| toks[k].as_str()) } else { Some("its") };
        between_ok && says_now(subject) && !Self::asks_for(toks, i) && !self.praises(toks)
    }

    /// "you're being rough", "it's loose", "that was rough", "the fold is loose", "that's a
    /// heavy-handed wipe", "what a weak wipe", "so gentle": the clause only says what the robot does or did, with the word at `i`
    /// (degree words and an article may come between). Said without praise, that is a complaint.
    /// A subject is needed at the clause's start (after an interjection): "a wipe that is firm"
    /// and "make it loose" ask for it.
    fn describes_state(&self, toks: &[String], i: usize) -> bool {
        let start = clause_start(toks, i);
        let mut k = i;
        while k > start {
            let w = toks[k - 1].as_str();
            if matches!(w, "a" | "an" | "bit" | "kind" | "sort" | "of" | "being" | "so" | "still" | "now")
                || self.lexicon.degree(w).is_some()
            {
                k -= 1;
            } else if w == "and" && k >= start + 2 && Self::nice_and(toks, k - 1) {
                k -= 2;
            } else {
                break;
            }
        }
        // The subject and its verb, then only interjections before them.
        let before = &toks[start..k];
        let verb = |w: &str| NOW_AUX.contains(&w) || matches!(w, "looks" | "feels" | "seems" | "felt" | "looked");
        // "so weak!", "so gentle": an exclamation, no request.
        if before.is_empty() && toks.get(start).is_some_and(|t| t == "so") && start < i {
            return true;
        }
        let subject_len = match before {
            [.., s] if NOW_SUBJECTS.contains(&s.as_str()) || s == "thats" => 1,
            // "what a weak wipe", "such a gentle touch": an exclamation about it.
            [.., s] if matches!(s.as_str(), "what" | "such") && k < i && matches!(toks[k].as_str(), "a" | "an") => 1,
            [.., s, v]
                if matches!(s.as_str(), "it" | "that" | "this" | "you" | "they") && verb(v)
                    || s == "you" && v == "are" =>
            {
                2
            }
            [.., d, _, v] if matches!(d.as_str(), "the" | "this" | "that" | "your") && verb(v) => 3,
            // "you're pressing so hard", "it's folding it really loosely": what it is doing, how.
            [.., s, v] if NOW_SUBJECTS.contains(&s.as_str()) && v.ends_with("ing") => 2,
            [.., s, a, v]
                if matches!(s.as_str(), "you" | "it") && NOW_AUX.contains(&a.as_str()) && v.ends_with("ing") =>
            {
                3
            }
            _ => return false,
        };
        before[..before.len() - subject_len].iter().all(|w| INTERJECTIONS.contains(&w.as_str()))
    }

    /// "nice and tight", "good and firm": the word before the "and" at `k` praises the one after.
    fn nice_and(toks: &[String], k: usize) -> bool {
        toks[k] == "and" && k >= 1 && matches!(toks[k - 1].as_str(), "nice" | "good" | "lovely")
    }

    /// "almost as hard as you can", "nearly maximum pressure", "just short of full", "not quite
    /// the firmest": the clause before `i` says the end is not quite meant.
    fn short_of_end(&self, toks: &[String], i: usize) -> bool {
        let before = &toks[clause_start(toks, i)..i];
        let n = before.len();
        (n.saturating_sub(5)..n).any(|k| match before[k].as_str() {
            "almost" | "nearly" | "near" | "practically" | "virtually" | "short" | "shy" => true,
            "just" | "bit" | "little" | "hair" | "slightly" => {
                before.get(k + 1).is_some_and(|t| matches!(t.as_str(), "under" | "below" | "short" | "shy"))
            }
            "close" => before.get(k + 1).is_some_and(|t| t == "to"),
            "quite" => k > 0 && self.lexicon.is_negation(&before[k - 1]),
            _ => false,
        })
    }

    /// "of the range", "of the scale" just after `i`.
    /// Whether "middle" at `i` is where a style named before it in the clause applies ("firmer
    /// in the middle", "press harder in the middle of the table"), not the middle of the range
    /// ("keep it in the middle", "somewhere in the middle", "in the middle of the range").
    fn place_of_a_style(&self, toks: &[String], i: usize) -> bool {
        let lex = &self.lexicon;
        !Self::of_the_range(toks, i)
            && (clause_start(toks, i)..i).any(|k| {
                let t = toks[k].as_str();
                self.pole_word(t).is_some() || lex.magnitude(t).is_some() && !matches!(t, "a" | "little")
            })
    }

    fn of_the_range(toks: &[String], i: usize) -> bool {
        let w = |k: usize| toks.get(k).map(String::as_str);
        w(i + 1) == Some("of") && {
            let k = if w(i + 2) == Some("the") { i + 3 } else { i + 2 };
            matches!(w(k), Some("range" | "scale"))
        }
    }

    /// An ordinal just before the superlative at `i` ("second firmest", "the 3rd lightest"):
    /// its index and how many places it is in from the end (1 for "second").
    fn ordinal_before(toks: &[String], i: usize) -> Option<(usize, f64)> {
        let mut k = i.checked_sub(1)?;
        if matches!(toks[k].as_str(), "most" | "least") {
            k = k.checked_sub(1)?; // "the second most gentle"
        }
        let places = match toks[k].as_str() {
            "second" | "2nd" => 1.0,
            "third" | "3rd" => 2.0,
            _ => return None,
        };
        Some((k, places))
    }

    /// "you're leaving it loose", "you left it too slack", "it's been left loose": what the robot
    /// did, said by someone who wanted otherwise — a complaint. "leave it loose" asks for it.
    fn left_so(&self, toks: &[String], i: usize) -> bool {
        let start = clause_start(toks, i);
        let Some(j) = (start..i).rev().take(4).find(|&k| matches!(toks[k].as_str(), "leaving" | "left")) else {
            return false;
        };
        let subject = j.checked_sub(1).filter(|&k| k >= start).map(|k| toks[k].as_str());
        matches!(subject, Some("youre" | "you" | "youve" | "its" | "been" | "is" | "was" | "keep" | "always"))
            && !Self::asks_for(toks, i)
            && !self.praises(toks)
    }

    /// "too hard", "way too low", "overly tight", "why so rough?": the word at `i` said as a
    /// complaint of too much of it (pole words and "low"/"high" alike).
    fn too_before(toks: &[String], i: usize) -> bool {
        (1..=2).any(|back| i.checked_sub(back).is_some_and(|j| matches!(toks[j].as_str(), "too" | "overly")))
            || Self::why_so(toks, i)
    }

    /// "why so rough?", "why are you pressing so hard": "so" before the word in a clause that
    /// asks why — a complaint, like "too".
    fn why_so(toks: &[String], i: usize) -> bool {
        i.checked_sub(1).is_some_and(|j| toks[j] == "so") && toks[clause_start(toks, i)..i].iter().any(|t| t == "why")
    }

    /// "still tight", "still a bit firm": "still" before a plain pole word, with only degree
    /// words between — it is still like that, a complaint like "too".
    fn still_before(&self, toks: &[String], i: usize) -> bool {
        for back in 1..=3 {
            let Some(j) = i.checked_sub(back) else { return false };
            match toks[j].as_str() {
                "still" => return true,
                "a" | "of" | "kind" => {}
                w if self.lexicon.degree(w).is_some() => {}
                _ => return false,
            }
        }
        false
    }

    /// "as firm as possible", "as gently as you can", "as hard as it will go", "as hard as you
    /// safely can" (an adverb before the verb).
    fn as_possible(toks: &[String], i: usize) -> bool {
        let before = i.checked_sub(1).map(|j| toks[j].as_str()) == Some("as");
        let after = toks.get(i + 1).map(String::as_str) == Some("as");
        let then = toks.get(i + 2).map(String::as_str);
        let modal = |k: usize| {
            matches!(
                toks.get(k).map(String::as_str),
                Some("can" | "could" | "possibly" | "will" | "dare" | "go" | "goes" | "gets" | "manage" | "are")
            )
        };
        let adverb = toks.get(i + 3).is_some_and(|w| w.len() > 4 && w.ends_with("ly"));
        let can = modal(i + 3) || adverb && modal(i + 4);
        before
            && after
            && (matches!(then, Some("possible" | "can" | "physically" | "humanly" | "youre"))
                || matches!(then, Some("you" | "it" | "we" | "they")) && can)
    }

    /// "as firm as before", "just as tight as last time", "as hard as it was", "as gently as
    /// that": the same style as now, no step (unless negated: "not as firm as before").
    fn as_before(toks: &[String], i: usize) -> bool {
        let before = i.checked_sub(1).map(|j| toks[j].as_str()) == Some("as");
        let after = toks.get(i + 1).map(String::as_str) == Some("as");
        let then = toks.get(i + 2).map(String::as_str);
        before
            && after
            && !Self::as_possible(toks, i)
            && matches!(
                then,
                Some(
                    "before"
                        | "last"
                        | "previous"
                        | "previously"
                        | "earlier"
                        | "then"
                        | "now"
                        | "it"
                        | "you"
                        | "that"
                        | "this"
                )
            )
    }

    /// Whether the "as" at `j` closes a comparison opened by a negated "as" ("not as tight as",
    /// "isn't quite as firm as").
    fn negated_comparison(&self, toks: &[String], j: usize) -> bool {
        let Some(open) = (j.saturating_sub(3)..j).rev().find(|&k| toks[k] == "as") else { return false };
        (open.saturating_sub(2)..open).any(|k| self.lexicon.is_negation(&toks[k]))
    }

    /// The direction (+1 direct, −1 inverse) of the axis noun after the word at `i` ("too much
    /// pressure", "half as much height"), which it consumes; +1 when none follows.
    fn noun_after(&self, toks: &[String], i: usize, consumed: &mut [bool]) -> f64 {
        match self.head_noun(toks, i) {
            Some((n, j)) if j > i => {
                consumed[j] = true;
                n
            }
            _ => 1.0,
        }
    }

    /// The head noun a magnitude word at `i` talks about: the last axis noun in the run
    /// after it, else the nearest one just before it.
    fn head_noun(&self, toks: &[String], i: usize) -> Option<(f64, usize)> {
        let mut found = None;
        let mut j = i + 1;
        let mut skipped = 0;
        while j < toks.len() && skipped <= 3 {
            let w = toks[j].as_str();
            if w == CLAUSE {
                break;
            }
            if let Some(n) = self.lexicon.noun(w) {
                found = Some((n, j));
            } else if found.is_some() {
                break;
            } else if SKIP_BEFORE_NOUN.contains(&w) || self.pole_word(w).is_some() || self.lexicon.is_midpoint(w) {
                // ("low-medium pressure": the noun is the pressure's.)
                skipped += 1;
            } else {
                break;
            }
            j += 1;
        }
        if found.is_some() {
            return found;
        }
        for back in 1..=3 {
            let Some(j) = i.checked_sub(back) else { break };
            let w = toks[j].as_str();
            if w == CLAUSE {
                break;
            }
            if let Some(n) = self.lexicon.noun(w) {
                return Some((n, j));
            }
        }
        None
    }

    /// Words of a prompt the lexicon does not know, nor the labels, that are one typing slip
    /// from a form of a pole word ("hardr" → "harder"): their index and the word meant.
    fn typos(&self, toks: &[String], label_words: &[(String, f64)]) -> Vec<(usize, String)> {
        toks.iter()
            .enumerate()
            .filter(|(_, t)| !label_words.iter().any(|(lw, _)| lw == *t))
            .filter(|(_, t)| self.pole_word(t).is_none() && self.lexicon.change_verb(t).is_none())
            .filter_map(|(k, t)| {
                self.lexicon
                    .typo_pole(t)
                    .map(|(_, _, meant)| meant)
                    .or_else(|| self.lexicon.typo_noun(t))
                    .or_else(|| self.lexicon.typo_verb(t))
                    .map(|m| (k, m))
            })
            .collect()
    }

    /// What spans several words, read before the words one by one: the lexicon's set phrases
    /// (a step toward more or less of the axis; "don't" before one turns it around) and a rating
    /// on a scale (an absolute position). Their words are consumed.
    fn read_phrases(&self, toks: &[String], consumed: &mut [bool], r: &mut Reading) {
        // Words of approximation say nothing of the style: "roughly 60%", "roughly medium", "just
        // roughly fold it" (before a verb of the task: about, not harshly; "wipe roughly" is
        // still rough; "more or less" is read away before, `without_approximation`).
        for (i, c) in consumed.iter_mut().enumerate().take(toks.len()) {
            let w = |k: usize| toks.get(k).map(String::as_str).unwrap_or("");
            let next = w(i + 1);
            let approximates = next.starts_with(|c: char| c.is_ascii_digit())
                || crate::phrases::number_at(toks, i + 1).is_some()
                || self.lexicon.is_midpoint(next)
                || self.pole_word(next).is_some()
                || matches!(next, "half" | "a" | "an" | "the" | "at" | "around" | "equal" | "as" | "level")
                || self.lexicon.is_neutral_verb(next);
            if matches!(w(i), "roughly" | "approximately") && approximates {
                *c = true;
            }
        }
        // "carry on", "as you were", "leave it as is": keep the style (a style named beside it
        // still counts: "carry on, but softer").
        for (start, idiom) in crate::phrases::set_phrases(toks, self.lexicon.keep_phrases()) {
            if start.checked_sub(1).is_some_and(|j| self.lexicon.is_negation(&toks[j])) {
                continue;
            }
            // "you missed a spot on the corner" is a place, not "spot on".
            let after = toks.get(start + idiom.words.len()).map(String::as_str);
            if idiom.words.last().is_some_and(|w| w == "on") && after.is_some_and(|t| PLACE_DETERMINERS.contains(&t)) {
                continue;
            }
            for c in consumed.iter_mut().skip(start).take(idiom.words.len()) {
                *c = true;
            }
            r.unchanged = true;
            r.kept = true;
        }
        // "something in between", "split the difference": the middle, as a midpoint word.
        for (start, idiom) in crate::phrases::set_phrases(toks, self.lexicon.middle_phrases()) {
            let len = idiom.words.len();
            if start.checked_sub(1).is_some_and(|j| self.lexicon.is_negation(&toks[j])) {
                continue;
            }
            for c in consumed.iter_mut().skip(start).take(len) {
                *c = true;
            }
            r.signals.push(Signal {
                q: 0.5,
                direction: 0.0,
                comparative: false,
                word: toks[start..start + len].join(" "),
                rule: "midpoint phrase".into(),
            });
        }
        for (start, idiom) in crate::phrases::set_phrases(toks, self.lexicon.idioms()) {
            let len = idiom.words.len();
            // "a smidgen harder", "a dash more": an amount before a comparative is its degree.
            let next = toks.get(start + len).map(String::as_str).unwrap_or("");
            let comparative_next = matches!(next, "more" | "less")
                || self.lexicon.pole(next).is_some_and(|(_, f)| f == crate::lexicon::Form::Comparative);
            if idiom.level && idiom.direction < 0.0 && comparative_next {
                for c in consumed.iter_mut().skip(start).take(len) {
                    *c = true;
                }
                r.small = true;
                continue;
            }
            let negated = start.checked_sub(1).is_some_and(|j| self.lexicon.is_negation(&toks[j]));
            // "less elbow grease": less of what the phrase asks more of (the "less" is part of it).
            let less = !idiom.level && start.checked_sub(1).is_some_and(|j| toks[j] == "less");
            let direction = if negated || less { -idiom.direction } else { idiom.direction };
            for c in consumed.iter_mut().skip(start - usize::from(less)).take(len + usize::from(less)) {
                *c = true;
            }
            // "you're being half-hearted", "it's like a feather": a level said of what it does
            // now is a complaint, as a pole word's is (praised, kept).
            if idiom.level && !negated && self.describes_state(toks, start) {
                if self.praises(toks) {
                    r.unchanged = true;
                } else {
                    let rule = "complaint (it says what it does now with a set phrase): a step the other way";
                    r.signals.push(Signal::step(
                        -direction,
                        format!("is {}", toks[start..start + len].join(" ")),
                        rule.into(),
                    ));
                }
                continue;
            }
            // A level reads as a plain pole word would (0.7 of the way to its end), a step as a
            // comparative.
            r.signals.push(Signal {
                q: q_of(direction, if idiom.level { 0.7 } else { 0.6 }),
                direction,
                comparative: !idiom.level,
                word: toks[start..start + len].join(" "),
                rule: if idiom.level { "set phrase (a level)" } else { "set phrase (a step)" }.into(),
            });
        }
        let axis_noun = |t: &str| self.lexicon.noun(t).is_some_and(|n| n > 0.0);
        if let Some(rating) =
            crate::phrases::rating_with(toks, axis_noun).filter(|x| x.words.iter().all(|&k| !consumed[k]))
        {
            let noun = self.head_noun(toks, rating.at).map_or(1.0, |(n, _)| n);
            for &k in &rating.words {
                consumed[k] = true;
            }
            r.signals.push(Signal {
                q: if noun > 0.0 { rating.share } else { 1.0 - rating.share },
                direction: 0.0,
                comparative: false,
                word: rating.words.iter().map(|&k| toks[k].as_str()).collect::<Vec<_>>().join(" "),
                rule: rating.rule.into(),
            });
        }
    }

    /// The size of the step a reading asks for, as a fraction of the range, and what set it: a
    /// share the prompt gives, else its small or large words (both: a normal step).
    fn step_size(&self, r: &Reading) -> (f64, &'static str) {
        match (r.step, r.small, r.large) {
            (Some(step), _, _) => (step, "given"),
            (None, true, false) => (self.lexicon.step_small, "small"),
            (None, false, true) => (self.lexicon.step_large, "large"),
            (None, false, false) if r.repeated_comparative() => (self.lexicon.step_large, "large (said again)"),
            _ => (self.lexicon.step_normal, "normal"),
        }
    }

    /// Everyday turns of phrase rewritten into words the reader takes as meant, before it reads
    /// them: politeness with "too much" in it, "not as much", "any firmer and …", a doubted complaint, an amount
    /// after a verb of change, "little" before a comparative, the work said to be done, "as loose
    /// as the loosest", "halfway between X and Y" and "nothing" before a level.
    fn everyday_rewrites(&self, toks: &mut Vec<String>) {
        // "without any pressure", "without force": none of it, as "no pressure"; "without much
        // pressure": little of it (were unread).
        let mut i = 0;
        while i + 1 < toks.len() {
            if toks[i] == "without" {
                let (skip, with) = match toks[i + 1].as_str() {
                    "any" | "the" => (2, "no"),
                    "much" => (2, "little"),
                    _ => (1, "no"),
                };
                if toks.get(i + skip).is_some_and(|t| self.lexicon.noun(t).is_some_and(|n| n > 0.0)) {
                    toks.splice(i..i + skip, [with.to_string()]);
                }
            }
            i += 1;
        }
        // "don't stop pressing", "never stop scrubbing": go on as now (were "stop pressing", the
        // gentlest end); "not even a little firm": not firm.
        let mut i = 0;
        while i + 2 < toks.len() {
            let dont = matches!(toks[i].as_str(), "dont" | "never") && matches!(toks[i + 1].as_str(), "stop" | "quit");
            if dont && toks[i + 2].ends_with("ing") && self.lexicon.verb(&toks[i + 2]).is_some() {
                toks.splice(i..i + 3, ["keep", "doing", "that"].map(String::from));
            } else if toks[i] == "not"
                && toks[i + 1] == "even"
                && toks.get(i + 2).is_some_and(|t| t == "a")
                && toks.get(i + 3).is_some_and(|t| matches!(t.as_str(), "little" | "bit"))
                && toks.get(i + 4).is_some_and(|t| self.pole_word(t).is_some())
            {
                toks.drain(i + 1..i + 4);
            }
            i += 1;
        }
        // "halfway back", "part of the way back": back a bit, half of the way.
        let mut i = 0;
        while i + 1 < toks.len() {
            let part = match toks[i..].iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
                ["halfway" | "partway" | "midway", "back", ..] => 2,
                ["half" | "part", "way", "back", ..] => 3,
                ["part" | "half", "of", "the", "way", "back", ..] => 5,
                _ => 0,
            };
            if part > 0 {
                let go = i > 0 && matches!(toks[i - 1].as_str(), "go" | "come" | "move" | "put" | "set");
                let with: &[&str] = if go { &["back", "a", "bit"] } else { &["go", "back", "a", "bit"] };
                toks.splice(i..i + part, with.iter().map(|w| w.to_string()));
            }
            i += 1;
        }
        // "too much, undo that", "too far, go back": the undo says what to do about it.
        if asks_undo(toks) && asks_recall(toks).is_none() {
            while let Some(i) = (0..toks.len().saturating_sub(1))
                .find(|&i| toks[i] == "too" && matches!(toks[i + 1].as_str(), "much" | "far"))
            {
                toks.drain(i..i + 2);
            }
        }
        // "firm over gentle", "I prefer firm to gentle": the first; "more firm than gentle", "less
        // gentle than firm" between two opposite levels: leaning to the one preferred (were the
        // two averaged, and a step up from "gentle").
        let base_pole = |t: &str| self.pole_word(t).filter(|(_, f, _)| *f == Form::Base).map(|(p, ..)| p.polarity);
        let mut i = 0;
        while i + 2 < toks.len() {
            // (The joining word first: two pole-word lookups only where one stands between.)
            let joined = matches!(toks[i + 1].as_str(), "over" | "to" | "than");
            let opposite =
                joined && matches!((base_pole(&toks[i]), base_pole(&toks[i + 2])), (Some(x), Some(y)) if x * y < 0.0);
            let prefers =
                toks[..i].iter().rev().take(4).any(|t| matches!(t.as_str(), "prefer" | "rather" | "preferably"));
            if opposite && (toks[i + 1] == "over" || matches!(toks[i + 1].as_str(), "to" | "than") && prefers) {
                toks.drain(i + 1..i + 3);
            } else if opposite && toks[i + 1] == "than" && i > 0 && matches!(toks[i - 1].as_str(), "more" | "less") {
                let keep = if toks[i - 1] == "more" { toks[i].clone() } else { toks[i + 2].clone() };
                toks.splice(i - 1..i + 3, ["somewhat".to_string(), keep]);
            }
            i += 1;
        }
        // "hold it like an egg", "hold it as if it were glass": handle it so, not "hold" (keep).
        for i in 0..toks.len() {
            if !matches!(toks[i].as_str(), "hold" | "holding") {
                continue;
            }
            let like = toks[i + 1..].iter().take(3).position(|t| matches!(t.as_str(), "like" | "as"));
            if like.is_some_and(|k| toks[i + 2 + k..].iter().take(5).any(|t| self.lexicon.is_fragile(t))) {
                toks[i] = "treat".into();
            }
        }
        // "scrub like crazy", "you're pressing like mad": a degree of the word before, which says
        // the style ("stir like crazy", with no such word, is the set phrase: more).
        let mut i = 1;
        while i + 1 < toks.len() {
            let manner = toks[i] == "like" && matches!(toks[i + 1].as_str(), "crazy" | "mad");
            let said = || {
                toks[clause_start(toks, i)..i]
                    .iter()
                    .any(|t| self.pole_word(t).is_some() || self.lexicon.verb(t).is_some())
            };
            if manner && said() {
                toks.drain(i..i + 2);
            } else {
                i += 1;
            }
        }
        // "a solid 6 out of 10", "a strong 7": a manner of saying the number, no level of its own.
        let mut i = 0;
        while i + 1 < toks.len() {
            let manner =
                matches!(toks[i].as_str(), "solid" | "strong" | "good" | "hard") && i > 0 && toks[i - 1] == "a";
            let number = || {
                toks[i + 1].starts_with(|c: char| c.is_ascii_digit())
                    || crate::phrases::number_at(toks, i + 1).is_some()
            };
            if manner && number() {
                toks.remove(i);
            } else {
                i += 1;
            }
        }
        // "keep the cloth under tension", "under a little tension": tight, as much as said.
        if let Some(i) = toks.iter().position(|t| t == "under") {
            let rest: Vec<&str> = toks[i + 1..].iter().map(String::as_str).collect();
            let said = match rest.as_slice() {
                ["tension", ..] => Some((1, &["tight"][..])),
                ["some" | "slight" | "light" | "mild", "tension", ..] => Some((2, &["slightly", "tight"][..])),
                ["a", "little" | "bit", "tension", ..] => Some((3, &["slightly", "tight"][..])),
                ["a", "bit", "of", "tension", ..] => Some((4, &["slightly", "tight"][..])),
                ["high" | "heavy" | "full" | "great" | "strong", "tension", ..] => Some((2, &["very", "tight"][..])),
                ["a", "lot", "of", "tension", ..] => Some((4, &["very", "tight"][..])),
                _ => None,
            };
            if let Some((len, with)) = said {
                toks.splice(i..=i + len, with.iter().map(|w| w.to_string()));
            }
        }
        // "cut the pressure in half": as "by half", after a word of change; "fold it in half",
        // "fold it in thirds": how the cloth is folded, no style.
        let mut i = 1;
        while i + 1 < toks.len() {
            let parts =
                matches!(toks[i + 1].as_str(), "half" | "halves" | "two" | "thirds" | "three" | "quarters" | "four");
            if toks[i] == "in" && parts {
                let before = &toks[clause_start(toks, i)..i];
                if toks[i + 1] == "half" && before.iter().any(|t| self.lexicon.magnitude(t).is_some()) {
                    toks[i] = "by".into();
                } else if before.iter().any(|t| self.lexicon.is_neutral_verb(t)) {
                    toks.drain(i..i + 2);
                    continue;
                }
            }
            i += 1;
        }
        surface_distance(toks);
        // "if it's not too much trouble", "is it too much to ask": politeness, not a complaint.
        while let Some(i) = (0..toks.len().saturating_sub(2)).find(|&i| {
            toks[i] == "too"
                && toks[i + 1] == "much"
                && (matches!(toks[i + 2].as_str(), "trouble" | "bother" | "hassle")
                    || toks[i + 2] == "to" && toks.get(i + 3).is_some_and(|t| t == "ask"))
        }) {
            let start = if i > 0 && toks[i - 1] == "not" { i - 1 } else { i };
            let end = if toks[i + 2] == "to" { i + 4 } else { i + 3 };
            toks.drain(start..end);
        }
        // "the fold won't stay", "it doesn't hold its shape": it comes apart, work left undone
        // (not "stay", a word of keeping).
        for i in 0..toks.len().saturating_sub(1) {
            let fails = matches!(toks[i].as_str(), "wont" | "doesnt" | "isnt" | "cant" | "didnt" | "wouldnt")
                && matches!(toks[i + 1].as_str(), "stay" | "hold" | "holding" | "staying")
                && toks
                    .get(i + 2)
                    .is_none_or(|t| matches!(t.as_str(), "its" | "together" | "folded" | "put" | "in" | CLAUSE));
            if fails {
                toks.splice(i..i + 2, ["comes".to_string(), "apart".to_string()]);
            }
        }
        // "not as much pressure", "not that much": less; "not quite as much": a bit less.
        while let Some(i) = (0..toks.len().saturating_sub(2)).find(|&i| {
            toks[i] == "not" && {
                let k = if toks[i + 1] == "quite" { i + 2 } else { i + 1 };
                toks.get(k).is_some_and(|t| t == "as" || t == "that") && toks.get(k + 1).is_some_and(|t| t == "much")
            }
        }) {
            let end = if toks[i + 1] == "quite" { i + 4 } else { i + 3 };
            let less: &[&str] = if toks[i + 1] == "quite" { &["a", "bit", "less"] } else { &["less"] };
            // ("not as much as before": the "as before" goes with it.)
            let end = if toks.get(end).is_some_and(|t| t == "as") { end + 1 } else { end };
            let then = if end > i + 3 + usize::from(toks[i + 1] == "quite") { &["than"][..] } else { &[][..] };
            toks.splice(i..end, less.iter().chain(then).map(|w| w.to_string()));
        }
        // "any firmer and it'll break", "any looser and it falls apart": a warning against going
        // that way, as "no firmer" is.
        for i in 0..toks.len().saturating_sub(2) {
            if toks[i] == "any"
                && (i == 0 || toks[i - 1] == CLAUSE)
                && toks[i + 2] == "and"
                && self.comparative_word(&toks[i + 1])
            {
                toks[i] = "no".into();
                toks.truncate(i + 2);
                break;
            }
        }
        // "I don't think it's too hard", "I don't feel it's too loose": no complaint; the "too …"
        // is not read ("I don't think it's firm enough" still asks for more). "I don't want it too
        // soft", "I wouldn't want it too tight": a warning against going that way, as "no softer"
        // is, not the level "not too soft" (from the middle that was a step toward soft).
        for i in 0..toks.len().saturating_sub(1) {
            let doubts = matches!(toks[i].as_str(), "dont" | "didnt" | "doesnt" | "wouldnt")
                && matches!(toks[i + 1].as_str(), "think" | "feel" | "believe" | "reckon" | "want" | "need" | "like");
            if !doubts {
                continue;
            }
            let end = toks[i..].iter().position(|t| t == CLAUSE).map_or(toks.len(), |k| i + k);
            if let Some(k) = (i + 2..end.saturating_sub(1)).find(|&k| toks[k] == "too") {
                if self.pole_word(&toks[k + 1]).is_some() {
                    if matches!(toks[i + 1].as_str(), "want" | "need" | "like") {
                        toks.splice(i..k + 1, ["no".to_string(), "more".to_string()]);
                    } else {
                        toks.drain(k..k + 2);
                    }
                }
            }
            break;
        }
        // "add a little slack", "lose a bit of pressure": the amount is the size of the change,
        // said after its noun ("add some slack a little"), as the reader takes it.
        let mut i = 0;
        while i + 2 < toks.len() {
            let w = toks[i].as_str();
            let change =
                self.lexicon.magnitude(w).is_some() && !self.lexicon.is_extreme(w) && !self.lexicon.is_spatial(w);
            let amount =
                change
                    .then(|| {
                        self.lexicon.amounts().iter().map(|(words, _)| words).find(|words| {
                            toks.len() > i + 1 + words.len() && toks[i + 1..i + 1 + words.len()] == words[..]
                        })
                    })
                    .flatten()
                    .cloned();
            let Some(words) = amount else {
                i += 1;
                continue;
            };
            let mut noun_at = i + 1 + words.len();
            if toks.get(noun_at).is_some_and(|t| t == "of") {
                noun_at += 1;
            }
            if toks.get(noun_at).is_none_or(|t| self.lexicon.noun(t).is_none()) {
                i += 1;
                continue;
            }
            let noun = toks[noun_at].clone();
            toks.splice(i + 1..=noun_at, ["some".to_string(), noun].into_iter().chain(words));
            i += 3;
        }
        // "lil looser", "little firmer": "a little", the size of the step (was the level "little").
        for i in 0..toks.len().saturating_sub(1) {
            if toks[i] == "little"
                && (i == 0 || !matches!(toks[i - 1].as_str(), "a" | "very" | "too"))
                && self.comparative_word(&toks[i + 1])
            {
                toks.insert(i, "a".into());
                break;
            }
        }
        // "it's clean now", "the table looks spotless": the work done, said of the thing handled,
        // names no style (WordNet relates "clean" to "easy"); "it's not clean yet" is work left
        // undone, as "it's still dirty" is. ("as clean as possible" keeps its reading.)
        let mut i = 0;
        while i < toks.len() {
            let describes = |k: usize| {
                k.checked_sub(1).is_some_and(|j| {
                    matches!(
                        toks[j].as_str(),
                        "is" | "its"
                            | "looks"
                            | "look"
                            | "seems"
                            | "was"
                            | "are"
                            | "got"
                            | "now"
                            | "totally"
                            | "all"
                            | "still"
                            | "youre"
                            | "really"
                    )
                })
            };
            // ("it's not cleaning anything", "it doesn't clean": the work is not getting done.)
            let cleaning = matches!(toks[i].as_str(), "cleaning" | "cleans" | "clean");
            if !self.lexicon.is_done(&toks[i]) && !cleaning {
                i += 1;
            } else if i > 0 && toks[i - 1] == "not" && describes(i - 1) {
                toks.splice(i - 1..=i, ["dirty".to_string()]);
            } else if i > 0 && matches!(toks[i - 1].as_str(), "isnt" | "arent" | "wasnt")
                || cleaning && i > 0 && matches!(toks[i - 1].as_str(), "doesnt" | "didnt" | "wont" | "isnt" | "arent")
            {
                toks[i] = "dirty".into();
                toks.remove(i - 1);
            } else if describes(i) {
                toks.remove(i);
            } else {
                i += 1;
            }
        }
        // "as loose as the loosest", "as firm as the firmest one": the level the comparison names
        // (was the mean of "loose" and "loosest").
        let mut i = 0;
        while i + 3 < toks.len() {
            let names_level = |t: &str| self.pole_word(t).is_some() || self.lexicon.is_extreme(t);
            let mut j = i + 3;
            if matches!(toks[j].as_str(), "the" | "a" | "an") {
                j += 1;
            }
            // ("twice as firm as the lightest" is a step from it.)
            let multiplied = i > 0 && matches!(toks[i - 1].as_str(), "twice" | "thrice" | "half" | "times");
            if toks[i] == "as"
                && !multiplied
                && toks[i + 2] == "as"
                && self.pole_word(&toks[i + 1]).is_some()
                && toks.get(j).is_some_and(|t| names_level(t))
            {
                toks.drain(i..i + 3);
            } else {
                i += 1;
            }
        }
        // "halfway between light and medium", "in between medium and firm": the middle of the two
        // levels named ("between light and medium"), not also the middle of the range.
        let mut i = 0;
        while i + 1 < toks.len() {
            let at_between = toks[i + 1] == "between"
                && matches!(toks[i].as_str(), "halfway" | "midway" | "in" | "somewhere" | "half");
            let two_levels = || {
                toks[i + 2..]
                    .iter()
                    .take_while(|t| t.as_str() != CLAUSE)
                    .filter(|t| {
                        self.pole_word(t).is_some() || self.lexicon.is_midpoint(t) || self.lexicon.is_extreme(t)
                    })
                    .nth(1)
                    .is_some()
            };
            if at_between && two_levels() {
                toks.remove(i);
            } else {
                i += 1;
            }
        }
        // "a gentle wipe, nothing heavy": "nothing" right before a pole word negates it;
        // "nothing too gentle" stays the complaint "too gentle", "nothing but light", "nothing
        // more" stay as said.
        for i in 0..toks.len().saturating_sub(1) {
            if toks[i] == "nothing" && self.pole_word(&toks[i + 1]).is_some() {
                toks[i] = "not".into();
            }
        }
    }

    /// Hedged levels rewritten as a degree before the pole word: "firm-ish", "lightish" and "on
    /// the firm side", "on the softer side" are "somewhat firm", "somewhat light", "somewhat soft".
    fn hedges(&self, toks: &mut Vec<String>) {
        let base = |w: &str| -> Option<String> {
            // (a level word of a magnitude too: "high-ish pressure", "lowish tension")
            if self.lexicon.is_exact_pole(w) || self.lexicon.is_absolute_magnitude(w) {
                return Some(w.to_string());
            }
            crate::lexicon::stems(w).into_iter().map(|(s, _)| s).find(|s| self.lexicon.is_exact_pole(s))
        };
        // After a comparison word ("more softish", "as firm-ish as") the hedge is dropped, not
        // made a degree, so the comparison still reaches the pole word.
        let compares = |toks: &[String], k: usize| {
            k.checked_sub(1).is_some_and(|j| {
                matches!(toks[j].as_str(), "more" | "less" | "most" | "least" | "as" | "so" | "too" | "even")
            })
        };
        let mut i = 0;
        while i < toks.len() {
            let w = toks[i].clone();
            // "firm-ish" (tokenized "firm", "ish")
            if w == "ish" && i >= 1 {
                if let Some(b) = base(&toks[i - 1]) {
                    let hedge = if compares(toks, i - 1) { vec![b] } else { vec!["somewhat".to_string(), b] };
                    let n = hedge.len();
                    toks.splice(i - 1..=i, hedge);
                    i += n - 1;
                    continue;
                }
            }
            // "lightish" (a word the lexicon does not know already)
            if self.pole_word(&w).is_none() {
                if let Some(b) = w.strip_suffix("ish").filter(|s| s.len() >= 3).and_then(base) {
                    let hedge = if compares(toks, i) { vec![b] } else { vec!["somewhat".to_string(), b] };
                    let n = hedge.len();
                    toks.splice(i..=i, hedge);
                    i += n;
                    continue;
                }
            }
            // "rather than hard": "instead of hard" (a style not wanted).
            if w == "rather" && toks.get(i + 1).is_some_and(|t| t == "than") {
                toks.splice(i..i + 2, ["instead".to_string(), "of".to_string()]);
                i += 2;
                continue;
            }
            // "on the firm side", "on the softer side"
            if w == "on" && toks.get(i + 1).is_some_and(|t| t == "the") && toks.get(i + 3).is_some_and(|t| t == "side")
            {
                if let Some(b) = base(&toks[i + 2]) {
                    toks.splice(i..i + 4, ["somewhat".to_string(), b]);
                    i += 2;
                    continue;
                }
            }
            i += 1;
        }
    }

    /// Whether a step of a setting follows within three words ("up a notch", "down one level").
    fn setting_step_after(toks: &[String], i: usize) -> bool {
        toks.iter().skip(i + 1).take(3).take_while(|t| t.as_str() != CLAUSE).any(|t| {
            matches!(
                t.as_str(),
                "notch" | "notches" | "level" | "levels" | "step" | "steps" | "setting" | "settings" | "gear" | "click"
            )
        })
    }

    /// Amounts said of an axis noun ("a lot of pressure", "a little tension", "lots of slack"):
    /// a level, from the lexicon's `[amounts]`; a negation just before reads the other side of
    /// the middle, half as far ("not a lot of pressure"). Their words and the noun are consumed.
    fn read_amounts(&self, toks: &[String], consumed: &mut [bool], r: &mut Reading) {
        let lex = &self.lexicon;
        let mut i = 0;
        while i < toks.len() {
            let found = lex.amounts().iter().find(|(words, _)| {
                toks.len() >= i + words.len() && toks[i..i + words.len()].iter().zip(words).all(|(t, w)| t == w)
            });
            let Some((words, level)) = found else {
                i += 1;
                continue;
            };
            let end = i + words.len();
            let noun_at = if toks.get(end).is_some_and(|t| t == "of") { end + 1 } else { end };
            let noun = toks.get(noun_at).and_then(|t| lex.noun(t));
            // "too little pressure" is a complaint, read elsewhere; consumed words belong to a
            // phrase already read.
            let after_too = i.checked_sub(1).is_some_and(|j| toks[j] == "too");
            let Some(noun) = noun.filter(|_| !after_too && (i..=noun_at).all(|k| !consumed[k])) else {
                i += 1;
                continue;
            };
            // "not a lot of pressure", "don't use a lot of force"
            let negated = (1..=2).any(|b| i.checked_sub(b).is_some_and(|j| lex.is_negation(&toks[j])));
            let mut q = if noun > 0.0 { *level } else { 1.0 - level };
            if negated {
                q = 0.5 - 0.5 * (q - 0.5);
            }
            for c in consumed.iter_mut().take(noun_at + 1).skip(i) {
                *c = true;
            }
            r.signals.push(Signal {
                q,
                direction: 0.0,
                comparative: false,
                word: toks[i..=noun_at].join(" "),
                rule: "an amount of the axis noun (a level)".into(),
            });
            i = noun_at + 1;
        }
    }

    /// "softer than the maximum", "slightly less than full pressure", "one notch above the
    /// lightest", "a step down from the firmest", "well below the maximum": a level named after
    /// "than" (with a comparative before it in the clause) or after "above"/"over"/"below"/
    /// "under"/"beneath"/"up from"/"down from" (then an end of the range) is where the step the
    /// prompt asks for is measured from, not the previous style. The middle ("than normal") is
    /// read where the midpoint words are; "than before", "than that" name no level.
    fn read_level_reference(
        &self,
        toks: &[String],
        consumed: &mut [bool],
        r: &mut Reading,
        label_words: &[(String, f64)],
    ) {
        let lex = &self.lexicon;
        for k in 0..toks.len() {
            if consumed[k] {
                continue;
            }
            let prev = k.checked_sub(1).map(|j| toks[j].as_str());
            let (preposition, start) = match (toks[k].as_str(), prev) {
                ("than", _) => (None, k),
                ("above" | "over", _) => (Some(1.0), k),
                ("below" | "under" | "beneath", _) => (Some(-1.0), k),
                ("from", Some("up")) => (Some(1.0), k - 1),
                ("from", Some("down")) => (Some(-1.0), k - 1),
                _ => continue,
            };
            let end = (k + 1..toks.len())
                .find(|&j| matches!(toks[j].as_str(), CLAUSE | "but" | "and" | "please" | "though" | "then"))
                .unwrap_or(toks.len())
                .min(k + 5);
            let phrase = &toks[k + 1..end];
            let Some(first) = phrase.first() else { continue };
            // A noun phrase that names a level: "the lightest", "full pressure", "max", "light
            // pressure" — not "it gently", "the table", "before", "half".
            let names_level = matches!(first.as_str(), "the" | "a" | "an" | "your" | "its" | "my")
                || lex.is_extreme(first)
                || self.pole_word(first).is_some();
            let refuses = phrase.iter().enumerate().any(|(j, t)| {
                lex.is_midpoint(t)
                    || lex.is_anchor(t)
                    || matches!(t.as_str(), "that" | "this" | "now" | "it" | "what" | "you" | "usual")
                    || share_at(toks, k + 1 + j).is_some()
            });
            if !names_level || refuses || (k + 1..end).any(|j| consumed[j]) {
                continue;
            }
            let sub = self.read(&phrase.join(" "), label_words);
            let absolute = !sub.signals.is_empty()
                && sub.signals.iter().all(|s| !s.comparative)
                && !(sub.anchor
                    || sub.unchanged
                    || sub.from_midpoint
                    || sub.step.is_some()
                    || sub.from_level.is_some());
            if !absolute {
                continue;
            }
            let level = sub.signals.iter().map(|s| s.q).sum::<f64>() / sub.signals.len() as f64;
            let clause = &toks[clause_start(toks, k)..k];
            match preposition {
                None => {
                    // "than" compares: a comparative must come before it.
                    let compares = clause.iter().any(|t| {
                        matches!(t.as_str(), "more" | "less" | "fewer")
                            || self.pole_word(t).is_some_and(|(_, form, _)| form == Form::Comparative)
                            || lex.magnitude(t).is_some() && t.ends_with("er")
                    });
                    if !compares {
                        continue;
                    }
                }
                Some(sign) => {
                    // A preposition measures from an end of the range only ("over the table" is
                    // no level, "above light pressure" is not said).
                    if level > 0.05 && level < 0.95 {
                        continue;
                    }
                    // On a height ("below the highest"), up is less intense; a level of the
                    // setting itself goes by the setting ("above the lowest setting").
                    let of_setting = phrase.iter().any(|t| lex.noun(t).is_some_and(|n| n > 0.0));
                    let scale = if !of_setting
                        && phrase.iter().any(|t| lex.is_spatial(t) || lex.noun(t).is_some_and(|n| n < 0.0))
                    {
                        -1.0
                    } else {
                        1.0
                    };
                    let direction = sign * scale;
                    r.signals.push(Signal::step(
                        direction,
                        toks[start..=k].join(" "),
                        "a step from a level named after a preposition".into(),
                    ));
                }
            }
            // "just under max", "just over the minimum": a small step; "well below": a large one.
            match start.checked_sub(1).map(|j| toks[j].as_str()) {
                Some("just") => r.small = true,
                Some("well") => r.large = true,
                _ => {}
            }
            for c in consumed.iter_mut().take(end).skip(start) {
                *c = true;
            }
            r.from_level = Some((level, phrase.join(" ")));
            return;
        }
    }

    /// "the lightest setting plus a little", "max minus a bit", "medium plus": a step from the
    /// level named before "plus" or "minus" (a small one unless the amount after it says "a lot").
    fn read_plus_minus(&self, toks: &[String], consumed: &mut [bool], r: &mut Reading, label_words: &[(String, f64)]) {
        let lex = &self.lexicon;
        let Some(k) = (1..toks.len()).find(|&k| matches!(toks[k].as_str(), "plus" | "minus") && !consumed[k]) else {
            return;
        };
        let start = clause_start(toks, k).max(k.saturating_sub(4));
        let level_words = &toks[start..k];
        if level_words.is_empty() || (start..k).any(|j| consumed[j]) {
            return;
        }
        let sub = self.read(&level_words.join(" "), label_words);
        let absolute = !sub.signals.is_empty()
            && sub.signals.iter().all(|s| !s.comparative)
            && !(sub.anchor || sub.unchanged || sub.from_midpoint || sub.step.is_some() || sub.from_level.is_some());
        if !absolute {
            return;
        }
        // The amount after it: "a little", "a bit", "a lot", or nothing.
        let mut end = k + 1;
        let (mut small, mut large) = (false, false);
        while let Some(t) = toks.get(end).map(String::as_str) {
            if lex.is_small_step(t) {
                small = true;
            } else if lex.is_large_step(t) {
                large = true;
            } else if !matches!(t, "a" | "an" | "some" | "tiny" | "wee") {
                break;
            }
            end += 1;
        }
        let level = sub.signals.iter().map(|s| s.q).sum::<f64>() / sub.signals.len() as f64;
        let direction = if toks[k] == "plus" { 1.0 } else { -1.0 };
        r.signals.push(Signal::step(
            direction,
            toks[k..end].join(" "),
            "a step from a level before \"plus\"/\"minus\"".into(),
        ));
        if large && !small {
            r.large = true;
        } else {
            r.small = true;
        }
        for c in consumed.iter_mut().take(end).skip(start) {
            *c = true;
        }
        r.from_level = Some((level, level_words.join(" ")));
    }

    /// Reads a prompt. `label_words` maps words unique to one end label to that end's
    /// intensity direction.
    fn read(&self, prompt: &str, label_words: &[(String, f64)]) -> Reading {
        let toks = match tokenize(prompt) {
            // "+", "++", "--": more or less, as on a dial.
            t if t.is_empty() => signs(prompt),
            t => t,
        };
        let mut toks = signed_steps(toks);
        range_segments(&mut toks);
        inclusive_bounds(&mut toks);
        // "softer unless it's already soft": the condition says what not to do it for.
        if let Some(u) = toks.iter().position(|t| t == "unless").filter(|&u| u > 0) {
            let end = (u..toks.len()).find(|&k| toks[k] == CLAUSE).unwrap_or(toks.len());
            toks.drain(u..end);
        }
        // "more give", "a little less give": slack, of a cloth.
        for i in 1..toks.len() {
            let amount = matches!(toks[i - 1].as_str(), "more" | "less" | "some" | "no" | "little" | "extra" | "bit");
            let ends = toks.get(i + 1).is_none_or(|t| matches!(t.as_str(), CLAUSE | "in" | "please" | "pls" | "plz"));
            if toks[i] == "give" && amount && ends {
                toks[i] = "slack".into();
            }
        }
        // "chill", "chill pls": "chill out".
        for i in (0..toks.len()).rev() {
            let ends = toks.get(i + 1).is_none_or(|t| {
                matches!(t.as_str(), CLAUSE | "pls" | "please" | "plz" | "man" | "dude" | "bro" | "mate" | "a" | "bit")
            });
            if toks[i] == "chill" && ends {
                toks.insert(i + 1, "out".into());
            }
        }
        for (k, meant) in self.typos(&toks, label_words) {
            toks[k] = meant;
        }
        // "increase the normal force", "less normal load": the physical term, not the middle.
        for i in (1..toks.len().saturating_sub(1)).rev() {
            let after_change = (1..=2).any(|b| {
                i.checked_sub(b).is_some_and(|j| self.lexicon.magnitude(&toks[j]).is_some() && toks[j] != "normal")
            });
            if toks[i] == "normal"
                && matches!(toks[i + 1].as_str(), "force" | "forces" | "load" | "loads")
                && after_change
            {
                toks.remove(i);
            }
        }
        // "further from the table", "further away": farther, a height (elsewhere "further" says
        // to go on: "loosen it further").
        for i in 0..toks.len().saturating_sub(1) {
            if toks[i] == "further" && matches!(toks[i + 1].as_str(), "from" | "away") {
                toks[i] = "farther".into();
            }
        }
        // "it's to hard", "u r pressing 2 hard": "too" misspelt, after what the robot does now.
        for i in 1..toks.len().saturating_sub(1) {
            let before = toks[i - 1].as_str();
            let describes = NOW_SUBJECTS.contains(&before)
                || NOW_AUX.contains(&before)
                || matches!(before, "thats" | "r" | "much" | "far" | "still" | "bit" | "being")
                // "way to hard", but not "the way to firm"
                || before == "way" && (i < 2 || toks[i - 2] != "the")
                || before.len() > 4 && before.ends_with("ing");
            let plain_pole = self.lexicon.pole(&toks[i + 1]).is_some_and(|(_, f)| f == crate::lexicon::Form::Base);
            if matches!(toks[i].as_str(), "to" | "2") && describes && plain_pole {
                toks[i] = "too".into();
            }
        }
        modal_negation(&mut toks);
        self.everyday_rewrites(&mut toks);
        self.hedges(&mut toks);
        // "all the way up" with no verb to set a level with is the highest (a height where the
        // labels name one), "all the way down" the lowest.
        while let Some(i) = (0..toks.len().saturating_sub(3)).find(|&i| {
            toks[i..i + 3].iter().map(String::as_str).eq(["all", "the", "way"])
                && matches!(toks[i + 3].as_str(), "up" | "down")
        }) {
            let verb = toks[..i].iter().rev().take_while(|t| t.as_str() != CLAUSE).any(|t| {
                self.lexicon.is_control_verb(t)
                    || self.lexicon.is_retreat_verb(t)
                    || self.lexicon.change_verb(t).is_some()
            });
            if verb {
                break;
            }
            let end = if toks[i + 3] == "up" { "highest" } else { "lowest" };
            toks.splice(i..i + 4, [end.to_string()]);
        }
        let lex = &self.lexicon;
        let mut r = Reading {
            undo: asks_undo(&toks),
            recall: asks_recall(&toks),
            times: times_said(&toks),
            ..Reading::default()
        };
        let mut consumed = vec![false; toks.len()];
        // "nothing changed", "I can't feel any difference": the last step again.
        if felt_no_change(&toks) {
            r.repeat = true;
            r.anchor = true;
        }
        // "repeat", "two more times": the last step again (the "more" is no intensity).
        for i in 0..toks.len() {
            if toks[i] == "repeat" {
                r.repeat = true;
                r.anchor = true;
            }
            if toks[i] == "more" && toks.get(i + 1).is_some_and(|t| t == "times") && r.times.is_some() {
                consumed[i] = true;
                r.repeat = true;
                r.anchor = true;
            }
            // "twice more", "twice again": the last step twice (the "more" is no intensity).
            if matches!(toks[i].as_str(), "twice" | "thrice")
                && toks.get(i + 1).is_some_and(|t| matches!(t.as_str(), "more" | "again" | "over"))
                && toks.get(i + 2).is_none_or(|t| t == CLAUSE || t == "please")
            {
                consumed[i + 1] = true;
                r.repeat = true;
                r.anchor = true;
            }
            // "do it three times", "3 times": that many times the last step, where the count ends
            // the clause ("three times as hard" is a comparison).
            // ("wipe it 3 times" asks for strokes, which no style sets.)
            let only_do = |ws: &[String]| {
                ws.iter().all(|t| {
                    matches!(
                        t.as_str(),
                        "do" | "it" | "that" | "this" | "the" | "same" | "step" | "again" | "ok" | "now" | "please"
                    ) || crate::phrases::number_at(std::slice::from_ref(t), 0).is_some()
                })
            };
            if toks[i] == "times"
                && r.times.is_some()
                && toks.get(i + 1).is_none_or(|t| t == CLAUSE || t == "please")
                && only_do(&toks[clause_start(&toks, i)..i])
            {
                r.repeat = true;
                r.anchor = true;
            }
        }
        self.read_phrases(&toks, &mut consumed, &mut r);
        self.read_amounts(&toks, &mut consumed, &mut r);
        self.read_level_reference(&toks, &mut consumed, &mut r, label_words);
        if r.from_level.is_none() {
            self.read_plus_minus(&toks, &mut consumed, &mut r, label_words);
        }
        // Shares of the range, found once; "less than half", "over 70%": the share, a small
        // step past it.
        let shares: Vec<Option<(f64, usize, usize)>> = (0..toks.len()).map(|i| share_at(&toks, i)).collect();
        let bounds: Vec<Option<f64>> = shares
            .iter()
            .map(|share| {
                let (_, start, _) = (*share)?;
                let (side, words) = crate::phrases::bound_before(&toks, start)?;
                for k in words {
                    consumed[k] = true;
                }
                Some(side)
            })
            .collect();
        // "up 10%", "add 5%", "-10%", "+20%": a share said as a change, the size of a step
        // ("up" here moves the setting, not the height).
        let mut share_steps: Vec<Option<f64>> = vec![None; toks.len()];
        for (k, share) in shares.iter().enumerate() {
            let Some((_, start, _)) = *share else { continue };
            // ("go up by 10 percent": the word before "by" says which way.)
            // ("move it up by 10%" is where the pad goes: a height.)
            let moves = |k: usize| {
                toks[clause_start(&toks, k)..k]
                    .iter()
                    .any(|t| matches!(t.as_str(), "move" | "lift" | "raise" | "shift" | "slide" | "position"))
            };
            let by = start >= 2
                && toks[start - 1] == "by"
                && matches!(toks[start - 2].as_str(), "up" | "down")
                && !moves(start - 2);
            let at = if by { start - 2 } else { start.wrapping_sub(1) };
            let sign = match toks.get(at).map(String::as_str) {
                Some("up" | "add" | "plus" | "another" | "extra") => 1.0,
                Some("down" | "minus" | "subtract") => -1.0,
                _ => continue,
            };
            for c in consumed.iter_mut().take(start).skip(at) {
                *c = true;
            }
            share_steps[k] = Some(sign);
        }
        for (k, t) in toks.iter().enumerate() {
            let signed = t.strip_suffix('%').filter(|n| n.starts_with(['+', '-']));
            if let Some(v) = signed.and_then(|n| n.parse::<f64>().ok()).filter(|v| v.is_finite() && *v != 0.0) {
                consumed[k] = true;
                r.step = Some((v.abs() / 100.0).min(1.0));
                let rule = "a signed share (\"-10%\"): a step of that size";
                r.signals.push(Signal::step(v.signum(), t.clone(), rule.into()));
            }
        }
        for i in 0..toks.len() {
            let w = toks[i].as_str();
            if w == CLAUSE {
                continue;
            }
            let prev = i.checked_sub(1).map(|j| toks[j].as_str());
            let next = toks.get(i + 1).map(String::as_str);
            // "back a notch", "back one notch", "back a bit": a small step toward less, as "dial
            // it back a notch" is ("a notch" alone repeats the last step; "go back" is an undo).
            let opens = i == clause_start(&toks, i) || matches!(prev, Some("just" | "ok" | "okay" | "now" | "please"));
            let amount = matches!(next, Some("a" | "one"))
                && toks.get(i + 2).is_some_and(|t| {
                    matches!(
                        t.as_str(),
                        "notch" | "bit" | "little" | "touch" | "tad" | "step" | "level" | "click" | "peg"
                    )
                });
            if w == "back" && opens && amount && !consumed[i] {
                r.signals.push(Signal::step(
                    -1.0,
                    toks[i..i + 3].join(" "),
                    "\"back a notch\": a step toward less".into(),
                ));
                r.small = true;
                consumed[i..i + 3].iter_mut().for_each(|c| *c = true);
                continue;
            }
            if consumed[i] && w == "notch" {
                continue;
            }
            // (A word that is a pole of this axis — "small", "big" on a size axis — names a
            // level, not the size of a step.)
            // ("a lighter touch": the noun "touch" after a comparative names no size.)
            let names_amount = w == "little" && prev != Some("a")
                || w == "small" && next.is_some_and(|n| lex.noun(n).is_some())
                || w == "touch" && prev.is_some_and(|p| self.comparative_word(p));
            let prev2 = i.checked_sub(2).map(|j| toks[j].as_str());
            // "quite a bit", "a good bit", "a fair bit" of a change: a large step, not a bit.
            let sizeable_bit = w == "bit"
                && (prev == Some("a") && prev2 == Some("quite")
                    || matches!(prev, Some("good" | "fair")) && prev2 == Some("a"));
            if sizeable_bit {
                r.large = true;
            } else if lex.is_small_step(w) && !lex.is_exact_pole(w) && !names_amount {
                r.small = true;
            }
            // ("too much" is an amount, not the size of a step; "not (by) much" is a small one;
            // "the wrong way, looser" names a direction, not "way looser".)
            let not_much = w == "much" && (prev == Some("not") || prev == Some("by") && prev2 == Some("not"));
            let too_much = w == "much" && prev == Some("too");
            let a_direction = w == "way" && matches!(prev, Some("other" | "wrong" | "that"));
            if not_much {
                r.small = true;
            } else if lex.is_large_step(w) && !lex.is_exact_pole(w) && !too_much && !a_direction {
                r.large = true;
            }
            if matches!(w, "before" | "last" | "previous" | "previously" | "earlier")
                && (matches!(prev, Some("as" | "like")) || toks[..i].iter().any(|t| t == "same"))
            {
                // "not as tight as before", "not quite as firm as last time": less of it than
                // before, a step (read at the pole word).
                if prev == Some("as") && self.negated_comparison(&toks, i - 1) {
                    r.anchor = true;
                    continue;
                }
                // "as before", "like last time", "the same as before": keep
                r.unchanged = true;
                continue;
            }
            // "keep the speed", "keep the pressure": hold that style ("keep going" repeats).
            let keeps_noun = w == "keep"
                && toks[i + 1..]
                    .iter()
                    .find(|t| !SKIP_BEFORE_NOUN.contains(&t.as_str()))
                    .is_some_and(|t| lex.noun(t).is_some());
            if keeps_noun {
                r.unchanged = true;
            } else if lex.is_anchor(w) {
                r.anchor = true;
                if matches!(w, "again" | "further" | "another" | "continue" | "keep" | "step" | "notch" | "increment") {
                    r.repeat = true;
                }
            }
            // ("the other direction", "wrong way", "reverse that", "not that way")
            let way = matches!(next, Some("way" | "direction"));
            let not_that_way = w == "not" && next == Some("that") && toks.get(i + 2).is_some_and(|t| t == "way");
            let end = matches!(next, Some("end" | "extreme" | "side" | "ends" | "extremes"));
            if matches!(w, "other" | "opposite") && end {
                r.other_end = true;
            } else if w == "opposite"
                || matches!(w, "other" | "wrong") && way
                || matches!(w, "reverse" | "backwards")
                || not_that_way
            {
                r.opposite = true;
            }
            if w == "once" && next == Some("more") || w == "one" && next == Some("more") {
                r.repeat = true;
                r.anchor = true;
                consumed[i + 1] = true;
                continue;
            }
            if self.praise_at(&toks, i) {
                r.unchanged = true;
            }
            if consumed[i] {
                continue;
            }
            // "two notches firmer", "three steps softer": that many small steps.
            // ("2 more notches", "a couple of notches", "a few more steps")
            if matches!(w, "notches" | "steps" | "levels" | "clicks" | "pegs") {
                let mut j = i;
                while j > 0 && matches!(toks[j - 1].as_str(), "more" | "extra" | "of") {
                    j -= 1;
                }
                let count = j.checked_sub(1).and_then(|k| match toks[k].as_str() {
                    "couple" => Some(2.0),
                    "few" | "several" => Some(3.0),
                    _ => crate::phrases::number_at(&toks, k).filter(|(_, len)| *len == 1).map(|(n, _)| n),
                });
                if let Some(n) = count.filter(|n| n.fract() == 0.0 && (2.0..=10.0).contains(n)) {
                    r.step = Some((n * lex.step_small).min(1.0));
                }
            }
            // "more like dusting", "less like scrubbing": a step toward (away from) the style of
            // the word after "like".
            if matches!(w, "more" | "less") && next == Some("like") {
                let liked = toks.get(i + 2).and_then(|t| {
                    self.pole_word(t).map(|(p, ..)| p.polarity).or_else(|| lex.verb(t).map(|p| p.polarity))
                });
                if let Some(polarity) = liked {
                    let direction = if w == "more" { polarity } else { -polarity };
                    consumed[i + 1] = true;
                    consumed[i + 2] = true;
                    r.signals.push(Signal::step(
                        direction,
                        toks[i..i + 3].join(" "),
                        "\"more/less like …\": a step toward (away from) it".into(),
                    ));
                    continue;
                }
            }
            // "don't change the pressure", "don't touch it": keep.
            if matches!(w, "change" | "alter" | "adjust" | "touch" | "modify")
                && (1..=2).any(|b| i.checked_sub(b).is_some_and(|j| lex.is_negation(&toks[j])))
            {
                r.unchanged = true;
                continue;
            }
            // "that's not enough", "not nearly enough": a step toward more (of the noun after it);
            // after a pole word or verb "enough" belongs to it ("not gentle enough").
            if w == "enough"
                && (1..=2).any(|b| i.checked_sub(b).is_some_and(|j| lex.is_negation(&toks[j])))
                && !(1..=2).any(|b| {
                    i.checked_sub(b).is_some_and(|j| self.pole_word(&toks[j]).is_some() || lex.verb(&toks[j]).is_some())
                })
            {
                let direction = self.noun_after(&toks, i, &mut consumed);
                r.signals.push(Signal::step(
                    direction,
                    "not enough".into(),
                    "\"not enough\": a step toward more".into(),
                ));
                continue;
            }
            // "that's overkill", "overdone": too much of it; "underdone": too little.
            if let Some(direction) = match w {
                "overkill" | "overdone" | "excessive" => Some(-1.0),
                "underdone" | "insufficient" => Some(1.0),
                _ => None,
            } {
                let rule = "complaint about the amount: a step the other way";
                r.signals.push(Signal::step(direction, w.to_string(), rule.into()));
                continue;
            }
            // "half the speed", "twice the pressure": of what it is now, a large step less or
            // more ("half pressure" is a share of the range).
            // "halve it", "double that": the verbs, of what it is now.
            if matches!(w, "halve" | "double" | "triple") && matches!(next, Some("it" | "that" | "this")) {
                let direction = if w == "halve" { -1.0 } else { 1.0 };
                r.large = true;
                consumed[i + 1] = true;
                r.signals.push(Signal::step(direction, format!("{w} it"), "\"halve/double it\": a large step".into()));
                continue;
            }
            if matches!(w, "half" | "twice" | "double" | "halve" | "triple")
                && next == Some("the")
                && toks.get(i + 2).is_some_and(|n| lex.noun(n).is_some())
            {
                let noun = self.noun_after(&toks, i, &mut consumed);
                let direction = if matches!(w, "half" | "halve") { -noun } else { noun };
                r.large = true;
                r.signals.push(Signal::step(
                    direction,
                    format!("{w} the {}", toks[i + 2]),
                    "\"half/twice the …\": a large step".into(),
                ));
                continue;
            }
            // "half as much pressure", "twice as much": a large step less, or more (of the noun
            // after it).
            let times = prev == Some("as") && matches!(prev2, Some("twice" | "double" | "half"));
            if w == "much" && times {
                let noun = self.noun_after(&toks, i, &mut consumed);
                let direction = if prev2 == Some("half") { -noun } else { noun };
                r.large = true;
                r.signals.push(Signal::step(
                    direction,
                    format!("{} as much", prev2.unwrap_or_default()),
                    "\"twice/half as much\": a large step".into(),
                ));
                continue;
            }
            // "too much pressure", "too little tension", "not so much pressure", "that's a bit
            // much": a step the other way, or toward it.
            let negated_so = prev == Some("so") && self.negation_before(&toks, i) != Negation::None;
            let a_bit = matches!(prev, Some("bit" | "little" | "tad")) && prev2 == Some("a") && w == "much";
            if matches!(w, "much" | "little") && (prev == Some("too") || negated_so) || a_bit {
                let noun = self.noun_after(&toks, i, &mut consumed);
                let direction = if w == "much" { -noun } else { noun };
                r.signals.push(Signal::step(
                    direction,
                    format!("{} {w}", prev.unwrap_or_default()),
                    "\"too much/little\": a step the other way".into(),
                ));
                continue;
            }
            // Phrasal verbs ("crank it up", "back off"): the particle is not a height word.
            if let Some((direction, j, rule)) = self.phrasal(&toks, i) {
                for c in consumed.iter_mut().take(j + 1).skip(i + 1) {
                    *c = true;
                }
                // "turn the pressure up to max", "bring it down to medium": the target after "to"
                // decides; the verb only says how to get there.
                if self.names_target_after_to(&toks, j) {
                    continue;
                }
                let negation = self.negation_before(&toks, i);
                if negation == Negation::Plain {
                    // "without slowing down", "don't back off": no change that way — keep it.
                    r.unchanged = true;
                    continue;
                }
                let direction = if negation != Negation::None { -direction } else { direction };
                // "turn it all the way up": the end of the range that way, not a step.
                let all_the_way = j >= 3 && toks[j - 3..j].iter().map(String::as_str).eq(["all", "the", "way"]);
                r.signals.push(Signal {
                    q: q_of(direction, if all_the_way { 1.0 } else { 0.6 }),
                    direction,
                    comparative: !all_the_way,
                    word: format!("{w} {}", toks[j]),
                    rule: if all_the_way { format!("{rule}, all the way: the end") } else { rule },
                });
                continue;
            }
            // Percentages of intensity: "70% pressure", "at 30 percent", "a quarter of the way
            // to firm", "two thirds of full pressure".
            // ("give it 110%": past the end, the end.)
            let share =
                shares[i].filter(|(p, ..)| p.is_finite() && (0.0..=1000.0).contains(p) && !w.starts_with(['+', '-']));
            if let Some((p, start, after)) = share.map(|(p, s, a)| (p.min(100.0), s, a)) {
                for c in consumed.iter_mut().take(after).skip(i + 1) {
                    *c = true;
                }
                if let Some(sign) = share_steps[i] {
                    r.step = Some(p / 100.0);
                    let rule = "a share said as a change (\"up 10%\"): a step of that size";
                    r.signals.push(Signal::step(sign, format!("{} {w}", toks[start - 1]), rule.into()));
                    continue;
                }
                // A share before a comparative or after "by" is the size of a step: "10% firmer",
                // "increase the pressure by 20%", "lighter by a third".
                let before = start.checked_sub(1);
                let by = before.is_some_and(|j| toks[j] == "by");
                let comparative = toks.get(after).is_some_and(|n| self.comparative_word(n));
                if by || comparative {
                    // "reduce it by half": halve it, a large step (as "halve it"), not half the range.
                    if by && w == "half" {
                        r.large = true;
                    } else {
                        r.step = Some(p / 100.0);
                    }
                    continue;
                }
                let p = match bounds[i] {
                    Some(side) => (p + side * 100.0 * self.lexicon.step_small).clamp(0.0, 100.0),
                    None => p,
                };
                // ("40 percent of full pressure": read on from the share's last word.)
                let last = after.saturating_sub(1).max(i);
                let q = match self.fraction_toward(&toks, last) {
                    // "30% of the way to gentle": from the other end toward that one.
                    Some((polarity, words)) => {
                        for j in words {
                            consumed[j] = true;
                        }
                        if polarity > 0.0 {
                            p / 100.0
                        } else {
                            1.0 - p / 100.0
                        }
                    }
                    None => {
                        let noun = self.head_noun(&toks, last).map_or(1.0, |(n, _)| n);
                        if noun > 0.0 {
                            p / 100.0
                        } else {
                            1.0 - p / 100.0
                        }
                    }
                };
                r.signals.push(Signal {
                    q,
                    direction: 0.0,
                    comparative: false,
                    word: w.to_string(),
                    rule: if bounds[i].is_some() { "percentage, bounded (\"less than …\")" } else { "percentage" }
                        .into(),
                });
                continue;
            }
            // A word WordNet relates to a pole as an adjective but used here as a verb ("set the
            // pressure to medium", "set it to light") names no style.
            // ("set intensity=0.2", "set style to 0.7": the noun, then its value.)
            // ("set pressure high": a noun after it with no article before it, also a verb.)
            let verb_use = next.is_some_and(|n| VERB_OBJECTS.contains(&n))
                || next.is_some_and(|n| lex.noun(n).is_some() || matches!(n, "style" | "level" | "setting"))
                    && (toks
                        .get(i + 2)
                        .is_some_and(|t| t == "to" || crate::phrases::number_at(&toks, i + 2).is_some())
                        || !matches!(prev, Some("a" | "an" | "the")));
            if let Some((pole, form, pole_rule)) =
                self.pole_word(w).filter(|(_, _, rule)| rule == "pole word" || !verb_use)
            {
                // "keep it simple", "simply wipe", "close enough": a WordNet sense no style has,
                // unless compared ("simpler", "as simple as possible", "not so simple").
                let compared = || {
                    prev.is_some_and(|p| {
                        matches!(p, "more" | "less" | "most" | "least" | "as" | "so" | "too" | "not" | "even")
                            || lex.degree(p).is_some()
                    }) || Self::as_possible(&toks, i)
                };
                if lex.is_compared_only(w) && pole_rule != "pole word" && form == Form::Base && !compared() {
                    continue;
                }
                let mut direction = pole.polarity;
                let mut strength = pole.strength;
                let mut comparative = form == Form::Comparative;
                let mut superlative = form == Form::Superlative || Self::as_possible(&toks, i);
                // "firm it up", "firm up the pressure": the particle completes the verb (more of
                // it), it is not a height.
                let particle = (i + 1..toks.len().min(i + 3))
                    .find(|&k| toks[k] == "up")
                    .filter(|&k| k == i + 1 || matches!(toks[i + 1].as_str(), "it" | "this" | "that" | "things"));
                if let Some(k) = particle.filter(|_| form == Form::Base && pole_rule == "pole word") {
                    consumed[k] = true;
                    comparative = true;
                }
                // "twice as fast", "half as hard": a large step toward that end, or away from it.
                let mut times = (i >= 2 && toks[i - 1] == "as").then(|| toks[i - 2].as_str());
                // "three times as hard", "3 times as firm": as "twice as".
                if times == Some("times") && i >= 3 && crate::phrases::number_at(&toks, i - 3).is_some() {
                    consumed[i - 3] = true;
                    times = Some("thrice");
                }
                if let Some(m @ ("twice" | "double" | "thrice" | "half")) = times {
                    comparative = true;
                    r.large = true;
                    if m == "half" {
                        direction = -direction;
                    }
                    consumed[i - 2] = true;
                }
                // "more gently", "less firmly", "a bit more firm"
                for back in 1..=2 {
                    let Some(j) = i.checked_sub(back) else { break };
                    match toks[j].as_str() {
                        "more" => {
                            comparative = true;
                            consumed[j] = true;
                            break;
                        }
                        "less" => {
                            comparative = true;
                            direction = -direction;
                            consumed[j] = true;
                            break;
                        }
                        "most" => {
                            superlative = true;
                            consumed[j] = true;
                            break;
                        }
                        "least" => {
                            superlative = true;
                            direction = -direction;
                            consumed[j] = true;
                            break;
                        }
                        _ => {}
                    }
                }
                let negation = self.negation_before(&toks, i);
                let negated = negation != Negation::None;
                if !negated && Self::as_before(&toks, i) {
                    r.unchanged = true;
                    consumed[i + 1] = true;
                    continue;
                }
                // "barely above medium": how far past the level, read with the level.
                if matches!(w, "barely" | "hardly") && matches!(next, Some("above" | "over" | "below" | "under")) {
                    continue;
                }
                // "you're barely touching it", "there's hardly any pressure": what it does now is
                // too little, a step toward more.
                if matches!(w, "barely" | "hardly" | "scarcely") && Self::describes_now(&toks, i) && !negated {
                    let rule = "complaint (it is \"barely\" doing it now): a step toward more";
                    r.signals.push(Signal::step(-direction, format!("{} {w}", toks[i - 1]), rule.into()));
                    continue;
                }
                // "you're leaving it loose": a complaint, a step the other way.
                if !negated && !comparative && !superlative && self.left_so(&toks, i) {
                    let rule = "complaint (\"you're leaving it …\"): a step the other way";
                    r.signals.push(Signal::step(-direction, format!("left {w}"), rule.into()));
                    continue;
                }
                // "too hard", "still way too firm": a complaint, i.e. a step the other way.
                let too = Self::too_before(&toks, i) || self.still_before(&toks, i);
                if too && !negated && !comparative && !superlative {
                    r.signals.push(Signal::step(-direction, format!("too {w}"), "complaint (\"too …\")".into()));
                    continue;
                }
                // "you're being rough", "it's loose": what it does now — praised, kept ("it's
                // nice and tight, keep it"); otherwise a complaint, a step the other way.
                if !negated
                    && !comparative
                    && !superlative
                    && !OF_THE_THING.contains(&w)
                    && self.describes_state(&toks, i)
                {
                    // ("that's firm enough": it is as wanted.)
                    if self.praises(&toks) || i >= 1 && Self::nice_and(&toks, i - 1) || Self::enough_after(&toks, i) {
                        r.unchanged = true;
                    } else {
                        let rule = "complaint (it says what it does now: \"it's …\"): a step the other way";
                        r.signals.push(Signal::step(-direction, format!("is {w}"), rule.into()));
                    }
                    continue;
                }
                if !comparative {
                    strength *= self.degree_before(&toks, i);
                }
                if superlative {
                    strength = 1.0;
                }
                let mut rule = pole_rule;
                if superlative && !negated && self.short_of_end(&toks, i) {
                    strength = 0.8; // "almost as hard as you can"
                    rule = format!("{rule}, short of the end");
                }
                // "the second firmest", "third lightest": that many normal steps in from the end.
                if let Some((k, steps)) = superlative.then(|| Self::ordinal_before(&toks, i)).flatten() {
                    consumed[k] = true;
                    strength = (1.0 - 2.0 * steps * lex.step_normal).max(0.0);
                    rule = format!("{rule}, {} in from the end", toks[k]);
                }
                match negation {
                    Negation::None => {}
                    _ if superlative => {
                        strength = 0.6; // "firm but not the firmest"
                        rule = format!("{rule}, negated superlative");
                    }
                    Negation::Too => {
                        // "not too firm", "not crazy firm": moderate, on the same side (the
                        // intensifier says what is not wanted, not how much).
                        strength = pole.strength * 0.35;
                        rule = format!("{rule}, \"not too\": moderate");
                    }
                    Negation::Comparison => {
                        // "not so hard", "not as tight": less of it than now, a relative step away
                        direction = -direction;
                        comparative = true;
                        rule = format!("{rule}, negated comparison (\"not so/as …\"): a step away");
                    }
                    // "not firm enough", "not gentle enough": a step toward it.
                    Negation::Plain if Self::enough_after(&toks, i) => {
                        comparative = true;
                        rule = format!("{rule}, \"not … enough\": a step toward it");
                    }
                    // "not lighter", "no faster": do not change it that way — keep it.
                    Negation::Plain if comparative => {
                        r.unchanged = true;
                        r.refused = Some(direction);
                        continue;
                    }
                    // "that's not gentle", "you're not being careful": said of what it does now,
                    // a complaint — a step toward the word.
                    Negation::Plain if rule == "pole word" && self.negated_description(&toks, i) => {
                        let rule = format!("{rule}, \"that's not …\": a complaint, a step toward it");
                        r.signals.push(Signal::step(direction, format!("not {w}"), rule));
                        continue;
                    }
                    Negation::Plain => {
                        direction = -direction; // "not firm", "don't press hard"
                        strength = 0.35;
                        rule = format!("{rule}, negated");
                    }
                }
                r.signals.push(Signal {
                    q: q_of(direction, strength),
                    direction,
                    comparative,
                    word: w.to_string(),
                    rule,
                });
                continue;
            }
            if lex.is_midpoint(w) {
                let next_is_pole = next.is_some_and(|n| self.pole_word(n).is_some());
                // "above-average pressure", "below normal", "a bit above the middle"
                let side = if prev == Some("the") { prev2 } else { prev };
                if matches!(side, Some("above" | "over" | "below" | "under")) {
                    let sign = if matches!(side, Some("above" | "over")) { 1.0 } else { -1.0 };
                    let noun = self.head_noun(&toks, i).map_or(1.0, |(n, _)| n);
                    let direction = sign * noun;
                    // "just above the middle" (barely): a small step's way from the middle, like
                    // "a bit more than medium"; "well above average" a large one. ("slightly
                    // below average" is the plain reading, a sixth of the range.)
                    let side_at = if prev == Some("the") { i.saturating_sub(2) } else { i.saturating_sub(1) };
                    let qualifier = side_at.checked_sub(1).map(|j| toks[j].as_str());
                    let strength = match qualifier {
                        Some("just" | "barely") => 2.0 * lex.step_small,
                        Some(q) if q == "well" || lex.is_large_step(q) => 2.0 * lex.step_large,
                        _ => 0.33,
                    };
                    r.signals.push(Signal {
                        q: q_of(direction, strength),
                        direction,
                        comparative: false,
                        word: format!("{} {w}", side.unwrap_or_default()),
                        rule: "above/below the middle".into(),
                    });
                } else if (1..=2).any(|b| i.checked_sub(b).is_some_and(|j| toks[j] == "than")) {
                    // "firmer than normal": the comparative is measured from the middle
                    r.from_midpoint = true;
                } else if side == Some("in")
                    && matches!(w, "middle" | "center" | "centre")
                    && (clause_start(&toks, i)..i).any(|k| self.in_progress(&toks, k))
                {
                    // "it's sagging in the middle": where it happens, not a level.
                } else if matches!(side, Some("in" | "at" | "through" | "around"))
                    && matches!(w, "middle" | "center" | "centre")
                    && self.place_of_a_style(&toks, i)
                {
                    // "firmer in the middle", "lighter in the middle of the table": where, after
                    // a style said of it.
                } else if !next_is_pole {
                    r.signals.push(Signal {
                        q: 0.5,
                        direction: 0.0,
                        comparative: false,
                        word: w.to_string(),
                        rule: "midpoint word".into(),
                    });
                }
                continue;
            }
            if matches!(w, "more" | "further") && self.changes_before(&toks, i) {
                // "soften it a little more", "loosen it further": more of the change the verb
                // asks for, not more intensity.
                r.anchor = true;
                continue;
            }
            // "keep it up", "keep up the good work": go on as now.
            if w == "up" && (prev == Some("keep") || prev == Some("it") && i >= 2 && toks[i - 2] == "keep") {
                r.unchanged = true;
                continue;
            }
            // "wipe down the table", "fold it up tighter": the verb's particle, no direction.
            if matches!(w, "up" | "down") && self.neutral_particle(&toks, i) {
                continue;
            }
            if let Some(sign) = lex.magnitude(w) {
                // "a little" is a degree, not a quantity; "more"/"less" before a pole word was
                // handled there; "no" before a magnitude word is a negation of it.
                let next_is_pole = next.is_some_and(|n| self.pole_word(n).is_some());
                let next_is_mag = next.is_some_and(|n| lex.magnitude(n).is_some());
                if (w == "little" && prev == Some("a"))
                    || (next_is_pole && matches!(w, "more" | "less" | "most" | "least"))
                {
                    continue;
                }
                if w == "no" && next_is_mag {
                    continue;
                }
                if w == "down" && prev.is_some_and(|p| matches!(p, "press" | "push" | "bear" | "pressing" | "pushing"))
                {
                    continue;
                }
                if w == "all" && prev == Some("at") {
                    continue;
                }
                let noun = match self.head_noun(&toks, i) {
                    Some((n, j)) => {
                        if j > i {
                            consumed[j] = true;
                        }
                        n
                    }
                    // "great, just like that": praise, not a level.
                    None if lex.is_unchanged(w) => continue,
                    // "up a notch", "down one level": a step of the setting, not a height;
                    // "medium-low", "low-medium": a level beside the middle.
                    None if lex.is_spatial(w)
                        && !(matches!(w, "up" | "down") && Self::setting_step_after(&toks, i))
                        && !(prev.is_some_and(|p| lex.is_midpoint(p)) || next.is_some_and(|n| lex.is_midpoint(n))) =>
                    {
                        -1.0
                    }
                    // "the top of the range", "bottom of the scale": its ends.
                    None if matches!(w, "top" | "bottom") && Self::of_the_range(&toks, i) => 1.0,
                    None if w == "no" || w == "all" || w == "top" || w == "bottom" => continue,
                    None => 1.0,
                };
                let negated = w != "no" && self.negation_before(&toks, i) != Negation::None;
                let mut direction = sign * noun;
                if negated {
                    direction = -direction;
                }
                // "there's no pressure at all": a complaint about now, a step toward more.
                let there_is =
                    prev == Some("theres") || matches!(prev, Some("is" | "was")) && i >= 2 && toks[i - 2] == "there";
                if w == "no" && there_is {
                    let rule = "complaint (\"there's no …\"): a step toward more";
                    r.signals.push(Signal::step(-direction, "there's no".into(), rule.into()));
                    continue;
                }
                // A cloth said to hang, sag or droop low hangs loose: there "low" is slack, the
                // other way round from a height above the table ("it's hanging too low" asks
                // for tighter).
                let start = clause_start(&toks, i);
                let hang_verb =
                    (start..i).find(|&k| ["hang", "sag", "droop", "dangl"].iter().any(|v| toks[k].starts_with(v)));
                let hangs = hang_verb.is_some() && noun == -1.0 && lex.is_spatial(w);
                let direction = if hangs { -direction } else { direction };
                let sign = if hangs { -sign } else { sign };
                // "the cloth is hanging low", "it sags low": said of it now, a complaint.
                // ("let it hang low" asks for it.)
                let said_of_it = hang_verb.and_then(|k| k.checked_sub(1)).is_some_and(|j| {
                    matches!(
                        toks[j].as_str(),
                        "is" | "its" | "it" | "cloth" | "still" | "keeps" | "was" | "are" | "thats"
                    ) && !j.checked_sub(1).is_some_and(|b| matches!(toks[b].as_str(), "let" | "make" | "have"))
                });
                if hangs && said_of_it && !negated && lex.is_absolute_magnitude(w) {
                    let rule = "complaint (it hangs low now): a step tighter";
                    r.signals.push(Signal::step(-direction, format!("hangs {w}"), rule.into()));
                    continue;
                }
                // "it's too low", "the cloth is way too high", "why so low?": a complaint, a step
                // the other way (was the level "low").
                if Self::too_before(&toks, i) && !negated && lex.is_absolute_magnitude(w) {
                    r.signals.push(Signal::step(-direction, format!("too {w}"), "complaint (\"too …\")".into()));
                    continue;
                }
                if lex.is_absolute_magnitude(w) {
                    let negation = self.negation_before(&toks, i);
                    let enough = (i + 1..(i + 3).min(toks.len())).find(|&k| toks[k] == "enough");
                    // "it's not low enough", "not high enough": a step toward it (was the other end).
                    if negation == Negation::Plain && enough.is_some() {
                        if let Some(k) = enough {
                            consumed[k] = true;
                        }
                        let rule = "magnitude word, \"not … enough\": a step toward it".into();
                        r.signals.push(Signal::step(sign * noun, format!("not {w} enough"), rule));
                        continue;
                    }
                    // "the pressure is low", "that's a bit high": what it does now, a complaint,
                    // a step the other way; "it's low enough", "the height is nice and low": kept.
                    if negation == Negation::None && self.describes_state(&toks, i) {
                        // ("the pressure is a bit low": the subject is the noun it speaks of.)
                        let subject = (clause_start(&toks, i)..i).rev().find_map(|k| lex.noun(&toks[k]));
                        let direction = subject.map_or(direction, |n| sign * n);
                        if enough.is_some() || self.praises(&toks) || i >= 1 && Self::nice_and(&toks, i - 1) {
                            if let Some(k) = enough {
                                consumed[k] = true;
                            }
                            r.unchanged = true;
                        } else {
                            let rule = "complaint (it says what it does now: \"it's …\"): a step the other way";
                            r.signals.push(Signal::step(-direction, format!("is {w}"), rule.into()));
                        }
                        continue;
                    }
                }
                // "not too low": moderate, on the same side, as "not too firm" is.
                if lex.is_absolute_magnitude(w) && self.negation_before(&toks, i) == Negation::Too {
                    let (direction, q) = (sign * noun, q_of(sign * noun, 0.7 * 0.35));
                    let rule = "magnitude word, \"not too\": moderate".into();
                    r.signals.push(Signal { q, direction, comparative: false, word: w.to_string(), rule });
                    continue;
                }
                let (q, comparative) = if lex.is_extreme(w) {
                    if negated {
                        // "as firm as possible but not max", "don't use maximum pressure": just
                        // short of that end, like "not the firmest".
                        (q_of(-direction, 0.6), false)
                    } else if self.short_of_end(&toks, i) {
                        (q_of(direction, 0.8), false) // "nearly maximum pressure"
                    } else {
                        (q_of(direction, 1.0), false)
                    }
                } else if lex.is_absolute_magnitude(w) {
                    (q_of(direction, 0.7 * self.degree_before(&toks, i)), false)
                } else {
                    (q_of(direction, 0.6), true)
                };
                let rule = if noun != 1.0 || self.head_noun(&toks, i).is_some() {
                    "magnitude with an axis noun"
                } else if lex.is_spatial(w) {
                    "spatial word (height)"
                } else {
                    "magnitude word"
                };
                r.signals.push(Signal { q, direction, comparative, word: w.to_string(), rule: rule.into() });
                continue;
            }
            if let Some(pole) = lex.verb(w) {
                let negated = self.negation_before(&toks, i) != Negation::None;
                if negated && Self::enough_after(&toks, i) {
                    // "it's not pressing enough": more of it.
                    r.signals.push(Signal {
                        q: q_of(pole.polarity, 0.6),
                        direction: pole.polarity,
                        comparative: true,
                        word: format!("not {w} enough"),
                        rule: "intensity verb, \"not … enough\": a step toward it".into(),
                    });
                    continue;
                }
                if self.not_doing(&toks, i) {
                    let rule = "says it is not doing it now (\"you're not pressing at all\"): a step toward it";
                    r.verbs.push(Signal::step(pole.polarity, format!("not {w}"), rule.into()));
                    continue;
                }
                if !negated && self.in_progress(&toks, i) {
                    // Like a verb, it counts only when nothing else does ("make sure it's
                    // pressing firmly" is firm).
                    let rule = "complaint about what it is doing now: a step the other way";
                    r.verbs.push(Signal::step(-pole.polarity, format!("{} {w}", toks[i - 1]), rule.into()));
                    continue;
                }
                let direction = if negated { -pole.polarity } else { pole.polarity };
                // "don't press at all": none of it, the far end.
                let at_all = toks[i + 1..]
                    .iter()
                    .take_while(|t| t.as_str() != CLAUSE)
                    .collect::<Vec<_>>()
                    .windows(2)
                    .any(|p| p[0] == "at" && p[1] == "all");
                // "don't press", "don't pull on it": none of it either, when the negation is
                // right before the verb and nothing after it in its clause says how much ("don't
                // press hard" is a gentle level, "not so brushed" a step) — for a mild verb; a
                // strong one negated is less of it, not none ("don't crush it", "not scrubbed").
                let bare = negated
                    && pole.strength <= 0.6
                    && i > 0
                    && lex.is_negation(&toks[i - 1])
                    && toks[i + 1..].iter().take_while(|t| t.as_str() != CLAUSE).all(|t| {
                        self.pole_word(t).is_none()
                            && lex.magnitude(t).is_none()
                            && lex.verb(t).is_none()
                            && !matches!(t.as_str(), "so" | "too" | "as" | "that" | "much")
                    });
                let strength = match (negated, at_all || bare) {
                    (true, true) => 1.0,
                    (true, false) => 0.35,
                    _ => pole.strength,
                };
                r.verbs.push(Signal {
                    q: q_of(direction, strength),
                    direction,
                    comparative: false,
                    word: w.to_string(),
                    rule: "intensity verb".into(),
                });
                continue;
            }
            if let Some(rel) = lex.change_verb(w) {
                // "tighten it a bit", "relax the pressure", "harden your grip": a change from
                // the current style, turned around by an inverse axis noun or a negation.
                let noun = self.noun_after(&toks, i, &mut consumed);
                let negation = self.negation_before(&toks, i);
                if negation == Negation::Plain {
                    // "don't loosen it": no change that way — keep it.
                    r.unchanged = true;
                    continue;
                }
                let negated = negation != Negation::None;
                // "you're rushing", "it's loosening": what it does now, a complaint.
                let complaint = !negated && self.in_progress(&toks, i);
                let direction = rel.pole.polarity * noun * if negated || complaint { -1.0 } else { 1.0 };
                let rule = if complaint {
                    format!(
                        "change verb, {}; a complaint about what it is doing now: a step the other way",
                        rel.describe()
                    )
                } else {
                    format!("change verb, {}", rel.describe())
                };
                let step = Signal::step(direction, w.to_string(), rule);
                if complaint {
                    r.verbs.push(step);
                } else {
                    r.signals.push(step);
                }
                continue;
            }
            // ("baby steps" are small steps, no thing handled with care.)
            let fragile = lex.is_fragile(w) && !matches!(next, Some("step" | "steps"));
            if lex.is_harm(w) || fragile {
                // "careful, you'll scratch the table", "try not to tear it": a warning, a step
                // toward less; "it won't break": no danger, a step toward more. Like a verb, it
                // counts only when nothing else names a style. A thing handled with care ("like
                // you're wiping glass", "it's not glass") reads the same way.
                let before = &toks[clause_start(&toks, i)..i];
                let safe = before.iter().enumerate().any(|(k, t)| {
                    matches!(t.as_str(), "wont" | "cant" | "couldnt" | "wouldnt" | "isnt" | "arent" | "doesnt")
                        || (t == "not" && before.get(k + 1).is_none_or(|n| n != "to"))
                });
                let (direction, rule) = match (safe, fragile) {
                    (true, false) => (1.0, "no danger of damage (\"it won't break\"): a step toward more"),
                    (false, false) => (-1.0, "a warning of damage: a step toward less"),
                    (true, true) => (1.0, "nothing fragile (\"it's not glass\"): a step toward more"),
                    (false, true) => {
                        (-1.0, "a thing handled with care (\"like you're wiping glass\"): a step toward less")
                    }
                };
                r.verbs.push(Signal::step(direction, w.to_string(), rule.into()));
                continue;
            }
            if lex.is_unfinished(w) {
                // "the stain is still there", "you missed a spot": not done, a step toward more
                // when nothing else names a style; "no streaks left" asks for nothing.
                // ("spot on" is praise; "a spot on the table", "crumbs on it" are not.)
                let after_on = toks.get(i + 2).map(String::as_str);
                let spot_on =
                    w == "spot" && next == Some("on") && !after_on.is_some_and(|t| PLACE_DETERMINERS.contains(&t));
                let praise = spot_on || toks.iter().any(|t| t == "gone");
                // "fold it so it doesn't come apart", "so that no streaks are left": what the work
                // is to prevent, a step toward more as the thing left undone is.
                let before = &toks[clause_start(&toks, i)..i];
                let purpose = before.iter().position(|t| t == "so").is_some_and(|k| {
                    before[k + 1..].iter().any(|t| lex.is_negation(t))
                        && !matches!(before.get(k + 1).map(String::as_str), Some("much" | "many" | "far"))
                });
                if (self.negation_before(&toks, i) == Negation::None || purpose) && !praise {
                    let rule = if purpose {
                        "what the work is to prevent (\"so it doesn't come apart\"): a step toward more"
                    } else {
                        "work left undone (\"the stain is still there\"): a step toward more"
                    };
                    r.verbs.push(Signal::step(1.0, w.to_string(), rule.into()));
                }
                continue;
            }
            // "give it some force", "put some muscle into it": a step toward more of the noun.
            if let Some(n) = lex.noun(w).filter(|_| prev == Some("some")) {
                let asks = toks[clause_start(&toks, i)..i]
                    .iter()
                    .any(|t| matches!(t.as_str(), "give" | "put" | "add" | "apply" | "use" | "need" | "needs" | "try"));
                if asks {
                    let rule = "asks for some of it (\"give it some …\"): a step toward more of it";
                    r.signals.push(Signal::step(n, format!("some {w}"), rule.into()));
                    continue;
                }
            }
            if let Some((_, dir)) = label_words.iter().find(|(lw, _)| lw == w) {
                let negated = self.negation_before(&toks, i) != Negation::None;
                let direction = if negated { -dir } else { *dir };
                let strength = if negated { 0.35 } else { 0.8 * self.degree_before(&toks, i) };
                r.signals.push(Signal {
                    q: q_of(direction, strength),
                    direction,
                    comparative: false,
                    word: w.to_string(),
                    rule: "word of one end label".into(),
                });
            }
        }
        // Intensity verbs count when nothing else does — unless the prompt asked to keep the
        // style ("slower without pressing harder": the negated comparative holds the pressure).
        if r.signals.is_empty() && !r.unchanged {
            r.signals = std::mem::take(&mut r.verbs);
        }
        r
    }

    /// The absolute intensity a text names, ignoring label-derived words (used on the labels).
    fn label_intensity(&self, label: &str) -> Option<f64> {
        let r = self.read(label, &[]);
        if r.signals.is_empty() {
            return None;
        }
        Some(r.signals.iter().map(|s| s.q).sum::<f64>() / r.signals.len() as f64)
    }

    /// Labels that name no intensity but an amount ("pour a lot of water" / "pour a little
    /// water"): whether the larger amount is at z_max.
    fn amount_orientation(&self, ctx: &StyleContext) -> Option<bool> {
        let amount = |label: &str| {
            let toks = tokenize(label);
            let large = toks.iter().any(|t| self.lexicon.is_large_step(t));
            let small = toks.iter().any(|t| self.lexicon.is_small_step(t));
            match (large, small) {
                (true, false) => Some(1.0),
                (false, true) => Some(-1.0),
                _ => None,
            }
        };
        match (amount(&ctx.label_min), amount(&ctx.label_max)) {
            (Some(a), Some(b)) if a != b => Some(b > a),
            (Some(a), None) => Some(a < 0.0),
            (None, Some(b)) => Some(b > 0.0),
            _ => None,
        }
    }

    /// The level of an amount that is all a prompt says ("just a little", "lots, please"), and
    /// its words: besides it only filler and words both end labels share ("pour").
    fn amount_alone(&self, toks: &[String], ctx: &StyleContext) -> Option<(f64, String)> {
        let (lo, hi) = (tokenize(&ctx.label_min), tokenize(&ctx.label_max));
        let filler = |t: &String| {
            t == CLAUSE
                || matches!(
                    t.as_str(),
                    "just"
                        | "only"
                        | "please"
                        | "pls"
                        | "give"
                        | "me"
                        | "use"
                        | "add"
                        | "about"
                        | "maybe"
                        | "so"
                        | "then"
                        | "ok"
                        | "now"
                )
                || lo.contains(t) && hi.contains(t)
        };
        // The longest amount found in the prompt, with nothing but filler around it.
        let mut best: Option<(usize, f64, String)> = None;
        for (words, level) in self.lexicon.amounts() {
            let n = words.len();
            let Some(at) = (0..toks.len().saturating_sub(n - 1)).find(|&k| toks[k..k + n] == words[..]) else {
                continue;
            };
            let around = toks[..at].iter().chain(&toks[at + n..]).all(filler);
            if around && best.as_ref().is_none_or(|(m, ..)| n > *m) {
                best = Some((n, *level, words.join(" ")));
            }
        }
        best.map(|(_, level, words)| (level, words))
    }

    /// Which end is the intense one: `Some(true)` if z_max, `Some(false)` if z_min, `None` if
    /// the labels do not say.
    fn orientation(&self, ctx: &StyleContext) -> Option<bool> {
        let lo = self.label_intensity(&ctx.label_min);
        let hi = self.label_intensity(&ctx.label_max);
        match (lo, hi) {
            (Some(a), Some(b)) if (a - b).abs() > 1e-9 => Some(b > a),
            (Some(a), None) if (a - 0.5).abs() > 1e-9 => Some(a < 0.5),
            (None, Some(b)) if (b - 0.5).abs() > 1e-9 => Some(b > 0.5),
            _ => None,
        }
    }

    /// Another kind of axis whose own words one end label uses beside the intensity words ("stir
    /// the soup slowly" / "stir the soup vigorously": speed), with a reasoner reading that axis's
    /// words, when those words side with one end only (all the label words of that axis put its
    /// two ends the same way round).
    fn aligned_reader(&self, ctx: &StyleContext) -> Option<(String, BuiltinReasoner)> {
        let (lo, hi) = (tokenize(&ctx.label_min), tokenize(&ctx.label_max));
        self.lexicon.other_axes().iter().find_map(|(kind, lex)| {
            let strong =
                |words: &[String]| words.iter().filter(|w| lex.ownership(w) == crate::Ownership::Strong).count();
            if strong(&lo) + strong(&hi) == 0 {
                return None;
            }
            let reader = BuiltinReasoner { lexicon: lex.clone(), fallback: None };
            reader.orientation(ctx)?;
            Some((kind.clone(), reader))
        })
    }

    /// Whether a prompt speaks only with the words of `other`'s axis: one of its own words (or
    /// set phrases), and no word the intensity lexicon owns.
    fn speaks_only(&self, other: &Lexicon, prompt: &str) -> bool {
        self.speaks_only_with(other, prompt, |lex, w| lex.ownership(w) == crate::Ownership::Strong)
    }

    /// Whether the prompt speaks of `other`'s axis and names nothing this reader knows at all
    /// (not even a word related to its poles): a request this axis cannot place.
    fn speaks_only_of_other(&self, other: &Lexicon, prompt: &str) -> bool {
        self.speaks_only_with(other, prompt, names_of_axis)
    }

    /// [`Self::speaks_only`] with what counts as a word of this reader's own axis.
    fn speaks_only_with(&self, other: &Lexicon, prompt: &str, own: impl Fn(&Lexicon, &str) -> bool) -> bool {
        let toks = tokenize(prompt);
        let strong = |w: &str| other.ownership(w) == crate::Ownership::Strong;
        let others_phrases = crate::phrases::set_phrases(&toks, other.idioms());
        // A word inside one of the other axis's set phrases is that phrase's ("pick up the pace").
        let in_others_phrase = |i: usize| others_phrases.iter().any(|(s, p)| (*s..s + p.words.len()).contains(&i));
        // Its noun counts where an amount says how much of it ("half speed", "a medium pace").
        // ("3 times" counts repeats: no word of speed's "time".)
        let owns_other = toks.iter().any(|w| strong(w) && !counts_repeats(w))
            || !others_phrases.is_empty()
            || (0..toks.len()).any(|i| self.of_other_at(other, &toks, i));
        if !owns_other {
            return false;
        }
        let owns_own = toks
            .iter()
            .enumerate()
            .any(|(i, w)| own(&self.lexicon, w) && !self.of_other_at(other, &toks, i) && !in_others_phrase(i))
            || !crate::phrases::set_phrases(&toks, self.lexicon.idioms()).is_empty();
        !owns_own
    }

    /// Whether the word at `i` belongs to a word of `other`'s axis: the particle of its verb
    /// ("speed it up", "slow down") or an amount of its noun ("more speed"; "more times" counts
    /// repeats).
    fn of_other_at(&self, other: &Lexicon, toks: &[String], i: usize) -> bool {
        let strong = |w: &str| other.ownership(w) == crate::Ownership::Strong;
        let particle = matches!(toks[i].as_str(), "up" | "down")
            && (1..=2).any(|b| i.checked_sub(b).is_some_and(|j| strong(&toks[j])));
        // "half speed", "a medium pace", "a little faster", "much more slowly": what it reaches
        // through its modifiers ("more times" counts repeats).
        let of_other = |n: &str| self.others_noun(other, n) || strong(n) && !counts_repeats(n);
        // (The other axis's word is looked for first: most prompts have none.)
        let amount = toks.iter().skip(i + 1).take(3).any(|n| of_other(n))
            && self.modifies_other(other, &toks[i])
            && toks.iter().skip(i + 1).take(3).find(|w| !self.qualifies(w)).is_some_and(|n| of_other(n));
        particle || amount
    }

    /// Whether a word is `other`'s noun and not this axis's ("speed", "pace"; "times" counts
    /// repeats and is no word of speed's "time").
    fn others_noun(&self, other: &Lexicon, w: &str) -> bool {
        other.noun(w).is_some() && self.lexicon.noun(w).is_none() && !counts_repeats(w)
    }

    /// Whether a word can qualify another axis's noun or word ("half speed", "a medium pace",
    /// "at the usual speed", "a little faster"): a determiner, an amount, a share, a number, a
    /// degree, or a word of that axis.
    fn modifies_other(&self, other: &Lexicon, w: &str) -> bool {
        self.qualifies(w) || other.ownership(w) == crate::Ownership::Strong
    }

    /// [`Self::modifies_other`] without the other axis's own words.
    fn qualifies(&self, w: &str) -> bool {
        let lex = &self.lexicon;
        matches!(
            w,
            "a" | "an"
                | "the"
                | "your"
                | "its"
                | "same"
                | "usual"
                | "regular"
                | "steady"
                | "constant"
                | "even"
                | "current"
        ) || lex.magnitude(w).is_some()
            || lex.is_midpoint(w)
            || lex.is_extreme(w)
            || lex.degree(w).is_some()
            || lex.is_small_step(w)
            || lex.is_large_step(w)
            || fraction_word(Some("a"), w).is_some()
            || matches!(w, "twice" | "double" | "triple")
            || w.strip_suffix('%').unwrap_or(w).parse::<f64>().is_ok_and(f64::is_finite)
    }

    /// "firmer and at half speed", "firm pressure at a slow pace", "more speed and more
    /// pressure": the prompt without the parts that speak only of another axis, which this
    /// style cannot set — an amount of that axis's noun with its preposition ("at half speed")
    /// and any part between "and", "but" or a comma that speaks of that axis alone — when
    /// what is left still names something of this axis. Returns what is left, the words left
    /// out and the axis they speak of. Not for the axis the end labels also speak of (`aligned`,
    /// [`Self::aligned_reader`]'s kind).
    fn without_other_axes(&self, prompt: &str, aligned: Option<&str>) -> Option<(String, String, String)> {
        let toks = tokenize(prompt);
        for (kind, other) in self.lexicon.other_axes() {
            // Only a prompt with a word or set phrase of that axis.
            let mentions = toks.iter().any(|w| other.ownership(w) != crate::Ownership::None || other.noun(w).is_some())
                || !crate::phrases::set_phrases(&toks, other.idioms()).is_empty();
            if !mentions {
                continue;
            }
            if aligned == Some(kind.as_str()) {
                continue;
            }
            let mut dropped = vec![false; toks.len()];
            for (n, w) in toks.iter().enumerate() {
                if !self.others_noun(other, w) {
                    continue;
                }
                let mut s = n;
                while s > 0 && self.modifies_other(other, &toks[s - 1]) {
                    s -= 1;
                }
                // An amount of it, not the noun alone or after a determiner ("than last time").
                if toks[s..n].iter().all(|w| matches!(w.as_str(), "a" | "an" | "the" | "your" | "its")) {
                    continue;
                }
                if s > 0 && matches!(toks[s - 1].as_str(), "at" | "with" | "in") {
                    s -= 1;
                }
                dropped[s..=n].iter_mut().for_each(|d| *d = true);
            }
            let boundary = |w: &str| matches!(w, "and" | "but" | "while" | "then" | CLAUSE);
            let mut start = 0;
            for end in 0..=toks.len() {
                if end < toks.len() && !boundary(&toks[end]) {
                    continue;
                }
                let part: Vec<&str> = (start..end).filter(|&i| !dropped[i]).map(|i| toks[i].as_str()).collect();
                if !part.is_empty() && self.speaks_only_of_other(other, &part.join(" ")) {
                    dropped[start..end].iter_mut().for_each(|d| *d = true);
                    // The word that joined it to the rest goes with it.
                    if start > 0 && toks[start - 1] != CLAUSE {
                        dropped[start - 1] = true;
                    } else if end < toks.len() && toks[end] != CLAUSE {
                        dropped[end] = true;
                    }
                }
                start = end + 1;
            }
            if !dropped.iter().any(|d| *d) {
                continue;
            }
            let kept: Vec<&str> = toks
                .iter()
                .zip(&dropped)
                .filter(|(_, d)| !**d)
                .map(|(t, _)| if t == CLAUSE { "," } else { t.as_str() })
                .collect();
            let rest = kept.join(" ");
            let rest_toks = tokenize(&rest);
            let says_own = rest_toks
                .iter()
                .enumerate()
                .any(|(i, w)| names_of_axis(&self.lexicon, w) && !self.of_other_at(other, &rest_toks, i))
                || !crate::phrases::set_phrases(&rest_toks, self.lexicon.idioms()).is_empty();
            if !says_own {
                continue;
            }
            // The words left out, one quoted run per stretch, without the joining words at its ends.
            let mut runs: Vec<String> = Vec::new();
            let mut run: Vec<&str> = Vec::new();
            for (k, t) in toks.iter().enumerate() {
                let inside = dropped[k] && t != CLAUSE;
                if inside {
                    run.push(t);
                }
                if !inside || k + 1 == toks.len() {
                    while run.first().is_some_and(|w| boundary(w)) {
                        run.remove(0);
                    }
                    while run.last().is_some_and(|w| boundary(w)) {
                        run.pop();
                    }
                    if !run.is_empty() {
                        runs.push(format!("\"{}\"", run.join(" ")));
                    }
                    run.clear();
                }
            }
            return Some((rest, runs.join(", "), kind.clone()));
        }
        None
    }

    /// Whether the prompt uses a word of this axis only as part of `other`'s ("speed it up").
    fn said_of_other(&self, other: &Lexicon, toks: &[String]) -> bool {
        let phrases = crate::phrases::set_phrases(toks, other.idioms());
        (0..toks.len()).any(|i| {
            self.of_other_at(other, toks, i)
                || self.lexicon.knows(&toks[i]) && phrases.iter().any(|(s, p)| (*s..s + p.words.len()).contains(&i))
        })
    }

    /// Words unique to one label, unknown to the lexicon, with the intensity direction of that
    /// label's end.
    fn label_words(&self, ctx: &StyleContext, high_at_max: bool) -> Vec<(String, f64)> {
        let lo: Vec<String> = tokenize(&ctx.label_min);
        let hi: Vec<String> = tokenize(&ctx.label_max);
        let usable = |w: &String| w != CLAUSE && w.len() > 2 && !self.lexicon.is_stopword(w) && !self.lexicon.knows(w);
        let dir_min = if high_at_max { -1.0 } else { 1.0 };
        let mut out = Vec::new();
        for w in lo.iter().filter(|w| usable(w) && !hi.contains(w)) {
            out.push((w.clone(), dir_min));
        }
        for w in hi.iter().filter(|w| usable(w) && !lo.contains(w)) {
            out.push((w.clone(), -dir_min));
        }
        out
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
        let toks = tokenize(prompt);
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
    /// "more pressure but not too much", "firmer, but not too firm", "softer but don't overdo
    /// it": a step limited by what follows "but" is a small step, the prompt rewritten as "a bit
    /// …" without the limit, and the limit's words; `None` unless a step (a comparative, or
    /// "more"/"less") comes before the limit. A level limited so ("firm but not too firm") is read
    /// as it is, a level between the two.
    pub(crate) fn limited_step(&self, prompt: &str) -> Option<(String, String)> {
        let toks = tokenize(prompt);
        let b = toks.iter().position(|t| t == "but")?;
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
        let end = toks[b + 1..].iter().position(|t| t == CLAUSE).map_or(toks.len(), |k| b + 1 + k);
        let before: Vec<&str> = toks[..b].iter().map(String::as_str).filter(|t| *t != CLAUSE).collect();
        let step = before.iter().any(|t| {
            matches!(*t, "more" | "less")
                || self.lexicon.pole(t).is_some_and(|(_, f)| f == crate::lexicon::Form::Comparative)
        });
        if !limits || !step {
            return None;
        }
        let after: Vec<&str> = toks[end..].iter().map(|t| if t == CLAUSE { "," } else { t.as_str() }).collect();
        let text = format!("a bit {} {}", before.join(" "), after.join(" "));
        Some((text.trim().to_string(), toks[b..end].join(" ")))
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
        let verb = toks.iter().position(|t| {
            lex.change_verb(t).is_some()
                || lex.is_control_verb(t)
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
                        ctx.current(),
                        d.explanation
                    ),
                    error: None,
                    position: None,
                    rule: Some("between the current style and a level".into()),
                });
            }
        }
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
                        da.z, db.z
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
        // "more than medium but less than max", "above light and below medium": between the
        // two levels named.
        if let Some(d) = self.bounded_level(ctx, prompt) {
            return Some(d);
        }
        // "firm but gentle", "press hard but carefully": a level qualified by the other side.
        if let Some(d) = self.qualified_level(ctx, prompt, depth) {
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
        None
    }

    /// [`Self::decide_words`] of a prompt read as it is, word by word.
    fn decide_read(&self, ctx: &StyleContext, prompt: &str) -> Decision {
        let toks = tokenize(prompt);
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
                explanation: format!("the last step (from z {start:.4}, {step:+.4} in z) {what}"),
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

        // "the firmest you've done so far", "the loosest one yet": of the styles this conversation
        // has had, the one nearest that end.
        let superlative = match r.signals.as_slice() {
            [s] if !s.comparative && (s.q >= 1.0 || s.q <= 0.0) && !ctx.history.is_empty() => Some(s.q >= 1.0),
            _ => None,
        };
        if let Some(most) = superlative.filter(|_| names_styles_so_far(&tokenize(prompt))) {
            let tried = ctx.history.first().map(|t| t.z_before).into_iter().chain(ctx.history.iter().map(|t| t.z));
            let key = |z: f64| if most { to_q(z) } else { -to_q(z) };
            if let Some(z) = tried.max_by(|a, b| key(*a).total_cmp(&key(*b))) {
                let end = if most { "most" } else { "least" };
                return Decision {
                    z,
                    kind: DecisionKind::Absolute,
                    explanation: format!(
                        "of the styles tried so far, the {end} intense (z {z:.4}; \"{}\")",
                        r.signals[0].word
                    ),
                    error: None,
                    position: None,
                    rule: Some("the most or least intense style so far".into()),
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
            let than = near.iter().any(|t| t == "than") || likeness;
            let as_as = near.iter().any(|t| t == "as") && toks[..at.saturating_sub(3)].iter().any(|t| t == "as");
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
                        explanation: format!("as {which}: went back to it (z {z:.4})"),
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
                        explanation: format!("went back to {which} (z {z:.4})"),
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
                                "went half of the way back to the style before the last change (z {z:.4})"
                            ),
                            error: None,
                            position: None,
                            rule: Some(PARTIAL_UNDO_RULE.into()),
                        }
                    }
                    Some(z) => Decision {
                        z: ctx.clamp(z),
                        kind: DecisionKind::Absolute,
                        explanation: format!("went back to the style before the {changes} (z {z:.4})"),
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
                            "took the last step the other way from where it started (z {start:.4}, {:+.4} in z)",
                            -step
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
                        let z = ctx.clamp(ctx.current() + step * times as f64);
                        let said = if times > 1 { format!(" {times} times") } else { String::new() };
                        let end = if z == ctx.current() { " (already at the end of the range)" } else { "" };
                        Decision {
                            z,
                            kind: DecisionKind::Relative,
                            explanation: format!("repeated the last step{said} ({step:+.4} in z){end}"),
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
                                "the last step ({step:+.4} in z) went the way the prompt did not ask for: took it back (z {start:.4})"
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
