"""Repair misheard words against the scene vocabulary, by sound and by spelling.

"green cut" -> "green cup"; "look up next to the laptop" -> "the cup next to the laptop" (a
two-word span may become a determiner + noun); "tree" -> "three" when "three" is an expected
answer. Conservative by design: function words, command words, colours, numbers and answer words
are never replaced, and a replacement needs a near-identical phonetic key *and* similar spelling.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from dialogue.channel import Expectation
from perception.language.vocabulary import COMMAND_VERBS, NUMBER_WORDS, ORDINAL_WORDS

from audio.text import normalise_transcript

__all__ = ["Repair", "repair_text", "repair_for", "repair_options", "repair_options_for", "phonetic_key", "edit_distance", "PROTECTED_WORDS"]

PROTECTED_WORDS = frozenset("""
a an the this that these those it its one ones thing things object item stuff something
i me my you your we us he she they them please thanks thank can could would will you'd like want
put where
is are was be up down out off over at in on into onto under below above beside besides behind near
next to of from with without by between among around against front back top bottom side inside
left right middle center centre closest nearest farthest furthest biggest smallest largest
big small large little tall short long wide and or but not no yes yeah yep nope none neither
either both all any other another same last number zero okay ok sure correct wrong right
what which who how here there now then again sorry um uh er hmm oh well just only also
red green blue yellow black white brown grey gray orange pink purple silver gold golden beige
dark light wooden metal plastic glass open closed empty full
plain clear striped dotted round square shiny dirty clean new old broken heavy soft hard
""".split()) | frozenset((*COMMAND_VERBS, *ORDINAL_WORDS, *NUMBER_WORDS))
# Short function words that a recogniser splits off a noun ("the cup" heard as "look up").
_ABSORBABLE = frozenset({"up", "a", "an", "and", "of", "it", "is", "as", "or", "uh", "um"})
_DETERMINERS = frozenset({"the", "a", "an", "this", "that", "my", "your"})
# Whole-answer homophones seen from whisper on digits (applied only when they make an answer).
_ANSWER_HOMOPHONES = {"to": "two", "too": "two", "for": "four", "fore": "four", "won": "one",
                      "when": "one", "free": "three", "tree": "three", "sree": "three",
                      "ate": "eight", "nein": "nine", "tu": "two", "wan": "one"}
# Command verbs as recognisers mishear them (whisper tiny.en hears espeak's "grab" as "ramp");
# used only for the first word when a determiner follows ("ramp the green cup").
_VERB_MISHEARINGS = {"ramp": "grab", "crab": "grab", "grob": "grab", "grap": "grab", "grub": "grab",
                     "rob": "grab", "grabbed": "grab", "brink": "bring", "pig": "pick"}

# "bring meet the cup": the object pronoun after a command verb, as recognisers mishear it
_AFTER_VERB = {"meet": "me", "mee": "me", "knee": "me", "mi": "me", "mean": "me"}
_VERBS = frozenset((*COMMAND_VERBS, "tell"))
# words two misheard words may be joined into although they are protected ("left post" -> leftmost)
_EXTRA_TARGETS = frozenset({"leftmost", "rightmost", "topmost", "bottommost", "closest", "nearest", "farthest",
                            "furthest", "biggest", "smallest", "largest"})

try:  # the project's colours and object nouns: a recogniser that heard "the couch" heard it right
    from perception.language.lexicon import COLOURS as _COLOURS, object_nouns
    _COLOUR_WORDS = frozenset(w for w in _COLOURS if " " not in w)
    PROTECTED_WORDS = PROTECTED_WORDS | _COLOUR_WORDS
    OBJECT_NOUNS = object_nouns()
except Exception:  # pragma: no cover - perception is part of this project
    OBJECT_NOUNS = frozenset()
    _COLOUR_WORDS = frozenset()


@dataclass(frozen=True)
class Repair:
    """``text``: repaired words; ``heard``: the input (normalised); ``pairs``: (heard, replaced by)."""

    text: str
    heard: str
    pairs: tuple[tuple[str, str], ...] = ()


def edit_distance(a: str, b: str) -> int:
    """Levenshtein distance."""
    if a == b:
        return 0
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb)))
        prev = cur
    return prev[-1]


_RULES = [
    (r"^kn|^gn|^pn|^wr|^ps", lambda m: m.group(0)[1]), (r"^x", lambda m: "s"),
    (r"ph", "f"), (r"ck", "k"), (r"sch", "sk"), (r"tch", "x"), (r"th", "0"), (r"sh|ch", "x"),
    (r"wh", "w"), (r"qu", "kw"), (r"dg(?=[eiy])", "j"), (r"gh(?![aeiou])", ""),
    (r"c(?=[eiy])", "s"), (r"g(?=[eiy])", "j"), (r"x", "ks"),
]


def phonetic_key(text: str) -> str:
    """A small Metaphone-like key: consonant skeleton, voiced/unvoiced kept apart except d/t,
    initial vowel kept as "A". "cup" -> "KP", "look up" -> "LKP", "the cup" -> "0KP"."""
    w = re.sub(r"[^a-z]", "", text.lower())
    if not w:
        return ""
    for pat, rep in _RULES:
        w = re.sub(pat, rep, w)
    w = w.replace("c", "k").replace("q", "k").replace("z", "s").replace("v", "f").replace("d", "t")
    out = []
    for i, ch in enumerate(w):
        nxt = w[i + 1] if i + 1 < len(w) else ""
        if ch in "aeiou":
            if i == 0:
                out.append("A")
            continue
        if ch in "wy" and nxt not in "aeiou":
            continue
        if ch == "h" and (i > 0 and w[i - 1] not in "aeiou" or nxt not in "aeiou"):
            continue
        c = ch.upper()
        if not out or out[-1] != c:
            out.append(c)
    return "".join(out)


def _letters(text: str) -> str:
    """Letters with spelling-only differences removed ("ck"/"c"/"q" as "k", "ph" as "f")."""
    t = re.sub(r"[^a-z]", "", text).replace("ck", "k").replace("ph", "f")
    return re.sub(r"c(?![eiy])", "k", t).replace("q", "k").replace("z", "s")


def _spelling(a: str, b: str) -> float:
    la, lb = _letters(a), _letters(b)
    return edit_distance(la, lb) / max(len(la), len(lb), 1)


def _score(span: str, candidate: str, bare: str | None = None) -> tuple[int, float] | None:
    """(phonetic key distance, spelling distance) when close enough, else None. ``bare``: the
    candidate without the determiner that was added to it (spelling may match either)."""
    ks, kc = phonetic_key(span), phonetic_key(candidate)
    if not kc or not ks:
        return None
    kd = edit_distance(ks, kc)
    sd = _spelling(span, candidate) if bare is None else min(_spelling(span, candidate), _spelling(span, bare))
    limit = 0 if len(kc) < 2 else (1 if len(kc) <= 4 else 2)
    if kd > limit or sd > 0.6:
        return None
    return kd, sd


def repair_text(text: str, vocabulary, answers=()) -> Repair:
    """Replace words outside ``vocabulary`` (single words or phrases such as "coffee table") by
    the closest vocabulary entry, when close enough. ``answers`` are complete expected answers
    ("two", "the second one"): a whole-answer homophone ("to" -> "two") is fixed first."""
    return repair_options(text, vocabulary, answers, limit=1)[0]


def repair_options(text: str, vocabulary, answers=(), limit: int = 4) -> tuple[Repair, ...]:
    """:func:`repair_text` first, then up to ``limit - 1`` other repairs that replace one span by
    another entry nearly as close ("rent cut" -> "red cup", then "remote cup"), so that grounding,
    not spelling, decides between them. Always at least one Repair."""
    heard = normalise_transcript(text)
    words = heard.split()
    answer_set = {normalise_transcript(a) for a in answers} - {""}
    if not words:
        return (Repair("", heard),)
    if heard in answer_set:
        return (Repair(heard, heard),)
    alt = [_ANSWER_HOMOPHONES.get(w, w) for w in words]
    if alt != words and " ".join(alt) in answer_set:
        pairs = tuple((a, b) for a, b in zip(words, alt) if a != b)
        return (Repair(" ".join(alt), heard, pairs),)

    phrases = {normalise_transcript(v) for v in vocabulary} | answer_set
    phrases.discard("")
    known = {w for p in phrases for w in p.split()} | PROTECTED_WORDS | OBJECT_NOUNS
    singles = sorted({p for p in phrases if " " not in p} - PROTECTED_WORDS)
    # scene colours are never a repair's first choice, but may be its alternative ("rent" -> "red")
    colours = sorted({p for p in phrases if " " not in p} & _COLOUR_WORDS)
    doubles = sorted({p for p in phrases if p.count(" ") == 1})
    out: list[str] = []
    pairs: list[tuple[str, str]] = []
    others: list[tuple[int, int, str, list[str]]] = []   # (where in out, words, span, other entries)
    i = 0
    while i < len(words):
        w = words[i]
        nxt = words[i + 1] if i + 1 < len(words) else None
        if w in _AFTER_VERB and out and out[-1] in _VERBS:
            pairs.append((w, _AFTER_VERB[w]))
            out.append(_AFTER_VERB[w])
            i += 1
            continue
        if w not in known and nxt in _DETERMINERS and (i == 0 or out[-1] == "please"):
            # verb position ("ramp the ..."): never a scene noun; fix a known verb mishearing
            verb = _VERB_MISHEARINGS.get(w)
            if verb:
                pairs.append((w, verb))
            out.append(verb or w)
            i += 1
            continue
        if nxt is not None:  # "left post" -> "leftmost": two words that join into a positional word
            joined_extra = next((x for x in sorted(_EXTRA_TARGETS) if edit_distance(w + nxt, x) <= 1), None)
            if joined_extra is not None and f"{w} {nxt}" != joined_extra:
                pairs.append((f"{w} {nxt}", joined_extra))
                out.append(joined_extra)
                i += 2
                continue
        single_ok = w not in known and len(w) >= 3
        pair_ok = nxt is not None and (w not in known or nxt not in known) and all(
            x in _ABSORBABLE or x not in known for x in (w, nxt))
        compound_ok = nxt is not None and (w not in known or nxt not in known)   # "lab top"
        if not (single_ok or pair_ok or compound_ok):
            out.append(w)
            i += 1
            continue
        found: list[tuple] = []   # (kd, word-count mismatch, -n_words, sd, replacement)
        extra: list[tuple] = []   # alternatives only
        det_before = bool(out) and out[-1] in _DETERMINERS
        if single_ok:
            for cand in singles:
                s = _score(w, cand)
                if s:
                    found.append((s[0], 0, -1, s[1], cand))
            for cand in colours:
                s = _score(w, cand)
                if s:
                    extra.append((s[0], 0, -1, s[1], cand))
        if pair_ok:
            span = f"{w} {nxt}"
            cands = [(c, 0, None) for c in doubles] + [(c, 1, None) for c in singles]
            if not det_before:
                cands += [("the " + c, 0, c) for c in singles]
            for cand, mismatch, bare in cands:
                s = _score(span, cand, bare)
                if s:
                    found.append((s[0], mismatch, -2, s[1], cand))
        elif compound_ok:
            joined = w + nxt
            for cand in singles:
                if edit_distance(joined, cand) <= 1 and len(cand) >= 5:
                    found.append((0, 0, -2, edit_distance(joined, cand) / len(cand), cand))
        if not found:
            out.append(w)
            i += 1
            continue
        found.sort()
        best = found[0]
        n, repl = -best[2], best[4]
        span = " ".join(words[i:i + n])
        near = [f[4] for f in sorted(found[1:] + extra) if f[2] == best[2] and f[0] <= best[0] + 1 and f[4] != repl]
        if near:
            others.append((len(out), len(repl.split()), span, list(dict.fromkeys(near))))
        out.extend(repl.split())
        if span != repl:
            pairs.append((span, repl))
        i += n
    first = Repair(" ".join(out), heard, tuple(pairs))
    result = [first]
    for at, n_out, span, entries in others:
        for entry in entries:
            if len(result) >= limit:
                break
            words_alt = out[:at] + entry.split() + out[at + n_out:]
            alt_pairs = tuple(p for p in pairs if p[0] != span) + (((span, entry),) if span != entry else ())
            result.append(Repair(" ".join(words_alt), heard, alt_pairs))
    return tuple(result[:max(1, limit)])


def repair_for(text: str, expect: Expectation) -> Repair:
    """:func:`repair_text` with the expectation's vocabulary, replies and option phrases."""
    return repair_options_for(text, expect, limit=1)[0]


def repair_options_for(text: str, expect: Expectation, limit: int = 4) -> tuple[Repair, ...]:
    """:func:`repair_options` with the expectation's vocabulary, replies and option phrases."""
    vocab = (*expect.vocabulary, *expect.options)
    return repair_options(text, vocab, answers=(*expect.replies, *expect.options), limit=limit)
