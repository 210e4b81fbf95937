"""The derived WordNet 3.0 noun tables (:class:`WordNet`): senses, synonyms, kinds, part
holonyms, closeness, parts of speech and ImageNet/WordNet synset ids to lemmas.

The tables are derived by :mod:`perception.language.wordnet_derive` and located, cached and loaded by
:mod:`perception.language.wordnet`, and held by :class:`perception.language.words.Words`. Pure lookups
over the loaded data: no files, no nltk.
"""
from __future__ import annotations

__all__ = ["WordNet", "THING_FILES"]

# senses of a noun that can be a thing in a room or a street: what a person may point at
THING_FILES = frozenset({"noun.artifact", "noun.object", "noun.animal", "noun.plant", "noun.food",
                         "noun.person", "noun.body", "noun.substance", "noun.Tops"})
_MAX_SENSES = 4          # a word's rarer senses ("man" as a chess piece) are not what people mean
# which senses a word no tagged text uses means first: things made by people, food, living things,
# other things, and people last (an object's word is a person only in slang: "hot dog", "controller")
_UNTAGGED_ORDER = ("noun.artifact", "noun.food", "noun.animal", "noun.plant", "noun.object", "noun.substance",
                   "noun.body", "noun.Tops", "noun.person", "noun.communication")


# --- the derived tables ----------------------------------------------------------------------------
class WordNet:
    """The derived noun tables. All lookups take lower-case text with spaces ("alarm clock")."""

    def __init__(self, data: dict) -> None:
        """``data``: the derived tables, in memory or as the lazy mappings of
        :func:`perception.language.wordnet_store.open_tables` (the same lookups)."""
        self._lexnames: list[str] = data["lexnames"]
        # rows of [offset, lexname number, lemmas, hypernym row numbers], kept as read (fast start)
        self._rows: list[list] = data["synsets"]
        self._nouns: dict[str, list[int]] = data["nouns"]
        self._counts: dict[str, list[int]] = data.get("counts", {})   # tagged uses of each sense
        self._by_offset = data.get("offsets") or {}    # synset offset -> row (built on first use when absent)
        self._pos: dict[str, str] = data["pos"]
        self._noun_exc: dict[str, str] = data["noun_exc"]
        self.source = data.get("source", {})
        self._ancestors: dict[int, dict[int, int]] = {}
        self._name_cache: dict[tuple, tuple[int, ...]] = {}
        self._depth: dict[int, int] = {}
        self._senses: dict[tuple, tuple[int, ...]] = {}

    def __len__(self) -> int:
        return len(self._rows)

    def lexname(self, index: int) -> str:
        return self._lexnames[self._rows[index][1]]

    def lemmas(self, index: int) -> tuple[str, ...]:
        return tuple(self._rows[index][2])

    # --- words --------------------------------------------------------------------------------
    def noun_lemma(self, word: str) -> str | None:
        """The WordNet noun a word is a form of ("remotes" -> "remote", "mice" -> "mouse"), else None."""
        w = " ".join(word.lower().replace("_", " ").replace("-", " ").split())
        if w in self._nouns:
            return w
        if w in self._noun_exc:
            return self._noun_exc[w]
        head, _, last = w.rpartition(" ")
        for suffix, repl in (("s", ""), ("ses", "s"), ("xes", "x"), ("zes", "z"), ("ches", "ch"),
                             ("shes", "sh"), ("men", "man"), ("ies", "y")):
            if last.endswith(suffix) and len(last) > len(suffix) + 1:
                cand = (head + " " if head else "") + last[: len(last) - len(suffix)] + repl
                if cand in self._nouns:
                    return cand
        return None

    def is_noun(self, word: str) -> bool:
        return self.noun_lemma(word) is not None

    def parts_of_speech(self, word: str) -> str:
        """Letters n, v, a, r for the parts of speech WordNet lists the word under (lemma form)."""
        w = word.lower()
        pos = self._pos.get(w, "")
        if "n" not in pos and self.noun_lemma(w):
            pos = "n" + pos
        return pos

    def senses(self, noun: str, things_only: bool = True, limit: int = _MAX_SENSES,
               dominant: bool = False) -> tuple[int, ...]:
        """The noun's synsets, most frequent first: thing senses only (``things_only``), and only
        the usual ones (``dominant``: senses used at least a quarter as often as the most used one in
        the tagged corpus: "man" the person, not the chess piece; "tumbler" the glass and the
        acrobat; with no tagged use, the first artifact: "mug" the cup, not the face), where fruit
        and vegetable words name the food, not the plant ("banana"). Kept per question (the tables
        never change; a command on a photo asks about its nouns over a thousand times)."""
        key = (noun, things_only, limit, dominant)
        hit = self._senses.get(key)
        if hit is None:
            hit = self._senses[key] = self._find_senses(noun, things_only, limit, dominant)
        return hit

    def _find_senses(self, noun: str, things_only: bool, limit: int, dominant: bool) -> tuple[int, ...]:
        lemma = self.noun_lemma(noun)
        if lemma is None:
            return ()
        out = self._nouns[lemma]
        counts = dict(zip(out, self._counts.get(lemma, ())))
        if things_only:
            # proper names ("Warren Burger", "Charles Lamb") are not what a person points at; a
            # word with no thing sense may name a sign or signal that stands in a street ("stoplight")
            every = out
            out = [i for i in every if self.lexname(i) in THING_FILES and not self.is_instance(i)]
            if not out:
                out = [i for i in every if self.lexname(i) == "noun.communication" and not self.is_instance(i)]
        if dominant and out:
            top = max(counts.get(i, 0) for i in out)
            if top:
                out = [i for i in out if counts.get(i, 0) * 4 >= top]
            else:   # no tagged use of any sense: every sense of the first kind of thing in
                # _UNTAGGED_ORDER ("van" the truck and the camper, "hot dog" the food, not the
                # show-off; "mug" the cup, not the gullible person)
                files = {self.lexname(i) for i in out}
                first = next((f for f in _UNTAGGED_ORDER if f in files), None)
                out = [i for i in out if self.lexname(i) == first] if first else out[:1]
        if dominant and any(self.lexname(i) == "noun.food" for i in out):
            out = [i for i in out if self.lexname(i) != "noun.plant"]
        return tuple(out[:limit])

    def name_senses(self, name: str, own: str | None = None, usual: bool = True,
                    others: tuple[str, ...] = ()) -> tuple[int, ...]:
        """The senses in which an object's name is read: its usual ones (a "cat" in a scene is no
        "guy", a "bench" no work table), and those in the lexicographer files of the usual senses
        of the object's ``others`` names ("cake" with "pastry" is the baked cake, not only the
        cake of soap that the tagged corpus counts more often).

        ``own`` is the object's own name when ``name`` is another of its names: then the senses
        in the files of the own name's senses, or kinds of them (the "controller" of a remote is
        the device, not the accountant; the "kid" of a person the child, not the goat), its usual
        ones first (``usual``: a tv's "screen" is no screen door; without it every sense that
        fits, for a shared synset: "flowerpot" and a vase's "pot"); none when no sense fits
        ("animal" of a stuffed animal)."""
        key = (name, own, usual, others)
        hit = self._name_cache.get(key)
        if hit is None:
            hit = self._name_senses(name, own, usual, others)
            if len(self._name_cache) >= 20_000:    # bounded: new names for ever must not grow memory for ever
                self._name_cache.clear()
            self._name_cache[key] = hit
        return hit

    def _name_senses(self, name: str, own: str | None, usual: bool, others: tuple[str, ...]) -> tuple[int, ...]:
        if own and own != name:
            mine = self._own_senses(own, others)
            files = {self.lexname(i) for i in mine}

            def kin(i: int) -> bool:     # a kind of the own name, or the own name a kind of it
                return any(j in self.ancestors(i) or i in self.ancestors(j) for j in mine)

            def filed(i: int) -> bool:
                return self.lexname(i) in files or kin(i)
            pools = ((self.senses(name, dominant=True),) if usual else ()) + (self.senses(name, limit=8),)
            for pool in pools:           # the goblet of a wine glass is the glass, not the chalice (a cup)
                for fits in (kin, filed):
                    out = tuple(i for i in pool if fits(i))
                    if out:
                        return out
            if mine:
                return ()
        out = self.senses(name, dominant=True)
        files = {self.lexname(i) for o in others if o != name for i in self.senses(o, dominant=True)}
        if files:
            out += tuple(i for i in self.senses(name, limit=8) if i not in out and self.lexname(i) in files)
        return out

    def kin_senses(self, senses: tuple[int, ...], own: str, others: tuple[str, ...] = ()) -> bool:
        """Whether some of ``senses`` (another name's of an object) are a kind of a usual sense of
        the object's own name, or it a kind of them, rather than only filed with it ("controller"
        of a remote read as the mechanism is filed with the remote control, no kin of it)."""
        mine = self._own_senses(own, others)
        if not mine:
            return True
        return any(j in self.ancestors(i) or i in self.ancestors(j) or i == j for i in senses for j in mine)

    def _own_senses(self, own: str, others: tuple[str, ...]) -> tuple[int, ...]:
        """The senses of an object's own name, by its head when WordNet lacks the whole name."""
        return self.name_senses(own if self.is_noun(own) else own.rsplit(" ", 1)[-1], others=others)

    def is_proper_name(self, word: str) -> bool:
        """Whether every noun sense of the word is a proper name ("peron": Juan Peron; "dell" is
        also a small valley)."""
        senses = self._nouns.get(word.lower())     # the word itself, not a form ("bunches" is no Bunche)
        return bool(senses) and all(self.is_instance(i) for i in senses)

    def is_instance(self, index: int) -> bool:
        """A proper name (an instance, not a kind: "Warren Burger", "Buffalo" the city)."""
        row = self._rows[index]
        return len(row) > 5 and bool(row[5])

    # --- relations ----------------------------------------------------------------------------
    def wholes(self, noun: str, max_steps: int = 4) -> tuple[str, ...]:
        """What the noun's usual senses are a part of, nearest first, by WordNet's part holonyms
        ("tabletop" -> table, "clock face" -> clock, "hand" -> arm, human), each named by the
        lemmas whose own usual sense it is; a part of the body with no other whole named is a
        person's ("leg": WordNet's body-part file describes the human body), and so is clothing
        ("a red sweater": WordNet's clothing is "designed to be worn on a person's body"), since
        a detector's person is the whole that a scene holds."""
        out: dict[str, None] = {}
        usual = self.senses(noun, dominant=True)
        worn = set(self._nouns.get("clothing", ())[:1])
        body = any(worn & self.ancestors(i).keys() for i in usual)
        frontier = list(usual)
        seen = set(frontier)
        for _ in range(max_steps):
            nxt = []
            for i in frontier:
                body = body or self.lexname(i) == "noun.body"
                row = self._rows[i]
                for h in (row[4] if len(row) > 4 else ()):
                    if h in seen:
                        continue
                    seen.add(h)
                    nxt.append(h)
                    names = self._rows[h][2]
                    for k, lem in enumerate(names):
                        if k == 0 or h in self.senses(lem, dominant=True):
                            out.setdefault(lem, None)
            frontier = nxt
        if body:
            out.setdefault("person", None)
        out.pop(self.noun_lemma(noun) or noun, None)
        return tuple(out)

    def is_part_of(self, part: str, whole: str, max_steps: int = 3) -> bool:
        """Whether some thing sense of ``part``, usual or not, is (within ``max_steps`` part
        holonyms) a part of a usual sense of ``whole`` or of something it is a kind of: the
        "hood" of a car is its bonnet (and no hoodlum), a bike's "wheel" the wheeled vehicle's; a
        part of the body is a person's (as in :meth:`wholes`)."""
        usual = self.senses(whole, dominant=True)
        wholes = {a for i in usual for a in self.ancestors(i)}
        if not wholes:
            return False
        frontier = list(self.senses(part, limit=16))
        if any(self.lexname(i) == "noun.body" for i in frontier) and any(self.lexname(i) == "noun.person" for i in usual):
            return True
        seen = set(frontier)
        for _ in range(max_steps):
            nxt = []
            for i in frontier:
                row = self._rows[i]
                for h in (row[4] if len(row) > 4 else ()):
                    if h in wholes:
                        return True
                    if h not in seen:
                        seen.add(h)
                        nxt.append(h)
            frontier = nxt
        return False

    def ancestors(self, index: int) -> dict[int, int]:
        """Every hypernym (instance hypernyms too) of a synset with its distance; itself at 0."""
        hit = self._ancestors.get(index)
        if hit is not None:
            return hit
        out = {index: 0}
        frontier = [index]
        dist = 0
        while frontier:
            dist += 1
            nxt = []
            for i in frontier:
                for h in self._rows[i][3]:
                    if h not in out:
                        out[h] = dist
                        nxt.append(h)
            frontier = nxt
        if len(self._ancestors) < 50_000:
            self._ancestors[index] = out
        return out

    def depth(self, index: int) -> int:
        """Length of the longest hypernym path up to the root (entity = 0)."""
        d = self._depth.get(index)
        if d is None:
            hyp = self._rows[index][3]
            d = 0 if not hyp else 1 + max(self.depth(h) for h in hyp)
            self._depth[index] = d
        return d

    def synonyms(self, noun: str) -> frozenset[str]:
        """Other lemmas of the noun's thing senses ("sofa" -> couch) whose own usual sense is that
        thing: "machine" is a lemma of car's first sense, but a machine is not usually a car, so
        "car" does not offer a fax machine."""
        lemma = self.noun_lemma(noun)
        out = {lem for i in self.senses(noun, limit=2, dominant=True) for lem in self._rows[i][2]
               if i in self.senses(lem, dominant=True)}
        return frozenset(out - {lemma, noun})

    def is_kind_of(self, noun: str, other: str, max_steps: int | None = None,
                   noun_senses: tuple[int, ...] | None = None, other_senses: tuple[int, ...] | None = None) -> bool:
        """True when a usual thing sense of ``noun`` is (transitively, within ``max_steps``
        hypernym links when given) a kind of a sense of ``other`` ("armchair" of "chair", "man" of
        "person", "urn" of "vase"); False for the same word. At any depth, only the thing senses
        of ``other`` count (a "bird" is never a kind of the kite a person flies, but "kite" names
        no bird either way)."""
        a = self.senses(noun, dominant=True) if noun_senses is None else noun_senses
        b = self.senses(other, things_only=max_steps is None) if other_senses is None else other_senses
        if not a or not b or self.noun_lemma(noun) == self.noun_lemma(other):
            return False
        targets = set(b)
        for i in a:
            anc = self.ancestors(i)
            if any(t in anc and (max_steps is None or anc[t] <= max_steps) for t in targets):
                return True
        return False

    def closeness(self, a: str, b: str) -> float:
        """Wu-Palmer similarity of the closest senses (the usual reading of ``a``, the word said; any
        thing sense of ``b``, a name in the scene): 1.0 the same thing, about 0.9 for siblings such
        as "goat" and "sheep", lower for "cup" and "sofa", 0.0 when either is unknown."""
        sa, sb = self.senses(a, dominant=True), self.senses(b)
        best = 0.0
        for i in sa:
            anc_i = self.ancestors(i)
            for j in sb:
                anc_j = self.ancestors(j)
                common = anc_i.keys() & anc_j.keys()
                if not common:
                    continue
                lcs = max(common, key=self.depth)
                dl = self.depth(lcs) + 1
                score = 2.0 * dl / ((anc_i[lcs] + dl) + (anc_j[lcs] + dl))
                best = max(best, score)
        return best

    def kin(self, a: str, b: str) -> bool:
        """True when two different names are close kinds of one thing (one is a kind of the other, or
        both are kinds of a near parent: "mug" and "cup", "urn" and "vase", "armchair" and "sofa")."""
        if self.noun_lemma(a) == self.noun_lemma(b):
            return False
        return self.is_kind_of(a, b) or self.is_kind_of(b, a) or self.closeness(a, b) >= 0.8

    def hypernyms(self, noun: str) -> tuple[str, ...]:
        """The first lemma of each hypernym of the noun's first thing sense, nearest first."""
        senses = self.senses(noun)
        if not senses:
            return ()
        anc = self.ancestors(senses[0])
        return tuple(self._rows[i][2][0] for i, _ in sorted(anc.items(), key=lambda kv: kv[1]) if i != senses[0])

    def lemmas_of(self, synset_id: str | int) -> tuple[str, ...]:
        """Lemmas of a noun synset from its offset (``4074963``) or WordNet id as ImageNet writes
        it (``"n04074963"``); ``()`` when unknown."""
        i = self.row_of(synset_id)
        return self.lemmas(i) if i is not None else ()

    def row_of(self, synset_id: str | int) -> int | None:
        """The row of a noun synset (what :meth:`senses` gives) from its offset or WordNet id
        (``"n04074963"``); None when unknown."""
        if isinstance(synset_id, str):
            s = synset_id.strip().lower()
            if s.startswith("n"):
                s = s[1:]
            if not s.isdigit():
                return None
            synset_id = int(s)
        if not self._by_offset:
            self._by_offset = {row[0]: i for i, row in enumerate(self._rows)}
        return self._by_offset.get(int(synset_id))
