"""Rule-based language scene graph parser: a command or description -> :class:`LanguageGraph`.

Hand-written, in the spirit of Schuster et al.'s rule-based parser that the IGSG paper uses, but
without a dependency parser: the text is lower-cased and split into words, command verbs and
politeness are stripped ("could you please pass me"), multiword phrases are read as one token
("in front of", "on the left", "second from the right"), every word gets a coarse tag from word
lists and its neighbours (a word no list knows is a noun), noun phrases are chunked, and the words
between two noun phrases become the edge that joins them.
The word lists are in :mod:`perception.language.word_lists`, splitting and tagging in
:mod:`perception.language.tagger`, chunking in :mod:`perception.language.chunker`; this module builds
the graph.

Readings (documented choices):

* Prepositional phrases after the main noun all attach to it, as the paper reads "black bag in the
  car next to the red bag" (two edges on the black bag). A relative clause ("that is", "which",
  "who") attaches to the noun just before it.
* "X with Y on it" and "X that has Y on it" give (Y, on, X); "the backpack the man is wearing"
  gives (man, wearing, backpack); "X of Y" gives (Y, has, X) (a part), except for containers and
  portions ("a cup of coffee" -> (cup, of, coffee)) and quantities ("a bunch of birds" -> bird);
  "the man's hat" gives (man, has, hat) with the hat as target.
* The head noun is the name: the last noun of the phrase, or the last two or three words when the
  lexicon or WordNet knows them as one name ("coffee table", "alarm clock", "remote control").
  A material word modifying a noun is an attribute ("glass table" -> table[glass]); other words
  before the head are modifiers ("universal remote" -> remote, modifier "universal"; "an apple
  brand laptop" -> laptop), as are nouns WordNet also knows as adjectives before an adjective
  ("the solid white computer mouse"); numbers never are ("a silver, 4 slice toaster" -> toaster).
* "ATTR with X NOUN" ("white with grey stripes pillow") reads as "ATTR NOUN with X".
* Positional words ("leftmost", "on the right", "second from the left", "closest to the lamp")
  become :class:`Positional` entries, never edges; a bare ordinal ("the second cup") counts from
  the left, "last" alone means rightmost.
* Numbers are not attributes. Negation is not modelled: a leading "not"/"no" is dropped
  ("not the red one" -> the red one) and a negated relation ("the cup not on the table") is left out.
* Predicates are the surface words without auxiliaries ("is on" -> "on", "is sitting on" ->
  "sitting on"); "in between" -> "between".
"""
from __future__ import annotations

from perception.language.chunker import NounPhrase, chunk, headed_description, ordinal_from_a_side
from perception.language.tagger import split_words, strip_command, tag
from perception.language.tokens import Tok
from perception.language.word_lists import CONTAINER_NOUNS, OPPOSITE_KIND, PREPOSITIONS_TEXT, SPEAKER
from perception.language.words import Words, default_words
from perception.language_graph import Edge, LanguageGraph, Node, Positional

__all__ = ["parse"]


# --- graph building ------------------------------------------------------------------------------
class _Builder:
    def __init__(self, text: str) -> None:
        self.text = text
        self.nodes: list[Node] = []
        self.edges: list[Edge] = []
        self.pos: list[Positional] = []
        self.ordinal: dict[int, int] = {}

    def add(self, np: NounPhrase) -> int:
        attrs = tuple(dict.fromkeys(a for a in np.attrs if a))
        mods = tuple(dict.fromkeys(m for m in np.mods if m and m not in attrs))
        self.nodes.append(Node(np.pronoun or np.name(), attrs, mods))
        idx = len(self.nodes) - 1
        if np.ordinal:
            self.ordinal[idx] = np.ordinal
        for kind in np.kinds:
            self.position(idx, kind, False)
        return idx

    def attrs(self, idx: int, np: NounPhrase) -> None:
        n = self.nodes[idx]
        self.nodes[idx] = Node(n.name, tuple(dict.fromkeys((*n.attributes, *np.attrs))), n.modifiers)
        for kind in np.kinds:
            self.position(idx, kind, False)

    def position(self, idx: int, kind: str, counted_from: bool, ref: int | None = None) -> None:
        rank = self.ordinal.pop(idx, 0)
        if rank == -1:
            kind, rank = (OPPOSITE_KIND.get(kind, kind) if counted_from else kind), 1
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


def _link_parts(link: list[Tok]) -> dict[str, list[Tok]]:
    parts: dict[str, list[Tok]] = {}
    for t in link:
        parts.setdefault(t.kind, []).append(t)
    return parts


def _predicate(link: list[Tok]) -> str:
    words = [t.text for t in link if t.kind == "VERB"]
    if len(words) > 1 and words[0] in ("has", "have", "had"):
        words = words[1:]
    words += [t.extra for t in link if t.kind == "PREP"]
    return " ".join(words)


def parse(text: str, words: Words | None = None) -> LanguageGraph:
    """Parses a command or description into a language scene graph (never raises), reading
    ``words`` (:func:`perception.language.words.default_words` when none is given)."""
    if not isinstance(text, str):
        return LanguageGraph("", ())
    known = words if words is not None else default_words()
    try:
        return _parse(text, known)
    except Exception:  # a parser for spoken input must never take the assistant down
        return LanguageGraph(text, ())


def _parse(text: str, known: Words) -> LanguageGraph:
    words = strip_command(split_words(text, known))
    links, nps = chunk(headed_description(ordinal_from_a_side(tag(words, known))), known.wordnet)
    # "one of the cups", "the biggest of the cups", "a bunch of birds": the later phrase is the head
    i = 0
    while i + 1 < len(nps):
        kinds = [t.kind for t in links[i + 1]]
        sides = [t.extra for t in links[i + 1][:-1]] if kinds[-1:] == ["PREP"] and set(kinds[:-1]) <= {"POS"} else None
        if sides is not None and links[i + 1][-1].text == "of" and \
                (nps[i].headless or nps[i].quant or not nps[i].words or nps[i].words == ["one"]):
            a, b = nps[i], nps[i + 1]       # "the left side of the parking meter": its leftmost
            b.attrs[:0] = a.attrs
            b.kinds[:0] = a.kinds + sides
            b.ordinal = b.ordinal or a.ordinal
            del nps[i]
            links.pop(i + 1)
            continue
        i += 1
    if nps and len(links[0]) >= 2 and [t.kind for t in links[0]][-1] == "PREP" and links[0][-1].text == "of" \
            and all(t.kind == "POS" for t in links[0][:-1]):
        nps[0].kinds[:0] = [t.extra for t in links[0][:-1]]   # "far left of the couch": the couch, leftmost
        links[0] = []
    b = _Builder(text)
    head_link = _link_parts(links[0])
    if not nps:
        if not ({"PREP", "POS", "DIR", "REF"} & set(head_link)):
            return LanguageGraph(text, ())
        nps, links = [NounPhrase()], [[], links[0]]
    elif {"PREP", "POS", "REF", "DIR"} & set(head_link) and not {"VERB"} & set(head_link):
        nps.insert(0, NounPhrase())            # "on the sofa": a reply with no head noun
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
        rel = [t.text for t in parts.get("REL", [])]
        s = prev if rel and rel[0] != "who" else subj
        if rel:
            subj, group = s, [s]
        for t in parts.get("POS", []) + parts.get("DIR", []):
            b.position(s, t.extra, t.kind == "DIR")
        if "NEG" in parts:
            continue
        if np is None:
            break
        pred = _predicate(link)
        if "REF" in parts or ("POSW" in parts and parts["POSW"][-1].extra in ("closest", "farthest")):
            kind = (parts.get("REF") or parts["POSW"])[-1].extra
            ref = None if np.pronoun in SPEAKER or np.pronoun == "" and np.name() in SPEAKER else b.add(np)
            b.position(s, kind, False, ref)
            prev = ref if ref is not None else prev
            continue
        if np.headless and not np.has_det and ("AUX" in parts or "REL" in parts or "CONJ" in parts or "VERB" in parts) \
                and "PREP" not in parts:
            b.attrs(s, np)              # "the cup that is green", "green and white"
            last = []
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
            if nxt_pred and any(t.kind in ("VERB", "AUX") for t in nxt) and i + 1 >= len(nps):
                b.edge(o, nxt_pred, prev)   # "the backpack the man is wearing"
                skip_next = True
            else:
                subj, group, prev = o, [o], o
            continue
        if np.pronoun in SPEAKER:     # "next to me": closest to the camera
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
            if nps[i - 1].words and nps[i - 1].words[-1] in CONTAINER_NOUNS:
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
                    all(w not in PREPOSITIONS_TEXT for w in last[0].predicate.split()):
                s = prev                # "a boy carrying a dog in a backpack": (dog, in, backpack)
            subjects = group if s == subj else [s]
            last = [e for e in (b.edge(x, pred, o) for x in subjects) if e]
        prev = o
    g = b.finish(target)
    if len(g.nodes) == 1 and nps[0].headless and not (g.nodes[0].attributes or g.positionals):
        return LanguageGraph(text, ())  # only numbers or determiners: nothing to ground
    return g
