"""Word tagging for the rule-based language scene graph parser (:mod:`perception.language.parser`).

:func:`split_words`, :func:`strip_command` and :func:`tag` turn text into tagged tokens
(:class:`Tok`), reading the word lists of :mod:`perception.language.word_lists` and the WordNet
tables of the :class:`~perception.language.words.Words` they are handed. A word no list knows is
read as a noun, unless WordNet or the lexicon says otherwise (:func:`_open_class`).
"""
from __future__ import annotations

import re

from perception.language import spelling
from perception.language.tag_context import RULES, Rule, in_context
from perception.language.lexicon import COLOURS, canonical_colour, closest_colour, closest_object_noun, closest_word
from perception.language.vocabulary import fold_text
from perception.language.word_lists import (
    ADJECTIVE_SUFFIXES, ADJECTIVES, CLOSED_CLASSES, COLOUR_FILLERS, COLOUR_SHADES, COMMAND_PREFIXES, COMPOUND_NOUNS,
    DETERMINERS, ED_NOUNS, FROM_PHRASES, HARD_VERBS, ING_NOUNS, KNOWN_WORDS, MODALS, ORDINALS, PLACE_NOUNS, PLAIN_VERBS,
    POSITION_PHRASES, POSITION_WORDS, PREPOSITIONS, REFERENCE_PHRASES, SIDE_WORDS, SUBJECTS, TRAILING_WORDS, Y_NOUNS,
)
from perception.language.tokens import Tok
from perception.language.wordnet_tables import WordNet
from perception.language.words import Words

__all__ = ["split_words", "strip_command", "tag"]


# === tokenising and tagging (used by perception.language.parser) ========================================

_MAX_WORDS = 200
_CLEAN = re.compile(r"[^a-z0-9' ]+")   # hyphens too: speech has none ("t-shirt" == "t shirt")
_MOST = re.compile(r"\b(left|right|top|bottom) most\b")
_AND_OR = re.compile(r"\band\s+or\b")
_SPACED_S = re.compile(r"\s*'\s+s\b")
_IS_AFTER = frozenset("it that there here where what who which this he she".split())
_RUN_ON_IS = frozenset("thats theres heres whats wheres whos".split())   # "that's" written without the apostrophe


# --- words -------------------------------------------------------------------------------------
def split_words(text: str, known: Words) -> list[str]:
    """The words of ``text``: folded, punctuation gone, contractions and run-together words split."""
    wn = known.wordnet
    t = fold_text(text).replace("\u2019", "'").replace("n't", " not")  # "ｃｕｐ", "cüp" -> "cup"
    t = _SPACED_S.sub("'s", t)            # "a person ' s hand" (tokenised text) -> "person's"
    t = _CLEAN.sub(" ", t.replace(",", " ").replace(".", " "))
    t = _MOST.sub(r"\1most", t)           # "left-most", "left most" -> "leftmost"
    t = _AND_OR.sub("or", t)              # "dark brown and / or black"
    out: list[str] = []
    for w in t.split():
        w = w.strip("-")
        if w.startswith("'"):
            if w == "'s" and out:
                out.append("is" if out[-1] in _IS_AFTER else "'s")
            continue
        w = w.rstrip("'")
        if w.endswith("'s") and len(w) > 2:
            base = w[:-2]
            out.extend((base, "is" if base in _IS_AFTER else "'s"))
            continue
        if w in ("'d", "'re", "'m", "'ll", "'ve"):
            continue
        if w in _RUN_ON_IS:         # "the lamp thats on the desk"
            out.extend((w[:-1], "is"))
            continue
        w = w.replace("'", "")
        out.extend(spelling.missed_space(w, wn))      # "the mug inthe sink", "a boyholding a balloon"
        if len(out) >= _MAX_WORDS:
            break
    return spelling.phrasal_participles(spelling.hyphenated_adjectives(out, wn), wn)


def _match(words: list[str], i: int, table: dict, longest: int = 6):
    for n in range(min(longest, len(words) - i), 0, -1):
        key = tuple(words[i:i + n])
        if key in table:
            return n, table[key]
    return 0, None


def _drop_speaker_clause(words: list[str]) -> list[str]:
    """ "we need the red cup", "then i can drawer" (a recogniser's words): a leading pronoun and
    its verbs are not the object; keep from the first determiner within four words, else drop
    the pronoun and any modal or verb words after it."""
    if not words or words[0] not in SUBJECTS:
        return words
    for k in range(1, min(5, len(words))):
        if words[k] in DETERMINERS:
            return words[k:]
    k = 1
    while k < len(words) and words[k] in MODALS:
        k += 1
    return words[k:] if k < len(words) else words


def strip_command(words: list[str]) -> list[str]:
    changed = True
    while changed and words:
        changed = False
        shorter = _drop_speaker_clause(words)
        if shorter is not words:
            words, changed = shorter, True
            continue
        for p in COMMAND_PREFIXES:
            if tuple(words[:len(p)]) == p:
                words, changed = words[len(p):], True
                break
        for p in TRAILING_WORDS:
            if len(words) > len(p) and tuple(words[-len(p):]) == p:
                words, changed = words[:-len(p)], True
                break
    return words


# --- tagging -----------------------------------------------------------------------------------
def _first_pass(words: list[str], wn: WordNet | None) -> list[Tok]:
    toks: list[Tok] = []
    i = 0
    while i < len(words):
        w = words[i]
        if w == "in" and words[i + 1:i + 2] in (["color"], ["colour"]):
            i += 2
            continue
        if w in COLOUR_SHADES and i + 1 < len(words) and words[i + 1] in COLOURS:
            toks.append(Tok("ADJ", f"{w} {words[i + 1]}"))
            i += 2
            continue                        # "light blue", "off white" ("off" is no preposition here)
        focus = next((n for n in (3, 2) if words[i:i + n] in (["out", "of", "focus"], ["in", "focus"])), 0)
        if focus:                           # "the out of focus tree": how it looks, not where it is
            toks.append(Tok("ADJ", " ".join(words[i:i + focus])))
            i += focus
            continue
        for table, kind in ((REFERENCE_PHRASES, "REF"), (FROM_PHRASES, "DIR")):
            n, val = _match(words, i, table)
            if n:
                break
        if not n:
            n_pos, k_pos = _match(words, i, POSITION_PHRASES)
            n_prep, p_prep = _match(words, i, PREPOSITIONS)
            after = _tag_word(words[i + n_pos], wn).kind if i + n_pos < len(words) and not (
                _match(words, i + n_pos, PREPOSITIONS)[0] or _match(words, i + n_pos, POSITION_PHRASES)[0]) else ""
            if n_pos and n_pos >= n_prep and not (n_pos == 1 and w in SIDE_WORDS) \
                    and not (after in ("NOUN", "ADJ", "ONE") and n_prep):
                n, kind, val = n_pos, "POS", k_pos
            elif n_prep:
                n, kind, val = n_prep, "PREP", p_prep
        if n and kind == "PREP" and n == 1:
            m = 2 if words[i + 1:i + 2] == ["the"] else 1
            if words[i + m:i + m + 1] and words[i + m] in PLACE_NOUNS and words[i + m + 1:i + m + 2] == ["of"]:
                n = m + 2                   # "at the base of", "on the edge of"
                val = " ".join(words[i:i + n])
        if n and kind == "POS" and not n_prep and after in ("NOUN", "ADJ") and \
                (not toks or toks[-1].kind in ("DET", "ADJ", "ORD")):
            kind = "POSW"                   # "the far left chair", "a right side window"
        if n:
            toks.append(Tok(kind, " ".join(words[i:i + n]), val))
            i += n
            continue
        if i + 1 < len(words) and (w, words[i + 1]) in COMPOUND_NOUNS:
            toks.append(Tok("NOUN", f"{w} {words[i + 1]}"))
            i += 2
            continue
        if w in COLOUR_FILLERS and toks and (toks[-1].text in COLOUR_SHADES or (
                toks[-1].kind == "ADJ" and canonical_colour(toks[-1].text.split()[-1]))):
            toks[-1] = Tok("ADJ", toks[-1].text)
            i += 1
            continue
        toks.append(_tag_word(w, wn))
        i += 1
    return toks


def _tag_word(w: str, wn: WordNet | None) -> Tok:
    if w == "'s":
        return Tok("POSS", w)
    if w in ("that", "which"):
        return Tok("THAT", w)
    if w in ("one", "ones"):
        return Tok("ONE", "one")
    if w in SIDE_WORDS:
        return Tok("SIDE", w, POSITION_WORDS[w])
    if w in POSITION_WORDS:
        return Tok("POSW", w, POSITION_WORDS[w])
    if w in ORDINALS:
        return Tok("ORD", w, rank=ORDINALS[w])
    for kind, words in CLOSED_CLASSES:
        if w in words:
            return Tok(kind, w)
    if w.isdigit():
        return Tok("NUM", w)
    if w in HARD_VERBS:
        return Tok("ED" if not w.endswith("s") or w.endswith("ss") else "VERBS", w)
    if w in PLAIN_VERBS:
        return Tok("VERBC", w)
    if w in ADJECTIVES:
        return Tok("ADJ", w)
    if len(w) > 4 and w.endswith("ing") and w not in ING_NOUNS:
        return Tok("ING", w)
    if len(w) > 4 and w.endswith("ed") and w not in ED_NOUNS:
        return Tok("ED", w)
    if len(w) > 5 and w.endswith(ADJECTIVE_SUFFIXES):
        return Tok("ADJ", w)
    if len(w) > 4 and w.endswith("ly") and not w.endswith(("ily", "lly", "fly")):
        return Tok("ADV", w)
    if len(w) > 4 and w.endswith("y") and w[-2] not in "aeiouylr" and not w.endswith("ity") \
            and w not in Y_NOUNS:
        return Tok("ADJ", w)
    return _open_class(w, wn)


def _open_class(w: str, wn: WordNet | None) -> Tok:
    """A word no list knows: an adjective when WordNet lists it only as one ("solid" is also a
    noun, "matte" is not), a misspelt colour or object noun when WordNet does not know it at all
    ("lavendar") or only as a proper name ("peron": Juan Peron), else a noun (unknown nouns stay
    nouns: the scene may use them)."""
    if wn is None:
        return Tok("NOUN", w)
    pos = wn.parts_of_speech(w)
    if pos and "n" not in pos and "a" in pos:
        return Tok("ADJ", w)
    if pos == "r":
        return Tok("ADV", w)            # "a beautifully restored truck", "an unusually straight banana"
    if not pos and _comparative(w, wn):
        return Tok("ADJ", w)            # "the taller white vase"
    if not pos and w.startswith("un") and len(w) >= 6 and (
            "a" in wn.parts_of_speech(w[2:]) or spelling.inflection(w[2:], wn)):
        return Tok("ADJ", w)            # "the uneaten slice", "an unpeeled banana": not and a participle
    if not pos and (verb := spelling.inflection(w, wn)) and not wn.is_noun(verb):
        return Tok("VERBS" if w.endswith("s") else "ING" if w.endswith("ing") else "ED", w)   # "follows"
    if not pos and (ordinal := closest_word(w, _LONG_ORDINALS)):
        return Tok("ORD", ordinal, rank=ORDINALS[ordinal])     # "the seond from the right"
    if not pos or (pos == "n" and wn.is_proper_name(w)):    # "peron": only Juan Peron
        colour = closest_colour(w)
        if colour is not None:
            return Tok("ADJ", colour)
        noun = closest_object_noun(w)
        if noun is not None and w not in KNOWN_WORDS:
            return Tok("NOUN", noun)    # "umprella" -> umbrella
        joined = spelling.run_together(w, wn) if not pos else ""
        if joined:
            return Tok("NOUN", joined)  # "firetruck" -> "fire truck"
    return Tok("NOUN", w)


_LONG_ORDINALS = tuple(o for o in ORDINALS if len(o) >= 5 and " " not in o)


def _comparative(w: str, wn) -> bool:
    """ "taller", "bigger", "larger", "happier": -er / -est of a WordNet adjective."""
    for suffix in ("est", "er"):
        if w.endswith(suffix) and len(w) > len(suffix) + 2:
            stem = w[: -len(suffix)]
            for cand in (stem, stem + "e", stem[:-1] if len(stem) > 2 and stem[-1] == stem[-2] else "",
                         stem[:-1] + "y" if stem.endswith("i") else ""):
                if cand and "a" in wn.parts_of_speech(cand):
                    return True
    return False


def tag(words: list[str], known: Words, rules: tuple[Rule, ...] = RULES) -> list[Tok]:
    """Tags with context: each word alone first, then the named context ``rules`` of
    :mod:`perception.language.tag_context` ("that", "one", side words, participles, plain verbs)."""
    wn = known.wordnet
    return in_context(_first_pass(words, wn), wn, rules)
