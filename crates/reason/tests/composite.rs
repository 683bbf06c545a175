//! The built-in reasoner on a latent over two named styles (height and speed): composite prompts
//! change only the axes they name, each the way a person means, whichever end of each axis's z
//! range holds which style.

use reason::{
    BuiltinReasoner, Conversation, DecisionKind, NamedAxis, Reasoner, SpaceConversation, StyleContext, StyleSpace,
};

/// The labels `eval` gives an axis's two ends: which shows the lower and which the higher value.
fn axis(name: &str, unit: &str, z: (f64, f64), low_at_min: bool) -> NamedAxis {
    let low = format!("low {name} ({name} 0.050 {unit})");
    let high = format!("high {name} ({name} 0.150 {unit})");
    let (at_min, at_max) = if low_at_min { (low, high) } else { (high, low) };
    NamedAxis {
        name: name.into(),
        unit: unit.into(),
        context: StyleContext::new("wipe the table", z.0, z.1, at_min, at_max).expect("context"),
    }
}

/// Both orientations of each axis.
fn spaces() -> Vec<(StyleSpace, [bool; 2])> {
    let mut out = Vec::new();
    for h in [true, false] {
        for s in [true, false] {
            let axes = vec![axis("height", "m", (-1.0, 1.0), h), axis("speed", "m/s", (-0.5, 2.0), s)];
            out.push((StyleSpace::new("wipe the table", axes).expect("space"), [h, s]));
        }
    }
    out
}

/// Where z puts an axis between its lowest (0) and highest (1) value.
fn value(space: &StyleSpace, k: usize, z: f64, low_at_min: bool) -> f64 {
    let c = &space.axes[k].context;
    let p = (z - c.z_min) / c.range();
    if low_at_min {
        p
    } else {
        1.0 - p
    }
}

#[test]
fn absolute_composite_prompts_place_each_axis_on_its_own() {
    let r = BuiltinReasoner::default();
    // (prompt, height, speed): < 0.5 low, > 0.5 high, None: not named (kept at the middle)
    let cases: &[(&str, Option<bool>, Option<bool>)] = &[
        ("wipe firmly but slowly", Some(false), Some(false)),
        ("wipe gently and quickly", Some(true), Some(true)),
        ("press hard and move fast", Some(false), Some(true)),
        ("a light, slow wipe", Some(true), Some(false)),
        ("firm pressure at a leisurely pace", Some(false), Some(false)),
        ("go fast with minimal pressure", Some(true), Some(true)),
        ("heavy pressure, brisk pace", Some(false), Some(true)),
        ("wipe slowly", None, Some(false)),
        ("wipe lightly", Some(true), None),
        ("as fast as possible", None, Some(true)),
        ("lower the speed", None, Some(false)),
        ("increase the pressure", Some(false), None),
        // One clause naming both axes: each reads the words around its own.
        ("wipe at a slow pace with firm pressure", Some(false), Some(false)),
        ("a quick light wipe", Some(true), Some(true)),
        ("very fast strokes and very gentle contact", Some(true), Some(true)),
        // A hedged word ("-ish") names its axis like the word itself.
        ("slowish", None, Some(false)),
        // A colon after a clause's first word names what follows.
        ("speed: fast, pressure: low", Some(true), Some(true)),
        ("height: low", Some(false), None),
        ("quickish, with firm-ish pressure", Some(false), Some(true)),
        // A word of one axis before another axis's noun describes that noun ("relaxed" went to
        // the height, the speed was unread).
        ("press hard at a relaxed pace", Some(false), Some(false)),
        ("relaxed pace, firm pressure", Some(false), Some(false)),
        ("at an easy pace", None, Some(false)),
        ("a gentle speed and firm pressure", Some(false), Some(false)),
        ("light pressure at an intense pace", Some(true), Some(true)),
        ("at a breakneck pace", None, Some(true)),
        ("energetically", Some(false), None),
    ];
    for (space, [h, s]) in spaces() {
        for &(prompt, want_h, want_s) in cases {
            let d = SpaceConversation::new(space.clone()).ask(&r, prompt);
            assert_eq!(d.axes.len(), 2);
            for (k, want, low_at_min) in [(0, want_h, h), (1, want_s, s)] {
                let v = value(&space, k, d.axes[k].z, low_at_min);
                let what = format!("{prompt:?} {} (orientation {low_at_min}): {v:.2} {d:?}", space.axes[k].name);
                match want {
                    Some(true) => assert!(v > 0.6, "{what}"),
                    Some(false) => assert!(v < 0.4, "{what}"),
                    None => {
                        assert_eq!(d.axes[k].kind, DecisionKind::Unchanged, "{what}");
                        assert!((v - 0.5).abs() < 1e-12, "{what}");
                    }
                }
            }
        }
    }
}

/// A prompt longer than the reasoner reads keeps every axis and says why.
#[test]
fn a_prompt_too_long_keeps_every_axis() {
    let r = BuiltinReasoner::default();
    let (space, _) = spaces().remove(0);
    let mut conv = SpaceConversation::new(space);
    conv.set_z(&[0.3, 0.5]);
    let prompt = "firmer and faster ".repeat(200);
    let d = conv.ask(&r, &prompt);
    assert_eq!(d.z(), vec![0.3, 0.5], "{d:?}");
    assert!(d.axes.iter().all(|a| a.kind == DecisionKind::Unchanged), "{d:?}");
    assert!(d.explanation.contains("characters long"), "{}", d.explanation);
}

/// A limit after "but" makes a small step of the axis it limits and keeps the other.
#[test]
fn a_limited_step_is_a_small_step_of_its_axis() {
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        for (prompt, axis, up) in [
            ("faster but not too much", 1, true),
            ("more pressure, but not too much", 0, false),
            ("slower, but not too slow", 1, false),
        ] {
            let mut conv = SpaceConversation::new(space.clone());
            conv.set_z(&[0.0, 0.75]);
            let before = [value(&space, 0, 0.0, h), value(&space, 1, 0.75, s)];
            let d = conv.ask(&r, prompt);
            let other = 1 - axis;
            let now = value(&space, axis, d.axes[axis].z, [h, s][axis]);
            let step = now - before[axis];
            assert!(step.abs() > 0.05 && step.abs() < 0.15 && (step > 0.0) == up, "{prompt}: {step:+.3} {d:?}");
            assert_eq!(d.axes[other].kind, DecisionKind::Unchanged, "{prompt}: {d:?}");
        }
    }
}

#[test]
fn a_clause_naming_both_axes_gives_each_its_own_modifiers() {
    let r = BuiltinReasoner::default();
    let (space, [h, s]) = spaces().remove(0);
    let d = SpaceConversation::new(space.clone()).ask(&r, "wipe at medium speed with very strong pressure");
    let (vh, vs) = (value(&space, 0, d.axes[0].z, h), value(&space, 1, d.axes[1].z, s));
    assert!((vs - 0.5).abs() < 0.05, "\"medium\" is the speed's: {vs:.2} {d:?}");
    assert!(vh < 0.2, "\"very strong\" is the pressure's: {vh:.2} {d:?}");
}

#[test]
fn relative_prompts_step_the_named_axis_and_keep_the_other_exactly() {
    // (prompt, change of height, change of speed), +1 up, -1 down, 0 kept exactly.
    let cases: &[(&str, i32, i32)] = &[
        ("a bit faster, same pressure", 0, 1),
        ("a little firmer", -1, 0),
        ("slow down a bit", 0, -1),
        ("speed it up", 0, 1),
        ("pick up the pace", 0, 1),
        ("lighter", 1, 0),
        ("press harder but keep the speed", -1, 0),
        ("slower and firmer", -1, -1),
        ("not so fast", 0, -1),
        ("ease off the pressure a little", 1, 0),
        ("same speed, a bit softer", 1, 0),
        ("a bit quicker than before", 0, 1),
    ];
    assert_relative_steps(cases);
}

#[test]
fn a_request_not_to_hurry_or_press_so_hard_is_a_step_back() {
    // "no need to …", "you don't have to …": a request not to, like "don't …"; a question about
    // the hurry, or saying what it does, is a complaint; the particle of "push down" is not a
    // step down.
    let cases: &[(&str, i32, i32)] = &[
        ("no need to hurry", 0, -1),
        ("no need to rush", 0, -1),
        ("you don't have to go so fast", 0, -1),
        ("you needn't hurry", 0, -1),
        ("what's the rush?", 0, -1),
        ("there's no need to press so hard", 1, 0),
        ("you don't need to push that hard", 1, 0),
        ("no need to be so slow", 0, 1),
        ("push down a bit more", -1, 0),
        ("bear down a little more", -1, 0),
        ("on the double", 0, 1),
        // Saying what it does is a complaint; the subject carries over "and".
        ("it's slow", 0, 1),
        ("you're being hasty", 0, -1),
        ("that's rough and slow", 1, 1),
        ("the speed is slow", 0, 1),
        ("the pressure is light", -1, 0),
    ];
    assert_relative_steps(cases);
}

/// Each (prompt, change of height, change of speed) from the same start, in every orientation of
/// the axes: +1 a relative step up, -1 down, 0 kept exactly.
fn assert_relative_steps(cases: &[(&str, i32, i32)]) {
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        for &(prompt, dh, ds) in cases {
            let mut conv = SpaceConversation::new(space.clone());
            let start = vec![0.1, 0.4];
            conv.set_z(&start);
            let d = conv.ask(&r, prompt);
            for (k, want, low_at_min) in [(0, dh, h), (1, ds, s)] {
                let moved = value(&space, k, d.axes[k].z, low_at_min) - value(&space, k, start[k], low_at_min);
                let what =
                    format!("{prompt:?} {} (orientation {low_at_min}): moved {moved:.3}; {d:?}", space.axes[k].name);
                match want {
                    0 => assert_eq!(d.axes[k].z, start[k], "{what}"),
                    1 => assert!(moved > 0.05 && d.axes[k].kind == DecisionKind::Relative, "{what}"),
                    _ => assert!(moved < -0.05 && d.axes[k].kind == DecisionKind::Relative, "{what}"),
                }
            }
        }
    }
}

/// Clauses that name no axis go where a person means them: not to an axis the prompt asks to hold
/// ("a bit more, same speed" is about the pressure), to every axis where the prompt says so
/// ("medium on both"), and a clause that is only an axis's name shares the words of the clause
/// before it ("medium pressure and speed").
#[test]
fn clauses_that_name_no_axis_go_where_the_prompt_means_them() {
    // Relative, from a start: +1 up, -1 down, 0 kept exactly (height down = more pressure).
    let steps: &[(&str, i32, i32)] = &[
        ("a bit more, same speed", -1, 0),
        ("same speed but a little more", -1, 0),
        ("keep the pace, a bit less", 1, 0),
        ("ease off a little but keep the pace", 1, 0),
        ("faster, and a bit more", 0, 1),
        ("both a bit lower", -1, -1),
        ("a bit more pressure and speed", -1, 1),
        // A correction takes back what came before it, on every axis.
        ("firmer, no wait, a bit faster", 0, 1),
        // A negated change holds that axis ("without slowing down" is not "faster").
        ("press harder without slowing down", -1, 0),
        ("slower but not lighter", 0, -1),
        ("twice as fast", 0, 1),
        // Set phrases and typing slips belong to their axis.
        ("step on it", 0, 1),
        ("give it some elbow grease", -1, 0),
        ("put your back into it but keep the pace", -1, 0),
        ("don't rush it", 0, -1),
        ("fastr", 0, 1),
        ("a bit slowr, same pressure", 0, -1),
        // What "without" leaves alone is held; "strokes" is the motion, not a gentle verb; "easy
        // on the speed" is less speed.
        ("slow it down without changing the pressure", 0, -1),
        ("quicker strokes", 0, 1),
        ("take it easy on the speed", 0, -1),
        ("go easy on the pressure", 1, 0),
        ("slower without pressing harder", 0, -1),
        ("pick it up", 0, 1),
        ("take longer", 0, -1),
        // What it is doing now, said as a complaint: the other way.
        ("you're rushing", 0, -1),
        ("half the speed", 0, -1),
        ("double the speed", 0, 1),
        ("you're barely pressing", -1, 0),
        ("you're crawling and barely touching it", -1, 1),
    ];
    // Absolute: where each axis lands between its lowest (0) and highest (1) value.
    let places: &[(&str, f64, f64)] = &[
        ("medium on both", 0.5, 0.5),
        ("medium pressure and speed", 0.5, 0.5),
        ("high pressure and speed", 0.15, 0.85),
        ("everything at maximum", 0.0, 1.0),
        // A level named by a set phrase; the end of a comparison shared by both axes.
        ("take your time, same pressure", 0.5, 0.15),
        ("as light and as slow as possible", 1.0, 0.0),
        ("as gently and slowly as possible", 1.0, 0.0),
        ("pressure 8/10, speed 3 out of 10", 0.2, 0.3),
    ];
    assert_relative_steps(steps);
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        for &(prompt, vh, vs) in places {
            let d = SpaceConversation::new(space.clone()).ask(&r, prompt);
            for (k, want, low_at_min) in [(0, vh, h), (1, vs, s)] {
                let v = value(&space, k, d.axes[k].z, low_at_min);
                assert!((v - want).abs() < 0.16, "{prompt:?} {} ({low_at_min}): {v:.2}; {d:?}", space.axes[k].name);
            }
        }
    }
}

/// Work left undone and a cleaner result asked for speak of the pressure: beside a clause of
/// speed ("there's still a stain, go faster" was only faster: the clause went with its
/// neighbour, whose axis does not read it) and after a turn that changed only the speed ("you
/// missed a spot" after "faster" kept every axis: it went to the axis the last turn moved).
#[test]
fn work_left_undone_speaks_of_the_pressure_beside_or_after_speed() {
    assert_relative_steps(&[
        ("there's still a stain, go faster", -1, 1),
        ("you missed a spot and slow down a bit", -1, -1),
        ("make it cleaner, and go faster", -1, 1),
        ("the stain is stubborn", -1, 0),
    ]);
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        let mut conv = SpaceConversation::new(space.clone());
        conv.ask(&r, "faster");
        let before = conv.ask(&r, "a bit faster").z();
        let d = conv.ask(&r, "you missed a spot");
        let lower = value(&space, 0, d.axes[0].z, h) - value(&space, 0, before[0], h);
        assert!(lower < -0.05, "height ({h}): moved {lower:.3}; {d:?}");
        assert_eq!(d.axes[1].z, before[1], "speed ({s}) kept; {d:?}");
    }
}

/// A bound after "but" bounds the step before it ("firmer but not max, and a bit faster": the
/// pressure steps and stops short of its end, the speed takes a small step; the bound went with
/// the speed clause after it, which read "not max, a bit faster" as a level of 82 %); "speed
/// like a 7", "pressure around 6" are those levels of their axis (were unread).
#[test]
fn a_bound_after_but_bounds_the_step_before_it_and_levels_like_a_7() {
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        // Near the firm end (the height 10 % of the way up from its lowest): a plain step would
        // reach the end.
        let mut conv = SpaceConversation::new(space.clone());
        conv.set_z(&[if h { -0.8 } else { 0.8 }, 0.4]);
        let before = conv.current_z().to_vec();
        let d = conv.ask(&r, "press harder but not max, and a bit faster");
        let firmer = value(&space, 0, before[0], h) - value(&space, 0, d.axes[0].z, h);
        let faster = value(&space, 1, d.axes[1].z, s) - value(&space, 1, before[1], s);
        assert!(firmer > 0.02 && value(&space, 0, d.axes[0].z, h) > 0.04, "height ({h}): {d:?}");
        assert!(faster > 0.05 && faster < 0.15 && d.axes[1].kind == DecisionKind::Relative, "speed ({s}): {d:?}");
        let d = SpaceConversation::new(space.clone()).ask(&r, "speed like a 7");
        assert!((value(&space, 1, d.axes[1].z, s) - 0.7).abs() < 1e-9, "{d:?}");
        let d = SpaceConversation::new(space.clone()).ask(&r, "pressure around 6");
        assert!((value(&space, 0, d.axes[0].z, h) - 0.4).abs() < 1e-9, "{d:?}");
    }
}

/// "keep everything the same", "keep it all the same" right after a step hold every axis (the
/// axis the step moved repeated it).
#[test]
fn keep_everything_the_same_holds_every_axis() {
    let r = BuiltinReasoner::default();
    for (space, _) in spaces() {
        for prompt in ["keep everything the same", "keep it all the same", "keep the pressure the same"] {
            let mut conv = SpaceConversation::new(space.clone());
            conv.ask(&r, "a bit faster and a bit firmer");
            let before = conv.ask(&r, "faster").z();
            let d = conv.ask(&r, prompt);
            assert_eq!(d.z(), before, "{prompt}: {d:?}");
        }
    }
}

/// The end labels carry the demonstrated values ("low height (height 0.050 m)"), so a prompt
/// asking for a value in a compatible unit is placed between them linearly, on the axis whose
/// unit it is, whether or not it names the axis.
#[test]
fn values_in_the_labels_units_are_placed_between_the_ends() {
    let r = BuiltinReasoner::default();
    // (prompt, height, speed) between the lowest (0) and highest (1) value; None: kept.
    let cases: &[(&str, Option<f64>, Option<f64>)] = &[
        ("height 0.08 m", Some(0.3), None),
        ("wipe at a height of 12 cm", Some(0.7), None),
        ("sweep at 12 cm/s", None, Some(0.7)),
        ("8 cm above the table, 0.06 m per second", Some(0.3), Some(0.1)),
        ("speed 100 mm/s and height 50 mm", Some(0.0), Some(0.5)),
        // A bare number after the name the labels give their values ("speed 0.150 m/s").
        ("speed 0.12", None, Some(0.7)),
        ("set the height to 0.07", Some(0.2), None),
        // Outside the labelled range: clamped to its end.
        ("a height of 30 cm", Some(1.0), None),
    ];
    for (space, [h, s]) in spaces() {
        for &(prompt, want_h, want_s) in cases {
            let d = SpaceConversation::new(space.clone()).ask(&r, prompt);
            for (k, want, low_at_min) in [(0, want_h, h), (1, want_s, s)] {
                let v = value(&space, k, d.axes[k].z, low_at_min);
                let what = format!("{prompt:?} {} ({low_at_min}): {v:.3}; {d:?}", space.axes[k].name);
                match want {
                    Some(w) => {
                        assert!((v - w).abs() < 1e-9, "{what}");
                        assert_eq!(d.axes[k].kind, DecisionKind::Absolute, "{what}");
                    }
                    None => assert_eq!(d.axes[k].kind, DecisionKind::Unchanged, "{what}"),
                }
            }
        }
    }
    // A change by a quantity is a relative step, not a target.
    assert_relative_steps(&[("2 cm lower", -1, 0)]);
}

#[test]
fn undo_takes_back_the_axes_the_last_prompt_changed() {
    let r = BuiltinReasoner::default();
    let (space, _) = spaces().remove(0);
    let mut conv = SpaceConversation::new(space);
    let first = conv.ask(&r, "wipe firmly but slowly").z();
    let faster = conv.ask(&r, "much faster").z();
    assert_eq!(faster[0], first[0]);
    assert_ne!(faster[1], first[1]);
    let back = conv.ask(&r, "undo that");
    assert_eq!(back.z(), first, "{back:?}");
}

#[test]
fn the_opposite_corrects_the_axes_the_last_prompt_changed() {
    let r = BuiltinReasoner::default();
    let (space, _) = spaces().remove(0);
    let mut conv = SpaceConversation::new(space);
    conv.set_z(&[0.0, 0.5]);
    let faster = conv.ask(&r, "a bit faster").z();
    let back = conv.ask(&r, "the opposite").z();
    assert_eq!(back[0], 0.0, "the height was not changed last");
    // A correction of the direction: the same step from 0.5 the other way.
    assert!((back[1] - (1.0 - faster[1])).abs() < 1e-9 && faster[1] > 0.5, "{faster:?} → {back:?}");
}

#[test]
fn again_repeats_the_axes_the_last_prompt_changed() {
    let r = BuiltinReasoner::default();
    let (space, _) = spaces().remove(0);
    let mut conv = SpaceConversation::new(space);
    conv.set_z(&[0.0, 0.5]);
    let first = conv.ask(&r, "a bit faster");
    let step = first.axes[1].z - 0.5;
    assert!(step > 0.0 && first.axes[0].z == 0.0, "{first:?}");
    let again = conv.ask(&r, "again");
    assert_eq!(again.axes[0].z, 0.0, "the height was not changed last: {again:?}");
    assert!((again.axes[1].z - first.axes[1].z - step).abs() < 1e-9, "{again:?}");
    // "keep the speed" holds it, even right after a speed step ("keep going" would repeat it).
    let z_speed = conv.current_z()[1];
    let held = conv.ask(&r, "keep the speed");
    assert_eq!(held.axes[1].z, z_speed, "{held:?}");
    assert_eq!(held.axes[1].kind, DecisionKind::Unchanged, "{held:?}");
    let firmer = conv.ask(&r, "a little firmer");
    assert_ne!(firmer.axes[0].z, 0.0);
    let z_speed = firmer.axes[1].z;
    let again = conv.ask(&r, "once more");
    assert_eq!(again.axes[1].z, z_speed, "now the speed was not changed last: {again:?}");
    assert!(again.axes[0].z < firmer.axes[0].z, "{again:?}");
}

#[test]
fn a_space_of_one_axis_decides_as_the_one_style_reasoner_does() {
    let r = BuiltinReasoner::default();
    let labels = reason::Labels::builtin();
    let firm = labels.first_for_style("wipe", 0.05, 1e-6).unwrap().to_string();
    let light = labels.first_for_style("wipe", 0.15, 1e-6).unwrap().to_string();
    let ctx = StyleContext::new("wipe", -1.0, 1.0, light, firm).unwrap().with_previous(Some(0.2));
    let space =
        StyleSpace::new("wipe", vec![NamedAxis { name: "height".into(), unit: "m".into(), context: ctx.clone() }])
            .unwrap();
    let lines = reason::parse_prompts(reason::BUILTIN_WIPE_PROMPTS, "wipe").unwrap();
    let prompts = lines.iter().map(|l| match l {
        reason::PromptLine::Absolute(a) => a.prompt.clone(),
        reason::PromptLine::Relative(r) => r.prompt.clone(),
    });
    for p in prompts {
        let one = Conversation::new(ctx.clone()).ask(&r, &p);
        let many = SpaceConversation::new(space.clone()).ask(&r, &p);
        assert_eq!(many.axes, vec![one], "{p}");
    }
}

#[test]
fn an_axis_named_nowhere_is_read_by_its_name_and_a_one_style_reasoner_keeps_every_axis() {
    let r = BuiltinReasoner::default();
    let axes = vec![axis("height", "m", (0.0, 1.0), true), axis("width", "m", (0.0, 1.0), true)];
    let space = StyleSpace::new("wipe", axes).unwrap();
    let d = SpaceConversation::new(space.clone()).ask(&r, "more width");
    assert_eq!(d.axes[0].kind, DecisionKind::Unchanged, "{d:?}");
    assert!(d.axes[1].z > 0.5, "{d:?}");
    let d = SpaceConversation::new(space.clone()).ask(&r, "wipe firmly");
    assert_eq!(d.axes[1].kind, DecisionKind::Unchanged, "{d:?}");
    assert!(d.axes[0].z < 0.4, "firm = the lowest height: {d:?}");

    // A reasoner that reads one axis only: every axis keeps its value, with the reason.
    struct OneAxis;
    impl Reasoner for OneAxis {
        fn name(&self) -> String {
            "one-axis".into()
        }
        fn decide(&self, ctx: &StyleContext, _: &str) -> reason::Decision {
            ctx.fallback("unused")
        }
    }
    let mut conv = SpaceConversation::new(space);
    conv.set_z(&[0.3, 0.7]);
    let d = conv.ask(&OneAxis, "wipe firmly");
    assert_eq!(d.z(), vec![0.3, 0.7]);
    assert!(d.error().is_some_and(|e| e.contains("one style axis")), "{d:?}");
    // Wrong lengths and non-finite values of `set_z` are ignored.
    conv.set_z(&[0.1]);
    conv.set_z(&[f64::NAN, 0.2]);
    assert_eq!(conv.current_z(), vec![0.3, 0.7]);
}

#[test]
fn a_space_needs_distinct_named_axes() {
    assert!(StyleSpace::new("wipe", vec![]).is_err());
    let a = axis("speed", "m/s", (0.0, 1.0), true);
    assert!(StyleSpace::new("wipe", vec![a.clone(), a]).is_err());
}

/// "z = (0.3, -0.2)": the policy's z written out, one value per axis (clamped to each axis's
/// range); a number of values other than the axes' keeps every axis and says why.
#[test]
fn the_latent_written_out_sets_every_axis_or_none() {
    let r = BuiltinReasoner::default();
    for (space, _) in spaces() {
        for prompt in ["z = (0.3, -0.2)", "z = 0.3, -0.2", "latent z is 0.3 and -0.2"] {
            let d = r.decide_space(&space, prompt);
            assert_eq!(d.z(), vec![0.3, -0.2], "{prompt}: {}", d.explanation);
            assert!(d.axes.iter().all(|a| a.kind == DecisionKind::Absolute), "{prompt}: {}", d.explanation);
        }
        let d = r.decide_space(&space, "z = [5, -5]");
        assert_eq!(d.z(), vec![1.0, -0.5], "{}", d.explanation);
        for prompt in ["z = 0.3", "z = 0.1, 0.2, 0.3"] {
            let d = r.decide_space(&space, prompt);
            let kept: Vec<f64> = space.axes.iter().map(|a| a.context.current()).collect();
            assert_eq!(d.z(), kept, "{prompt}: {}", d.explanation);
            assert!(d.explanation.contains("2 dimensions"), "{prompt}: {}", d.explanation);
        }
    }
}

/// "Back to the start", "reset": every axis returns to the style the conversation began with,
/// not only the axes the last prompt changed.
#[test]
fn back_to_the_start_resets_every_axis() {
    let r = BuiltinReasoner::default();
    for (space, _) in spaces() {
        let mut conv = SpaceConversation::new(space.clone());
        let start: Vec<f64> = space.axes.iter().map(|a| a.context.current()).collect();
        conv.ask(&r, "press harder");
        let moved = conv.ask(&r, "faster").z();
        assert!(moved[0] != start[0] && moved[1] != start[1], "{moved:?}");
        for prompt in ["back to the start", "reset"] {
            let d = conv.ask(&r, prompt);
            assert_eq!(d.z(), start, "{prompt}: {}", d.explanation);
            conv.ask(&r, "slower and lighter");
        }
    }
}

/// "firm but gentle" on height and speed is read on the height axis as on a one-style latent: a
/// level qualified by the other side, a third of the way toward it (the clauses were joined
/// with a comma, and the two levels averaged); the speed said beside it counts on its own.
#[test]
fn a_level_qualified_after_but_is_qualified_on_its_axis() {
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        let d = r.decide_space(&space, "firm but gentle, and faster");
        let height = value(&space, 0, d.axes[0].z, h);
        // Firm is low (85 % of the way to the low height); gentle 15 %: a third of the way back.
        let firm = 1.0 - 0.85;
        assert!((height - (firm + (0.85 - 0.15) / 3.0)).abs() < 1e-9, "{}", d.explanation);
        assert!(value(&space, 1, d.axes[1].z, s) > 0.5, "{}", d.explanation);
    }
}

/// "as fast as you can with light pressure": the comparison's tail stays with the speed (it went
/// to the height, leaving "as fast as", 85 %); two bounds of one axis are their middle; "the
/// other extreme" is the far end of every axis.
#[test]
fn a_comparison_tail_bounds_and_the_other_extreme_per_axis() {
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        for prompt in ["as fast as you can with light pressure", "as fast as possible with light pressure"] {
            let d = r.decide_space(&space, prompt);
            assert!((value(&space, 1, d.axes[1].z, s) - 1.0).abs() < 1e-9, "{prompt}: {}", d.explanation);
            assert!(value(&space, 0, d.axes[0].z, h) > 0.8, "{prompt}: {}", d.explanation);
        }
        let d = r.decide_space(&space, "more than medium speed but less than max");
        assert!((value(&space, 1, d.axes[1].z, s) - 0.75).abs() < 1e-9, "{}", d.explanation);
        assert_eq!(d.axes[0].kind, DecisionKind::Unchanged, "{}", d.explanation);
        let mut conv = SpaceConversation::new(space.clone());
        conv.ask(&r, "wipe firmly and quickly");
        let d = conv.ask(&r, "the other extreme");
        // Firm is the low height, quick the high speed: the other ends are the high height and
        // the low speed.
        assert!((value(&space, 0, d.axes[0].z, h) - 1.0).abs() < 1e-9, "{}", d.explanation);
        assert!(value(&space, 1, d.axes[1].z, s).abs() < 1e-9, "{}", d.explanation);
    }
}

/// "speed 8" is the level 8 of 10 of the speed (was unread), and "pressure 3, speed 8" sets both;
/// "lose a bit of pressure" is a small step toward less pressure, a higher pad (was the level
/// "a bit of pressure", 20 %).
#[test]
fn a_bare_level_of_each_axis_and_the_amount_of_a_change() {
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        let d = r.decide_space(&space, "speed 8");
        assert!((value(&space, 1, d.axes[1].z, s) - 0.8).abs() < 1e-9, "{}", d.explanation);
        assert_eq!(d.axes[0].kind, DecisionKind::Unchanged, "{}", d.explanation);
        let d = r.decide_space(&space, "pressure 3, speed 8");
        assert!((value(&space, 1, d.axes[1].z, s) - 0.8).abs() < 1e-9, "{}", d.explanation);
        assert!((value(&space, 0, d.axes[0].z, h) - 0.7).abs() < 1e-9, "{}", d.explanation);
        let d = r.decide_space(&space, "lose a bit of pressure");
        assert_eq!(d.axes[0].kind, DecisionKind::Relative, "{}", d.explanation);
        assert!((value(&space, 0, d.axes[0].z, h) - 0.62).abs() < 1e-9, "{}", d.explanation);
    }
}

/// "too high", "too low" are complaints on the axis they name (were the levels "high" and
/// "low"); a height said by the distance to the table goes to the height, also beside a speed
/// word ("wipe slowly close to the table" had put "close to the table" on the speed).
#[test]
fn too_high_too_low_and_the_distance_to_the_table() {
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        let d = r.decide_space(&space, "the speed is too high");
        assert_eq!(d.axes[1].kind, DecisionKind::Relative, "{}", d.explanation);
        assert!(value(&space, 1, d.axes[1].z, s) < 0.45, "{}", d.explanation);
        assert_eq!(d.axes[0].kind, DecisionKind::Unchanged, "{}", d.explanation);
        let d = r.decide_space(&space, "the height is too low");
        assert!(value(&space, 0, d.axes[0].z, h) > 0.55, "{}", d.explanation);
        let d = r.decide_space(&space, "wipe slowly close to the table");
        assert!((value(&space, 0, d.axes[0].z, h) - 0.15).abs() < 1e-9, "{}", d.explanation);
        assert!((value(&space, 1, d.axes[1].z, s) - 0.15).abs() < 1e-9, "{}", d.explanation);
        let d = r.decide_space(&space, "quickly, far from the table");
        assert!((value(&space, 0, d.axes[0].z, h) - 0.85).abs() < 1e-9, "{}", d.explanation);
        assert!((value(&space, 1, d.axes[1].z, s) - 0.85).abs() < 1e-9, "{}", d.explanation);
    }
}

/// "between this and the last one" on height × speed is the middle of the current style and the
/// one before it on the axes the last turn changed (the "and" of the span had cut it into two
/// clauses, "the last one" then read as the current style); spans of levels read as before.
#[test]
fn between_this_and_the_last_one_on_two_axes() {
    let r = BuiltinReasoner::default();
    for (space, [h, s]) in spaces() {
        let mut conv = SpaceConversation::new(space.clone());
        conv.ask(&r, "medium height, medium speed");
        let before = conv.ask(&r, "a bit faster and a little higher");
        let after = conv.ask(&r, "faster and higher");
        let d = conv.clone().ask(&r, "between this and the last one");
        for a in 0..2 {
            let want = 0.5 * (before.axes[a].z + after.axes[a].z);
            assert!((d.axes[a].z - want).abs() < 1e-9, "axis {a}: {}", d.explanation);
        }
        let d = r.decide_space(&space, "speed between medium and max");
        assert!((value(&space, 1, d.axes[1].z, s) - 0.75).abs() < 1e-9, "{}", d.explanation);
        let d = r.decide_space(&space, "height between low and medium");
        assert!((value(&space, 0, d.axes[0].z, h) - 0.325).abs() < 1e-9, "{}", d.explanation);
    }
}

/// Easy on the surface worked on is less pressure, set against a speed ("go easy on the table
/// but hurry"); "hurry" after a clause of pressure is a request of its own, not a noun that
/// shares that clause's words.
#[test]
fn easy_on_the_table_is_the_pressure_and_hurry_is_a_request_of_its_own() {
    assert_relative_steps(&[
        ("go easy on the table, but hurry", 1, 1),
        ("go easy on the surface and speed up", 1, 1),
        ("take it easy on the pressure but hurry", 1, 1),
        ("go easy on the table", 1, 0),
        // The pedal is the speed's: "ease off" in it is no intensity word.
        ("ease off the gas", 0, -1),
        ("step on the gas", 0, 1),
        ("ease off", 1, 0),
    ]);
}

#[test]
fn a_style_remembered_beside_a_change_is_remembered_on_every_axis() {
    let r = BuiltinReasoner::default();
    for (space, _) in spaces() {
        let mut conv = SpaceConversation::new(space.clone());
        conv.ask(&r, "wipe firmly but slowly");
        let saved = conv.ask(&r, "a bit faster, and remember this");
        conv.ask(&r, "much lighter and much slower");
        let d = conv.ask(&r, "back to the saved one");
        for a in 0..2 {
            assert_eq!((d.axes[a].kind, d.axes[a].z), (DecisionKind::Absolute, saved.axes[a].z), "{}", d.explanation);
        }
    }
}

#[test]
fn a_remembered_style_is_remembered_and_recalled_on_every_axis() {
    let r = BuiltinReasoner::default();
    for (space, _) in spaces() {
        let mut conv = SpaceConversation::new(space.clone());
        let first = conv.ask(&r, "wipe firmly but slowly");
        // "quick" in the name is a speed word: the name is still the whole style's.
        let d = conv.ask(&r, "save this as quick mode");
        for a in 0..2 {
            assert_eq!((d.axes[a].kind, d.axes[a].z), (DecisionKind::Unchanged, first.axes[a].z), "{}", d.explanation);
        }
        conv.ask(&r, "much lighter and faster");
        let d = conv.ask(&r, "quick mode");
        for a in 0..2 {
            assert_eq!((d.axes[a].kind, d.axes[a].z), (DecisionKind::Absolute, first.axes[a].z), "{}", d.explanation);
        }
        let second = conv.ask(&r, "medium height, fast");
        conv.ask(&r, "remember this one");
        conv.ask(&r, "slow and gentle");
        let d = conv.ask(&r, "back to the saved one");
        for a in 0..2 {
            assert_eq!(d.axes[a].z, second.axes[a].z, "axis {a}: {}", d.explanation);
        }
    }
}

#[test]
fn an_earlier_style_by_its_place_is_the_whole_style_at_that_turn() {
    let r = BuiltinReasoner::default();
    for (space, _) in spaces() {
        // One axis per turn: the first style is the first turn's height with the speed it began
        // with, not the first speed a prompt gave.
        let mut conv = SpaceConversation::new(space.clone());
        let start: Vec<f64> = space.axes.iter().map(|a| a.context.current()).collect();
        let first = conv.ask(&r, "press harder");
        let second = conv.ask(&r, "faster");
        assert_eq!((first.axes[1].z, second.axes[0].z), (start[1], first.axes[0].z));
        for (prompt, want) in
            [("the first one", &first), ("like the second try", &second), ("go back to the first one", &first)]
        {
            let d = conv.ask(&r, prompt);
            for a in 0..2 {
                assert_eq!(d.axes[a].z, want.axes[a].z, "{prompt}, axis {a}: {}", d.explanation);
            }
        }
        let before: Vec<f64> = conv.current_z().to_vec();
        let d = conv.ask(&r, "the fifth one");
        for (axis, z) in d.axes.iter().zip(&before) {
            assert_eq!((axis.kind, axis.z), (DecisionKind::Unchanged, *z), "{}", d.explanation);
        }
        // A turn that kept the style is passed over: after "perfect", "a bit more" and "the
        // first one" still concern the axes and the style of the turns before it.
        let mut conv = SpaceConversation::new(space.clone());
        let first = conv.ask(&r, "wipe firmly but slowly");
        let moved = conv.ask(&r, "much lighter and faster");
        conv.ask(&r, "perfect");
        let d = conv.clone().ask(&r, "the first one");
        for a in 0..2 {
            assert_eq!(d.axes[a].z, first.axes[a].z, "axis {a}: {}", d.explanation);
        }
        let d = conv.ask(&r, "a bit more");
        for a in 0..2 {
            assert!(d.axes[a].z != moved.axes[a].z, "axis {a} kept: {}", d.explanation);
        }
    }
}

/// "keep everything but go faster" after a pressure step holds the pressure and steps the speed
/// (it repeated the pressure step: "keep … go" was read as "keep going"); on one style it holds.
#[test]
fn keep_everything_but_one_change_holds_the_rest() {
    let r = BuiltinReasoner::default();
    for (space, [_, s]) in spaces() {
        let mut conv = SpaceConversation::new(space.clone());
        conv.ask(&r, "lighter");
        let before = conv.space.axes.iter().map(|a| a.context.current()).collect::<Vec<_>>();
        for prompt in ["keep everything but go faster", "keep the rest but go faster"] {
            let d = conv.clone().ask(&r, prompt);
            assert_eq!(d.axes[0].z, before[0], "{prompt}: {}", d.explanation);
            let moved = value(&space, 1, d.axes[1].z, s) - value(&space, 1, before[1], s);
            assert!(moved > 0.05, "{prompt}: {}", d.explanation);
        }
        let mut one = Conversation::new(space.axes[0].context.clone());
        one.ask(&r, "firmer");
        let z = one.context.current();
        assert_eq!(one.ask(&r, "keep everything but go faster").z, z);
    }
}
