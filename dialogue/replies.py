"""Reply understanding: what an answer to an open question means.

Handles yes/no and their everyday forms, ordinals, numbers (with recogniser homophones in a
choice context), "none of them", "repeat", "cancel", "quit", descriptions matched against the
options later by the engine, and a new command given instead of an answer.
"""
from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, replace
from typing import Literal

from perception.language import LanguageGraph
from perception.lexicon import is_generic

__all__ = ["Reply", "ReplyKind", "understand_reply", "normalise_utterance", "fold_text", "COMMAND_VERBS", "choice_words",
           "QUIT_WORDS"]

ReplyKind = Literal["yes", "no", "choice", "none", "exclude", "repeat", "cancel", "quit", "describe", "new_command",
                    "unknown", "empty"]


@dataclass(frozen=True)
class Reply:
    """``index`` is the 0-based option for a choice; ``graph`` the parse of a description or command."""

    kind: ReplyKind
    text: str
    index: int | None = None
    graph: LanguageGraph | None = None


_NUM = {"one": 0, "won": 0, "1": 0, "two": 1, "to": 1, "too": 1, "2": 1, "three": 2, "tree": 2, "free": 2, "3": 2,
        "four": 3, "for": 3, "fore": 3, "4": 3, "five": 4, "5": 4, "six": 5, "6": 5}
_HOMOPHONES = {"won", "to", "too", "tree", "free", "for", "fore"}
_ORD = {"first": 0, "1st": 0, "second": 1, "2nd": 1, "third": 2, "3rd": 2, "fourth": 3, "4th": 3,
        "fifth": 4, "5th": 4, "sixth": 5, "former": 0}
_FILLER = {"the", "number", "option", "choice", "one", "please", "uh", "um", "er", "erm", "it's", "its", "it",
           "is", "i", "mean", "meant", "want", "that", "this", "like", "say", "take", "pick", "go", "with", "a", "okay",
           "ok", "so", "well", "oh", "hmm", "yes", "yeah", "no", "answer", "thanks", "thank", "you", "choose", "one's",
           "me", "up", "us", "now"}
_YES = {"yes", "yeah", "yep", "yup", "yea", "ya", "sure", "correct", "right", "exactly", "affirmative", "ok", "okay",
        "indeed", "true", "definitely", "absolutely", "certainly", "aye", "uh-huh", "yes please", "that's it",
        "that is it", "that's the one", "that's right", "that is right", "it is", "that one", "this one", "of course",
        "you got it", "bingo", "precisely", "sure thing", "uh huh", "mm hmm", "yes it is", "that's correct",
        "thats it", "thats right", "yes that one", "yes that's it", "yes that's right", "yes correct", "yeah that one"}
_NO = {"no", "nope", "nah", "wrong", "incorrect", "negative", "not that one", "not this one", "not that", "not really",
       "no way", "no it isn't", "no it's not", "that's wrong", "that's not it", "not it", "wrong one", "no thanks",
       "not quite", "no no", "that is wrong", "it isn't", "it's not", "nay", "nope not that one", "no not that one",
       "thats wrong", "that's not the one", "thats not it", "the other one"}
_NONE = {"none", "none of them", "neither", "neither of them", "none of those", "nothing", "not any of them",
         "none of these", "not those", "neither one", "no none of them", "no neither", "no one of them", "another one",
         "a different one", "something else", "none of the above", "no none", "no not those", "not any of those",
         "no none of those", "no not any of them", "not these", "none of these ones", "no neither"}
_REPEAT = {"repeat", "say that again", "again", "pardon", "what", "come again", "sorry", "huh", "repeat that",
           "can you repeat", "can you repeat that", "say again", "what did you say", "pardon me", "excuse me",
           "could you repeat that", "please repeat", "repeat please", "one more time", "i didn't hear you",
           "i didn't catch that", "sorry what", "what was that"}
_CANCEL = {"cancel", "stop", "never mind", "nevermind", "forget it", "abort", "cancel that", "stop it", "forget about it",
           "no stop", "leave it", "don't bother", "cancel please", "scratch that"}
_QUIT = {"quit", "exit", "goodbye", "bye", "good bye", "shut down", "that's all", "that is all", "we're done", "done"}
QUIT_WORDS = _QUIT
COMMAND_VERBS = ("grab", "get", "bring", "pick", "give", "hand", "find", "show", "where", "fetch", "take", "pass",
                 "point", "can you", "could you", "would you", "i want", "i need", "please grab", "please get",
                 "please bring", "please pick", "please give", "please hand", "look for", "locate", "select", "move")

_NORM = re.compile(r"[^a-z0-9' \-]")
_DIGITS = {"1": "one", "2": "two", "3": "three", "4": "four", "5": "five", "6": "six"}


def fold_text(text: str) -> str:
    """Unicode to plain lower-case letters: full-width forms folded, accents dropped ("cüp" -> "cup")."""
    t = unicodedata.normalize("NFKD", unicodedata.normalize("NFKC", str(text)))
    return "".join(c for c in t if not unicodedata.combining(c)).lower()


def normalise_utterance(text: str) -> str:
    """Lower case, no punctuation, digits as words ("2." -> "two"), single spaces."""
    t = _NORM.sub(" ", fold_text(text).replace("-", " "))
    words = [_DIGITS.get(w, w) for w in t.split()]
    return " ".join(words)


def choice_words(n_options: int) -> tuple[str, ...]:
    """Short complete answers to a choice question of ``n_options`` (for speech biasing)."""
    ords = ["first", "second", "third", "fourth", "fifth", "sixth"][:n_options]
    nums = ["one", "two", "three", "four", "five", "six"][:n_options]
    return tuple([f"the {o} one" for o in ords] + nums + [f"number {n}" for n in nums]
                 + ["the last one", "none of them", "repeat", "cancel"])


def _strip_fillers(words: list[str]) -> list[str]:
    return [w for w in words if w not in _FILLER]


def understand_reply(text: str, question: Literal["choice", "validation"], n_options: int, parse,
                     option_nouns: frozenset[str] = frozenset(), spoken: bool = False) -> Reply:
    """Classify an answer. ``parse`` is the language parser (``perception.parser.parse``).

    ``option_nouns``: the names of the objects offered ("the first cup" is then the first option);
    ``spoken``: the text came from a recogniser, so "to" may be "two" and "for" "four"."""
    t = normalise_utterance(text)
    if not t:
        return Reply("empty", text)
    words = t.split()
    if t in _QUIT:
        return Reply("quit", text)
    if t in _CANCEL or (len(words) <= 3 and words[0] in ("cancel", "stop", "abort")):
        return Reply("cancel", text)
    if t in _REPEAT or (len(words) <= 4 and words[0] in ("repeat", "pardon")):
        return Reply("repeat", text)
    if t in _NONE or (question == "choice" and _strip_fillers(words) in (["none"], ["neither"])):
        return Reply("no" if question == "validation" else "none", text)
    if t in _YES:
        return Reply("yes", text)
    if t in _NO:
        return Reply("none" if question == "choice" else "no", text)
    again = lambda rest: understand_reply(rest, question, n_options, parse, option_nouns, spoken)  # noqa: E731
    verb = next((v for v in sorted(COMMAND_VERBS, key=len, reverse=True) if t.startswith(v + " ")), None)
    if verb is not None or t in COMMAND_VERBS:
        # "take the second one", "I want the red one" answer the question; "grab the laptop" is a new command
        inner = again(t[len(verb):].strip()) if verb else Reply("unknown", text)
        if inner.kind in ("choice", "yes", "no", "none", "exclude") or (
                inner.kind == "describe" and inner.graph is not None and is_generic(inner.graph.target_node().name)):
            return replace(inner, text=text)
        return Reply("new_command", text, graph=parse(text))
    if words[0] in ("not", "isn't", "not the") and len(words) > 1:
        inner = again(" ".join(words[1:]))  # "not the green one": every option but that
        if inner.kind in ("choice", "describe"):
            return Reply("no" if question == "validation" else "exclude", text, index=inner.index, graph=inner.graph)
        return Reply("no" if question == "validation" else "none", text)
    if "or" in words and sum(1 for w in words if w in _ORD or w in _NUM) >= 2:
        return Reply("unknown", text)  # "the first or the second": not a choice yet
    index = _choice_index(words, question, n_options, option_nouns, spoken)
    if index is not None:
        return Reply("choice", text, index=index)
    # "yes the red one", "no, the one on the sofa": a lead word and then a description
    lead = words[0]
    rest = " ".join(words[1:])
    if lead in ("yes", "yeah", "yep", "no", "nope", "nah") and rest:
        inner = again(rest)
        if inner.kind in ("choice", "describe"):
            if lead in ("yes", "yeah", "yep") or question == "choice":
                return inner
            return Reply("no", text, graph=inner.graph, index=inner.index)
        if inner.kind in ("yes", "no", "none"):
            inner_kind = inner.kind if inner.kind != "none" else ("no" if question == "validation" else "none")
            lead_kind = "yes" if lead in ("yes", "yeah", "yep") else ("no" if question == "validation" else "none")
            if inner_kind != lead_kind:  # "yes, not that": contradicts itself, ask again
                return Reply("unknown", text)
            return Reply(inner_kind, text)
        return Reply("yes" if lead in ("yes", "yeah", "yep") else "no", text)
    graph = parse(text)
    if graph.is_empty:
        return Reply("unknown", text)
    node = graph.target_node()
    if is_generic(node.name) and not (node.attributes or graph.edges or graph.positionals):
        return Reply("unknown", text)
    return Reply("describe", text, graph=graph)


def _choice_index(words: list[str], question: str, n: int, option_nouns: frozenset[str] = frozenset(),
                  spoken: bool = False) -> int | None:
    core = [w for w in _strip_fillers(words) if w not in option_nouns and w not in ("thing", "object", "item")]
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
