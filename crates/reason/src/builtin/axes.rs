//! The two end labels and other axes: which end of the range is the intense one, the words found
//! in only one label, and whether a prompt speaks only of another axis's words (a latent over
//! several named styles).

use super::read::{counts_repeats, fraction_word, names_of_axis};
use super::BuiltinReasoner;
use crate::context::StyleContext;
use crate::lexicon::Lexicon;
use crate::tokens::{is_occasion, tokenize, CLAUSE};

impl BuiltinReasoner {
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
    pub(super) fn amount_orientation(&self, ctx: &StyleContext) -> Option<bool> {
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
    pub(super) fn amount_alone(&self, toks: &[String], ctx: &StyleContext) -> Option<(f64, String)> {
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
    pub(super) fn orientation(&self, ctx: &StyleContext) -> Option<bool> {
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
    pub(super) fn aligned_reader(&self, ctx: &StyleContext) -> Option<(String, BuiltinReasoner)> {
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
    pub(super) fn speaks_only(&self, other: &Lexicon, prompt: &str) -> bool {
        self.speaks_only_with(other, prompt, |lex, w| lex.ownership(w) == crate::Ownership::Strong)
    }

    /// Whether the prompt speaks of `other`'s axis and names nothing this reader knows at all
    /// (not even a word related to its poles): a request this axis cannot place.
    pub(super) fn speaks_only_of_other(&self, other: &Lexicon, prompt: &str) -> bool {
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
        // ("the same as last time": an occasion, no word of speed's "time" either.)
        let owns_other =
            toks.iter().enumerate().any(|(i, w)| strong(w) && !counts_repeats(w) && !is_occasion(&toks, i))
                || !others_phrases.is_empty()
                || (0..toks.len()).any(|i| self.of_other_at(other, &toks, i));
        if !owns_other {
            return false;
        }
        let owns_own = toks
            .iter()
            .enumerate()
            .any(|(i, w)| own(&self.lexicon, w) && !self.of_other_at(other, &toks, i) && !in_others_phrase(i))
            // (An own set phrase inside one of the other's counts for the other: "ease off the
            // gas" is speed's, not intensity's "ease off".)
            || crate::phrases::set_phrases(&toks, self.lexicon.idioms())
                .iter()
                .any(|(s, p)| !(*s..s + p.words.len()).all(in_others_phrase));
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
    pub(super) fn without_other_axes(&self, prompt: &str, aligned: Option<&str>) -> Option<(String, String, String)> {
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
    pub(super) fn said_of_other(&self, other: &Lexicon, toks: &[String]) -> bool {
        let phrases = crate::phrases::set_phrases(toks, other.idioms());
        (0..toks.len()).any(|i| {
            self.of_other_at(other, toks, i)
                || self.lexicon.knows(&toks[i]) && phrases.iter().any(|(s, p)| (*s..s + p.words.len()).contains(&i))
        })
    }

    /// Words unique to one label, unknown to the lexicon, with the intensity direction of that
    /// label's end.
    pub(super) fn label_words(&self, ctx: &StyleContext, high_at_max: bool) -> Vec<(String, f64)> {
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
