//! Readings that span several words, found before the built-in reasoner reads a prompt word by
//! word: numbers written out ("seventy", "twenty five"), ratings on a scale ("3 out of 10",
//! "8/10", "a 7 on a scale of 1 to 10"), shares bounded from one side ("less than half") and the
//! lexicon's set phrases ("put your back into it", "take up the slack"), whose words one by one
//! would say something else or nothing.

use crate::lexicon::Idiom;
use crate::tokens::CLAUSE;

const UNITS: &[&str] = &[
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
];
const TENS: &[&str] = &["twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"];

/// The number at `i`, written in digits ("7", "7.5") or in words ("seven", "seventy five", "a
/// hundred"), and how many tokens it takes.
pub fn number_at(toks: &[String], i: usize) -> Option<(f64, usize)> {
    let w = toks.get(i)?.as_str();
    if let Ok(v) = w.parse::<f64>() {
        return v.is_finite().then_some((v, 1));
    }
    // "4ish", "sevenish": about that number.
    if let Some(v) = w.strip_suffix("ish").filter(|s| !s.is_empty()) {
        let one = [v.to_string()];
        return number_at(&one, 0).filter(|&(_, len)| len == 1);
    }
    if w == "hundred" {
        return Some((100.0, 1));
    }
    if matches!(w, "a" | "one") && toks.get(i + 1).is_some_and(|n| n == "hundred") {
        return Some((100.0, 2));
    }
    if let Some(u) = UNITS.iter().position(|u| *u == w) {
        return Some((u as f64, 1));
    }
    let t = TENS.iter().position(|t| *t == w)?;
    let tens = 20.0 + 10.0 * t as f64;
    match toks.get(i + 1).and_then(|n| UNITS.iter().position(|u| u == n)) {
        Some(u @ 1..=9) => Some((tens + u as f64, 2)),
        _ => Some((tens, 1)),
    }
}

/// The rule of a rating whose scale the prompt names.
pub const NAMED_SCALE: &str = "rating on a scale";

/// A rating on a scale: the share of the scale it names (0 at the scale's low end), the index
/// of its value (for the axis noun near it) and every token it used.
#[derive(Clone, Debug, PartialEq)]
pub struct Rating {
    pub share: f64,
    pub at: usize,
    pub words: Vec<usize>,
    /// How its scale was found: "rating on a scale" where the prompt names it; otherwise the
    /// scale assumed ("level 3", "setting 7": on one from 0 to 10).
    pub rule: &'static str,
}

/// "3 out of 10", "level 8 of 10", "8/10", "a 7 on a scale of 1 to 10", "2 on a 1-5 scale",
/// "on a scale from 0 to 10, a 4". "50/50" is an even split, the middle.
pub fn rating(toks: &[String]) -> Option<Rating> {
    rating_with(toks, |_| false)
}

/// [`rating`], where `axis_noun` also names the axis a bare level is said of ("speed 8" where
/// the axis is a speed, as "pressure 7" is on any intensity axis).
pub fn rating_with(toks: &[String], axis_noun: impl Fn(&str) -> bool) -> Option<Rating> {
    for (i, w) in toks.iter().enumerate() {
        if let Some((n, m)) = w.split_once('/') {
            let (Ok(n), Ok(m)) = (n.parse::<f64>(), m.parse::<f64>()) else { continue };
            let share = if n == 50.0 && m == 50.0 { 0.5 } else { n / m };
            if m > 0.0 && (0.0..=1.0).contains(&share) {
                return Some(Rating { share, at: i, words: vec![i], rule: NAMED_SCALE });
            }
        }
    }
    // "N out of M", "N of M"
    for i in 0..toks.len() {
        let Some((n, len)) = number_at(toks, i) else { continue };
        let mut j = i + len;
        if toks.get(j).is_some_and(|t| t == "out") {
            j += 1;
        }
        if toks.get(j).is_none_or(|t| t != "of") {
            continue;
        }
        let Some((m, mlen)) = number_at(toks, j + 1) else { continue };
        if m >= 2.0 && (0.0..=m).contains(&n) {
            return Some(Rating { share: n / m, at: i, words: (i..j + 1 + mlen).collect(), rule: NAMED_SCALE });
        }
        // "11 out of 10": past the top of the scale, the most.
        if m >= 2.0 && toks[i + len] == "out" && n > m && n <= 1.5 * m {
            return Some(Rating { share: 1.0, at: i, words: (i..j + 1 + mlen).collect(), rule: NAMED_SCALE });
        }
    }
    match toks.iter().position(|t| t == "scale") {
        Some(s) => on_scale(toks, s),
        None => bare_level(toks, axis_noun).or_else(|| lone_number(toks)),
    }
}

/// "z = 0.3", "z: -0.2", "set z to 0.1", "latent 0.4", "the latent z is -1.5", "z = (0.3, -0.2)":
/// the policy's z written out, one number per dimension (digits only, signed or not).
pub fn latent_value(toks: &[String]) -> Option<Vec<f64>> {
    (0..toks.len()).find_map(|i| {
        let mut j = i + 1;
        match toks[i].as_str() {
            "z" => {}
            "latent" => {
                if toks.get(j).is_some_and(|t| t == "z") {
                    j += 1;
                }
            }
            _ => return None,
        }
        while toks.get(j).is_some_and(|t| matches!(t.as_str(), "to" | "at" | "of" | "is" | "equals" | "value" | CLAUSE))
        {
            j += 1;
        }
        let mut values = Vec::new();
        while let Some(t) = toks.get(j) {
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(v),
                _ if t == CLAUSE || t == "and" => {}
                _ => break,
            }
            j += 1;
        }
        (!values.is_empty()).then_some(values)
    })
}

/// Words that may stand around a number that is all a prompt says ("set it to 7", "try 0.6").
const AROUND_A_NUMBER: &[&str] = &[
    "set", "it", "to", "go", "make", "try", "at", "please", "use", "put", "now", "lets", "let", "us", "the", "around",
    "about", "maybe", "ok", "okay", "then", "so", "just", "do", "can", "you", "could", "turn", "dial", "knob",
    "slider", "and", "a", "an", "how", "what", "say", "instead", "hmm", "um", "uh", "well", "give", "me", "would",
    "be", "good", "fine", "perhaps", "i", "think", "for", "with", "is", "like", "roughly", "near", "close", "or",
];

/// The number that is all a prompt says, besides words of setting it ("7", "set it to 7",
/// "0.6", "make it 60"): its index, value and length in tokens.
pub fn only_number(toks: &[String]) -> Option<(usize, f64, usize)> {
    let mut found = None;
    let mut i = 0;
    while i < toks.len() {
        if AROUND_A_NUMBER.contains(&toks[i].as_str())
            || toks[i] == CLAUSE
            || matches!(toks[i].as_str(), "somewhere" | "approximately")
        {
            i += 1;
            continue;
        }
        let (v, len) = number_at(toks, i)?;
        if found.is_some() {
            return None;
        }
        found = Some((i, v, len));
        i += len;
    }
    found
}

/// A number that is all a prompt says, read on the scale its size suggests: a decimal from 0 to
/// 1 as a share ("0.6"), a whole number up to 10 out of 10 ("7", as on a dial), a whole number
/// up to 100 in percent ("60").
fn lone_number(toks: &[String]) -> Option<Rating> {
    let (i, v, len) = only_number(toks)?;
    let decimal = toks[i].contains('.');
    let (share, rule) = if decimal {
        ((0.0..=1.0).contains(&v).then_some(v)?, "a number alone, from 0 to 1: a share of the range")
    } else if v.fract() == 0.0 && (0.0..=10.0).contains(&v) {
        (v / 10.0, "a whole number alone, read on 0 to 10")
    } else if v.fract() == 0.0 && (0.0..=100.0).contains(&v) {
        (v / 100.0, "a whole number alone, read in percent")
    } else {
        return None;
    };
    Some(Rating { share, at: i, words: (i..i + len).collect(), rule })
}

/// "level 3", "pressure setting 7", "go to level 9", "pressure 7", "style 0.3": a whole number from 0 to 10
/// after "level", "setting" or an intensity noun, with no scale named, read on a scale from 0 to 10 (the scale people assume
/// most; "level 3 of 5" names its own).
fn bare_level(toks: &[String], axis_noun: impl Fn(&str) -> bool) -> Option<Rating> {
    // "pressure 7", "tension 3": the axis's own noun before the number, as "level" is;
    // "position" is where a decision says it put the style ("70 % along the axis").
    let named = |t: &str| {
        matches!(
            t,
            "level"
                | "setting"
                | "pressure"
                | "force"
                | "tension"
                | "tightness"
                | "intensity"
                | "strength"
                | "position"
                | "style"
                | "firmness"
        ) || axis_noun(t)
    };
    // "set the intensity to 7", "pressure at 0.8", "level = 4" (a colon is read away already).
    let value_at = |k: usize| {
        let mut j = k + 1;
        // ("speed like a 7", "pressure around 6".)
        while toks
            .get(j)
            .is_some_and(|t| matches!(t.as_str(), "to" | "at" | "of" | "=" | "is" | "like" | "a" | "around"))
            && j < k + 3
        {
            j += 1;
        }
        number_at(toks, j).map(|(v, len)| (j, v, len))
    };
    let (i, (at, v, len)) =
        toks.iter().enumerate().find_map(|(k, t)| named(t).then(|| value_at(k)).flatten().map(|x| (k, x)))?;
    // "force 5 N": a quantity in a unit, not a level.
    if crate::quantity::quantities(toks).iter().any(|q| q.at == at) {
        return None;
    }
    // "set pressure to two thirds", "tension at three quarters": a share of the range, read as
    // one (was "two" on a dial, averaged with the share).
    if toks.get(at + len).is_some_and(|t| matches!(t.as_str(), "third" | "thirds" | "quarter" | "quarters" | "half")) {
        return None;
    }
    // A decimal from 0 to 1 is a share of the range ("intensity 0.8"); a whole number, out of 10;
    // a larger whole number up to 100, in percent ("intensity 70").
    let (share, rule) = if toks[at].contains('.') {
        ((0.0..=1.0).contains(&v).then_some(v)?, "a level with no scale, from 0 to 1: a share of the range")
    } else if v.fract() == 0.0 && (0.0..=10.0).contains(&v) {
        (v / 10.0, "a level with no scale, read on 0 to 10")
    } else {
        // ("level 11", "setting 12": past a dial's end, no level.)
        let dial = matches!(toks[i].as_str(), "level" | "setting");
        let percent = !dial && v.fract() == 0.0 && (10.0..=100.0).contains(&v);
        (percent.then_some(v / 100.0)?, "a level with no scale, read in percent")
    };
    Some(Rating { share, at, words: (i..at + len).collect(), rule })
}

/// The two ends of a scale named by the word "scale" at `s` — just after "scale of/from" or just
/// before "scale" — and the tokens that named it.
fn scale_ends(toks: &[String], s: usize) -> Option<(f64, f64, Vec<usize>)> {
    let ends_after = || {
        let mut k = s + 1;
        if !matches!(toks.get(k).map(String::as_str), Some("of" | "from")) {
            return None;
        }
        k += 1;
        let (a, la) = number_at(toks, k)?;
        let mut e = k + la;
        if matches!(toks.get(e).map(String::as_str), Some("to" | "through" | "and")) {
            e += 1;
        }
        match number_at(toks, e) {
            Some((b, lb)) => Some((a, b, (s..e + lb).collect::<Vec<_>>())),
            // "on a scale of 10": only its top is named, read as "out of 10".
            None if toks[s + 1] == "of" && a > 1.0 => Some((0.0, a, (s..e).collect::<Vec<_>>())),
            None => None,
        }
    };
    let ends_before = || {
        // "a 1 to 10 scale", "a 1-10 scale" (the hyphen splits the words)
        let mut e = s.checked_sub(1)?;
        let (b, _) = number_at(toks, e)?;
        if matches!(toks.get(e.checked_sub(1)?).map(String::as_str), Some("to" | "through")) {
            e -= 1;
        }
        let k = e.checked_sub(1)?;
        let (a, _) = number_at(toks, k)?;
        Some((a, b, (k..=s).collect::<Vec<_>>()))
    };
    ends_after().or_else(ends_before).filter(|(a, b, _)| b > a)
}

/// A rating whose scale is named by the word "scale" at `s`: its two ends (see `scale_ends`),
/// the value anywhere else in the prompt.
fn on_scale(toks: &[String], s: usize) -> Option<Rating> {
    let (a, b, mut words) = scale_ends(toks, s)?;
    let value = (0..toks.len())
        .filter(|k| !words.contains(k) && toks[*k] != CLAUSE)
        .find_map(|k| number_at(toks, k).filter(|(v, _)| (a..=b).contains(v)).map(|(v, len)| (k, v, len)))?;
    let (at, v, len) = value;
    words.extend(at..at + len);
    Some(Rating { share: (v - a) / (b - a), at, words, rule: NAMED_SCALE })
}

/// The ends of the scale a prompt names for its rating: "on a scale of 1 to 5" (1, 5), "a 1-10
/// scale" (1, 10), "3 out of 5" and "3/5" (0, 5) — so that a later prompt that is a number alone
/// ("now 4") can be read on the same scale.
pub fn named_scale(toks: &[String]) -> Option<(f64, f64)> {
    if let Some(ends) = toks.iter().position(|t| t == "scale").and_then(|s| scale_ends(toks, s)) {
        return Some((ends.0, ends.1));
    }
    let r = rating(toks).filter(|r| r.rule == NAMED_SCALE)?;
    // "N out of M", "N of M": the number after "of"; "N/M": after the slash.
    let m = match r.words.iter().find(|&&k| toks[k] == "of") {
        Some(&k) => number_at(toks, k + 1)?.0,
        None => toks[r.at].split_once('/')?.1.parse::<f64>().ok()?,
    };
    (m > 0.0).then_some((0.0, m))
}

/// A share bounded from one side: "less than half", "more than 30%", "under a third", "over
/// 70%". For the share at `i` (a percentage or a fraction word starting at `start`), −1 for
/// below, +1 for above, with the words that said so.
pub fn bound_before(toks: &[String], start: usize) -> Option<(f64, Vec<usize>)> {
    let w = |k: usize| toks.get(k).map(String::as_str);
    let prev = start.checked_sub(1)?;
    match w(prev) {
        Some("under" | "below") => Some((-1.0, vec![prev])),
        Some("over" | "above") => Some((1.0, vec![prev])),
        Some("than") => {
            let k = prev.checked_sub(1)?;
            match w(k) {
                Some("less" | "lower" | "fewer") => Some((-1.0, vec![k, prev])),
                Some("more" | "higher" | "greater") => Some((1.0, vec![k, prev])),
                _ => None,
            }
        }
        _ => None,
    }
}

/// Where the lexicon's set phrases occur: each one's first token and the phrase. Phrases never
/// overlap; the longest wins at a position.
pub fn set_phrases<'a>(toks: &[String], phrases: &'a [Idiom]) -> Vec<(usize, &'a Idiom)> {
    let mut found = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let n = toks.len() - i;
        // (The first letters first: most phrases differ there, and a whole comparison per phrase
        // and word was a tenth of a decision's time.)
        let initial = toks[i].as_bytes().first();
        let best = phrases
            .iter()
            .filter(|p| {
                n >= p.words.len()
                    && p.words.first().is_some_and(|w| w.as_bytes().first() == initial)
                    && toks[i..i + p.words.len()] == p.words[..]
            })
            .max_by_key(|p| p.words.len());
        match best {
            Some(p) => {
                found.push((i, p));
                i += p.words.len();
            }
            None => i += 1,
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tokens::tokenize;

    #[test]
    fn numbers_in_digits_and_words() {
        let t = tokenize("seventy five, twenty, a hundred, 7.5, nineteen");
        assert_eq!(number_at(&t, 0), Some((75.0, 2)));
        assert_eq!(number_at(&t, 3), Some((20.0, 1)));
        assert_eq!(number_at(&t, 5), Some((100.0, 2)));
        assert_eq!(number_at(&t, 8), Some((7.5, 1)));
        assert_eq!(number_at(&t, 10), Some((19.0, 1)));
        assert_eq!(number_at(&tokenize("firm"), 0), None);
    }

    #[test]
    fn the_scale_a_prompt_names() {
        let ends = |p: &str| named_scale(&tokenize(p));
        assert_eq!(ends("a 2 on a scale from 1 to 5"), Some((1.0, 5.0)));
        assert_eq!(ends("3 on a 1-7 scale"), Some((1.0, 7.0)));
        assert_eq!(ends("three out of twenty five"), Some((0.0, 25.0)));
        assert_eq!(ends("8/20"), Some((0.0, 20.0)));
        assert_eq!(ends("level 3"), None);
        assert_eq!(ends("7"), None);
    }

    #[test]
    fn ratings_on_a_scale() {
        let share = |p: &str| rating(&tokenize(p)).map(|r| r.share);
        assert_eq!(share("pressure at 3 out of 10"), Some(0.3));
        assert_eq!(share("level eight of ten"), Some(0.8));
        assert_eq!(share("8/10 please"), Some(0.8));
        assert_eq!(share("50/50"), Some(0.5));
        assert_eq!(share("a 7 on a scale of 1 to 10"), Some(6.0 / 9.0));
        assert_eq!(share("on a scale from 0 to 5, a 4"), Some(0.8));
        assert_eq!(share("2 on a 1-5 scale"), Some(0.25));
        // Just past the top ("11 out of 10"): the most.
        assert_eq!(share("12 out of 10"), Some(1.0));
        // Not ratings: a value far past the scale's end, a bare number, an empty scale.
        assert_eq!(share("25 out of 10"), None);
        assert_eq!(share("wipe 3 times"), None);
        assert_eq!(share("on a scale of 5 to 5, 5"), None);
        // A level with no scale: on 0 to 10; its own scale wins.
        assert_eq!(share("level 3"), Some(0.3));
        assert_eq!(share("pressure setting seven"), Some(0.7));
        let r = rating(&tokenize("go to level 9")).expect("a level");
        assert!(r.rule != NAMED_SCALE && r.words == vec![2, 3]);
        assert_eq!(share("level 3 of 5"), Some(0.6));
        assert_eq!(share("level 11"), None);
        assert_eq!(share("intensity 70"), Some(0.7));
        assert_eq!(share("level 2.5"), None);
        assert_eq!(share("level it out"), None);
    }

    #[test]
    fn bounds_and_set_phrases() {
        let t = tokenize("less than half, over 70%");
        assert_eq!(bound_before(&t, 2), Some((-1.0, vec![0, 1])));
        assert_eq!(bound_before(&t, 5), Some((1.0, vec![4])));
        assert_eq!(bound_before(&t, 0), None);
        let idiom = |w: &str| Idiom { words: w.split(' ').map(str::to_string).collect(), direction: 1.0, level: false };
        let phrases = vec![idiom("take up the slack"), idiom("elbow grease"), idiom("elbow grease please")];
        let t = tokenize("take up the slack, and some elbow grease");
        let at: Vec<(usize, usize)> = set_phrases(&t, &phrases).iter().map(|(i, p)| (*i, p.words.len())).collect();
        assert_eq!(at, vec![(0, 4), (7, 2)]);
        let t = tokenize("elbow grease please");
        assert_eq!(set_phrases(&t, &phrases).iter().map(|(_, p)| p.words.len()).collect::<Vec<_>>(), vec![3]);
        assert!(set_phrases(&tokenize("take it up"), &phrases).is_empty());
    }
}
