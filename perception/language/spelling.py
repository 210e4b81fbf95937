"""Spelling that hides words from the parser: two words typed without their space ("inthe"), two
words WordNet hyphenates as one adjective ("upside - down"), and forms of verbs that must not be
read as misspelt nouns ("follows" is no "fellow"), and a noun run together with an object noun
("firetruck"). Pure functions over words and WordNet's tables (``wn``; None: no WordNet, words
stay as they are); the tagger (:mod:`perception.language.tagger`) calls them."""
from __future__ import annotations

from perception.language.lexicon import canonical_colour, closest_colour, closest_object_noun, object_nouns
from perception.language.word_lists import ADJECTIVES, DETERMINERS, KNOWN_WORDS, POSITION_WORDS, SIDE_WORDS
from perception.language.wordnet_tables import WordNet

__all__ = ["hyphenated_adjectives", "phrasal_participles", "missed_space", "inflection", "run_together"]

# words that keep their own reading next to another ("far right", "one person", "a tie on")
_NOT_HYPHENATED = frozenset((KNOWN_WORDS - ADJECTIVES) | set(POSITION_WORDS) | SIDE_WORDS
                            | {"one", "ones", "far"})


def hyphenated_adjectives(words: list[str], wn: WordNet | None) -> list[str]:
    """Two words WordNet knows hyphenated as an adjective only ("an upside - down wine glass",
    "a hand made rug"): one word, an adjective; colours keep their own reading ("light blue")."""
    if wn is None or len(words) < 2:
        return words
    out: list[str] = []
    i = 0
    while i < len(words):
        if i + 1 < len(words) and words[i].isalpha() and words[i + 1].isalpha() \
                and not canonical_colour(words[i]) and not canonical_colour(words[i + 1]):
            for joined in (f"{words[i]}-{words[i + 1]}", f"{words[i]}{words[i + 1]}"):
                if wn.parts_of_speech(joined) == "a" and words[i] not in _NOT_HYPHENATED \
                        and (words[i + 1] not in _NOT_HYPHENATED or words[i + 1] in ("up", "down")):
                    out.append(joined)
                    i += 2
                    break
            else:
                out.append(words[i])
                i += 1
            continue
        out.append(words[i])
        i += 1
    return out


_PARTICLES = frozenset("out off up down in over".split())


def phrasal_participles(words: list[str], wn: WordNet | None) -> list[str]:
    """A participle with its particle before the noun it describes ("the blurred out man", "a
    zoomed in picture", "the folded up napkin"): the particle goes, so that the participle
    describes the noun instead of starting a relation ("blurred" out of the man). Only where the
    participle opens the phrase (first, or after a determiner or an adjective) and a word that is
    no function word follows; "the man dressed up in red" keeps its particle."""
    if wn is None or len(words) < 3:
        return words
    out: list[str] = []
    for i, w in enumerate(words):
        if w in _PARTICLES and 1 <= i < len(words) - 1 and _opens_phrase(words, i - 1) \
                and words[i - 1].endswith(("ed", "en")) and "v" in wn.parts_of_speech(inflection(words[i - 1], wn)) \
                and words[i + 1].isalpha() and words[i + 1] not in KNOWN_WORDS - ADJECTIVES:
            continue
        out.append(w)
    return out


def _opens_phrase(words: list[str], i: int) -> bool:
    return i == 0 or words[i - 1] in DETERMINERS or words[i - 1] in ADJECTIVES or bool(canonical_colour(words[i - 1]))


# words typed before another without a space ("inthe", "ablue") and after one ("fromit")
_FUNCTION_WORDS = frozenset("a an the this that these those in on of at to from by for with into onto "
                            "it its his her their and or".split())
_FUNCTION_AFTER = frozenset("the it its his her their".split())


def missed_space(w: str, wn: WordNet | None) -> tuple[str, ...]:
    """Two words typed without the space between them, when the word is unknown (no list, no
    WordNet, no misspelling of a known noun or colour) and exactly one cut gives a function word
    and a known word: "inthe" -> in the, "ablue" -> a blue, "personholding" -> person holding."""
    if len(w) < 4 or not w.isalpha() or w in KNOWN_WORDS or w in _FUNCTION_WORDS or w.endswith(("self", "selves")):
        return (w,)
    if wn is None or wn.parts_of_speech(w) or inflection(w, wn) or closest_colour(w) \
            or closest_object_noun(w) or run_together(w, wn):
        return (w,)

    def known(part: str) -> bool:
        return part in _FUNCTION_WORDS or part in KNOWN_WORDS or (
            len(part) >= 3 and (bool(wn.parts_of_speech(part)) or bool(inflection(part, wn))))
    cuts = [(w[:i], w[i:]) for i in range(1, len(w))
            if known(w[:i]) and known(w[i:]) and (w[:i] in _FUNCTION_WORDS or w[i:] in _FUNCTION_AFTER
                                                  or w[i:].endswith("ing"))]
    return cuts[0] if len(cuts) == 1 else (w,)


def inflection(w: str, wn: WordNet) -> str:
    """The WordNet verb or adjective a form of it stands for ("follows" -> follow, "hopping" ->
    hop, "circled" -> circle), "" when there is none: such a form is no misspelt noun."""
    for suffix in ("ing", "ed", "es", "s", "en", "d"):
        if w.endswith(suffix) and len(w) > len(suffix) + 2:
            stem = w[: -len(suffix)]
            for cand in (stem, stem + "e", stem[:-1] if stem[-1] == stem[-2] else ""):
                if cand and ("v" in wn.parts_of_speech(cand) or "a" in wn.parts_of_speech(cand)):
                    return cand
    return ""


def run_together(w: str, wn: WordNet) -> str:
    """ "firetruck", "schoolbus": a WordNet noun run together with an object noun the lexicon or
    detector knows -> "fire truck"; "" when the word does not split that way."""
    if len(w) < 7:
        return ""
    nouns = object_nouns()
    for cut in range(3, len(w) - 2):
        head, tail = w[:cut], w[cut:]
        if tail in nouns and len(tail) >= 3 and wn.is_noun(head):
            return f"{head} {tail}"
    return ""
