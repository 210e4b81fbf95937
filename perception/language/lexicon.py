"""Words the project knows: name normalisation, synonyms, hypernyms, colours, sizes, predicates.

Everything here is lexical and instant; embeddings (``dialogue.grounding.similarity``) are only consulted
when the lexicon has no opinion. All lookups take normalised (lower-case, singular) text.
"""
from __future__ import annotations

import functools
import re
from pathlib import Path
from typing import Iterable

from perception.language.vocabulary import fold_text
from perception.language.wordnet_tables import WordNet

__all__ = [
    "everyday_names", "detector_classes", "classes_named", "REGION_NOUNS", "is_known_name", "closest_colour", "closest_object_noun", "kinds_alike", "object_nouns", "normalise_name", "normalise_predicate", "singular", "canonical_colour", "size_group",
    "synonyms_of", "is_generic", "hypernym_covers",
    "COLOURS", "GENERIC_NOUNS",
]

_KEEP_PLURAL = {
    "glasses", "pants", "jeans", "shorts", "scissors", "trousers", "clothes", "sunglasses",
    "goggles", "shades", "headphones", "earphones", "tongs", "pliers", "binoculars", "leggings", "tights",
    "stairs", "news", "dishes_rack", "series", "species", "glass", "grass", "bus", "gas", "lens",
    "canvas", "dress", "cactus", "octopus", "hummus", "boss", "class", "mattress", "compass",
    "iris", "tennis", "chess", "process", "focus", "campus", "virus", "bonus", "status", "lotus",
    "this", "has", "is", "was", "yes", "its", "his", "us", "plus", "thus", "always", "across",
}
_IRREGULAR = {
    "men": "man", "women": "woman", "children": "child", "people": "person", "feet": "foot",
    "teeth": "tooth", "mice": "mouse", "geese": "goose", "knives": "knife", "leaves": "leaf",
    "shelves": "shelf", "wolves": "wolf", "loaves": "loaf", "halves": "half", "scarves": "scarf",
    "wives": "wife", "lives": "life", "calves": "calf", "sheep": "sheep", "fish": "fish",
    "deer": "deer", "oxen": "ox", "dice": "die", "cacti": "cactus", "thieves": "thief",
    "kids": "kid", "guys": "guy", "toys": "toy", "boys": "boy", "keys": "key", "trays": "tray",
    "monkeys": "monkey", "donkeys": "donkey", "turkeys": "turkey", "jerseys": "jersey",
    "tomatoes": "tomato", "potatoes": "potato", "heroes": "hero", "mangoes": "mango",
    "pies": "pie", "ties": "tie", "movies": "movie", "cookies": "cookie", "zombies": "zombie",
    "lies": "lie", "hoodies": "hoodie", "selfies": "selfie", "brownies": "brownie",
    "bookshelves": "bookshelf", "buses": "bus", "glasses": "glasses", "lenses": "lens",
    "dresses": "dress", "vases": "vase", "cases": "case", "bases": "base", "houses": "house",
    "horses": "horse", "noses": "nose", "roses": "rose", "purses": "purse", "nurses": "nurse",
    "blouses": "blouse", "hoses": "hose", "phrases": "phrase", "clothes": "clothes",
    "drawers": "drawer", "papers": "paper",
}


def singular(word: str) -> str:
    """Singular of one English noun; leaves pluralia tantum ("glasses", "pants") alone."""
    w = word.lower()
    if w in _IRREGULAR:
        return _IRREGULAR[w]
    if w in _KEEP_PLURAL or len(w) <= 3 or not w.endswith("s") or w.endswith(("ss", "us", "is")):
        return w
    if w.endswith("ies") and len(w) > 4:
        return w[:-3] + "y"
    if w.endswith(("ches", "shes", "xes", "zes", "sses")):
        return w[:-2]
    if w.endswith("oes") and len(w) > 5:
        return w[:-2]
    return w[:-1]


_SPACE = re.compile(r"[\s_]+")
_STRIP = re.compile(r"[^a-z0-9' \-]")


def normalise_name(text: str) -> str:
    """Lower case, single spaces, no punctuation, last word singular ("Coffee Cups" -> "coffee cup")."""
    t = _SPACE.sub(" ", _STRIP.sub(" ", fold_text(text).replace("_", " "))).strip()
    if not t:
        return ""
    words = t.split(" ")
    words[-1] = singular(words[-1])
    return " ".join(words)


# --- synonyms and hypernyms of object names -----------------------------------------------------
_SYNONYM_SETS = [
    {"sofa", "couch", "settee", "futon", "loveseat"},
    {"man", "guy", "gentleman", "dude", "fellow", "male"}, {"woman", "lady", "female"},
    {"child", "kid"}, {"person", "human", "individual", "someone", "somebody"},
    {"glasses", "sunglasses", "spectacles", "eyeglasses", "shades"},
    {"cup", "mug", "coffee cup", "teacup", "tea cup", "coffee mug"},
    {"glass", "wine glass", "drinking glass", "tumbler"},
    {"laptop", "notebook computer", "laptop computer"},
    {"computer", "pc", "desktop computer"},
    {"tv", "television", "tv set", "telly"},
    {"monitor", "screen", "computer monitor", "display", "computer screen"},
    {"phone", "telephone", "cellphone", "cell phone", "mobile phone", "smartphone", "mobile"},
    {"bike", "bicycle"}, {"motorbike", "motorcycle"}, {"car", "automobile"},
    {"remote", "remote control", "controller", "tv remote", "clicker"},
    {"plant", "potted plant", "houseplant", "pot plant"},
    {"bin", "trash can", "garbage can", "wastebasket", "trash bin", "dustbin"},
    {"rug", "carpet", "mat"}, {"curtain", "drape"}, {"pillow", "cushion"},
    {"lamp", "light", "lamp post", "street light"}, {"picture", "painting", "photo", "poster", "frame"},
    {"bag", "handbag", "purse"}, {"backpack", "rucksack"}, {"bottle", "water bottle", "flask"},
    {"fridge", "refrigerator"}, {"microwave", "microwave oven"}, {"teddy bear", "teddy", "stuffed animal", "doll"},
    {"hat", "cap"}, {"sneaker", "shoe", "trainer"}, {"bowl", "dish"}, {"plate", "dish"},
    {"road", "street"}, {"sidewalk", "pavement"}, {"pen", "pencil", "marker"},
    {"book", "novel", "notebook"}, {"cabinet", "cupboard"}, {"shelf", "bookshelf", "shelves"},
    {"table top", "tabletop"}, {"keyboard", "computer keyboard"}, {"mouse", "computer mouse"},
]
_SYN: dict[str, set[str]] = {}
for _group in _SYNONYM_SETS:
    for _w in _group:
        _SYN.setdefault(_w, set()).update(_group - {_w})

# hypernym -> the names it covers ("the person" covers a man; "the table" covers a desk)
_HYPERNYMS: dict[str, set[str]] = {
    "person": {"man", "woman", "boy", "girl", "guy", "child", "kid", "lady", "gentleman", "people",
               "player", "baby", "adult", "teenager", "human", "skier", "surfer", "skateboarder"},
    "table": {"desk", "dining table", "coffee table", "side table", "kitchen table", "table top", "counter", "nightstand"},
    "seat": {"chair", "sofa", "couch", "bench", "stool", "armchair", "futon"},
    "chair": {"armchair", "office chair", "stool", "seat"},
    "container": {"cup", "mug", "bowl", "glass", "bottle", "box", "jar", "vase", "can", "basket"},
    "dish": {"plate", "bowl", "saucer"},
    "vehicle": {"car", "truck", "bus", "van", "bike", "bicycle", "motorcycle", "work truck", "train"},
    "animal": {"cat", "dog", "bird", "horse", "cow", "sheep", "teddy bear", "bear", "elephant"},
    "device": {"phone", "laptop", "computer", "tv", "monitor", "remote", "keyboard", "mouse", "tablet"},
    "electronics": {"phone", "laptop", "computer", "tv", "monitor", "remote", "keyboard", "mouse"},
    "drink": {"cup", "glass", "bottle", "wine glass", "can"},
    "fruit": {"apple", "banana", "orange", "pear", "grape", "lemon"},
    "furniture": {"table", "chair", "sofa", "couch", "desk", "shelf", "cabinet", "bed", "bench", "drawer"},
    "clothing": {"shirt", "pants", "jacket", "hat", "shoe", "sneaker", "coat", "dress", "jeans", "top"},
    "glass": {"wine glass", "cup", "mug"},
    "screen": {"tv", "monitor", "laptop"},
    "computer": {"laptop", "computer monitor", "computer tower", "cpu"},
    "monitor": {"tv"},
    "mug": {"cup"},
    "light": {"lamp"},
    "bag": {"backpack", "suitcase"},
    "plant": {"tree", "flower"},
    "book": {"books"},
}
GENERIC_NOUNS = frozenset({"thing", "object", "item", "one", "stuff", "something", "it", "that", "this", "ones"})


def kinds_alike(a: str, b: str) -> bool:
    """True when two different names are kinds of one thing ("dog" and "cat" are animals, "mug"
    and "bowl" containers): what a person may have meant when the named one is not there."""
    if a == b:
        return False
    groups = [g for g, members in _HYPERNYMS.items() if g not in ("glass", "mug", "monitor", "light", "book")]
    return any(a in _HYPERNYMS[g] and b in _HYPERNYMS[g] for g in groups)


def synonyms_of(name: str) -> set[str]:
    return _SYN.get(name, set())


def is_generic(name: str) -> bool:
    """True for words that name no kind of object ("thing", "one")."""
    return name in GENERIC_NOUNS


def hypernym_covers(general: str, specific: str, wordnet: WordNet | None) -> bool:
    """True when a person saying ``general`` may mean an object named ``specific`` (``wordnet``:
    WordNet's tables, or None without them)."""
    if general in _HYPERNYMS and specific in _HYPERNYMS[general]:
        return True
    # "the cup" covers "coffee cup", "the table" covers "glass table": the head word matches,
    # unless WordNet knows the compound as a thing of its own ("hot dog" is no dog)
    if " " not in specific or specific.rsplit(" ", 1)[1] != general:
        return False
    wn = wordnet
    if wn is None or not wn.is_noun(specific):
        return True
    heads = set(wn.senses(general, things_only=False, limit=50))   # a kind of one, not one ("dog" a frank)
    return any(d >= 1 and a in heads for i in wn.senses(specific, dominant=True) for a, d in wn.ancestors(i).items())


# --- attributes --------------------------------------------------------------------------------
COLOURS: dict[str, str] = {}
for _canon, _shades in {
    "white": {"white", "cream", "ivory", "off white", "off-white", "beige"},
    "black": {"black", "dark"},
    "gray": {"gray", "grey", "silver", "charcoal", "metallic"},
    "red": {"red", "maroon", "crimson", "burgundy", "scarlet"},
    "orange": {"orange", "amber"},
    "yellow": {"yellow", "gold", "golden", "lemon"},
    "green": {"green", "lime", "olive", "teal"},
    "blue": {"blue", "navy", "turquoise", "cyan", "azure", "light blue", "dark blue"},
    "purple": {"purple", "violet", "lilac", "lavender", "magenta"},
    "pink": {"pink", "rose"},
    "brown": {"brown", "tan", "wooden brown", "chocolate", "bronze"},
}.items():
    for _s in _shades:
        COLOURS[_s] = _canon


def canonical_colour(word: str) -> str | None:
    """The basic colour a word names ("grey" -> "gray"), else None."""
    return COLOURS.get(word)


def _edits(a: str, b: str) -> int:
    """Levenshtein distance, with a swap of two neighbours counted as one edit."""
    prev2: list[int] = []
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            d = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb))
            if i > 1 and j > 1 and ca == b[j - 2] and a[i - 2] == cb:
                d = min(d, prev2[j - 2] + 1)
            cur.append(d)
        prev2, prev = prev, cur
    return prev[-1]


def _closest(word: str, vocabulary: Iterable[str]) -> str | None:
    """The one vocabulary word a misspelling stands for: one edit for words of five letters or
    more, two from eight; None for short words, distant ones, or a tie."""
    if len(word) < 5:
        return None
    allowed = 2 if len(word) >= 8 else 1
    best = sorted((d, c) for c in vocabulary
                  if abs(len(c) - len(word)) <= allowed and (d := _edits(word, c)) <= allowed)
    nearest = [c for d, c in best if d == best[0][0]] if best else []
    # a tie between the forms of one noun is no tie ("scissore": scissor / scissors)
    if nearest and len({_noun_key(c) for c in nearest}) == 1:
        return max(nearest, key=len)      # the longer form: "scissors", the class's own name
    return None


def _noun_key(word: str) -> str:
    w = singular(word)
    return w[:-1] if w.endswith("s") and not w.endswith("ss") else w


def closest_word(word: str, vocabulary: Iterable[str]) -> str | None:
    """The one word of ``vocabulary`` a misspelling stands for (see :func:`closest_object_noun`)."""
    return None if word in vocabulary else _closest(word, vocabulary)


@functools.lru_cache(maxsize=4096)
def closest_colour(word: str) -> str | None:
    """A colour word a misspelling stands for ("lavendar" -> "lavender", "yelow" -> "yellow")."""
    if word in COLOURS:
        return None
    return _closest(word, (c for c in COLOURS if " " not in c and len(c) >= 5))


@functools.lru_cache(maxsize=4096)
def closest_object_noun(word: str) -> str | None:
    """An object noun a misspelling stands for ("umprella" -> "umbrella", "bannanas" -> "banana"),
    from the lexicon's nouns and the detector's classes, or a letter typed twice ("skiis" -> skis);
    None when none is close or two tie."""
    nouns = object_nouns()
    undoubled = {word[:i] + word[i + 1:] for i in range(len(word) - 1) if word[i] == word[i + 1]}
    undoubled = {w for w in undoubled if w in nouns}
    if len(word) >= 5 and len(undoubled) == 1:
        return undoubled.pop()
    vocab = [w for w in nouns if len(w) >= 5]
    return _closest(word, vocab) or _closest(singular(word), vocab)


_SIZE_GROUPS = {
    "big": {"big", "large", "huge", "giant", "tall", "bigger", "biggest", "larger", "largest", "long"},
    "small": {"small", "little", "tiny", "short", "mini", "smaller", "smallest", "miniature"},
}


def size_group(word: str) -> str | None:
    for g, words in _SIZE_GROUPS.items():
        if word in words:
            return g
    return None


# --- predicates (their groups: perception.language.predicates) -------------------------------------------
def normalise_predicate(text: str) -> str:
    """Lower case, single spaces, no punctuation ("ON" -> "on", "Next_To" -> "next to")."""
    return _SPACE.sub(" ", _STRIP.sub(" ", fold_text(text).replace("_", " "))).strip()


# --- what people call a detector's classes -------------------------------------------------------
# COCO class -> the everyday names a person uses for it; a detector's objects carry them as aliases
# (what COCO's annotators put under the class where WordNet files it elsewhere: a scooter or a
# urinal is labelled motorcycle or toilet, a ship boat; product names: a macbook is a laptop)
_EVERYDAY: dict[str, tuple[str, ...]] = {
    "person": ("man", "woman", "boy", "girl", "guy", "lady", "kid", "child", "people", "baby", "gentleman",
               "player", "someone", "human"),
    "couch": ("sofa", "settee"), "dining table": ("table", "desk", "kitchen table", "counter"),
    "tv": ("monitor", "screen", "television", "display"), "cup": ("mug", "glass", "coffee cup", "teacup"),
    "wine glass": ("glass", "goblet"), "cell phone": ("phone", "mobile", "smartphone", "telephone", "iphone"),
    "laptop": ("computer", "notebook", "macbook"), "remote": ("remote control", "controller", "clicker", "wiimote"),
    "potted plant": ("plant", "flower pot", "houseplant", "planter"), "oven": ("stove", "cooker", "range"),
    "refrigerator": ("fridge",), "bottle": ("water bottle", "jar"), "bowl": ("dish",),
    "motorcycle": ("motorbike", "scooter", "bike"), "bicycle": ("bike",), "teddy bear": ("teddy", "bear", "stuffed animal", "toy"),
    "handbag": ("bag", "purse"), "backpack": ("bag", "rucksack"), "suitcase": ("bag", "luggage"),
    "chair": ("seat", "stool"), "bed": ("mattress",), "toilet": ("loo", "urinal"), "sink": ("basin",),
    "book": ("notebook",), "clock": ("watch",), "vase": ("pot",), "donut": ("doughnut",), "sports ball": ("ball",),
    "hot dog": ("hotdog", "sausage"), "car": ("automobile",), "truck": ("lorry",), "airplane": ("plane",), "boat": ("ship", "sailboat"),
    "mouse": ("computer mouse",), "keyboard": ("computer keyboard",), "knife": ("blade",), "spoon": ("teaspoon",),
    "dog": ("puppy",), "cat": ("kitten", "kitty"), "cake": ("pastry",), "scissors": ("scissor",),
}


def everyday_names(class_name: str) -> tuple[str, ...]:
    """The names people use for a detector class ("couch" -> sofa; "person" -> man, woman, ...)."""
    return _EVERYDAY.get(class_name, ())


# words for regions of the picture rather than objects ("the bowl in the top right corner")
REGION_NOUNS = frozenset({"corner", "side", "edge", "end", "back", "front", "middle", "center", "centre",
                          "background", "foreground", "picture", "image", "photo", "top", "bottom", "left", "right",
                          "row", "part", "area", "view", "scene", "frame"})


def is_known_name(name: str) -> bool:
    """True when the lexicon lists this (multiword) name: "remote control", "tv remote", "potted plant"."""
    if not _NAMES:
        _NAMES.update(n for g in _SYNONYM_SETS for n in g)
        _NAMES.update(_HYPERNYMS)
        _NAMES.update(n for ms in _HYPERNYMS.values() for n in ms)
        _NAMES.update(_EVERYDAY)
        _NAMES.update(n for ns in _EVERYDAY.values() for n in ns)
    return name in _NAMES


_NAMES: set[str] = set()


@functools.lru_cache(maxsize=1)
def object_nouns() -> frozenset[str]:
    """Every word this lexicon knows as (part of) an object's name: what a recogniser that heard
    "the couch" or "the bowl" most likely heard right."""
    words: set[str] = set()
    for group in _SYNONYM_SETS:
        for n in group:
            words.update(n.split())
    for general, members in _HYPERNYMS.items():
        words.update(general.split())
        for n in members:
            words.update(n.split())
    for cls, names in _EVERYDAY.items():
        words.update(cls.split())
        for n in names:
            words.update(n.split())
    return frozenset(words | _HOUSEHOLD | _detector_class_words())


def _detector_class_words() -> set[str]:
    return {w for name in detector_classes() for w in name.split()}


@functools.lru_cache(maxsize=4096)
def classes_named(word: str) -> frozenset[str]:
    """The detector classes a word is the name or an everyday name of ("bear": bear and teddy bear)."""
    w = normalise_name(word)
    return frozenset(c for c in detector_classes() if w == c or w in _EVERYDAY.get(c, ()))


@functools.lru_cache(maxsize=1)
def detector_classes() -> frozenset[str]:
    """The detector's class names ("person", "potted plant", "bird"), from the shipped model's list."""
    path = Path(__file__).resolve().parents[1] / "models" / "coco_classes.txt"
    try:
        return frozenset(n for n in (line.strip().lower() for line in path.read_text(encoding="utf-8").splitlines()) if n)
    except OSError:
        return frozenset()


_HOUSEHOLD = frozenset("""cable cord wire charger plug ball toy box tray pan pot kettle jar can basket towel napkin spoon
fork knife candle vase clock key keys wallet pen pencil paper bin bucket brush comb soap sponge tissue blanket sheet
lid cap bowl plate saucer glass mug cup bottle tablet ipad camera speaker headphones lamp light switch door window
drawer handle hook hanger shoe sock hat scarf glove umbrella bag backpack purse suitcase phone remote mouse keyboard
monitor screen laptop computer printer router book magazine notebook folder envelope box card frame mirror picture
painting poster plant flower apple banana orange lemon bread cake cookie sandwich pizza carrot tomato onion egg cheese
milk juice water wine beer coffee tea chair table desk sofa couch bed pillow cushion shelf cabinet fridge oven stove
sink toilet bathtub shower rug carpet curtain""".split())
