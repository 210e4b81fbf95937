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

from dataclasses import dataclass, field

from . import parser_words as W
from . import wordnet
from .language import Edge, LanguageGraph, Node, Positional
from .lexicon import canonical_colour, is_known_name, normalise_name, singular

__all__ = ["parse"]


@dataclass
class _NP:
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
def _chunk(toks: list[W.Tok]) -> tuple[list[list[W.Tok]], list[_NP]]:
    """Splits into links[0], nps[0], links[1], nps[1], ..., links[n] (links[i] precedes nps[i])."""
    links: list[list[W.Tok]] = [[]]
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


def _noun_phrase(toks: list[W.Tok], i: int) -> tuple[_NP | None, int]:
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
        elif k == "DET" and not np.words and (t.text in ("other", "another") or all(a in W.PORTION_NOUNS for a in np.attrs)):
            pass                # "the only other muffin", "half a sandwich"
        elif k == "ADV" and not np.words and _modifies_noun(toks, i):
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
                all(map(_adjectival, np.words)) or (k == "ADJ" and t.text.endswith(("ed", "ing")))
                or (np.counted and len(np.words) == 1 and not W._plural(np.words[0]))
                or (k == "ADJ" and canonical_colour(t.text) and len(np.words) == 1 and _no_thing(np.words[0]))):
            # "a dapple grey horse": a noun that names no thing, before a colour, shades the colour
            # ("a girl gray dress" keeps the girl)
            # "heart shaped purse", "gray haired man": a noun and a participle make one adjective
            # "the solid white mouse", "silver 4 slice toaster": the nouns so far were modifiers
            # "the two story gray bus": a singular noun after a number above one
            for w in np.words:
                (np.attrs if canonical_colour(w) or w in W.ADJECTIVES else np.mods).append(w)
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
                and _known_name([t.text, *toks[i + 1].text.split()]):
            np.words.append(t.text)     # "a baby polar bear": the adjective begins a known name
        else:
            break
        i += 1
    if i == start:
        return None, i
    # materials modifying a noun are attributes; the last word is the head
    while len(np.words) > 1 and np.words[0] in W.MATERIALS:
        np.attrs.append(np.words.pop(0))
    if not np.words and np.attrs and np.attrs[-1] in W.NOUNY_ADJECTIVES and not np.kinds and not np.listed:
        np.words.append(np.attrs.pop())
    if len(np.words) > 1:
        mods, np.words = _split_head(" ".join(np.words).split())
        np.mods.extend(mods)
    if np.words and np.attrs and np.attrs[-1] not in W.ADJECTIVES and np.attrs[-1] not in W.MATERIALS \
            and not canonical_colour(np.attrs[-1]) and not np.mods and _known_name([np.attrs[-1], *np.words[0].split()]):
        np.words = [f"{np.attrs.pop()} {np.words[0]}"]     # "polar bear", "baby carrot": one name
    np.quant = bool(np.words) and normalise_name(np.words[-1]) in W.QUANTITY_NOUNS
    return np, i


def _modifies_noun(toks: list[W.Tok], i: int) -> bool:
    """An adverb, then a participle or adjective-like word, then a noun ("slightly eaten pizza",
    "nicely dressed man", "slightly overweight man"): the middle word is an attribute."""
    if i + 2 >= len(toks) or toks[i + 2].kind != "NOUN" or toks[i + 1].kind not in ("NOUN", "VERB", "ADJ"):
        return False
    w = toks[i + 1].text
    return toks[i + 1].kind != "NOUN" or w.endswith(("ed", "en")) or _adjectival(w)


def _noun_follows(toks: list[W.Tok], i: int) -> bool:
    """A noun ends the run of adjectives and numbers that starts at ``i``."""
    while i < len(toks) and toks[i].kind in ("ADJ", "NUM", "ADV"):
        i += 1
    return i < len(toks) and toks[i].kind == "NOUN"


def _adjectival(word: str) -> bool:
    """A noun-tagged word that can modify: WordNet lists it as an adjective too ("solid", "silver")."""
    wn = wordnet.get()
    return wn is not None and "a" in wn.parts_of_speech(word)


def _no_thing(word: str) -> bool:
    """A word WordNet knows as a noun, in no usual sense a thing ("dapple", "navy")."""
    wn = wordnet.get()
    return wn is not None and wn.is_noun(word) and not wn.senses(word, dominant=True)


def _known_name(words: list[str]) -> bool:
    if tuple(words) in W.COMPOUND_NOUNS:
        return True
    name = normalise_name(" ".join(words))
    if is_known_name(name):
        return True
    wn = wordnet.get()
    return wn is not None and wn.noun_lemma(name) is not None


def _split_head(words: list[str]) -> tuple[list[str], list[str]]:
    """(modifiers, head): the head is the longest known name of up to three words ending the
    phrase ("alarm clock", "tv remote control" -> "remote control"), a known name split in two
    ("lap top" -> laptop, as a recogniser may write it), else the last word."""
    if len(words) > 1 and singular(words[-1]) in W.PORTION_NOUNS:
        words = words[:-1]      # "the sandwich piece", "orange slices": the thing itself
    if len(words) >= 2 and _known_name(["".join(words[-2:])]):
        return [w for w in words[:-2] if not w.isdigit()], ["".join(words[-2:])]   # "lap top" -> laptop
    for n in (3, 2):
        if len(words) >= n and _known_name(words[-n:]):
            return [w for w in words[:-n] if not w.isdigit()], [" ".join(words[-n:])]
    return [w for w in words[:-1] if not w.isdigit()], [words[-1]]


def _ordinal_from_a_side(toks: list[W.Tok]) -> list[W.Tok]:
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
            side, end = W.Tok("DIR", " ".join(t.text for t in out[j:k + 1]), out[k].extra), k + 1
        else:
            continue
        n = end
        while n < len(out) and out[n].kind == "NOUN":
            n += 1
        if n > end:
            return out[:j] + out[end:n] + [side] + out[n:]
    return out


def _headed_description(toks: list[W.Tok]) -> list[W.Tok]:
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
        mods = tuple(dict.fromkeys(m for m in np.mods if m and m not in attrs))
        self.nodes.append(Node(np.pronoun or np.name(), attrs, mods))
        idx = len(self.nodes) - 1
        if np.ordinal:
            self.ordinal[idx] = np.ordinal
        for kind in np.kinds:
            self.position(idx, kind, False)
        return idx

    def attrs(self, idx: int, np: _NP) -> None:
        n = self.nodes[idx]
        self.nodes[idx] = Node(n.name, tuple(dict.fromkeys((*n.attributes, *np.attrs))), n.modifiers)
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


def _link_parts(link: list[W.Tok]) -> dict[str, list[W.Tok]]:
    parts: dict[str, list[W.Tok]] = {}
    for t in link:
        parts.setdefault(t.kind, []).append(t)
    return parts


def _predicate(link: list[W.Tok]) -> str:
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
    words = W.strip_command(W.split_words(text))
    links, nps = _chunk(_headed_description(_ordinal_from_a_side(W.tag(words))))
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
            ref = None if np.pronoun in W.SPEAKER or np.pronoun == "" and np.name() in W.SPEAKER else b.add(np)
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
