//! Everyday phrasings outside the hand-written word lists: the prompts people used that the
//! reasoner once ignored or turned the wrong way, and the generalisation set generated from
//! WordNet's own relations of every pole word (`prompts/generalisation.jsonl`,
//! `scripts/wordnet_poles.py --generalisation`) in the corpus's frames.

use reason::{BuiltinReasoner, DecisionKind, Embedder, Labels, Reasoner, StyleContext};

/// The context `eval` builds for a task: the labels of the two extreme demonstrated styles, the
/// intense end at z_max or at z_min.
fn context(task: &str, intense_at_max: bool) -> StyleContext {
    let labels = Labels::builtin();
    let (lo, hi) = match task {
        "wipe" => (0.15, 0.05), // height: high = gentle
        _ => (0.0, 1.0),        // tightness
    };
    let label = |s: f64| labels.first_for_style(task, s, 1e-6).expect("a label").to_string();
    let (gentle, intense) = (label(lo), label(hi));
    let ctx = if intense_at_max {
        StyleContext::new(task, -1.0, 1.0, gentle, intense)
    } else {
        StyleContext::new(task, -1.0, 1.0, intense, gentle)
    };
    ctx.expect("context").with_previous(Some(0.0))
}

/// Intensity change of a decision from the middle (positive: more intense).
fn moved(ctx: &StyleContext, z: f64, intense_at_max: bool) -> f64 {
    let p = (z - ctx.z_min) / ctx.range() - 0.5;
    if intense_at_max {
        p
    } else {
        -p
    }
}

/// Each (prompt, task, where it lands: 0 the gentle end, 1 the intense end), absolute, in both
/// orientations of the range.
fn assert_lands(r: &BuiltinReasoner, cases: &[(&str, &str, f64)]) {
    for &(prompt, task, want) in cases {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            let at = moved(&ctx, d.z, intense_at_max) + 0.5;
            assert!((at - want).abs() < 0.02, "{task} \"{prompt}\": at {at:.3}, wanted {want:.3}: {}", d.explanation);
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
        }
    }
}

/// Each (prompt, task, +1 a step more intense / -1 less): a relative step of at least 10 % of the
/// range that way, in both orientations.
fn assert_steps(r: &BuiltinReasoner, cases: &[(&str, &str, f64)]) {
    for &(prompt, task, want) in cases {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            let m = moved(&ctx, d.z, intense_at_max);
            assert!(m * want >= 0.1, "{task} \"{prompt}\": moved {m:+.3}, wanted {want:+}: {}", d.explanation);
            assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
        }
    }
}

#[test]
fn everyday_requests_move_the_way_a_person_means() {
    // (prompt, tasks, +1 more intense / -1 less, relative?)
    let cases: &[(&str, &[&str], f64, bool)] = &[
        ("tighten it a bit", &["fold", "wipe"], 1.0, true),
        ("slacken it", &["fold"], -1.0, true),
        ("relax the cloth", &["fold"], -1.0, true),
        ("relax the pressure", &["wipe"], -1.0, true),
        ("back off", &["wipe"], -1.0, true),
        ("dial it back a notch", &["wipe"], -1.0, true),
        ("harden your grip on the table", &["wipe"], 1.0, false),
        ("crank it up", &["wipe"], 1.0, true),
        ("not so hard", &["wipe"], -1.0, true),
        ("not as tight", &["fold"], -1.0, true),
        ("less firmly than that", &["wipe"], -1.0, true),
        ("ease up a little", &["wipe"], -1.0, true),
        ("turn it down", &["wipe"], -1.0, true),
        ("turn the pressure up a bit", &["wipe"], 1.0, true),
        ("loosen it up", &["fold"], -1.0, true),
        ("let up on the pressure", &["wipe"], -1.0, true),
        ("twice as firm", &["wipe"], 1.0, true),
        ("firm it up", &["wipe"], 1.0, true),
        ("it's not pressing enough", &["wipe"], 1.0, true),
        ("not firm enough", &["wipe"], 1.0, true),
        ("not loose enough", &["fold"], -1.0, true),
        ("too much pressure", &["wipe"], -1.0, true),
        ("too much tension", &["fold"], -1.0, true),
        ("too little pressure", &["wipe"], 1.0, true),
        ("fold it looser than last time but not by much", &["fold"], -1.0, true),
        ("half as hard", &["wipe"], -1.0, true),
        ("half as tight", &["fold"], -1.0, true),
        ("nowhere near that hard", &["wipe"], -1.0, false),
    ];
    let r = BuiltinReasoner::default();
    for &(prompt, tasks, want, relative) in cases {
        for &task in tasks {
            for intense_at_max in [true, false] {
                let ctx = context(task, intense_at_max);
                let d = r.decide(&ctx, prompt);
                let m = moved(&ctx, d.z, intense_at_max);
                assert!(
                    m * want > 0.0,
                    "{task} \"{prompt}\": moved {m:+.3}, wanted {want:+}: {} [{:?}]",
                    d.explanation,
                    d.rule
                );
                if relative {
                    assert_eq!(d.kind, DecisionKind::Relative, "{task} \"{prompt}\": {}", d.explanation);
                    assert!(m.abs() <= 0.36, "{task} \"{prompt}\" is a step, not a jump: {m:+.3}");
                    if prompt.contains("not by much") {
                        assert!(m.abs() < 0.15, "{task} \"{prompt}\" is a small step: {m:+.3}");
                    }
                }
                assert!(d.rule.is_some(), "every decision names its rule");
            }
        }
    }
    // "not too hard" stays an absolute, moderate request on the firm side.
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let d = r.decide(&ctx, "not too hard");
        assert_eq!(d.kind, DecisionKind::Absolute, "{}", d.explanation);
        let m = moved(&ctx, d.z, intense_at_max);
        assert!(m > 0.0 && m < 0.25, "{m}: {}", d.explanation);
    }
    // Literal height is still height: "move up" in wiping is lighter.
    let ctx = context("wipe", true);
    let d = r.decide(&ctx, "move the cloth up a bit");
    assert!(moved(&ctx, d.z, true) < 0.0, "{}", d.explanation);
}

/// Shares of the way ("a quarter of the way to firm", "30% of the way to gentle", "two thirds of
/// full pressure") land that far along from the other end, shares of a change ("10% firmer",
/// "by 20%") are the size of the step, and a prompt that takes back what it said first
/// ("firmer, no wait, a bit lighter") is read from the correction on.
#[test]
fn shares_of_the_way_and_corrections_mean_what_a_person_means() {
    // (prompt, task, where it lands: 0 the gentle end, 1 the intense end)
    let shares: &[(&str, &str, f64)] = &[
        ("about a third of the way to firm", "wipe", 1.0 / 3.0),
        ("a quarter of the way to firm", "wipe", 0.25),
        ("30% of the way to gentle", "wipe", 0.7),
        ("70% of the way toward a firm wipe", "wipe", 0.7),
        ("two thirds of full pressure", "wipe", 2.0 / 3.0),
        ("three quarters of the way from loose to tight", "fold", 0.75),
        ("a quarter of the way from tight", "fold", 0.75),
        ("half pressure", "wipe", 0.5),
        ("75% pressure", "wipe", 0.75),
        // A target after "to" decides over the verb that leads there.
        ("turn the pressure up to max", "wipe", 1.0),
        ("bring it down to medium", "wipe", 0.5),
        // Settings and levels are intensity, their superlatives its ends.
        ("the lowest setting", "wipe", 0.0),
        ("highest intensity", "fold", 1.0),
        ("a low setting", "wipe", 0.15),
    ];
    let r = BuiltinReasoner::default();
    assert_lands(&r, shares);
    // A share before a comparative or after "by" is the size of a relative step.
    let steps: &[(&str, f64)] = &[
        ("10% firmer", 0.10),
        ("increase the pressure by 20%", 0.20),
        ("lighter by a third", -1.0 / 3.0),
        ("20 percent less pressure", -0.20),
    ];
    for &(prompt, want) in steps {
        for intense_at_max in [true, false] {
            let ctx = context("wipe", intense_at_max);
            let d = r.decide(&ctx, prompt);
            let m = moved(&ctx, d.z, intense_at_max);
            assert!((m - want).abs() < 1e-9, "\"{prompt}\": moved {m:+.3}, wanted {want:+.3}: {}", d.explanation);
            assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
        }
    }
    // (prompt, +1 more intense / -1 less than the previous style)
    let corrections: &[(&str, f64)] = &[
        ("press harder... no wait, a little softer", -1.0),
        ("firmer. actually, make it lighter", -1.0),
        ("lighter, I mean firmer", 1.0),
        ("softer, or rather a bit firmer", 1.0),
        ("much gentler, scratch that, a little firmer", 1.0),
    ];
    for &(prompt, want) in corrections {
        for intense_at_max in [true, false] {
            let ctx = context("wipe", intense_at_max);
            let d = r.decide(&ctx, prompt);
            let m = moved(&ctx, d.z, intense_at_max);
            assert!(m * want > 0.0, "\"{prompt}\": moved {m:+.3}, wanted {want:+}: {}", d.explanation);
            assert!(d.explanation.starts_with("read what follows"), "{}", d.explanation);
        }
    }
    // "set" as a verb ("set the pressure to medium") is not WordNet's adjective "set" (≈ hard).
    for (prompt, want) in [("set the pressure to medium", 0.5), ("set it to light", 0.15), ("set pressure to 30%", 0.3)]
    {
        for intense_at_max in [true, false] {
            let ctx = context("wipe", intense_at_max);
            let d = r.decide(&ctx, prompt);
            let at = moved(&ctx, d.z, intense_at_max) + 0.5;
            assert!((at - want).abs() < 0.02, "\"{prompt}\": at {at:.3}, wanted {want}: {}", d.explanation);
        }
    }
    // A negated change asks for no change that way: the style stays.
    // ("no more pressure" as "no harder": was read as no style words; "no more pressing" as a
    // negated level.)
    for prompt in [
        "not lighter",
        "don't back off",
        "no firmer than this",
        "don't loosen up",
        "no more pressure",
        "no more force please",
        "no more pressing",
    ] {
        for intense_at_max in [true, false] {
            let ctx = context("wipe", intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, ctx.current()), "{prompt}: {}", d.explanation);
            assert_eq!(d.rule.as_deref(), Some("keep"), "{prompt}: {}", d.explanation);
        }
    }
    // A correction word with nothing before it takes nothing back.
    let ctx = context("wipe", true);
    let d = r.decide(&ctx, "actually, a bit firmer");
    assert!(moved(&ctx, d.z, true) > 0.0 && !d.explanation.starts_with("read what follows"), "{}", d.explanation);
}

/// Ratings on a scale, numbers in words, shares bounded from one side, set phrases, "as firm as
/// before", a negation past the verb's object and typing slips: phrasings a person types that the
/// word lists alone misread (each once read as no style, the middle, or the wrong way).
#[test]
fn ratings_set_phrases_and_typing_slips_mean_what_a_person_means() {
    let r = BuiltinReasoner::default();
    // (prompt, task, where it lands: 0 the gentle end, 1 the intense end)
    let places: &[(&str, &str, f64)] = &[
        ("pressure at 3 out of 10", "wipe", 0.3),
        ("level eight of ten", "wipe", 0.8),
        ("8/10", "fold", 0.8),
        ("a 7 on a scale of 1 to 10", "wipe", 6.0 / 9.0),
        ("on a scale from 0 to 5, a 4", "fold", 0.8),
        ("2 on a 1-5 scale", "wipe", 0.25),
        ("50/50", "wipe", 0.5),
        // An inverse axis noun turns a rating around.
        ("height 2 out of 10", "wipe", 0.8),
        ("seventy percent", "wipe", 0.7),
        ("twenty five percent pressure", "wipe", 0.25),
        ("less than half pressure", "wipe", 0.38),
        ("more than half", "fold", 0.62),
        ("under 30% pressure", "wipe", 0.18),
    ];
    assert_lands(&r, places);
    // (prompt, task, +1 a step more intense / -1 less): set phrases, "not as … as before", a
    // negation past the object, a comparative mistyped, signs.
    let steps: &[(&str, &str, f64)] = &[
        ("give it some elbow grease", "wipe", 1.0),
        ("put your back into it", "wipe", 1.0),
        ("really lean into it", "wipe", 1.0),
        ("take up the slack", "fold", 1.0),
        ("don't overdo it", "wipe", -1.0),
        ("handle it with kid gloves", "wipe", -1.0),
        ("tense it up", "fold", 1.0),
        ("tight, but not as tight as before", "fold", -1.0),
        ("not quite as firm as last time", "wipe", -1.0),
        ("don't pull it so tight", "fold", -1.0),
        ("hardr", "wipe", 1.0),
        ("a bit softr", "wipe", -1.0),
        ("tigher", "fold", 1.0),
        // Verbs of change mistyped ("increse", "losen", "tigthen" were unread).
        ("increse the pressure", "wipe", 1.0),
        ("decrese the pressure", "wipe", -1.0),
        ("losen it", "fold", -1.0),
        ("tigthen it", "fold", 1.0),
        ("tighen it up", "fold", 1.0),
        ("+", "wipe", 1.0),
        ("--", "fold", -1.0),
        // Complaints about the amount, with no style word.
        ("hmm, that's a bit much", "wipe", -1.0),
        ("that's not enough", "fold", 1.0),
        ("not so much pressure", "wipe", -1.0),
        ("half as much pressure", "wipe", -1.0),
        ("half the pressure", "wipe", -1.0),
        ("twice the tension", "fold", 1.0),
        ("double the pressure", "wipe", 1.0),
        ("twice as much", "fold", 1.0),
        // Distance to the table is height.
        ("get closer to the table", "wipe", 1.0),
        ("further from the table", "wipe", -1.0),
    ];
    assert_steps(&r, steps);
    // A typing slip is said so; a word near two poles of opposite ends is not guessed.
    let ctx = context("wipe", true);
    assert!(r.decide(&ctx, "hardr").explanation.starts_with("read \"hardr\" as \"harder\""));
    // Of two forms one slip away, the one that ends as the typed word does ("lightr" was "light",
    // a level; it is "lighter", a step).
    // ("gental": "-le" written as it sounds; "be more gental" was "more" alone, a step firmer.)
    for (typed, meant) in
        [("lightr", "lighter"), ("softr", "softer"), ("lighte", "light"), ("be more gental", "gentle")]
    {
        let d = r.decide(&ctx, typed);
        let slip = typed.rsplit(' ').next().unwrap_or(typed);
        assert!(d.explanation.starts_with(&format!("read \"{slip}\" as \"{meant}\"")), "{typed}: {}", d.explanation);
    }
    let d = r.decide(&ctx, "fighter");
    assert!(d.kind == DecisionKind::Unchanged && !d.explanation.starts_with("read"), "{}", d.explanation);
    // English words one slip from a verb of change are meant as written ("often" is no "soften",
    // "drops" no "droops").
    for word in ["often", "i often do this", "strengthens", "drops", "wipe through the whole table", "do it later"] {
        let d = r.decide(&ctx, word);
        assert!(!d.explanation.starts_with("read"), "{word}: {}", d.explanation);
    }
    // ("the slightest bit firmer" was 42 %: "slightest" read as "lightest".)
    let d = r.decide(&ctx, "the slightest bit firmer");
    assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
    assert!((moved(&ctx, d.z, true) - 0.12).abs() < 1e-9, "{}", d.explanation);
    // "as firm as before", "just as tight as it was", praise, "don't change the pressure": the
    // same style (praise once read as "great" = high, "yes, that's it" as a step by similarity).
    for (prompt, task) in [
        ("as firm as before", "wipe"),
        ("just as tight as it was", "fold"),
        ("as gently as that", "wipe"),
        ("great, just like that", "wipe"),
        ("yes, that's it", "wipe"),
        ("don't change the pressure", "wipe"),
    ] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, ctx.current()), "{prompt}: {}", d.explanation);
            // Read as a request to keep, not as a prompt with no style word.
            assert_eq!(d.rule.as_deref(), Some("keep"), "{prompt}: {}", d.explanation);
        }
    }
    // "as hard as it will go" is still the end.
    let d = r.decide(&context("wipe", true), "as hard as it will go");
    assert!((moved(&context("wipe", true), d.z, true) - 0.5).abs() < 1e-9, "{}", d.explanation);
}

/// What the robot is doing now, said as a complaint: "barely", "hardly" after a subject or an
/// auxiliary ask for more, where the same word in a request ("barely touch the table") is the
/// light end.
#[test]
fn a_description_of_what_it_does_now_asks_for_the_other_way() {
    let r = BuiltinReasoner::default();
    let steps: &[(&str, &str, f64)] = &[
        ("you're barely touching it", "wipe", 1.0),
        ("it barely touches the cloth", "wipe", 1.0),
        ("you are hardly pressing", "wipe", 1.0),
        ("that barely made contact", "wipe", 1.0),
        ("the cloth is barely moving, push harder", "wipe", 1.0),
        ("it's barely folded", "fold", 1.0),
        ("there's hardly any pressure", "wipe", 1.0),
        ("there's no pressure at all", "wipe", 1.0),
        ("there is no tension", "fold", 1.0),
        // The same in the progressive, with a verb of either end or a change verb.
        ("you're crushing the cloth", "wipe", -1.0),
        ("it's loosening", "fold", 1.0),
        ("it's tightening too much", "fold", -1.0),
        ("it's sagging", "fold", 1.0),
        ("I can barely see it touching", "wipe", 1.0),
        ("it feels like you're barely touching it", "wipe", 1.0),
        // A question why, "so …": a complaint like "too …".
        ("why so rough?", "wipe", -1.0),
        ("why are you pulling it so tight", "fold", -1.0),
        ("too timid", "wipe", 1.0),
        ("don't hold back", "wipe", 1.0),
        ("hold back a bit", "wipe", -1.0),
        // "still …" says it is still like that; amounts said as too much or too little.
        ("still a bit tight", "fold", -1.0),
        ("still firm", "wipe", -1.0),
        ("that's overkill", "wipe", -1.0),
        ("underdone", "wipe", 1.0),
        ("give it some room", "fold", -1.0),
        ("give it more room", "fold", -1.0),
        ("roomier", "fold", -1.0),
        ("close, slightly less", "wipe", -1.0),
    ];
    assert_steps(&r, steps);
    // Requests stay where they were: the light end.
    let places: &[(&str, &str, f64)] = &[
        ("barely touch the table", "wipe", 0.0),
        ("make it barely touch the table", "wipe", 0.0),
        ("no pressure", "wipe", 0.0),
        ("let it sag", "fold", 0.1),
        ("make sure it's pressing firmly", "wipe", 0.85),
        ("make sure it's barely touching the table", "wipe", 0.0),
    ];
    assert_lands(&r, places);
    // With praise it is not a complaint.
    let ctx = context("wipe", true);
    assert_eq!(r.decide(&ctx, "good, you're pressing nicely").kind, DecisionKind::Unchanged);
}

/// Ends not quite meant, excess intensifiers, warnings of damage, what was left undone, and
/// "some" of an axis noun.
#[test]
fn hedged_ends_warnings_and_what_was_left_undone_mean_what_a_person_means() {
    let r = BuiltinReasoner::default();
    let places: &[(&str, &str, f64)] = &[
        // Short of an end: 0.9 (0.1), not the end.
        ("almost as hard as you can", "wipe", 0.9),
        ("nearly maximum pressure", "wipe", 0.9),
        ("close to max pressure", "wipe", 0.9),
        ("just short of full pressure", "wipe", 0.9),
        ("almost as gently as possible", "wipe", 0.1),
        ("not quite the tightest", "fold", 0.8),
        // A negated end: just short of it, on the same side.
        ("not max pressure", "wipe", 0.8),
        ("as firm as possible but not max", "wipe", 0.9),
        ("don't use maximum pressure", "wipe", 0.8),
        // "not crazy firm" is "not too firm": moderately so, on the same side.
        ("not crazy firm", "wipe", 0.5 + 0.5 * 0.7 * 0.35),
        ("firm, but not super firm", "wipe", (0.85 + 0.5 + 0.5 * 0.7 * 0.35) / 2.0),
        // A request to leave it so is not a complaint.
        ("leave it loose", "fold", 0.15),
        // A level with no scale is read on 0 to 10.
        ("level 3", "wipe", 0.3),
        ("go to pressure setting 8", "wipe", 0.8),
        ("tightness level 5", "fold", 0.5),
        // A verb of the tight end, like "scrub it" of the firm one.
        ("cinch it", "fold", 0.875),
        // "good" as an adjective is not praise.
        ("give it a good scrub", "wipe", 0.875),
    ];
    assert_lands(&r, places);
    assert_lands(&r, &[("the firmest possible, no the lightest", "wipe", 0.0)]);
    let steps: &[(&str, &str, f64)] = &[
        ("you'll break the table", "wipe", -1.0),
        ("you're going to damage the table", "wipe", -1.0),
        ("try not to scratch it", "wipe", -1.0),
        ("don't tear the shirt", "fold", -1.0),
        ("you'll rip it", "fold", -1.0),
        ("it won't break", "wipe", 1.0),
        ("you're not going to hurt it", "wipe", 1.0),
        ("you're leaving it loose", "fold", 1.0),
        ("you left it slack", "fold", 1.0),
        ("it's been left loose", "fold", 1.0),
        ("give it some muscle", "wipe", 1.0),
        ("give it some force", "wipe", 1.0),
        ("put some pressure on it", "wipe", 1.0),
        ("chill out a bit", "wipe", -1.0),
        ("the stain is still there", "wipe", 1.0),
        ("you missed a spot", "wipe", 1.0),
        ("there are still streaks", "wipe", 1.0),
        ("it's still dirty", "wipe", 1.0),
        ("let it out a bit", "fold", -1.0),
        ("that's not gentle", "wipe", -1.0),
        ("you're not being gentle", "wipe", -1.0),
        ("it isn't tight", "fold", 1.0),
        ("firmer... no, softer", "wipe", -1.0),
        // Too little of it, said as a lack or as not feeling it (were unread, or "barely" the
        // gentlest end).
        ("it lacks pressure", "wipe", 1.0),
        ("it's lacking tension", "fold", 1.0),
        ("I can barely feel it", "wipe", 1.0),
        ("I can hardly feel anything", "wipe", 1.0),
        ("you're underdoing it", "wipe", 1.0),
        // Care said plainly, and the things it is for (were unread).
        ("watch out, it's fragile", "wipe", -1.0),
        ("handle with care", "fold", -1.0),
        ("mind the table", "wipe", -1.0),
        ("it's not fragile", "wipe", 1.0),
        ("put your elbow into it", "wipe", 1.0),
        // A fold that slips is not tight enough (were unread).
        ("it keeps slipping out", "fold", 1.0),
        ("fold it so it doesn't slip", "fold", 1.0),
        // A clause opened by "no" and a new request corrects what came before (was read together).
        ("softer, no make it firmer", "wipe", 1.0),
        ("harder, no go lighter", "fold", -1.0),
        // A request not to: "no need to …", "you don't have to …" read as "don't …".
        ("no need to press so hard", "wipe", -1.0),
        ("you don't have to pull it that tight", "fold", -1.0),
        ("don't push that hard", "wipe", -1.0),
        // Saying what it does now, with no "too", is a complaint too.
        ("you're being rough", "wipe", -1.0),
        ("you're being timid", "wipe", 1.0),
        ("that was rough", "wipe", -1.0),
        ("that's a heavy-handed wipe", "wipe", -1.0),
        ("it's loose", "fold", 1.0),
        ("the fold is loose", "fold", 1.0),
        ("hmm, it's kind of tight", "fold", -1.0),
        // Cries of pain or alarm, like warnings of damage.
        ("ouch!", "wipe", -1.0),
        ("ow, that hurts", "wipe", -1.0),
        ("whoa whoa whoa", "wipe", -1.0),
        // Work coming apart is work left undone; wearing a hole is damage.
        ("it keeps coming undone", "fold", 1.0),
        ("it's falling apart", "fold", 1.0),
        ("you'll wear a hole in it", "wipe", -1.0),
        ("really get in there", "wipe", 1.0),
        // Less of what a set phrase asks more of; a cursory pass.
        ("less elbow grease", "wipe", -1.0),
        ("just a quick once-over", "wipe", -1.0),
        // "down" after an intensity verb is the verb's particle, not less.
        ("push down a bit more", "wipe", 1.0),
        ("press down a little harder", "wipe", 1.0),
    ];
    assert_steps(&r, steps);
    // A style named beside the warning decides: the warning is like a verb.
    let ctx = context("wipe", true);
    let d = r.decide(&ctx, "press harder, it won't break");
    assert!(moved(&ctx, d.z, true) > 0.1, "{}", d.explanation);
    let d = r.decide(&ctx, "firmly, but don't scratch the table");
    assert!(moved(&ctx, d.z, true) > 0.3, "{}", d.explanation);
    // ... unless it is praised, or said of the thing handled, or asked for.
    for kept in ["it's nice and tight, keep it", "it's gentle, good", "that's firm, perfect"] {
        let task = if kept.contains("tight") { "fold" } else { "wipe" };
        let d = r.decide(&context(task, true), kept);
        assert_eq!(d.kind, DecisionKind::Unchanged, "{kept}: {}", d.explanation);
    }
    let ctx = context("wipe", true);
    let d = r.decide(&ctx, "gentle, it's delicate");
    assert!(moved(&ctx, d.z, true) < -0.3, "{}", d.explanation);
    let d = r.decide(&context("fold", true), "make it loose");
    assert_eq!(d.kind, DecisionKind::Absolute, "{}", d.explanation);
    // Work said to be done, or praise, asks for nothing.
    for done in ["no streaks left", "the stain is gone", "that's spot on", "keep it up", "keep up the good work"] {
        assert_eq!(r.decide(&ctx, done).kind, DecisionKind::Unchanged, "{done}");
    }
}

/// A level named after "than" or a preposition is where the step is measured from, not the
/// previous style: "a bit softer than the maximum" is just short of the firm end wherever the
/// robot is now. Amounts of an axis noun ("a lot of pressure") and hedged words ("firm-ish") are
/// levels; "up a notch" is a step of the setting, not a height.
#[test]
fn steps_from_a_named_level_and_amounts_of_the_axis_noun_are_levels() {
    let r = BuiltinReasoner::default();
    let (small, normal, large) = (0.12, 0.2, 0.35);
    let places: &[(&str, &str, f64)] = &[
        // After "than", with a comparative: from the level it names.
        ("a bit softer than the maximum", "wipe", 1.0 - small),
        ("a touch softer than the strongest setting", "wipe", 1.0 - small),
        ("slightly less than full pressure", "wipe", 1.0 - small),
        ("a little firmer than the minimum", "wipe", small),
        ("a bit more than the lightest setting", "wipe", small),
        ("softer than the hardest", "wipe", 1.0 - normal),
        ("much gentler than the firmest setting", "wipe", 1.0 - large),
        ("a little firmer than light pressure", "wipe", 0.5 - 0.5 * 0.7 + small),
        ("slightly looser than the tightest", "fold", 1.0 - small),
        ("a bit tighter than the loosest fold", "fold", small),
        // After a preposition: from that end, the preposition's way.
        ("one notch above the lightest", "wipe", small),
        ("just over the minimum", "wipe", small),
        ("a step down from the hardest", "wipe", 1.0 - normal),
        ("well below the maximum", "wipe", 1.0 - large),
        ("just under max", "wipe", 1.0 - small),
        ("slightly below full strength", "wipe", 1.0 - small),
        ("a little under the tightest", "fold", 1.0 - small),
        // On a height, "below" the highest is closer: firmer.
        ("a bit below the highest", "wipe", small),
        // Amounts of the axis noun.
        ("a lot of pressure", "wipe", 0.85),
        ("use lots of force", "wipe", 0.85),
        ("quite a lot of pressure", "wipe", 0.9),
        ("a fair amount of pressure", "wipe", 0.7),
        ("a little pressure", "wipe", 0.2),
        ("just a bit of pressure", "wipe", 0.2),
        ("a tiny bit of force", "wipe", 0.1),
        ("a lot of tension", "fold", 0.85),
        ("a little tension", "fold", 0.2),
        // An inverse noun turns it around; a negation reads the other side of the middle.
        ("a lot of slack", "fold", 0.15),
        ("a lot of clearance", "wipe", 0.15),
        ("not a lot of pressure", "wipe", 0.5 - 0.5 * 0.35),
        // Hedged levels: "-ish" and "on the … side" are "somewhat" (0.55 of the word's strength).
        ("lightish", "wipe", 0.5 - 0.5 * 0.7 * 0.55),
        ("firm-ish", "wipe", 0.5 + 0.5 * 0.7 * 0.55),
        ("on the firm side", "wipe", 0.5 + 0.5 * 0.7 * 0.55),
        ("on the softer side", "wipe", 0.5 - 0.5 * 0.7 * 0.55),
        ("tightish", "fold", 0.5 + 0.5 * 0.7 * 0.55),
        // Beside the middle, "low" and "high" are levels of the noun, not heights.
        ("low-medium pressure", "wipe", (0.15 + 0.5) / 2.0),
        ("high-medium pressure", "wipe", (0.85 + 0.5) / 2.0),
        // A share said in words is read on past "percent" like one said with "%".
        ("40 percent of full pressure", "wipe", 0.4),
        ("use 40 percent of max pressure", "wipe", 0.4),
        // A style said not to be wanted does not count beside the one that is.
        ("not firm, gentle", "wipe", 0.15),
        ("gentle instead of firm", "wipe", 0.15),
        ("rather than hard, go soft", "wipe", 0.15),
        ("firm, not gentle", "wipe", 0.85),
        ("tight rather than loose", "fold", 0.85),
        // A likeness asked for is a request, not a description of what it does now.
        ("like you're scrubbing a burnt pan", "wipe", 0.5 + 0.5 * 0.75),
        // "above the middle" as "above average".
        ("a bit above the middle", "wipe", 0.5 + 0.5 * 0.33),
        ("below the middle", "fold", 0.5 - 0.5 * 0.33),
        // The axis's own noun before a whole number is a level out of 10, like "level 3".
        ("pressure 9", "wipe", 0.9),
        ("tension 3", "fold", 0.3),
    ];
    assert_lands(&r, places);
    // What names no level stays relative to the previous style, and steps are not amounts.
    let steps: &[(&str, &str, f64)] = &[
        ("a bit softer than before", "wipe", -1.0),
        ("firmer than that", "wipe", 1.0),
        ("lighter than last time", "wipe", -1.0),
        ("tighter than it is now", "fold", 1.0),
        ("a little more pressure", "wipe", 1.0),
        ("a lot less tension", "fold", -1.0),
        ("too little pressure", "wipe", 1.0),
        // A step of the setting, not a height; halving and doubling what it is now.
        ("up a notch", "wipe", 1.0),
        ("down a notch", "wipe", -1.0),
        ("up one level", "wipe", 1.0),
        ("one level up", "wipe", 1.0),
        ("halve the pressure", "wipe", -1.0),
        ("halve it", "wipe", -1.0),
        ("double it", "wipe", 1.0),
        ("triple the tension", "fold", 1.0),
        // Words of step size are not pole words, whatever WordNet relates them to.
        ("noticeably firmer", "wipe", 1.0),
        ("considerably looser", "fold", -1.0),
        ("knock it down a peg", "wipe", -1.0),
        // "more/less like …": toward or away from that word's style.
        ("more like dusting", "wipe", -1.0),
        ("less like scrubbing", "wipe", -1.0),
        ("less like scrubbing, more like dusting", "wipe", -1.0),
        ("more like scrubbing", "wipe", 1.0),
    ];
    assert_steps(&r, steps);
    // "two notches firmer": that many small steps (12 % each), from the previous style.
    for (prompt, task, want) in [
        ("two notches firmer", "wipe", 0.24),
        ("three steps looser", "fold", -0.36),
        ("2 clicks lighter", "wipe", -0.24),
        // Counted in words, or with "more" between ("a couple of notches" was one normal step).
        ("a couple of notches firmer", "wipe", 0.24),
        ("a few notches looser", "fold", -0.36),
        ("2 more notches", "wipe", 0.24),
        // "back a notch": a small step toward less (was a repeat of the last step).
        ("back a notch", "wipe", -0.12),
        ("ok, back one notch", "fold", -0.12),
    ] {
        let ctx = context(task, true);
        let d = r.decide(&ctx, prompt);
        assert!((moved(&ctx, d.z, true) - want).abs() < 1e-9, "{prompt}: {}", d.explanation);
        assert_eq!(d.kind, DecisionKind::Relative, "{prompt}");
    }
    // Words after a preposition that name no end are not a level.
    let ctx = context("wipe", true);
    let d = r.decide(&ctx, "go over it gently");
    assert!((moved(&ctx, d.z, true) + 0.35).abs() < 0.02, "{}", d.explanation);
    let d = r.decide(&ctx, "wipe over the table firmly");
    assert!((moved(&ctx, d.z, true) - 0.35).abs() < 0.02, "{}", d.explanation);
}

/// Ordinals of the extreme styles, a number said alone, phrases that keep the style, words said
/// twice for emphasis, "kind of" and "-ish" on a level word.
#[test]
fn ordinals_numbers_settings_keeping_and_emphasis_mean_what_a_person_means() {
    let r = BuiltinReasoner::default();
    let (normal, large) = (0.2, 0.35);
    let places: &[(&str, &str, f64)] = &[
        // An ordinal before a superlative: that many normal steps in from the end.
        ("the second firmest", "wipe", 1.0 - normal),
        ("second-lightest pressure", "wipe", normal),
        ("the third hardest", "wipe", 1.0 - 2.0 * normal),
        ("the second most gentle", "wipe", normal),
        ("2nd loosest", "fold", normal),
        // A number alone: a decimal from 0 to 1 is a share, a whole number up to 10 a dial's
        // setting, up to 100 a percentage.
        ("8", "wipe", 0.8),
        ("set it to 4", "wipe", 0.4),
        ("try 35", "wipe", 0.35),
        ("0.25", "wipe", 0.25),
        ("seven", "fold", 0.7),
        // "kind of", "sorta": hedges like "kinda"; "-ish" on a level word of a noun.
        ("kind of firm", "wipe", 0.5 + 0.5 * 0.7 * 0.6),
        ("sorta loose", "fold", 0.5 - 0.5 * 0.7 * 0.6),
        ("high-ish pressure", "wipe", 0.5 + 0.5 * 0.7 * 0.55),
        ("lowish tension", "fold", 0.5 - 0.5 * 0.7 * 0.55),
        // Settings as a form or a control panel writes them.
        ("intensity: high", "wipe", 0.85),
        ("pressure: low", "wipe", 0.15),
        ("tension: low", "fold", 0.15),
        ("set the intensity to 0.8", "wipe", 0.8),
        ("position 0.75", "fold", 0.75),
        ("pressure at 6", "wipe", 0.6),
        ("move the slider to 80%", "wipe", 0.8),
        ("turn the knob to 3", "wipe", 0.3),
        ("the top of the range", "wipe", 1.0),
        ("bottom of the scale", "fold", 0.0),
    ];
    assert_lands(&r, places);
    // The noun of a pole word is an axis noun ("increase stiffness"); "normal force" after a
    // change is the physical term, not the middle.
    let steps: &[(&str, &str, f64)] = &[
        ("increase stiffness", "wipe", 1.0),
        ("reduce the stiffness", "wipe", -1.0),
        ("lower the roughness", "wipe", -1.0),
        ("increase the normal force", "wipe", 1.0),
        ("less normal load", "wipe", -1.0),
        ("raise the tautness a bit", "fold", 1.0),
        // Spellings of chat: "too" written "to" or "2" after what it does now; "lesser".
        ("its to hard", "wipe", -1.0),
        ("u r pressing 2 hard", "wipe", -1.0),
        ("thats to loose", "fold", 1.0),
        ("press lesser", "wipe", -1.0),
        ("you are pressing way to hard", "wipe", -1.0),
    ];
    assert_steps(&r, steps);
    // ... but "to" after a verb of setting is the preposition; "lite", "med" are words of a level.
    assert_lands(
        &r,
        &[
            ("set it to soft", "wipe", 0.15),
            ("switch to tight", "fold", 0.85),
            ("lite pressure", "wipe", 0.15),
            ("med pressure", "wipe", 0.5),
        ],
    );
    // A number alone that is past every scale, or with other words, is not a level.
    for prompt in ["250", "3 strokes", "4.5"] {
        let d = r.decide(&context("wipe", true), prompt);
        assert_ne!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
    }
    // Phrases that keep the style, even after a change ("keep doing that" repeats no step) — but
    // a style named beside one still counts.
    // ("up to you", "your call": the style is left as it is; "up" was read as a height.)
    for prompt in [
        "carry on",
        "as you were",
        "leave it as is",
        "keep doing that",
        "spot on",
        "stick with that",
        "up to you",
        "your call",
    ] {
        let mut after_a_change = context("fold", false);
        let first = r.decide(&after_a_change, "a lot tighter");
        after_a_change.record("a lot tighter", first);
        for ctx in [context("wipe", true), after_a_change] {
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
            assert_eq!(d.z, ctx.current(), "{prompt}");
        }
    }
    let ctx = context("wipe", true);
    let d = r.decide(&ctx, "carry on, but a bit softer");
    assert!(moved(&ctx, d.z, true) < -0.1 && d.kind == DecisionKind::Relative, "{}", d.explanation);
    // A comparative said twice is a large step; said once, a normal one.
    for (prompt, task, want) in [
        ("harder, harder!", "wipe", large),
        ("looser... looser", "fold", -large),
        ("more more more", "wipe", large),
        ("harder!", "wipe", normal),
        ("a bit softer, softer", "wipe", -0.12),
    ] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert!((moved(&ctx, d.z, intense_at_max) - want).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
}

/// The latent written out, signed numbers, parts of the range, losing contact, "chill".
#[test]
fn latent_values_signed_numbers_parts_of_the_range_and_lost_contact_mean_what_a_person_means() {
    let r = BuiltinReasoner::default();
    // "z = 0.3": the policy's z itself, in either orientation; past the range, clamped and said.
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for (prompt, z) in [("z = 0.3", 0.3), ("z=-0.45", -0.45), ("set z to -0.2", -0.2), ("latent 0.6", 0.6)] {
            let d = r.decide(&ctx, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Absolute, z), "{prompt}: {}", d.explanation);
        }
        let d = r.decide(&ctx, "z = (0.3, -0.2)");
        assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, ctx.current()), "{}", d.explanation);
        let d = r.decide(&ctx, "z: 3");
        assert_eq!(d.z, 1.0, "{}", d.explanation);
        assert!(d.explanation.contains("clamped"), "{}", d.explanation);
    }
    // On a calibrated axis the conversation still hands the policy the z that was written.
    let calibrated = context("wipe", true)
        .with_calibration(Some(reason::Calibration::new(vec![-1.0, -0.5, 1.0], vec![0.0, 0.5, 1.0]).expect("map")))
        .expect("context");
    let mut conv = reason::Conversation::new(calibrated);
    let d = conv.ask(&r, "z = 0.25");
    assert!((d.z - 0.25).abs() < 1e-9, "{}: {}", d.z, d.explanation);
    // A signed whole number alone is notches on a dial; any other negative number is no level.
    for (prompt, notches) in [("+1", 1.0), ("-1", -1.0), ("-3", -3.0), ("+2", 2.0)] {
        for intense_at_max in [true, false] {
            let ctx = context("fold", intense_at_max);
            let d = r.decide(&ctx, prompt);
            let m = moved(&ctx, d.z, intense_at_max);
            assert!((m - 0.12 * notches).abs() < 1e-9, "{prompt}: moved {m:+.3}: {}", d.explanation);
        }
    }
    for prompt in ["-0.5", "-11", "set it to -3"] {
        let ctx = context("wipe", true);
        let d = r.decide(&ctx, prompt);
        assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, ctx.current()), "{prompt}: {}", d.explanation);
        assert!(d.explanation.contains("negative"), "{prompt}: {}", d.explanation);
    }
    // ... while a span and a rating keep their hyphen.
    assert_lands(&r, &[("2 on a 1-5 scale", "wipe", 0.25)]);
    // Parts of the range: the middle of that part; an inverse noun turns it around.
    assert_lands(
        &r,
        &[
            ("the upper third", "wipe", 5.0 / 6.0),
            ("lower third of the range", "fold", 1.0 / 6.0),
            ("somewhere in the bottom quarter", "wipe", 0.125),
            ("top quarter of the height range", "wipe", 0.125),
            ("the middle third", "fold", 0.5),
            ("in the upper half of the pressure range", "wipe", 0.75),
            ("near the top of the range", "wipe", 0.9),
        ],
    );
    // ... but a part of the cloth or table is a place, not a part of the range.
    for (prompt, task, part) in
        [("fold the top half over", "fold", "75.0%"), ("wipe the lower half of the table", "wipe", "25.0%")]
    {
        let d = r.decide(&context(task, true), prompt);
        assert!(!d.explanation.contains(part), "{prompt}: {}", d.explanation);
    }
    // Losing contact asks for more; "don't lose contact" too; "chill" for less.
    let steps = &[
        ("its not even touching the table", "wipe", 1.0),
        ("the cloth isnt touching", "wipe", 1.0),
        ("it keeps lifting off", "wipe", 1.0),
        ("you're losing contact", "wipe", 1.0),
        ("don't lose contact", "wipe", 1.0),
        ("chill", "wipe", -1.0),
        ("chill a bit", "fold", -1.0),
    ];
    assert_steps(&r, steps);
}

/// "back to the start", "like the first one": an earlier style of the conversation by its place;
/// saying the robot is not doing what a verb names asks for it; an amount before a comparative is
/// its degree.
#[test]
fn earlier_styles_by_their_place_and_what_the_robot_is_not_doing() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let start = conv.current_z();
        let none = conv.ask(&r, "like the first one");
        assert_eq!((none.kind, none.z), (DecisionKind::Unchanged, start), "{}", none.explanation);
        let firm = conv.ask(&r, "wipe firmly").z;
        let light = conv.ask(&r, "a bit lighter").z;
        conv.ask(&r, "perfect");
        assert!(firm != light && firm != start && light != start);
        for (prompt, want) in [
            ("go back to the first one", firm),
            ("back to the start", start),
            ("the second style", light),
            ("same as the beginning", start),
            ("like the 1st try", firm),
            ("reset", start),
        ] {
            let d = conv.ask(&r, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Absolute, want), "{prompt}: {}", d.explanation);
        }
        // A step from an earlier style, or that style by likeness.
        let d = conv.ask(&r, "a bit softer than the first one");
        let ctx = &conv.context;
        assert!(
            (moved(ctx, d.z, intense_at_max) - (moved(ctx, firm, intense_at_max) - 0.12)).abs() < 1e-9,
            "{}",
            d.explanation
        );
        let d = conv.ask(&r, "as light as the second one");
        assert_eq!((d.kind, d.z), (DecisionKind::Absolute, light), "{}", d.explanation);
        let before = conv.current_z();
        let d = conv.ask(&r, "the fifth one");
        assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, before), "{}", d.explanation);
        // A style named beside the place wins: "the first firmness" is no recall, and a start
        // of a stroke is no start of the conversation.
        let d = conv.ask(&r, "at the start of each stroke press harder");
        assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
    }
    let steps = &[
        ("you're not pressing at all", "wipe", 1.0),
        ("are you even pressing?", "wipe", 1.0),
        ("you arent pressing", "wipe", 1.0),
        ("it isnt even scrubbing", "wipe", 1.0),
        ("it's sagging in the middle", "fold", 1.0),
        ("more give", "fold", -1.0),
        ("a little less give", "fold", 1.0),
        ("it's all wrinkled", "fold", 1.0),
        ("the fabric is straining", "fold", -1.0),
        // An axis noun mistyped is still the noun ("higher presure" is no height), and an
        // exclamation about the style is a complaint.
        ("higher presure", "wipe", 1.0),
        ("less tensoin", "fold", -1.0),
        ("what a weak wipe", "wipe", 1.0),
        ("so gentle", "wipe", 1.0),
        ("such a loose fold", "fold", 1.0),
        ("be more compliant", "wipe", -1.0),
        ("more compliance", "wipe", -1.0),
        ("shallower", "wipe", -1.0),
        ("press a smidgen harder", "wipe", 1.0),
        // A condition after "unless" says what not to do it for.
        ("softer unless it's already soft", "wipe", -1.0),
        // Likenesses of something fragile.
        ("as if the table were made of glass", "wipe", -1.0),
        ("pretend it's a baby's skin", "wipe", -1.0),
        ("like walking on eggshells", "fold", -1.0),
        ("tighter unless it is already tight", "fold", 1.0),
        ("a dash looser", "fold", -1.0),
    ];
    assert_steps(&r, steps);
    for (prompt, task) in [("press a smidgen harder", "wipe"), ("a dash looser", "fold")] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert!((moved(&ctx, d.z, intense_at_max).abs() - 0.12).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
    assert_lands(
        &r,
        &[
            ("don't press at all", "wipe", 0.0),
            ("a smidgen of pressure", "wipe", 0.15),
            ("somewhere in the middle", "fold", 0.5),
        ],
    );
}

/// A bound that includes its level asks for that level; "anything but" negates; a span of two
/// numbers is its middle.
#[test]
fn bounds_and_spans_mean_what_a_person_means() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("no more than medium", "wipe", 0.5),
            ("at most medium pressure", "wipe", 0.5),
            ("at least medium", "fold", 0.5),
            ("no less than 70%", "wipe", 0.7),
            ("not more than half", "fold", 0.5),
            ("somewhere between 60 and 70 percent", "wipe", 0.65),
            ("between 0.3 and 0.5", "fold", 0.4),
            ("between 6 and 7", "wipe", 0.65),
            ("between 60% and 80%", "fold", 0.7),
            // ("less than half" is still a step under it.)
            ("less than half", "wipe", 0.38),
            // Settings as a panel writes them.
            ("firmness level: high", "wipe", 0.85),
            ("intensity 70", "wipe", 0.7),
            ("set intensity=0.2", "fold", 0.2),
        ],
    );
    assert_steps(&r, &[("pressure ↑", "wipe", 1.0), ("tension ↓", "fold", -1.0), ("height ↑", "wipe", -1.0)]);
    for (prompt, task, side) in [("anything but gentle", "wipe", 1.0), ("anything but tight", "fold", -1.0)] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert!(moved(&ctx, d.z, intense_at_max) * side > 0.1, "{prompt}: {}", d.explanation);
        }
    }
    // A question about how the style is now keeps it; one that suggests a change, or
    // complains, asks for it.
    for prompt in
        ["how firm is it now?", "is this the firmest?", "are you pressing hard?", "what pressure are you using"]
    {
        let ctx = context("wipe", true);
        let d = r.decide(&ctx, prompt);
        assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, ctx.current()), "{prompt}: {}", d.explanation);
        assert!(d.explanation.contains("a question"), "{prompt}: {}", d.explanation);
    }
    assert_steps(
        &r,
        &[("how about firmer?", "wipe", 1.0), ("is it too tight?", "fold", -1.0), ("do it harder", "wipe", 1.0)],
    );
    // A share said as a change is a step of that size; past 100 %, the end.
    for (prompt, task, want) in [
        ("up 10%", "wipe", 0.1),
        ("add 5%", "fold", 0.05),
        ("-10%", "wipe", -0.1),
        ("+20%", "fold", 0.2),
        ("down 20%", "wipe", -0.2),
    ] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            let m = moved(&ctx, d.z, intense_at_max);
            assert!(
                (m - want).abs() < 1e-9 && d.kind == DecisionKind::Relative,
                "{prompt}: moved {m:+.3}: {}",
                d.explanation
            );
        }
    }
    assert_lands(&r, &[("give it 110%", "wipe", 1.0)]);
    // A span of something else is no level.
    let d = r.decide(&context("wipe", true), "wipe between 2 and 3 times");
    assert_ne!(d.kind, DecisionKind::Absolute, "{}", d.explanation);
    // With the style's measured values, a span of values is its middle value: 8 cm is 70 % of the
    // way from 0.15 m to 0.05 m.
    let ctx = StyleContext::new("wipe", -1.0, 1.0, "light", "firm")
        .expect("context")
        .with_values(Some(reason::EndValues { name: "height".into(), unit: "m".into(), at_min: 0.15, at_max: 0.05 }));
    for prompt in ["between 7 and 9 cm", "between 0.07 and 0.09"] {
        let d = r.decide(&ctx, prompt);
        assert!((d.z - 0.4).abs() < 1e-9, "{prompt}: {}", d.explanation);
    }
}

/// The middle said as a phrase ("something in between", "split the difference") is the middle,
/// from wherever the style is; "not in between" does not ask for it.
#[test]
fn the_middle_said_as_a_phrase_is_the_middle() {
    let r = BuiltinReasoner::default();
    let cases: Vec<(&str, &str, f64)> = [
        "something in between",
        "somewhere in between please",
        "an in-between pressure",
        "in between the two",
        "split the difference",
        "ok, let's meet in the middle",
    ]
    .into_iter()
    .flat_map(|p| [(p, "wipe", 0.5), (p, "fold", 0.5)])
    .collect();
    assert_lands(&r, &cases);
    for intense_at_max in [true, false] {
        let ctx = context("fold", intense_at_max).with_previous(Some(0.9));
        let d = r.decide(&ctx, "hmm, something in between");
        assert!(d.z.abs() < 1e-9, "{}", d.explanation);
        let d = r.decide(&ctx, "not in between: tight");
        assert!(moved(&ctx, d.z, intense_at_max) > 0.2, "{}", d.explanation);
    }
    // Where the words name their ends, the phrase agrees with them.
    let d = r.decide(&context("wipe", true), "in between gentle and firm");
    assert!(d.z.abs() < 1e-9, "{}", d.explanation);
}

/// A step limited by what follows "but" is a small step ("more pressure but not too much" was
/// kept as a contradiction; "firmer, but not too firm" was a level, which from the firm end
/// moved the wrong way); a level said after a verb of change and "to" is that level ("increase
/// the pressure to medium" was 65 %, "reduce it to the minimum" 10 %); "turn the pressure all
/// the way down" is the gentle end (was 90 %: the particle was too far from the verb).
#[test]
fn limits_on_a_step_and_levels_after_to_mean_what_a_person_means() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (prompt, task, want) in [
            ("more pressure but not too much", "wipe", 1.0),
            ("firmer, but not too firm", "wipe", 1.0),
            ("softer but don't overdo it", "wipe", -1.0),
            ("harder, but only a little please", "wipe", 1.0),
            ("tighter but not by much", "fold", 1.0),
            ("looser, but not too loose", "fold", -1.0),
        ] {
            for from in [-0.8, 0.0, 0.8] {
                let ctx = context(task, intense_at_max).with_previous(Some(from));
                let d = r.decide(&ctx, prompt);
                let m = moved(&ctx, d.z, intense_at_max) - moved(&ctx, from, intense_at_max);
                assert_eq!(d.kind, DecisionKind::Relative, "{prompt} from {from}: {}", d.explanation);
                // a small step (12 % of the range), the asked way
                assert!(m * want > 0.05 && m.abs() < 0.15, "{prompt} from {from}: {m:+.3} {}", d.explanation);
            }
        }
        // A level so limited stays a level.
        let ctx = context("wipe", intense_at_max);
        let d = r.decide(&ctx, "firm but not too firm");
        assert_eq!(d.kind, DecisionKind::Absolute, "{}", d.explanation);
    }
    assert_lands(
        &r,
        &[
            ("increase the pressure to medium", "wipe", 0.5),
            ("lower the pressure to a moderate level", "wipe", 0.5),
            ("reduce it to the minimum", "wipe", 0.0),
            ("increase pressure to the max", "wipe", 1.0),
            ("turn it down to 30 percent", "wipe", 0.3),
            ("loosen it to a medium fold", "fold", 0.5),
            ("turn the pressure all the way down", "wipe", 0.0),
            ("turn the tension all the way up", "fold", 1.0),
        ],
    );
    // What something cannot bear is too much of it (were unread or a level).
    assert_steps(
        &r,
        &[
            ("it can't take that much pressure", "wipe", -1.0),
            ("the cloth won't handle so much force", "wipe", -1.0),
            ("it cannot take much more", "fold", -1.0),
            ("I can't stand how gentle it is", "wipe", 1.0),
            ("i cant bear how loose it is", "fold", 1.0),
            ("like wiping a baby's face", "wipe", -1.0),
        ],
    );
    // What follows "to" is not always a level: then the prompt is read whole.
    assert_steps(&r, &[("reduce the pressure to avoid scratches", "wipe", -1.0)]);
    assert_steps(&r, &[("increase the pressure to get the stain off", "wipe", 1.0)]);
}

/// Work left undone said with where it is ("there are crumbs on the table", "you missed a spot
/// on the corner") asks for more, as without the place (both were kept: "on" was read as "spot
/// on"), and so does a mess ("the fold is still messy"); "spot on" alone is still praise.
#[test]
fn work_left_undone_at_a_place_asks_for_more() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("there are crumbs on the table", "wipe", 1.0),
            ("it is still sticky on the left", "wipe", 1.0),
            ("you missed a spot on the corner", "wipe", 1.0),
            ("there's a spot on it", "wipe", 1.0),
            // A mess said of the result (were unread).
            ("the fold is still messy", "fold", 1.0),
            ("it's untidy", "fold", 1.0),
            ("the table is still messy", "wipe", 1.0),
        ],
    );
    for prompt in ["spot on", "that's spot on, thanks"] {
        let d = r.decide(&context("wipe", true), prompt);
        assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
    }
}

/// On a one-style latent of pressure or tightness, a prompt in another axis's words only
/// ("faster", "speed it up", "bigger strokes") keeps the style and says which axis it speaks of
/// ("speed it up" was a step toward gentle: "up" read as a height); beside a word of this axis,
/// that word counts.
#[test]
fn another_axis_words_on_a_one_style_latent_keep_it_and_say_so() {
    let r = BuiltinReasoner::default();
    for task in ["wipe", "fold"] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max).with_previous(Some(0.3));
            for (prompt, axis) in [
                ("faster", "speed"),
                ("speed it up", "speed"),
                ("slow it down a bit", "speed"),
                ("take your time", "speed"),
                ("more speed please", "speed"),
                ("bigger strokes", "size"),
                // An amount of the speed is no level of this style ("half" was 50 %).
                ("half speed", "speed"),
                ("at a medium pace", "speed"),
                ("normal speed", "speed"),
                ("50% speed", "speed"),
                // A set phrase of speed owns its "up" (was a step toward gentle).
                ("pick up the pace", "speed"),
            ] {
                let d = r.decide(&ctx, prompt);
                assert_eq!(d.kind, DecisionKind::Unchanged, "{task} {prompt}: {}", d.explanation);
                assert_eq!(d.z, 0.3, "{task} {prompt}");
                assert!(d.explanation.contains(&format!("speaks of {axis}")), "{task} {prompt}: {}", d.explanation);
            }
        }
    }
    assert_steps(&r, &[("faster and firmer", "wipe", 1.0), ("slower, and a bit looser", "fold", -1.0)]);
}

/// A prompt about this style and another axis ("firmer and at half speed", "firm pressure at a
/// moderate speed") on a one-style latent: the other axis's part is left out and said so, the
/// rest decides (the speed's level was averaged in: "firm pressure, moderate speed" was 68 %).
#[test]
fn another_axis_part_of_a_prompt_is_left_out_and_the_rest_decides() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("firm pressure, moderate speed", "wipe", 0.85),
            ("firm pressure at half speed", "wipe", 0.85),
            ("gentle pressure, medium pace", "wipe", 0.15),
            ("a light touch at a normal pace", "wipe", 0.15),
            ("fold it firmly, at a moderate speed", "fold", 0.85),
        ],
    );
    assert_steps(
        &r,
        &[
            ("firmer and at half speed", "wipe", 1.0),
            ("more speed and more pressure", "wipe", 1.0),
            ("go faster and harder", "wipe", 1.0),
            ("slow down and press less", "wipe", -1.0),
            ("a bit tighter, and a little faster", "fold", 1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let d = r.decide(&ctx, "firm pressure at half speed");
        assert!(
            d.explanation.contains("left out \"at half speed\"") && d.explanation.contains("speed"),
            "{}",
            d.explanation
        );
        // What is left must say something of this style: "wipe at half speed" is about speed alone.
        let d = r.decide(&ctx, "wipe at half speed");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
        assert!(d.explanation.contains("speaks of speed"), "{}", d.explanation);
    }
}

/// "wipe down the table", "clean it up", "fold it up tighter", "the cloth is bunching up": the
/// "up" or "down" of a verb that gives it no direction is not a height (each was a step, "fold
/// it up tighter" a contradiction); "turn it down", "go down a bit" keep theirs.
#[test]
fn the_particle_of_a_verb_without_direction_is_no_height() {
    let r = BuiltinReasoner::default();
    for task in ["wipe", "fold"] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            for prompt in [
                "wipe down the table",
                "give the table a wipe down",
                "the cloth is bunching up",
                "wrap it up",
                "line up the edges",
            ] {
                let d = r.decide(&ctx, prompt);
                assert_eq!(d.kind, DecisionKind::Unchanged, "{task} {prompt}: {}", d.explanation);
            }
        }
    }
    assert_steps(
        &r,
        &[
            ("fold it up tighter", "fold", 1.0),
            ("wipe it down harder", "wipe", 1.0),
            ("turn it down", "wipe", -1.0),
            ("go down a bit", "wipe", 1.0),
            ("scrunch it up less", "fold", -1.0),
            // "lift" is a raise and "back away" a retreat (both were unread).
            ("lift the wrist a little", "wipe", -1.0),
            ("back away from the table", "wipe", -1.0),
        ],
    );
    assert_lands(&r, &[("fold it up neatly", "fold", 0.725)]);
}

/// "the lightest setting plus a little", "max minus a bit", "medium plus": a small step from the
/// level named before "plus"/"minus" ("a lot": a large one); "a touch above the lowest setting"
/// goes up the setting, not up in height (was 12 % down from the lightest).
#[test]
fn plus_and_minus_a_level_and_above_the_lowest_setting() {
    let r = BuiltinReasoner::default();
    let cases: Vec<(&str, &str, f64)> = [
        ("the lightest setting plus a little", 0.12),
        ("the minimum plus a bit", 0.12),
        ("max minus a little", 0.88),
        ("medium plus", 0.62),
        ("medium minus", 0.38),
        ("a touch above the lowest setting", 0.12),
        ("one notch below the highest level", 0.88),
    ]
    .into_iter()
    .flat_map(|(p, at)| [(p, "wipe", at), (p, "fold", at)])
    .collect();
    assert_lands(&r, &cases);
    let ctx = context("wipe", true);
    assert!(r.decide(&ctx, "firm plus a lot").z > r.decide(&ctx, "firm plus a little").z);
    // On wiping's height, "above the lowest" is higher up: less firm than the firmest.
    assert_lands(&r, &[("a tad above the lowest", "wipe", 0.88)]);
}

/// "style 0.3", "set style to 0.7", "firmness 8": a style, level or firmness set to a number is
/// that share of the range, as "level 3" and "intensity 0.9" are ("style = 0.3" was unread; "set
/// style to 0.7" was 82 %: "set" read as a word related to firm).
#[test]
fn a_style_set_to_a_number_is_that_share() {
    let r = BuiltinReasoner::default();
    let cases: Vec<(&str, &str, f64)> = [
        ("set style to 0.7", 0.7),
        ("style = 0.3", 0.3),
        ("style 7", 0.7),
        ("firmness 8", 0.8),
        ("set level to 3", 0.3),
    ]
    .into_iter()
    .flat_map(|(p, at)| [(p, "wipe", at), (p, "fold", at)])
    .collect();
    assert_lands(&r, &cases);
    // "set" before an axis noun is the verb ("set pressure low" was 48 %: "set" read as firm).
    assert_lands(&r, &[("set pressure low", "wipe", 0.15), ("set tension high", "fold", 0.85)]);
}

/// "halfway between that and the firmest", "between the max and where it is now": the middle of
/// the current style and the level named (was the average of "halfway" and the level, 75 % from
/// anywhere).
#[test]
fn between_the_current_style_and_a_level_is_their_middle() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (from, prompt, level) in [
            (0.7, "halfway between that and the firmest", 1.0),
            (0.2, "somewhere between this and medium", 0.5),
            (0.4, "between the max and where it is now", 1.0),
            (0.9, "something between the current one and the lightest", 0.0),
            // ("how it is", "where we are": the current style too; were averaged with "halfway".)
            (0.6, "halfway between how it is and the firmest", 1.0),
            (0.6, "between where we are and the lightest", 0.0),
        ] {
            let ctx = context("wipe", intense_at_max);
            let at = |p: f64| ctx.z_min + ctx.range() * if intense_at_max { p } else { 1.0 - p };
            let d = r.decide(&ctx.clone().with_previous(Some(at(from))), prompt);
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
            assert!((d.z - at(0.5 * (from + level))).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
    // Between two levels is still their middle.
    let d = r.decide(&context("fold", true).with_previous(Some(0.8)), "between loose and tight");
    assert!(d.z.abs() < 1e-9, "{}", d.explanation);
}

/// Set phrases of effort and restraint (were unread): "go all out" is near the intense end, "go
/// nuts" a step up, "steady on", "rein it in", "take it down a notch" steps down; "a skosh", "a
/// pinch" are small steps.
#[test]
fn set_phrases_of_effort_and_restraint() {
    let r = BuiltinReasoner::default();
    assert_lands(&r, &[("go all out", "wipe", 0.85), ("go all out on the fold", "fold", 0.85)]);
    assert_steps(
        &r,
        &[
            ("go nuts", "wipe", 1.0),
            ("go wild on it", "fold", 1.0),
            ("steady on", "wipe", -1.0),
            ("rein it in", "fold", -1.0),
            ("take it down a notch", "wipe", -1.0),
            ("loosen your grip", "fold", -1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for (prompt, want) in [
            ("a skosh lighter", -1.0),
            ("a pinch more pressure", 1.0),
            ("let go a little", -1.0),
            ("relax your grip a bit", -1.0),
        ] {
            let m = moved(&ctx, r.decide(&ctx, prompt).z, intense_at_max);
            assert!(m * want > 0.05 && m.abs() < 0.15, "{prompt}: {m:+.3}");
        }
    }
}

/// "The last one" is the style now: "as tight as the last one", "like the last try", "same as the
/// last time" keep it (were levels: "as tight as the last one" was 85 % from anywhere), and
/// "tighter than the last one" is a step from it.
#[test]
fn the_last_one_is_the_style_now() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        conv.ask(&r, "a fairly loose fold");
        let now = conv.current_z();
        for prompt in ["as tight as the last one", "like the last try", "same as the last time"] {
            let d = conv.ask(&r, prompt);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
            assert_eq!(conv.current_z(), now, "{prompt}");
        }
        let d = conv.ask(&r, "tighter than the last one");
        let ctx = &conv.context;
        assert!(moved(ctx, d.z, intense_at_max) - moved(ctx, now, intense_at_max) > 0.1, "{}", d.explanation);
    }
}

/// "as firm as at the start": the style the conversation began with, and before any change the
/// style now (was the level "firm", 85 %).
#[test]
fn as_firm_as_at_the_start_is_the_first_style() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let start = conv.current_z();
        let d = conv.ask(&r, "as firm as at the start");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
        assert_eq!(conv.current_z(), start);
        conv.ask(&r, "much gentler");
        conv.ask(&r, "a bit gentler still");
        let d = conv.ask(&r, "as firm as at the beginning, please");
        assert_eq!(d.kind, DecisionKind::Absolute, "{}", d.explanation);
        assert!((conv.current_z() - start).abs() < 1e-9, "{}", d.explanation);
    }
}

/// Heights said in words ("eight cm", "seventy five millimetres", "half a centimetre"), a span
/// of whole numbers in a unit ("between 5 and 6 cm" is 5.5 cm, was read on a dial as 55 %), and
/// a height to stay at said with "up" ("keep the cloth 12 cm up", was a move of 12 cm).
#[test]
fn heights_in_words_spans_in_a_unit_and_heights_to_stay_at() {
    let r = BuiltinReasoner::default();
    // 0.15 m at z_min, 0.05 m at z_max: a height h is at z = -1 + 2 (0.15 - h) / 0.1.
    let ctx = StyleContext::new("wipe", -1.0, 1.0, "light", "firm")
        .expect("context")
        .with_values(Some(reason::EndValues { name: "height".into(), unit: "m".into(), at_min: 0.15, at_max: 0.05 }))
        .with_previous(Some(0.0));
    let z_of = |h: f64| -1.0 + 2.0 * (0.15 - h) / 0.1;
    for (prompt, height) in [
        ("eight cm", 0.08),
        ("seventy five millimetres", 0.075),
        ("ten centimeters above the table", 0.10),
        ("between 5 and 6 cm", 0.055),
        ("keep the cloth 12 cm up", 0.12),
        ("hold it 8 cm up please", 0.08),
    ] {
        let d = r.decide(&ctx, prompt);
        assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
        assert!((d.z - z_of(height)).abs() < 1e-9, "{prompt}: {}", d.explanation);
    }
    // From 0.10 m (z = 0): moves by a length said in words ("a centimetre" was a normal step).
    for (prompt, height) in [
        ("go down by half a centimetre", 0.095),
        ("two cm higher", 0.12),
        ("move it 2 cm up", 0.12),
        ("raise it by a centimetre", 0.11),
        ("lower it a centimetre", 0.09),
        ("a millimetre lower", 0.099),
    ] {
        let d = r.decide(&ctx, prompt);
        assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
        assert!((d.z - z_of(height)).abs() < 1e-9, "{prompt}: {}", d.explanation);
    }
    // A stretch of the surface or a move along it is no height (each went to an end of the
    // range); "2 cm of clearance" is one.
    for prompt in ["wipe 30 cm of the table", "move a centimetre to the left", "go 5 cm sideways"] {
        let d = r.decide(&ctx, prompt);
        assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
    }
    let d = r.decide(&ctx, "go 5 cm to the right and press harder");
    assert!(d.kind == DecisionKind::Relative && d.z > 0.1, "{}", d.explanation);
    let d = r.decide(&ctx, "leave 12 cm of clearance");
    assert!((d.z - z_of(0.12)).abs() < 1e-9, "{}", d.explanation);
}

/// "more like a 7", "more like 70%", "more like medium", "more like the first one": rather that
/// level or style (were "more" averaged with the level: 70 % and 65 %, or a step up from the
/// first style), and "like a 7" is the 7 (was unread); "more like dusting" is still a step toward
/// the style of the word after "like".
#[test]
fn more_like_a_level_is_that_level() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for (prompt, want) in
            [("more like a 7", 0.2), ("like a 7", 0.2), ("more like 70%", 0.2), ("more like medium", 0.0)]
        {
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
            assert!((moved(&ctx, d.z, intense_at_max) - want).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let first = conv.ask(&r, "gently").z;
        conv.ask(&r, "much firmer");
        let d = conv.ask(&r, "more like the first one");
        assert!((d.z - first).abs() < 1e-9, "{}", d.explanation);
        let d = r.decide(&ctx, "more like dusting");
        assert!(d.kind == DecisionKind::Relative && moved(&ctx, d.z, intense_at_max) < -0.1, "{}", d.explanation);
    }
}

/// Words of approximation name no direction: "more or less firm" is firm (was kept as asking for
/// both more and less), "roughly 60%" is 60 % and "roughly medium" the middle (were 75 % and
/// 70 %: "roughly" read as rough); "wipe roughly" is still rough.
#[test]
fn words_of_approximation_name_no_direction() {
    let r = BuiltinReasoner::default();
    let cases: Vec<(&str, &str, f64)> = [
        ("more or less medium", 0.5),
        ("roughly 60%", 0.6),
        ("roughly medium", 0.5),
        ("approximately a third", 1.0 / 3.0),
        ("roughly half", 0.5),
    ]
    .into_iter()
    .flat_map(|(p, at)| [(p, "wipe", at), (p, "fold", at)])
    .collect();
    assert_lands(&r, &cases);
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let firm = r.decide(&ctx, "firm").z;
        for prompt in ["more or less firm", "firm, more or less", "roughly firm"] {
            let d = r.decide(&ctx, prompt);
            assert!((d.z - firm).abs() < 1e-9 && d.kind == DecisionKind::Absolute, "{prompt}: {}", d.explanation);
        }
        assert!(moved(&ctx, r.decide(&ctx, "wipe roughly").z, intense_at_max) > 0.3);
    }
}

/// "the one before that", "like it was two steps ago": the style before the last change, or
/// before that many (both were unread).
#[test]
fn the_one_before_and_steps_ago_are_earlier_styles() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let medium = conv.ask(&r, "medium pressure").z;
        let first = conv.ask(&r, "firmer").z;
        conv.ask(&r, "firmer");
        let d = conv.ask(&r, "the one before that");
        assert!((d.z - first).abs() < 1e-9 && d.kind == DecisionKind::Absolute, "{}", d.explanation);
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        conv.ask(&r, "medium pressure");
        conv.ask(&r, "a bit softer");
        conv.ask(&r, "a bit softer");
        for prompt in ["like it was two steps ago", "as it was 2 turns ago"] {
            let mut c = conv.clone();
            let d = c.ask(&r, prompt);
            assert!((d.z - medium).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
}

/// "undo that", "go back to how it was": the style before the last change; twice, the one before
/// that; with nothing to take back, the style stays. A prompt that names a style is not an undo.
#[test]
fn undo_goes_back_one_change_at_a_time() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let start = conv.current_z();
        let none = conv.ask(&r, "undo that");
        assert_eq!((none.kind, none.z), (DecisionKind::Unchanged, start), "{}", none.explanation);
        let firm = conv.ask(&r, "wipe firmly").z;
        let light = conv.ask(&r, "much lighter").z;
        assert_ne!(firm, light);
        let back = conv.ask(&r, "go back to how it was");
        assert_eq!(back.z, firm, "{}", back.explanation);
        assert_eq!(back.rule.as_deref(), Some("undo the last change"));
        assert_eq!(conv.ask(&r, "undo").z, start, "a second undo takes the first change back too");
        let named = conv.ask(&r, "go back to a firm wipe");
        assert!(moved(&conv.context, named.z, intense_at_max) > 0.2, "{}", named.explanation);
    }
    // "Undo twice", "go back two steps": that many changes at once, counted like as many undos.
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        let start = conv.current_z();
        let a = conv.ask(&r, "a bit tighter").z;
        let b = conv.ask(&r, "tighter").z;
        conv.ask(&r, "much looser");
        assert_eq!(conv.ask(&r, "undo twice").z, a);
        let c = conv.ask(&r, "a touch looser").z;
        assert_ne!(c, a);
        // The two taken back stay taken back: two more go back past them.
        let d = conv.ask(&r, "go back two steps");
        assert_eq!(d.z, start, "{}", d.explanation);
        assert!(d.explanation.contains("last 2 changes"), "{}", d.explanation);
        assert_ne!(b, start);
        // More than the history holds: as far as it goes.
        let mut short = reason::Conversation::new(context("fold", intense_at_max));
        short.ask(&r, "tighter");
        assert_eq!(short.ask(&r, "undo the last 5 changes").z, start);
    }
}

/// "again", "repeat", "two more times", "again x2": the last step once more, or that many
/// times; with no step to repeat, the style stays and the reply says why.
#[test]
fn repeats_count_their_times() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let start = conv.current_z();
        conv.ask(&r, "as firm as possible");
        assert_ne!(conv.current_z(), start);
        // ("do it three times", "twice more" were a question and a step of "more").
        for (prompt, times) in [
            ("repeat", 1.0),
            ("two more times", 2.0),
            ("again x2", 2.0),
            ("do it three times", 3.0),
            ("twice more", 2.0),
        ] {
            conv.ask(&r, "medium pressure");
            let from = conv.current_z();
            let step = conv.ask(&r, "a tiny bit softer").z - from;
            let before = conv.current_z();
            let d = conv.ask(&r, prompt);
            assert!((d.z - (before + times * step)).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        conv.ask(&r, "firm");
        let d = conv.ask(&r, "again");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
        assert!(d.explanation.contains("no step to repeat"), "{}", d.explanation);
        // Strokes are no style; "three times as hard" is a comparison, a large step.
        conv.ask(&r, "medium pressure");
        conv.ask(&r, "a bit firmer");
        let before = conv.current_z();
        assert_eq!(conv.ask(&r, "wipe it 3 times").z, before);
        let ctx = &conv.context;
        let d = r.decide(ctx, "three times as hard");
        assert!(
            (moved(ctx, d.z, intense_at_max) - moved(ctx, before, intense_at_max) - 0.35).abs() < 1e-9,
            "{}",
            d.explanation
        );
    }
}

/// "the opposite", "no, the other way": after a step, a correction of its direction — the same
/// step from where it started, the other way (an undo is "undo"); after an absolute style, that
/// style mirrored about the middle of the range; with no style yet, nothing.
#[test]
fn the_opposite_corrects_the_last_step_or_mirrors_the_style() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max).with_previous(None));
        let none = conv.ask(&r, "the opposite");
        assert_eq!(none.kind, DecisionKind::Unchanged, "{}", none.explanation);
        let firm = conv.ask(&r, "wipe very firmly").z;
        let mirrored = conv.ask(&r, "now the opposite");
        let ctx = &conv.context;
        assert_eq!(mirrored.kind, DecisionKind::Absolute, "{}", mirrored.explanation);
        assert!((moved(ctx, mirrored.z, intense_at_max) + moved(ctx, firm, intense_at_max)).abs() < 1e-9);
        conv.ask(&r, "medium pressure");
        let before = conv.current_z();
        let step = conv.ask(&r, "a bit firmer").z - before;
        let back = conv.ask(&r, "do the opposite");
        assert_eq!(back.kind, DecisionKind::Relative, "{}", back.explanation);
        assert!(step.abs() > 0.0 && (back.z - (before - step)).abs() < 1e-9, "{}", back.explanation);
        // Said again, the direction turns back: the same step from the same start.
        let other = conv.ask(&r, "no, the other way");
        assert!((other.z - (before + step)).abs() < 1e-9, "{}", other.explanation);
        // "again" after a correction repeats the corrected step.
        let again = conv.ask(&r, "again");
        assert!((again.z - (before + 2.0 * step)).abs() < 1e-9, "{}", again.explanation);
        // Other ways to say it: each from a new start.
        for prompt in ["wrong direction", "the other direction", "not that way", "backwards", "wrong way"] {
            conv.ask(&r, "medium pressure");
            let before = conv.current_z();
            let softer = conv.ask(&r, "a bit softer").z;
            let d = conv.ask(&r, prompt);
            assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
            assert!(softer != before, "{prompt}");
            assert!((d.z - (2.0 * before - softer)).abs() < 1e-9, "{prompt}: {}", d.explanation);
            // Undo takes back the correction, to the step it corrected.
            let undone = conv.ask(&r, "undo");
            assert!((undone.z - softer).abs() < 1e-9, "{prompt}: {}", undone.explanation);
        }
        // "wrong way, softer": the direction said, not a large step ("way softer").
        let ctx = context("wipe", intense_at_max);
        let d = r.decide(&ctx, "wrong way, softer");
        assert!((moved(&ctx, d.z, intense_at_max) + 0.2).abs() < 1e-9, "{}", d.explanation);
    }
}

/// A toy embedder: bag-of-words vectors over a fixed vocabulary (no model), in which "grandma"
/// sits with the firm label's words; enough to check the fallback's rule: a clear margin steps
/// toward the closer label, an unclear one keeps the style.
struct Toy;
impl Embedder for Toy {
    fn embed(&self, text: &str) -> Result<Vec<f32>, String> {
        let dims: [&[&str]; 3] = [&["grandma", "hard", "scrubbing"], &["feather", "touch"], &["wipe"]];
        let t = text.to_lowercase();
        Ok(dims.iter().map(|ws| ws.iter().filter(|w| t.contains(*w)).count() as f32).chain([0.1]).collect())
    }
    fn name(&self) -> String {
        "toy".into()
    }
}

#[test]
fn prompts_with_no_known_word_fall_back_to_text_similarity_or_say_what_was_not_understood() {
    let r = BuiltinReasoner::default().with_fallback(std::sync::Arc::new(Toy));
    let ctx = StyleContext::new("wipe", 0.0, 1.0, "feather touch", "hard scrubbing").unwrap().with_previous(Some(0.5));
    // "grandma" is no word of the lexicon's; the toy embedding puts it next to the firm label.
    let d = r.decide(&ctx, "the way grandma does it");
    assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
    assert!(d.z > 0.5, "{}", d.explanation);
    assert_eq!(d.rule.as_deref(), Some("text similarity to the end labels"));
    let d = r.decide(&ctx, "qwerty zxcv");
    assert_eq!(d.kind, DecisionKind::Unchanged);
    assert!(d.explanation.contains("qwerty zxcv") && d.explanation.contains("about as close"), "{}", d.explanation);
    // Without an embedder the same prompt is unchanged, and says so.
    let d = BuiltinReasoner::default().decide(&ctx, "the way grandma does it");
    assert_eq!(d.kind, DecisionKind::Unchanged);
    assert!(d.explanation.contains("found no style words"), "{}", d.explanation);
}

#[derive(serde::Deserialize)]
struct Generated {
    prompt: String,
    task: String,
    word: String,
    #[serde(default)]
    direction: Option<String>,
    #[serde(default)]
    end: Option<String>,
}

#[test]
fn generalisation_set_from_wordnet_relations() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/prompts/generalisation.jsonl"))
        .expect("prompts/generalisation.jsonl (scripts/wordnet_poles.py --generalisation)");
    let lines: Vec<Generated> = text.lines().map(|l| serde_json::from_str(l).expect("a line")).collect();
    assert!(lines.len() > 1000, "{} prompts", lines.len());
    let r = BuiltinReasoner::default();
    let (mut rel, mut right, mut unchanged, mut abs, mut abs_err) = (0usize, 0usize, Vec::new(), 0usize, 0.0f64);
    let mut wrong = Vec::new();
    for g in &lines {
        for intense_at_max in [true, false] {
            let ctx = context(&g.task, intense_at_max);
            let d = r.decide(&ctx, &g.prompt);
            let m = moved(&ctx, d.z, intense_at_max);
            if d.kind == DecisionKind::Unchanged {
                unchanged.push(format!("{} ({})", g.prompt, g.word));
            }
            if let Some(dir) = &g.direction {
                rel += 1;
                let want = if dir == "up" { 1.0 } else { -1.0 };
                if m * want > 0.0 {
                    right += 1;
                } else {
                    wrong.push(format!("{}: {} [{}]", g.task, g.prompt, d.explanation));
                }
            }
            if let Some(end) = &g.end {
                abs += 1;
                abs_err += (m + 0.5 - if end == "high" { 1.0 } else { 0.0 }).abs();
            }
        }
    }
    let rate = right as f64 / rel as f64;
    let mean_abs = abs_err / abs.max(1) as f64;
    println!(
        "generalisation set: {} prompts; relative right {:.1} % of {rel}; absolute ('as … as possible') mean error {:.1} % of the range over {abs}; unchanged {}",
        lines.len(),
        rate * 100.0,
        mean_abs * 100.0,
        unchanged.len()
    );
    for w in wrong.iter().take(25) {
        println!("  wrong: {w}");
    }
    assert!(unchanged.is_empty(), "unchanged: {:?}", &unchanged[..unchanged.len().min(20)]);
    assert!(rate >= 0.95, "relative prompts right in direction: {:.1} %", rate * 100.0);
}

/// A one-style checkpoint whose end labels speak of speed ("move slowly" / "move quickly", as a
/// dataset recorded elsewhere may name its styles) is read with the speed words: "a bit faster"
/// steps toward the quick end, "as slowly as possible" is the slow end, whichever end of the
/// range holds which. Likewise the size of a motion; and where the labels name no intensity,
/// "up" is more of it, not a height.
#[test]
fn a_one_style_latent_labelled_by_speed_is_read_with_the_speed_words() {
    let r = BuiltinReasoner::default();
    let labelled = [
        ("draw small circles", "draw large circles", "bigger", 0.7),
        ("draw small circles", "draw large circles", "a bit smaller", 0.38),
        ("draw small circles", "draw large circles", "less big", 0.3),
        ("draw small circles", "draw large circles", "huge", 0.95),
        ("pour a little water", "pour a lot of water", "fill it up", 0.85),
        ("pour a little water", "pour a lot of water", "fill it all the way up", 1.0),
        ("pour a little water", "pour a lot of water", "turn it all the way down", 0.0),
        ("pour a little water", "pour a lot of water", "just a splash", 0.15),
        ("pour a little water", "pour a lot of water", "fill it to the top", 0.85),
        ("pour a little water", "pour a lot of water", "only a few drops", 0.15),
        // With intensity labels: "all the way down" is the lowest height, the firm end; "turn it
        // all the way down" the lowest level.
        ("gently wipe with a light touch", "wipe with firm pressure", "all the way down", 1.0),
        ("gently wipe with a light touch", "wipe with firm pressure", "turn it all the way down", 0.0),
        ("gently wipe with a light touch", "wipe with firm pressure", "crank it all the way up", 1.0),
    ];
    for (lo, hi, prompt, want) in labelled {
        for at_max in [true, false] {
            let ctx = if at_max {
                StyleContext::new("t", -1.0, 1.0, lo, hi)
            } else {
                StyleContext::new("t", -1.0, 1.0, hi, lo)
            };
            let ctx = ctx.expect("context").with_previous(Some(0.0));
            let p =
                if at_max { (r.decide(&ctx, prompt).z + 1.0) / 2.0 } else { (1.0 - r.decide(&ctx, prompt).z) / 2.0 };
            assert!((p - want).abs() < 0.02, "{lo} / {hi}: \"{prompt}\" at {p:.3}, wanted {want}");
        }
    }
    let r = BuiltinReasoner::default();
    for (slow, fast) in
        [("move slowly", "move quickly"), ("low speed (speed 0.050 m/s)", "high speed (speed 0.150 m/s)")]
    {
        for fast_at_max in [true, false] {
            let (lo, hi) = if fast_at_max { (slow, fast) } else { (fast, slow) };
            let ctx =
                StyleContext::new("close the drawer", -1.0, 1.0, lo, hi).expect("context").with_previous(Some(0.0));
            // Position along slow (0) → fast (1).
            let at = |z: f64| if fast_at_max { (z + 1.0) / 2.0 } else { (1.0 - z) / 2.0 };
            for (prompt, want) in [
                ("a bit faster", 0.62),
                ("slower", 0.3),
                ("speed it up", 0.7),
                ("as slowly as possible", 0.0),
                ("at full speed", 1.0),
                ("medium speed", 0.5),
                ("take your time", 0.15),
                ("hurry up", 0.7),
            ] {
                let d = r.decide(&ctx, prompt);
                let p = at(d.z);
                assert!(
                    (p - want).abs() < 0.02,
                    "{lo} / {hi}: \"{prompt}\" at {p:.3}, wanted {want}: {}",
                    d.explanation
                );
            }
        }
    }
}

/// End labels that name intensity at one end and speed at the other ("stir the soup slowly" /
/// "stir the soup vigorously"): a prompt in speed words only is read with them, toward the end
/// whose label says so; intensity words are read as before.
#[test]
fn a_label_in_another_axis_words_lets_prompts_use_them() {
    let r = BuiltinReasoner::default();
    for at_max in [true, false] {
        let (slow, vigorous) = ("stir the soup slowly".to_string(), "stir the soup vigorously".to_string());
        let ctx = if at_max {
            StyleContext::new("stir", -1.0, 1.0, slow, vigorous)
        } else {
            StyleContext::new("stir", -1.0, 1.0, vigorous, slow)
        }
        .expect("context")
        .with_previous(Some(0.0));
        for (prompt, toward_vigorous) in [
            ("stir faster", true),
            ("too slow", true),
            ("speed it up", true),
            ("slow it down a bit", false),
            ("take your time", false),
            ("more vigorously", true),
            ("gently", false),
        ] {
            let d = r.decide(&ctx, prompt);
            let p = moved(&ctx, d.z, at_max);
            assert!(if toward_vigorous { p > 0.1 } else { p < -0.1 }, "{prompt}: moved {p:+.2}: {}", d.explanation);
        }
    }
}

/// End labels that are amounts ("pour a little water" / "pour a lot of water"): an amount said
/// alone is that amount; elsewhere ("a lot" on wiping) it names no style.
#[test]
fn an_amount_alone_is_that_amount_where_the_labels_are_amounts() {
    let r = BuiltinReasoner::default();
    for at_max in [true, false] {
        let (little, lot) = ("pour a little water".to_string(), "pour a lot of water".to_string());
        let ctx = if at_max {
            StyleContext::new("pour", -1.0, 1.0, little, lot)
        } else {
            StyleContext::new("pour", -1.0, 1.0, lot, little)
        }
        .expect("context")
        .with_previous(Some(0.0));
        for (prompt, share) in
            [("just a little", 0.2), ("a lot", 0.85), ("lots, please", 0.85), ("pour a tiny bit", 0.1)]
        {
            let d = r.decide(&ctx, prompt);
            let toward_lot = if at_max { ctx.position(d.z) } else { 1.0 - ctx.position(d.z) };
            assert!(
                d.kind == DecisionKind::Absolute && (toward_lot - share).abs() < 1e-9,
                "{prompt}: {}",
                d.explanation
            );
        }
        // A step is still a step.
        let d = r.decide(&ctx, "a lot more");
        assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
    }
    let d = r.decide(&context("wipe", true), "a lot");
    assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
}

/// "too much", "not enough", "you went too far" right after a step speak of that step: after "a
/// bit softer", "not enough" is softer still and "too much" takes half of the step back (both
/// were read of the style: "not enough" went firmer, "too much" softer still); with a noun
/// ("too much pressure") or with no step before, they speak of the style.
#[test]
fn too_much_and_not_enough_after_a_step_speak_of_that_step() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (prompt, share) in [
            ("too much", -0.5),
            ("whoa, that's too much", -0.5),
            ("you went too far", -0.5),
            ("a bit too much", -0.25),
            ("way too far", -0.75),
            ("not enough", 1.0),
            ("still not enough", 1.0),
            ("not quite enough", 0.5),
            ("that was too little", 1.0),
        ] {
            for first in ["a bit softer", "a little firmer"] {
                let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
                conv.ask(&r, "medium pressure");
                let start = conv.current_z();
                let step = conv.ask(&r, first).z - start;
                assert!(step.abs() > 0.1, "{first}");
                let d = conv.ask(&r, prompt);
                assert_eq!(d.kind, DecisionKind::Relative, "{first} / {prompt}: {}", d.explanation);
                let want = start + step * (1.0 + share);
                assert!((d.z - want).abs() < 1e-9, "{first} / {prompt}: z {} wanted {want}: {}", d.z, d.explanation);
            }
        }
        // With a noun, or before any step: the style's intensity.
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        conv.ask(&r, "medium pressure");
        conv.ask(&r, "a bit softer");
        let before = conv.current_z();
        let d = conv.ask(&r, "too much pressure");
        let ctx = &conv.context;
        assert!(moved(ctx, d.z, intense_at_max) < moved(ctx, before, intense_at_max) - 0.1, "{}", d.explanation);
        let ctx = context("wipe", intense_at_max);
        let d = r.decide(&ctx, "not enough");
        assert!(moved(&ctx, d.z, intense_at_max) > 0.1, "{}", d.explanation);
    }
}

/// "you're pressing so hard", "you're pushing so hard that it squeaks": what it is doing, said
/// with how, is a complaint (was a level at 98 %), unless praised ("you're pressing nicely"
/// keeps: the adverb of a word of praise); asked for ("make sure you're pressing hard") it is a
/// level. "Firmer in the middle" is where, not the middle of the range (was 68 %), while "keep it
/// in the middle" is the middle.
#[test]
fn what_it_is_doing_and_how_and_where_a_style_applies() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("you're pressing so hard", "wipe", -1.0),
            ("you're pushing so hard that it squeaks", "wipe", -1.0),
            ("you are pressing so hard the table moves", "wipe", -1.0),
            ("you're wiping really gently", "wipe", 1.0),
            ("firmer in the middle of the table", "wipe", 1.0),
            ("press harder in the middle", "wipe", 1.0),
            ("looser in the middle", "fold", -1.0),
            // How it seems, negated ("it doesn't feel firm" was a level at 32 %).
            ("it doesn't feel firm", "wipe", 1.0),
            ("the fold doesn't look tight", "fold", 1.0),
        ],
    );
    assert_lands(
        &r,
        &[
            ("make sure you're pressing hard", "wipe", 0.9),
            ("keep it in the middle", "wipe", 0.5),
            ("somewhere in the middle", "fold", 0.5),
            ("put the pressure in the middle of the range", "wipe", 0.5),
        ],
    );
    for prompt in ["you're pressing nicely", "it's folding perfectly"] {
        let d = r.decide(&context("wipe", true), prompt);
        assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
    }
}

/// "turn it up to eleven", "11 out of 10": past the top of a dial or scale of ten, the most (were
/// 11 % and unread); "raise it up to 11 cm" is still a height and "turn it up to 7" a level.
#[test]
fn past_the_top_of_the_dial_is_the_most() {
    let r = BuiltinReasoner::default();
    let cases: Vec<(&str, &str, f64)> = [
        ("turn it up to eleven", 1.0),
        ("crank it up to 11, please", 1.0),
        ("give it 11 out of 10", 1.0),
        ("turn it up to 7", 0.7),
    ]
    .into_iter()
    .flat_map(|(p, at)| [(p, "wipe", at), (p, "fold", at)])
    .collect();
    assert_lands(&r, &cases);
    let ctx = StyleContext::new("wipe", -1.0, 1.0, "light", "firm")
        .expect("context")
        .with_values(Some(reason::EndValues { name: "height".into(), unit: "m".into(), at_min: 0.15, at_max: 0.05 }));
    let d = r.decide(&ctx, "raise it up to 11 cm");
    assert!((ctx.position(d.z) - 0.4).abs() < 1e-9, "{}", d.explanation);
}

/// Words of boldness and of half-heartedness ("be bolder", "be decisive", "a half-hearted
/// wipe"; were unread, or "half" read as the middle).
#[test]
fn boldness_and_half_heartedness_name_their_ends() {
    let r = BuiltinReasoner::default();
    // Said of what it does now, a set phrase's level is a complaint ("you're being half-hearted"
    // was the level).
    assert_steps(
        &r,
        &[("be bolder", "wipe", 1.0), ("a bit less bold", "fold", -1.0), ("you're being half-hearted", "wipe", 1.0)],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        assert!(moved(&ctx, r.decide(&ctx, "be decisive").z, intense_at_max) > 0.2);
        assert_eq!(r.decide(&ctx, "don't touch it").kind, DecisionKind::Unchanged);
        // ("just touch it", "don't touch the table" were unread and kept; "don't touch it" still
        // keeps: leave it alone.)
        for prompt in ["a half-hearted wipe", "halfheartedly", "just touch it", "don't touch the table"] {
            let d = r.decide(&ctx, prompt);
            assert!(moved(&ctx, d.z, intense_at_max) < -0.2, "{prompt}: {}", d.explanation);
        }
    }
}

/// Letters said again and again for emphasis ("loooser", "tighterrr!!", "moooore", "a biiit
/// softer") are the words meant ("tighterrr" and "moooore" were unread).
#[test]
fn stretched_words_are_the_words_meant() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("loooooser", "fold", -1.0),
            ("tighterrr!!", "fold", 1.0),
            ("moooore", "wipe", 1.0),
            ("a biiit softer", "wipe", -1.0),
        ],
    );
}

/// "firm but gentle", "press hard but carefully": a level qualified after "but" or "yet" by one
/// on the other side of the middle is a third of the way from the first toward the second (was
/// their average: "firm but gentle" the middle, "press hard but carefully" 56 %); "firm but not
/// too firm" and "wipe hard, but not as hard as possible" are read as before.
#[test]
fn a_level_qualified_by_the_other_side_leans_toward_it() {
    let r = BuiltinReasoner::default();
    let third = |a: f64, b: f64| a + (b - a) / 3.0;
    let cases: Vec<(&str, &str, f64)> = [
        ("firm but gentle", third(0.85, 0.15)),
        ("gentle yet firm", third(0.15, 0.85)),
        ("press hard but carefully", third(0.9, 0.225)),
        ("firm but not too firm", 0.7375),
    ]
    .into_iter()
    .flat_map(|(p, at)| [(p, "wipe", at), (p, "fold", at)])
    .collect();
    assert_lands(&r, &cases);
    assert_lands(&r, &[("wipe hard, but not as hard as possible", "wipe", 0.85)]);
}

/// Two earlier styles and a step from one: "halfway between the first and the second", "between
/// the last two", "a mix of the first two" are their middle (were read as the middle of the range
/// or not at all), and "like the first one but a bit lighter" steps from the first style (was a
/// step from the current one).
#[test]
fn between_two_earlier_styles_and_a_step_from_one() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let first = conv.ask(&r, "wipe firmly").z;
        let second = conv.ask(&r, "a bit lighter").z;
        for prompt in [
            "halfway between the first and the second",
            "a mix of the first two",
            "between the last two",
            // "the last" at the end, as "the first" (was read as no style words).
            "between the first and the last",
        ] {
            let mut c = conv.clone();
            let d = c.ask(&r, prompt);
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
            assert!((d.z - 0.5 * (first + second)).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        conv.ask(&r, "much lighter");
        let d = conv.ask(&r, "like the first one but a bit lighter");
        let ctx = &conv.context;
        let below = moved(ctx, first, intense_at_max) - moved(ctx, d.z, intense_at_max);
        assert!((below - 0.12).abs() < 1e-9, "{}", d.explanation);
    }
}

/// What it does now said with a word WordNet relates to a pole ("the edges are sloppy", "the
/// wipe feels feeble") is a complaint like one said with a hand-written pole word (were levels:
/// "the edges are sloppy" 22 %); asked for ("make it sloppy") it is a level. "Puffy", "bulky" and
/// "brutal" name their ends.
#[test]
fn a_description_with_a_related_word_is_a_complaint_too() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("the edges are sloppy", "fold", 1.0),
            ("the fold looks sloppy", "fold", 1.0),
            ("the wipe feels feeble", "wipe", 1.0),
            ("less puffy", "fold", 1.0),
            ("it's too bulky", "fold", 1.0),
            ("you're being brutal", "wipe", -1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("fold", intense_at_max);
        let d = r.decide(&ctx, "make it sloppy");
        assert!(d.kind == DecisionKind::Absolute && moved(&ctx, d.z, intense_at_max) < -0.2, "{}", d.explanation);
    }
}

/// Several heights in one prompt: the one asked for, not the one refused or said to be now
/// ("that was 9 cm, I wanted 7" was 9 cm; "not 10 cm, 6 cm", "from 10 cm to 6 cm" were unread),
/// a bare number taking the unit of the value beside it, and a change from the value said to be
/// now ("it's at 10 cm, go 2 cm lower" is 8 cm).
#[test]
fn of_several_heights_the_one_asked_for() {
    let r = BuiltinReasoner::default();
    // 0.15 m at z_min, 0.05 m at z_max: a height h is at position (0.15 - h) / 0.1.
    let ctx = StyleContext::new("wipe", -1.0, 1.0, "light", "firm")
        .expect("context")
        .with_values(Some(reason::EndValues { name: "height".into(), unit: "m".into(), at_min: 0.15, at_max: 0.05 }))
        .with_previous(Some(0.6));
    for (prompt, height) in [
        ("that was 9 cm, I wanted 7", 0.07),
        ("you're at 12 cm, I want 8", 0.08),
        ("not 10 cm, 6 cm", 0.06),
        ("instead of 10 cm use 6", 0.06),
        ("from 10 cm to 6 cm", 0.06),
        ("8cm please, not 12cm", 0.08),
        ("it's at 10 cm, go 2 cm lower", 0.08),
        ("at 8 cm, 3 times", 0.08),
    ] {
        let d = r.decide(&ctx, prompt);
        assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
        assert!((ctx.position(d.z) - (0.15 - height) / 0.1).abs() < 1e-9, "{prompt}: {}", d.explanation);
    }
    // A force on a height axis is said to be unused, and the words decide ("press with 5 N").
    let d = r.decide(&ctx, "press with 5 N");
    assert!(d.kind == DecisionKind::Absolute && d.explanation.contains("not used"), "{}", d.explanation);
    // A change with no value said to be now is still from the current style.
    let d = r.decide(&ctx, "go 2 cm lower");
    assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
    assert!((ctx.position(d.z) - (ctx.position(0.6) + 0.2)).abs() < 1e-9, "{}", d.explanation);
}

/// "I didn't ask for softer", "I didn't say firmer", "I didn't want it harder": a comparative said
/// not to be wanted keeps the style (each was a step that way: "didn't" was no negation), and
/// right after a step that way takes that step back.
#[test]
fn a_step_said_not_to_be_wanted_is_kept_or_taken_back() {
    let r = BuiltinReasoner::default();
    for task in ["wipe", "fold"] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            for prompt in ["I didn't ask for softer", "I didn't say firmer", "I didn't want it harder"] {
                let d = r.decide(&ctx, prompt);
                assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
            }
            for (first, refusal) in
                [("a bit softer", "I didn't ask for softer"), ("a little firmer", "I never said firmer")]
            {
                let mut conv = reason::Conversation::new(context(task, intense_at_max));
                let start = conv.current_z();
                conv.ask(&r, first);
                let d = conv.ask(&r, refusal);
                assert!((conv.current_z() - start).abs() < 1e-9, "{first} / {refusal}: {}", d.explanation);
                // The other way is not taken back.
                let mut conv = reason::Conversation::new(context(task, intense_at_max));
                let moved_to = conv.ask(&r, first).z;
                let other = if refusal.contains("softer") { "I didn't ask for firmer" } else { "I never said softer" };
                let d = conv.ask(&r, other);
                assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, moved_to), "{first} / {other}: {}", d.explanation);
            }
        }
    }
}

/// Likenesses of what a hand does ("like sanding wood", "like scraping off gum", "like petting
/// a cat"; were unread) name their ends; "stroke" and "sand" as nouns ("longer strokes", "wipe
/// the sand off") name none.
#[test]
fn likenesses_of_what_a_hand_does() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for (prompt, intense) in [
            ("like sanding wood", true),
            ("like scraping off gum", true),
            ("like petting a cat", false),
            ("like stroking a cat", false),
        ] {
            let d = r.decide(&ctx, prompt);
            let m = moved(&ctx, d.z, intense_at_max);
            assert!(if intense { m > 0.3 } else { m < -0.3 }, "{prompt}: {}", d.explanation);
        }
        for prompt in ["one stroke", "wipe the sand off"] {
            assert_eq!(r.decide(&ctx, prompt).kind, DecisionKind::Unchanged, "{prompt}");
        }
    }
}

/// Two bounds are the middle of the levels they name ("more than medium but less than max" was
/// the maximum: the steps up from the middle and down from the top cancelled); "just above" and
/// "well above" the middle are a small and a large way from it.
#[test]
fn two_bounds_are_the_middle_of_their_levels() {
    let r = BuiltinReasoner::default();
    let cases: Vec<(&str, &str, f64)> = [
        ("more than medium but less than max", 0.75),
        ("above medium but below max", 0.75),
        ("softer than max but harder than medium", 0.75),
        ("harder than light but softer than medium", 0.5 * (0.15 + 0.5)),
        ("firmer than the lightest but softer than the firmest", 0.5),
        ("just above the middle", 0.62),
        ("barely below the middle", 0.38),
        ("well above average", 0.85),
        // (the plain reading, as the corpus has it)
        ("slightly below average", 0.335),
    ]
    .into_iter()
    .flat_map(|(p, at)| [(p, "wipe", at), (p, "fold", at)])
    .collect();
    assert_lands(&r, &cases);
}

/// "pull away", "pull back a little" retreat (were the level of "pull", firm); "don't press",
/// "don't pull" are none of it, the gentlest end (were a gentle level like "don't press hard",
/// which still is); "is that firm enough?" asks how it is and keeps it (was the level "firm").
#[test]
fn pulling_away_not_pressing_and_asking_whether_it_is_enough() {
    let r = BuiltinReasoner::default();
    assert_steps(&r, &[("pull away", "wipe", -1.0), ("pull back a little", "wipe", -1.0), ("pull back", "fold", -1.0)]);
    assert_lands(
        &r,
        &[
            ("don't press", "wipe", 0.0),
            ("dont press on the table", "wipe", 0.0),
            ("don't pull", "fold", 0.0),
            ("don't press hard", "wipe", 0.325),
            ("pull it tight", "fold", 0.85),
        ],
    );
    for (prompt, task) in
        [("is that firm enough?", "wipe"), ("is it tight enough?", "fold"), ("is that enough?", "wipe")]
    {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            assert_eq!(r.decide(&ctx, prompt).kind, DecisionKind::Unchanged, "{prompt}");
        }
    }
    // Said as a complaint, "not … enough" still asks for more.
    assert_steps(&r, &[("is it not firm enough?", "wipe", 1.0), ("not tight enough", "fold", 1.0)]);
}

/// "the other extreme", "the opposite end": the end farther from the current style (were kept:
/// no style words); from the middle neither end is the other, so it keeps.
#[test]
fn the_other_end_is_the_end_farther_from_now() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        assert_eq!(r.decide(&ctx, "the other extreme").kind, DecisionKind::Unchanged);
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        conv.ask(&r, "wipe firmly");
        for (prompt, intense) in
            [("the other extreme", false), ("the opposite end", true), ("go to the other end", false)]
        {
            let d = conv.ask(&r, prompt);
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
            let at = moved(&conv.context, d.z, intense_at_max) + 0.5;
            assert!((at - if intense { 1.0 } else { 0.0 }).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
}

/// Things handled with care ("like you're wiping glass", "it's an antique table", "treat it like
/// an eggshell"; were unread) ask for less, "it isn't glass" for more; grease and a stubborn stain
/// are work left to do; "baby steps" names no fragile thing.
#[test]
fn fragile_things_ask_for_care_and_grease_for_more() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("like you're wiping glass", "wipe", -1.0),
            ("it's an antique table", "wipe", -1.0),
            ("treat it like an eggshell", "wipe", -1.0),
            ("like polishing a phone screen", "wipe", -1.0),
            ("it's a silk shirt", "fold", -1.0),
            ("it isn't glass", "wipe", 1.0),
            ("get the grease off", "wipe", 1.0),
            ("there's a stubborn stain", "wipe", 1.0),
        ],
    );
    for intense_at_max in [true, false] {
        assert_eq!(r.decide(&context("wipe", intense_at_max), "take baby steps").kind, DecisionKind::Unchanged);
    }
}

/// "go up by 10 percent", "go down by a third": the setting moves by that share, like "up 10%"
/// ("up" before "by" was read as a height: "go up by 10 percent" went 10 % gentler); "move it up
/// by 10 percent" still moves the pad up.
#[test]
fn a_setting_up_or_down_by_a_share() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for (prompt, step) in
            [("go up by 10 percent", 0.1), ("go down by a third", -1.0 / 3.0), ("move it up by 10 percent", -0.1)]
        {
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
            assert!((moved(&ctx, d.z, intense_at_max) - step).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
}

/// Chat spellings: "abit firmer", "alittle softer", "a lil lighter" are small steps (were normal
/// ones: the run-together word was unread), "alot tighter" a large one; "make it more lose" is
/// looser (was tighter: "lose" unread, "more" alone); "a bit tite" is tight; "don't lose contact"
/// is still the set phrase (firmer).
#[test]
fn chat_spellings_mean_what_they_stand_for() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (prompt, task, step) in [
            ("abit firmer", "wipe", 0.12),
            ("alittle softer", "wipe", -0.12),
            ("a lil lighter", "wipe", -0.12),
            ("alot tighter", "fold", 0.35),
            ("make it more lose", "fold", -0.2),
            ("dont lose contact", "wipe", 0.2),
        ] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
            assert!((moved(&ctx, d.z, intense_at_max) - step).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
    assert_lands(&r, &[("a bit tite", "fold", 0.675)]);
}

/// Sizes said in more than one word, and "nothing" before a level: "quite a bit harder", "a good
/// bit softer" are large steps (were small: "bit"); "nudge it up", "a nudge harder" small ones
/// (were normal); "take it down a notch" a notch like "take it up a notch" (was a normal step);
/// "give it everything you've got" the level of "go all out" (was a normal step); "a gentle
/// wipe, nothing heavy" is gentle (was between gentle and heavy: "heavy" read as asked for),
/// "nothing less than firm" is firm, and "nothing but light pressure" stays light.
#[test]
fn sizes_in_several_words_and_nothing_before_a_level() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (prompt, step) in [
            ("quite a bit harder", 0.35),
            ("a good bit softer", -0.35),
            ("a fair bit firmer", 0.35),
            ("nudge the pressure up", 0.12),
            ("a nudge harder", 0.12),
            ("take it down a notch", -0.12),
            ("take it up a notch", 0.12),
            ("a bit harder", 0.12),
        ] {
            let ctx = context("wipe", intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
            assert!((moved(&ctx, d.z, intense_at_max) - step).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
    assert_lands(
        &r,
        &[
            ("give it everything you've got", "wipe", 0.85),
            ("go all out", "wipe", 0.85),
            ("just a gentle wipe, nothing heavy", "wipe", 0.15),
            ("gentle, nothing too hard", "wipe", 0.175),
            ("nothing less than firm", "wipe", 0.85),
            ("nothing but light pressure", "wipe", 0.15),
            ("nothing more than a light touch", "wipe", 0.15),
        ],
    );
}

/// A number alone, with the words people put around it ("and now 8", "how about a 6", "maybe
/// 6?", "7 would be good" were unread), is read on the scale an earlier turn named ("a 2 on a
/// scale from 1 to 5", then "now 4" is 75 %, was 40 %); a number off that scale or a share keeps
/// its own reading. "one more time" repeats the last step (was read as a word of speed).
#[test]
fn a_number_alone_on_the_scale_named_before_and_one_more_time() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("and now 8", "wipe", 0.8),
            ("how about a 6", "wipe", 0.6),
            ("maybe 6?", "wipe", 0.6),
            ("7 would be good", "wipe", 0.7),
            ("give me a 3", "fold", 0.3),
        ],
    );
    for intense_at_max in [true, false] {
        let mut c = reason::Conversation::new(context("wipe", intense_at_max));
        for (prompt, want) in [
            ("make it a 2 on a scale from 1 to 5", 0.25),
            ("now 4", 0.75),
            ("maybe 3?", 0.5),
            ("60", 0.6),
            ("0.3", 0.3),
            ("3 out of 4", 0.75),
            ("2", 0.5),
        ] {
            let d = c.ask(&r, prompt);
            let at = moved(&c.context, d.z, intense_at_max) + 0.5;
            assert!((at - want).abs() < 1e-9, "\"{prompt}\": at {at:.3}, wanted {want}: {}", d.explanation);
        }
        let mut c = reason::Conversation::new(context("wipe", intense_at_max));
        let first = c.ask(&r, "a bit firmer");
        let again = c.ask(&r, "one more time");
        let step = moved(&c.context, again.z, intense_at_max) - moved(&c.context, first.z, intense_at_max);
        assert!((step - 0.12).abs() < 1e-9, "one more time: {}", again.explanation);
    }
}

/// "halfway between light and medium", "in between medium and firm" are the middle of the two
/// levels (were averaged with the middle of the range too: 38 % and 62 %), "as loose as the
/// loosest" the loosest (was the mean of "loose" and "loosest"); politeness with "too
/// much" in it ("if it's not too much trouble, press slightly harder") is no complaint (was a
/// contradiction: kept).
#[test]
fn between_two_levels_and_politeness() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("halfway between light and medium", "wipe", 0.325),
            ("in between medium and firm", "wipe", 0.675),
            ("midway between medium and firm", "wipe", 0.675),
            ("halfway between light and firm", "wipe", 0.5),
            ("halfway between the two", "wipe", 0.5),
            ("something in between", "wipe", 0.5),
            ("halfway between loose and medium", "fold", 0.325),
            ("as loose as the loosest", "fold", 0.0),
            ("as firm as the firmest one", "wipe", 1.0),
            ("as hard as the hardest demo", "wipe", 1.0),
        ],
    );
    assert_steps(
        &r,
        &[
            ("Could you maybe, if it's not too much trouble, press slightly harder?", "wipe", 1.0),
            ("is it too much to ask to go firmer", "wipe", 1.0),
            ("if its not too much bother, lighter please", "wipe", -1.0),
            ("that's too much", "wipe", -1.0),
        ],
    );
}

/// "it's clean now" says the work is done, no style (was a step firmer: WordNet relates "clean"
/// to "easy", read as a complaint), so "it's clean now, you can ease off" eases off (was a
/// contradiction); "it's not clean yet" is work left undone, as "it's still dirty" is. After two
/// turns, "something in between those" is the middle of the two (was the middle of the range).
#[test]
fn a_clean_table_and_between_those_two() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for p in ["it's clean now", "the table looks spotless"] {
            let d = r.decide(&ctx, p);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{p}: {}", d.explanation);
        }
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let a = conv.ask(&r, "firmer").z;
        let b = conv.ask(&r, "much lighter").z;
        for p in [
            "something in between those",
            "between those two please",
            "Previous one was too soft; the one before was too hard. Something in between those please.",
        ] {
            let d = conv.clone().ask(&r, p);
            assert_eq!(d.kind, DecisionKind::Absolute, "{p}: {}", d.explanation);
            assert!((d.z - 0.5 * (a + b)).abs() < 1e-9, "{p}: {}", d.explanation);
        }
    }
    assert_steps(
        &r,
        &[
            ("It's clean now, you can ease off.", "wipe", -1.0),
            ("the table is clean, lighter please", "wipe", -1.0),
            ("it's not clean yet", "wipe", 1.0),
            ("the table isn't clean", "wipe", 1.0),
        ],
    );
}

/// A cleaner result asked for ("make it cleaner", "as clean as possible", "shinier", "a cleaner
/// fold") is a step toward more, as work left undone is: WordNet's "clean" as similar to "easy"
/// made them steps toward less ("wipe it as clean as possible" was the lightest style); "less
/// clean" is a step toward less, and another style word decides ("make it cleaner but gently").
/// Said of the thing ("it's cleaner now", "it looks shinier") or negated ("no cleaner") they ask
/// for nothing, and a plain "clean" is the task ("a clean wipe", "clean it up"). Work left undone
/// beside a request of speed is read, the speed left out, on a style of pressure alone.
#[test]
fn a_cleaner_result_asked_for_is_a_step_toward_more() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("make it cleaner", "wipe", 1.0),
            ("wipe it as clean as possible", "wipe", 1.0),
            ("I want it cleaner, press more", "wipe", 1.0),
            ("the table should be cleaner", "wipe", 1.0),
            ("even cleaner than before", "wipe", 1.0),
            ("make it shinier", "wipe", 1.0),
            ("a little less clean than last time", "wipe", -1.0),
            ("a cleaner fold", "fold", 1.0),
            ("get the table a bit cleaner", "wipe", 1.0),
            // On a style of pressure alone the speed is left out, the rest read (was unchanged:
            // "speaks of speed").
            ("you missed a spot, slow down", "wipe", 1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        // ("like a professional cleaner": someone who cleans, no comparison.)
        for p in [
            "it's cleaner now",
            "it looks shinier",
            "no cleaner",
            "a clean wipe",
            "clean it up",
            "like a professional cleaner",
        ] {
            let d = r.decide(&ctx, p);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{p}: {}", d.explanation);
        }
        let d = r.decide(&ctx, "make it cleaner but gently");
        assert!(moved(&ctx, d.z, intense_at_max) < -0.2, "{}", d.explanation);
    }
}

/// Going back, said as a judgement ("the previous was better", "the one from before was better",
/// "it was better before", "that was worse", "you made it worse" were kept or unread); the last
/// step not felt ("nothing changed", "I can't tell the difference", "it didn't do anything" were
/// kept) is that step again; "the firmest you've done so far", "the lightest one yet" are the
/// styles this conversation had nearest that end (were the ends of the range).
#[test]
fn better_before_nothing_changed_and_the_firmest_so_far() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let c = context("wipe", intense_at_max);
        let mut conv = reason::Conversation::new(c.clone());
        let gentle = conv.ask(&r, "wipe gently").z;
        let firm = conv.ask(&r, "much firmer").z;
        for p in [
            "the previous was better",
            "the one from before was better",
            "the earlier one was better",
            "it was better before",
            "that was worse",
            "you made it worse",
        ] {
            let d = conv.clone().ask(&r, p);
            assert_eq!(d.z, gentle, "{p}: {}", d.explanation);
        }
        for p in ["nothing changed", "I can't tell the difference", "it didn't do anything", "no difference"] {
            let d = conv.clone().ask(&r, p);
            assert!((d.z - (2.0 * firm - gentle)).abs() < 1e-9, "{p}: {}", d.explanation);
        }
        for p in ["don't change anything", "no changes"] {
            assert_eq!(conv.clone().ask(&r, p).z, firm, "{p}");
        }
        conv.ask(&r, "a bit lighter");
        assert_eq!(conv.clone().ask(&r, "the firmest you've done so far").z, firm);
        assert_eq!(conv.clone().ask(&r, "the lightest one yet").z, gentle);
        let d = conv.clone().ask(&r, "the firmest");
        assert!((moved(&conv.context, d.z, intense_at_max) - 0.5).abs() < 1e-9, "{}", d.explanation);
    }
}

/// "lil looser", "little tighter" are small steps (were the level "little", 15 %); an earlier
/// style called by the task's own word ("like the first fold", "the second fold was the best",
/// "like the first pass"; were unread) is that style.
#[test]
fn a_little_without_a_and_the_first_fold() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (prompt, step) in [("lil looser", -0.12), ("little tighter", 0.12)] {
            let ctx = context("fold", intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
            assert!((moved(&ctx, d.z, intense_at_max) - step).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        let first = conv.ask(&r, "fold it loosely").z;
        let second = conv.ask(&r, "tighter").z;
        conv.ask(&r, "a bit looser");
        for (p, want) in [
            ("can you make it like the first fold?", first),
            ("the second fold was the best", second),
            ("like the first pass", first),
        ] {
            let d = conv.clone().ask(&r, p);
            assert_eq!(d.z, want, "{p}: {}", d.explanation);
        }
    }
}

/// Words WordNet relates to a pole only in a sense no style has, said plainly, name no style
/// ("simply wipe the table" was 28 %, "simply press harder" 59 %: "simple" is similar to "easy";
/// "close enough" was 78 %, "a clean wipe" 28 %); compared, they still are read ("as simple as
/// possible", "simpler", "not so simple").
#[test]
fn plain_words_in_a_sense_no_style_has() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for p in ["simply wipe the table", "close enough", "a clean wipe", "set", "keep it simple", "keep cleaning"] {
            let d = r.decide(&ctx, p);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{p}: {}", d.explanation);
        }
    }
    assert_steps(
        &r,
        &[
            ("simply press harder", "wipe", 1.0),
            ("it's simple, just wipe lighter", "wipe", -1.0),
            ("simpler", "wipe", -1.0),
            ("not so simple", "wipe", 1.0),
        ],
    );
    assert_lands(&r, &[("as simple as possible", "wipe", 0.0)]);
}

/// "any firmer and it'll break" warns against going firmer: kept (was a step firmer); "I don't
/// think that's too hard" is no complaint: kept (was a step softer), while "I don't think it's
/// firm enough" still asks for more. "not as much pressure", "not that much" are a step toward
/// less, "not quite as much" a small one (were unread).
#[test]
fn a_warning_against_more_and_a_doubted_complaint() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (p, task) in [
            ("any firmer and it'll break", "wipe"),
            ("any looser and it will fall apart", "fold"),
            ("I don't think that's too hard", "wipe"),
        ] {
            let d = r.decide(&context(task, intense_at_max), p);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{p}: {}", d.explanation);
        }
    }
    assert_steps(
        &r,
        &[
            ("I don't think it's firm enough", "wipe", 1.0),
            ("I don't think it's too soft, but go a bit firmer", "wipe", 1.0),
            ("any firmer please", "wipe", 1.0),
            ("not as much pressure", "wipe", -1.0),
            ("not that much", "wipe", -1.0),
            ("not as much slack", "fold", 1.0),
            ("not as much as before", "fold", -1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let d = r.decide(&ctx, "not quite as much");
        assert!((moved(&ctx, d.z, intense_at_max) + 0.12).abs() < 1e-9, "{}", d.explanation);
    }
}

/// An amount after a verb of change is the size of the change: "add a bit of pressure" and "lose
/// a bit of pressure" are small steps (were the level "a bit of pressure", 20 %; "lose" was
/// unread), "add a little slack" a small step looser (was 80 %: tighter), "remove some pressure",
/// "release some tension" steps toward less; "use a lot of pressure" stays the level.
#[test]
fn the_amount_of_a_change() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (prompt, task, step) in [
            ("add a bit of pressure", "wipe", 0.12),
            ("lose a bit of pressure", "wipe", -0.12),
            ("add a lot of pressure", "wipe", 0.35),
            ("remove some pressure", "wipe", -0.2),
            ("add a little slack", "fold", -0.12),
            ("release some tension", "fold", -0.2),
        ] {
            let ctx = context(task, intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Relative, "{prompt}: {}", d.explanation);
            assert!((moved(&ctx, d.z, intense_at_max) - step).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
    assert_lands(&r, &[("use a lot of pressure", "wipe", 0.85), ("a bit of pressure", "wipe", 0.2)]);
}

/// What folding is to prevent: "fold it so it doesn't come apart", "it keeps unfolding", "the fold
/// won't stay", "it doesn't hold its shape" ask for a step tighter (were unread or kept: "stay"
/// read as keeping); "it's not coming apart" asks nothing. A strong verb negated is less of it,
/// not none: "don't crush it" 32 % (was 0 %), "tight but not crushed" stays on the tight side
/// (was 57 %); "don't press" is still none of it.
#[test]
fn what_folding_is_to_prevent_and_a_strong_verb_negated() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("fold it so it doesn't come apart", "fold", 1.0),
            ("it keeps unfolding", "fold", 1.0),
            ("the fold won't stay", "fold", 1.0),
            ("it doesn't hold its shape", "fold", 1.0),
            ("wipe so no streaks are left", "wipe", 1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let d = r.decide(&context("fold", intense_at_max), "it's not coming apart");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
        let d = r.decide(&context("fold", intense_at_max), "tight but not crushed");
        assert!(moved(&context("fold", intense_at_max), d.z, intense_at_max) > 0.1, "{}", d.explanation);
    }
    assert_lands(&r, &[("don't crush it", "fold", 0.325), ("don't press", "wipe", 0.0)]);
    assert_eq!(r.decide(&context("fold", true), "stay like this").kind, DecisionKind::Unchanged);
}

/// "as hard as you safely can" (an adverb before the verb) is the end, like "as hard as you can"
/// (was a request to keep the style); "roughly" before a verb of the task is "about", no style
/// ("just roughly fold it" was rough, 90 %), while "wipe it roughly" stays rough; "go back a bit"
/// goes half of the way back, and a later "undo" takes that half step back, not the change before.
#[test]
fn an_adverb_before_can_roughly_before_the_verb_and_going_back_a_bit() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("push as hard as you safely can", "wipe", 1.0),
            ("wipe as firmly as you comfortably can", "wipe", 1.0),
            ("as loosely as you reasonably can", "fold", 0.0),
            ("wipe it roughly", "wipe", 0.9),
        ],
    );
    for intense_at_max in [true, false] {
        for (prompt, task) in [("just roughly fold it", "fold"), ("roughly wipe the table", "wipe")] {
            let d = r.decide(&context(task, intense_at_max), prompt);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
        }
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let before = conv.ask(&r, "wipe gently").z;
        let firm = conv.ask(&r, "much firmer").z;
        let half = conv.ask(&r, "go back a bit");
        assert!((half.z - (before + firm) / 2.0).abs() < 1e-9, "{}", half.explanation);
        assert_eq!(half.kind, DecisionKind::Relative);
        assert_eq!(conv.clone().ask(&r, "go back").z, firm, "a full undo of the half step");
        assert_eq!(conv.ask(&r, "undo").z, firm, "the half step taken back");
        assert_eq!(conv.ask(&r, "undo").z, before, "then the change before it");
        // After a step that a person might call "back" ("put it back a bit" read as a step),
        // "revert slightly" goes half of the way back over that step.
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        conv.ask(&r, "firmer");
        let stepped = conv.ask(&r, "put it back a bit");
        let start = stepped.z;
        let back = conv.ask(&r, "revert slightly").z;
        assert!((back - (start + conv.context.history[0].z) / 2.0).abs() < 1e-9, "{back} {start}");
    }
}

/// "I don't want it too soft" warns against going that way and keeps the style (from the middle
/// it was the level "not too soft", a step toward soft); a height said by the distance to the
/// table ("keep the pad close to the table", "stay far from the table"; were unread); "by half"
/// and "in half" after a word of change halve, a large step like "halve it" (were half the
/// range, and an average with "cut"); "fold it in half" says how to fold, no style.
#[test]
fn a_warning_in_want_the_distance_to_the_table_and_halves() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (prompt, task) in [
            ("I don't want it too soft", "wipe"),
            ("I don't want it too hard", "wipe"),
            ("I wouldn't want it too tight", "fold"),
            ("fold it in half", "fold"),
            ("fold it in quarters", "fold"),
        ] {
            let d = r.decide(&context(task, intense_at_max), prompt);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
        }
    }
    assert_lands(
        &r,
        &[
            ("keep the pad close to the table", "wipe", 0.85),
            ("stay near the surface", "wipe", 0.85),
            ("stay far from the table", "wipe", 0.15),
            ("hover far away from the surface", "wipe", 0.15),
            ("fold in half, tightly", "fold", 0.85),
        ],
    );
    assert_steps(
        &r,
        &[
            ("back away from the table", "wipe", -1.0),
            ("reduce the pressure by half", "wipe", -1.0),
            ("cut the pressure in half", "wipe", -1.0),
            ("increase the tension by half", "fold", 1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let halve = r.decide(&ctx, "halve it").z;
        for prompt in ["reduce the pressure by half", "cut the pressure in half"] {
            assert_eq!(r.decide(&ctx, prompt).z, halve, "{prompt}");
        }
        let d = r.decide(&ctx, "reduce it by 50%");
        assert!((moved(&ctx, d.z, intense_at_max) + 0.5).abs() < 1e-9, "a share stays its size: {}", d.explanation);
    }
}

/// "it's too low", "you're too high", "too close to the table" are complaints about the height, a
/// step the other way (were the levels "low" and "high": "too low" went lower); "not too low" is
/// moderate, on the same side, as "not too firm" is.
#[test]
fn too_low_and_too_high_are_complaints() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("the cloth is too low", "wipe", -1.0),
            ("it's way too low", "wipe", -1.0),
            ("the cloth is too close to the table", "wipe", -1.0),
            ("you're too high", "wipe", 1.0),
            ("you're too far from the table", "wipe", 1.0),
            ("why so high?", "wipe", 1.0),
            ("the pressure is too high", "wipe", -1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let low = moved(&ctx, r.decide(&ctx, "not too low").z, intense_at_max);
        let high = moved(&ctx, r.decide(&ctx, "not too high").z, intense_at_max);
        assert!(low > 0.05 && low < 0.2 && high < -0.05 && high > -0.2, "{low} {high}");
    }
}

/// Descriptions with "low" and "high": "the pressure is low", "that's a bit high" (of the height)
/// are complaints, a step the other way (were levels: "that's a bit high" went higher); "it's not
/// low enough" and "not high enough" step toward the word (were levels near the other end or an
/// average with "not enough"); "it's low enough", "that's firm enough" are as wanted, kept (the
/// latter was a complaint).
#[test]
fn low_and_high_said_of_what_it_does_now() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("the pressure is low", "wipe", 1.0),
            ("the pressure is a bit low", "wipe", 1.0),
            ("the force is kind of high", "wipe", -1.0),
            ("the height is a bit low", "wipe", -1.0),
            ("that's a bit high", "wipe", 1.0),
            ("it's riding high", "wipe", 1.0),
            ("it's not low enough", "wipe", 1.0),
            ("the cloth isn't low enough", "wipe", 1.0),
            ("not high enough", "wipe", -1.0),
        ],
    );
    for intense_at_max in [true, false] {
        for prompt in
            ["it's low enough", "that's firm enough", "the height is nice and low", "the pressure is high, good"]
        {
            let d = r.decide(&context("wipe", intense_at_max), prompt);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
        }
    }
    assert_lands(&r, &[("high pressure", "wipe", 0.85), ("keep it low", "wipe", 0.85)]);
}

/// "it's not cleaning anything", "it doesn't clean", "you're not cleaning it": the work is not
/// getting done, a step toward more as "it left streaks" is (were a negated level near 68 %,
/// which turned "way too gentle, it's not cleaning anything" into an absolute 80 %).
#[test]
fn the_work_not_getting_done() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("it's not cleaning anything", "wipe", 1.0),
            ("it doesn't clean", "wipe", 1.0),
            ("you're not cleaning it", "wipe", 1.0),
            ("it isn't cleaning", "wipe", 1.0),
            ("it didn't clean the spill", "wipe", 1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let alone = r.decide(&ctx, "that's way too gentle");
        let both = r.decide(&ctx, "that's way too gentle, it's not cleaning anything");
        assert_eq!(both.kind, DecisionKind::Relative, "{}", both.explanation);
        assert_eq!(both.z, alone.z, "{}", both.explanation);
        let d = r.decide(&ctx, "it's cleaning well");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
    }
}

/// "keep the cloth under tension" is tight, as much as said ("under a little tension" less; was
/// a repeat with no step); "you're squishing it", "that's strangling it" warn of harm, a step
/// toward less (were unread); "moar tension" is more.
#[test]
fn under_tension_squishing_and_moar() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("keep the cloth under tension", "fold", 0.85),
            ("under a lot of tension", "fold", 0.972),
            ("keep it under a little tension", "fold", 0.658),
        ],
    );
    assert_steps(
        &r,
        &[
            ("you're squishing it", "fold", -1.0),
            ("that's strangling it", "fold", -1.0),
            ("you're mangling it", "fold", -1.0),
            ("moar tension", "fold", 1.0),
            ("the cloth is under too much tension", "fold", -1.0),
        ],
    );
}

/// "3 on a scale of 10" names only the top of its scale, read as "3 out of 10" (was unread); "a
/// solid 6 out of 10", "a strong 7" are the number (were averaged with "solid" as firm, 71 %).
#[test]
fn a_scale_named_by_its_top_and_a_solid_number() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("a 3 on a scale of 10", "wipe", 0.3),
            ("on a scale of 5, a 4", "wipe", 0.8),
            ("a hard 3 on a scale of 10", "wipe", 0.3),
            ("a solid 6 out of 10", "wipe", 0.6),
            ("a strong 7", "wipe", 0.7),
            ("a 3 on a scale from 1 to 10", "wipe", 2.0 / 9.0),
        ],
    );
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        conv.ask(&r, "on a scale of 10, a 3");
        let d = conv.ask(&r, "now 6");
        assert!((moved(&conv.context, d.z, intense_at_max) - 0.1).abs() < 1e-9, "{}", d.explanation);
    }
}

/// "stir like crazy" with labels of stirring is more (was unread); "scrub like crazy" stays the
/// level of "scrub" and "you're scrubbing like crazy, chill" the step down; "hold it like an egg"
/// handles it with care, a step toward less (was "hold": keep), while "hold it like that" keeps.
#[test]
fn like_crazy_and_holding_it_like_an_egg() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let (lo, hi) = ("stir slowly".to_string(), "stir vigorously".to_string());
        let ctx = if intense_at_max {
            StyleContext::new("stir", -1.0, 1.0, lo, hi)
        } else {
            StyleContext::new("stir", -1.0, 1.0, hi, lo)
        };
        let ctx = ctx.expect("context").with_previous(Some(0.0));
        let d = r.decide(&ctx, "stir like crazy");
        assert!(moved(&ctx, d.z, intense_at_max) >= 0.1, "{}", d.explanation);
    }
    assert_lands(&r, &[("scrub like crazy", "wipe", 0.875)]);
    assert_steps(
        &r,
        &[
            ("you're scrubbing like crazy, chill", "wipe", -1.0),
            ("hold it like an egg", "fold", -1.0),
            ("hold it as if it were glass", "wipe", -1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let d = r.decide(&context("fold", intense_at_max), "hold it like that");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
    }
}

/// "a lighter touch", "use a firmer touch": the noun "touch" after a comparative is no size of the
/// step (were small steps, as "a touch firmer" is).
#[test]
fn a_lighter_touch_is_a_normal_step() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for (prompt, want) in [
            ("a lighter touch", -0.2),
            ("I'd prefer a lighter touch", -0.2),
            ("use a firmer touch", 0.2),
            ("a touch firmer", 0.12),
            ("a touch lighter please", -0.12),
        ] {
            let d = r.decide(&ctx, prompt);
            assert!((moved(&ctx, d.z, intense_at_max) - want).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
}

/// "go back to where we started" is the style the conversation began with (was an undo of the
/// last change); a first prompt that names the style already there ("medium" from the middle)
/// gave the first style, so "the first one" is it (was the next change); "take up some slack"
/// is a step toward tight (was an average of "take up" and "slack").
#[test]
fn where_we_started_the_first_style_and_taking_up_slack() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let start = conv.context.current();
        let medium = conv.ask(&r, "wipe at medium pressure").z;
        conv.ask(&r, "a bit harder");
        conv.ask(&r, "more");
        assert_eq!(conv.clone().ask(&r, "now go back to where we started").z, start);
        assert_eq!(conv.clone().ask(&r, "back to how it was when we began").z, start);
        assert_eq!(conv.clone().ask(&r, "the first one").z, medium);
    }
    assert_steps(&r, &[("take up some slack", "fold", 1.0), ("take up a bit of slack", "fold", 1.0)]);
}

/// Pole words that were missing: "fierce", "violent", "ferocious" (high intensity), "rigid" (a
/// tight fold), and the verb "glide" (a light touch); were unread ("not fierce enough" was only
/// "not enough").
#[test]
fn fierce_violent_and_rigid() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("fierce", "wipe", 0.925),
            ("wipe violently", "wipe", 0.95),
            ("rigid", "fold", 0.875),
            ("glide over it", "wipe", 0.15),
            ("glide firmly", "wipe", 0.85),
        ],
    );
    assert_steps(&r, &[("too violent", "wipe", -1.0), ("it's too rigid", "fold", -1.0), ("fiercer", "wipe", 1.0)]);
}

/// Two opposite levels in one preference: "firm over gentle", "I'd rather have firm than gentle"
/// are the first (were their average, 50 %); "more firm than gentle", "less gentle than firm"
/// lean to firm (the first was a step up from "gentle", 35 %); "firmer than gentle" stays a step
/// up from gentle.
#[test]
fn a_preference_between_two_opposite_levels() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("I prefer firm over gentle", "wipe", 0.85),
            ("firm over gentle", "wipe", 0.85),
            ("I'd rather have firm than gentle", "wipe", 0.85),
            ("I prefer loose to tight", "fold", 0.15),
            ("more firm than gentle", "wipe", 0.692),
            ("less gentle than firm", "wipe", 0.692),
            ("more loose than tight", "fold", 0.308),
            ("firmer than gentle", "wipe", 0.35),
        ],
    );
}

/// With labels of an amount ("pour a little water" / "pour a lot of water"), "fill it up" is the
/// high level as "fill it right up" is (was a step: "up").
#[test]
fn fill_it_up_is_a_level() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let (lo, hi) = ("pour a little water".to_string(), "pour a lot of water".to_string());
        let ctx = if intense_at_max {
            StyleContext::new("pour", -1.0, 1.0, lo, hi)
        } else {
            StyleContext::new("pour", -1.0, 1.0, hi, lo)
        };
        let ctx = ctx.expect("context").with_previous(Some(0.0));
        for (prompt, want) in [("fill it up", 0.85), ("fill it all the way", 0.85), ("don't fill it up", 0.15)] {
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
            assert!((moved(&ctx, d.z, intense_at_max) + 0.5 - want).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
}

/// In a conversation: "halfway back", "move part of the way back" go half of the way back as "go
/// back a bit" does (were unread or averaged with "halfway"); "too much, undo that" undoes (was a
/// step of "too much"); "between this and the last one" is the middle of the current style and
/// the one before it (was: "the last one" is the current style, kept); "move back from the table"
/// is no undo.
#[test]
fn halfway_back_too_much_undo_and_between_this_and_the_last() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        let loose = conv.ask(&r, "loose fold please").z;
        let tighter = conv.ask(&r, "tighter").z;
        for p in ["too much, halfway back", "halfway back", "go halfway back", "move part of the way back"] {
            let d = conv.clone().ask(&r, p);
            assert!((d.z - (loose + tighter) / 2.0).abs() < 1e-9, "{p}: {}", d.explanation);
        }
        for p in ["too much, undo that", "too far, go back", "move it back"] {
            assert_eq!(conv.clone().ask(&r, p).z, loose, "{p}");
        }
        let d = conv.clone().ask(&r, "between this and the last one");
        assert!((d.z - (loose + tighter) / 2.0).abs() < 1e-9, "{}", d.explanation);
        let d = conv.clone().ask(&r, "move back from the table");
        assert_ne!(d.z, loose, "{}", d.explanation);
    }
}

/// "without any force", "without pressure" are none of it, the gentlest end, and "without much
/// pressure" little of it (were unread); "don't stop pressing", "never stop scrubbing" go on as
/// now (were "stop pressing", the gentlest end); "not even a little firm" is "not firm" (was
/// firm, 68 %).
#[test]
fn without_pressure_dont_stop_and_not_even_a_little() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("without any force", "wipe", 0.0),
            ("wipe without pressure", "wipe", 0.0),
            ("without much pressure", "wipe", 0.15),
            ("not even a little firm", "wipe", 0.325),
            ("stop pressing", "wipe", 0.0),
        ],
    );
    for intense_at_max in [true, false] {
        for prompt in ["don't stop pressing", "never stop scrubbing"] {
            let d = r.decide(&context("wipe", intense_at_max), prompt);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
        }
    }
}

/// A cloth said to hang low hangs loose: "it's hanging too low", "the cloth is hanging low", "it's
/// sagging low" ask for tighter (the first went looser once "too low" became a complaint about a
/// height); "let it hang low" asks for loose; "it's too low" of a height is still a step up.
#[test]
fn a_cloth_hanging_low_hangs_loose() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("it's hanging too low", "fold", 1.0),
            ("the cloth is hanging low", "fold", 1.0),
            ("it's sagging low", "fold", 1.0),
            ("the cloth droops too low", "fold", 1.0),
            ("let it hang lower", "fold", -1.0),
            ("it's too low", "wipe", -1.0),
        ],
    );
    assert_lands(&r, &[("let it hang low", "fold", 0.15)]);
}

#[test]
fn a_style_remembered_in_words_comes_back_by_those_words() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let start = conv.current_z();
        // Nothing remembered yet: kept, and said so.
        let d = conv.ask(&r, "back to the saved one");
        assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, start), "{}", d.explanation);
        assert!(d.explanation.contains("no style has been remembered"), "{}", d.explanation);
        let firm = conv.ask(&r, "wipe firmly").z;
        for prompt in ["remember this one", "save this setting", "keep this in mind", "don't forget this"] {
            let d = conv.ask(&r, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, firm), "{prompt}: {}", d.explanation);
        }
        let light = conv.ask(&r, "much lighter").z;
        assert!(light != firm);
        for prompt in
            ["go back to the one I asked you to remember", "back to the saved setting", "the one I bookmarked"]
        {
            conv.ask(&r, "much lighter");
            let d = conv.ask(&r, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Absolute, firm), "{prompt}: {}", d.explanation);
        }
        // Named styles: the name is the style, whatever its words ("soft" is no pole word here).
        let soft = conv.ask(&r, "wipe very gently").z;
        let d = conv.ask(&r, "save this as soft mode");
        assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, soft), "{}", d.explanation);
        let hard = conv.ask(&r, "as hard as you can").z;
        let d = conv.ask(&r, "call this max mode");
        assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, hard), "{}", d.explanation);
        for (prompt, want) in
            [("go to soft mode", soft), ("max mode", hard), ("soft mode please", soft), ("switch to max mode", hard)]
        {
            let d = conv.ask(&r, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Absolute, want), "{prompt}: {}", d.explanation);
        }
        // An unnamed recall takes the last one remembered.
        conv.ask(&r, "medium pressure");
        let d = conv.ask(&r, "back to the saved one");
        assert_eq!((d.kind, d.z), (DecisionKind::Absolute, hard), "{}", d.explanation);
    }
    // Praise while kept is remembered as liked; a favourite is a name.
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        let tight = conv.ask(&r, "fold it a bit tighter").z;
        conv.ask(&r, "perfect, keep it like that");
        conv.ask(&r, "much looser");
        for prompt in ["the one I liked", "go back to the perfect one", "back to my favourite"] {
            let d = conv.ask(&r, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Absolute, tight), "{prompt}: {}", d.explanation);
            conv.ask(&r, "much looser");
        }
        let loose = conv.current_z();
        conv.ask(&r, "this is my favourite");
        conv.ask(&r, "fold it tightly");
        let d = conv.ask(&r, "my favourite");
        assert_eq!((d.kind, d.z), (DecisionKind::Absolute, loose), "{}", d.explanation);
    }
    // Not a request to remember: a style named beside it, or something else to remember.
    for (prompt, kind) in [
        ("remember to press harder", DecisionKind::Relative),
        ("note that the cloth is too loose", DecisionKind::Relative),
        ("I liked it better before", DecisionKind::Absolute),
    ] {
        let mut conv = reason::Conversation::new(context("wipe", true));
        conv.ask(&r, "wipe firmly");
        let d = conv.ask(&r, prompt);
        assert_eq!(d.kind, kind, "{prompt}: {}", d.explanation);
        assert!(!d.explanation.contains("remember"), "{prompt}: {}", d.explanation);
    }
}

#[test]
fn a_style_remembered_beside_a_change_is_the_one_the_words_point_at() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let c = context("wipe", intense_at_max);
        let mut conv = reason::Conversation::new(c.clone());
        let gentle = conv.ask(&r, "wipe gently").z;
        // The change is made, and the style it leads to remembered.
        let d = conv.ask(&r, "firmer, and remember this");
        assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
        assert!(d.explanation.contains("remembered the new style"), "{}", d.explanation);
        let firmer = d.z;
        assert!(moved(&c, firmer, intense_at_max) > moved(&c, gentle, intense_at_max));
        conv.ask(&r, "much softer");
        let d = conv.ask(&r, "back to the saved one");
        assert_eq!((d.kind, d.z), (DecisionKind::Absolute, firmer), "{}", d.explanation);
        // Said first, the request is of the style before the change.
        let d = conv.ask(&r, "remember this one, then press harder");
        assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
        assert!(d.explanation.contains("remembered the style before it"), "{}", d.explanation);
        assert!(d.z != firmer);
        let d = conv.ask(&r, "go back to the remembered one");
        assert_eq!((d.kind, d.z), (DecisionKind::Absolute, firmer), "{}", d.explanation);
        // A name is not read as a style: "feather" names it, "a bit softer" is a small step.
        let before = conv.current_z();
        let d = conv.ask(&r, "a bit softer, and save it as feather mode");
        assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
        let feather = d.z;
        let small = (moved(&c, before, intense_at_max) - moved(&c, feather, intense_at_max)).abs();
        assert!(small > 0.0 && small < 0.2, "{small}: {}", d.explanation);
        conv.ask(&r, "firm pressure");
        let d = conv.ask(&r, "feather mode");
        assert_eq!((d.kind, d.z), (DecisionKind::Absolute, feather), "{}", d.explanation);
        // "note that …" is no request to remember.
        conv.ask(&r, "note that it is too hard");
        let d = conv.ask(&r, "back to the saved one");
        assert_eq!((d.kind, d.z), (DecisionKind::Absolute, feather), "{}", d.explanation);
    }
}

#[test]
fn the_gas_pedal_is_speed_and_a_pressure_style_keeps_for_it() {
    let r = BuiltinReasoner::default();
    for prompt in ["ease off the gas", "step on the gas", "floor it", "foot off the gas a bit"] {
        for intense_at_max in [true, false] {
            let ctx = context("wipe", intense_at_max);
            let d = r.decide(&ctx, prompt);
            assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, ctx.current()), "{prompt}: {}", d.explanation);
            assert!(d.explanation.contains("speaks of speed"), "{prompt}: {}", d.explanation);
        }
    }
    // "ease off" alone is the pressure's.
    assert_steps(&r, &[("ease off", "wipe", -1.0), ("ease off a little", "fold", -1.0)]);
}

#[test]
fn an_explanation_gives_the_z_the_policy_runs_with_on_a_calibrated_axis() {
    let r = BuiltinReasoner::default();
    // A strongly bent calibration: axis values and policy z differ everywhere but at the ends.
    let c = reason::Calibration::new(vec![-1.0, 0.6, 1.0], vec![0.0, 0.5, 1.0]).unwrap();
    let ctx = context("wipe", true).with_calibration(Some(c)).unwrap();
    let mut conv = reason::Conversation::new(ctx);
    let first = conv.ask(&r, "wipe gently").z;
    let second = conv.ask(&r, "a bit firmer").z;
    conv.ask(&r, "much firmer");
    let shown = |d: &reason::Decision| -> f64 {
        let at = d.explanation.find("(z ").unwrap_or_else(|| panic!("no z in {}", d.explanation)) + 3;
        let end = d.explanation[at..].find([')', ',', ';']).unwrap() + at;
        d.explanation[at..end].parse().unwrap()
    };
    for (prompt, want) in [("undo", second), ("back to the first one", first)] {
        let d = conv.ask(&r, prompt);
        assert_eq!(d.z, want, "{prompt}");
        assert!((shown(&d) - d.z).abs() < 1e-4, "{prompt}: z {} but {}", d.z, d.explanation);
    }
    let d = conv.ask(&r, "remember this one");
    assert!((shown(&d) - d.z).abs() < 1e-4, "z {} but {}", d.z, d.explanation);
}

#[test]
fn enough_with_the_pressure_crank_it_and_how_it_was_when_we_began() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("enough with the pressure", "wipe", -1.0),
            ("enough of the tension already", "fold", -1.0),
            ("crank it", "wipe", 1.0),
            ("crank it!", "fold", 1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let start = conv.current_z();
        conv.ask(&r, "wipe firmly");
        conv.ask(&r, "much lighter");
        // A clause ("how it was"), not a question ("how was it?").
        let d = conv.ask(&r, "how it was when we began");
        assert_eq!((d.kind, d.z), (DecisionKind::Absolute, start), "{}", d.explanation);
        let d = conv.ask(&r, "how firm is it now?");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
    }
}

/// "keep it", "keep it the same" hold the style; "keep going", "keep on" repeat the last step.
#[test]
fn keep_it_holds_the_style_and_keep_going_repeats_the_step() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for (prompt, repeats) in [
            ("keep it", false),
            ("keep that", false),
            ("keep this", false),
            ("keep it there", false),
            ("keep it steady", false),
            ("keep it up", false),
            ("keep at it", false),
            ("keep", false),
            // "keep it the same", "keep everything as it is", "keep going like this" were a
            // repeat of the last step.
            ("keep it the same", false),
            ("keep everything the same", false),
            ("keep it all the same", false),
            ("keep everything as it is", false),
            ("keep going like this", false),
            ("keep going", true),
            ("keep on", true),
            // (Was a normal step of "more", whatever the last step.)
            ("more of the same", true),
        ] {
            let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
            let before = conv.current_z();
            let after = conv.ask(&r, "a bit firmer").z;
            let d = conv.ask(&r, prompt);
            let want = if repeats { after + (after - before) } else { after };
            assert!((d.z - want).abs() < 1e-9, "{prompt}: {} (wanted z {want})", d.explanation);
        }
    }
}

#[test]
fn last_time_is_an_occasion_not_a_word_of_speed() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let d = r.decide(&ctx, "the same as last time but a touch lighter");
        assert_eq!(d.kind, DecisionKind::Relative, "{}", d.explanation);
        assert!(moved(&ctx, d.z, intense_at_max) < -0.1, "{}", d.explanation);
        assert!(!d.explanation.contains("speed"), "{}", d.explanation);
    }
    // "take more time" still speaks of speed.
    let d = r.decide(&context("wipe", true), "take more time");
    assert!(d.explanation.contains("speed"), "{}", d.explanation);
}

#[test]
fn closer_to_one_level_than_another_is_between_them_nearer_the_first() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("closer to firm than medium", "wipe", 0.85 - 0.35 / 3.0),
            ("closer to firm than to medium", "wipe", 0.85 - 0.35 / 3.0),
            ("nearer to loose than tight", "fold", 0.15 + 0.7 / 3.0),
            ("somewhere between medium and firm, closer to firm than medium", "wipe", 0.85 - 0.35 / 3.0),
        ],
    );
    // "closer to the table" is a height, not a comparison of two levels.
    let ctx = context("wipe", true);
    assert_eq!(r.decide(&ctx, "move closer to the table").kind, DecisionKind::Relative);
}

#[test]
fn a_word_of_assent_before_a_new_request_keeps_nothing_and_almost_not_is_barely() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("ok, scrub it", "wipe", 0.875),
            ("good, now scrub it", "wipe", 0.875),
            ("ok now really scrub it", "wipe", 0.875),
        ],
    );
    // "almost not touching" is barely touching (was "not touching", a complaint asking for more);
    // said of what it does now it is still that complaint.
    assert_lands(&r, &[("almost not touching", "wipe", 0.0), ("nearly not pulling", "fold", 0.0)]);
    assert_steps(&r, &[("you're almost not touching it", "wipe", 1.0)]);
    let ctx = context("wipe", true);
    for keep in ["ok", "perfect, thanks", "ok, fine", "good, good", "perfect, keep it like that"] {
        assert_eq!(r.decide(&ctx, keep).kind, DecisionKind::Unchanged, "{keep}");
    }
}

#[test]
fn little_bit_before_a_comparative_and_why_not_are_what_they_mean() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("little bit harder", "wipe", 1.0),
            ("lil bit looser", "fold", -1.0),
            ("why not softer", "wipe", -1.0),
            ("y not softer", "wipe", -1.0),
            ("why not try a bit tighter", "fold", 1.0),
            ("why don't you press harder", "wipe", 1.0),
        ],
    );
    // A step of "a little": no bigger than "a bit".
    let ctx = context("wipe", true);
    let (small, bit) = (r.decide(&ctx, "little bit harder").z, r.decide(&ctx, "a bit harder").z);
    assert!((small - bit).abs() < 1e-9, "{small} vs {bit}");
    // "why so soft" is still a complaint, "why not" alone asks for nothing.
    assert_steps(&r, &[("why so soft", "wipe", 1.0)]);
    assert_eq!(r.decide(&ctx, "why not").kind, DecisionKind::Unchanged);
}

/// A step bounded short of the end it goes toward ("firmer, but not the firmest", "firmer but
/// not max", "a bit firmer but not all the way", "firmer but below the maximum") goes that way
/// and stops short of the end: at most half of the way left to it. (Was read as the level "not
/// the firmest", 80 % of the way, so from 90 % "firmer but not max" went down; "firmer than that,
/// but not as firm as the firmest" went to the firmest.) From the middle it is the plain step;
/// at that end already it keeps the style. "the very first one" is the first one ("slightly
/// firmer than the very first one" was a normal step: "very" read as a degree).
#[test]
fn a_step_bounded_short_of_its_end_goes_that_way_and_stops_short() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let near_end = |first: &str, p: &str| {
            let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
            let from = conv.ask(&r, first).z;
            let ctx = context("wipe", intense_at_max);
            let d = conv.ask(&r, p);
            (moved(&ctx, from, intense_at_max), moved(&ctx, d.z, intense_at_max), d)
        };
        for p in [
            "firmer, but not the firmest",
            "firmer but not max",
            "a bit firmer but not all the way",
            "firmer but below the maximum",
            "firmer than that, but not as firm as the firmest",
        ] {
            let (from, to, d) = near_end("90% pressure", p);
            assert_eq!(d.kind, DecisionKind::Relative, "{p}: {}", d.explanation);
            assert!(to > from + 0.02 && to < 0.5 - 1e-6, "{p}: {from:+.3} -> {to:+.3}: {}", d.explanation);
            let (from, to, d) = near_end("medium", p);
            assert!(to > from + 0.1 && to < 0.5 - 1e-6, "{p} from the middle: {to:+.3}: {}", d.explanation);
            let (_, to, d) = near_end("max pressure", p);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{p} at the end: {to:+.3}: {}", d.explanation);
        }
        let (from, to, d) = near_end("10% pressure", "softer but not the softest");
        assert!(to < from - 0.02 && to > -0.5 + 1e-6, "{from:+.3} -> {to:+.3}: {}", d.explanation);
        let (from, to, _) = near_end("gently", "slightly firmer than the very first one");
        assert!((to - from - r.lexicon().step_small).abs() < 1e-9, "{from:+.3} -> {to:+.3}");
    }
}

/// "set pressure to two thirds", "tension at three quarters" are those shares (were "two" on a
/// dial averaged with the share: 43 %); "the way you did before but firmer", "the same way but
/// firmer" are a normal step ("way" was read as "way firmer", a large one); "yank" is a verb of
/// pulling hard, so "don't yank it" leans gentle and "yank it" intense (were unread).
#[test]
fn shares_after_a_noun_a_manner_and_yanking() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        for task in ["wipe", "fold"] {
            let ctx = context(task, intense_at_max);
            for (prompt, want) in [("set pressure to two thirds", 2.0 / 3.0), ("tension at three quarters", 0.75)] {
                let d = r.decide(&ctx, prompt);
                assert!((moved(&ctx, d.z, intense_at_max) + 0.5 - want).abs() < 1e-6, "{prompt}: {}", d.explanation);
            }
            for prompt in ["wipe it the way you did before but firmer", "the same way but firmer"] {
                let d = r.decide(&ctx, prompt);
                let step = moved(&ctx, d.z, intense_at_max);
                assert!((step - r.lexicon().step_normal).abs() < 1e-9, "{prompt}: {}", d.explanation);
            }
            assert!(moved(&ctx, r.decide(&ctx, "don't yank it").z, intense_at_max) < -0.1);
            assert!(moved(&ctx, r.decide(&ctx, "yank it").z, intense_at_max) > 0.1);
        }
    }
}

/// "tighter than you've ever done", "looser than ever", "firmer than the firmest so far": a step
/// past the style nearest that end of those the conversation has tried (were a step from the
/// current style; "so far" also made it a large one); "as tight as the last one but a little
/// looser" is a small step from it (was kept: "as the last style").
#[test]
fn a_step_past_every_style_so_far_and_as_the_last_one_but_looser() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("fold", intense_at_max);
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        conv.ask(&r, "medium");
        let tightest = conv.ask(&r, "70% tight").z;
        conv.ask(&r, "much looser");
        let d = conv.clone().ask(&r, "tighter than you've ever done");
        let past = moved(&ctx, d.z, intense_at_max) - moved(&ctx, tightest, intense_at_max);
        assert!((past - r.lexicon().step_normal).abs() < 1e-9, "{}", d.explanation);
        let d = conv.clone().ask(&r, "tighter than the tightest so far");
        let past = moved(&ctx, d.z, intense_at_max) - moved(&ctx, tightest, intense_at_max);
        assert!((past - r.lexicon().step_normal).abs() < 1e-9, "{}", d.explanation);
        let now = conv.current_z();
        let d = conv.clone().ask(&r, "as tight as the last one but a little looser");
        let step = moved(&ctx, d.z, intense_at_max) - moved(&ctx, now, intense_at_max);
        assert!((step + r.lexicon().step_small).abs() < 1e-9, "{}", d.explanation);
        // The loosest so far is the style now ("much looser" from 70 %: 35 %): past it.
        let d = conv.ask(&r, "looser than ever");
        let past = moved(&ctx, d.z, intense_at_max) - moved(&ctx, now, intense_at_max);
        assert!((past + r.lexicon().step_normal).abs() < 1e-9, "{}", d.explanation);
    }
}

/// An amount of something no style sets ("cover more area", "use less water", "more passes")
/// changes nothing (each was a step of intensity), and "a few more times", "a couple more times"
/// repeat the last step three and two times (were a normal step of "more", whatever the last
/// step was).
#[test]
fn amounts_of_other_things_and_a_few_more_times() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for p in ["cover more area", "use less water", "more passes", "more strokes please"] {
            let d = r.decide(&ctx, p);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{p}: {}", d.explanation);
        }
        // A noun of this axis after the thing keeps the amount this axis's.
        assert!(moved(&ctx, r.decide(&ctx, "less surface pressure").z, intense_at_max) < -0.1);
        assert!(moved(&ctx, r.decide(&ctx, "more surface contact").z, intense_at_max) > 0.1);
        for (p, times) in [("a few more times", 3.0), ("a couple more times", 2.0)] {
            let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
            conv.ask(&r, "medium");
            let before = conv.current_z();
            let after = conv.ask(&r, "a little softer").z;
            let d = conv.ask(&r, p);
            assert!((d.z - (after + times * (after - before))).abs() < 1e-9, "{p}: {}", d.explanation);
        }
    }
}

/// "redo", "undo the undo" make the change the last undo took back again (were unread, or an
/// undo); with no undo before them they keep the style and say why.
#[test]
fn redo_makes_the_undone_change_again() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        conv.ask(&r, "medium");
        let firm = conv.ask(&r, "much firmer").z;
        let back = conv.ask(&r, "undo").z;
        for p in ["redo", "undo the undo", "redo that please"] {
            let d = conv.clone().ask(&r, p);
            assert_eq!((d.kind, d.z), (DecisionKind::Absolute, firm), "{p}: {}", d.explanation);
        }
        conv.ask(&r, "redo");
        let d = conv.ask(&r, "redo");
        assert_eq!((d.kind, d.z), (DecisionKind::Unchanged, firm), "{}", d.explanation);
        assert!(d.explanation.contains("nothing to redo"), "{}", d.explanation);
        assert_ne!(back, firm);
        let d = r.decide(&context("wipe", intense_at_max), "redo");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
    }
}

/// "softer than my favourite", "soft mode but a bit firmer", "harder than soft mode": a step from
/// the remembered style (went back to it, the step dropped); "firmer than the gentlest one so
/// far", "softer than the firmest you've done": a step from the end of the styles tried that the
/// words after "than" name (was a step past the other end); "not that much", "not so far" after a
/// step take half of it back and "not quite so much" a quarter ("not so much" was a large step
/// back past where the step began).
#[test]
fn steps_from_a_remembered_style_or_an_end_so_far_and_not_that_much() {
    let r = BuiltinReasoner::default();
    let (small, normal) = (r.lexicon().step_small, r.lexicon().step_normal);
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let at = |z: f64| moved(&ctx, z, intense_at_max);
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let soft = conv.ask(&r, "much softer").z;
        conv.ask(&r, "save this as soft mode");
        let fav = conv.ask(&r, "wipe firmly").z;
        conv.ask(&r, "remember this as my favourite");
        conv.ask(&r, "medium pressure");
        for (prompt, from, step) in [
            ("softer than my favourite", fav, -normal),
            ("my favourite, only a bit softer", fav, -small),
            ("soft mode but a bit firmer", soft, small),
            ("harder than soft mode please", soft, normal),
        ] {
            let d = conv.clone().ask(&r, prompt);
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
            assert!((at(d.z) - at(from) - step).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        // Without a step it is the remembered style itself.
        assert_eq!(conv.clone().ask(&r, "back to my favourite").z, fav);
        assert_eq!(conv.clone().ask(&r, "soft mode").z, soft);
        // The ends of the styles tried: soft (the least intense) and firm (the most).
        for (prompt, from, step) in [
            ("firmer than the gentlest one so far", soft, normal),
            ("firmer than the softest yet", soft, normal),
            ("softer than the firmest you've done", fav, -normal),
            ("firmer than the firmest so far", fav, normal),
        ] {
            let d = conv.clone().ask(&r, prompt);
            let want = (at(from) + step).clamp(-0.5, 0.5);
            assert!((at(d.z) - want).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        for (prompt, share) in
            [("not that much", 0.5), ("not so much", 0.5), ("not that far", 0.5), ("not quite so much", 0.25)]
        {
            let mut c = reason::Conversation::new(context("wipe", intense_at_max));
            let start = c.ask(&r, "wipe gently").z;
            let step = c.ask(&r, "now firmer").z - start;
            let d = c.ask(&r, prompt);
            assert!((d.z - (start + step * (1.0 - share))).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
}

/// "loose is good, but a bit tighter", "medium, but a little firmer": the level, then the step
/// from it (the comparative was read as a level and averaged with it: 50 %); "less like a
/// bulldozer" is a step away from it, and "don't wipe like a bulldozer", "stop wiping like a
/// bulldozer" are the negated level (were the bulldozer itself, 95 %); "go back to the tightest
/// one", "the tightest again" are the tightest style tried so far (were the tightest end).
#[test]
fn a_level_then_a_step_likenesses_negated_and_back_to_the_most_so_far() {
    let r = BuiltinReasoner::default();
    let (small, normal) = (r.lexicon().step_small, r.lexicon().step_normal);
    for intense_at_max in [true, false] {
        let at = |ctx: &StyleContext, z: f64| moved(ctx, z, intense_at_max) + 0.5;
        let ctx = context("fold", intense_at_max);
        for (prompt, level, step) in [
            ("loose is good, but a bit tighter", "loose", small),
            ("medium, but a little tighter", "medium", small),
            ("tight, only looser", "tight", -normal),
        ] {
            let d = r.decide(&ctx, prompt);
            let want = at(&ctx, r.decide(&ctx, level).z) + step;
            assert_eq!(d.kind, DecisionKind::Absolute, "{prompt}: {}", d.explanation);
            assert!((at(&ctx, d.z) - want).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        let ctx = context("wipe", intense_at_max);
        assert!(at(&ctx, r.decide(&ctx, "wipe like a bulldozer").z) > 0.85);
        for prompt in ["less like a bulldozer", "don't wipe like a bulldozer", "stop wiping like a bulldozer"] {
            let d = r.decide(&ctx, prompt);
            assert!(at(&ctx, d.z) < 0.4, "{prompt}: {}", d.explanation);
        }
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        conv.ask(&r, "tighter");
        let tightest = conv.ask(&r, "tighter").z;
        conv.ask(&r, "much looser");
        for prompt in ["go back to the tightest one", "the tightest again"] {
            assert_eq!(conv.clone().ask(&r, prompt).z, tightest, "{prompt}");
        }
        let ctx = conv.context.clone();
        assert!(at(&ctx, conv.clone().ask(&r, "the tightest").z) > 0.99);
    }
    // A pole word before a thing handled describes the thing ("it's a heavy blanket" was a
    // complaint, a step toward less; "it's a rough surface, scrub hard" averaged the two), unless
    // it is a word of care ("a delicate fabric").
    for intense_at_max in [true, false] {
        let ctx = context("fold", intense_at_max);
        let d = r.decide(&ctx, "it's a heavy blanket");
        assert_eq!(d.kind, DecisionKind::Unchanged, "{}", d.explanation);
        assert!(moved(&ctx, r.decide(&ctx, "it's a delicate fabric").z, intense_at_max) < -0.3);
        let ctx = context("wipe", intense_at_max);
        let d = r.decide(&ctx, "it's a rough surface, scrub hard");
        assert!(moved(&ctx, d.z, intense_at_max) > 0.35, "{}", d.explanation);
    }
    // Amounts and a middle in everyday words (were unread).
    assert_lands(
        &r,
        &[
            ("a sensible pressure", "wipe", 0.5),
            ("a healthy amount of pressure", "wipe", 0.7),
            ("a generous amount of tension", "fold", 0.8),
            ("like a sledgehammer", "wipe", 0.95),
        ],
    );
}

/// "even more in that direction", "a bit further that way" after a step continue it, whichever
/// way it went ("more" was a step toward more, so after "softer" it went back up); "split the
/// difference" after a change is the middle of the last two styles (was the middle of the
/// range); "in the middle of what you did and the max" is between the current style and the max
/// (was the middle of the middle and the max).
#[test]
fn more_that_way_split_the_difference_and_the_middle_of_now_and_a_level() {
    let r = BuiltinReasoner::default();
    let (small, normal) = (r.lexicon().step_small, r.lexicon().step_normal);
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let at = |z: f64| moved(&ctx, z, intense_at_max) + 0.5;
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let firm = conv.ask(&r, "wipe firmly").z;
        let now = conv.ask(&r, "softer").z;
        assert!((at(firm) - at(now) - normal).abs() < 1e-9);
        for (prompt, step) in [
            ("even more in that direction", -normal),
            ("further that way", -normal),
            ("a bit more in that direction", -small),
        ] {
            let d = conv.clone().ask(&r, prompt);
            assert!((at(d.z) - at(now) - step).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        assert_eq!(conv.clone().ask(&r, "keep it that way").z, now);
        let d = conv.clone().ask(&r, "split the difference");
        assert!((d.z - 0.5 * (firm + now)).abs() < 1e-9, "{}", d.explanation);
        let d = conv.clone().ask(&r, "somewhere in the middle of what you did and the max");
        assert!((at(d.z) - 0.5 * (at(now) + 1.0)).abs() < 1e-9, "{}", d.explanation);
        let d = r.decide(&ctx, "split the difference");
        assert!((at(d.z) - 0.5).abs() < 1e-9, "{}", d.explanation);
    }
}

/// "that's plenty (firm)" is enough, kept (was a large step toward less); set phrases of full
/// effort ("let it rip" was a warning of tearing, "no holding back" a step back); a pole word
/// used as the verb before "more" is a step its way ("smooth it out more" averaged "more" in);
/// "crank the tension" is up; numbers said loosely ("somewhere around 4", "4ish", "from 7 to
/// 5", "make it an 11"), dial points ("up by 2" read "up" as a height, the wrong way on
/// folding) and shares along the range ("halfway up" averaged "up" in).
#[test]
fn enough_full_effort_pole_verbs_and_numbers_said_loosely() {
    let r = BuiltinReasoner::default();
    for prompt in ["that's plenty", "that's plenty firm", "that's plenty of pressure"] {
        for intense_at_max in [true, false] {
            let ctx = context("wipe", intense_at_max).with_previous(Some(0.3));
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.kind, DecisionKind::Unchanged, "{prompt}: {}", d.explanation);
            assert_eq!(d.z, ctx.current(), "{prompt}: {}", d.explanation);
        }
    }
    assert_steps(
        &r,
        &[
            ("let it rip", "wipe", 1.0),
            ("really go at it", "wipe", 1.0),
            ("no holding back", "wipe", 1.0),
            ("hold nothing back", "wipe", 1.0),
            ("lay into it", "wipe", 1.0),
            ("don't let it rip", "wipe", -1.0),
            ("smooth it out more", "fold", -1.0),
            ("crank the tension", "fold", 1.0),
            ("crank the tension down", "fold", -1.0),
            ("with more care", "wipe", -1.0),
            ("with less care", "wipe", 1.0),
            ("beef it up", "wipe", 1.0),
            ("beef up the tension", "fold", 1.0),
        ],
    );
    assert_lands(
        &r,
        &[
            ("give it your all", "wipe", 0.85),
            ("fold it military style", "fold", 0.85),
            ("a hospital corner fold", "fold", 0.85),
            ("fold it so it looks store-bought", "fold", 0.85),
            ("with all your might", "wipe", 0.85),
            ("go at it gently", "wipe", 0.15),
            ("hammer it", "wipe", 0.9),
            ("tickle it", "wipe", 0.1),
            ("somewhere around 4", "fold", 0.4),
            ("roughly a 4", "wipe", 0.4),
            ("4ish", "fold", 0.4),
            ("sevenish", "wipe", 0.7),
            ("from 7 to 5", "fold", 0.5),
            ("go from a 7 to a 5", "wipe", 0.5),
            ("from 70% to 50%", "fold", 0.5),
            ("make it an 11", "wipe", 1.0),
            ("turn it to 11", "fold", 1.0),
            ("set it to 11", "fold", 0.11),
            ("halfway up", "wipe", 0.5),
            ("halfway down", "fold", 0.5),
            ("a quarter of the way up", "fold", 0.25),
        ],
    );
    for task in ["wipe", "fold"] {
        for intense_at_max in [true, false] {
            let ctx = context(task, intense_at_max);
            let at = |z: f64| moved(&ctx, z, intense_at_max) + 0.5;
            let mut conv = reason::Conversation::new(ctx.clone());
            conv.ask(&r, "now 7");
            for (prompt, want) in [("up by 2", 0.9), ("down one", 0.8), ("down 3 points", 0.5), ("up by 15", 0.65)] {
                let d = conv.ask(&r, prompt);
                assert!((at(d.z) - want).abs() < 1e-9, "{task} {prompt}: {}", d.explanation);
            }
        }
    }
}

/// "never mind", "scratch that", "forget the last one", "cancel that" take the last change back
/// (were kept, "scratch that" a warning of damage, "forget the last one" the current style);
/// "back two steps", "go back two" take two back (one, or none); "the one before last", "the
/// second to last one", "the penultimate one" are the style before the current one. A warning
/// stays a warning ("you'll scratch it", "don't scratch that table").
#[test]
fn never_mind_scratch_that_and_the_one_before_last() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("wipe", intense_at_max));
        let first = conv.ask(&r, "wipe firmly").z;
        let second = conv.ask(&r, "softer").z;
        let third = conv.ask(&r, "softer").z;
        for prompt in [
            "never mind",
            "nevermind",
            "scratch that",
            "no, scratch that",
            "forget that",
            "forget the last one",
            "ignore that",
            "cancel that",
            "disregard what I said",
            "the one before last",
            "the second to last one",
            "the penultimate one",
        ] {
            let d = conv.clone().ask(&r, prompt);
            assert_eq!(d.z, second, "{prompt}: {}", d.explanation);
        }
        for prompt in ["back two steps", "go back two", "undo twice"] {
            let d = conv.clone().ask(&r, prompt);
            assert_eq!(d.z, first, "{prompt}: {}", d.explanation);
        }
        for prompt in ["you'll scratch it", "don't scratch that table"] {
            let d = conv.clone().ask(&r, prompt);
            assert!(
                moved(&conv.context, d.z, intense_at_max) < moved(&conv.context, third, intense_at_max) - 0.1,
                "{prompt}: {}",
                d.explanation
            );
        }
    }
}

/// Chat shorthand: "v gentle" and "firm af" say "very" (were the plain level), "super duper soft"
/// is "super soft", "w/o pressure" is without it (was unread), "y so hard" asks why it is so hard
/// (a complaint; was the level), "reaaally hard" is "really hard".
#[test]
fn chat_shorthand_for_very_without_and_why() {
    let r = BuiltinReasoner::default();
    for (shorthand, meant) in [
        ("v gentle", "very gentle"),
        ("firm af", "very firm"),
        ("super duper soft", "super soft"),
        ("wipe w/o pressure", "wipe without pressure"),
        ("y so hard", "why so hard"),
        ("reaaally hard", "really hard"),
        ("wipe w/ more pressure", "wipe with more pressure"),
    ] {
        for intense_at_max in [true, false] {
            let ctx = context("wipe", intense_at_max).with_previous(Some(0.2));
            let (a, b) = (r.decide(&ctx, shorthand), r.decide(&ctx, meant));
            assert_eq!((a.z, a.kind), (b.z, b.kind), "{shorthand}: {} / {meant}: {}", a.explanation, b.explanation);
            assert_ne!(a.kind, DecisionKind::Unchanged, "{shorthand}: {}", a.explanation);
        }
    }
}

/// "as much pressure as possible" is the top (was unread), "as little tension as you can" the
/// bottom (was a plain "little"), "as much slack as it will take" the loosest; "as low as it
/// goes", "as high as you can" are the ends of the height (were 85 %, a plain "low").
#[test]
fn as_much_of_the_axis_as_possible_and_as_low_as_it_goes_are_ends() {
    assert_lands(
        &BuiltinReasoner::default(),
        &[
            ("as much pressure as possible", "wipe", 1.0),
            ("with as much force as you can", "wipe", 1.0),
            ("as little pressure as possible", "wipe", 0.0),
            ("as little tension as you can", "fold", 0.0),
            ("as much slack as it will take", "fold", 0.0),
            ("as much tension as possible", "fold", 1.0),
            ("as low as it goes", "wipe", 1.0),
            ("as high as you can", "wipe", 0.0),
        ],
    );
}

/// Little soil said of the surface ("it's just dusty", "it's only a little dirty", "it's barely
/// dirty") asks for a lighter wipe (was a step toward more, "barely" a complaint of too little
/// contact); dirt said plainly, and cloth left a little wrinkled, are still work left undone;
/// "the middle needs more pressure" speaks of the table's middle (was the range's, averaged in).
#[test]
fn little_soil_asks_for_less_and_plain_dirt_for_more() {
    let r = BuiltinReasoner::default();
    assert_steps(
        &r,
        &[
            ("it's just dusty", "wipe", -1.0),
            ("it's only a little dirty", "wipe", -1.0),
            ("the table is only slightly dirty", "wipe", -1.0),
            ("it's barely dirty", "wipe", -1.0),
            ("it's dirty", "wipe", 1.0),
            ("there's just one spot left", "wipe", 1.0),
            ("it's only a little wrinkled", "fold", 1.0),
            ("you're barely touching it", "wipe", 1.0),
            // the middle of the table, not of the range
            ("the middle needs more pressure", "wipe", 1.0),
            ("the center is still dirty", "wipe", 1.0),
        ],
    );
    assert_lands(&r, &[("the middle is fine", "wipe", 0.5)]);
}

/// A dislike of how it is now asks for the other way: "I hate how loose it is", "I dislike how
/// tight it is", "I hate loose folds" (each was the level it names), "I don't like that it's
/// loose" (was the level); "I love that it's loose" is no complaint.
#[test]
fn dislikes_of_how_it_is_now_ask_for_the_other_way() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("fold", intense_at_max);
        let at = |p: &str| moved(&ctx, r.decide(&ctx, p).z, intense_at_max);
        for (prompt, want) in [
            ("I hate how loose it is", 1.0),
            ("I hate it this loose", 1.0),
            ("I hate loose folds", 1.0),
            ("I dislike how tight it is", -1.0),
            ("I don't like that it's loose", 1.0),
            ("I hate that it's so loose", 1.0),
            ("I love that it's loose", -1.0),
        ] {
            assert!(at(prompt) * want >= 0.15, "{prompt}: {}", r.decide(&ctx, prompt).explanation);
        }
    }
}

/// A level said by a number after a complaint or a step is where to go ("too much, go to 40%"
/// averaged the two, "that's too soft, set it to 8" left the 8 out); "back off to around 60" is
/// the 60 (was a step back); "the full range" names no level (it was the top).
#[test]
fn a_number_after_a_complaint_is_the_level_and_the_full_range_is_none() {
    assert_lands(
        &BuiltinReasoner::default(),
        &[
            ("too much, go to 40%", "wipe", 0.4),
            ("too hard, make it a 2", "wipe", 0.2),
            ("that's too soft, set it to 8", "wipe", 0.8),
            ("firmer, like 70%", "wipe", 0.7),
            ("looser, 3 out of 10", "fold", 0.3),
            ("too tight. 2", "fold", 0.2),
            ("back off to around 60", "wipe", 0.6),
            ("that's a bit much. back off to around 60", "wipe", 0.6),
            ("I want to see the full range: start with the lightest possible.", "wipe", 0.0),
        ],
    );
    let r = BuiltinReasoner::default();
    let ctx = context("wipe", true);
    assert_eq!(r.decide(&ctx, "use the full range").kind, DecisionKind::Unchanged);
    assert_eq!(r.decide(&ctx, "back off to avoid scratching").kind, DecisionKind::Relative);
}

/// A share before "below"/"above"/"over" sizes the step from the level named ("10% below the
/// max" was 20 % below it, "40% over medium" 66 %); "twice as firm as now", "half as hard as
/// before" are large steps from the style now (were kept, as "as firm as before" is).
#[test]
fn shares_from_a_level_and_twice_as_firm_as_now() {
    let r = BuiltinReasoner::default();
    assert_lands(
        &r,
        &[
            ("10% below the max", "wipe", 0.9),
            ("about 10% below the max", "fold", 0.9),
            ("30% above the minimum", "wipe", 0.3),
            ("40% over medium", "fold", 0.9),
            ("10% below the middle", "wipe", 0.4),
        ],
    );
    assert_steps(
        &r,
        &[
            ("twice as firm as now", "wipe", 1.0),
            ("half as hard as before", "wipe", -1.0),
            ("half as tight as it is now", "fold", -1.0),
            ("twice as loose as now", "fold", -1.0),
        ],
    );
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        let (twice, once) = (r.decide(&ctx, "twice as firm as now"), r.decide(&ctx, "firmer"));
        assert!(moved(&ctx, twice.z, intense_at_max) > moved(&ctx, once.z, intense_at_max), "{}", twice.explanation);
        assert_eq!(r.decide(&ctx, "as firm as before").kind, DecisionKind::Unchanged);
    }
}

/// "go back halfway" after a step takes half of it back (was the middle of the range); "that's
/// the sweet spot" keeps the style (was a spot left unwiped, a step toward more).
#[test]
fn back_halfway_and_the_sweet_spot() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        let before = conv.ask(&r, "tighter").z;
        let after = conv.ask(&r, "tighter").z;
        for prompt in ["go back halfway", "too far, go back halfway"] {
            let d = conv.clone().ask(&r, prompt);
            assert!((d.z - 0.5 * (before + after)).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
        let d = conv.clone().ask(&r, "that's the sweet spot");
        assert_eq!((d.z, d.kind), (after, DecisionKind::Unchanged), "{}", d.explanation);
    }
}

/// "worse", "even worse", "ugh, much worse" said alone after a change take it back (were kept,
/// as "that was worse" already did); "undershot", "underdid it" take the step again, as "not far
/// enough" does (were unread).
#[test]
fn worse_alone_undoes_and_undershot_goes_further() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let mut conv = reason::Conversation::new(context("fold", intense_at_max));
        let before = conv.context.current();
        let after = conv.ask(&r, "tighter").z;
        for prompt in ["worse", "even worse", "ugh, much worse"] {
            let d = conv.clone().ask(&r, prompt);
            assert_eq!(d.z, before, "{prompt}: {}", d.explanation);
        }
        for prompt in ["undershot", "underdid it", "you undershot"] {
            let d = conv.clone().ask(&r, prompt);
            assert!((d.z - (2.0 * after - before)).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
}

/// "the same but on the other side", "the other side of the table" name a place (went to the
/// other end of the range); "the other side of the range", "the other end" still do.
#[test]
fn the_other_side_of_the_table_is_a_place_not_an_end() {
    let r = BuiltinReasoner::default();
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max).with_previous(Some(-0.7));
        for prompt in ["the same but on the other side", "the other side of the table"] {
            let d = r.decide(&ctx, prompt);
            assert_eq!(d.z, ctx.current(), "{prompt}: {}", d.explanation);
        }
        for prompt in ["the other side of the range", "the other end"] {
            let d = r.decide(&ctx, prompt);
            assert!((d.z - ctx.current()).abs() > 1.0, "{prompt}: {}", d.explanation);
        }
    }
}

/// Formal requests: "by a small amount" is a small step, "by a large amount" a large one (each
/// read "small"/"large" as a level and averaged it in), "by a moderate amount" a normal one;
/// "apply pressure at 40 percent" is the 40 % ("apply pressure", a step toward more, was averaged
/// with it), while "apply pressure" alone stays that step.
#[test]
fn steps_by_an_amount_and_pressure_applied_at_a_level() {
    let r = BuiltinReasoner::default();
    let lex = r.lexicon();
    let (small, normal, large) = (lex.step_small, lex.step_normal, lex.step_large);
    for intense_at_max in [true, false] {
        let ctx = context("wipe", intense_at_max);
        for (prompt, want) in [
            ("decrease the pressure by a small amount", -small),
            ("reduce it by a tiny amount", -small),
            ("increase it by a moderate amount", normal),
            ("lower the pressure by a significant amount", -large),
            ("Increase the intensity by a large amount.", large),
        ] {
            let d = r.decide(&ctx, prompt);
            assert!((moved(&ctx, d.z, intense_at_max) - want).abs() < 1e-9, "{prompt}: {}", d.explanation);
        }
    }
    assert_lands(
        &r,
        &[
            ("apply pressure at 40 percent", "wipe", 0.4),
            ("apply pressure of 7 out of 10", "wipe", 0.7),
            ("use tension around 30%", "fold", 0.3),
        ],
    );
    assert_steps(&r, &[("apply pressure", "wipe", 1.0)]);
}
