"""Reply forms: what shape the words of an answer take, from the words alone (no scene).

Yes/no and their everyday forms, ordinals, numbers (with recogniser homophones in a choice
context), "none of them", the phrase kinds of :data:`dialogue.replies.REPLY_KINDS` ("repeat",
"cancel", "quit", ...), an exclusion ("not the green one"), a description to be matched against
the options, and a new command given instead of an answer. What a form means against the open
question and the scene is :mod:`dialogue.understanding`.
"""
from __future__ import annotations

import unicodedata
from dataclasses import dataclass, replace
from typing import Callable, Literal

from perception.language_graph import LanguageGraph
from perception.language.lexicon import is_generic, object_nouns
from perception.language.vocabulary import (COMMAND_VERBS, NO_LEADS, NO_PHRASES, NONE_PHRASES, NUMBER_WORDS, ORDINALS,
                                   QUIT_PHRASES, REQUEST_LEADS, YES_LEADS, YES_PHRASES, fold_text, normalise_utterance)
from perception.language.word_lists import NUMBERS

from dialogue.replies import REPLY_KINDS, ReplyKind

__all__ = ["ReplyForm", "reply_form", "COMMAND_LEADS", "is_quit", "says_nothing"]

Parse = Callable[[str], LanguageGraph]


@dataclass(frozen=True)
class ReplyForm:
    """``kind``: the shape of the words: yes, no, choice, none, exclude, describe, new_command,
    unknown, empty, or the name of a phrase kind of the reply table (repeat, cancel, quit, ...).
    ``index`` is the 0-based option for a choice; ``graph`` the parse of a description or command."""

    kind: str
    text: str
    index: int | None = None
    graph: LanguageGraph | None = None


_NUM = {**{w: i for i, w in enumerate(NUMBER_WORDS[:6])}, **{str(i + 1): i for i in range(6)},
        "won": 0, "to": 1, "too": 1, "tree": 2, "free": 2, "for": 3, "fore": 3}
_HOMOPHONES = {"won", "to", "too", "tree", "free", "for", "fore"}
_ORD = {**{w: i - 1 for w, i in ORDINALS.items()}, "former": 0}
_FILLER = {"the", "number", "option", "choice", "one", "please", "uh", "um", "er", "erm", "it's", "its", "it",
           "is", "i", "mean", "meant", "want", "that", "this", "like", "say", "take", "pick", "go", "with", "a", "okay",
           "ok", "so", "well", "oh", "hmm", "yes", "yeah", "no", "answer", "thanks", "thank", "you", "choose", "one's",
           "me", "up", "us", "now"}
# words that say how many or which by counting or place: a reply holding one says something
_COUNTING = frozenset({"number", "last", "latter", "middle", "both", "all", "each", "every", "either", "any", "some",
                       "several", "many", "few", *NUMBERS})
# what starts a command rather than an answer ("grab the laptop"; "take the second one" still answers)
COMMAND_LEADS = (*COMMAND_VERBS, *REQUEST_LEADS, *(f"please {v}" for v in COMMAND_VERBS))


def is_quit(text: str) -> bool:
    """The whole reply is a quit phrase ("quit", "Quit!", "ｑｕｉｔ", "that's all."), not a quit
    word inside other text ("😀quit😀", "quit the cup", "please don't quit", "quitтест"): after
    folding, punctuation is a word break and every other character must belong to the phrase's words."""
    return _whole_words(text) in QUIT_PHRASES


def _whole_words(text: str) -> str:
    """The reply's words as a phrase kind said in plain words is matched: folded, punctuation a
    word break, nothing else removed ("Quit!" -> "quit", "😀quit😀" stays as it is)."""
    folded = "".join(" " if c == "-" or unicodedata.category(c).startswith("P") and c != "'" else c
                     for c in fold_text(text))
    return " ".join(folded.split())


def _phrase_kind(text: str, words: list[str], kinds: tuple[ReplyKind, ...]) -> ReplyKind | None:
    """The first phrase kind of the table the reply is said as, if any."""
    for kind in kinds:
        said = kind.said
        if said is not None and (_whole_words(text) in said.phrases if said.plain else said.matches(words)):
            return kind
    return None


def _picks_more_than_once(words: list[str]) -> bool:
    """Two or more different ordinal picks in one answer ("the first one the third one", "first,
    no, third"): it does not say one option, so it is asked again rather than guessed. The same
    pick said again ("the second one, the second one") is that one pick."""
    return len({w for w in words if w in _ORD or w in ("last", "latter", "middle")}) >= 2


def _said_again(core: list[str]) -> list[str]:
    """An answer's one word said twice or three times ("three three", "second, second": a person
    repeating it, or a recogniser doubling a short word) is that word once."""
    return core[:1] if 1 < len(core) <= 3 and all(w == core[0] for w in core) else core


def _strip_fillers(words: list[str]) -> list[str]:
    return [w for w in words if w not in _FILLER]


def reply_form(text: str, question: Literal["choice", "validation"], n_options: int, parse: Parse,
               option_nouns: frozenset[str] = frozenset(), spoken: bool = False, *, normalised: str | None = None,
               kinds: tuple[ReplyKind, ...] = REPLY_KINDS) -> ReplyForm:
    """The form of an answer. ``parse`` is the language parser (``perception.language.parser.parse``).

    ``option_nouns``: the names of the objects offered ("the first cup" is then the first option);
    ``spoken``: the text came from a recogniser, so "to" may be "two" and "for" "four";
    ``normalised``: ``normalise_utterance(text)`` when the caller has it; ``kinds``: the reply
    table whose phrase kinds are recognised first."""
    t = normalise_utterance(text) if normalised is None else normalised
    if not t:
        return ReplyForm("empty", text)
    words = t.split()
    phrase = _phrase_kind(text, words, kinds)
    if phrase is not None:
        return ReplyForm(phrase.name, text)
    if t in NONE_PHRASES or (question == "choice" and _strip_fillers(words) in (["none"], ["neither"])):
        return ReplyForm("no" if question == "validation" else "none", text)
    if t in YES_PHRASES:
        return ReplyForm("yes", text)
    if t in NO_PHRASES:
        return ReplyForm("none" if question == "choice" else "no", text)
    again = lambda rest: reply_form(rest, question, n_options, parse, option_nouns, spoken, kinds=kinds)  # noqa: E731
    verb = next((v for v in sorted(COMMAND_LEADS, key=len, reverse=True) if t.startswith(v + " ")), None)
    if verb is not None or t in COMMAND_LEADS:
        # "take the second one", "I want the red one" answer the question; "grab the laptop" is a new command
        inner = again(t[len(verb):].strip()) if verb else ReplyForm("unknown", text)
        if inner.kind in ("choice", "yes", "no", "none", "exclude") or (
                inner.kind == "describe" and inner.graph is not None and is_generic(inner.graph.target_node().name)):
            return replace(inner, text=text)
        return ReplyForm("new_command", text, graph=parse(text))
    if words[0] in ("not", "isn't", "not the") and len(words) > 1:
        inner = again(" ".join(words[1:]))  # "not the green one": every option but that
        if inner.kind in ("choice", "describe"):
            return ReplyForm("no" if question == "validation" else "exclude", text, index=inner.index, graph=inner.graph)
        return ReplyForm("no" if question == "validation" else "none", text)
    if "or" in words and sum(1 for w in words if w in _ORD or w in _NUM) >= 2:
        return ReplyForm("unknown", text)  # "the first or the second": not a choice yet
    if _picks_more_than_once(words):
        return ReplyForm("unknown", text)  # "the first one the third one": which? ask again
    index = _choice_index(words, question, n_options, option_nouns, spoken)
    if index is not None:
        return ReplyForm("choice", text, index=index)
    # "yes the red one", "no, the one on the sofa": a lead word and then a description
    lead = words[0]
    rest = " ".join(words[1:])
    if lead in (*YES_LEADS, *NO_LEADS) and rest:
        inner = again(rest)
        if inner.kind in ("choice", "describe"):
            if lead in YES_LEADS or question == "choice":
                return inner
            return ReplyForm("no", text, graph=inner.graph, index=inner.index)
        if inner.kind in ("yes", "no", "none"):
            inner_kind = inner.kind if inner.kind != "none" else ("no" if question == "validation" else "none")
            lead_kind = "yes" if lead in YES_LEADS else ("no" if question == "validation" else "none")
            if inner_kind != lead_kind:  # "yes, not that": contradicts itself, ask again
                return ReplyForm("unknown", text)
            return ReplyForm(inner_kind, text)
        return ReplyForm("yes" if lead in YES_LEADS else "no", text)
    graph = parse(text)
    if graph.is_empty:
        return ReplyForm("unknown", text)
    node = graph.target_node()
    if is_generic(node.name) and not (node.attributes or graph.edges or graph.positionals):
        return ReplyForm("unknown", text)
    return ReplyForm("describe", text, graph=graph)


def _choice_index(words: list[str], question: str, n: int, option_nouns: frozenset[str] = frozenset(),
                  spoken: bool = False) -> int | None:
    core = _said_again([w for w in _strip_fillers(words) if w not in option_nouns and w not in ("thing", "object", "item")])
    if "last" in words and len(core) <= 2 and (core == ["last"] or core == []):
        return n - 1 if n else None
    if "middle" in words and core == ["middle"] and n % 2 == 1:
        return n // 2
    if core == ["latter"] and n == 2:
        return 1
    if len(core) == 1 and core[0] in _ORD:
        i = _ORD[core[0]]
        return i if i < n else None
    # bare numbers: "two", "number two", "2"; recogniser homophones ("to", "for") only when spoken,
    # in a choice, and not when the word names something offered
    if len(core) == 0 and words and words[-1] == "one" and len(words) <= 2 and words[0] in ("number", "one"):
        return 0
    if len(core) == 1 and core[0] in _NUM and len(words) <= 3:
        if core[0] in _HOMOPHONES and (question != "choice" or not spoken):
            return None
        i = _NUM[core[0]]
        return i if i < n else None
    return None


def says_nothing(form: ReplyForm) -> bool:
    """A reply that is no answer at all: read as no form of an answer (not a choice, yes, no, none,
    exclusion, phrase kind or new command), with no number, ordinal, count or place in it (an
    out-of-range "four" or "fourth" says the person chose something not offered, "both" that they
    mean more than one), no yes or no word, and nothing a description tells things apart by (an
    attribute, a relation, a noun the lexicon knows as an object): a lone filler or a word the
    recogniser misheard ("today", "thank you", "mm", "please").

    A recogniser's open transcription of a spoken answer that says nothing is no evidence about
    which option was said (dialogue.hearing)."""
    if form.kind not in ("unknown", "describe"):
        return False
    words = normalise_utterance(form.text).split()
    if any(w in _NUM or w in _ORD or w in _COUNTING or w in YES_LEADS or w in NO_LEADS or w == "not" for w in words):
        return False
    graph = form.graph
    if graph is None or graph.is_empty:
        return True
    if graph.edges or graph.positionals:
        return False
    nouns = object_nouns()
    return not any(n.attributes or n.modifiers or any(w in nouns for w in n.name.split()) for n in graph.nodes)
