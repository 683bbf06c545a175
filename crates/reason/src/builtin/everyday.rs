//! Everyday turns of phrase rewritten, token by token, into words the reader takes as meant
//! (politeness, "not as much", doubted complaints, hedges), before the reader reads them.

use super::BuiltinReasoner;
use crate::history::{asks_recall, asks_undo};
use crate::lexicon::Form;
use crate::rewrites::surface_distance;
use crate::tokens::{clause_start, CLAUSE};

impl BuiltinReasoner {
    /// Everyday turns of phrase rewritten into words the reader takes as meant, before it reads
    /// them: politeness with "too much" in it, "not as much", "any firmer and …", a doubted complaint, an amount
    /// after a verb of change, "little" before a comparative, the work said to be done, "as loose
    /// as the loosest", "halfway between X and Y" and "nothing" before a level.
    pub(super) fn everyday_rewrites(&self, toks: &mut Vec<String>) {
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
        // "almost not touching", "nearly not pressing": barely (was "not touching", a complaint
        // that asked for more).
        let mut i = 0;
        while i + 1 < toks.len() {
            if matches!(toks[i].as_str(), "almost" | "nearly") && toks[i + 1] == "not" {
                toks.splice(i..i + 2, ["barely".to_string()]);
            }
            i += 1;
        }
        // "crank it", "crank that": up, as "crank it up" (was unread).
        if let Some(i) = (0..toks.len().saturating_sub(1)).find(|&i| {
            matches!(toks[i].as_str(), "crank" | "cranks")
                && matches!(toks[i + 1].as_str(), "it" | "that" | "this")
                && toks.get(i + 2).is_none_or(|t| t == CLAUSE)
        }) {
            toks.insert(i + 2, "up".to_string());
        }
        // "crank the tension", "crank the pressure a bit": up, as "crank up the tension".
        if let Some(i) = (0..toks.len().saturating_sub(1)).find(|&i| {
            let k = if matches!(toks[i + 1].as_str(), "the" | "that" | "this" | "your") { i + 2 } else { i + 1 };
            matches!(toks[i].as_str(), "crank" | "cranks")
                && toks.get(k).is_some_and(|t| self.lexicon.noun(t).is_some())
                && !toks[k..].iter().take_while(|t| t.as_str() != CLAUSE).any(|t| matches!(t.as_str(), "up" | "down"))
        }) {
            toks.insert(i + 1, "up".to_string());
        }
        // "from 7 to 5", "go from a 7 to a 5", "from 70% to 50%": the level it goes to (the
        // two were averaged, or unread).
        let mut k = 0;
        while k + 2 < toks.len() {
            if toks[k] == "from" {
                if let Some(n) = number_words(toks, k + 1).filter(|&n| toks.get(k + 1 + n).is_some_and(|t| t == "to")) {
                    // (Not a scale: "a 3 on a scale from 1 to 10", "from 0 to 5, a 4".)
                    let scale = toks.iter().any(|t| matches!(t.as_str(), "scale" | "range" | "out"));
                    if let Some(m) = number_words(toks, k + 2 + n).filter(|_| !scale) {
                        let after = k + 2 + n + m;
                        if !(after..toks.len()).any(|j| number_words(toks, j).is_some()) {
                            toks.drain(k..k + 1 + n);
                        }
                    }
                }
            }
            k += 1;
        }
        // "up by 2", "down one", "up 3 points": that many points of a dial of ten ("up 20%";
        // "up" alone was a height, "by 2" unread), or percent past ten.
        let mut k = 0;
        while k + 1 < toks.len() {
            let by = usize::from(toks[k + 1] == "by");
            if matches!(toks[k].as_str(), "up" | "down") {
                if let Some((v, 1)) = crate::phrases::number_at(toks, k + 1 + by) {
                    let at = k + 1 + by;
                    let points = toks.get(at + 1).is_some_and(|t| matches!(t.as_str(), "points" | "point"));
                    let end = at + 1 + usize::from(points);
                    let alone = toks.get(end).is_none_or(|t| t == CLAUSE || t == "please");
                    if alone && v.fract() == 0.0 && (1.0..=100.0).contains(&v) && !toks[at].contains('.') {
                        let share = if v <= 10.0 { 10.0 * v } else { v };
                        toks.splice(k + 1..end, [format!("{share}%")]);
                    }
                }
            }
            k += 1;
        }
        // "as much pressure as possible", "as little tension as you can": the end of the noun, as
        // "maximum pressure possible" (the first was unread, the second a plain "little").
        let mut k = 0;
        while k + 4 < toks.len() {
            let amount = match toks[k + 1].as_str() {
                "much" | "many" => Some("maximum"),
                "little" | "few" => Some("minimum"),
                _ => None,
            };
            if let Some(end) = amount.filter(|_| {
                toks[k] == "as" && self.lexicon.noun(&toks[k + 2]).is_some() && {
                    let mut probe = vec!["as".to_string(), "x".to_string()];
                    probe.extend(toks[k + 3..].iter().cloned());
                    Self::as_possible(&probe, 1)
                }
            }) {
                toks.splice(k..k + 2, [end.to_string()]);
                toks.remove(k + 2);
            }
            k += 1;
        }
        // "I hate how loose it is", "I dislike it this tight": "don't like" (the level itself was
        // read as asked for).
        let mut k = 0;
        while k < toks.len() {
            if matches!(toks[k].as_str(), "hate" | "hated" | "dislike" | "disliked" | "detest") {
                toks.splice(k..=k, ["dont".to_string(), "like".to_string()]);
            }
            k += 1;
        }
        // "decrease the pressure by a small amount", "increase it by a large margin": a small or a
        // large step ("small" and "large" were read as levels, averaged in); "by a moderate
        // amount" a plain one.
        let mut k = 0;
        while k + 3 < toks.len() {
            if toks[k] == "by" && toks[k + 1] == "a" && matches!(toks[k + 3].as_str(), "amount" | "margin" | "degree") {
                let with: Option<&[&str]> = match toks[k + 2].as_str() {
                    "small" | "little" | "slight" | "tiny" | "minor" | "modest" => Some(&["a", "little"]),
                    "large" | "big" | "great" | "significant" | "substantial" | "considerable" | "huge" | "wide" => {
                        Some(&["a", "lot"])
                    }
                    "moderate" | "fair" | "reasonable" | "medium" | "normal" => Some(&[]),
                    _ => None,
                };
                if let Some(with) = with {
                    toks.splice(k..k + 4, with.iter().map(|w| w.to_string()));
                }
            }
            k += 1;
        }
        // "apply pressure at 40 percent": the level said ("apply pressure", a set phrase of a step
        // toward more, was averaged with it).
        let mut k = 0;
        while k + 2 < toks.len() {
            let level_after = || {
                toks[k + 2..]
                    .iter()
                    .take_while(|t| t.as_str() != CLAUSE)
                    .enumerate()
                    .any(|(j, t)| t.ends_with('%') || crate::phrases::number_at(&toks[k + 2..], j).is_some())
            };
            if matches!(toks[k].as_str(), "apply" | "use") && self.lexicon.noun(&toks[k + 1]).is_some() && level_after()
            {
                toks.remove(k);
            }
            k += 1;
        }
        // "enough with the pressure", "enough of the tension already": less of it (was kept).
        let mut i = 0;
        while i + 2 < toks.len() {
            if toks[i] == "enough"
                && matches!(toks[i + 1].as_str(), "with" | "of")
                && (i == 0 || toks[i - 1] == CLAUSE || matches!(toks[i - 1].as_str(), "ok" | "okay" | "ah" | "oh"))
            {
                let k = if matches!(toks[i + 2].as_str(), "the" | "all" | "that" | "this") { i + 3 } else { i + 2 };
                if toks.get(k).is_some_and(|t| self.lexicon.noun(t).is_some()) {
                    toks.splice(i..k, ["less".to_string()]);
                }
            }
            i += 1;
        }
        // "halfway back", "go back halfway", "part of the way back": back a bit, half of the way.
        let mut i = 0;
        while i + 1 < toks.len() {
            let part = match toks[i..].iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
                ["halfway" | "partway" | "midway", "back", ..] => 2,
                // ("go back halfway", "back partway")
                ["back", "halfway" | "partway", ..] => 2,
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
        // "lil looser", "little firmer", "little bit harder": "a little", the size of the step (was
        // the level "little").
        for i in 0..toks.len().saturating_sub(1) {
            let bit = usize::from(toks[i + 1] == "bit");
            if toks[i] == "little"
                && (i == 0 || !matches!(toks[i - 1].as_str(), "a" | "very" | "too"))
                && toks.get(i + 1 + bit).is_some_and(|t| self.comparative_word(t))
            {
                toks.insert(i, "a".into());
                break;
            }
        }
        // "why not softer", "why not try softer", "why don't you go softer": a suggestion of what
        // follows (was a refusal of it, kept).
        if toks.len() > 2 && matches!(toks[0].as_str(), "why" | "y") && matches!(toks[1].as_str(), "not" | "dont") {
            let k =
                if toks[1] == "dont" && matches!(toks.get(2).map(String::as_str), Some("you" | "we")) { 3 } else { 2 };
            if toks[k..]
                .iter()
                .take_while(|t| t.as_str() != CLAUSE)
                .any(|t| self.comparative_word(t) || self.pole_word(t).is_some())
            {
                toks.drain(..k);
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
        // "more of the same": the last step again (was a normal step of "more", whatever the last
        // step was).
        while let Some(i) = (0..toks.len().saturating_sub(3))
            .find(|&i| toks[i] == "more" && toks[i + 1] == "of" && toks[i + 2] == "the" && toks[i + 3] == "same")
        {
            toks.splice(i..i + 4, ["again".to_string()]);
        }
        // "more like a 7", "more like 70%", "more like medium", "more like the first one":
        // rather that level or style, a correction of what was said or done (was "more" and the
        // level averaged, or a step from the style named); "more like dusting", "more like
        // gentle" stay a step toward the style of the word after "like".
        let mut i = 0;
        while i + 2 < toks.len() {
            if toks[i] == "more" && toks[i + 1] == "like" {
                let j = if matches!(toks[i + 2].as_str(), "a" | "an" | "the") { i + 3 } else { i + 2 };
                let level = toks.get(j).is_some_and(|t| {
                    crate::phrases::number_at(toks, j).is_some()
                        || t.strip_suffix('%').is_some_and(|n| n.parse::<f64>().is_ok())
                        || self.lexicon.is_midpoint(t)
                        || self.lexicon.is_extreme(t)
                        || matches!(t.as_str(), "first" | "second" | "third" | "last" | "previous" | "original")
                });
                if level {
                    toks.remove(i);
                    continue;
                }
            }
            i += 1;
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
    pub(super) fn hedges(&self, toks: &mut Vec<String>) {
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
}

/// The tokens of a number said as a level at `k` ("7", "a 7", "seventy", "70%", "70 percent"):
/// how many, or `None`.
fn number_words(toks: &[String], k: usize) -> Option<usize> {
    let article = usize::from(toks.get(k).is_some_and(|t| t == "a" || t == "an"));
    let at = k + article;
    let w = toks.get(at)?;
    let len = match w.strip_suffix('%') {
        Some(v) => v.parse::<f64>().ok().filter(|v| v.is_finite()).map(|_| 1)?,
        None => crate::phrases::number_at(toks, at)?.1,
    };
    let percent = usize::from(toks.get(at + len).is_some_and(|t| t == "percent"));
    Some(article + len + percent)
}
