#!/usr/bin/env python3
"""Generates crates/reason/wordnet.tsv: words related to the built-in reasoner's pole words,
with the direction they pull, read from WordNet 3.0 (Debian's `wordnet-base`, files in
/usr/share/wordnet, or the folder given as the first argument).

For every pole word of crates/reason/lexicon.toml ([high] and [low]) it takes the adjective
senses in common use (those WordNet's sense-tagged corpus has seen, at least the first) whose
head's antonym is a clear pole word of the other end (strength >= 0.6: "hard" as
opposed to "soft" is kept, "hard" as opposed to "easy" is not) and that belong to no special
field (WordNet's domain pointers: phonetics' "hard" consonants are left out), and from each
kept sense:
  * the synonyms in the sense and the satellites of its head (same direction, `syn`/`similar`),
  * the words of the antonym head (opposite direction, `antonym`),
  * the derivationally related verbs and nouns of those words (`derived`: "tightness"), with
    their part of speech, and the verb antonyms of derived verbs;
  * the change-of-state verbs English derives from them ("tighten", "slacken", "intensify",
    "relax"), where WordNet lists the verb (its derivation links miss most of them).
Words the hand lexicon already knows, multi-word entries and words reached with both directions
are left out. Output columns: word, pos (a/v/n), direction (+1 more intense, -1 less), strength
(of the pole word it came from, scaled by the relation), relation, source pole word.

With --generalisation it instead writes crates/reason/prompts/generalisation.jsonl: the same WordNet relations
of every pole word (synonyms, satellites, antonyms, derivations) put into the prompt corpus's
frames, as the test set of the reasoner's generalisation (see the README).
"""
import json
import os
import sys
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
args = [a for a in sys.argv[1:] if not a.startswith("--")]
WN = args[0] if args else "/usr/share/wordnet"

POS_FILES = {"a": "data.adj", "v": "data.verb", "n": "data.noun"}


def load(pos):
    synsets = {}
    with open(os.path.join(WN, POS_FILES[pos]), encoding="utf-8") as f:
        for line in f:
            if line.startswith(" "):
                continue
            head, _, gloss = line.partition(" | ")
            head = head.split()
            offset, ss_type = head[0], head[2]
            n = int(head[3], 16)
            words = []
            k = 4
            for _ in range(n):
                w = head[k].lower()
                if "(" in w:
                    w = w[: w.index("(")]
                words.append(w)
                k += 2
            p_cnt = int(head[k])
            k += 1
            ptrs = []
            for _ in range(p_cnt):
                sym, off, ppos, st = head[k : k + 4]
                ppos = "a" if ppos == "s" else ppos
                ptrs.append((sym, off, ppos, int(st[:2], 16), int(st[2:], 16)))
                k += 4
            synsets[(pos, offset)] = {"type": ss_type, "words": words, "ptrs": ptrs, "gloss": gloss.strip()}
    return synsets


SYN = {}
for p in POS_FILES:
    SYN.update(load(p))
INDEX = {}
for key, s in SYN.items():
    for w in s["words"]:
        INDEX.setdefault((w, key[0]), []).append(key)

def load_index(pos_name):
    """word → its synset offsets in WordNet's frequency order, cut to the senses seen in the
    sense-tagged corpus (at least the first)."""
    senses = {}
    with open(os.path.join(WN, "index." + pos_name), encoding="utf-8") as f:
        for line in f:
            if line.startswith(" "):
                continue
            t = line.split()
            p_cnt = int(t[3])
            tagged = int(t[5 + p_cnt])
            offsets = t[6 + p_cnt :]
            senses[t[0]] = offsets[: max(1, tagged)]
    return senses


COMMON_ADJ = load_index("adj")

lex = tomllib.load(open(os.path.join(ROOT, "crates/reason/lexicon.toml"), "rb"))
POLES = {w: (1, s) for w, s in lex["high"].items()}
POLES.update({w: (-1, s) for w, s in lex["low"].items()})
KNOWN = set(POLES)
for table in ("high_verbs", "low_verbs", "degree"):
    KNOWN.update(lex[table])
for group in (lex["nouns"], lex["magnitude"], lex["step"], lex["relative"]):
    for v in group.values():
        if isinstance(v, list):
            KNOWN.update(v)
KNOWN.update(lex["stopwords"]["words"])
# Words of work done ("clean", "spotless") are the hand lexicon's: WordNet's "clean" as similar
# to "easy" is a sense no task here has ("make it cleaner" asks for a better result).
KNOWN.update(lex["unfinished"]["done"])
# Words another kind of axis names ([axes.<kind>]: "fast", "slow", "big") are that axis's, not
# intensity words, whatever WordNet relates them to ("fast" is similar to "smooth" there).
OTHER_AXES = set()
for axis in lex.get("axes", {}).values():
    for v in axis.values():
        if isinstance(v, dict):
            OTHER_AXES.update(v)
        elif isinstance(v, list):
            OTHER_AXES.update(w for w in v if " " not in w)
KNOWN.update(OTHER_AXES)


def head_of(key):
    s = SYN[key]
    if s["type"] == "s":
        for sym, off, pos, _, _ in s["ptrs"]:
            if sym == "&":
                return (pos, off)
    return key


def satellites(head):
    return [(pos, off) for sym, off, pos, _, _ in SYN[head]["ptrs"] if sym == "&"]


def specialised(key):
    """A sense of a special field (a WordNet topic, region or usage domain: phonetics' "hard"
    consonants, economics' "tight" money): not what a person means about a robot's style."""
    s = SYN[key]
    if s["gloss"].startswith("(of ") and not any(w in s["gloss"][:40] for w in RESTRICTIONS_KEPT):
        return True  # "(of speech sounds) …", "(of light) …": a restricted sense
    return any(sym.startswith(";") for sym, *_ in s["ptrs"])


# Restricted senses ("(of …)") that still describe touch, pressure or cloth.
RESTRICTIONS_KEPT = ("pressure", "touch", "force", "cloth", "fabric", "textile", "surface", "grip", "rope", "string")


def antonyms(key):
    return [(pos, off) for sym, off, pos, _, _ in SYN[key]["ptrs"] if sym == "!"]


def derived(key):
    """(word, pos) of the derivationally related forms of a synset's words."""
    out = []
    for sym, off, pos, src, tgt in SYN[key]["ptrs"]:
        if sym == "+" and tgt > 0 and (pos, off) in SYN:
            out.append((SYN[(pos, off)]["words"][tgt - 1], pos, (pos, off)))
    return out


def is_verb(w):
    return (w, "v") in INDEX


def verbs_from(word):
    """Change-of-state verbs made from an adjective or noun by English derivation ("tight" →
    "tighten", "intense" → "intensify", "relaxed" → "relax", "strength" → "strengthen"), kept
    only where WordNet lists the verb: WordNet 3.0 links few of them to their adjectives."""
    stem = word[:-1] if word.endswith("e") else word
    cands = [word + "en", stem + "en", word + word[-1] + "en", stem + "ify", stem + "ize", "en" + word]
    if word.endswith("ed"):
        cands += [word[:-2], word[:-1]]
    if word.endswith("y"):
        cands.append(word[:-1] + "ify")
    return [c for c in dict.fromkeys(cands) if c != word and is_verb(c)]


def relations(word, direction):
    """(related word, pos, direction, factor, relation) for one pole word."""
    out = [(v, "v", direction, 0.8, "derived") for v in verbs_from(word)]
    # The other end's clear pole words (strength >= 0.6): a sense of "hard" opposed to "easy"
    # (0.55) is about difficulty, not pressure.
    opposite = {w for w, (d, s) in POLES.items() if d == -direction and s >= 0.6}
    common = set(COMMON_ADJ.get(word, []))
    for key in INDEX.get((word, "a"), []):
        head = head_of(key)
        if key[1] not in common or specialised(key) or specialised(head):
            continue
        ants = antonyms(head)
        ant_words = {w for a in ants for w in SYN[a]["words"]}
        if not (ant_words & opposite):
            continue
        same = set(SYN[key]["words"]) | set(SYN[head]["words"])
        for w in same:
            out.append((w, "a", direction, 0.9, "syn"))
        for s in satellites(head):
            for w in SYN[s]["words"]:
                out.append((w, "a", direction, 0.8, "similar"))
        for a in ants:
            for w in SYN[a]["words"]:
                out.append((w, "a", -direction, 0.8, "antonym"))
        for w in ant_words:
            for v in verbs_from(w):
                out.append((v, "v", -direction, 0.8, "derived"))
        for k2, sign in [(key, 1), (head, 1)] + [(a, -1) for a in ants]:
            for w, pos, target in derived(k2):
                out.append((w, pos, sign * direction, 0.8, "derived"))
                if pos == "n":
                    for v in verbs_from(w):
                        out.append((v, "v", sign * direction, 0.8, "derived"))
                if pos == "v":
                    for a in antonyms(target):
                        for w2 in SYN[a]["words"]:
                            out.append((w2, "v", -sign * direction, 0.8, "derived-antonym"))
    return out


def table():
    found = {}
    for word, (direction, strength) in POLES.items():
        for w, pos, d, factor, rel in relations(word, direction):
            if "_" in w or "-" in w or w in KNOWN or not w.isalpha() or len(w) < 3:
                continue
            entry = found.setdefault((w, pos), {"dirs": set(), "strength": 0.0, "rel": rel, "src": word})
            entry["dirs"].add(d)
            s = round(min(1.0, strength * factor), 2)
            if s > entry["strength"]:
                entry.update(strength=s, rel=rel, src=word)
    rows = []
    for (w, pos), e in sorted(found.items()):
        if len(e["dirs"]) != 1:
            continue  # reached with both directions: ambiguous
        rows.append((w, pos, e["dirs"].pop(), e["strength"], e["rel"], e["src"]))
    return rows


def write_table():
    rows = table()
    path = os.path.join(ROOT, "crates/reason/wordnet.tsv")
    with open(path + ".tmp", "w", encoding="utf-8") as f:
        f.write("# Generated by scripts/wordnet_poles.py from WordNet 3.0 (Princeton University, WordNet\n")
        f.write("# licence: see crates/reason/WORDNET-LICENSE). word, pos, direction, strength, relation, source\n")
        for r in rows:
            f.write("\t".join(str(x) for x in r) + "\n")
    os.replace(path + ".tmp", path)
    print(f"{len(rows)} words -> {path}")


# Prompt frames of the corpus (crates/reason/prompts/*.jsonl), with the direction the frame gives the word.
ADJ_RELATIVE = [
    ("a bit more {w} than before", 1),
    ("make it {w}er than before", 1),
    ("even more {w}, please", 1),
    ("a little less {w} than last time", -1),
    ("not so {w}", -1),
]
VERB_RELATIVE = [("please {w} it", 1), ("{w} it a bit", 1), ("{w} it a little more than before", 1)]
ADJ_ABSOLUTE = [("as {w} as possible", 1.0)]


def syllables(w):
    groups, prev = 0, False
    for ch in w:
        v = ch in "aeiouy"
        groups += v and not prev
        prev = v
    return groups - (w.endswith("e") and groups > 1)


def comparative(w):
    """The "-er" form where English uses one (one syllable, or two ending in -y), else None."""
    if syllables(w) > 1 and not (syllables(w) == 2 and w.endswith("y")):
        return None
    if w.endswith("e"):
        return w + "r"
    if len(w) >= 3 and w[-1] not in "aeiouwxy" and w[-2] in "aeiou" and w[-3] not in "aeiou":
        return w + w[-1] + "er"
    if w.endswith("y"):
        return w[:-1] + "ier"
    return w + "er"


def generalisation():
    labels = [json.loads(l) for l in open(os.path.join(ROOT, "crates/reason/prompts/labels.jsonl"), encoding="utf-8") if l.strip()]
    # Words with one direction only: a word WordNet relates to both ends (phonetics' "sonant"
    # is soft as opposed to hard, and hard as opposed to soft) has no direction to expect. Words
    # the hand lexicon gives another role ("moderate" is its midpoint word) are left out too.
    directions = {}
    for word, (direction, _) in POLES.items():
        for w, pos, d, _, _ in relations(word, direction):
            directions.setdefault((w, pos), set()).add(d)
    other_role = set(lex["magnitude"]["midpoint"]) | set(lex["degree"]) | set(lex["stopwords"]["words"]) | OTHER_AXES
    for group in (lex["relative"], lex["step"]):
        for v in group.values():
            if isinstance(v, list):
                other_role.update(v)
    out = []
    seen = set()
    for word, (direction, _) in sorted(POLES.items()):
        for w, pos, d, _, rel in relations(word, direction):
            if "_" in w or "-" in w or not w.isalpha() or w in POLES or (w, pos) in seen:
                continue
            if len(directions[(w, pos)]) != 1 or w in other_role:
                continue
            seen.add((w, pos))
            for task in ("wipe", "fold"):
                if not any(l["task"] == task for l in labels):
                    continue
                frames = []
                if pos == "a":
                    for f, sign in ADJ_RELATIVE:
                        if "{w}er" in f:
                            if comparative(w) is None:
                                continue
                            text = f.replace("{w}er", comparative(w))
                        else:
                            text = f.format(w=w)
                        frames.append({"prompt": text, "direction": "up" if d * sign > 0 else "down"})
                    for f, _ in ADJ_ABSOLUTE:
                        frames.append({"prompt": f.format(w=w), "end": "high" if d > 0 else "low"})
                elif pos == "v":
                    for f, sign in VERB_RELATIVE:
                        frames.append({"prompt": f.format(w=w), "direction": "up" if d * sign > 0 else "down"})
                for fr in frames:
                    fr.update(task=task, word=w, pos=pos, relation=rel, source=word)
                    out.append(fr)
    path = os.path.join(ROOT, "crates/reason/prompts/generalisation.jsonl")
    with open(path + ".tmp", "w", encoding="utf-8") as f:
        for fr in out:
            f.write(json.dumps(fr, ensure_ascii=False) + "\n")
    os.replace(path + ".tmp", path)
    print(f"{len(out)} prompts ({len(seen)} words) -> {path}")


if __name__ == "__main__":
    if "--generalisation" in sys.argv:
        generalisation()
    else:
        write_table()
