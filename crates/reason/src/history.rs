//! What a prompt says of the conversation's earlier styles, and where they are: an earlier style
//! by its place ("back to the start", "the first one"), a change taken back ("undo", "the
//! previous was better"), a step again ("one more time", "nothing changed"), the last step as
//! too far or not far enough, and the conversation's own extremes ("the firmest so far").

use crate::context::{DecisionKind, StyleContext};
use crate::tokens::{tokenize, CLAUSE};

/// An earlier style of the conversation, named by its place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Recall {
    /// The style the conversation began with ("back to the start", "the original").
    Start,
    /// The n-th style a prompt gave (1 for "the first one"), each counted once.
    Nth(usize),
    /// The style now, said as the last one ("as tight as the last one", "like the last try").
    Last,
}

/// Whether a prompt names an earlier style by its place: "go back to the start", "same as the
/// beginning", "the original setting", "reset", "like the first one", "the second style".
pub(crate) fn asks_recall(toks: &[String]) -> Option<Recall> {
    recall_at(toks).map(|(r, _)| r)
}

/// [`asks_recall`] with the index of the word that names the place ("first", "start").
pub(crate) fn recall_at(toks: &[String]) -> Option<(Recall, usize)> {
    const THING: &[&str] = &[
        "one", "style", "setting", "settings", "try", "attempt", "version", "time", "way", "fold", "wipe", "pass",
        "run", "round", "go",
    ];
    let w = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    let at = |i: usize| match w(i) {
        "start" | "beginning" | "outset" if i > 0 && w(i - 1) == "the" => Some(Recall::Start),
        "original" | "initial" if THING.contains(&w(i + 1)) || i > 0 && w(i - 1) == "the" => Some(Recall::Start),
        "first" if i > 0 && w(i - 1) == "at" => Some(Recall::Start),
        "reset" => Some(Recall::Start),
        // "back to where we started", "how it was when we began"
        "started" | "began" | "begun" | "start" | "begin"
            if i > 1
                && matches!(w(i - 1), "we" | "you" | "it" | "i")
                && matches!(w(i - 2), "where" | "when" | "how") =>
        {
            Some(Recall::Start)
        }
        "over" if i > 0 && w(i - 1) == "start" => Some(Recall::Start),
        // ("between the first and the last": "the last" at a clause's end, as "the first".)
        // ("forget the last one" takes it back.)
        "last" | "latest"
            if i > 0
                && w(i - 1) == "the"
                && (THING.contains(&w(i + 1)) || matches!(w(i + 1), "" | CLAUSE))
                && !(i > 1 && (RETRACTS.contains(&w(i - 2)) || w(i - 2) == "undo")) =>
        {
            Some(Recall::Last)
        }
        o => {
            let n = ["first", "second", "third", "fourth", "fifth"]
                .iter()
                .position(|x| *x == o)
                .or_else(|| ["1st", "2nd", "3rd", "4th", "5th"].iter().position(|x| *x == o))?;
            let ends = THING.contains(&w(i + 1)) || (i > 0 && w(i - 1) == "the" && matches!(w(i + 1), "" | CLAUSE));
            ends.then_some(Recall::Nth(n + 1))
        }
    };
    (0..toks.len()).find_map(|i| at(i).map(|r| (r, i)))
}

/// Whether a prompt asks for the style the conversation began with ("back to the start",
/// "reset"): on several axes, every axis goes back.
pub(crate) fn asks_start(toks: &[String]) -> bool {
    asks_recall(toks) == Some(Recall::Start)
}

/// The axis value of an earlier style (`None` with no such style yet), and how it is described.
pub(crate) fn recall_target(ctx: &StyleContext, recall: Recall) -> Result<(f64, String), String> {
    match recall {
        Recall::Start => ctx
            .history
            .first()
            .map(|t| (t.z_before, "the style the conversation began with".to_string()))
            .ok_or_else(|| "this is still the style the conversation began with".to_string()),
        Recall::Last => Ok((ctx.current(), "the last style (the current one)".to_string())),
        Recall::Nth(n) => {
            let start = ctx.history.first().map_or(ctx.current(), |t| t.z_before);
            let styles = styles_given(&start, ctx.history.iter().map(|t| (t.z, t.kind != DecisionKind::Unchanged)));
            let ordinal = ordinal(n);
            styles.get(n - 1).map(|z| (*z, format!("the {ordinal} style a prompt gave"))).ok_or_else(|| {
                format!("there is no {ordinal} style yet (the conversation has given {} so far)", styles.len())
            })
        }
    }
}

/// The styles a conversation gave, each once, in the order it first gave them (going back to
/// one gives no new one): `turns` holds each turn's style and whether it was decided as a change
/// (a first prompt that named the style already there gave it too: "medium" from the middle is
/// the first style; a turn that kept it gave none). One style per axis or the whole vector.
pub(crate) fn styles_given<T: PartialEq>(start: &T, turns: impl IntoIterator<Item = (T, bool)>) -> Vec<T> {
    let mut styles: Vec<T> = Vec::new();
    for (z, changed) in turns {
        if (z != *start || changed) && !styles.contains(&z) {
            styles.push(z);
        }
    }
    styles
}

/// "first" … "fifth" for a place 1 … 5 (the places a recall names).
pub(crate) fn ordinal(n: usize) -> &'static str {
    ["first", "second", "third", "fourth", "fifth"][n.clamp(1, 5) - 1]
}

/// Whether a prompt asks to take the last change back ("undo that", "revert", "go back", "put it
/// back how it was", "the previous one"); only where it names no style of its own.
pub(crate) fn asks_undo(toks: &[String]) -> bool {
    let w = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    (0..toks.len()).any(|i| match w(i) {
        "undo" | "revert" => true,
        // ("move back from the table" is a move, not an undo.)
        "back" if !matches!(w(i + 1), "from" | "away" | "off") => {
            i > 0 && matches!(w(i - 1), "go" | "change" | "put" | "set" | "switch" | "move" | "come")
                || i > 1 && matches!(w(i - 2), "go" | "change" | "put" | "set" | "switch" | "move") && w(i - 1) == "it"
                // "back two steps", "back 3 changes"
                || crate::phrases::number_at(toks, i + 1).is_some_and(|(_, len)| CHANGES.contains(&w(i + 1 + len)))
        }
        // "never mind", "scratch that", "forget the last one", "ignore what I said": the last
        // change taken back (were kept; "scratch that" was a warning of damage).
        "nevermind" => true,
        "mind" => i > 0 && w(i - 1) == "never" && matches!(w(i + 1), "" | CLAUSE | "that" | "then" | "please"),
        // (Said as a request, first in its clause: "you'll scratch it" is a warning.)
        r if RETRACTS.contains(&r)
            && (i == 0
                || matches!(
                    w(i - 1),
                    CLAUSE | "no" | "actually" | "wait" | "ok" | "okay" | "oh" | "just" | "please" | "hmm" | "sorry"
                )) =>
        {
            let ends = |k: usize| matches!(w(k), "" | CLAUSE | "please" | "then");
            matches!(w(i + 1), "that" | "this") && ends(i + 2)
                || w(i + 1) == "it" && w(i) != "scratch" && ends(i + 2)
                || matches!(w(i + 1), "the" | "my" | "that")
                    && w(i + 2) == "last"
                    && (ends(i + 3) || matches!(w(i + 3), "one" | "change" | "step" | "request" | "bit"))
                || w(i + 1) == "what" && matches!(w(i + 2), "i" | "you") && matches!(w(i + 3), "said" | "just" | "did")
        }
        // "the one before last", "the second to last one", "the penultimate one": the style
        // before the current one.
        "penultimate" => true,
        "second" => w(i + 1) == "to" && w(i + 2) == "last",
        "was" => i > 1 && w(i - 1) == "it" && matches!(w(i - 2), "how" | "way"),
        // "the previous one", "the previous was better", "go to the previous"
        "previous" => matches!(w(i + 1), "one" | "style" | "setting" | "was" | "is" | "" | CLAUSE | "please"),
        // "the earlier one was better"
        "earlier" => i > 0 && w(i - 1) == "the" && matches!(w(i + 1), "one" | "style" | "setting" | "version"),
        // "that was worse", "it got worse", "you made it worse": the last change, taken back.
        "worse" => {
            matches!(w(i + 1), "" | CLAUSE | "now" | "than") && {
                let said = |k: usize| matches!(w(k), "was" | "thats" | "is" | "got" | "its" | "made" | "getting");
                // ("worse", "even worse", "ugh, much worse": said alone, of the last change)
                let alone = toks[..i].iter().all(|t| {
                    matches!(
                        t.as_str(),
                        CLAUSE | "even" | "much" | "way" | "far" | "ugh" | "no" | "nope" | "oh" | "hmm"
                    )
                });
                alone
                    || i > 0 && said(i - 1)
                    || i > 1 && said(i - 2) && matches!(w(i - 1), "it" | "even" | "much" | "way")
            }
        }
        // "like it was two steps ago", "how it was a few changes ago".
        "ago" => i > 0 && CHANGES.contains(&w(i - 1)),
        // "the one before that", "the setting before this", "the one before was better", "the
        // one from before", "it was better before".
        "before" => {
            let thing = |k: usize| matches!(w(k), "one" | "style" | "setting" | "version" | "level");
            let this = matches!(w(i + 1), "that" | "this") && matches!(w(i + 2), "" | "one" | CLAUSE | "please");
            let ends = matches!(w(i + 1), "" | CLAUSE | "please" | "was" | "is" | "better");
            let last = w(i + 1) == "last" && matches!(w(i + 2), "" | "one" | CLAUSE | "please");
            i > 0 && thing(i - 1) && (this || ends || last)
                || i > 1 && w(i - 1) == "from" && thing(i - 2)
                || i > 0 && w(i - 1) == "better"
        }
        _ => false,
    })
}

/// Whether a prompt speaks of the styles the conversation has had ("so far", "yet", "you've
/// done", "we tried", "of those").
pub(crate) fn names_styles_so_far(toks: &[String]) -> bool {
    let w = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    (0..toks.len()).any(|i| match w(i) {
        "far" => i > 0 && w(i - 1) == "so",
        "yet" => matches!(w(i + 1), "" | CLAUSE | "please"),
        "done" | "did" | "tried" | "made" | "had" => {
            i > 0 && matches!(w(i - 1), "you" | "youve" | "we" | "weve" | "have" | "ive" | "i")
        }
        "those" | "them" => i > 0 && w(i - 1) == "of",
        _ => false,
    })
}

/// Whether a prompt says the last change was not felt ("nothing changed", "it didn't change",
/// "I can't tell the difference", "did you even change anything?"): the step again. ("Don't
/// change anything", "no changes" keep the style.)
pub(crate) fn felt_no_change(toks: &[String]) -> bool {
    let w = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    (0..toks.len()).any(|i| match w(i) {
        "changed" | "happened" => {
            w(i.wrapping_sub(1)) == "nothing" || w(i.wrapping_sub(2)) == "nothing" && w(i - 1) == "has"
        }
        "change" | "do" if i > 0 => matches!(w(i - 1), "didnt" | "hasnt" | "doesnt"),
        "difference" => {
            let before = &toks[i.saturating_sub(4)..i];
            before.iter().any(|t| matches!(t.as_str(), "no" | "cant" | "cannot" | "couldnt" | "dont" | "any"))
                && before.iter().all(|t| !matches!(t.as_str(), "more" | "big" | "bigger"))
        }
        "anything" => i > 0 && w(i - 1) == "change" && matches!(w(i.wrapping_sub(2)), "even" | "you"),
        _ => false,
    })
}

/// How far the last step went, said of the step alone ("too much", "not enough", "you went too
/// far", "a bit too much"): `Some((true, share))` for a step that went too far, of which `share`
/// is taken back; `Some((false, share))` for one that did not go far enough, `share` of it taken
/// again. `None` when the prompt says more than that ("too much pressure" is a complaint about
/// the style, not about the step).
pub(crate) fn step_was_off(toks: &[String]) -> Option<(bool, f64)> {
    const FILLERS: &[&str] = &[
        "whoa", "woah", "oh", "oops", "ok", "okay", "no", "nope", "hmm", "um", "uh", "that", "thats", "this", "its",
        "it", "is", "was", "still", "just", "now", "you", "yeah", "hey", "please", "the", "change", "step", "of",
        "bit", "a", "again",
    ];
    let words: Vec<&str> = toks.iter().map(String::as_str).filter(|w| *w != CLAUSE && !FILLERS.contains(w)).collect();
    // A degree before "too" ("way too much", "slightly too far", "a bit too much").
    let too = toks.iter().position(|t| t == "too").unwrap_or(0);
    let before = &toks[..too];
    let degree = if before.iter().any(|t| matches!(t.as_str(), "way" | "far" | "much" | "lot")) {
        1.5
    } else if before.iter().any(|t| matches!(t.as_str(), "bit" | "little" | "slightly" | "tad" | "touch" | "somewhat"))
    {
        0.5
    } else {
        1.0
    };
    let core: Vec<&str> = match words.iter().position(|w| *w == "too") {
        Some(k)
            if words[..k].iter().all(|w| {
                matches!(*w, "way" | "far" | "much" | "lot" | "little" | "slightly" | "tad" | "touch" | "somewhat")
            }) =>
        {
            words[k..].to_vec()
        }
        _ => words.clone(),
    };
    let core = core.as_slice();
    let over = matches!(
        core,
        ["too", "much" | "far" | "big" | "large"]
            | ["went" | "gone" | "goes" | "moved", "too", "far"]
            | ["overdid" | "overdone" | "overshot" | "overshoot" | "overcorrected"]
            // "not that much", "not so far", "not quite so much" ("that" is a filler)
            | ["not", "much" | "far"]
            | ["not", "so" | "quite", "much" | "far"]
            | ["not", "quite", "so", "much" | "far"]
    );
    let under = matches!(
        core,
        ["not", "enough"]
            | ["undershot" | "undershoot" | "underdid" | "underdone" | "undercorrected"]
            | ["not", "far" | "quite" | "big", "enough"]
            | ["too", "little" | "small"]
            | ["didnt", "go", "far", "enough"]
    );
    let quite = core.contains(&"quite");
    match (over, under) {
        // Half of it back; "way too far" most of it, "slightly too much" a quarter.
        (true, _) if quite => Some((true, 0.25)),
        (true, _) => Some((true, (0.5f64 * degree).min(0.75))),
        // The same step again; "not quite enough" half of it.
        (_, true) => Some((false, if quite || degree < 1.0 { 0.5 } else { 1.0 })),
        _ => None,
    }
}

/// The rule of a correction of the direction ("no, the other way" right after a step).
pub(crate) const CORRECTION_RULE: &str = "the opposite: the last step the other way from where it started";

/// The last step of the conversation as (where it started, its size in z), when the last turn was
/// a step. A correction ("wrong way") counts as the step it corrected, from the same start the
/// other way, so "again" after it repeats the corrected step and a second "the other way" turns it
/// back.
pub(crate) fn last_move(ctx: &StyleContext) -> Option<(f64, f64)> {
    let mut sign = 1.0;
    for (i, t) in ctx.history.iter().enumerate().rev() {
        if t.kind != DecisionKind::Relative {
            return None;
        }
        if i > 0 && t.rule.as_deref() == Some(CORRECTION_RULE) {
            sign = -sign;
            continue;
        }
        return Some((t.z_before, sign * (t.z - t.z_before)));
    }
    None
}

/// The rule of a decision that took the last change back: the turns that cancel a change.
pub(crate) const UNDO_RULE: &str = "undo the last change";

/// The rule of a decision that went part of the way back ("go back a bit"): a change of its own,
/// which a later "undo" takes back, not the cancelling of the change before it.
pub(crate) const PARTIAL_UNDO_RULE: &str = "undo part of the last change (\"go back a bit\")";
/// The rule of a redo: the change the last undo took back, made again.
pub(crate) const REDO_RULE: &str = "redo the change the last undo took back";

/// "redo", "redo that", "undo the undo": the change the last undo took back, made again (a
/// "redo" alone was unread; "undo the undo" was an undo of the undo's own turn, which is the
/// same place, but said nothing of it).
pub(crate) fn asks_redo(toks: &[String]) -> bool {
    let words: Vec<&str> = toks
        .iter()
        .map(String::as_str)
        .filter(|t| {
            !matches!(
                *t,
                CLAUSE | "please" | "ok" | "okay" | "actually" | "that" | "it" | "the" | "this" | "last" | "one"
            )
        })
        .collect();
    matches!(words.as_slice(), ["redo"] | ["undo", "undo"] | ["undo", "your", "undo"] | ["undo", "my", "undo"])
}

/// The z a redo goes to: where the last change that moved the style started from, when that
/// change was an undo (`Err` says why there is none).
pub(crate) fn redo_target(ctx: &StyleContext) -> Result<f64, &'static str> {
    let last = ctx.history.iter().rev().find(|t| t.kind != DecisionKind::Unchanged && t.z != t.z_before);
    match last {
        Some(t) if matches!(t.rule.as_deref(), Some(UNDO_RULE | PARTIAL_UNDO_RULE)) => Ok(t.z_before),
        Some(_) => Err("the last change was no undo, so there is nothing to redo"),
        None => Err("there is no change to redo yet"),
    }
}

/// The style before the last change that was not itself taken back: each undo in the history
/// cancels the change before it, so "undo" twice goes back two changes.
/// "Undo twice", "go back two steps", "undo the last three changes" go back that many (as far as
/// the history goes); with fewer changes than asked, to the style before the first.
pub(crate) fn undo_target(ctx: &StyleContext, count: usize) -> Option<f64> {
    let mut cancelled = 0usize;
    let mut left = count.max(1);
    let mut target = None;
    for t in ctx.history.iter().rev() {
        let toks = tokenize(&t.prompt);
        // A turn the built-in reader decided names its rule; one without (another reasoner's) is
        // told by its words.
        let cancels = match t.rule.as_deref() {
            Some(rule) => rule == UNDO_RULE,
            None => asks_undo(&toks) && asks_recall(&toks).is_none(),
        };
        if cancels {
            cancelled += undo_count(&toks);
        } else if t.z != t.z_before {
            if cancelled == 0 {
                target = Some(t.z_before);
                left -= 1;
                if left == 0 {
                    break;
                }
            } else {
                cancelled -= 1;
            }
        }
    }
    target
}

/// How many times a prompt says to do something: "twice", "thrice", "3 times", "two more
/// times", "x2", "2x".
pub(crate) fn times_said(toks: &[String]) -> Option<usize> {
    let whole = |v: f64| (v.fract() == 0.0 && (2.0..=10.0).contains(&v)).then_some(v as usize);
    (0..toks.len()).find_map(|i| match toks[i].as_str() {
        "twice" => Some(2),
        "thrice" => Some(3),
        // "a couple more times", "a few more times".
        "couple" | "few"
            if toks.get(i + 1).is_some_and(|t| t == "more") && toks.get(i + 2).is_some_and(|t| t == "times") =>
        {
            Some(if toks[i] == "couple" { 2 } else { 3 })
        }
        w if w.len() >= 2 && (w.starts_with('x') || w.ends_with('x')) => {
            w.trim_matches('x').parse::<f64>().ok().and_then(whole)
        }
        _ => {
            let (v, len) = crate::phrases::number_at(toks, i)?;
            let mut j = i + len;
            if toks.get(j).is_some_and(|t| t == "more") {
                j += 1;
            }
            toks.get(j).is_some_and(|t| t == "times").then(|| whole(v)).flatten()
        }
    })
}

/// How many changes an undo takes back: "undo twice", "go back two steps", "the last 3
/// changes"; one unless said.
pub(crate) fn undo_count(toks: &[String]) -> usize {
    let counted = (0..toks.len()).find_map(|i| {
        let (v, len) = crate::phrases::number_at(toks, i)?;
        // ("go back two": the number right after "back")
        let unit = toks.get(i + len).is_some_and(|t| CHANGES.contains(&t.as_str()))
            || i > 0 && toks[i - 1] == "back" && toks.get(i + len).is_none_or(|t| t == CLAUSE || t == "please");
        (unit && v.fract() == 0.0 && (1.0..=20.0).contains(&v)).then_some(v as usize)
    });
    counted.or_else(|| times_said(toks)).unwrap_or(1)
}

/// Verbs that take back what was said ("scratch that", "forget the last one").
const RETRACTS: &[&str] = &["scratch", "forget", "ignore", "disregard", "cancel"];

/// Words that count changes ("two steps", "3 changes").
const CHANGES: &[&str] = &["steps", "changes", "step", "change", "turns", "turn", "prompts", "tries"];

/// The rule of a turn that remembered the style ("remember this one", "call this soft mode"):
/// a later "back to the saved one" or "soft mode" finds it by this rule.
pub(crate) const MARK_RULE: &str = "remember this style (\"save this one\", \"call this soft mode\")";

/// Words that begin a name after "as" or "call it", and are not part of it.
const NAME_SKIP: &[&str] = &["my", "the", "a", "an", "our", "your", "new"];

/// Whether a prompt asks to remember the style it runs with now, and the name it gives it (empty
/// when none): "remember this one", "save this setting", "bookmark that", "don't forget this",
/// "keep this in mind", "note this down", "make this my favourite", "save it as my go-to",
/// "call this soft mode". The name is what follows "as" or "call it", to the clause's end, without
/// a leading "my"/"the". `None` for "remember to press harder" or "save the cloth".
pub(crate) fn marks(toks: &[String]) -> Option<Vec<String>> {
    marks_at(toks).map(|m| m.name)
}

/// A request to remember a style, and where in the prompt's tokens it is.
pub(crate) struct Mark {
    pub name: Vec<String>,
    /// The first token of the request and the one after it.
    pub start: usize,
    pub end: usize,
}

/// The verbs of a request to remember ("remember this", "save it as …").
const MARK_VERBS: &[&str] = &["remember", "save", "bookmark", "memorize", "memorise", "store", "mark", "note"];
/// The words that make a style a favourite ("make this my favourite").
pub(crate) const FAVOURITE: &[&str] = &["favourite", "favorite", "fav", "goto"];

/// Whether `prompt` can hold a request to remember: it has one of the words every such request
/// needs (`MARK_VERBS`, "forget", "keep", "call", "name", `FAVOURITE`), looked for in its text
/// lower-cased, without apostrophes and with letter runs cut to two, as `tokenize` leaves its
/// words. A test to pass over the turns of a conversation without tokenizing each of them.
fn may_mark(prompt: &str) -> bool {
    let mut text = String::with_capacity(prompt.len());
    let (mut last, mut run) = (None, 0);
    for c in prompt.chars().flat_map(char::to_lowercase).filter(|&c| c != '\'' && c != '’') {
        run = if Some(c) == last { run + 1 } else { 1 };
        last = Some(c);
        if run <= 2 || !c.is_alphabetic() {
            text.push(c);
        }
    }
    MARK_VERBS.iter().chain(FAVOURITE).chain(&["forget", "keep", "call", "name"]).any(|w| text.contains(w))
}

/// [`marks`], with the request's place among the tokens.
pub(crate) fn marks_at(toks: &[String]) -> Option<Mark> {
    let w = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    let object = |i: usize| matches!(w(i), "this" | "that" | "it" | "these");
    let name_from = |mut i: usize| {
        while NAME_SKIP.contains(&w(i)) {
            i += 1;
        }
        let name: Vec<String> =
            toks[i.min(toks.len())..].iter().take_while(|t| t.as_str() != CLAUSE).cloned().collect();
        let end = i + name.len();
        // "my go-to" (read as "go to") is a favourite.
        if name == ["go", "to"] {
            (vec!["favourite".to_string()], end)
        } else {
            (name, end)
        }
    };
    for i in 0..toks.len() {
        let verb = match w(i) {
            v if MARK_VERBS.contains(&v) => true,
            "forget" => i > 0 && matches!(w(i - 1), "dont" | "not" | "never"),
            _ => false,
        };
        let start = if verb && w(i) == "forget" { i - 1 } else { i };
        // "remember this (one|setting)", "save it as …", "note that down".
        if verb && object(i + 1) {
            let mut j = i + 2;
            if matches!(w(j), "one" | "setting" | "style" | "level" | "pressure" | "tension" | "down") {
                j += 1;
            }
            let (name, end) = if w(j) == "as" { name_from(j + 1) } else { (Vec::new(), j) };
            return Some(Mark { name, start, end });
        }
        // "keep this in mind"
        if w(i) == "keep" && object(i + 1) && w(i + 2) == "in" && w(i + 3) == "mind" {
            return Some(Mark { name: Vec::new(), start: i, end: i + 4 });
        }
        // "call this soft mode", "name it my go-to"
        if matches!(w(i), "call" | "name") && object(i + 1) && !matches!(w(i + 2), "" | CLAUSE) {
            let (name, end) = name_from(i + 2);
            return (!name.is_empty()).then_some(Mark { name, start: i, end });
        }
        // "make this my favourite", "this is my favourite", "that's my go-to"
        let favourite = |k: usize| FAVOURITE.contains(&w(k));
        let end = if w(i) == "make" && object(i + 1) && w(i + 2) == "my" && favourite(i + 3) {
            Some(i + 4)
        } else if matches!(w(i), "this" | "that" | "thats" | "its") {
            if favourite(i + 1) {
                Some(i + 2)
            } else if w(i + 1) == "my" && favourite(i + 2) {
                Some(i + 3)
            } else if w(i + 1) == "is" && w(i + 2) == "my" && favourite(i + 3) {
                Some(i + 4)
            } else {
                None
            }
        } else {
            None
        };
        if let Some(end) = end {
            return Some(Mark { name: vec!["favourite".to_string()], start: i, end });
        }
    }
    None
}

/// A request to remember a style said in its own clause beside other words: "firmer, and
/// remember this", "a bit softer, then save it as soft mode" (the style the change leads to:
/// `after`), "remember this one, then press harder" (the style before it). The request must end
/// its clause or be followed by "and", "then" or "please", so "note that it is too hard" asks
/// for nothing to be remembered; `None` too when nothing else is said.
pub(crate) struct MarkBeside {
    pub name: Vec<String>,
    pub after: bool,
    /// The prompt without the request (clause marks as commas).
    pub rest: String,
}

pub(crate) fn marks_beside_change(toks: &[String]) -> Option<MarkBeside> {
    let m = marks_at(toks)?;
    let w = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    let ends_clause = matches!(w(m.end), "" | CLAUSE | "and" | "then" | "please" | "too" | "also" | "now" | "for");
    let filler = |t: &String| matches!(t.as_str(), CLAUSE | "and" | "then" | "please" | "too" | "also" | "now");
    let before = &toks[..m.start];
    let after_mark = &toks[m.end.min(toks.len())..];
    if !ends_clause || before.iter().chain(after_mark).all(filler) {
        return None;
    }
    let rest: Vec<&str> = before.iter().chain(after_mark).map(|t| if t == CLAUSE { "," } else { t.as_str() }).collect();
    Some(MarkBeside { name: m.name, after: !before.iter().all(filler), rest: rest.join(" ") })
}

/// A remembered style a prompt asks for.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Marked {
    /// "back to the saved one", "the one I bookmarked", "what you remembered".
    Saved,
    /// "the one I liked", "the perfect one": the last style praised or remembered.
    Liked,
    /// A name a turn gave ("soft mode", "my favourite").
    Named(Vec<String>),
}

/// Whether a prompt asks for a remembered style: "back to the saved setting", "the one I asked
/// you to remember", "my favourite", "the one I liked", "the perfect one", or a name an earlier
/// turn gave (`names`) after "back to", "go to", "use", "switch to", or alone.
pub(crate) fn asks_marked(toks: &[String], names: &[Vec<String>]) -> Option<Marked> {
    let w = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    let words: Vec<&str> = toks.iter().map(String::as_str).filter(|t| *t != CLAUSE).collect();
    // A name given earlier, said alone or after a word of going to it.
    for name in names.iter().filter(|n| !n.is_empty()) {
        let n = name.len();
        let at = (0..words.len().saturating_sub(n - 1))
            .find(|&i| words[i..i + n] == name.iter().map(String::as_str).collect::<Vec<_>>()[..]);
        if let Some(i) = at {
            let before: Vec<&str> = words[..i].iter().copied().filter(|t| !NAME_SKIP.contains(t)).collect();
            let rest_empty =
                words[i + n..].iter().all(|t| matches!(*t, "please" | "again" | "now" | "mode" | "setting"));
            let cue = before.iter().any(|t| {
                matches!(
                    *t,
                    "to" | "use" | "switch" | "back" | "return" | "go" | "like" | "as" | "pick" | "load" | "restore"
                )
            });
            // "firmer than soft mode", "soft mode but a bit firmer": a step from it.
            let compared = before.last() == Some(&"than")
                || matches!(words.get(i + n).copied(), Some("but" | "only" | "just" | "except"));
            let alone = before.iter().all(|t| matches!(*t, "please" | "ok" | "okay" | "now"));
            if cue || compared || alone && rest_empty {
                return Some(Marked::Named(name.clone()));
            }
        }
    }
    const THING: &[&str] =
        &["one", "style", "setting", "settings", "level", "version", "pressure", "tension", "fold", "wipe"];
    for i in 0..toks.len() {
        match w(i) {
            // "the saved one", "the one I saved", "what you remembered"
            "saved" | "remembered" | "bookmarked" | "stored" | "marked" | "memorized" | "memorised"
                if THING.contains(&w(i + 1)) || i > 0 && matches!(w(i - 1), "i" | "you" | "we") =>
            {
                return Some(Marked::Saved);
            }
            // "the one I asked you to remember"
            "remember" | "save" | "bookmark" | "store"
                if i > 1 && w(i - 1) == "to" && matches!(w(i - 2), "you" | "me") =>
            {
                return Some(Marked::Saved);
            }
            f if FAVOURITE.contains(&f) && i > 0 && matches!(w(i - 1), "my" | "the" | "our") => {
                return Some(Marked::Named(vec!["favourite".to_string()]));
            }
            // "my go-to"
            "go" if i > 0 && w(i - 1) == "my" && w(i + 1) == "to" && matches!(w(i + 2), "" | CLAUSE) => {
                return Some(Marked::Named(vec!["favourite".to_string()]));
            }
            // "the one I liked", "the setting that we loved" (not "I liked it better before")
            "liked" | "loved" | "enjoyed" | "preferred"
                if i > 1
                    && matches!(w(i - 1), "i" | "we")
                    && (THING.contains(&w(i - 2))
                        || matches!(w(i - 2), "that" | "which") && THING.contains(&w(i.saturating_sub(3)))) =>
            {
                return Some(Marked::Liked);
            }
            "perfect" | "good" | "great" | "ideal" if i > 0 && w(i - 1) == "the" && THING.contains(&w(i + 1)) => {
                return Some(Marked::Liked);
            }
            _ => {}
        }
    }
    None
}

/// The styles the conversation remembered, oldest first: the z each marking turn ran with and the
/// name it gave (empty when none).
pub(crate) fn marked_styles(ctx: &StyleContext) -> Vec<(f64, Vec<String>)> {
    ctx.history
        .iter()
        .filter_map(|t| {
            let marking = t.rule.as_deref() == Some(MARK_RULE);
            if !marking && !may_mark(&t.prompt) {
                return None;
            }
            let toks = tokenize(&t.prompt);
            if marking {
                return Some((t.z, marks(&toks).unwrap_or_default()));
            }
            // "firmer, and remember this": a request to remember beside a change (or, on a
            // style of several axes, beside a change of another axis).
            marks_beside_change(&toks).map(|m| (if m.after { t.z } else { t.z_before }, m.name))
        })
        .collect()
}
