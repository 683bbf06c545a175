//! The built-in reasoner's word lists (`lexicon.toml`, shipped in the crate and documented
//! there) and the light stemming that finds "firmly", "firmer" and "firmest" under `firm`.

use std::collections::{BTreeMap, BTreeSet};

use serde::Deserialize;

use crate::ReasonError;

/// The lexicon shipped with the crate.
pub const BUILTIN_LEXICON: &str = include_str!("../lexicon.toml");

#[derive(Clone, Debug, Deserialize)]
struct Raw {
    high: BTreeMap<String, f64>,
    low: BTreeMap<String, f64>,
    high_verbs: BTreeMap<String, f64>,
    low_verbs: BTreeMap<String, f64>,
    nouns: RawNouns,
    magnitude: RawMagnitude,
    degree: BTreeMap<String, f64>,
    step: RawStep,
    relative: RawRelative,
    stopwords: RawStop,
}

#[derive(Clone, Debug, Deserialize)]
struct RawNouns {
    direct: Vec<String>,
    inverse: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct RawMagnitude {
    more: Vec<String>,
    less: Vec<String>,
    absolute: Vec<String>,
    spatial: Vec<String>,
    extreme_more: Vec<String>,
    extreme_less: Vec<String>,
    midpoint: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct RawStep {
    small: f64,
    normal: f64,
    large: f64,
    small_words: Vec<String>,
    large_words: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct RawRelative {
    anchors: Vec<String>,
    unchanged: Vec<String>,
    negations: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct RawStop {
    words: Vec<String>,
}

/// Grammatical form of a matched pole word.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    Base,
    Comparative,
    Superlative,
}

/// A pole word: direction (+1 toward high intensity, −1 toward low) and strength in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pole {
    pub polarity: f64,
    pub strength: f64,
}

/// The parsed lexicon.
#[derive(Clone, Debug)]
pub struct Lexicon {
    poles: BTreeMap<String, Pole>,
    verbs: BTreeMap<String, Pole>,
    direct_nouns: BTreeSet<String>,
    inverse_nouns: BTreeSet<String>,
    more: BTreeSet<String>,
    less: BTreeSet<String>,
    absolute: BTreeSet<String>,
    spatial: BTreeSet<String>,
    extreme_more: BTreeSet<String>,
    extreme_less: BTreeSet<String>,
    midpoint: BTreeSet<String>,
    degree: BTreeMap<String, f64>,
    pub step_small: f64,
    pub step_normal: f64,
    pub step_large: f64,
    small_words: BTreeSet<String>,
    large_words: BTreeSet<String>,
    anchors: BTreeSet<String>,
    unchanged: BTreeSet<String>,
    negations: BTreeSet<String>,
    stopwords: BTreeSet<String>,
}

fn set(words: Vec<String>) -> BTreeSet<String> {
    words.into_iter().map(|w| w.to_lowercase()).collect()
}

fn poles(map: BTreeMap<String, f64>, polarity: f64, into: &mut BTreeMap<String, Pole>) -> Result<(), ReasonError> {
    for (word, strength) in map {
        if !strength.is_finite() || !(0.0..=1.0).contains(&strength) {
            return Err(ReasonError::Lexicon(format!("strength of `{word}` must be in [0, 1], got {strength}")));
        }
        into.insert(word.to_lowercase(), Pole { polarity, strength });
    }
    Ok(())
}

impl Lexicon {
    /// The lexicon shipped with the crate.
    pub fn builtin() -> Self {
        // The shipped file is checked by a unit test, so this cannot fail at run time.
        Self::parse(BUILTIN_LEXICON).unwrap_or_else(|e| panic!("the shipped lexicon is invalid: {e}"))
    }

    /// Parses a lexicon in the format of `lexicon.toml`.
    pub fn parse(text: &str) -> Result<Self, ReasonError> {
        let raw: Raw = toml::from_str(text).map_err(|e| ReasonError::Lexicon(e.to_string()))?;
        let mut pole_map = BTreeMap::new();
        poles(raw.high, 1.0, &mut pole_map)?;
        poles(raw.low, -1.0, &mut pole_map)?;
        let mut verb_map = BTreeMap::new();
        poles(raw.high_verbs, 1.0, &mut verb_map)?;
        poles(raw.low_verbs, -1.0, &mut verb_map)?;
        for (w, f) in &raw.degree {
            if !f.is_finite() || *f <= 0.0 {
                return Err(ReasonError::Lexicon(format!("degree factor of `{w}` must be positive, got {f}")));
            }
        }
        let s = &raw.step;
        for v in [s.small, s.normal, s.large] {
            if !v.is_finite() || !(0.0..=1.0).contains(&v) {
                return Err(ReasonError::Lexicon(format!("step sizes must be fractions in [0, 1], got {v}")));
            }
        }
        Ok(Self {
            poles: pole_map,
            verbs: verb_map,
            direct_nouns: set(raw.nouns.direct),
            inverse_nouns: set(raw.nouns.inverse),
            more: set(raw.magnitude.more),
            less: set(raw.magnitude.less),
            absolute: set(raw.magnitude.absolute),
            spatial: set(raw.magnitude.spatial),
            extreme_more: set(raw.magnitude.extreme_more),
            extreme_less: set(raw.magnitude.extreme_less),
            midpoint: set(raw.magnitude.midpoint),
            degree: raw.degree.into_iter().map(|(k, v)| (k.to_lowercase(), v)).collect(),
            step_small: s.small,
            step_normal: s.normal,
            step_large: s.large,
            small_words: set(raw.step.small_words),
            large_words: set(raw.step.large_words),
            anchors: set(raw.relative.anchors),
            unchanged: set(raw.relative.unchanged),
            negations: set(raw.relative.negations),
            stopwords: set(raw.stopwords.words),
        })
    }

    /// A pole word under any of its forms.
    pub fn pole(&self, word: &str) -> Option<(Pole, Form)> {
        lookup(&self.poles, word)
    }

    /// Whether the word itself (not a stem of it) is a pole word.
    pub fn is_exact_pole(&self, word: &str) -> bool {
        self.poles.contains_key(word)
    }

    /// An intensity verb under any of its forms.
    pub fn verb(&self, word: &str) -> Option<Pole> {
        lookup(&self.verbs, word).map(|(p, _)| p)
    }

    /// +1 for a noun that grows with intensity, −1 for one that shrinks with it.
    pub fn noun(&self, word: &str) -> Option<f64> {
        let singular = word.strip_suffix('s').unwrap_or(word);
        if self.direct_nouns.contains(word) || self.direct_nouns.contains(singular) {
            Some(1.0)
        } else if self.inverse_nouns.contains(word) || self.inverse_nouns.contains(singular) {
            Some(-1.0)
        } else {
            None
        }
    }

    /// +1 for "more"-like, −1 for "less"-like magnitude words.
    pub fn magnitude(&self, word: &str) -> Option<f64> {
        if self.extreme_more.contains(word) || self.more.contains(word) {
            Some(1.0)
        } else if self.extreme_less.contains(word) || self.less.contains(word) {
            Some(-1.0)
        } else {
            None
        }
    }

    pub fn is_extreme(&self, word: &str) -> bool {
        self.extreme_more.contains(word) || self.extreme_less.contains(word)
    }
    pub fn is_absolute_magnitude(&self, word: &str) -> bool {
        self.absolute.contains(word)
    }
    pub fn is_spatial(&self, word: &str) -> bool {
        self.spatial.contains(word)
    }
    pub fn is_midpoint(&self, word: &str) -> bool {
        self.midpoint.contains(word)
    }
    pub fn degree(&self, word: &str) -> Option<f64> {
        self.degree.get(word).copied()
    }
    pub fn is_small_step(&self, word: &str) -> bool {
        self.small_words.contains(word)
    }
    pub fn is_large_step(&self, word: &str) -> bool {
        self.large_words.contains(word)
    }
    pub fn is_anchor(&self, word: &str) -> bool {
        self.anchors.contains(word)
    }
    pub fn is_unchanged(&self, word: &str) -> bool {
        self.unchanged.contains(word)
    }
    pub fn is_negation(&self, word: &str) -> bool {
        self.negations.contains(word)
    }
    pub fn is_stopword(&self, word: &str) -> bool {
        self.stopwords.contains(word)
    }

    /// Whether the word plays any role in the lexicon (used when deriving words from labels).
    pub fn knows(&self, word: &str) -> bool {
        self.pole(word).is_some()
            || self.verb(word).is_some()
            || self.noun(word).is_some()
            || self.magnitude(word).is_some()
            || self.is_midpoint(word)
            || self.degree(word).is_some()
            || self.is_anchor(word)
            || self.is_negation(word)
            || self.is_small_step(word)
            || self.is_large_step(word)
    }
}

/// Looks `word` up under its base, "-ly", comparative and superlative forms.
fn lookup(map: &BTreeMap<String, Pole>, word: &str) -> Option<(Pole, Form)> {
    if let Some(p) = map.get(word) {
        return Some((*p, Form::Base));
    }
    for (stem, form) in stems(word) {
        if let Some(p) = map.get(&stem) {
            return Some((*p, form));
        }
    }
    None
}

/// Candidate dictionary forms of an inflected word, in order of preference.
pub fn stems(word: &str) -> Vec<(String, Form)> {
    let mut out = Vec::new();
    let n = word.len();
    if n < 4 || !word.is_ascii() {
        return out;
    }
    let cut = |k: usize| word[..n - k].to_string();
    let doubled = |stem: &str| {
        let b = stem.as_bytes();
        b.len() >= 2 && b[b.len() - 1] == b[b.len() - 2]
    };
    if let Some(stem) = word.strip_suffix("ily") {
        out.push((format!("{stem}y"), Form::Base));
    }
    if word.ends_with("ly") {
        out.push((cut(2), Form::Base));
        out.push((format!("{}le", cut(2)), Form::Base));
        if let Some(stem) = word.strip_suffix("ly") {
            out.push((format!("{stem}e"), Form::Base));
        }
    }
    if let Some(stem) = word.strip_suffix("ier") {
        out.push((format!("{stem}y"), Form::Comparative));
    }
    if word.ends_with("er") {
        let stem = cut(2);
        if doubled(&stem) {
            out.push((stem[..stem.len() - 1].to_string(), Form::Comparative));
        }
        out.push((stem, Form::Comparative));
        out.push((cut(1), Form::Comparative));
    }
    if let Some(stem) = word.strip_suffix("iest") {
        out.push((format!("{stem}y"), Form::Superlative));
    }
    if word.ends_with("est") {
        let stem = cut(3);
        if doubled(&stem) {
            out.push((stem[..stem.len() - 1].to_string(), Form::Superlative));
        }
        out.push((stem, Form::Superlative));
        out.push((cut(2), Form::Superlative));
    }
    if let Some(stem) = word.strip_suffix("ness") {
        out.push((stem.to_string(), Form::Base));
    }
    if let Some(stem) = word.strip_suffix('s') {
        // "scrubs", "presses"
        out.push((stem.to_string(), Form::Base));
        if let Some(s2) = stem.strip_suffix('e') {
            out.push((s2.to_string(), Form::Base));
        }
    }
    if let Some(stem) = word.strip_suffix("ing") {
        out.push((stem.to_string(), Form::Base));
        out.push((format!("{stem}e"), Form::Base));
        if doubled(stem) {
            out.push((stem[..stem.len() - 1].to_string(), Form::Base));
        }
    }
    if let Some(stem) = word.strip_suffix("ed") {
        out.push((stem.to_string(), Form::Base));
        out.push((format!("{stem}e"), Form::Base));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_lexicon_parses_and_stems() {
        let lex = Lexicon::parse(BUILTIN_LEXICON).expect("lexicon");
        assert_eq!(lex.pole("firmly").map(|(p, f)| (p.polarity, f)), Some((1.0, Form::Base)));
        assert_eq!(lex.pole("gentler").map(|(p, f)| (p.polarity, f)), Some((-1.0, Form::Comparative)));
        assert_eq!(lex.pole("heaviest").map(|(p, f)| (p.polarity, f)), Some((1.0, Form::Superlative)));
        assert_eq!(lex.pole("gently").map(|(p, _)| p.polarity), Some(-1.0));
        assert_eq!(lex.pole("looser").map(|(_, f)| f), Some(Form::Comparative));
        assert_eq!(lex.pole("tighter").map(|(_, f)| f), Some(Form::Comparative));
        assert_eq!(lex.noun("pressure"), Some(1.0));
        assert_eq!(lex.noun("height"), Some(-1.0));
        assert!(lex.pole("table").is_none());
    }

    #[test]
    fn bad_lexicon_is_an_error() {
        assert!(Lexicon::parse("not toml [").is_err());
        let bad = BUILTIN_LEXICON.replace("firm = 0.7", "firm = 7.0");
        assert!(Lexicon::parse(&bad).is_err());
    }
}
