//! Physical quantities in prompts and end labels ("wipe at 8 cm", "0.12 m/s"): where both ends
//! of an axis are labelled with a value in a unit ("low height (height 0.050 m)"), or the context
//! carries the ends' measured values (`StyleContext::values`), a prompt that asks for a value in a
//! compatible unit — or a bare number after the quantity's name ("tightness 0.3") — is placed
//! between them linearly, and a change by a value ("2 cm lower", "raise it by 1 cm") moves by
//! that share of the span.

use crate::tokens::{tokenize, CLAUSE};
use crate::{Decision, DecisionKind, StyleContext};

/// What a quantity measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Dimension {
    Length,
    Speed,
    Force,
    /// A value on the style's own scale, with no unit ("tightness 0.3").
    Scale,
}

/// A value in SI units (m, m/s, N) and where its number stands among the prompt's tokens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Quantity {
    pub value: f64,
    pub dimension: Dimension,
    pub at: usize,
}

/// Metres per unit of length.
fn length_unit(w: &str) -> Option<f64> {
    match w {
        "m" | "meter" | "meters" | "metre" | "metres" => Some(1.0),
        "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => Some(0.01),
        "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => Some(0.001),
        _ => None,
    }
}

/// Whether a word is a unit the quantity reader knows (a length or a force; a speed is a length
/// per second).
pub(crate) fn is_unit(w: &str) -> bool {
    length_unit(w).is_some() || matches!(w, "n" | "newton" | "newtons")
}

/// A number, or a number with its unit written on ("8cm", "0.1m"): the number and the rest.
fn split_number(w: &str) -> Option<(f64, &str)> {
    let end = w.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(w.len());
    let v: f64 = w[..end].parse().ok()?;
    v.is_finite().then_some((v, &w[end..]))
}

/// Every quantity with an explicit unit in `toks`: "0.08 m", "8cm", "12 cm/s", "0.1 m per
/// second", "2 N".
pub(crate) fn quantities(toks: &[String]) -> Vec<Quantity> {
    let word = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    let mut out = Vec::new();
    let mut inside = 0;
    for i in 0..toks.len() {
        // (the later words of a number in words: "seventy five mm" is one value)
        if i < inside {
            continue;
        }
        // A number in digits with its unit written on or next ("8cm", "8 cm"), or in words
        // ("eight cm", "half a centimetre", "a centimetre").
        let (value, rest, len) = match split_number(word(i)) {
            Some((value, rest)) => (value, rest, 1),
            None if word(i) == "half" && word(i + 1) == "a" => (0.5, "", 2),
            // "raise it by a centimetre", "a millimetre lower": one of the unit written out.
            None if matches!(word(i), "a" | "an") && word(i + 1).len() > 2 && length_unit(word(i + 1)).is_some() => {
                (1.0, "", 1)
            }
            None => match crate::phrases::number_at(toks, i) {
                Some((value, len)) if !word(i).starts_with(|c: char| c.is_ascii_digit()) => (value, "", len),
                _ => continue,
            },
        };
        inside = i + len;
        // The unit written on, or the next word; "per second" or "/s" after a length.
        let (unit, next) = if rest.is_empty() { (word(i + len), i + len + 1) } else { (rest, i + 1) };
        let per_second = matches!(word(next), "s" | "sec" | "second")
            || matches!(word(next), "per" | "a") && matches!(word(next + 1), "s" | "sec" | "second");
        // "30 cm of the table", "move a centimetre to the left", "2 cm sideways": a stretch of
        // the surface or a move along it, no height (a length read as one went to an end of
        // the range); "2 cm of clearance" stays one.
        let after = if per_second { next + 1 } else { next };
        let along = matches!(
            word(after),
            "left"
                | "right"
                | "sideways"
                | "forward"
                | "forwards"
                | "backward"
                | "backwards"
                | "along"
                | "across"
                | "wide"
                | "long"
        ) || word(after) == "of"
            && matches!(word(after + 1), "the" | "this" | "that" | "a" | "an" | "my" | "your" | "its")
            || word(after) == "to"
                && (matches!(word(after + 1), "left" | "right" | "side")
                    || word(after + 1) == "the"
                        && matches!(word(after + 2), "left" | "right" | "side" | "edge" | "front" | "back"));
        if along && length_unit(unit).is_some() {
            continue;
        }
        let found = match (length_unit(unit), unit) {
            (Some(scale), _) if per_second => Some((value * scale, Dimension::Speed)),
            (Some(scale), _) => Some((value * scale, Dimension::Length)),
            (None, u) if is_unit(u) => Some((value, Dimension::Force)),
            _ => None,
        };
        if let Some((value, dimension)) = found {
            out.push(Quantity { value, dimension, at: i });
        }
    }
    out
}

/// The value an end label is labelled with (its last quantity), if any.
pub(crate) fn label_value(label: &str) -> Option<Quantity> {
    quantities(&tokenize(label)).last().copied()
}

/// The values of the two ends of `ctx` (at z_min, at z_max) and what they measure: those the end
/// labels are labelled with, else the context's measured values in a unit a prompt can name.
#[derive(Clone, Debug)]
struct Ends {
    lo: f64,
    hi: f64,
    dimension: Dimension,
    /// The quantity's name ("height"), when the context gives it.
    name: Option<String>,
}

fn unit_dimension(unit: &str) -> Option<Dimension> {
    match unit.trim().to_lowercase().as_str() {
        "" => Some(Dimension::Scale),
        "m/s" => Some(Dimension::Speed),
        "n" => Some(Dimension::Force),
        u => length_unit(u).filter(|s| *s == 1.0).map(|_| Dimension::Length),
    }
}

/// The word just before a label's value ("speed" of "high speed (speed 0.150 m/s)"), if a word.
fn label_value_name(label: &str) -> Option<String> {
    let toks = tokenize(label);
    let q = quantities(&toks).last().copied()?;
    let name = toks.get(q.at.checked_sub(1)?)?;
    name.chars().all(|c| c.is_alphabetic()).then(|| name.clone())
}

fn end_values(ctx: &StyleContext) -> Option<Ends> {
    if let (Some(lo), Some(hi)) = (label_value(&ctx.label_min), label_value(&ctx.label_max)) {
        if lo.dimension == hi.dimension && hi.value != lo.value {
            // Both labels' values named by the same word: the quantity's name ("speed 0.12").
            let name =
                label_value_name(&ctx.label_min).filter(|n| label_value_name(&ctx.label_max).as_ref() == Some(n));
            return Some(Ends { lo: lo.value, hi: hi.value, dimension: lo.dimension, name });
        }
    }
    let v = ctx.values.as_ref()?;
    let dimension = unit_dimension(&v.unit)?;
    (v.at_min != v.at_max).then(|| Ends { lo: v.at_min, hi: v.at_max, dimension, name: Some(v.name.to_lowercase()) })
}

/// The dimension both ends of `ctx` are measured in (labelled values, or the context's), if
/// they are, with distinct values.
pub(crate) fn axis_dimension(ctx: &StyleContext) -> Option<Dimension> {
    end_values(ctx).map(|e| e.dimension).filter(|d| *d != Dimension::Scale)
}

/// A bare number just after the quantity's name ("tightness 0.3", "height of 0.07", "set the
/// tightness to 0.5"), in the ends' unit.
fn named_values(toks: &[String], ends: &Ends) -> Vec<Quantity> {
    let Some(name) = &ends.name else { return Vec::new() };
    let mut out = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        if t != name {
            continue;
        }
        let mut j = i + 1;
        while toks.get(j).is_some_and(|w| {
            matches!(
                w.as_str(),
                "of" | "to" | "at" | "around" | "about" | "approximately" | "roughly" | "is" | "=" | "level"
            )
        }) {
            j += 1;
        }
        let Some((value, rest)) = toks.get(j).and_then(|w| split_number(w)) else { continue };
        // A unit after the number makes it a quantity read elsewhere.
        let unit_after = !rest.is_empty() || toks.get(j + 1).is_some_and(|w| length_unit(w).is_some());
        // On a 0–1 scale, "tightness 7" is a level out of 10 (read as a rating), not past the end.
        let (lo, hi) = (ends.lo.min(ends.hi), ends.lo.max(ends.hi));
        let rating =
            ends.dimension == Dimension::Scale && value.fract() == 0.0 && value > hi && value <= 10.0 && lo >= 0.0;
        // "speed 3 out of 10", "tension 4/5": a rating, read elsewhere.
        let scale_after = toks[j].contains('/') || matches!(toks.get(j + 1).map(String::as_str), Some("out" | "of"));
        // In a unit, a value is written with its decimals ("speed 0.12"); "speed 3" is no value.
        let whole_in_unit = ends.dimension != Dimension::Scale && !toks[j].contains('.');
        if !unit_after && !rating && !scale_after && !whole_in_unit {
            out.push(Quantity { value, dimension: ends.dimension, at: j });
        }
    }
    out
}

/// A number that is all the prompt says ("0.07", "set it to 0.3"), inside the range of the ends'
/// values: a value in their unit. (A whole number is one only on the style's own scale; outside
/// the range the number is read as a level, `phrases::rating`.)
fn lone_value(toks: &[String], ends: &Ends) -> Option<Quantity> {
    let (at, value, _) = crate::phrases::only_number(toks)?;
    let (lo, hi) = (ends.lo.min(ends.hi), ends.lo.max(ends.hi));
    let decimal = toks[at].contains('.');
    ((lo..=hi).contains(&value) && (decimal || ends.dimension == Dimension::Scale)).then_some(Quantity {
        value,
        dimension: ends.dimension,
        at,
    })
}

/// Of several values in one prompt, the ones asked for and the one said to be now: a value after
/// "not", "instead of" or "rather than" is not asked for; one in a clause that says what it is
/// or was ("that was 9 cm", "it's at 10 cm", "you're at 12 cm") or after "from" ("from 10 cm to
/// 6 cm") is now; a bare number after "want", "wanted", "to", "use", "make it" or "not" beside a
/// value in a unit ("9 cm … I wanted 7", "7 cm not 9") is in that unit. One value alone is asked
/// for whatever its words.
fn wanted(toks: &[String], found: Vec<Quantity>) -> (Vec<Quantity>, Option<Quantity>) {
    if found.is_empty() {
        return (found, None);
    }
    let w = |i: usize| toks.get(i).map(String::as_str).unwrap_or("");
    let first = found.first().copied();
    let mut all = found;
    // A bare number that takes the unit of the value beside it.
    if let Some(first) = first {
        let raw = split_number(w(first.at))
            .map(|(v, _)| v)
            .or_else(|| crate::phrases::number_at(toks, first.at).map(|(v, _)| v));
        if let Some(scale) = raw.filter(|r| *r != 0.0).map(|r| first.value / r) {
            for i in 0..toks.len() {
                let bare = w(i).parse::<f64>().ok().filter(|v| v.is_finite());
                let after = |words: &[&str]| i > 0 && words.contains(&w(i - 1));
                let taken = all.iter().any(|q| q.at == i);
                if let Some(v) = bare.filter(|_| !taken && after(&["want", "wanted", "to", "use", "not", "be", "it"])) {
                    // Not a unit of its own after it ("7 times").
                    if !matches!(w(i + 1), "" | "please" | CLAUSE) {
                        continue;
                    }
                    all.push(Quantity { value: v * scale, dimension: first.dimension, at: i });
                }
            }
        }
    }
    if all.len() < 2 {
        return (all, None);
    }
    let refused = |q: &Quantity| {
        let back: Vec<&str> =
            toks[..q.at].iter().rev().take(3).map(String::as_str).take_while(|t| *t != CLAUSE).collect();
        matches!(back.as_slice(), ["not", ..] | ["of", "instead", ..] | ["than", "rather", ..])
    };
    let said_now = |q: &Quantity| {
        let start = toks[..q.at].iter().rposition(|t| t == CLAUSE).map_or(0, |k| k + 1);
        let clause: Vec<&str> = toks[start..q.at].iter().map(String::as_str).collect();
        let describes = matches!(
            clause.as_slice(),
            ["that" | "it" | "this", "was" | "is", ..]
                | ["thats" | "its" | "youre" | "were", ..]
                | ["you", "are" | "were", ..]
                | ["currently", ..]
        ) && !clause.iter().any(|t| matches!(*t, "want" | "wanted" | "should" | "make" | "need"));
        describes || w(q.at.wrapping_sub(1)) == "from"
    };
    let now = all.iter().copied().find(|q| said_now(q) && !refused(q));
    let asked: Vec<Quantity> = all.iter().copied().filter(|q| !refused(q) && !said_now(q)).collect();
    match (asked.is_empty(), now) {
        // Only what it is now: as one value alone is read.
        (true, Some(n)) if all.len() == 1 => (vec![n], None),
        (true, _) => (Vec::new(), None),
        _ => (asked, now),
    }
}

/// The sign of the change a quantity asks for ("2 cm lower": −1, "raise it by 1 cm": +1), read
/// from a direction word after it or a verb before "by"; `None` when it says no direction.
fn change_direction(toks: &[String], q: &Quantity) -> Option<f64> {
    let after: Vec<&str> = toks[q.at + 1..].iter().take(4).map(String::as_str).take_while(|w| *w != CLAUSE).collect();
    let before: Vec<&str> =
        toks[..q.at].iter().rev().map(String::as_str).take_while(|w| *w != CLAUSE).collect::<Vec<_>>();
    let (up, down): (&[&str], &[&str]) = match q.dimension {
        Dimension::Length => (
            &["higher", "up", "further", "farther", "raise", "lift"],
            &["lower", "down", "closer", "nearer", "deeper", "drop"],
        ),
        Dimension::Speed => (
            &["faster", "quicker", "up", "increase", "raise", "speed"],
            &["slower", "down", "reduce", "decrease", "slow", "lower", "cut"],
        ),
        Dimension::Force => (
            &["more", "harder", "firmer", "stronger", "increase", "raise"],
            &["less", "softer", "lighter", "gentler", "weaker", "reduce", "decrease", "lower", "cut"],
        ),
        Dimension::Scale => (
            &["more", "higher", "tighter", "up", "increase", "raise"],
            &["less", "lower", "looser", "down", "reduce", "decrease", "cut"],
        ),
    };
    let sign = |w: &str| {
        if up.contains(&w) {
            Some(1.0)
        } else if down.contains(&w) {
            Some(-1.0)
        } else {
            None
        }
    };
    if let Some(s) = after.iter().find_map(|w| sign(w)) {
        return Some(s);
    }
    // "raise it by 1 cm", "lower the height by 2 cm": the verb before "by".
    if before.first() == Some(&"by") {
        return before.iter().find_map(|w| sign(w));
    }
    // "move the arm down 1 cm", "lower it 2 cm": the direction just before.
    if let Some(w) = change_before(&before) {
        return sign(w);
    }
    None
}

/// The direction word just before a quantity ("down 1 cm", "up 2 cm/s"), or a verb before "it"
/// ("lower it 2 cm", "raise it 1 cm"); `before` runs from the quantity backwards.
fn change_before<'a>(before: &[&'a str]) -> Option<&'a str> {
    const WORDS: &[&str] = &["up", "down", "lower", "raise", "lift", "higher", "closer", "drop"];
    match before {
        [w, ..] if WORDS.contains(w) => Some(w),
        ["it" | "them", w, ..] if WORDS.contains(w) => Some(w),
        _ => None,
    }
}

/// Words after a quantity that make it a change rather than a target ("2 cm lower", "by 2 cm").
fn relative_around(toks: &[String], q: &Quantity) -> bool {
    let before = q.at.checked_sub(1).map(|j| toks[j].as_str());
    let after: Vec<&str> = toks[q.at + 1..].iter().take(4).map(String::as_str).take_while(|w| *w != CLAUSE).collect();
    const CHANGE: &[&str] = &[
        "more",
        "less",
        "lower",
        "higher",
        "faster",
        "slower",
        "quicker",
        "deeper",
        "shallower",
        "firmer",
        "harder",
        "lighter",
        "softer",
        "gentler",
        "further",
        "closer",
        "up",
        "down",
    ];
    let back: Vec<&str> = toks[..q.at].iter().rev().map(String::as_str).take_while(|w| *w != CLAUSE).collect();
    // "keep the cloth 12 cm up", "hold it 8 cm up": where to stay, not a move.
    let stays = back.iter().any(|w| matches!(*w, "keep" | "hold" | "stay" | "remain" | "maintain" | "leave"));
    let up_or_down = |w: &&str| matches!(*w, "up" | "down");
    let moves_after = after.iter().any(|w| CHANGE.contains(w) && !(stays && up_or_down(w)));
    before == Some("by") || moves_after || change_before(&back).is_some()
}

/// A prompt asking for a value in the unit the axis's ends are measured in: the axis value
/// between the two ends, linearly in that unit (clamped at the ends, saying so); a change by a
/// value with a direction ("2 cm lower") moves the current axis value by that share of the span.
pub(crate) fn decide(ctx: &StyleContext, prompt: &str) -> Option<Decision> {
    let ends = end_values(ctx)?;
    let toks = tokenize(prompt);
    let mut asked: Vec<Quantity> = quantities(&toks).into_iter().filter(|q| q.dimension == ends.dimension).collect();
    if asked.is_empty() {
        asked = named_values(&toks, &ends);
    }
    if asked.is_empty() {
        asked = lone_value(&toks, &ends).into_iter().collect();
    }
    // "that was 9 cm, I wanted 7", "not 10 cm, 6 cm", "it's at 10 cm, go 2 cm lower": the value
    // asked for, and the one said to be now.
    let (asked, now) = wanted(&toks, asked);
    let [q] = asked.as_slice() else { return None };
    let unit = unit_name(q.dimension);
    let shown = if unit.is_empty() { format!("{}", q.value) } else { format!("{} {unit}", q.value) };
    let span = ends.hi - ends.lo;
    // A value, or a change from the value said to be now ("it's at 10 cm, go 2 cm lower" is 8 cm):
    // placed between the ends.
    let place = |value: f64, said: String, rule: &str| {
        // (+ 0.0: no "-0%" where the value is the z_min end's)
        let share = (value - ends.lo) / span + 0.0;
        let clamped = share.clamp(0.0, 1.0);
        let note = if clamped != share { " (outside the labelled range: clamped to its end)" } else { "" };
        Decision {
            z: ctx.clamp(ctx.z_min + clamped * ctx.range()),
            kind: DecisionKind::Absolute,
            explanation: format!(
                "absolute ({said}): {:.0}% of the way from \"{}\" to \"{}\"{note}",
                clamped * 100.0,
                ctx.label_min,
                ctx.label_max
            ),
            error: None,
            position: None,
            rule: Some(rule.into()),
        }
    };
    if let (true, Some(n)) = (relative_around(&toks, q), now) {
        let sign = change_direction(&toks, q)?;
        let now_shown = if unit.is_empty() { format!("{}", n.value) } else { format!("{} {unit}", n.value) };
        let said = format!("{}{shown} from the {now_shown} said to be now", if sign > 0.0 { "+" } else { "-" });
        return Some(place(n.value + sign * q.value, said, "change by a quantity from the value said to be now"));
    }
    if relative_around(&toks, q) {
        let sign = change_direction(&toks, q)?;
        let from = ctx.position(ctx.current());
        let moved = from + sign * q.value / span;
        let clamped = moved.clamp(0.0, 1.0);
        let note = if clamped != moved { " (past the end of the range: clamped to it)" } else { "" };
        return Some(Decision {
            z: ctx.clamp(ctx.z_min + clamped * ctx.range()),
            kind: DecisionKind::Relative,
            explanation: format!(
                "relative ({}{shown}): {:+.0}% of the range from the current style{note}",
                if sign > 0.0 { "+" } else { "-" },
                (clamped - from) * 100.0
            ),
            error: None,
            position: None,
            rule: Some("change by a quantity in the ends' unit".into()),
        });
    }
    Some(place(q.value, shown, "quantity in the ends' unit"))
}

/// Why a quantity in the prompt cannot be placed on the axis ("0.2 N is a force; this style is
/// measured as height in m"), when the prompt gives one in a unit the ends are not measured in.
pub(crate) fn unplaceable(ctx: &StyleContext, prompt: &str) -> Option<String> {
    let q = quantities(&tokenize(prompt)).into_iter().next()?;
    let what = match q.dimension {
        Dimension::Length => "a length",
        Dimension::Speed => "a speed",
        Dimension::Force => "a force",
        Dimension::Scale => return None,
    };
    let measured = match end_values(ctx) {
        Some(e) if e.dimension == q.dimension => return None,
        Some(e) => {
            let unit = unit_name(e.dimension);
            let name = e.name.unwrap_or_else(|| "its value".into());
            if unit.is_empty() {
                format!("this style is measured as {name} on its own scale")
            } else {
                format!("this style is measured as {name} in {unit}")
            }
        }
        None => "this style's two ends are not measured in any unit here".into(),
    };
    Some(format!(
        "{} {} is {what}; {measured}, so it cannot be placed on the style axis",
        q.value,
        unit_name(q.dimension)
    ))
}

fn unit_name(d: Dimension) -> &'static str {
    match d {
        Dimension::Length => "m",
        Dimension::Speed => "m/s",
        Dimension::Force => "N",
        Dimension::Scale => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quantities of `text`, values rounded to micro-units.
    fn q(text: &str) -> Vec<(i64, Dimension)> {
        quantities(&tokenize(text)).into_iter().map(|q| ((q.value * 1e6).round() as i64, q.dimension)).collect()
    }

    #[test]
    fn quantities_are_read_in_si_units() {
        assert_eq!(q("height 0.08 m"), [(80_000, Dimension::Length)]);
        assert_eq!(q("8cm above the table"), [(80_000, Dimension::Length)]);
        assert_eq!(q("at 12 cm/s"), [(120_000, Dimension::Speed)]);
        assert_eq!(q("0.1 m per second"), [(100_000, Dimension::Speed)]);
        assert_eq!(q("press with 2 N"), [(2_000_000, Dimension::Force)]);
        assert_eq!(q("75% pressure, 3 times"), []);
        assert_eq!(q("low speed (speed 0.050 m/s)"), [(50_000, Dimension::Speed)]);
    }

    /// A context whose ends were measured at 0.15 m (z_min) and 0.05 m (z_max) of height.
    fn measured(name: &str, unit: &str, at_min: f64, at_max: f64) -> StyleContext {
        StyleContext::new("wipe", -1.0, 1.0, "light", "firm")
            .unwrap()
            .with_values(Some(crate::EndValues { name: name.into(), unit: unit.into(), at_min, at_max }))
            .with_previous(Some(0.0))
    }

    #[test]
    fn values_of_the_measured_ends_place_and_move_the_style() {
        let height = measured("height", "m", 0.15, 0.05);
        let z = |ctx: &StyleContext, p: &str| decide(ctx, p).map(|d| (d.z, d.kind));
        let near = |a: Option<(f64, DecisionKind)>, z: f64, kind: DecisionKind| {
            a.is_some_and(|(got, k)| (got - z).abs() < 1e-9 && k == kind)
        };
        // 8 cm is 70 % of the way from 0.15 m to 0.05 m: z = -1 + 0.7 * 2.
        assert!(near(z(&height, "wipe at 8 cm"), 0.4, DecisionKind::Absolute));
        assert!(near(z(&height, "hold it 120 mm above the table"), -0.4, DecisionKind::Absolute));
        assert!(near(z(&height, "height 0.07"), 0.6, DecisionKind::Absolute));
        assert!(near(z(&height, "at 30 cm"), -1.0, DecisionKind::Absolute), "clamped at the end");
        // From the middle (0.10 m): 2 cm lower is 0.08 m, 1 cm higher 0.11 m.
        assert!(near(z(&height, "go 2 cm lower"), 0.4, DecisionKind::Relative));
        assert!(near(z(&height, "raise it by 1 cm"), -0.2, DecisionKind::Relative));
        assert!(near(z(&height, "1 cm higher than now"), -0.2, DecisionKind::Relative));
        // ... with the direction before it: "down 2 cm", "lower it 2 cm" (but "down to 8 cm" is
        // a target).
        assert!(near(z(&height, "move the arm down 2 cm"), 0.4, DecisionKind::Relative));
        assert!(near(z(&height, "lower it 2 cm"), 0.4, DecisionKind::Relative));
        assert!(near(z(&height, "up 1 cm"), -0.2, DecisionKind::Relative));
        assert!(near(z(&height, "go down to 8 cm"), 0.4, DecisionKind::Absolute));
        // A change with no direction the quantity reader knows is left to the words.
        assert!(z(&height, "firmer by 2 cm").is_none());
        // Other units, or no measured values, say nothing here.
        assert!(z(&height, "at 0.1 m/s").is_none());
        let plain = StyleContext::new("wipe", -1.0, 1.0, "light", "firm").unwrap();
        assert!(z(&plain, "wipe at 8 cm").is_none());
        // A value on the style's own scale, after the quantity's name.
        let tightness = measured("tightness", "", 0.0, 1.0);
        assert!(near(z(&tightness, "tightness 0.3"), -0.4, DecisionKind::Absolute));
        assert!(near(z(&tightness, "set the tightness to 0.75"), 0.5, DecisionKind::Absolute));
        assert!(z(&tightness, "fold it 3 times").is_none());
        // A whole number past a 0–1 scale's end is a level out of 10, read elsewhere.
        assert!(z(&tightness, "tightness 7").is_none());
        // A number alone inside the measured range is a value there (a decimal, for a unit);
        // outside it, or a whole number of a unit, it is read elsewhere as a level.
        assert!(near(z(&height, "0.07"), 0.6, DecisionKind::Absolute));
        assert!(near(z(&height, "set it to 0.12"), -0.4, DecisionKind::Absolute));
        assert!(z(&height, "0.5").is_none() && z(&height, "7").is_none());
        assert!(near(z(&tightness, "0.3"), -0.4, DecisionKind::Absolute));
        assert!(z(&tightness, "7").is_none());
        // A quantity in a unit the ends are not measured in cannot be placed, and says why.
        let why = unplaceable(&height, "apply 5 N").unwrap_or_default();
        assert!(why.contains("a force") && why.contains("height in m"), "{why}");
        assert!(unplaceable(&height, "wipe at 8 cm").is_none() && unplaceable(&height, "firmer").is_none());
        assert!(unplaceable(&plain, "at 8 cm").is_some_and(|w| w.contains("not measured")));
        let reversed = measured("tightness", "", 1.0, 0.0);
        assert!(decide(&reversed, "tightness 1").is_some_and(|d| d.explanation.contains(" 0% of the way")));
    }
}
