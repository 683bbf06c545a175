//! The reader: a prompt's tokens read into a [`Reading`] — the signals of its pole words, degree
//! modifiers, negations, amounts, shares and levels, and the anchors, steps and recalls that make it
//! relative — before the decision (`super`) turns it into a z.

use super::BuiltinReasoner;
use crate::history::{asks_recall, asks_undo, felt_no_change, times_said, Recall};
use crate::lexicon::{Form, Lexicon};
use crate::rewrites::{inclusive_bounds, modal_negation, range_segments, signed_steps, signs, SURFACES};
use crate::tokens::{clause_start, tokenize, CLAUSE};

/// One piece of evidence about the intensity.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Signal {
    /// Target q in [0, 1] this piece of evidence points at (absolute reading).
    pub(super) q: f64,
    /// Direction (+1 more intense, −1 less) for a relative reading; 0 for midpoint evidence.
    pub(super) direction: f64,
    pub(super) comparative: bool,
    pub(super) word: String,
    /// Which rule read it ("pole word", "WordNet synonym of \"taut\"", "phrasal verb", …).
    pub(super) rule: String,
}

impl Signal {
    /// A relative step in `direction` (+1 more intense), pointing 60 % of the way to that end
    /// when read as an absolute.
    pub(super) fn step(direction: f64, word: String, rule: String) -> Self {
        Signal { q: q_of(direction, 0.6), direction, comparative: true, word, rule }
    }
}

/// What a prompt says, before deciding.
#[derive(Clone, Debug, Default)]
pub(super) struct Reading {
    pub(super) signals: Vec<Signal>,
    pub(super) verbs: Vec<Signal>,
    pub(super) anchor: bool,
    pub(super) unchanged: bool,
    pub(super) repeat: bool,
    pub(super) small: bool,
    pub(super) large: bool,
    /// "than normal/average/usual": a comparative measured from the middle, not from z_prev.
    pub(super) from_midpoint: bool,
    /// "softer than the maximum", "a notch above the lightest": the level (q) a step is measured
    /// from, and the words that name it.
    pub(super) from_level: Option<(f64, String)>,
    /// The signals are the verbs' and warnings' ("press", "don't scratch it"), which count
    /// only when nothing else names a style.
    pub(super) by_verbs: bool,
    /// "more in that direction": the last step's way, sized by the prompt's amount if it has one.
    pub(super) that_way: bool,
    /// "undo that", "go back to how it was": the style before the last change.
    pub(super) undo: bool,
    /// "the opposite", "no, the other way": the last step taken the other way from where it
    /// started (a correction of its direction), or the style mirrored about the middle of the range.
    pub(super) opposite: bool,
    /// "the other extreme", "the opposite end": the end of the range farther from the current style.
    pub(super) other_end: bool,
    /// A step size the prompt gives as a share of the range ("10% firmer", "by a third").
    pub(super) step: Option<f64>,
    /// A set phrase that keeps the style was said ("keep doing that"): its "keep" repeats no step.
    pub(super) kept: bool,
    /// "back to the start", "like the first one": an earlier style by its place.
    pub(super) recall: Option<Recall>,
    /// "twice", "three more times": how many times to repeat the last step.
    pub(super) times: Option<usize>,
    /// A word of assent opened the prompt before more words ("ok, scrub it"): it keeps the style
    /// only when nothing after it asks for one.
    pub(super) assented: bool,
    /// "not softer", "I didn't ask for softer": the way of a comparative said not to be wanted
    /// (+1 more intense).
    pub(super) refused: Option<f64>,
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
pub(super) fn counts_repeats(w: &str) -> bool {
    w == "times"
}

/// Whether a word is any word of a lexicon's axis (owned, related to its poles, its noun, a
/// verb of change or an amount): a prompt with one says something of that axis.
pub(super) fn names_of_axis(lex: &Lexicon, w: &str) -> bool {
    lex.ownership(w) != crate::Ownership::None
        || lex.pole(w).is_some()
        || lex.noun(w).is_some()
        || lex.change_verb(w).is_some()
        || lex.magnitude(w).is_some()
}

/// Words that open the place after a preposition ("a spot on the corner", "crumbs on it").
const PLACE_DETERMINERS: &[&str] =
    &["the", "it", "this", "that", "my", "your", "his", "her", "its", "their", "our", "a"];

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
/// Things a task handles, besides the surfaces worked on: a pole word right before one of them
/// describes the thing ("a heavy blanket"), not the style.
const THINGS: &[&str] = &[
    "cloth",
    "towel",
    "blanket",
    "fabric",
    "sheet",
    "shirt",
    "napkin",
    "rag",
    "garment",
    "sweater",
    "linen",
    "material",
    "duvet",
    "quilt",
    "tablecloth",
];
/// Words that may open a clause before its subject ("hmm, it's tight", "but it's loose").
const INTERJECTIONS: &[&str] =
    &["but", "and", "now", "oh", "hmm", "ugh", "wow", "well", "hey", "ok", "okay", "man", "honestly"];
/// Subjects that begin a description of what the robot is doing now ("you're rushing").
pub(crate) const NOW_SUBJECTS: &[&str] = &["youre", "its", "theyre"];
/// Auxiliaries of such a description ("the cloth is barely moving").
const NOW_AUX: &[&str] = &["is", "are", "was", "were"];
/// Things a task uses or covers whose amount no style sets ("cover more area", "less water").
const NOT_A_STYLE: &[&str] = &[
    "area",
    "surface",
    "ground",
    "water",
    "soap",
    "spray",
    "detergent",
    "cleaner",
    "polish",
    "passes",
    "strokes",
    "circles",
    "coverage",
    "cloths",
    "towels",
    "shirts",
    "folds",
];
/// Words before a noun ("a cleaner", "the window cleaner").
const NOUN_DETERMINERS: &[&str] =
    &["a", "an", "the", "some", "any", "this", "that", "my", "your", "his", "her", "their", "our"];
/// Words that may follow a noun at a clause's end ("like a cleaner on a window").
const NOUN_FOLLOWERS: &[&str] = &["on", "in", "at", "for", "with", "to", "from", "of", "would", "does", "please"];
/// Verbs that make their object what follows it ("get the table cleaner").
const MAKING_VERBS: &[&str] =
    &["get", "make", "keep", "want", "need", "leave", "have", "wipe", "scrub", "rub", "polish", "clean", "fold"];
/// Verbs that say what the thing handled is like ("it's cleaner now", "it looks shinier").
const DESCRIBING_VERBS: &[&str] =
    &["is", "its", "are", "was", "were", "looks", "look", "looked", "seems", "seemed", "got", "getting", "gets"];

/// Words that follow a verb rather than an adjective ("set the …", "set it …", "set to …").
const VERB_OBJECTS: &[&str] = &["the", "it", "to", "this", "that", "my", "your", "its", "them", "a", "an"];
const SKIP_BEFORE_NOUN: &[&str] =
    &["the", "a", "an", "some", "of", "your", "my", "its", "that", "this", "amount", "level", "bit", "lot", "much"];

/// A share written as a word, in percent: "half", "a third", "two thirds", "a quarter",
/// "three quarters" (`prev` is the word before).
pub(super) fn fraction_word(prev: Option<&str>, w: &str) -> Option<f64> {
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
pub(super) fn asks_about_now(toks: &[String], lexicon: &Lexicon) -> bool {
    let first = toks.first().map(String::as_str).unwrap_or("");
    let second = toks.get(1).map(String::as_str).unwrap_or("");
    // ("do it harder" is a request; "do you …" a question.)
    // ("what a weak wipe" is an exclamation.)
    // ("how it was when we began", "how you did it before": a clause, not a question; a
    // question puts its verb first, "how was it".)
    let clause = first == "how" && matches!(second, "it" | "things" | "we" | "you" | "i" | "they");
    let question = (matches!(first, "how" | "whats" | "which" | "is" | "are" | "was") && !clause)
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

fn q_of(direction: f64, strength: f64) -> f64 {
    (0.5 + 0.5 * direction * strength.clamp(0.0, 1.0)).clamp(0.0, 1.0)
}

impl BuiltinReasoner {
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
    pub(super) fn comparative_word(&self, w: &str) -> bool {
        matches!(w, "more" | "less") || self.pole_word(w).is_some_and(|(_, f, _)| f == Form::Comparative)
    }

    /// A pole word, from the lexicon or else a WordNet adjective related to one, with the rule
    /// that found it; an axis noun ("tightness") is not read as its adjective's stem.
    pub(super) fn pole_word(&self, w: &str) -> Option<(crate::lexicon::Pole, Form, String)> {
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
        // "don't wipe like a bulldozer": past a likeness.
        let likeness = (1..=2).any(|b| i.checked_sub(b).is_some_and(|j| toks[j] == "like"));
        let reach = if object || likeness { 5 } else { 3 };
        for back in 1..=reach {
            let Some(j) = i.checked_sub(back) else { break };
            let w = toks[j].as_str();
            if w == CLAUSE {
                break;
            }
            // "stop wiping like a bulldozer", "quit being so rough": a doing stopped.
            if matches!(w, "stop" | "quit") && toks.get(j + 1).is_some_and(|n| n.ends_with("ing") && n.len() > 4) {
                return kind;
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
            // "smooth it out more", "firm it up a bit more": a pole word used as the verb.
            let pole_verb = k == start && toks.get(k + 1).is_some_and(|n| n == "it") && self.pole_word(t).is_some();
            pole_verb
                || lex.change_verb(t).is_some()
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
    pub(super) fn praises(&self, toks: &[String]) -> bool {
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
        let lead = &before[..before.len() - subject_len];
        // "I don't like that it's loose", "I can't stand how tight it is": a dislike of what it
        // is now.
        let dislike = matches!(lead.last().map(String::as_str), Some("that" | "how"))
            && lead.iter().any(|w| matches!(w.as_str(), "dont" | "cant" | "not" | "never"))
            && lead.iter().any(|w| matches!(w.as_str(), "like" | "stand"));
        dislike || lead.iter().all(|w| INTERJECTIONS.contains(&w.as_str()))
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
    pub(super) fn as_possible(toks: &[String], i: usize) -> bool {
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
    pub(super) fn typos(&self, toks: &[String], label_words: &[(String, f64)]) -> Vec<(usize, String)> {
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
    pub(super) fn step_size(&self, r: &Reading) -> (f64, &'static str) {
        match (r.step, r.small, r.large) {
            (Some(step), _, _) => (step, "given"),
            (None, true, false) => (self.lexicon.step_small, "small"),
            (None, false, true) => (self.lexicon.step_large, "large"),
            (None, false, false) if r.repeated_comparative() => (self.lexicon.step_large, "large (said again)"),
            _ => (self.lexicon.step_normal, "normal"),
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
    pub(super) fn read(&self, prompt: &str, label_words: &[(String, f64)]) -> Reading {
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
        // "even more in that direction", "a bit further that way", "go on in the same direction":
        // the last step again, whichever way it went ("more" was a step toward more).
        for j in 1..toks.len() {
            let way = matches!(toks[j - 1].as_str(), "that" | "same" | "this")
                && matches!(toks[j].as_str(), "direction" | "way")
                && !(j >= 2 && matches!(toks[j - 2].as_str(), "not" | "other" | "wrong"));
            let on: Vec<usize> = (clause_start(&toks, j)..j)
                .filter(|&k| matches!(toks[k].as_str(), "more" | "further" | "farther" | "going" | "continue" | "go"))
                .collect();
            if way && !on.is_empty() {
                for k in on {
                    consumed[k] = true;
                }
                r.repeat = true;
                r.anchor = true;
                r.that_way = true;
            }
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
            // "the wrong way, looser" names a direction, not "way looser"; "the way you did it
            // but firmer", "the same way" a manner.)
            let not_much = w == "much" && (prev == Some("not") || prev == Some("by") && prev2 == Some("not"));
            let too_much = w == "much" && prev == Some("too");
            let a_direction = w == "way"
                && matches!(prev, Some("other" | "wrong" | "that" | "the" | "same" | "this" | "which" | "your"))
                // ("the tightest so far": up to now, no size.)
                || w == "far" && prev == Some("so") && next.is_none_or(|n| matches!(n, CLAUSE | "please" | "today"));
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
            // "keep it", "keep that", "keep it there", "keep it steady", "keep it up", "keep at it",
            // "keep" alone: hold the style (were a repeat of the last step); "keep going", "keep
            // on" still repeat it.
            let after = |k: usize| toks.get(i + k).map(String::as_str).filter(|t| *t != CLAUSE);
            let holds = w == "keep"
                && match next.filter(|t| *t != CLAUSE) {
                    None => true,
                    Some("it" | "that" | "this" | "things") => matches!(
                        after(2),
                        None | Some("there" | "here" | "steady" | "constant" | "up" | "still" | "now" | "please")
                    ),
                    Some("at") => after(2) == Some("it"),
                    Some("up") => matches!(after(2), None | Some("the")),
                    _ => false,
                };
            // "keep it the same", "keep everything as it is", "keep going like this": hold the
            // style (were a repeat of the last step; so was "keep everything but go faster").
            let held_so = w == "keep" && {
                let rest: Vec<&str> = toks[i + 1..]
                    .iter()
                    .map(String::as_str)
                    .take_while(|t| !matches!(*t, CLAUSE | "but" | "and" | "then"))
                    .collect();
                // ("keep everything but go faster", "keep the rest": hold what is not named.)
                rest.iter().any(|t| {
                    matches!(
                        *t,
                        "same"
                            | "unchanged"
                            | "constant"
                            | "steady"
                            | "stable"
                            | "consistent"
                            | "is"
                            | "everything"
                            | "rest"
                    )
                }) || rest.windows(2).any(|p| p[0] == "like" && matches!(p[1], "this" | "that"))
            };
            if keeps_noun || holds || held_so {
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
            // ("on the other side", "the other side of the table": a place, not an end.)
            let place = next == Some("side")
                && (i >= 2 && matches!(toks[i - 2].as_str(), "on" | "at" | "from")
                    || toks.get(i + 2).is_some_and(|t| t == "of")
                        && !toks.get(i + 4).is_some_and(|t| matches!(t.as_str(), "range" | "scale" | "spectrum")));
            let end = matches!(next, Some("end" | "extreme" | "side" | "ends" | "extremes")) && !place;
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
            // ("ok, scrub it", "good, now scrub it", "ok now really scrub it": an opening word of
            // assent before a new request keeps nothing; the request is read.)
            let opening = i == 0 && matches!(next, Some(CLAUSE | "now")) && toks.len() > 2;
            if self.praise_at(&toks, i) {
                if opening {
                    r.assented = true;
                } else {
                    r.unchanged = true;
                }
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
            // ("less like a bulldozer": a thing's article before it.)
            if matches!(w, "more" | "less") && next == Some("like") {
                let at = i + 2 + usize::from(toks.get(i + 2).is_some_and(|t| matches!(t.as_str(), "a" | "an")));
                let liked = toks.get(at).and_then(|t| {
                    self.pole_word(t).map(|(p, ..)| p.polarity).or_else(|| lex.verb(t).map(|p| p.polarity))
                });
                if let Some(polarity) = liked {
                    let direction = if w == "more" { polarity } else { -polarity };
                    for c in consumed.iter_mut().take(at + 1).skip(i + 1) {
                        *c = true;
                    }
                    r.signals.push(Signal::step(
                        direction,
                        toks[i..=at].join(" "),
                        "\"more/less like …\": a step toward (away from) it".into(),
                    ));
                    continue;
                }
            }
            // "no more pressure", "no more force", "no more pressing": a warning against going
            // further that way, as "no harder" is: keep ("there's no more pressure" is a
            // description, read below).
            if w == "more"
                && prev == Some("no")
                && next.is_some_and(|n| lex.noun(n).is_some() || lex.verb(n).is_some())
                && !(i >= 2 && matches!(toks[i - 2].as_str(), "theres" | "is" | "was" | "its"))
            {
                r.unchanged = true;
                consumed[i + 1] = true;
                continue;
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
                // ("10% below the max", "30% above the minimum": the size of the step from it.)
                let comparative = toks.get(after).is_some_and(|n| {
                    self.comparative_word(n) || matches!(n.as_str(), "below" | "above" | "under" | "over")
                });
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
            // "make it cleaner", "as clean as possible", "shinier": a better result of the work
            // asked for, a step toward more when nothing else names a style (as work left undone
            // is; "less clean" toward less). Said of the thing ("it's cleaner now", "it looks
            // shinier") or negated ("no cleaner") it asks for nothing.
            if let Some(form) = lex.done_form(w) {
                let compared_by = (1..=2)
                    .filter_map(|back| i.checked_sub(back))
                    .take_while(|&j| toks[j] != CLAUSE)
                    .find(|&j| matches!(toks[j].as_str(), "more" | "less"));
                let compared = form != Form::Base || compared_by.is_some() || Self::as_possible(&toks, i);
                let start = clause_start(&toks, i);
                let said_of_it = toks[start..i].iter().any(|t| DESCRIBING_VERBS.contains(&t.as_str()));
                // "like a professional cleaner", "use the glass cleaner": the noun, someone or
                // something that cleans (a determiner, the words between it and the word saying
                // no degree, and nothing after but a preposition or the clause's end); "a cleaner
                // fold", "a bit cleaner", "the cleaner the better" are comparisons.
                let noun = form == Form::Comparative
                    && (start..i).rev().take(3).find(|&j| NOUN_DETERMINERS.contains(&toks[j].as_str())).is_some_and(
                        |d| {
                            // ("get the table cleaner": what is made cleaner, then how.)
                            let made = d.checked_sub(1).is_some_and(|v| MAKING_VERBS.contains(&toks[v].as_str()));
                            !made
                                && toks[d + 1..i].iter().all(|t| {
                                    lex.degree(t).is_none()
                                        && !lex.is_small_step(t)
                                        && !lex.is_large_step(t)
                                        && !matches!(t.as_str(), "more" | "less" | "bit" | "little" | "lot" | "much")
                                })
                        },
                    )
                    && next.is_none_or(|n| n == CLAUSE || NOUN_FOLLOWERS.contains(&n));
                if compared && !said_of_it && !noun && self.negation_before(&toks, i) == Negation::None {
                    let direction = match compared_by {
                        Some(j) if toks[j] == "less" => -1.0,
                        _ => 1.0,
                    };
                    if let Some(j) = compared_by {
                        consumed[j] = true;
                    }
                    let rule = "a better result asked for (\"make it cleaner\"): a step toward more";
                    r.verbs.push(Signal::step(direction, w.to_string(), rule.into()));
                }
                continue;
            }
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
                // ("twice as firm as now", "half as hard as before": the large step above, from
                // the style now; they were kept.)
                let multiplied = matches!(times, Some("twice" | "double" | "thrice" | "half"));
                if !negated && Self::as_before(&toks, i) {
                    consumed[i + 1] = true;
                    if multiplied {
                        r.anchor = true;
                    } else {
                        r.unchanged = true;
                        continue;
                    }
                }
                // "barely above medium": how far past the level, read with the level.
                if matches!(w, "barely" | "hardly") && matches!(next, Some("above" | "over" | "below" | "under")) {
                    continue;
                }
                // "you're barely touching it", "there's hardly any pressure": what it does now is
                // too little, a step toward more.
                // ("it's barely dirty": little left to do, read with the dirt.)
                let dirt_next = next.is_some_and(|n| lex.is_unfinished(n));
                if matches!(w, "barely" | "hardly" | "scarcely") && dirt_next {
                    continue;
                }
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
                // "it's a heavy blanket", "on the rough table": a word of the thing handled, which
                // names no style.
                if !comparative
                    && !superlative
                    && !OF_THE_THING.contains(&w)
                    && next.is_some_and(|n| THINGS.contains(&n) || SURFACES.contains(&n))
                {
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
                    // ("40% over medium": the share said before it.)
                    let strength = match (r.step, qualifier) {
                        (Some(step), _) => 2.0 * step,
                        (None, Some("just" | "barely")) => 2.0 * lex.step_small,
                        (None, Some(q)) if q == "well" || lex.is_large_step(q) => 2.0 * lex.step_large,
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
                } else if matches!(w, "middle" | "center" | "centre")
                    && prev == Some("the")
                    && (matches!(
                        next,
                        Some("needs" | "need" | "could" | "should" | "has" | "still" | "wants" | "requires")
                    ) || matches!(next, Some("is" | "looks"))
                        && toks.get(i + 2).is_some_and(|t| !lex.is_unchanged(t)))
                {
                    // "the middle needs more pressure", "the center is still dirty": a place, the
                    // subject of what follows (was the middle of the range averaged in).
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
                // asks for, not more intensity; "smooth it out more": a step of the pole word
                // used as the verb.
                let start = clause_start(&toks, i);
                if toks.get(start + 1).is_some_and(|n| n == "it") {
                    if let Some(s) = r.signals.iter_mut().rev().find(|s| s.word == toks[start] && !s.comparative) {
                        *s = Signal::step(s.direction, s.word.clone(), s.rule.clone());
                    }
                }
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
            // "halfway up", "halfway down", "a quarter of the way up": where along the range the
            // share says ("up" was averaged in as a level of its own).
            let along = |k: usize| matches!(toks[k].as_str(), "halfway" | "midway" | "partway");
            let of_the_way = i >= 3 && toks[i - 1] == "way" && toks[i - 2] == "the" && toks[i - 3] == "of";
            if (w == "up" && i >= 1 && (along(i - 1) || of_the_way)) || (w == "down" && i >= 1 && along(i - 1)) {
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
                // "show me the full range", "the whole scale": all of it, no level.
                if matches!(w, "full" | "whole" | "entire") && matches!(next, Some("range" | "spectrum" | "scale")) {
                    continue;
                }
                if w == "all" && prev == Some("at") {
                    continue;
                }
                // "cover more area", "use less water", "more passes": an amount of something no
                // style sets (was a step of intensity).
                // ("less surface pressure", "more surface contact": a noun of this axis after it.)
                let of_axis = toks.get(i + 2).is_some_and(|t| lex.noun(t).is_some() || t == "contact");
                if matches!(w, "more" | "less" | "fewer") && next.is_some_and(|n| NOT_A_STYLE.contains(&n)) && !of_axis
                {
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
                        // "that's plenty", "that's plenty firm", "it's plenty of pressure": enough.
                        if w == "plenty" {
                            let of = usize::from(next == Some("of"));
                            if let Some(k) =
                                Some(i + 1 + of).filter(|&k| toks.get(k).is_some_and(|t| self.pole_word(t).is_some()))
                            {
                                consumed[k] = true;
                            }
                            r.unchanged = true;
                            continue;
                        }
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
                // ("as low as it goes", "as high as possible": the end, like "the lowest".)
                let (q, comparative) =
                    if lex.is_extreme(w) || lex.is_absolute_magnitude(w) && Self::as_possible(&toks, i) {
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
            // ("scratch that": take the last change back.)
            let retracts = r.undo && w == "scratch" && matches!(next, Some("that" | "this"));
            if (lex.is_harm(w) || fragile) && !retracts {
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
                // "it's just dusty", "the table is only a little dirty": little to do, a step
                // toward less (was toward more).
                let said = before.iter().rposition(|t| matches!(t.as_str(), "is" | "its" | "thats" | "are" | "looks"));
                let minor = said.is_some_and(|k| {
                    let between = &before[k + 1..];
                    let slight = |t: &str| matches!(t, "just" | "only" | "slightly" | "barely" | "mildly" | "hardly");
                    between.iter().any(|t| slight(t))
                        && between.iter().all(|t| slight(t) || matches!(t.as_str(), "a" | "little" | "bit" | "tad"))
                });
                // (Of soil on a surface only: "it's only a little wrinkled" is still work left.)
                let of_cloth = ["wrinkl", "unrav", "unfold", "slip", "slid", "undone", "apart", "missed"]
                    .iter()
                    .any(|p| w.starts_with(p));
                if minor && !of_cloth && self.negation_before(&toks, i) == Negation::None && !praise {
                    let rule = "little left to do (\"it's only a little dirty\"): a step toward less";
                    r.verbs.push(Signal::step(-1.0, w.to_string(), rule.into()));
                    continue;
                }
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
            r.by_verbs = !r.signals.is_empty();
        }
        // An opening word of assent with no request after it keeps the style ("yes, that's it").
        if r.assented && r.signals.is_empty() {
            r.unchanged = true;
        }
        r
    }
}
