//! Tokens of a prompt: lower-cased words, clause breaks as `|` (`CLAUSE`), chat spellings
//! and set repeats written out; the readers of `builtin` and `composite` start from them.

/// The token that ends a clause (",", ".", ";", "!", "?" and brackets in a prompt).
pub(crate) const CLAUSE: &str = "|";

/// Where the clause holding token `i` begins.
pub(crate) fn clause_start(toks: &[String], i: usize) -> usize {
    toks[..i].iter().rposition(|t| t == CLAUSE).map_or(0, |k| k + 1)
}

/// Lower-cases and splits a prompt into words; punctuation that ends a clause becomes `|`,
/// hyphens and slashes split words, apostrophes vanish ("don't" → "dont"), "70%" and "8/10" stay
/// tokens.
pub fn tokenize(prompt: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    // A letter said three or more times in a row ("loooser", "tighterrr") is written twice: no
    // English word has more, and the typing-slip reader finds the word from there; once where
    // that makes a short word of degree ("moooore", "veeery", "nooo").
    const STRETCHED: &[&str] = &["more", "very", "so", "no", "much", "way", "lot", "bit", "less", "yes", "please"];
    let flush = |word: &mut String, out: &mut Vec<String>| {
        if word.is_empty() {
            return;
        }
        // (Most words have no such run: they are kept as they are.)
        let mut run = 0;
        let mut last = None;
        let stretched = word.chars().any(|c| {
            run = if Some(c) == last { run + 1 } else { 1 };
            last = Some(c);
            run == 3 && c.is_alphabetic()
        });
        if !stretched {
            out.push(std::mem::take(word));
            return;
        }
        let (mut twice, mut once) = (String::with_capacity(word.len()), String::with_capacity(word.len()));
        let (mut run, mut last) = (0, None);
        for c in word.chars() {
            run = if Some(c) == last { run + 1 } else { 1 };
            last = Some(c);
            if run <= 2 || !c.is_alphabetic() {
                twice.push(c);
            }
        }
        let mut prev = None;
        for c in twice.chars() {
            if Some(c) != prev || !c.is_alphabetic() {
                once.push(c);
            }
            prev = Some(c);
        }
        word.clear();
        out.push(if STRETCHED.contains(&once.as_str()) {
            once
        } else if once == "realy" {
            "really".to_string() // "reaaally"
        } else {
            twice
        });
    };
    let chars: Vec<char> = prompt.chars().flat_map(char::to_lowercase).collect();
    for (k, &ch) in chars.iter().enumerate() {
        let after_digit = word.chars().last().is_some_and(|c| c.is_ascii_digit());
        // "8/10" stays one token (a rating); other slashes split words.
        let rating_slash = ch == '/'
            && after_digit
            && word.chars().all(|c| c.is_ascii_digit())
            && chars.get(k + 1).is_some_and(char::is_ascii_digit);
        // "-0.3", "+2": a sign before a number, where no word goes on into it ("1-5" is a span).
        let sign = matches!(ch, '-' | '+' | '−')
            && word.is_empty()
            && (k == 0 || !chars[k - 1].is_alphanumeric())
            && chars.get(k + 1).is_some_and(char::is_ascii_digit);
        if sign {
            word.push(if ch == '+' { '+' } else { '-' });
        } else if ch.is_alphanumeric() || ch == '.' && after_digit || rating_slash {
            word.push(ch);
        } else if ch == '%' {
            word.push('%');
            flush(&mut word, &mut out);
        } else if matches!(ch, '↑' | '⬆' | '↓' | '⬇') {
            // "pressure ↑": more of it; "↓": less.
            flush(&mut word, &mut out);
            out.push(if matches!(ch, '↑' | '⬆') { "more" } else { "less" }.to_string());
        } else if ch == '\'' || ch == '’' {
            // drop apostrophes inside words
        } else {
            flush(&mut word, &mut out);
            // "pressure: low", "speed: fast": a colon after a clause's first word names what
            // follows, it does not end a clause.
            // ("firmness level: high": the name may take two words.)
            let in_clause = out.iter().rev().take_while(|w| *w != CLAUSE).count();
            let labels_next = ch == ':' && (1..=2).contains(&in_clause);
            if matches!(ch, ',' | '.' | ';' | ':' | '!' | '?' | '(' | ')')
                && out.last().is_some_and(|w| w != CLAUSE)
                && !labels_next
            {
                out.push(CLAUSE.to_string());
            }
        }
    }
    flush(&mut word, &mut out);
    // A trailing "." stuck to a number ("0.5.") is removed.
    for w in &mut out {
        while w.ends_with('.') {
            w.pop();
        }
    }
    out.retain(|w| !w.is_empty());
    emphatic_very(once_more(chat_spellings(out)))
}

/// "the very first one", "back to the very beginning", "the very same": "very" stresses the
/// place named, it is no degree (it made "slightly firmer than the very first one" a normal
/// step, and "the very beginning" went unread).
fn emphatic_very(mut toks: Vec<String>) -> Vec<String> {
    const PLACES: &[&str] =
        &["first", "last", "beginning", "start", "end", "top", "bottom", "same", "next", "previous", "second", "third"];
    let mut i = 1;
    while i + 1 < toks.len() {
        if toks[i] == "very" && toks[i - 1] == "the" && PLACES.contains(&toks[i + 1].as_str()) {
            toks.remove(i);
        } else {
            i += 1;
        }
    }
    toks
}

/// "one more time", "1 more time": "once more", a repeat (not a word of speed's "time").
fn once_more(mut toks: Vec<String>) -> Vec<String> {
    while let Some(i) = (0..toks.len().saturating_sub(2))
        .find(|&i| matches!(toks[i].as_str(), "one" | "1") && toks[i + 1] == "more" && toks[i + 2] == "time")
    {
        toks.splice(i..i + 3, ["once".to_string(), "more".to_string()]);
    }
    toks
}

/// Words as people type them in a chat: degree words run together ("abit", "alittle", "alot"),
/// "lil" and "tite" for "little" and "tight", "moar" and "les" for "more" and "less", and "lose" for "loose" after a word of degree or of
/// being ("a bit lose", "more lose", "it's lose"; "don't lose contact" is the verb); "v gentle"
/// and "firm af" for "very", "super duper" for "super", "w/o" for "without", "y so hard" for
/// "why".
fn chat_spellings(toks: Vec<String>) -> Vec<String> {
    // Words after which "lose" can only be the adjective.
    const LOOSE_AFTER: &[&str] = &[
        "more", "less", "too", "very", "so", "bit", "little", "quite", "really", "lot", "its", "is", "was", "are",
        "kinda", "pretty", "fairly", "nice",
    ];
    if !toks.iter().any(|t| {
        matches!(
            t.as_str(),
            "abit" | "alittle" | "alot" | "lil" | "tite" | "lose" | "moar" | "les" | "v" | "af" | "duper" | "w" | "y"
        )
    }) {
        return toks;
    }
    let n = toks.len();
    let mut out: Vec<String> = Vec::with_capacity(n + 2);
    let mut toks = toks.into_iter().enumerate().peekable();
    while let Some((k, t)) = toks.next() {
        let prev = out.last().map(String::as_str);
        let next = toks.peek().map(|(_, t)| t.as_str());
        match t.as_str() {
            "v" if k + 1 < n && next != Some(CLAUSE) => out.push("very".into()),
            "af" if prev.is_some_and(|p| p != CLAUSE) => {
                let at = out.len() - 1;
                out.insert(at, "very".into());
            }
            "duper" if prev == Some("super") => {}
            "w" if next == Some("o") => {
                toks.next();
                out.push("without".into());
            }
            "w" if k + 1 < n => out.push("with".into()),
            "y" if matches!(next, Some("so" | "is" | "are" | "did" | "do" | "does" | "r")) => out.push("why".into()),
            "abit" | "alittle" | "alot" => {
                out.push("a".into());
                out.push(t[1..].to_string());
            }
            "lil" => out.push("little".into()),
            "tite" => out.push("tight".into()),
            "moar" => out.push("more".into()),
            "les" => out.push("less".into()),
            "lose" if prev.is_some_and(|p| LOOSE_AFTER.contains(&p)) => out.push("loose".into()),
            _ => out.push(t),
        }
    }
    out
}

/// Tokens written out again as a prompt: clause breaks as commas, none at either end.
pub(crate) fn clause_text(toks: &[String]) -> String {
    let words: Vec<&str> = toks.iter().map(|t| if t == CLAUSE { "," } else { t.as_str() }).collect();
    words.join(" ").trim_matches(|c: char| c == ',' || c == ' ').to_string()
}

/// Whether the word at `i` is "time" of an occasion ("last time", "this time", "the first
/// time", "every time"), not the noun of duration a speed axis owns ("take more time").
pub(crate) fn is_occasion(toks: &[String], i: usize) -> bool {
    matches!(toks[i].as_str(), "time" | "times")
        && i > 0
        && matches!(
            toks[i - 1].as_str(),
            "last"
                | "this"
                | "next"
                | "that"
                | "each"
                | "every"
                | "first"
                | "second"
                | "third"
                | "one"
                | "any"
                | "some"
                | "other"
                | "previous"
        )
}
