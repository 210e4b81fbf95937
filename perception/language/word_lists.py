"""Word lists of the rule-based language scene graph parser (:mod:`perception.language.parser`).

The lists are data: ``perception/language/data/*.tsv`` (see :mod:`perception.language.data_files`
for the columns), read once when this module is imported.

Hand-written closed classes (determiners, prepositions, auxiliaries), a list of common adjectives
and verbs of scene descriptions, and the multiword phrases read as one token. Open classes are
only hints: a word no list knows is read as a noun. What is built from other modules' words is
built here: the colour words of :mod:`perception.language.lexicon` are adjectives, the command
verbs and ordinals of :mod:`perception.language.vocabulary` are command prefixes and ordinals.
The tagger that reads them is :mod:`perception.language.tagger`.
"""
from __future__ import annotations

from perception.language.data_files import read_rows
from perception.language.lexicon import COLOURS
from perception.language.vocabulary import COMMAND_VERBS, NOUN_LIKE_VERBS
from perception.language.vocabulary import ORDINALS as COUNTED_ORDINALS

__all__ = [
    "COMMAND_PREFIXES", "TRAILING_WORDS", "DETERMINERS", "NUMBERS", "ORDINALS", "AUXILIARIES",
    "RELATIVES", "CONJUNCTIONS", "NEGATIONS", "PRONOUNS", "SPEAKER", "ADVERBS", "SUBJECTS", "MODALS", "QUANTITY_NOUNS",
    "PORTION_NOUNS", "CONTAINER_NOUNS", "PREPOSITIONS", "PREPOSITIONS_TEXT", "POSITION_PHRASES",
    "FROM_PHRASES", "REFERENCE_PHRASES", "POSITION_WORDS", "SIDE_WORDS", "OPPOSITE_KIND",
    "COMPOUND_NOUNS", "MATERIALS", "ADJECTIVES", "ADJECTIVE_SUFFIXES", "Y_NOUNS", "PLACE_NOUNS",
    "COLOUR_SHADES", "COLOUR_FILLERS", "COMPOUND_PARTICIPLES", "NOUNY_ADJECTIVES", "HARD_VERBS",
    "PLAIN_VERBS", "PLAIN_HARD_VERBS", "ING_NOUNS", "ED_NOUNS", "CLOSED_CLASSES", "TAG_PRECEDENCE",
    "KNOWN_WORDS",
]

_CLOSED = read_rows("closed_classes")
_COMMANDS = read_rows("commands")
_POSITIONS = read_rows("positions")
_NOUNS = read_rows("nouns")
_ADJECTIVES = read_rows("adjectives")
_VERBS = read_rows("verbs")


def _words(table: dict, name: str) -> frozenset[str]:
    return frozenset(e for e, _, _ in table[name])


def _mapping(table: dict, name: str) -> dict[str, str]:
    return {e: v for e, v, _ in table[name]}


def _longest_first(phrases) -> tuple[tuple[str, ...], ...]:
    return tuple(sorted((tuple(p.split()) for p in phrases), key=len, reverse=True))


# --- command prefixes and politeness (stripped from the start; longest phrase first) -----------
COMMAND_PREFIXES: tuple[tuple[str, ...], ...] = _longest_first(
    [e for e, _, _ in _COMMANDS["COMMAND_PREFIXES"]] + [v for v in COMMAND_VERBS if v not in NOUN_LIKE_VERBS])
TRAILING_WORDS: tuple[tuple[str, ...], ...] = _longest_first(e for e, _, _ in _COMMANDS["TRAILING_WORDS"])

# --- closed classes ------------------------------------------------------------------------------
DETERMINERS = _words(_CLOSED, "DETERMINERS")
NUMBERS = _words(_CLOSED, "NUMBERS")
AUXILIARIES = _words(_CLOSED, "AUXILIARIES")
RELATIVES = _words(_CLOSED, "RELATIVES")
CONJUNCTIONS = _words(_CLOSED, "CONJUNCTIONS")
NEGATIONS = _words(_CLOSED, "NEGATIONS")
PRONOUNS = _words(_CLOSED, "PRONOUNS")
SPEAKER = _words(_CLOSED, "SPEAKER")
ADVERBS = _words(_CLOSED, "ADVERBS")
# "we need the red cup", "then i can drawer": a leading subject and the modal or verb words after it
SUBJECTS = _words(_CLOSED, "SUBJECTS")
MODALS = _words(_CLOSED, "MODALS")
ORDINALS: dict[str, int] = {**COUNTED_ORDINALS, **{e: int(v) for e, v, _ in _POSITIONS["ORDINALS"]}}

# --- nouns ---------------------------------------------------------------------------------------
# "a bunch of birds" is the birds, "a slice of pizza" the pizza: these heads give way to the noun after "of"
QUANTITY_NOUNS = _words(_NOUNS, "QUANTITY_NOUNS")
# "the sandwich piece", "orange slices": a portion noun after a noun names a portion of that thing
PORTION_NOUNS = _words(_NOUNS, "PORTION_NOUNS")
# "a cup of coffee" keeps ``of``; other "X of Y" read as Y having X ("the seat of the toilet")
CONTAINER_NOUNS = _words(_NOUNS, "CONTAINER_NOUNS")
# "at the base of the tree": a preposition, "the", one of these and "of" make one predicate
PLACE_NOUNS = _words(_NOUNS, "PLACE_NOUNS")
# nouns that must stay one name even though a word list knows their first word ("hot dog")
COMPOUND_NOUNS = frozenset(tuple(e.split()) for e, _, _ in _NOUNS["COMPOUND_NOUNS"])
# words that read as material attributes when they modify another noun ("glass table" ->
# table[glass]); as the last word they are the head ("the wine glass", "the glass").
MATERIALS = _words(_NOUNS, "MATERIALS")
# words that are adjectives before a noun but nouns as the head ("the orange", "the glass")
NOUNY_ADJECTIVES = _words(_NOUNS, "NOUNY_ADJECTIVES")
# nouns ending like a participle (-ing, -ed) or a -y adjective: exceptions to those suffix rules
ING_NOUNS = _words(_NOUNS, "ING_NOUNS")
ED_NOUNS = _words(_NOUNS, "ED_NOUNS")
Y_NOUNS = _words(_NOUNS, "Y_NOUNS")

# --- prepositions: the predicate text to emit for each surface phrase --------------------------
PREPOSITIONS: dict[tuple[str, ...], str] = {tuple(e.split()): v for e, v, _ in read_rows("prepositions")["PREPOSITIONS"]}
PREPOSITIONS_TEXT = frozenset(w for k in PREPOSITIONS for w in k) - {"the"}

# --- positionals ---------------------------------------------------------------------------------
# phrases -> positional kind; "from the left" counts from that side; "closest to the lamp" has a reference
POSITION_PHRASES: dict[tuple[str, ...], str] = {tuple(e.split()): v for e, v, _ in _POSITIONS["POSITION_PHRASES"]}
FROM_PHRASES: dict[tuple[str, ...], str] = {tuple(e.split()): v for e, v, _ in _POSITIONS["FROM_PHRASES"]}
REFERENCE_PHRASES: dict[tuple[str, ...], str] = {tuple(e.split()): v for e, v, _ in _POSITIONS["REFERENCE_PHRASES"]}
# one-word positionals (superlatives and side words inside a noun phrase)
POSITION_WORDS: dict[str, str] = _mapping(_POSITIONS, "POSITION_WORDS")
SIDE_WORDS = _words(_POSITIONS, "SIDE_WORDS")
OPPOSITE_KIND: dict[str, str] = _mapping(_POSITIONS, "OPPOSITE_KIND")

# --- adjectives (hints; see the tagger for suffix rules) -----------------------------------------
ADJECTIVES = frozenset({w for w in COLOURS if " " not in w} | _words(_ADJECTIVES, "ADJECTIVES"))
ADJECTIVE_SUFFIXES = tuple(e for e, _, _ in _ADJECTIVES["ADJECTIVE_SUFFIXES"])
COLOUR_SHADES = _words(_ADJECTIVES, "COLOUR_SHADES")
# "green color chair", "white coloured mug": after a colour these say nothing more
COLOUR_FILLERS = _words(_ADJECTIVES, "COLOUR_FILLERS")
# the second half of a compound adjective after a noun: "heart shaped purse", "gray haired man"
COMPOUND_PARTICIPLES = _words(_ADJECTIVES, "COMPOUND_PARTICIPLES")

# --- verbs ---------------------------------------------------------------------------------------
# always verbs wherever they stand
HARD_VERBS = _words(_VERBS, "HARD_VERBS")
# plain forms that are verbs only after a plural subject ("people sit"), else nouns ("night stand")
PLAIN_VERBS = _words(_VERBS, "PLAIN_VERBS")
# plain verb forms that also end a noun compound ("tv stand", "coat hang"): not -s, -ing, -ed, irregular past
PLAIN_HARD_VERBS = frozenset(w for w in HARD_VERBS if not w.endswith(("s", "ing", "ed"))
                             and w not in _words(_VERBS, "IRREGULAR_PAST"))


# The lists in the order the tagger's ``_tag_word`` consults them. A word sits in one of them at
# most (tests/test_parser.py checks it): were it in two, the order would silently decide and the
# later entry would never be read. ING_NOUNS, ED_NOUNS and Y_NOUNS are exceptions to suffix rules
# that only apply to words in none of the lists before them.
CLOSED_CLASSES: tuple[tuple[str, frozenset[str]], ...] = (
    ("DET", DETERMINERS), ("NUM", NUMBERS), ("AUX", AUXILIARIES), ("REL", RELATIVES), ("CONJ", CONJUNCTIONS),
    ("NEG", NEGATIONS), ("PRON", PRONOUNS), ("ME", SPEAKER), ("ADV", ADVERBS))
_SPECIAL_WORDS = frozenset({"'s", "that", "which", "one", "ones"})
TAG_PRECEDENCE: tuple[tuple[str, frozenset[str]], ...] = (
    ("special", _SPECIAL_WORDS), ("SIDE_WORDS", SIDE_WORDS),
    ("POSITION_WORDS", frozenset(POSITION_WORDS) - SIDE_WORDS), ("ORDINALS", frozenset(ORDINALS)),
    *CLOSED_CLASSES, ("HARD_VERBS", HARD_VERBS), ("PLAIN_VERBS", PLAIN_VERBS), ("ADJECTIVES", ADJECTIVES),
    ("ING_NOUNS", ING_NOUNS), ("ED_NOUNS", ED_NOUNS), ("Y_NOUNS", Y_NOUNS))

# every word some list above knows (the tagger and perception.language.spelling read it)
KNOWN_WORDS = frozenset(DETERMINERS | NUMBERS | AUXILIARIES | RELATIVES | CONJUNCTIONS | NEGATIONS | PRONOUNS
                        | SPEAKER | ADVERBS | ADJECTIVES | HARD_VERBS | PLAIN_VERBS | PREPOSITIONS_TEXT)
