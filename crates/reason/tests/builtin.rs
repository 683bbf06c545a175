//! The built-in reasoner on prompts it was not written around, both orientations of the
//! latent range, relative chains, and prompts it must not misread.

use reason::{BuiltinReasoner, Conversation, DecisionKind, Labels, Reasoner, StyleContext};

const FIRM: &str = "wipe the surface with firm pressure";
const LIGHT: &str = "gently wipe the surface with a light touch";

/// Intensity in [0, 1] (1 = firm) of a decision in a context whose firm end is `firm_at_max`.
fn intensity(ctx: &StyleContext, z: f64, firm_at_max: bool) -> f64 {
    let p = (z - ctx.z_min) / ctx.range();
    if firm_at_max {
        p
    } else {
        1.0 - p
    }
}

fn contexts() -> Vec<(StyleContext, bool)> {
    vec![
        (StyleContext::new("wipe", -0.8, 1.3, FIRM, LIGHT).expect("ctx"), false),
        (StyleContext::new("wipe", -2.0, 0.5, LIGHT, FIRM).expect("ctx"), true),
    ]
}

#[test]
fn held_out_absolute_phrasings_land_near_their_intensity() {
    // (prompt, intended intensity 0 = lightest … 1 = firmest); none of these is in prompts/.
    let cases = [
        ("Scrub it with all your strength", 1.0),
        ("press down as hard as the robot can", 1.0),
        ("I want the heaviest possible pressure", 1.0),
        ("push really hard against the table", 0.95),
        ("firm strokes please", 0.83),
        ("wipe strongly", 0.83),
        ("go in hard", 0.83),
        ("wipe with increased pressure, somewhat firm", 0.7),
        ("moderately firm pressure", 0.67),
        ("keep the pressure at a medium level", 0.5),
        ("normal wiping", 0.5),
        ("something between firm and gentle", 0.5),
        ("use an intermediate amount of force", 0.5),
        ("wipe mildly", 0.33),
        ("slightly gentle wiping", 0.33),
        ("wipe carefully and softly", 0.2),
        ("light strokes", 0.17),
        ("don't press hard", 0.25),
        ("softly please", 0.17),
        ("gentle, like cleaning glasses", 0.17),
        ("the gentlest wipe possible", 0.0),
        ("wipe super delicately, barely any contact", 0.0),
        ("as light as you can manage", 0.0),
        ("minimum force", 0.0),
    ];
    let r = BuiltinReasoner::default();
    for (ctx, firm_at_max) in contexts() {
        let mut total = 0.0;
        for (prompt, want) in cases {
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
            let got = intensity(&ctx, d.z, firm_at_max);
            assert!((got - want).abs() <= 0.26, "{prompt}: intensity {got:.2}, wanted {want:.2} ({})", d.explanation);
            total += (got - want).abs();
        }
        let mean = total / cases.len() as f64;
        assert!(mean < 0.1, "mean intensity error {mean:.3}");
    }
}

#[test]
fn intensity_words_keep_their_order() {
    let r = BuiltinReasoner::default();
    let ladder = [
        "wipe as gently as possible",
        "wipe gently",
        "wipe slightly gently",
        "wipe with moderate pressure",
        "wipe slightly firmly",
        "wipe firmly",
        "wipe as firmly as possible",
    ];
    for (ctx, firm_at_max) in contexts() {
        let q: Vec<f64> = ladder.iter().map(|p| intensity(&ctx, r.decide(&ctx, p).z, firm_at_max)).collect();
        assert!(q.windows(2).all(|w| w[1] > w[0]), "{q:?}");
        assert!(q[0].abs() < 1e-9 && (q[6] - 1.0).abs() < 1e-9, "{q:?}");
        assert!((q[3] - 0.5).abs() < 1e-9);
    }
}

#[test]
fn relative_prompts_step_from_the_previous_z_and_chain() {
    let r = BuiltinReasoner::default();
    for (ctx, firm_at_max) in contexts() {
        let firm_end = if firm_at_max { ctx.z_max } else { ctx.z_min };
        let mut conv = Conversation::new(ctx.clone().with_previous(Some(firm_end)));
        let mut last = 1.0;
        for _ in 0..5 {
            let d = conv.ask(&r, "wipe a bit more gently than before");
            assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
            let q = intensity(&ctx, d.z, firm_at_max);
            let step = last - q;
            assert!((0.1..=0.2).contains(&step), "small step {step:.3}");
            last = q;
        }
        // A strong request moves 30–40 %.
        let before = last;
        let d = conv.ask(&r, "much firmer than that");
        let q = intensity(&ctx, d.z, firm_at_max);
        assert!((0.3..=0.4).contains(&(q - before)), "large step {:.3}", q - before);
        // "again" repeats the last step.
        let d2 = conv.ask(&r, "again");
        let q2 = intensity(&ctx, d2.z, firm_at_max);
        assert!(((q2 - q) - (q - before)).abs() < 1e-9 || q2 == 1.0, "repeat {q2} after {q}");
        // Comparatives without an anchor are relative too, and "less" flips "firm".
        let d3 = conv.ask(&r, "less firm");
        assert_eq!(d3.kind, DecisionKind::Relative);
        assert!(intensity(&ctx, d3.z, firm_at_max) < q2);
        // A complaint steps the other way.
        let d4 = conv.ask(&r, "that was too soft");
        assert_eq!(d4.kind, DecisionKind::Relative);
        assert!(intensity(&ctx, d4.z, firm_at_max) > intensity(&ctx, d3.z, firm_at_max));
        // "more pressure" vs "more height": the noun decides.
        let up = intensity(&ctx, conv.ask(&r, "a little more pressure than before").z, firm_at_max);
        let down = intensity(&ctx, conv.ask(&r, "a little more height than before").z, firm_at_max);
        assert!(down < up, "{up} {down}");
        let lower = intensity(&ctx, conv.ask(&r, "go a bit lower").z, firm_at_max);
        assert!(lower > down, "lower = closer = firmer: {lower} {down}");
    }
}

#[test]
fn unknown_or_keep_prompts_are_unchanged_and_never_panic() {
    let r = BuiltinReasoner::default();
    let (ctx, _) = contexts().remove(0);
    let ctx = ctx.with_previous(Some(0.25));
    for prompt in [
        "",
        "   ",
        "what's the weather like?",
        "keep it the same",
        "that's perfect, do it like before",
        "🤖🤖🤖",
        "ÜBER-ünïcödé ⟂ ∞",
        "1e309 percent",
        &"very ".repeat(2000),
        // Many phrases each rewritten before the rest is read again (at most a few times: an
        // unbounded chain of rewrites takes time and stack in proportion to their square).
        &format!("{}firm", "increase to ".repeat(160)),
        &"between 1 and 2 ".repeat(120),
        &"firmer but not too much ".repeat(80),
        &"more or less ".repeat(150),
        &"increase to between that and ".repeat(65),
        // The readers of qualified levels, earlier styles, other axes and stretched letters.
        &"firm but gentle ".repeat(120),
        &"between the first and the second and ".repeat(50),
        &"a bit softer and faster at half speed, ".repeat(45),
        &"plus minus ".repeat(150),
        &"too much, not enough, ".repeat(80),
        &format!("soo{}ft", "o".repeat(1500)),
        // Two bounds between levels, many times over (each reading of the pair is one reading
        // per part, not a rewrite of its own).
        &"more than medium but less than max and ".repeat(50),
        &"firmer than light but ".repeat(90),
        &"the other extreme, ".repeat(100),
    ] {
        let d = r.decide(&ctx, prompt);
        assert!(d.z.is_finite() && d.z >= ctx.z_min && d.z <= ctx.z_max, "{prompt}");
        if prompt.chars().count() > reason::MAX_PROMPT_CHARS {
            assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
            assert!(d.explanation.contains("characters long"), "{}", d.explanation);
        }
        if prompt.contains("weather")
            || prompt.contains("same")
            || prompt.contains("perfect")
            || prompt.trim().is_empty()
        {
            assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
            assert_eq!(d.z, 0.25);
        }
    }
}

/// A seeded xorshift generator: each call gives an index below `n`.
fn xorshift(mut state: u64) -> impl FnMut(usize) -> usize {
    move |n| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    }
}

/// Word salad from the grammar's own words (comparisons, prepositions, amounts, negations, ends,
/// clause breaks) in every order a seeded generator finds: no prompt panics, and every decision
/// is a z inside the range.
#[test]
fn word_salad_of_the_grammar_words_never_panics_and_stays_in_range() {
    const WORDS: &[&str] = &[
        "a",
        "lot",
        "lots",
        "of",
        "bit",
        "little",
        "tiny",
        "quite",
        "the",
        "than",
        "above",
        "over",
        "below",
        "under",
        "down",
        "up",
        "from",
        "just",
        "well",
        "not",
        "don't",
        "too",
        "much",
        "more",
        "less",
        "max",
        "minimum",
        "full",
        "lightest",
        "firmest",
        "harder",
        "softer",
        "firm",
        "gentle",
        "tight",
        "loose",
        "pressure",
        "tension",
        "slack",
        "height",
        "normal",
        "half",
        "50%",
        "before",
        "again",
        "it",
        "that",
        ",",
        "but",
        "and",
        "please",
        "step",
        "notch",
        "one",
        "as",
        "possible",
        "highest",
        "lower",
        "turn",
        "back",
        "off",
        "so",
        "ish",
        "lightish",
        "on",
        "side",
        "halve",
        "double",
        "medium",
        "level",
        "barely",
        "extreme",
        "end",
        "opposite",
        "other",
        "by",
        "pull",
        "away",
        "glass",
        "enough",
        "is",
        // sizes in several words, "nothing", amounts of a change, plain WordNet senses, slips
        "nothing",
        "nudge",
        "good",
        "fair",
        "any",
        "simply",
        "clean",
        "its",
        "add",
        "lose",
        "remove",
        "halfway",
        "between",
        "increse",
        "later",
        "think",
        "trouble",
        "crush",
        "unfolding",
        "stay",
        "wont",
        // adverbs before "can", going back a bit, the distance to the table, halves, "too low"
        "safely",
        "can",
        "roughly",
        "want",
        "close",
        "far",
        "from",
        "table",
        "in",
        "half",
        "low",
        "high",
        "cleaning",
        "under",
        "tension",
        "squishing",
        "moar",
    ];
    let r = BuiltinReasoner::default();
    let mut next = xorshift(0x2545_f491_4f6c_dd1d);
    for (ctx, _) in contexts() {
        for previous in [None, Some(0.25)] {
            let ctx = ctx.clone().with_previous(previous);
            for _ in 0..3000 {
                let len = 1 + next(9);
                let prompt: Vec<&str> = (0..len).map(|_| WORDS[next(WORDS.len())]).collect();
                let prompt = prompt.join(" ");
                let d = r.decide(&ctx, &prompt);
                assert!(d.z.is_finite() && d.z >= ctx.z_min && d.z <= ctx.z_max, "{prompt}: {}", d.explanation);
            }
        }
    }
}

/// The same for conversations over words that read the history, the latent and signed numbers
/// ("undo twice", "back to the start", "z = -0.3", "-4", "two more times", "the wrong way",
/// "between that and the max", "but not too much"): every turn's z stays in range, with and
/// without a calibration.
#[test]
fn word_salad_of_conversations_never_panics_and_stays_in_range() {
    const WORDS: &[&str] = &[
        "z",
        "=",
        "-0.3",
        "+2",
        "-4",
        "0.3",
        "3",
        "latent",
        "upper",
        "third",
        "quarter",
        "bottom",
        "reset",
        "start",
        "the",
        "first",
        "second",
        "one",
        "twice",
        "x2",
        "times",
        "more",
        "repeat",
        "again",
        "undo",
        "go",
        "back",
        "two",
        "steps",
        "changes",
        "chill",
        "touching",
        "isnt",
        "even",
        "pressing",
        "what",
        "a",
        "such",
        "(",
        ")",
        ",",
        "cm",
        "N",
        "give",
        "middle",
        "in",
        "firmer",
        "softer",
        "to",
        "down",
        "1",
        "it",
        "not",
        "at",
        "all",
        // corrections, limits, spans from the current style, what cannot be borne, other axes
        "between",
        "and",
        "that",
        "this",
        "now",
        "where",
        "is",
        "but",
        "too",
        "much",
        "overdo",
        "cant",
        "take",
        "how",
        "increase",
        "reduce",
        "opposite",
        "wrong",
        "way",
        "other",
        "speed",
        "faster",
        "style",
        "spot",
        "on",
        "crumbs",
        "messy",
        "out",
        "max",
        "medium",
        // numbers on an earlier scale, judgements of earlier styles, the conversation's own ends
        "scale",
        "of",
        "5",
        "maybe",
        "previous",
        "was",
        "better",
        "worse",
        "those",
        "nothing",
        "changed",
        "difference",
        "firmest",
        "so",
        "far",
        "yet",
        "time",
        "fold",
        // going back part of the way
        "bit",
        "slightly",
        "revert",
        "undo",
        "halfway",
        "move",
        "started",
        "we",
        "last",
        "one",
        // taking back, remembering, directions, dial points, loose numbers
        "forget",
        "never",
        "mind",
        "scratch",
        "nevermind",
        "penultimate",
        "remember",
        "save",
        "as",
        "favourite",
        "mode",
        "direction",
        "further",
        "split",
        "plenty",
        "4ish",
        "11",
        "an",
        "by",
        "points",
        "crank",
        "smooth",
        "from",
        "70%",
    ];
    let r = BuiltinReasoner::default();
    let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
    for (ctx, _) in contexts() {
        let at = |p: f64| ctx.z_min + p * ctx.range();
        let calibration = reason::Calibration::new(vec![at(0.1), at(0.3), at(0.95)], vec![0.0, 0.4, 1.0]).expect("map");
        let calibrated = ctx.clone().with_calibration(Some(calibration)).expect("inside");
        for ctx in [ctx, calibrated] {
            let mut conv = reason::Conversation::new(ctx.clone());
            for _ in 0..1500 {
                let len = 1 + next(7);
                let prompt: Vec<&str> = (0..len).map(|_| WORDS[next(WORDS.len())]).collect();
                let prompt = prompt.join(" ");
                let d = conv.ask(&r, &prompt);
                assert!(d.z.is_finite() && d.z >= ctx.z_min && d.z <= ctx.z_max, "{prompt}: {}", d.explanation);
            }
        }
    }
}

#[test]
fn words_from_the_labels_work_for_other_tasks() {
    // A task whose labels share no word with the lexicon: the reasoner still finds the ends.
    let r = BuiltinReasoner::default();
    let ctx =
        StyleContext::new("close the door", 0.0, 1.0, "close the door slowly", "close the door quickly").expect("ctx");
    let slow = r.decide(&ctx, "close it slowly").z;
    let quick = r.decide(&ctx, "close it quickly").z;
    let very_quick = r.decide(&ctx, "close it very quickly").z;
    let mid = r.decide(&ctx, "a moderate close").z;
    assert!(slow < mid && mid < quick && quick < very_quick, "{slow} {mid} {quick} {very_quick}");
}

#[test]
fn shipped_labels_give_an_orientation() {
    let labels = Labels::builtin();
    let r = BuiltinReasoner::default();
    let firm = labels.first_for_style("wipe", 0.05, 1e-3).expect("firm label");
    let light = labels.first_for_style("wipe", 0.15, 1e-3).expect("light label");
    let ctx = StyleContext::new("wipe", 0.0, 1.0, light, firm).expect("ctx");
    assert!(r.decide(&ctx, "wipe firmly").z > 0.7);
    let loose = labels.first_for_style("fold", 0.0, 1e-3).expect("loose");
    let tight = labels.first_for_style("fold", 1.0, 1e-3).expect("tight");
    let ctx = StyleContext::new("fold", 0.0, 1.0, tight, loose).expect("ctx");
    assert!(r.decide(&ctx, "fold it tightly").z < 0.3);
    assert!(r.decide(&ctx, "fold loosely").z > 0.7);
}

#[test]
fn conversation_validates_foreign_answers() {
    struct Nan;
    impl Reasoner for Nan {
        fn name(&self) -> String {
            "nan".into()
        }
        fn decide(&self, _: &StyleContext, _: &str) -> reason::Decision {
            reason::Decision {
                z: f64::NAN,
                kind: DecisionKind::Absolute,
                explanation: String::new(),
                error: None,
                position: None,
                rule: None,
            }
        }
    }
    struct Far;
    impl Reasoner for Far {
        fn name(&self) -> String {
            "far".into()
        }
        fn decide(&self, _: &StyleContext, _: &str) -> reason::Decision {
            reason::Decision {
                z: 1e9,
                kind: DecisionKind::Absolute,
                explanation: String::new(),
                error: None,
                position: None,
                rule: None,
            }
        }
    }
    let ctx = StyleContext::new("wipe", 0.0, 1.0, FIRM, LIGHT).expect("ctx").with_previous(Some(0.3));
    let mut conv = Conversation::new(ctx);
    let d = conv.ask(&Nan, "x");
    assert_eq!((d.z, d.kind), (0.3, DecisionKind::Unchanged));
    assert!(d.error.is_some());
    let d = conv.ask(&Far, "x");
    assert_eq!(d.z, 1.0);
    assert_eq!(conv.context.z_prev, Some(1.0));
    assert_eq!(conv.context.history.len(), 2);
    assert!(StyleContext::new("wipe", f64::NAN, 1.0, "a", "b").is_err());
    assert!(StyleContext::new("wipe", 1.0, 1.0, "a", "b").is_err());
}
