"""Rule-based language scene graph parser: a command or description -> :class:`LanguageGraph`.

Hand-written, in the spirit of Schuster et al.'s rule-based parser that the IGSG paper uses, but
without a dependency parser: the text is lower-cased and split into words, command verbs and
politeness are stripped ("could you please pass me"), multiword phrases are read as one token
("in front of", "on the left", "second from the right"), every word gets a coarse tag from word
lists and its neighbours (a word no list knows is a noun), noun phrases are chunked, and the words
between two noun phrases become the edge that joins them.

Readings (documented choices):

* Prepositional phrases after the main noun all attach to it, as the paper reads "black bag in the
  car next to the red bag" (two edges on the black bag). A relative clause ("that is", "which",
  "who") attaches to the noun just before it.
* "X with Y on it" and "X that has Y on it" give (Y, on, X); "the backpack the man is wearing"
  gives (man, wearing, backpack); "X of Y" gives (Y, has, X) (a part), except for containers and
  portions ("a cup of coffee" -> (cup, of, coffee)) and quantities ("a bunch of birds" -> bird);
  "the man's hat" gives (man, has, hat) with the hat as target.
* A material word modifying a noun is an attribute ("glass table" -> table[glass]); other noun
  modifiers form a compound name ("coffee table", "tv remote", "blorft cup").
* Positional words ("leftmost", "on the right", "second from the left", "closest to the lamp")
  become :class:`Positional` entries, never edges; a bare ordinal ("the second cup") counts from
  the left, "last" alone means rightmost.
* Numbers are not attributes. Negation is not modelled: a leading "not"/"no" is dropped
  ("not the red one" -> the red one) and a negated relation ("the cup not on the table") is left out.
* Predicates are the surface words without auxiliaries ("is on" -> "on", "is sitting on" ->
  "sitting on"); "in between" -> "between".
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from . import parser_words as W
from .language import Edge, LanguageGraph, Node, Positional
from .lexicon import normalise_name

__all__ = ["parse"]

_MAX_WORDS = 200
_CLEAN = re.compile(r"[^a-z0-9' \-]+")
_IS_AFTER = frozenset("it that there here where what who which this he she".split())
_NP_INSIDE = frozenset({"DET", "ADJ", "NUM", "ORD", "POSW", "POSS"})
_NOUNISH = frozenset({"NOUN", "ADJ", "ONE", "POSW", "ING", "ED", "VERBC", "SIDE", "ORD"})


@dataclass(frozen=True)
class _Tok:
    kind: str            # see _lex
    text: str
    extra: str = ""      # positional kind, or predicate text of a preposition
    rank: int = 1


@dataclass
class _NP:
    """A chunked noun phrase."""

    words: list[str] = field(default_factory=list)
    attrs: list[str] = field(default_factory=list)
    kinds: list[str] = field(default_factory=list)      # positionals inside the phrase
    ordinal: int = 0
    has_det: bool = False
    pronoun: str = ""
    quant: bool = False

    @property
    def headless(self) -> bool:
        return not self.words and not self.pronoun

    def name(self) -> str:
        return normalise_name(" ".join(self.words)) if self.words else "one"


# --- words -------------------------------------------------------------------------------------
def _words(text: str) -> list[str]:
    t = str(text).lower().replace("\u2019", "'").replace("n't", " not")
    t = _CLEAN.sub(" ", t.replace(",", " ").replace(".", " "))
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
        out.append(w.replace("'", ""))
        if len(out) >= _MAX_WORDS:
            break
    return out


def _match(words: list[str], i: int, table: dict, longest: int = 6):
    for n in range(min(longest, len(words) - i), 0, -1):
        key = tuple(words[i:i + n])
        if key in table:
            return n, table[key]
    return 0, None


def _strip_command(words: list[str]) -> list[str]:
    changed = True
    while changed and words:
        changed = False
        for p in W.COMMAND_PREFIXES:
            if tuple(words[:len(p)]) == p:
                words, changed = words[len(p):], True
                break
        for p in W.TRAILING_WORDS:
            if len(words) > len(p) and tuple(words[-len(p):]) == p:
                words, changed = words[:-len(p)], True
                break
    return words


# --- tagging -----------------------------------------------------------------------------------
def _first_pass(words: list[str]) -> list[_Tok]:
    toks: list[_Tok] = []
    i = 0
    while i < len(words):
        w = words[i]
        if w == "in" and words[i + 1:i + 2] in (["color"], ["colour"]):
            i += 2
            continue
        for table, kind in ((W.REFERENCE_PHRASES, "REF"), (W.FROM_PHRASES, "DIR")):
            n, val = _match(words, i, table)
            if n:
                break
        if not n:
            n_pos, k_pos = _match(words, i, W.POSITION_PHRASES)
            n_prep, p_prep = _match(words, i, W.PREPOSITIONS)
            if n_pos and n_pos >= n_prep and not (n_pos == 1 and w in W.SIDE_WORDS):
                n, kind, val = n_pos, "POS", k_pos
            elif n_prep > 1 or (n_prep == 1 and not n_pos):
                n, kind, val = n_prep, "PREP", p_prep
        if n and kind == "PREP" and n == 1:
            m = 2 if words[i + 1:i + 2] == ["the"] else 1
            if words[i + m:i + m + 1] and words[i + m] in W.PLACE_NOUNS and words[i + m + 1:i + m + 2] == ["of"]:
                n = m + 2                   # "at the base of", "on the edge of"
                val = " ".join(words[i:i + n])
        if n:
            toks.append(_Tok(kind, " ".join(words[i:i + n]), val))
            i += n
            continue
        if i + 1 < len(words) and (w, words[i + 1]) in W.COMPOUND_NOUNS:
            toks.append(_Tok("NOUN", f"{w} {words[i + 1]}"))
            i += 2
            continue
        if w in W.COLOUR_SHADES and i + 1 < len(words) and words[i + 1] in W.COLOURS:
            toks.append(_Tok("ADJ", f"{w} {words[i + 1]}"))
            i += 2
            continue
        toks.append(_tag_word(w))
        i += 1
    return toks


def _tag_word(w: str) -> _Tok:
    if w == "'s":
        return _Tok("POSS", w)
    if w in ("that", "which"):
        return _Tok("THAT", w)
    if w in ("one", "ones"):
        return _Tok("ONE", "one")
    if w in W.SIDE_WORDS:
        return _Tok("SIDE", w, W.POSITION_WORDS[w])
    if w in W.POSITION_WORDS:
        return _Tok("POSW", w, W.POSITION_WORDS[w])
    if w in W.ORDINALS:
        return _Tok("ORD", w, rank=W.ORDINALS[w])
    for kind, words in (("DET", W.DETERMINERS), ("NUM", W.NUMBERS), ("AUX", W.AUXILIARIES),
                        ("REL", W.RELATIVES), ("CONJ", W.CONJUNCTIONS), ("NEG", W.NEGATIONS),
                        ("PRON", W.PRONOUNS), ("ME", W.SPEAKER), ("ADV", W.ADVERBS)):
        if w in words:
            return _Tok(kind, w)
    if w.isdigit():
        return _Tok("NUM", w)
    if w in W.HARD_VERBS:
        return _Tok("ED" if not w.endswith("s") or w.endswith("ss") else "VERBS", w)
    if w in W.PLAIN_VERBS:
        return _Tok("VERBC", w)
    if w in W.ADJECTIVES:
        return _Tok("ADJ", w)
    if len(w) > 4 and w.endswith("ing") and w not in W.ING_NOUNS:
        return _Tok("ING", w)
    if len(w) > 4 and w.endswith("ed") and w not in W.ED_NOUNS:
        return _Tok("ED", w)
    if len(w) > 5 and w.endswith(W.ADJECTIVE_SUFFIXES):
        return _Tok("ADJ", w)
    if len(w) > 4 and w.endswith("ly") and not w.endswith(("ily", "lly", "fly")):
        return _Tok("ADV", w)
    if len(w) > 4 and w.endswith("y") and w[-2] not in "aeiouylr" and not w.endswith("ity") \
            and w not in W.Y_NOUNS:
        return _Tok("ADJ", w)
    return _Tok("NOUN", w)


def _plural(w: str) -> bool:
    return w in ("people", "men", "women", "children", "they") or (w.endswith("s") and not w.endswith("ss"))


def _lex(words: list[str]) -> list[_Tok]:
    """Tags with context: participles, "that", "one", side words, plain verbs."""
    raw = _first_pass(words)
    out: list[_Tok] = []
    for i, t in enumerate(raw):
        prev = out[-1].kind if out else ""
        nxt = raw[i + 1].kind if i + 1 < len(raw) else ""
        k = t.kind
        inside = prev in _NP_INSIDE or prev == ""
        if k == "THAT":
            k = "REL" if prev in ("NOUN", "ONE", "PRON") else ("DET" if t.text == "that" or nxt in _NOUNISH
                                                               else "REL")
        elif k == "ONE":
            k = "NUM" if nxt in ("NOUN", "ADJ", "ING", "ED") and prev not in ("ADJ", "POSW") else "NOUN"
        elif k == "SIDE":
            if prev in ("NOUN", "PRON") or (t.text not in ("left", "right") and nxt not in _NOUNISH):
                k = "ED" if t.text == "left" and prev in ("NOUN", "PRON") else (
                    "ADV" if t.text == "right" else "NOUN")
                k = "VERB" if k == "ED" else k
            else:
                k = "POSW"
        elif k in ("ING", "ED", "VERBS"):
            if inside and nxt in ("NOUN", "ADJ", "ONE", "ING", "VERBC"):
                k = "ADJ"
            elif prev in ("DET", "ADJ", "POSS") and k != "VERBS":
                k = "NOUN"
            else:
                k = "VERB"
        elif k == "VERBC":
            p = out[-1].text if out else ""
            k = "VERB" if prev in ("NOUN", "PRON", "REL", "AUX", "CONJ") and (_plural(p) or prev == "REL") \
                and nxt in ("DET", "PREP", "NOUN", "ADJ", "NUM", "PRON", "ME", "") else "NOUN"
        elif k == "POSW" and t.extra in ("closest", "farthest") and prev in ("NOUN", "PRON"):
            k = "REF"               # "the cup nearest the lamp"
        elif k == "ADJ" and t.text in W.NOUNY_ADJECTIVES and nxt not in ("NOUN", "ADJ", "ONE", "ING", "ED",
                                                                       "VERBC", "CONJ", "SIDE"):
            k = "NOUN"
        out.append(_Tok(k, t.text, t.extra, t.rank))
    return out


# --- chunking ------------------------------------------------------------------------------------
def _chunk(toks: list[_Tok]) -> tuple[list[list[_Tok]], list[_NP]]:
    """Splits into links[0], nps[0], links[1], nps[1], ..., links[n] (links[i] precedes nps[i])."""
    links: list[list[_Tok]] = [[]]
    nps: list[_NP] = []
    i = 0
    while i < len(toks):
        t = toks[i]
        if t.kind in ("DET", "NUM", "ORD", "ADJ", "POSW", "NOUN", "PRON", "ME"):
            np, i = _noun_phrase(toks, i)
            if np is not None:
                nps.append(np)
                links.append([])
                continue
            t = toks[i]
        links[-1].append(t)
        i += 1
    return links, nps


def _noun_phrase(toks: list[_Tok], i: int) -> tuple[_NP | None, int]:
    np = _NP()
    start = i
    if toks[i].kind in ("PRON", "ME"):
        np.pronoun = toks[i].text
        return np, i + 1
    while i < len(toks):
        t = toks[i]
        k = t.kind
        if k == "DET" and not np.words and not np.attrs:
            np.has_det = True
        elif k == "NUM" and not np.words:
            pass
        elif k == "ORD" and not np.words:
            np.ordinal = t.rank
        elif k == "POSW" and not np.words:
            np.kinds.append(t.extra)
        elif k == "ADJ" and not np.words:
            np.attrs.append(t.text)
        elif k == "ADV" and not np.words and i + 1 < len(toks) and toks[i + 1].kind in ("ADJ", "POSW"):
            pass
        elif k == "CONJ" and np.attrs and not np.words and i + 1 < len(toks) and toks[i + 1].kind == "ADJ" \
                and (i + 2 >= len(toks) or toks[i + 2].kind in ("ADJ", "NOUN", "CONJ")):
            pass
        elif k == "NOUN":
            np.words.append(t.text)
        else:
            break
        i += 1
    if i == start:
        return None, i
    # materials modifying a noun are attributes; the last word is the head
    while len(np.words) > 1 and np.words[0] in W.MATERIALS:
        np.attrs.append(np.words.pop(0))
    if not np.words and np.attrs and np.attrs[-1] in W.NOUNY_ADJECTIVES and not np.kinds:
        np.words.append(np.attrs.pop())
    np.quant = bool(np.words) and np.words[-1] in W.QUANTITY_NOUNS
    return np, i


# --- graph building ------------------------------------------------------------------------------
class _Builder:
    def __init__(self, text: str) -> None:
        self.text = text
        self.nodes: list[Node] = []
        self.edges: list[Edge] = []
        self.pos: list[Positional] = []
        self.ordinal: dict[int, int] = {}

    def add(self, np: _NP) -> int:
        attrs = tuple(dict.fromkeys(a for a in np.attrs if a))
        self.nodes.append(Node(np.pronoun or np.name(), attrs))
        idx = len(self.nodes) - 1
        if np.ordinal:
            self.ordinal[idx] = np.ordinal
        for kind in np.kinds:
            self.position(idx, kind, False)
        return idx

    def attrs(self, idx: int, np: _NP) -> None:
        n = self.nodes[idx]
        self.nodes[idx] = Node(n.name, tuple(dict.fromkeys((*n.attributes, *np.attrs))))
        for kind in np.kinds:
            self.position(idx, kind, False)

    def position(self, idx: int, kind: str, counted_from: bool, ref: int | None = None) -> None:
        rank = self.ordinal.pop(idx, 0)
        if rank == -1:
            kind, rank = (W.OPPOSITE_KIND.get(kind, kind) if counted_from else kind), 1
        elif rank == 0:
            rank = 1
        for j, p in enumerate(self.pos):
            if p.node == idx and p.kind == kind:
                self.pos[j] = Positional(idx, kind, max(rank, p.rank), ref if ref is not None else p.reference)
                return
        self.pos.append(Positional(idx, kind, rank, ref))

    def edge(self, s: int, pred: str, o: int) -> Edge | None:
        if s == o or not pred:
            return None
        e = Edge(s, pred, o)
        if e not in self.edges:
            self.edges.append(e)
        return e

    def finish(self, target: int) -> LanguageGraph:
        for idx, rank in list(self.ordinal.items()):
            self.pos.append(Positional(idx, "rightmost" if rank == -1 else "leftmost", 1 if rank == -1 else rank))
        return LanguageGraph(self.text, tuple(self.nodes), tuple(self.edges), tuple(self.pos), target)


def _link_parts(link: list[_Tok]) -> dict[str, list[_Tok]]:
    parts: dict[str, list[_Tok]] = {}
    for t in link:
        parts.setdefault(t.kind, []).append(t)
    return parts


def _predicate(link: list[_Tok]) -> str:
    words = [t.text for t in link if t.kind == "VERB"]
    if len(words) > 1 and words[0] in ("has", "have", "had"):
        words = words[1:]
    words += [t.extra for t in link if t.kind == "PREP"]
    return " ".join(words)


def parse(text: str) -> LanguageGraph:
    """Parses a command or description into a language scene graph (never raises)."""
    if not isinstance(text, str):
        return LanguageGraph("", ())
    try:
        return _parse(text)
    except Exception:  # a parser for spoken input must never take the assistant down
        return LanguageGraph(text, ())


def _parse(text: str) -> LanguageGraph:
    words = _strip_command(_words(text))
    links, nps = _chunk(_lex(words))
    # "one of the cups", "the biggest of the cups", "a bunch of birds": the later phrase is the head
    i = 0
    while i + 1 < len(nps):
        if [t.kind for t in links[i + 1]] == ["PREP"] and links[i + 1][0].text == "of" and \
                (nps[i].headless or nps[i].quant or not nps[i].words):
            a, b = nps[i], nps[i + 1]
            b.attrs[:0] = a.attrs
            b.kinds[:0] = a.kinds
            b.ordinal = b.ordinal or a.ordinal
            del nps[i]
            links[i] = links[i] + links.pop(i + 1)[1:]
            continue
        i += 1
    b = _Builder(text)
    head_link = _link_parts(links[0])
    if not nps:
        if not ({"PREP", "POS", "DIR", "REF"} & set(head_link)):
            return LanguageGraph(text, ())
        nps, links = [_NP()], [[], links[0]]
    elif {"PREP", "POS", "REF", "DIR"} & set(head_link) and not {"VERB"} & set(head_link):
        nps.insert(0, _NP())            # "on the sofa": a reply with no head noun
        links.insert(0, [])
    first = b.add(nps[0])
    target, subj, group = first, first, [first]
    prev = first
    last: list[Edge] = []
    skip_next = False
    for i in range(1, len(links)):
        link = links[i]
        np = nps[i] if i < len(nps) else None
        if skip_next:
            skip_next = False
            continue
        parts = _link_parts(link)
        s = prev if "REL" in parts else subj
        if "REL" in parts:
            subj, group = prev, [prev]
        for t in parts.get("POS", []) + parts.get("DIR", []):
            b.position(s, t.extra, t.kind == "DIR")
        if "NEG" in parts:
            continue
        if np is None:
            break
        pred = _predicate(link)
        if "REF" in parts or ("POSW" in parts and parts["POSW"][-1].extra in ("closest", "farthest")):
            kind = (parts.get("REF") or parts["POSW"])[-1].extra
            ref = None if np.pronoun in W.SPEAKER or np.pronoun == "" and np.name() in W.SPEAKER else b.add(np)
            b.position(s, kind, False, ref)
            prev = ref if ref is not None else prev
            continue
        if np.headless and not np.has_det and ("AUX" in parts or "REL" in parts or "CONJ" in parts or "VERB" in parts) \
                and "PREP" not in parts:
            b.attrs(s, np)              # "the cup that is green", "green and white"
            continue
        if "ME" in parts and not pred:
            continue
        if not link or [t.kind for t in link] == ["REL"]:   # "the backpack (that) the man is wearing"
            nxt = links[i + 1] if i + 1 < len(links) else []
            nxt_pred = _predicate(nxt)
            if np.headless and np.ordinal and not (np.has_det or np.attrs or np.kinds):
                b.ordinal[prev] = np.ordinal    # "the cup second from the left"
                continue
            if np.headless and not np.has_det and not np.ordinal:
                b.attrs(prev, np)               # "with her mouth open"
                continue
            o = b.add(np)
            if nxt_pred and any(t.kind == "VERB" for t in nxt) and i + 1 >= len(nps):
                b.edge(o, nxt_pred, prev)   # "the backpack the man is wearing"
                skip_next = True
            else:
                subj, group, prev = o, [o], o
            continue
        if np.pronoun in W.SPEAKER:     # "next to me": closest to the camera
            if pred in ("next to", "near", "close to", "by", "beside", "in front of", "near to"):
                b.position(s, "closest", False)
            continue
        if np.pronoun:                  # "with clothes on it": (clothes, on, chair)
            if pred and last:
                e0 = last[-1]
                if e0.predicate in ("with", "has", "have", "having") and e0 in b.edges:
                    b.edges.remove(e0)
                last = [e for e in [b.edge(e0.object, pred, e0.subject)] if e]
            continue
        if "POSS" in parts:             # "the man's hat"
            o = b.add(np)
            for j, e in enumerate(b.edges):
                if e.object == prev and e in last:      # "the knife in the man's hand"
                    b.edges[j] = Edge(e.subject, e.predicate, o)
            last = []
            b.edge(prev, "has", o)
            if prev == target:
                target = o
            if prev == subj:
                subj, group = o, [o]
            prev = o
            continue
        o = b.add(np)
        if pred == "of":
            if nps[i - 1].words and nps[i - 1].words[-1] in W.CONTAINER_NOUNS:
                last = [e for e in [b.edge(prev, "of", o)] if e]
            else:
                last = [e for e in [b.edge(o, "has", prev)] if e]
            prev = o
            continue
        if pred in ("to", "from") and any(p.node == s and p.kind in ("closest", "farthest")
                                          and p.reference is None for p in b.pos):
            for j, p in enumerate(b.pos):
                if p.node == s and p.kind in ("closest", "farthest"):
                    b.pos[j] = Positional(s, p.kind, p.rank, o)
            prev = o
            continue
        if "CONJ" in parts and not pred:
            if prev in group:
                group.append(o)
            elif last:
                last = last + [e for e in (b.edge(e.subject, e.predicate, o) for e in last) if e]
            prev = o
            continue
        if pred:
            if s == subj and "PREP" in parts and "VERB" not in parts and len(last) == 1 and \
                    last[0].object == prev and last[0].subject == subj and \
                    all(w not in W.PREPOSITIONS_TEXT for w in last[0].predicate.split()):
                s = prev                # "a boy carrying a dog in a backpack": (dog, in, backpack)
            subjects = group if s == subj else [s]
            last = [e for e in (b.edge(x, pred, o) for x in subjects) if e]
        prev = o
    g = b.finish(target)
    if len(g.nodes) == 1 and nps[0].headless and not (g.nodes[0].attributes or g.positionals):
        return LanguageGraph(text, ())  # only numbers or determiners: nothing to ground
    return g
