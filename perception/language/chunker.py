"""Noun-phrase chunking for the rule-based language scene graph parser (:mod:`perception.language.parser`).

Tagged tokens (:mod:`perception.language.tagger`) -> the links and noun phrases (:class:`NounPhrase`) that
:func:`perception.language.parser.parse` builds the graph from; :func:`ordinal_from_a_side` and
:func:`headed_description` first reorder two word orders. The head noun of each phrase is its
name (the longest name the lexicon or WordNet knows); the readings are documented in
:mod:`perception.language.parser`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from perception.language.lexicon import canonical_colour, is_known_name, normalise_name, singular
from perception.language.tag_context import is_plural
from perception.language.tokens import Tok
from perception.language.word_lists import ADJECTIVES, COMPOUND_NOUNS, MATERIALS, NOUNY_ADJECTIVES, PORTION_NOUNS, QUANTITY_NOUNS
from perception.language.wordnet_tables import WordNet

# read by perception.language.parser
__all__ = ["NounPhrase", "chunk", "ordinal_from_a_side", "headed_description"]


@dataclass
class NounPhrase:
    """A chunked noun phrase."""

    words: list[str] = field(default_factory=list)
    attrs: list[str] = field(default_factory=list)
    mods: list[str] = field(default_factory=list)       # words before the head that are not attributes
    kinds: list[str] = field(default_factory=list)      # positionals inside the phrase
    ordinal: int = 0
    has_det: bool = False
    pronoun: str = ""
    quant: bool = False
    listed: bool = False
    counted: bool = False           # a number above one came before the words ("two story")

    @property
    def headless(self) -> bool:
        return not self.words and not self.pronoun

    def name(self) -> str:
        return normalise_name(" ".join(self.words)) if self.words else "one"


# --- chunking ------------------------------------------------------------------------------------
def chunk(toks: list[Tok], wn: WordNet | None) -> tuple[list[list[Tok]], list[NounPhrase]]:
    """Splits into links[0], nps[0], links[1], nps[1], ..., links[n] (links[i] precedes nps[i])."""
    links: list[list[Tok]] = [[]]
    nps: list[NounPhrase] = []
    i = 0
    while i < len(toks):
        t = toks[i]
        if t.kind in ("DET", "NUM", "ORD", "ADJ", "POSW", "NOUN", "PRON", "ME"):
            np, i = _noun_phrase(toks, i, wn)
            if np is not None:
                nps.append(np)
                links.append([])
                continue
            t = toks[i]
        links[-1].append(t)
        i += 1
    return links, nps


def _noun_phrase(toks: list[Tok], i: int, wn: WordNet | None) -> tuple[NounPhrase | None, int]:
    np = NounPhrase()
    start = i
    if toks[i].kind in ("PRON", "ME"):
        np.pronoun = toks[i].text
        return np, i + 1
    while i < len(toks):
        t = toks[i]
        k = t.kind
        if k == "DET" and not np.words and not np.attrs:
            np.has_det = True
        elif k == "DET" and not np.words and (t.text in ("other", "another") or all(a in PORTION_NOUNS for a in np.attrs)):
            pass                # "the only other muffin", "half a sandwich"
        elif k == "ADV" and not np.words and _modifies_noun(toks, i, wn):
            np.attrs.append(toks[i + 1].text)     # "a slightly eaten pizza", "a nicely dressed man"
            i += 1
        elif k == "NUM" and not np.words:
            np.counted = t.text not in ("one", "1")
        elif k == "ORD" and not np.words:
            np.ordinal = t.rank
        elif k == "POSW" and not np.words:
            np.kinds.append(t.extra)
        elif k == "ADJ" and not np.words:
            np.attrs.append(t.text)
        elif k in ("ADJ", "NUM") and np.words and _noun_follows(toks, i) and (
                all(_adjectival(w, wn) for w in np.words) or (k == "ADJ" and t.text.endswith(("ed", "ing")))
                or (np.counted and len(np.words) == 1 and not is_plural(np.words[0]))
                or (k == "ADJ" and canonical_colour(t.text) and len(np.words) == 1 and _no_thing(np.words[0], wn))):
            # "a dapple grey horse": a noun that names no thing, before a colour, shades the colour
            # ("a girl gray dress" keeps the girl)
            # "heart shaped purse", "gray haired man": a noun and a participle make one adjective
            # "the solid white mouse", "silver 4 slice toaster": the nouns so far were modifiers
            # "the two story gray bus": a singular noun after a number above one
            for w in np.words:
                (np.attrs if canonical_colour(w) or w in ADJECTIVES else np.mods).append(w)
            np.words = []
            if k == "ADJ":
                np.attrs.append(t.text)
        elif k == "ADV" and not np.words and i + 1 < len(toks) and toks[i + 1].kind in ("ADJ", "POSW"):
            pass
        elif k == "CONJ" and np.attrs and not np.words and i + 1 < len(toks) and toks[i + 1].kind == "ADJ" \
                and (i + 2 >= len(toks) or toks[i + 2].kind in ("ADJ", "NOUN", "CONJ", "NUM")):
            np.listed = True        # an attribute list ("red and white")
        elif k == "NOUN" and t.text == "one" and np.words:
            break               # "a frosted cupcake, one out of four": "one" starts a phrase of its own
        elif k == "NOUN":
            np.words.append(t.text)
        elif k == "ADJ" and np.words and i + 1 < len(toks) and toks[i + 1].kind == "NOUN" \
                and _known_name([t.text, *toks[i + 1].text.split()], wn):
            np.words.append(t.text)     # "a baby polar bear": the adjective begins a known name
        else:
            break
        i += 1
    if i == start:
        return None, i
    # materials modifying a noun are attributes; the last word is the head
    while len(np.words) > 1 and np.words[0] in MATERIALS:
        np.attrs.append(np.words.pop(0))
    if not np.words and np.attrs and np.attrs[-1] in NOUNY_ADJECTIVES and not np.kinds and not np.listed:
        np.words.append(np.attrs.pop())
    if len(np.words) > 1:
        mods, np.words = _split_head(" ".join(np.words).split(), wn)
        np.mods.extend(mods)
    if np.words and np.attrs and np.attrs[-1] not in ADJECTIVES and np.attrs[-1] not in MATERIALS \
            and not canonical_colour(np.attrs[-1]) and not np.mods and _known_name([np.attrs[-1], *np.words[0].split()], wn):
        np.words = [f"{np.attrs.pop()} {np.words[0]}"]     # "polar bear", "baby carrot": one name
    np.quant = bool(np.words) and normalise_name(np.words[-1]) in QUANTITY_NOUNS
    return np, i


def _modifies_noun(toks: list[Tok], i: int, wn: WordNet | None) -> bool:
    """An adverb, then a participle or adjective-like word, then a noun ("slightly eaten pizza",
    "nicely dressed man", "slightly overweight man"): the middle word is an attribute."""
    if i + 2 >= len(toks) or toks[i + 2].kind != "NOUN" or toks[i + 1].kind not in ("NOUN", "VERB", "ADJ"):
        return False
    w = toks[i + 1].text
    return toks[i + 1].kind != "NOUN" or w.endswith(("ed", "en")) or _adjectival(w, wn)


def _noun_follows(toks: list[Tok], i: int) -> bool:
    """A noun ends the run of adjectives and numbers that starts at ``i``."""
    while i < len(toks) and toks[i].kind in ("ADJ", "NUM", "ADV"):
        i += 1
    return i < len(toks) and toks[i].kind == "NOUN"


def _adjectival(word: str, wn: WordNet | None) -> bool:
    """A noun-tagged word that can modify: WordNet lists it as an adjective too ("solid", "silver")."""
    return wn is not None and "a" in wn.parts_of_speech(word)


def _no_thing(word: str, wn: WordNet | None) -> bool:
    """A word WordNet knows as a noun, in no usual sense a thing ("dapple", "navy")."""
    return wn is not None and wn.is_noun(word) and not wn.senses(word, dominant=True)


def _known_name(words: list[str], wn: WordNet | None) -> bool:
    if tuple(words) in COMPOUND_NOUNS:
        return True
    name = normalise_name(" ".join(words))
    if is_known_name(name):
        return True
    return wn is not None and wn.noun_lemma(name) is not None


def _split_head(words: list[str], wn: WordNet | None) -> tuple[list[str], list[str]]:
    """(modifiers, head): the head is the longest known name of up to three words ending the
    phrase ("alarm clock", "tv remote control" -> "remote control"), a known name split in two
    ("lap top" -> laptop, as a recogniser may write it), else the last word."""
    if len(words) > 1 and singular(words[-1]) in PORTION_NOUNS:
        words = words[:-1]      # "the sandwich piece", "orange slices": the thing itself
    if len(words) >= 2 and _known_name(["".join(words[-2:])], wn):
        return [w for w in words[:-2] if not w.isdigit()], ["".join(words[-2:])]   # "lap top" -> laptop
    for n in (3, 2):
        if len(words) >= n and _known_name(words[-n:], wn):
            return [w for w in words[:-n] if not w.isdigit()], [" ".join(words[-n:])]
    return [w for w in words[:-1] if not w.isdigit()], [words[-1]]


def ordinal_from_a_side(toks: list[Tok]) -> list[Tok]:
    """ "the second from the right zebra", "the second to the left sheep": the side after the noun,
    as in "the second zebra from the right"."""
    out = list(toks)
    for i in range(len(out) - 2):
        if out[i].kind != "ORD":
            continue
        j = i + 1
        if out[j].kind == "DIR":
            side, end = out[j], j + 1
        elif out[j].kind == "PREP" and out[j].text in ("to", "from") and j + 1 < len(out):
            k = j + 2 if out[j + 1].kind == "DET" else j + 1
            if k >= len(out) or out[k].kind != "POSW" or out[k].text not in ("left", "right"):
                continue
            side, end = Tok("DIR", " ".join(t.text for t in out[j:k + 1]), out[k].extra), k + 1
        else:
            continue
        n = end
        while n < len(out) and out[n].kind == "NOUN":
            n += 1
        if n > end:
            return out[:j] + out[end:n] + [side] + out[n:]
    return out


def headed_description(toks: list[Tok]) -> list[Tok]:
    """ "white with grey stripes pillow": attributes, "with", a plural feature noun, then the head
    noun. Read as "white pillow with grey stripes" (plural nouns do not modify a following noun)."""
    i = 0
    while i < len(toks) and toks[i].kind in ("DET", "ADJ", "CONJ", "ADV"):
        i += 1
    if i == 0 or not any(t.kind == "ADJ" for t in toks[:i]) or i >= len(toks) \
            or toks[i].kind != "PREP" or toks[i].extra != "with":
        return toks
    j = i + 1
    while j < len(toks) and toks[j].kind in ("DET", "ADJ", "NUM", "CONJ"):
        j += 1
    k = j
    while k < len(toks) and toks[k].kind == "NOUN":
        k += 1
    nouns = toks[j:k]
    if len(nouns) < 2:
        return toks
    split = next((n for n in range(len(nouns) - 1) if singular(nouns[n].text) != nouns[n].text), None)
    if split is None:
        return toks
    head = nouns[split + 1:]
    return toks[:i] + head + toks[i:j] + nouns[:split + 1] + toks[k:]
