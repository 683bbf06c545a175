//! The built-in reasoner on a latent over several named styles ("wipe firmly but slowly", "a
//! bit faster, same pressure"). Each axis is read with its own words (`Lexicon::for_axis`). A
//! prompt is cut into clauses at punctuation and joining words; a clause goes to the axes whose
//! own words it uses (one naming several is cut around their words); a clause that names
//! no axis goes to every axis if it says so ("medium on both"), else with the clause beside it
//! ("faster, and a bit more"), unless that clause only holds its axes ("a bit more, same speed":
//! then to the axes no clause names); a prompt that names no axis at all ("again") goes to the
//! axes the last turn changed, else to the first axis. An axis no clause names keeps its value, so a prompt changes
//! only what it asks for. (A space of one axis never comes here: `SpaceConversation` asks the
//! one-style reasoner.)

use crate::builtin::{BuiltinReasoner, NOW_SUBJECTS};
use crate::quantity;
use crate::tokens::{tokenize, CLAUSE};
use crate::{Decision, DecisionKind, Ownership, Reasoner, SpaceDecision, StyleSpace};

/// Words that join two clauses of one prompt, each of which may name its own style.
const JOINERS: &[&str] = &["but", "and", "while", "yet", "though", "although", "whereas", "plus", "however", "then"];

/// Words by which a clause that names no axis speaks of every axis ("medium on both").
const ALL_AXES: &[&str] = &["both", "everything"];

/// Words of a comparison's tail after "as" ("as fast as you can", "as light as possible").
const AS_TAIL: &[&str] = &[
    "as",
    "possible",
    "you",
    "can",
    "could",
    "i",
    "we",
    "it",
    "gets",
    "goes",
    "will",
    "be",
    "manage",
    "humanly",
    "reasonably",
    "safely",
];

/// A prompt's clauses, as lists of tokens, and the joining word before each ("but" in "firm but
/// gentle"; `None` after punctuation or at the start).
fn clauses(prompt: &str, adjective: impl Fn(&str) -> bool) -> (Vec<Vec<String>>, Vec<Option<String>>) {
    let mut out: Vec<Vec<String>> = vec![Vec::new()];
    let mut joiners: Vec<Option<String>> = vec![None];
    let mut toks = tokenize(prompt);
    // "wipe slowly close to the table": the height, by its noun.
    crate::rewrites::surface_distance(&mut toks);
    // "take it easy on the speed", "go easy on the pressure": less of what follows; easy on the
    // surface worked on ("go easy on the table") is less pressure on it.
    while let Some(i) = (0..toks.len().saturating_sub(2)).find(|&i| toks[i] == "easy" && toks[i + 1] == "on") {
        let det = matches!(toks.get(i + 2).map(String::as_str), Some("the" | "your" | "my" | "its"));
        toks.splice(i..i + 2 + usize::from(det), ["less".to_string()]);
        if toks.get(i + 1).is_some_and(|t| crate::rewrites::SURFACES.contains(&t.as_str())) {
            toks[i + 1] = "pressure".to_string();
        }
    }
    for t in toks {
        // "between this and the last one", "between medium and max": the "and" of a span joins
        // no clauses.
        let span = t == "and"
            && out.last().is_some_and(|c| c.iter().rposition(|w| w == "between").is_some_and(|b| !c[b..].contains(&t)));
        if span {
            if let Some(last) = out.last_mut() {
                last.push(t);
            }
        } else if t == CLAUSE || JOINERS.contains(&t.as_str()) {
            // ("firm, but gentle": the word after the comma joins them.)
            if out.last().is_some_and(|c| c.is_empty()) {
                if let Some(j) = joiners.last_mut() {
                    *j = (t != CLAUSE).then_some(t).or(j.take());
                }
                continue;
            }
            joiners.push((t != CLAUSE).then_some(t));
            out.push(Vec::new());
        } else if t == "without" {
            // "slow it down without changing the pressure": what "without" leaves alone is a
            // clause of its own, and keeps its negation.
            joiners.push(None);
            out.push(vec![t]);
        } else if let Some(last) = out.last_mut() {
            last.push(t);
        }
    }
    let kept: Vec<bool> = out.iter().map(|c| !c.is_empty()).collect();
    let mut k = kept.iter();
    joiners.retain(|_| *k.next().unwrap_or(&false));
    out.retain(|c| !c.is_empty());
    // "you're crawling and barely touching it", "that's rough and slow": the subject of a
    // description carries over to a clause that goes on without one, so the second is a
    // description too.
    for c in 1..out.len() {
        let subject =
            out[c - 1].first().filter(|w| NOW_SUBJECTS.contains(&w.as_str()) || w.as_str() == "thats").cloned();
        let continues = out[c].first().is_some_and(|w| {
            matches!(w.as_str(), "barely" | "hardly" | "scarcely") || w.ends_with("ing") || adjective(w)
        });
        if let (Some(subject), true) = (subject, continues) {
            out[c].insert(0, subject);
        }
    }
    // "as light and as slow as possible", "as gently and slowly as possible", "as firm and as
    // fast as before": the comparison's end belongs to both.
    for c in (0..out.len().saturating_sub(1)).rev() {
        let open = |x: &[String]| x.first().is_some_and(|w| w == "as");
        if !open(&out[c]) || out[c][1..].iter().any(|w| w == "as") {
            continue;
        }
        if !open(&out[c + 1]) && out[c + 1].len() > 1 && out[c + 1].iter().skip(1).any(|w| w == "as") {
            out[c + 1].insert(0, "as".to_string());
        }
        let end = out[c + 1].iter().skip(1).position(|w| w == "as").map(|k| k + 1);
        if let (true, Some(k)) = (open(&out[c + 1]), end) {
            let tail = out[c + 1][k..].to_vec();
            out[c].extend(tail);
        }
    }
    (out, joiners)
}

/// An axis kept because the latent the prompt wrote out has the wrong number of values.
fn keep_latent(ctx: &crate::StyleContext) -> Decision {
    Decision {
        z: ctx.current(),
        kind: DecisionKind::Unchanged,
        explanation: "kept".into(),
        error: None,
        position: None,
        rule: Some("the latent value given (\"z = 0.3\")".into()),
    }
}

impl BuiltinReasoner {
    pub(crate) fn decide_composite(&self, space: &StyleSpace, prompt: &str) -> SpaceDecision {
        // "firmer, no wait, faster": only what follows the correction is the request.
        if let Some((rest, marker)) = crate::rewrites::corrected(prompt) {
            let mut d = self.decide_composite(space, &rest);
            d.explanation = format!("read what follows \"{marker}\": {}", d.explanation);
            return d;
        }
        // "z = (0.3, -0.2)": the policy's z itself, one value per axis.
        if let Some(z) = crate::phrases::latent_value(&tokenize(prompt)) {
            if z.len() != space.axes.len() {
                return SpaceDecision {
                    axes: space.axes.iter().map(|a| keep_latent(&a.context)).collect(),
                    explanation: format!(
                        "the latent has {} dimensions ({}), the prompt gives {} value{} for z; kept the current style",
                        space.axes.len(),
                        space.axes.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", "),
                        z.len(),
                        if z.len() == 1 { "" } else { "s" }
                    ),
                };
            }
            let axes: Vec<Decision> =
                space.axes.iter().zip(&z).map(|(a, &v)| crate::builtin::latent_decision(&a.context, v)).collect();
            return per_axis(space, axes);
        }
        let mut readers = Vec::with_capacity(space.axes.len());
        for a in &space.axes {
            match self.lexicon.for_axis(&a.name) {
                Ok((lexicon, _)) => readers.push(BuiltinReasoner { lexicon, fallback: self.fallback.clone() }),
                Err(e) => return space.fallback(format!("the words of the style axis {}: {e}", a.name)),
            }
        }
        // "remember this", "save this as quick mode", "back to the saved one", "quick mode": a
        // remembered style is the whole style, on every axis (each axis keeps its own z of it).
        let toks = tokenize(prompt);
        let names: Vec<Vec<String>> =
            space.axes.iter().flat_map(|a| crate::history::marked_styles(&a.context)).map(|(_, n)| n).collect();
        if crate::history::marks(&toks).is_some() || crate::history::asks_marked(&toks, &names).is_some() {
            let decided: Vec<Option<Decision>> =
                readers.iter().zip(&space.axes).map(|(r, a)| r.remembered(&a.context, &toks)).collect();
            if decided.iter().all(Option::is_some) {
                return per_axis(space, decided.into_iter().flatten().collect());
            }
        }
        // "the second one", "like the first try": the n-th style the conversation gave, the
        // values every axis had then (counted over the whole style: one axis's own n-th value
        // may come from another turn).
        if let Some(crate::history::Recall::Nth(n)) = crate::history::asks_recall(&toks) {
            if readers.iter().all(|r| !toks.iter().any(|w| r.lexicon.ownership(w) != Ownership::None)) {
                if let Some(d) = nth_style(space, n) {
                    return d;
                }
            }
        }
        // "faster but not too much": a small step of the axis the limit is about.
        if let Some((rest, limit)) = readers.iter().find_map(|r| r.limited_step(prompt)) {
            let mut d = self.decide_composite(space, &rest);
            d.explanation = format!("read \"{limit}\" as a small step: {}", d.explanation);
            return d;
        }
        let k = readers.len();
        let dims: Vec<Option<quantity::Dimension>> =
            space.axes.iter().map(|a| quantity::axis_dimension(&a.context)).collect();
        // Each clause's text per axis it names (None: a clause that names no axis).
        // A pole word in its plain form, or a degree word, of any axis: what a description says.
        let adjective = |w: &str| {
            readers.iter().any(|r| {
                r.lexicon.degree(w).is_some() || r.lexicon.pole(w).is_some_and(|(_, f)| f == crate::lexicon::Form::Base)
            })
        };
        let (clauses, joiners) = clauses(prompt, adjective);
        let mut named: Vec<Option<Vec<(usize, String)>>> = Vec::with_capacity(clauses.len());
        let mut modifiers: Vec<Vec<String>> = vec![Vec::new(); clauses.len()];
        let mut bare = vec![false; clauses.len()];
        // Per axis, the words of another axis read as its own ("relaxed pace" as "slow pace").
        let mut read_as: Vec<Vec<String>> = vec![Vec::new(); k];
        for clause in &clauses {
            let mut own: Vec<Vec<Ownership>> =
                readers.iter().map(|r| clause.iter().map(|w| r.lexicon.ownership(w)).collect()).collect();
            // "last time", "every time": an occasion, no axis's word.
            for o in own.iter_mut() {
                for (i, x) in o.iter_mut().enumerate() {
                    if crate::tokens::is_occasion(clause, i) {
                        *x = Ownership::None;
                    }
                }
            }
            // An axis's set phrase ("take your time", "step on it") and a typing slip of one of its
            // pole words ("fastr") are its own words too.
            for (a, r) in readers.iter().enumerate() {
                for (start, idiom) in crate::phrases::set_phrases(clause, r.lexicon.idioms()) {
                    for o in own[a].iter_mut().skip(start).take(idiom.words.len()) {
                        *o = Ownership::Strong;
                    }
                }
                for (o, w) in own[a].iter_mut().zip(clause) {
                    if *o == Ownership::None && r.lexicon.typo_pole(w).is_some() {
                        *o = Ownership::Strong;
                    }
                }
            }
            let with = |level: Ownership| -> Vec<usize> { (0..k).filter(|&a| own[a].contains(&level)).collect() };
            let strong = with(Ownership::Strong);
            let cut = strong.len() > 1;
            let every = clause.iter().any(|w| ALL_AXES.contains(&w.as_str()));
            // "at 12 cm/s": the axes whose end labels are written in a quantity's unit.
            let asked: Vec<_> = quantity::quantities(clause).into_iter().map(|q| q.dimension).collect();
            let by_unit: Vec<usize> = (0..k).filter(|&a| dims[a].is_some_and(|d| asked.contains(&d))).collect();
            let owners = match (strong.is_empty(), every) {
                (false, _) => strong,
                (true, _) if !by_unit.is_empty() => by_unit,
                // "both a bit lower": a weak word ("lower") with a word for every axis.
                (true, true) => Vec::new(),
                (true, false) => with(Ownership::Weak),
            };
            if owners.is_empty() {
                named.push(None);
                continue;
            }
            // A clause naming several axes ("wipe at medium speed with firm pressure") is cut
            // around their words: a word another axis owns goes to it, any other word to the
            // axis of the next owned word (modifiers come before what they modify), or of the
            // last one at the end.
            let owner_of = |i: usize| owners.iter().copied().find(|&a| own[a][i] == Ownership::Strong);
            let mut word_axis: Vec<Option<usize>> = (0..clause.len()).map(owner_of).collect();
            // "at a relaxed pace", "a gentle speed": a plain pole word of one axis right before
            // another axis's noun describes that noun, and is read as that axis's pole word of
            // the same side and strength ("slow pace").
            let mut said = clause.clone();
            for i in 0..clause.len().saturating_sub(1) {
                let Some(a) = word_axis[i] else { continue };
                let Some(b) =
                    owners.iter().copied().find(|&b| b != a && readers[b].lexicon.noun(&clause[i + 1]).is_some())
                else {
                    continue;
                };
                let (lex_a, lex_b) = (&readers[a].lexicon, &readers[b].lexicon);
                if lex_b.pole(&clause[i]).is_some() || lex_a.noun(&clause[i + 1]).is_some() {
                    continue;
                }
                if let Some((pole, crate::lexicon::Form::Base)) = lex_a.pole(&clause[i]) {
                    if let Some(w) = lex_b.nearest_pole(pole.polarity, pole.strength) {
                        read_as[b].push(format!("\"{} {}\" as \"{w} {}\"", clause[i], clause[i + 1], clause[i + 1]));
                        said[i] = w.to_string();
                        word_axis[i] = Some(b);
                    }
                }
            }
            let owned = word_axis.clone();
            let owner_of = |i: usize| owned[i];
            let mut next = None;
            for i in (0..clause.len()).rev() {
                match word_axis[i] {
                    Some(a) => next = Some(a),
                    None => word_axis[i] = next,
                }
            }
            // "as fast as you can with light pressure": the comparison's tail belongs to the
            // word it compares, not to the next axis's words.
            for j in 1..clause.len() {
                let Some(a) = (clause[j] == "as").then(|| owner_of(j - 1)).flatten() else { continue };
                for k in j..clause.len() {
                    if !AS_TAIL.contains(&clause[k].as_str()) || owner_of(k).is_some() {
                        break;
                    }
                    word_axis[k] = Some(a);
                }
            }
            let last = (0..clause.len()).rev().find_map(owner_of);
            let pieces = owners
                .iter()
                .map(|&a| {
                    let words: Vec<&str> = said
                        .iter()
                        .zip(&word_axis)
                        .filter(|(_, w)| !cut || w.or(last) == Some(a))
                        .map(|(t, _)| t.as_str())
                        .collect();
                    (a, words.join(" "))
                })
                .collect();
            named.push(Some(pieces));
            // Words that are neither a named axis's noun nor filler ("medium" in "medium
            // pressure"), and whether the clause is nothing but its axes' nouns ("speed").
            let noun = |w: &str| owners.iter().any(|&a| readers[a].lexicon.noun(w).is_some());
            let filler = |w: &str| readers[owners[0]].lexicon.is_stopword(w);
            modifiers[named.len() - 1] = clause.iter().filter(|w| !noun(w) && !filler(w)).cloned().collect();
            // ("hurry" is also a verb of change: it asks for something itself, not bare.)
            let pole = |w: &str| {
                owners.iter().any(|&a| {
                    let l = &readers[a].lexicon;
                    l.pole(w).is_some() || l.verb(w).is_some() || l.change_verb(w).is_some()
                })
            };
            bare[named.len() - 1] = !cut && clause.iter().all(|w| noun(w) && !pole(w) || filler(w));
        }
        // "medium pressure and speed": a clause that is only an axis's noun shares the modifiers
        // of the clause before it.
        for c in 1..named.len() {
            if !bare[c] || modifiers[c - 1].is_empty() || named[c - 1].is_none() {
                continue;
            }
            let before = modifiers[c - 1].join(" ");
            if let Some(pieces) = named[c].as_mut() {
                for (_, text) in pieces.iter_mut() {
                    *text = format!("{before} {text}");
                }
            }
        }
        // A named clause that only holds its axes ("same speed", "keep the pace").
        let holds = |pieces: &[(usize, String)]| {
            pieces.iter().all(|(a, text)| {
                let d = readers[*a].decide(&space.axes[*a].context, text);
                d.kind == DecisionKind::Unchanged && d.rule.as_deref() == Some("keep")
            })
        };
        let holding: Vec<bool> = named.iter().map(|n| n.as_deref().is_some_and(holds)).collect();
        let unnamed_axes: Vec<usize> =
            (0..k).filter(|&a| !named.iter().flatten().flatten().any(|(b, _)| *b == a)).collect();
        let owners_of = |c: usize| -> Vec<usize> { named[c].iter().flatten().map(|(a, _)| *a).collect() };
        // Per axis, its clauses' texts with their place in the prompt.
        let mut parts: Vec<Vec<(usize, String)>> = vec![Vec::new(); k];
        let mut orphans: Vec<(usize, String)> = Vec::new();
        for (c, clause) in clauses.iter().enumerate() {
            if let Some(pieces) = &named[c] {
                for (a, text) in pieces {
                    parts[*a].push((c, text.clone()));
                }
                continue;
            }
            let text = clause.join(" ");
            // "medium on both", "everything a bit faster": every axis; so does the style the
            // conversation began with ("back to the start", "reset").
            let start = crate::history::asks_start(clause);
            let targets = if (start || clause.iter().any(|w| ALL_AXES.contains(&w.as_str()))) && !clause.is_empty() {
                (0..k).collect()
            } else {
                // A clause that names no axis ("a bit more") goes with the clause beside it (the
                // next, else the previous) unless that one only holds its axes ("a bit more, same
                // speed"): then to the axes no clause names.
                let next = (c + 1..clauses.len()).find(|&d| named[d].is_some());
                let prev = (0..c).rev().find(|&d| named[d].is_some());
                // "firmer but not max, and a bit faster": a bound after "but" bounds the step
                // before it (it went with the speed clause after it).
                let bounds_before = joiners.get(c).cloned().flatten().is_some_and(|j| j == "but")
                    && clause.first().is_some_and(|w| {
                        matches!(w.as_str(), "not" | "dont" | "never" | "below" | "under" | "short" | "just" | "only")
                    });
                let (next, prev) = if bounds_before && prev.is_some() { (prev, next) } else { (next, prev) };
                match (next.filter(|&d| !holding[d]), prev.filter(|&d| !holding[d])) {
                    (Some(d), _) | (None, Some(d)) => owners_of(d),
                    (None, None) if !unnamed_axes.is_empty() && (next.is_some() || prev.is_some()) => {
                        unnamed_axes.clone()
                    }
                    (None, None) => match next.or(prev) {
                        Some(d) => owners_of(d),
                        None => {
                            orphans.push((c, text));
                            continue;
                        }
                    },
                }
            };
            for a in targets {
                parts[a].push((c, text.clone()));
            }
        }
        if !orphans.is_empty() {
            // No clause names an axis ("again", "a bit more"): the axes the last change moved,
            // passing over turns that kept the style ("perfect"); an earlier style by its place
            // ("back to the first one, please") is the whole style; with no change yet, the
            // first axis.
            let recall = orphans.iter().any(|(_, t)| crate::history::asks_recall(&tokenize(t)).is_some());
            let turns = space.axes.iter().map(|a| a.context.history.len()).min().unwrap_or(0);
            let moved = |back: usize| -> Vec<usize> {
                (0..k)
                    .filter(|&a| {
                        let h = &space.axes[a].context.history;
                        let t = &h[h.len() - back];
                        t.kind != DecisionKind::Unchanged && t.z != t.z_before
                    })
                    .collect()
            };
            let targets: Vec<usize> = if recall {
                (0..k).collect()
            } else {
                (1..=turns).map(moved).find(|c| !c.is_empty()).unwrap_or_else(|| vec![0])
            };
            for a in targets {
                parts[a].extend(orphans.iter().cloned());
            }
        }
        // An axis's clauses joined again, with "but" or "yet" where the prompt had it between
        // them ("firm but gentle" is read as such on the height axis), else a comma.
        let texts: Vec<String> = parts
            .into_iter()
            .map(|mut p| {
                p.sort_by_key(|(c, _)| *c);
                let mut text = String::new();
                for (n, (c, t)) in p.iter().enumerate() {
                    if n > 0 {
                        let contrast =
                            joiners.get(*c).cloned().flatten().filter(|j| matches!(j.as_str(), "but" | "yet"));
                        text.push_str(&contrast.map_or(", ".to_string(), |j| format!(" {j} ")));
                    }
                    text.push_str(t);
                }
                text
            })
            .collect();
        let axes: Vec<Decision> = (0..k)
            .map(|a| {
                if texts[a].is_empty() {
                    return space.keep(a);
                }
                let mut d = readers[a].decide(&space.axes[a].context, &texts[a]);
                if !read_as[a].is_empty() {
                    d.explanation = format!("read {}: {}", read_as[a].join(", "), d.explanation);
                }
                d
            })
            .collect();
        per_axis(space, axes)
    }
}

/// Every axis at the n-th style the conversation gave (a turn gave one when it changed any
/// axis, or decided a style that was already there; each style counted once), or why there is
/// none, kept. `None` when the axes' histories are not of one length (no joint turns to count).
fn nth_style(space: &StyleSpace, n: usize) -> Option<SpaceDecision> {
    let turns = space.axes.first().map(|a| a.context.history.len())?;
    if space.axes.iter().any(|a| a.context.history.len() != turns) {
        return None;
    }
    let start: Vec<f64> =
        space.axes.iter().map(|a| a.context.history.first().map_or(a.context.current(), |t| t.z_before)).collect();
    let styles = crate::history::styles_given(
        &start,
        (0..turns).map(|t| {
            let z: Vec<f64> = space.axes.iter().map(|a| a.context.history[t].z).collect();
            (z, space.axes.iter().any(|a| a.context.history[t].kind != DecisionKind::Unchanged))
        }),
    );
    let ordinal = crate::history::ordinal(n);
    const RULE: &str = "an earlier style by its place (\"back to the start\", \"the first one\")";
    let axes: Vec<Decision> = match styles.get(n - 1) {
        Some(z) => space
            .axes
            .iter()
            .zip(z)
            .map(|(a, &v)| Decision {
                z: a.context.clamp(v),
                kind: DecisionKind::Absolute,
                explanation: format!("went back to the {ordinal} style a prompt gave (z {:.4})", a.context.shown_z(v)),
                error: None,
                position: None,
                rule: Some(RULE.into()),
            })
            .collect(),
        None => space
            .axes
            .iter()
            .map(|a| Decision {
                z: a.context.current(),
                kind: DecisionKind::Unchanged,
                explanation: format!(
                    "there is no {ordinal} style yet (the conversation has given {} so far); kept the current style",
                    styles.len()
                ),
                error: None,
                position: None,
                rule: Some(RULE.into()),
            })
            .collect(),
    };
    Some(per_axis(space, axes))
}

/// The space's decision of one decision per axis, explained axis by axis.
fn per_axis(space: &StyleSpace, axes: Vec<Decision>) -> SpaceDecision {
    let explanation = space
        .axes
        .iter()
        .zip(&axes)
        .map(|(a, d)| format!("{}: {}", a.name, d.explanation))
        .collect::<Vec<_>>()
        .join("; ");
    SpaceDecision { axes, explanation }
}
