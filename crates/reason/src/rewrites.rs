//! Rewrites of a prompt before it is read: of its tokens ("no need to rush" as "don't rush",
//! "+3" as three notches up, "at most medium" as "medium", "the upper third" as its share, "+"
//! and "-" alone as "more" and "less") and of the whole prompt, each returning what to read
//! instead and the words it replaced ("firmer, no wait, lighter", "between 3 and 5", "up to
//! 11", "between now and the firmest", "between the first and the second", "it can't take that
//! much", "more or less medium").

use crate::history::asks_recall;
use crate::tokens::{tokenize, CLAUSE};

/// "no need to rush", "you don't have to press so hard", "you don't need to go that fast",
/// "you needn't hurry": a request not to, read as "don't …".
pub(crate) fn modal_negation(toks: &mut Vec<String>) {
    let mut i = 0;
    while i < toks.len() {
        let negation = matches!(toks[i].as_str(), "no" | "dont" | "not" | "doesnt" | "never");
        let modal = toks.get(i + 1).is_some_and(|n| matches!(n.as_str(), "need" | "have"))
            && toks.get(i + 2).is_some_and(|t| t == "to");
        if toks[i] == "neednt" {
            toks[i] = "dont".into();
        } else if negation && modal {
            toks[i] = "dont".into();
            toks.drain(i + 1..i + 3);
        }
        i += 1;
    }
}

/// A prompt that is one signed whole number from 1 to 10 ("+1", "-3"), as on a dial: that many
/// notches up or down.
pub(crate) fn signed_steps(toks: Vec<String>) -> Vec<String> {
    let Some((up, n)) = dial_steps(&toks) else { return toks };
    let way = if up { "up" } else { "down" }.to_string();
    if n == 1 {
        vec![way, "a".into(), "notch".into()]
    } else {
        vec![way, n.to_string(), "notches".into()]
    }
}

/// "at most medium", "no more than half", "not less than 70%", "nothing less than firm": a bound that includes its level
/// asks for that level (the words of the bound go); "anything but firm" is "not firm".
pub(crate) fn inclusive_bounds(toks: &mut Vec<String>) {
    let mut i = 0;
    while i < toks.len() {
        let w = |k: usize| toks.get(k).map(String::as_str).unwrap_or("");
        let followed = |k: usize| !matches!(w(k), "" | CLAUSE);
        let len = if w(i) == "at" && matches!(w(i + 1), "most" | "least") && followed(i + 2) {
            2
        } else if matches!(w(i), "no" | "not" | "nothing")
            && matches!(w(i + 1), "more" | "less")
            && w(i + 2) == "than"
            && followed(i + 3)
        {
            3
        } else {
            0
        };
        if len > 0 {
            toks.drain(i..i + len);
        } else if w(i) == "anything" && w(i + 1) == "but" && followed(i + 2) {
            toks.splice(i..i + 2, ["not".to_string()]);
        }
        i += 1;
    }
}

/// A prompt that is one signed whole number from 1 to 10: up (true) or down, and how many.
pub(crate) fn dial_steps(toks: &[String]) -> Option<(bool, u32)> {
    let [t] = toks else { return None };
    let (up, digits) = match t.split_at_checked(1)? {
        ("+", d) => (true, d),
        ("-", d) => (false, d),
        _ => return None,
    };
    digits.parse::<u32>().ok().filter(|n| (1..=10).contains(n)).map(|n| (up, n))
}

/// "the upper third", "bottom quarter", "the middle third of the range": the middle of that part
/// of the range, written as its share ("83.3%"), so that an axis noun after it ("of the height
/// range") turns it around as it does a percentage; only where it is said of the range or alone.
pub(crate) fn range_segments(toks: &mut Vec<String>) {
    let mut i = 0;
    while i + 1 < toks.len() {
        let parts = match toks[i + 1].as_str() {
            "half" => 2.0,
            "third" => 3.0,
            "quarter" => 4.0,
            "fifth" => 5.0,
            "tenth" => 10.0,
            _ => {
                i += 1;
                continue;
            }
        };
        let share = match toks[i].as_str() {
            "upper" | "top" => 1.0 - 0.5 / parts,
            "lower" | "bottom" => 0.5 / parts,
            "middle" | "center" | "centre" if parts > 2.0 => 0.5,
            _ => {
                i += 1;
                continue;
            }
        };
        // Only of the range ("the upper third of the (pressure) range"), or said alone ("the
        // bottom quarter", "somewhere in the upper half"): "fold the top half over" is a place.
        let of_range = toks.get(i + 2).is_some_and(|t| t == "of")
            && toks[i + 3..].iter().take(3).any(|t| matches!(t.as_str(), "range" | "scale" | "axis"));
        let start = (0..i).rev().find(|&k| toks[k] == CLAUSE).map_or(0, |k| k + 1);
        let end = (i + 2..toks.len()).find(|&k| toks[k] == CLAUSE).unwrap_or(toks.len());
        let filler = |t: &String| {
            matches!(
                t.as_str(),
                "the"
                    | "in"
                    | "somewhere"
                    | "go"
                    | "to"
                    | "put"
                    | "it"
                    | "set"
                    | "move"
                    | "please"
                    | "into"
                    | "within"
                    | "around"
                    | "stay"
                    | "keep"
                    | "aim"
                    | "for"
                    | "at"
                    | "now"
                    | "lets"
                    | "try"
            )
        };
        let alone = toks[start..i].iter().all(filler) && toks[i + 2..end].iter().all(filler);
        if of_range || alone {
            toks.splice(i..i + 2, [format!("{:.1}%", share * 100.0)]);
        }
        i += 1;
    }
}

/// A prompt of only plus or only minus signs ("+", "++", "--") as "more" or "less".
pub(crate) fn signs(prompt: &str) -> Vec<String> {
    let marks: Vec<char> = prompt.chars().filter(|c| !c.is_whitespace() && *c != '!').collect();
    let word = if !marks.is_empty() && marks.iter().all(|&c| c == '+') {
        "more"
    } else if !marks.is_empty() && marks.iter().all(|&c| matches!(c, '-' | '−')) {
        "less"
    } else {
        return Vec::new();
    };
    if marks.len() >= 2 {
        vec!["much".to_string(), word.to_string()]
    } else {
        vec![word.to_string()]
    }
}

/// Words with which a person takes back what came before them ("firmer, no wait, a bit
/// lighter"): only what follows the last of them is the request.
pub(crate) const CORRECTIONS: &[&[&str]] = &[
    &["no", "wait"],
    &["wait", "no"],
    &["scratch", "that"],
    &["on", "second", "thought"],
    &["on", "second", "thoughts"],
    &["or", "rather"],
    &["i", "mean"],
    &["make", "that"],
    &["actually"],
];

/// "between 0.3 and 0.5", "somewhere between 60 and 70 percent", "between 6 and 8 cm": the
/// prompt with the span replaced by its middle ("0.4", "65 percent", "7 cm"; "between 6 and 7"
/// on a dial is "65%"), and the span's words; `None` without such a span.
pub(crate) fn between_numbers(prompt: &str) -> Option<(String, String)> {
    let toks = tokenize(prompt);
    let i = toks.iter().position(|t| t == "between")?;
    let read = |t: &str| -> Option<(f64, bool, bool)> {
        let (n, percent) = t.strip_suffix('%').map_or((t, false), |n| (n, true));
        n.parse::<f64>().ok().filter(|v| v.is_finite()).map(|v| (v, percent, n.contains('.')))
    };
    let (a, pa, da) = read(toks.get(i + 1)?)?;
    if !matches!(toks.get(i + 2).map(String::as_str), Some("and" | "to")) {
        return None;
    }
    let (b, pb, db) = read(toks.get(i + 3)?)?;
    // Only a span of the style: "between 2 and 3 times" counts strokes.
    let after = toks.get(i + 4).map(String::as_str);
    let unit = after.is_some_and(|u| u == "percent" || crate::quantity::is_unit(u));
    if !(unit || after.is_none_or(|t| matches!(t, CLAUSE | "please" | "pls" | "plz"))) {
        return None;
    }
    // (rounded, so that "0.15000000000000002" is not what the reply shows)
    let middle = ((a + b) / 2.0 * 1e9).round() / 1e9;
    let whole = !da && !db;
    let said = if pa || pb {
        format!("{middle}%")
    } else if whole && !unit && middle.fract() != 0.0 && a.max(b) <= 10.0 && a.min(b) >= 0.0 {
        format!("{}%", middle * 10.0)
    } else {
        format!("{middle}")
    };
    let span = toks[i..i + 4].join(" ");
    let mut out: Vec<String> = toks[..i].to_vec();
    out.push(said);
    out.extend(toks[i + 4..].iter().cloned());
    let text: Vec<&str> = out.iter().map(|t| if t == CLAUSE { "," } else { t.as_str() }).collect();
    Some((text.join(" "), span))
}

/// "more or less medium", "firm, more or less": the prompt without the approximation (which
/// names no direction), when something else is left; `None` without one.
pub(crate) fn without_approximation(prompt: &str) -> Option<String> {
    let toks = tokenize(prompt);
    let i = toks.windows(3).position(|w| w[0] == "more" && w[1] == "or" && w[2] == "less")?;
    let rest: Vec<&str> =
        toks[..i].iter().chain(&toks[i + 3..]).map(|t| if t == CLAUSE { "," } else { t.as_str() }).collect();
    rest.iter().any(|t| *t != ",").then(|| rest.join(" "))
}

/// "turn it up to eleven", "crank it up to 11": past the top of a dial of ten, the most; the
/// prompt with "the max" for the number.
pub(crate) fn up_to_eleven(prompt: &str) -> Option<(String, String)> {
    let toks = tokenize(prompt);
    // "up to 11", "an 11", "turn it to 11", "take it to eleven" (a dial's verb before "to").
    let dial = |k: usize| {
        toks[..k].iter().rev().take_while(|t| t.as_str() != CLAUSE).any(|t| {
            matches!(t.as_str(), "turn" | "crank" | "take" | "go" | "goes" | "dial" | "jack" | "ramp" | "pump" | "bump")
        })
    };
    let n = (1..toks.len()).find(|&k| {
        matches!(toks[k].as_str(), "eleven" | "11")
            && (toks[k - 1] == "an" || toks[k - 1] == "to" && (k >= 2 && toks[k - 2] == "up" || dial(k - 1)))
    })?;
    // Not a unit or a scale after it ("up to 11 cm", "up to 11 out of 20").
    if toks.get(n + 1).is_some_and(|t| t != CLAUSE && t != "please") {
        return None;
    }
    let i = if n >= 2 && toks[n - 2] == "up" { n - 2 } else { n - 1 };
    let rest: Vec<&str> = toks[..n]
        .iter()
        .map(String::as_str)
        .filter(|t| *t != "an")
        .chain(["the", "max"])
        .chain(toks[n + 1..].iter().map(String::as_str))
        .map(|t| if t == CLAUSE { "," } else { t })
        .collect();
    Some((rest.join(" "), toks[i..=n].join(" ")))
}

/// "halfway between that and the firmest", "somewhere between this and medium", "between the
/// max and where it is now": the level named beside the current style, and the span's words;
/// `None` unless one end of a "between … and …" is the current style.
pub(crate) fn between_now_and(prompt: &str) -> Option<(String, String)> {
    let toks = tokenize(prompt);
    // ("in the middle of what you did and the max")
    let b = (0..toks.len()).find(|&i| {
        toks[i] == "between" || toks[i] == "of" && i > 0 && matches!(toks[i - 1].as_str(), "middle" | "midpoint")
    })?;
    let end = toks[b..].iter().position(|t| t == CLAUSE).map_or(toks.len(), |k| b + k);
    let and = b + toks[b..end].iter().position(|t| t == "and")?;
    let now = |part: &[String]| {
        let words: Vec<&str> =
            part.iter().map(String::as_str).filter(|w| !matches!(*w, "the" | "what" | "is" | "it" | "its")).collect();
        matches!(
            words.as_slice(),
            ["that"]
                | ["this"]
                | ["now"]
                | ["here"]
                | ["current"]
                | ["current", "one" | "style" | "setting" | "level"]
                | ["where", "you", "are"]
                | ["where", "you", "are", "now"]
                | ["where", "now"]
                | ["how", "now"]
                // "between how it is and the tightest", "between where it is and max".
                | ["how"]
                | ["where"]
                | ["where", "we", "are"]
                | ["where", "we", "are", "now"]
                | ["this", "one"]
                | ["that", "one"]
                | ["you", "have", "now"]
                | ["you", "are", "doing", "now"]
                | ["you", "are", "doing"]
                | ["youre", "doing"]
                | ["youre", "doing", "now"]
                | ["you", "did"]
                | ["you", "just", "did"]
        )
    };
    let (first, second) = (&toks[b + 1..and], &toks[and + 1..end]);
    let level = if now(first) && !second.is_empty() {
        second
    } else if now(second) && !first.is_empty() {
        first
    } else {
        return None;
    };
    // "between this and the last one": beside the current style, "the last one" is the one
    // before it (as the last one it would be the current style itself).
    let level = if asks_recall(level) == Some(crate::history::Recall::Last) {
        "the one before that".to_string()
    } else {
        level.join(" ")
    };
    let said_from = if toks[b] == "of" { b - 1 } else { b };
    Some((level, toks[said_from..end].join(" ")))
}

/// "halfway between the first and the second", "somewhere between the second one and the
/// start", "between the last two", "in between those", "a mix of the first two": two earlier styles by their place,
/// each as a prompt of its own ("the first one", "the last one" is the current style, "the one
/// before that" the style before it), and the words that said it; `None` unless both are.
pub(crate) fn between_earlier(prompt: &str) -> Option<(String, String, String)> {
    let toks = tokenize(prompt);
    let b = toks.iter().position(|t| matches!(t.as_str(), "between" | "mix" | "blend" | "average"))?;
    let end = toks[b..].iter().position(|t| t == CLAUSE).map_or(toks.len(), |k| b + k);
    let words: Vec<&str> = toks[b + 1..end]
        .iter()
        .map(String::as_str)
        .filter(|w| !matches!(*w, "of" | "the" | "ones" | "styles" | "please" | "now"))
        .collect();
    let said = toks[b..end].join(" ");
    match words.as_slice() {
        // ("something in between those", "between these two": the two just tried.)
        ["last", "two"] | ["two", "last"] | ["those" | "these" | "them"] | ["those" | "these", "two"] => {
            Some(("the last one".into(), "the one before that".into(), said))
        }
        ["first", "two"] | ["two", "first"] => Some(("the first one".into(), "the second one".into(), said)),
        _ => {
            let and = b + 1 + toks[b + 1..end].iter().position(|t| t == "and")?;
            let part = |ts: &[String]| ts.iter().map(String::as_str).collect::<Vec<_>>().join(" ");
            let (first, second) = (part(&toks[b + 1..and]), part(&toks[and + 1..end]));
            let earlier = |p: &str| asks_recall(&tokenize(p)).is_some();
            (earlier(&first) && earlier(&second)).then_some((first, second, said))
        }
    }
}

/// "it can't take that much pressure", "the cloth won't handle so much force", "it cannot take
/// much more": what something cannot bear, said as "too much" (a complaint, a step toward less;
/// "I can't stand how gentle it is" is "too gentle"), and the words it replaced; `None` without
/// such words.
pub(crate) fn cannot_take(prompt: &str) -> Option<(String, String)> {
    let toks = tokenize(prompt);
    let words: Vec<&str> = toks.iter().map(String::as_str).collect();
    for i in 0..words.len() {
        let next = match words[i..] {
            ["can", "not", ..] => i + 2,
            ["cant" | "cannot" | "couldnt" | "wont" | "wouldnt", ..] => i + 1,
            _ => continue,
        };
        if !words
            .get(next)
            .is_some_and(|w| matches!(*w, "take" | "handle" | "stand" | "withstand" | "bear" | "survive"))
        {
            continue;
        }
        let mut j = next + 1;
        // "I can't stand how gentle it is": too gentle.
        let (said, end): (&[&str], usize) = if words.get(j) == Some(&"how") {
            (&["too"], j + 1)
        } else {
            if words.get(j).is_some_and(|w| matches!(*w, "that" | "so" | "this" | "too")) {
                j += 1;
            }
            if words.get(j) != Some(&"much") {
                continue;
            }
            (&["too", "much"], if words.get(j + 1) == Some(&"more") { j + 2 } else { j + 1 })
        };
        let text: Vec<&str> = words[..i]
            .iter()
            .copied()
            .chain(said.iter().copied())
            .chain(words[end..].iter().copied())
            .map(|t| if t == CLAUSE { "," } else { t })
            .collect();
        return Some((text.join(" "), words[i..end].join(" ")));
    }
    None
}

/// The part of a prompt after its last correction, and the correction's words; `None` when the
/// prompt takes nothing back (or nothing follows the correction).
pub(crate) fn corrected(prompt: &str) -> Option<(String, String)> {
    let toks = tokenize(prompt);
    // Clause marks between a correction's words ("no, wait") do not separate them.
    let words: Vec<(usize, &str)> =
        toks.iter().enumerate().filter(|(_, t)| t.as_str() != CLAUSE).map(|(i, t)| (i, t.as_str())).collect();
    let mut cut = None;
    for start in 0..words.len() {
        for marker in CORRECTIONS {
            let end = start + marker.len();
            // Something must come before a correction for it to take anything back.
            if start > 0 && end <= words.len() && words[start..end].iter().map(|(_, w)| *w).eq(marker.iter().copied()) {
                // ("don't scratch that table" is a warning: "scratch that" ends its clause.)
                let after = toks.get(words[end - 1].0 + 1);
                if marker[0] != "scratch" || after.is_none_or(|t| t == CLAUSE) {
                    cut = Some((words[end - 1].0 + 1, marker.join(" ")));
                }
            }
        }
    }
    // "firmer… no, softer": a lone "no" between two clause marks, after something; "the firmest
    // possible, no the lightest", "softer, no make it firmer": a clause opened by "no" and a
    // new request (were read together: "no the lightest" as "not the lightest").
    let opens_anew = |t: &str| matches!(t, "the" | "make" | "go" | "just" | "actually" | "rather");
    if let Some(k) = (2..toks.len().saturating_sub(1))
        .rev()
        .find(|&k| toks[k] == "no" && toks[k - 1] == CLAUSE && (toks[k + 1] == CLAUSE || opens_anew(&toks[k + 1])))
    {
        let rest_from = if toks[k + 1] == CLAUSE { k + 2 } else { k + 1 };
        if cut.as_ref().is_none_or(|(from, _)| *from <= k) {
            cut = Some((rest_from, "no".to_string()));
        }
    }
    let (from, marker) = cut?;
    let rest: Vec<&str> = toks[from..].iter().map(|t| if t == CLAUSE { "," } else { t.as_str() }).collect();
    let rest = rest.join(" ").trim_start_matches([' ', ',']).to_string();
    (!rest.trim().is_empty()).then_some((rest, marker))
}

/// What a cloth is worked on, for heights said by the distance to it ("close to the table").
pub(crate) const SURFACES: &[&str] =
    &["table", "tabletop", "surface", "counter", "countertop", "desk", "worktop", "bench", "floor", "wood", "glass"];

/// "keep the pad close to the table", "stay near the surface", "stay far from the table": a
/// height said by the distance to the surface worked on, read as "low height" and "high height"
/// (the noun keeps it off another axis: "wipe slowly close to the table"); after "too" as "low"
/// and "high", the complaints ("too close to the table"). "back away from the table" is a move.
pub(crate) fn surface_distance(toks: &mut Vec<String>) {
    let mut i = 0;
    while i + 1 < toks.len() {
        let near = matches!(toks[i].as_str(), "close" | "near" | "right")
            && matches!(toks[i + 1].as_str(), "to" | "on")
            || toks[i] == "near" && toks[i + 1] != "to";
        let stays = i.checked_sub(1).is_some_and(|j| matches!(toks[j].as_str(), "stay" | "keep" | "remain" | "hover"));
        let far = toks[i] == "far" && toks[i + 1] == "from"
            || toks[i] == "away" && toks[i + 1] == "from" && stays
            || toks[i] == "far" && toks[i + 1] == "away" && toks.get(i + 2).is_some_and(|t| t == "from");
        if near || far {
            let mut k = i + match (toks[i].as_str(), toks[i + 1].as_str()) {
                ("far", "away") => 3,
                ("near", next) if next != "to" => 1,
                _ => 2,
            };
            if toks.get(k).is_some_and(|t| matches!(t.as_str(), "the" | "a" | "its" | "your")) {
                k += 1;
            }
            if toks.get(k).is_some_and(|t| SURFACES.contains(&t.as_str())) {
                let level = if near { "low" } else { "high" }.to_string();
                let complaint = i.checked_sub(1).is_some_and(|j| toks[j] == "too");
                let with = if complaint { vec![level] } else { vec![level, "height".to_string()] };
                toks.splice(i..=k, with);
            }
        }
        i += 1;
    }
}
