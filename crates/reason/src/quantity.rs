//! Physical quantities in prompts and end labels ("wipe at 8 cm", "0.12 m/s"): where both ends
//! of an axis are labelled with a value in a unit ("low height (height 0.050 m)"), a prompt that
//! asks for a value in a compatible unit is placed between them linearly, in the labels' unit.

use crate::builtin::{tokenize, CLAUSE};
use crate::{Decision, DecisionKind, StyleContext};

/// What a quantity measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Dimension {
    Length,
    Speed,
    Force,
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
    for i in 0..toks.len() {
        let Some((value, rest)) = split_number(word(i)) else { continue };
        // The unit written on, or the next word; "per second" or "/s" after a length.
        let (unit, next) = if rest.is_empty() { (word(i + 1), i + 2) } else { (rest, i + 1) };
        let per_second = matches!(word(next), "s" | "sec" | "second")
            || matches!(word(next), "per" | "a") && matches!(word(next + 1), "s" | "sec" | "second");
        let found = match (length_unit(unit), unit) {
            (Some(scale), _) if per_second => Some((value * scale, Dimension::Speed)),
            (Some(scale), _) => Some((value * scale, Dimension::Length)),
            (None, "n" | "newton" | "newtons") => Some((value, Dimension::Force)),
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

/// The values the two end labels of `ctx` carry (at z_min, at z_max), if both carry one of the
/// same dimension and they differ.
fn labelled_ends(ctx: &StyleContext) -> Option<(Quantity, Quantity)> {
    let (lo, hi) = (label_value(&ctx.label_min)?, label_value(&ctx.label_max)?);
    (lo.dimension == hi.dimension && hi.value != lo.value).then_some((lo, hi))
}

/// The dimension both end labels of `ctx` are labelled in, if they are, with distinct values.
pub(crate) fn axis_dimension(ctx: &StyleContext) -> Option<Dimension> {
    labelled_ends(ctx).map(|(lo, _)| lo.dimension)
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
    before == Some("by") || after.iter().any(|w| CHANGE.contains(w))
}

/// A prompt asking for a value in the unit the axis's end labels are written in: the axis value
/// between the two ends, linearly in that unit (clamped at the ends, saying so).
pub(crate) fn decide(ctx: &StyleContext, prompt: &str) -> Option<Decision> {
    let (lo, hi) = labelled_ends(ctx)?;
    let toks = tokenize(prompt);
    let asked: Vec<Quantity> = quantities(&toks).into_iter().filter(|q| q.dimension == lo.dimension).collect();
    let [q] = asked.as_slice() else { return None };
    if relative_around(&toks, q) {
        return None;
    }
    let share = (q.value - lo.value) / (hi.value - lo.value);
    let clamped = share.clamp(0.0, 1.0);
    let note = if clamped != share { " (outside the labelled range: clamped to its end)" } else { "" };
    Some(Decision {
        z: ctx.clamp(ctx.z_min + clamped * ctx.range()),
        kind: DecisionKind::Absolute,
        explanation: format!(
            "absolute ({} {}): {:.0}% of the way from \"{}\" to \"{}\"{note}",
            q.value,
            unit_name(q.dimension),
            clamped * 100.0,
            ctx.label_min,
            ctx.label_max
        ),
        error: None,
        position: None,
        rule: Some("quantity in the labels' unit".into()),
    })
}

fn unit_name(d: Dimension) -> &'static str {
    match d {
        Dimension::Length => "m",
        Dimension::Speed => "m/s",
        Dimension::Force => "N",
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
}
