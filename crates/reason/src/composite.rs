//! The built-in reasoner on a latent over several named styles ("wipe firmly but slowly", "a
//! bit faster, same pressure"). Each axis is read with its own words (`Lexicon::for_axis`). A
//! prompt is cut into clauses at punctuation and joining words; a clause goes to the axes whose
//! own words it uses (one naming several is cut around their words); a clause that names
//! no axis ("again", "a bit more") goes with the clause beside it, else to the axes the last turn
//! changed, else to the first axis. An axis no clause names keeps its value, so a prompt changes
//! only what it asks for. (A space of one axis never comes here: `SpaceConversation` asks the
//! one-style reasoner.)

use crate::builtin::{tokenize, BuiltinReasoner, CLAUSE};
use crate::{Decision, DecisionKind, Ownership, Reasoner, SpaceDecision, StyleSpace};

/// Words that join two clauses of one prompt, each of which may name its own style.
const JOINERS: &[&str] = &["but", "and", "while", "yet", "though", "although", "whereas", "plus", "however", "then"];

/// A prompt's clauses, as lists of tokens.
fn clauses(prompt: &str) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = vec![Vec::new()];
    for t in tokenize(prompt) {
        if t == CLAUSE || JOINERS.contains(&t.as_str()) {
            out.push(Vec::new());
        } else if let Some(last) = out.last_mut() {
            last.push(t);
        }
    }
    out.retain(|c| !c.is_empty());
    out
}

impl BuiltinReasoner {
    pub(crate) fn decide_composite(&self, space: &StyleSpace, prompt: &str) -> SpaceDecision {
        let mut readers = Vec::with_capacity(space.axes.len());
        for a in &space.axes {
            match self.lexicon.for_axis(&a.name) {
                Ok((lexicon, _)) => readers.push(BuiltinReasoner { lexicon, fallback: self.fallback.clone() }),
                Err(e) => return space.fallback(format!("the words of the style axis {}: {e}", a.name)),
            }
        }
        let k = readers.len();
        let mut parts: Vec<Vec<String>> = vec![Vec::new(); k];
        let mut unnamed: Vec<String> = Vec::new();
        let mut last_owners: Option<Vec<usize>> = None;
        for clause in clauses(prompt) {
            let own: Vec<Vec<Ownership>> =
                readers.iter().map(|r| clause.iter().map(|w| r.lexicon.ownership(w)).collect()).collect();
            let with = |level: Ownership| -> Vec<usize> { (0..k).filter(|&a| own[a].contains(&level)).collect() };
            let strong = with(Ownership::Strong);
            let cut = strong.len() > 1;
            let owners = if strong.is_empty() { with(Ownership::Weak) } else { strong };
            if owners.is_empty() {
                match &last_owners {
                    Some(o) => o.iter().for_each(|&a| parts[a].push(clause.join(" "))),
                    None => unnamed.push(clause.join(" ")),
                }
                continue;
            }
            // A clause naming several axes ("wipe at medium speed with firm pressure") is cut
            // around their words: a word another axis owns goes to it, any other word to the
            // axis of the next owned word (modifiers come before what they modify), or of the
            // last one at the end.
            let owner_of = |i: usize| owners.iter().copied().find(|&a| own[a][i] == Ownership::Strong);
            let mut word_axis: Vec<Option<usize>> = (0..clause.len()).map(owner_of).collect();
            let mut next = None;
            for i in (0..clause.len()).rev() {
                match word_axis[i] {
                    Some(a) => next = Some(a),
                    None => word_axis[i] = next,
                }
            }
            let last = (0..clause.len()).rev().find_map(owner_of);
            for &a in &owners {
                let words: Vec<&str> = clause
                    .iter()
                    .zip(&word_axis)
                    .filter(|(_, w)| !cut || w.or(last) == Some(a))
                    .map(|(t, _)| t.as_str())
                    .collect();
                parts[a].extend(unnamed.iter().cloned());
                parts[a].push(words.join(" "));
            }
            unnamed.clear();
            last_owners = Some(owners);
        }
        if !unnamed.is_empty() {
            // No clause names an axis ("again", "a bit more"): the axes the last turn changed.
            let changed: Vec<usize> = (0..k)
                .filter(|&a| {
                    space.axes[a]
                        .context
                        .history
                        .last()
                        .is_some_and(|t| t.kind != DecisionKind::Unchanged && t.z != t.z_before)
                })
                .collect();
            let targets = if changed.is_empty() { vec![0] } else { changed };
            for a in targets {
                parts[a] = unnamed.clone();
            }
        }
        let axes: Vec<Decision> = (0..k)
            .map(|a| {
                if parts[a].is_empty() {
                    space.keep(a)
                } else {
                    readers[a].decide(&space.axes[a].context, &parts[a].join(", "))
                }
            })
            .collect();
        let explanation = space
            .axes
            .iter()
            .zip(&axes)
            .map(|(a, d)| format!("{}: {}", a.name, d.explanation))
            .collect::<Vec<_>>()
            .join("; ");
        SpaceDecision { axes, explanation }
    }
}
