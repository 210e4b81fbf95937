"""Word lists and word tagging for the rule-based language scene graph parser (:mod:`perception.parser`).

Hand-written closed classes (determiners, prepositions, auxiliaries), a list of common adjectives
and verbs of scene descriptions, and the multiword phrases read as one token. Open classes are
only hints: a word no list knows is read as a noun. At the end: :func:`split_words`,
:func:`strip_command` and :func:`tag`, which turn text into tagged tokens (:class:`Tok`).
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from .lexicon import COLOURS, canonical_colour, closest_colour, closest_object_noun, closest_word, object_nouns
from .vocabulary import COMMAND_VERBS, NOUN_LIKE_VERBS, ORDINALS as _ORDINALS, fold_text

# --- command prefixes and politeness (stripped from the start; longest phrase first) -----------
COMMAND_PREFIXES: tuple[tuple[str, ...], ...] = tuple(sorted((tuple(p.split()) for p in (
    "hey", "hi", "hello", "ok", "okay", "robot", "please", "kindly", "now", "and", "so", "um", "uh",
    "erm", "yes", "yeah", "yep", "no", "nope", "not", "i mean", "i meant", "actually", "then", "just",
    "can you", "could you", "would you", "will you", "can you please", "you", "to", "me",
    "can i have", "could i have", "may i have", "can i get", "could i get", "i want", "i would like",
    "i'd like", "i need", "i want you to", "i would like you to", "i'd like you to", "i need you to",
    "i'm looking for", "i am looking for", "look for", "search for", "go get", "go and get",
    "give me", "bring me", "hand me", "pass me", "get me", "fetch me", "grab me", "find me",
    "show me", "tell me", "pick up", "point to", "point at", "point out",
    *(v for v in COMMAND_VERBS if v not in NOUN_LIKE_VERBS),
    "where is", "where are", "where's", "which is", "what is", "it is", "it's", "that's",
    "this is", "there is", "there are", "there's", "here is", "here's", "is", "are", "it was",
    "i see", "do you see", "can you see",
    "go to", "go over to", "move to", "drive to", "walk to", "head to", "navigate to", "come to",
    "look at", "turn to", "face", "approach", "touch", "push", "open", "check",
)), key=len, reverse=True))
TRAILING_WORDS: tuple[tuple[str, ...], ...] = tuple(sorted((tuple(p.split()) for p in (
    "please", "thanks", "thank you", "for me", "now", "right now", "over there", "there", "up",
    "too", "as well", "again", "okay", "ok",
)), key=len, reverse=True))

DETERMINERS = frozenset(
    "the a an this these those my your his her their its our some any another each every all both "
    "several many few such what whose other various".split())
NUMBERS = frozenset(
    "two three four five six seven eight nine ten eleven twelve twenty dozen couple".split())
ORDINALS: dict[str, int] = {**_ORDINALS, "last": -1}
AUXILIARIES = frozenset("is are was were be been being am do does did can could will would".split())
RELATIVES = frozenset("who where".split())
CONJUNCTIONS = frozenset("and or but while nor".split())
NEGATIONS = frozenset("not never no".split())
PRONOUNS = frozenset("it them they itself".split())
SPEAKER = frozenset("me us you i myself".split())
ADVERBS = frozenset(
    "very really quite slightly partly mostly fully almost just also still too so rather fairly "
    "somewhat extremely completely partially totally mainly directly currently out away "
    "together apart here alone outdoors indoors upstairs downstairs".split())
# "a bunch of birds" is the birds: these heads give way to the noun after "of"
QUANTITY_NOUNS = frozenset(
    "bunch group pair couple lot lots herd flock row pile stack set bits bit number variety kind "
    "type sort collection cluster crowd bundle handful series array assortment team swarm "
    "most rest plenty dozen alot mound "
    # portions and parts of a thing: "a slice of pizza", "the back of the chair" mean the thing
    "slice piece half portion chunk bite part back front side edge end corner rear".split())
# "the sandwich piece", "orange slices": a portion noun after a noun names a portion of that thing
PORTION_NOUNS = frozenset("slice piece half portion chunk bit wedge quarter section".split())
# "a cup of coffee" keeps ``of``; other "X of Y" read as Y having X ("the seat of the toilet")
CONTAINER_NOUNS = frozenset(
    "cup glass bowl bottle plate box jar bag basket can mug pot pan tray bucket carton pack packet "
    "bunch vase sack jug pitcher container".split())

# --- prepositions: the predicate text to emit for each surface phrase --------------------------
_PREP_SINGLE = (
    "on in at by with near behind under above below beneath underneath beside against inside "
    "outside over between among around across along alongside atop onto into upon within through "
    "past toward towards from to of for about throughout off down up via beyond amid opposite "
    "without like before after")
_PREP_MULTI = {
    "next to": "next to", "close to": "close to", "near to": "near to", "in front of": "in front of",
    "in the front of": "in front of", "in back of": "in back of", "on top of": "on top of",
    "on the top of": "on top of", "to the left of": "to the left of", "to the right of": "to the right of",
    "on the left of": "on the left of", "on the right of": "on the right of", "left of": "left of",
    "right of": "right of", "at the left of": "on the left of", "at the right of": "on the right of",
    "on the left side of": "on the left side of", "on the right side of": "on the right side of",
    "on the side of": "on the side of", "on side of": "on side of", "inside of": "inside of",
    "outside of": "outside of", "in between": "between", "on the edge of": "on the edge of",
    "on edge of": "on edge of", "at the edge of": "at the edge of", "in the corner of": "in corner of",
    "in corner of": "in corner of", "at the corner of": "at corner of", "on the corner of": "on corner of",
    "in the middle of": "in the middle of", "in middle of": "in the middle of",
    "in the center of": "in the center of", "in the centre of": "in the center of",
    "at the top of": "at the top of", "at the bottom of": "at the bottom of",
    "on the bottom of": "on the bottom of", "at the end of": "at the end of", "on the back of": "on back of",
    "on back of": "on back of", "on the front of": "on front of", "on front of": "on front of",
    "in the back of": "in back of", "out of": "out of", "away from": "away from", "up against": "against",
    "adjacent to": "adjacent to", "ahead of": "ahead of", "on the other side of": "on other side of",
    "across from": "across from", "all over": "all over", "because of": "because of",
    "full of": "full of", "made of": "made of", "in the shape of": "in shape of",
}
PREPOSITIONS: dict[tuple[str, ...], str] = {(w,): w for w in _PREP_SINGLE.split()}
PREPOSITIONS.update({tuple(k.split()): v for k, v in _PREP_MULTI.items()})
PREPOSITIONS_TEXT = frozenset(w for k in PREPOSITIONS for w in k) - {"the"}

# positional phrases: surface -> (kind, is_from) ; "from the left" counts from that side
_POS_PHRASES = {
    "leftmost": ("on the left", "to the left", "at the left", "on the far left", "to the far left",
                 "at the far left", "far left", "on the left side", "on the left hand side",
                 "on your left", "on my left", "on the left-hand side", "left side"),
    "rightmost": ("on the right", "to the right", "at the right", "on the far right", "to the far right",
                  "at the far right", "far right", "on the right side", "on the right hand side",
                  "on your right", "on my right", "on the right-hand side", "right side"),
    "top": ("at the top", "on top", "on the top", "at top", "up top", "up high"),
    "bottom": ("at the bottom", "on the bottom", "at bottom", "down low", "underneath it all"),
    "middle": ("in the middle", "in the center", "in the centre", "at the center", "at the centre",
               "in middle", "in center", "in between them", "in the very middle"),
    "farthest": ("in the back", "at the back", "in the rear", "at the rear", "in back", "in the background",
                 "further away", "farther away", "further down", "farther down", "further back", "farther back",
                 "further along", "in the distance"),
    "closest": ("in the front", "at the front", "in front", "in the foreground", "up front"),
}
POSITION_PHRASES: dict[tuple[str, ...], str] = {
    tuple(p.split()): k for k, ps in _POS_PHRASES.items() for p in ps}
FROM_PHRASES: dict[tuple[str, ...], str] = {}
for _side, _kind in (("left", "leftmost"), ("right", "rightmost"), ("top", "top"), ("bottom", "bottom")):
    for _p in (f"from the {_side}", f"from {_side}", f"to the {_side}" if _side in ("top", "bottom") else ""):
        if _p:
            FROM_PHRASES[tuple(_p.split())] = _kind
# a positional with a reference object: "closest to the lamp", "farthest from the door"
REFERENCE_PHRASES: dict[tuple[str, ...], str] = {
    tuple(p.split()): k for k, ps in {
        "closest": ("closest to", "nearest to", "closer to", "nearer to", "the closest to", "the nearest to"),
        "farthest": ("farthest from", "furthest from", "farthest away from", "furthest away from",
                     "the farthest from", "the furthest from", "farther from", "further from"),
    }.items() for p in ps}
# one-word positionals (superlatives and side words inside a noun phrase)
POSITION_WORDS: dict[str, str] = {
    "leftmost": "leftmost", "left-most": "leftmost", "rightmost": "rightmost", "right-most": "rightmost",
    "topmost": "top", "uppermost": "top", "highest": "top", "top-most": "top",
    "bottommost": "bottom", "lowest": "bottom", "lowermost": "bottom",
    "middle": "middle", "center": "middle", "centre": "middle", "central": "middle", "centermost": "middle",
    "biggest": "biggest", "largest": "biggest", "tallest": "biggest", "hugest": "biggest",
    "smallest": "smallest", "tiniest": "smallest", "littlest": "smallest", "shortest": "smallest",
    "closest": "closest", "nearest": "closest", "farthest": "farthest", "furthest": "farthest",
    "left": "leftmost", "right": "rightmost", "top": "top", "bottom": "bottom", "upper": "top",
    "lower": "bottom",
}
SIDE_WORDS = frozenset({"left", "right", "top", "bottom", "middle", "center", "centre", "upper", "lower"})
OPPOSITE_KIND = {"leftmost": "rightmost", "rightmost": "leftmost", "top": "bottom", "bottom": "top"}

# --- nouns that must stay one name even though a word list knows their first word --------------
COMPOUND_NOUNS = frozenset(tuple(c.split()) for c in (
    "teddy bear", "remote control", "parking meter", "parking lot", "hot dog", "cell phone",
    "ice cream", "fire hydrant", "stop sign", "traffic light", "living room", "dining table",
    "dining room", "swimming pool", "cutting board", "chopping board", "ironing board",
    "washing machine", "sleeping bag", "shopping bag", "walking stick", "orange juice",
    "paper towel", "coffee table", "baseball bat", "light bulb", "light switch", "light pole",
    "street light", "tank top", "potted plant", "stuffed animal", "french fries", "french fry",
    "sliding door", "front door", "back door", "wine glass", "water bottle",
    "tv remote", "coffee cup", "coffee mug", "white board", "black board",
    "high chair", "hard drive", "running shoe", "tennis court", "tennis racket",
))

# words that read as material attributes when they modify another noun ("glass table" ->
# table[glass]); as the last word they are the head ("the wine glass", "the glass").
MATERIALS = frozenset(
    "glass metal wood wooden plastic leather paper stone brick steel iron ceramic porcelain marble "
    "concrete cement cotton wool woolen denim silk wicker bamboo rubber chrome cardboard straw tin "
    "silver gold aluminum aluminium granite tile asphalt wire lace velvet fur clay copper brass "
    "canvas plaid stainless".split())

# --- adjectives (hints; see parser for suffix rules) ------------------------------------------
ADJECTIVES = frozenset(set(w for w in COLOURS if " " not in w) | set(
    "big large small little tiny huge giant tall short long wide narrow thick thin fat high low deep "
    "shallow heavy old new young modern ancient antique vintage open closed empty full clean dirty "
    "wet dry hot cold warm cool fresh ripe raw round square rectangular circular oval triangular "
    "flat curved straight curly pointy pointed sharp soft hard smooth rough shiny dull bright "
    "pale clear transparent plain fancy pretty beautiful ugly cute nice good bad happy sad striped "
    "checkered checked plaid spotted dotted patterned floral colorful colourful multicolored "
    "multicoloured blond blonde bald bearded male female adult leafy grassy sandy snowy rocky cloudy "
    "sunny rainy foggy hazy muddy dusty fluffy furry hairy wooden electric electronic "
    "digital same different double single extra main front inner outer "
    "far distant wild indoor outdoor public private busy crowded lit calm bare leafless dead "
    "alive broken cracked torn rusty rusted frozen melted burnt burned whole half partial "
    "individual enormous massive mini skinny slim elderly older younger gigantic miniature medium "
    "professional commercial neon glossy matte tinted fake real abstract decorative ornate shut "
    "portable visible healthy delicious tasty sweet sour spicy khaki reflective "
    "overcast cloudless stainless american roman asian chinese japanese french "
    "italian english british tiled paved strawberry vanilla cheesy sliced "
    "toasted grilled baked chopped cooked fried boiled steamed roasted frosted glazed iced "
    "glass-like light-colored dark-colored sleeveless long-sleeved short-sleeved copper "
    "lemon-colored cozy comfy fuzzy wavy spiky bumpy shady grainy icy messy "
    "windy stormy bushy woody curvy sturdy lush dense sparse tidy neat pristine shabby "
    "soggy crispy crunchy juicy creamy plush padded upright vertical horizontal diagonal "
    "sideways tilted slanted unripe overripe rotten stale stuffed "
    "cushioned gloomy sunlit shaded shadowy blurry blurred faded light-blue dark-blue "
    "asleep awake awful lovely friendly silly early jolly hilly chilly woolly "
    "orderly".split()))
ADJECTIVE_SUFFIXES = ("ful", "ous", "less", "ish", "ible", "ical", "esque")
# -y words that are nouns (other consonant + y words of five letters or more read as adjectives)
Y_NOUNS = frozenset(
    "party county duty beauty candy teddy daddy buddy caddy paddy study tummy mummy dummy puppy "
    "poppy guppy bunny penny granny nanny pansy daisy remedy comedy canopy balcony colony trophy "
    "galaxy gravy enemy economy academy family kitty mommy hobby lobby tabby puppy sentry pantry "
    "entry country gantry poultry pastry laundry jetty potty patty sundry lorry pygmy"
    " cherry berry worry lady baby body city".split())
# "at the base of the tree": a preposition, "the", one of these and "of" make one predicate
PLACE_NOUNS = frozenset(
    "base edge end side top bottom front back middle center centre corner rear foot tip surface "
    "inside outside rim head".split())
COLOUR_SHADES = frozenset("light dark bright pale deep pastel neon dull off".split())
# "green color chair", "white coloured mug": after a colour these say nothing more
COLOUR_FILLERS = frozenset("color colour colored coloured".split())
# the second half of a compound adjective after a noun: "heart shaped purse", "gray haired man"
COMPOUND_PARTICIPLES = frozenset(
    "shaped haired colored coloured dotted striped themed topped handled legged eyed sided sleeved "
    "framed faced looking tipped lined patterned rimmed capped tiled paneled panelled".split())
# words that are adjectives before a noun but nouns as the head ("the orange", "the glass")
NOUNY_ADJECTIVES = frozenset("orange lime lemon olive cream gold silver chocolate glass metal "
                             "plastic wood paper stone brick steel iron marble tile wire "
                             "canvas light front back adult male female".split())

# --- verbs ---------------------------------------------------------------------------------------
# always verbs wherever they stand
HARD_VERBS = frozenset(
    "has have had having wears wearing holds contains carries eats rides sits stands lies lays "
    "hangs looks watches plays makes uses shows grows surrounds supports leans throws catches "
    "swings pulls pushes drives flies walks reads touches hits kicks fills sells says belongs "
    "runs jumps crosses enters adorns reflects casts overlooks resembles rests sleeps swims waits "
    "travels goes comes sit stand lie hang lean surround adorn overlook resemble belong contain "
    "carry wear hold eat ride grow enter drink drinks bites chews sniffs smells grazes graze "
    "approaches approach guards covers decorates decorate displays features faces attached "
    "tied parked covered filled made held worn hung laid shown grown seen drawn written thrown "
    "stuck sold kept surrounded sat stood set painted mounted placed stacked piled "
    "sitting standing lying laying hanging holding eating riding looking watching "
    "playing using showing growing leaning throwing catching swinging pulling pushing driving "
    "flying walking reading touching hitting kicking filling selling running jumping crossing "
    "entering adorning reflecting casting overlooking resting sleeping swimming waiting "
    "travelling traveling going coming drinking biting chewing sniffing grazing approaching "
    "guarding covering decorating displaying facing containing carrying".split())
# plain forms that are verbs only after a plural subject ("people sit"), else nouns ("night stand")
PLAIN_VERBS = frozenset(
    "look watch play make use show cover support face throw catch swing pull push drive fly walk "
    "read touch hit kick fill sell say run jump cross reflect cast rest sleep swim wait travel go "
    "come bite chew sniff smell guard display feature line stare point".split())
# words ending in -ing or -ed that are nouns, not participles
ING_NOUNS = frozenset(
    "building ceiling clothing painting railing ring king thing string wing evening morning "
    "sibling awning icing frosting stuffing topping lighting siding parking bedding "
    "pudding dumpling wedding earring spring sling landing opening marking carving "
    "drawing writing ping darling stocking legging netting padding piping lettering clearing "
    "dressing seasoning seating flooring paneling panelling tiling molding moulding "
    "trimming handwriting outing bling sapling duckling seedling offering housing mooring "
    "fencing roofing plating something nothing anything everything pig sing wring "
    "ling bring sterling shilling inning herring viking cling fling sting "
    "thong gong strong song wrong among during bing".split())
ED_NOUNS = frozenset(
    "bed shed sled seed weed reed bread thread speed steed need breed hundred feed shred "
    "bobsled embed sacred naked wicked creed greed tweed flatbed seabed hotbed sunbed "
    "roadbed riverbed flowerbed".split())


# The lists in the order :func:`_tag_word` consults them. A word sits in one of them at most
# (tests/test_parser.py checks it): were it in two, the order would silently decide and the later
# entry would never be read. ING_NOUNS, ED_NOUNS and Y_NOUNS are exceptions to suffix rules that
# only apply to words in none of the lists before them.
CLOSED_CLASSES: tuple[tuple[str, frozenset[str]], ...] = (
    ("DET", DETERMINERS), ("NUM", NUMBERS), ("AUX", AUXILIARIES), ("REL", RELATIVES), ("CONJ", CONJUNCTIONS),
    ("NEG", NEGATIONS), ("PRON", PRONOUNS), ("ME", SPEAKER), ("ADV", ADVERBS))
_SPECIAL_WORDS = frozenset({"'s", "that", "which", "one", "ones"})
TAG_PRECEDENCE: tuple[tuple[str, frozenset[str]], ...] = (
    ("special", _SPECIAL_WORDS), ("SIDE_WORDS", SIDE_WORDS),
    ("POSITION_WORDS", frozenset(POSITION_WORDS) - SIDE_WORDS), ("ORDINALS", frozenset(ORDINALS)),
    *CLOSED_CLASSES, ("HARD_VERBS", HARD_VERBS), ("PLAIN_VERBS", PLAIN_VERBS), ("ADJECTIVES", ADJECTIVES),
    ("ING_NOUNS", ING_NOUNS), ("ED_NOUNS", ED_NOUNS), ("Y_NOUNS", Y_NOUNS))


# === tokenising and tagging (used by perception.parser) ========================================

_MAX_WORDS = 200
_CLEAN = re.compile(r"[^a-z0-9' ]+")   # hyphens too: speech has none ("t-shirt" == "t shirt")
_MOST = re.compile(r"\b(left|right|top|bottom) most\b")
_AND_OR = re.compile(r"\band\s+or\b")
_SPACED_S = re.compile(r"\s*'\s+s\b")
_IS_AFTER = frozenset("it that there here where what who which this he she".split())
_RUN_ON_IS = frozenset("thats theres heres whats wheres whos".split())   # "that's" written without the apostrophe
NP_INSIDE = frozenset({"DET", "ADJ", "NUM", "ORD", "POSW", "POSS"})
_NOUNISH = frozenset({"NOUN", "ADJ", "ONE", "POSW", "ING", "ED", "VERBC", "SIDE", "ORD"})


@dataclass(frozen=True)
class Tok:
    """One tagged token; ``kind`` is NOUN, ADJ, DET, NUM, ORD, POSW, PREP, POS, DIR, REF, VERB, AUX, REL, CONJ,
    NEG, PRON, ME, POSS or ADV."""

    kind: str
    text: str
    extra: str = ""      # positional kind, or predicate text of a preposition
    rank: int = 1


# --- words -------------------------------------------------------------------------------------
def split_words(text: str) -> list[str]:
    from . import spelling

    t = fold_text(text).replace("\u2019", "'").replace("n't", " not")  # "ｃｕｐ", "cüp" -> "cup"
    t = _SPACED_S.sub("'s", t)            # "a person ' s hand" (tokenised text) -> "person's"
    t = _CLEAN.sub(" ", t.replace(",", " ").replace(".", " "))
    t = _MOST.sub(r"\1most", t)           # "left-most", "left most" -> "leftmost"
    t = _AND_OR.sub("or", t)              # "dark brown and / or black"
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
        if w in _RUN_ON_IS:         # "tv screen thats on top of a dresser"
            out.extend((w[:-1], "is"))
            continue
        w = w.replace("'", "")
        out.extend(spelling.missed_space(w))      # "sandwich inthe front", "a personholding a kite"
        if len(out) >= _MAX_WORDS:
            break
    return spelling.phrasal_participles(spelling.hyphenated_adjectives(out))


def _match(words: list[str], i: int, table: dict, longest: int = 6):
    for n in range(min(longest, len(words) - i), 0, -1):
        key = tuple(words[i:i + n])
        if key in table:
            return n, table[key]
    return 0, None


_SUBJECTS = frozenset("i we you they he she".split())
_MODALS = frozenset("can could will would shall should need needs want wants like see know think have has got get "
                    "'d 'll do did must may might just really".split())


def _drop_speaker_clause(words: list[str]) -> list[str]:
    """ "we need the red cup", "then i can drawer" (a recogniser's words): a leading pronoun and
    its verbs are not the object; keep from the first determiner within four words, else drop
    the pronoun and any modal or verb words after it."""
    if not words or words[0] not in _SUBJECTS:
        return words
    for k in range(1, min(5, len(words))):
        if words[k] in DETERMINERS:
            return words[k:]
    k = 1
    while k < len(words) and words[k] in _MODALS:
        k += 1
    return words[k:] if k < len(words) else words


def strip_command(words: list[str]) -> list[str]:
    changed = True
    while changed and words:
        changed = False
        shorter = _drop_speaker_clause(words)
        if shorter is not words:
            words, changed = shorter, True
            continue
        for p in COMMAND_PREFIXES:
            if tuple(words[:len(p)]) == p:
                words, changed = words[len(p):], True
                break
        for p in TRAILING_WORDS:
            if len(words) > len(p) and tuple(words[-len(p):]) == p:
                words, changed = words[:-len(p)], True
                break
    return words


# --- tagging -----------------------------------------------------------------------------------
def _first_pass(words: list[str]) -> list[Tok]:
    toks: list[Tok] = []
    i = 0
    while i < len(words):
        w = words[i]
        if w == "in" and words[i + 1:i + 2] in (["color"], ["colour"]):
            i += 2
            continue
        if w in COLOUR_SHADES and i + 1 < len(words) and words[i + 1] in COLOURS:
            toks.append(Tok("ADJ", f"{w} {words[i + 1]}"))
            i += 2
            continue                        # "light blue", "off white" ("off" is no preposition here)
        focus = next((n for n in (3, 2) if words[i:i + n] in (["out", "of", "focus"], ["in", "focus"])), 0)
        if focus:                           # "out of focus broccoli": how it looks, not where it is
            toks.append(Tok("ADJ", " ".join(words[i:i + focus])))
            i += focus
            continue
        for table, kind in ((REFERENCE_PHRASES, "REF"), (FROM_PHRASES, "DIR")):
            n, val = _match(words, i, table)
            if n:
                break
        if not n:
            n_pos, k_pos = _match(words, i, POSITION_PHRASES)
            n_prep, p_prep = _match(words, i, PREPOSITIONS)
            after = _tag_word(words[i + n_pos]).kind if i + n_pos < len(words) and not (
                _match(words, i + n_pos, PREPOSITIONS)[0] or _match(words, i + n_pos, POSITION_PHRASES)[0]) else ""
            if n_pos and n_pos >= n_prep and not (n_pos == 1 and w in SIDE_WORDS) \
                    and not (after in ("NOUN", "ADJ", "ONE") and n_prep):
                n, kind, val = n_pos, "POS", k_pos
            elif n_prep:
                n, kind, val = n_prep, "PREP", p_prep
        if n and kind == "PREP" and n == 1:
            m = 2 if words[i + 1:i + 2] == ["the"] else 1
            if words[i + m:i + m + 1] and words[i + m] in PLACE_NOUNS and words[i + m + 1:i + m + 2] == ["of"]:
                n = m + 2                   # "at the base of", "on the edge of"
                val = " ".join(words[i:i + n])
        if n and kind == "POS" and not n_prep and after in ("NOUN", "ADJ") and \
                (not toks or toks[-1].kind in ("DET", "ADJ", "ORD")):
            kind = "POSW"                   # "the far left zebra", "a left side horse"
        if n:
            toks.append(Tok(kind, " ".join(words[i:i + n]), val))
            i += n
            continue
        if i + 1 < len(words) and (w, words[i + 1]) in COMPOUND_NOUNS:
            toks.append(Tok("NOUN", f"{w} {words[i + 1]}"))
            i += 2
            continue
        if w in COLOUR_FILLERS and toks and (toks[-1].text in COLOUR_SHADES or (
                toks[-1].kind == "ADJ" and canonical_colour(toks[-1].text.split()[-1]))):
            toks[-1] = Tok("ADJ", toks[-1].text)
            i += 1
            continue
        toks.append(_tag_word(w))
        i += 1
    return toks


def _tag_word(w: str) -> Tok:
    if w == "'s":
        return Tok("POSS", w)
    if w in ("that", "which"):
        return Tok("THAT", w)
    if w in ("one", "ones"):
        return Tok("ONE", "one")
    if w in SIDE_WORDS:
        return Tok("SIDE", w, POSITION_WORDS[w])
    if w in POSITION_WORDS:
        return Tok("POSW", w, POSITION_WORDS[w])
    if w in ORDINALS:
        return Tok("ORD", w, rank=ORDINALS[w])
    for kind, words in CLOSED_CLASSES:
        if w in words:
            return Tok(kind, w)
    if w.isdigit():
        return Tok("NUM", w)
    if w in HARD_VERBS:
        return Tok("ED" if not w.endswith("s") or w.endswith("ss") else "VERBS", w)
    if w in PLAIN_VERBS:
        return Tok("VERBC", w)
    if w in ADJECTIVES:
        return Tok("ADJ", w)
    if len(w) > 4 and w.endswith("ing") and w not in ING_NOUNS:
        return Tok("ING", w)
    if len(w) > 4 and w.endswith("ed") and w not in ED_NOUNS:
        return Tok("ED", w)
    if len(w) > 5 and w.endswith(ADJECTIVE_SUFFIXES):
        return Tok("ADJ", w)
    if len(w) > 4 and w.endswith("ly") and not w.endswith(("ily", "lly", "fly")):
        return Tok("ADV", w)
    if len(w) > 4 and w.endswith("y") and w[-2] not in "aeiouylr" and not w.endswith("ity") \
            and w not in Y_NOUNS:
        return Tok("ADJ", w)
    return _open_class(w)


_WORD_LISTS = frozenset()    # filled below, once every list exists


def _open_class(w: str) -> Tok:
    """A word no list knows: an adjective when WordNet lists it only as one ("solid" is also a
    noun, "matte" is not), a misspelt colour or object noun when WordNet does not know it at all
    ("lavendar") or only as a proper name ("peron": Juan Peron), else a noun (unknown nouns stay
    nouns: the scene may use them)."""
    from . import spelling, wordnet

    wn = wordnet.get()
    if wn is None:
        return Tok("NOUN", w)
    pos = wn.parts_of_speech(w)
    if pos and "n" not in pos and "a" in pos:
        return Tok("ADJ", w)
    if pos == "r":
        return Tok("ADV", w)            # "a beautifully restored truck", "an unusually straight banana"
    if not pos and _comparative(w, wn):
        return Tok("ADJ", w)            # "the taller white vase"
    if not pos and w.startswith("un") and len(w) >= 6 and (
            "a" in wn.parts_of_speech(w[2:]) or spelling.inflection(w[2:], wn)):
        return Tok("ADJ", w)            # "the uneaten slice", "an unpeeled banana": not and a participle
    if not pos and (verb := spelling.inflection(w, wn)) and not wn.is_noun(verb):
        return Tok("VERBS" if w.endswith("s") else "ING" if w.endswith("ing") else "ED", w)   # "follows"
    if not pos and (ordinal := closest_word(w, _LONG_ORDINALS)):
        return Tok("ORD", ordinal, rank=ORDINALS[ordinal])     # "the seond from the right"
    if not pos or (pos == "n" and wn.is_proper_name(w)):    # "peron": only Juan Peron
        colour = closest_colour(w)
        if colour is not None:
            return Tok("ADJ", colour)
        noun = closest_object_noun(w)
        if noun is not None and w not in _WORD_LISTS:
            return Tok("NOUN", noun)    # "umprella" -> umbrella
        joined = _run_together(w, wn) if not pos else ""
        if joined:
            return Tok("NOUN", joined)  # "firetruck" -> "fire truck"
    return Tok("NOUN", w)


_LONG_ORDINALS = tuple(o for o in ORDINALS if len(o) >= 5 and " " not in o)


def _comparative(w: str, wn) -> bool:
    """ "taller", "bigger", "larger", "happier": -er / -est of a WordNet adjective."""
    for suffix in ("est", "er"):
        if w.endswith(suffix) and len(w) > len(suffix) + 2:
            stem = w[: -len(suffix)]
            for cand in (stem, stem + "e", stem[:-1] if len(stem) > 2 and stem[-1] == stem[-2] else "",
                         stem[:-1] + "y" if stem.endswith("i") else ""):
                if cand and "a" in wn.parts_of_speech(cand):
                    return True
    return False


def _run_together(w: str, wn) -> str:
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


def _also_adjective(w: str) -> bool:
    """A noun WordNet also lists as an adjective ("taupe")."""
    from . import wordnet

    wn = wordnet.get()
    return wn is not None and "a" in wn.parts_of_speech(w)


def _colour_food(w: str) -> bool:
    """A colour word whose usual thing is a food ("orange", "lemon", "lime", "olive")."""
    from . import wordnet

    wn = wordnet.get()
    return wn is not None and bool(canonical_colour(w)) and any(
        wn.lexname(i) == "noun.food" for i in wn.senses(w, dominant=True))


def _wordnet_noun(w: str) -> bool:
    from . import wordnet

    wn = wordnet.get()
    return wn is not None and wn.is_noun(w)


def _plural(w: str) -> bool:
    return w in ("people", "men", "women", "children", "they") or (w.endswith("s") and not w.endswith("ss"))


def tag(words: list[str]) -> list[Tok]:
    """Tags with context: participles, "that", "one", side words, plain verbs."""
    raw = _first_pass(words)
    out: list[Tok] = []
    for i, t in enumerate(raw):
        prev = out[-1].kind if out else ""
        nxt = raw[i + 1].kind if i + 1 < len(raw) else ""
        k = t.kind
        # inside a noun phrase, also after "ADJ and" ("a gray and faded bag")
        inside = prev in NP_INSIDE or prev == "" or (prev == "CONJ" and len(out) > 1 and out[-2].kind == "ADJ") \
            or (prev == "ADV" and (len(out) < 2 or out[-2].kind in NP_INSIDE))     # "a fully grown sheep"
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
            if inside and (nxt in ("NOUN", "ADJ", "ONE", "ING", "VERBC")
                           or (nxt == "ADV" and i + 2 < len(raw) and raw[i + 2].kind == "ADJ")):
                k = "ADJ"                               # "an oddly shaped, slightly green vase"
            elif prev == "PREP" and len(out) > 1 and nxt in ("NOUN", "ADJ") and k != "VERBS":
                k = "ADJ"                               # "in boiling water", "a pair of racing skis"
            elif prev in ("NOUN", "ADJ") and nxt == "NOUN" and t.text in COMPOUND_PARTICIPLES \
                    and k != "VERBS" and (len(out) < 2 or out[-2].kind in ("DET", "ADJ", "NUM")):
                k = "ADJ"                               # "heart shaped purse", "gray haired man"
            elif prev == "NOUN" and t.text in _PLAIN_HARD_VERBS and nxt in ("PREP", "POS", "") \
                    and not _plural(out[-1].text) and (len(out) < 2 or out[-2].kind in ("DET", "ADJ", "NUM")):
                k = "NOUN"                              # "the tv stand", "the night stand on the left"
            elif prev == "ADJ" and out[-1].text in NOUNY_ADJECTIVES and not canonical_colour(out[-1].text) \
                    and nxt in ("DET", "PREP", "ADV", "PRON", "NUM", "ME", ""):
                out[-1] = Tok("NOUN", out[-1].text)     # "a white female wearing a hat"
                k = "VERB"
            elif prev == "ADJ" and nxt in ("PREP", "DET", "POS") and (len(out) < 2 or out[-2].kind == "DET") \
                    and k != "VERBS" and _colour_food(out[-1].text):
                out[-1] = Tok("NOUN", out[-1].text)     # "the orange sitting in a bowl": the fruit
                k = "VERB"
            elif (prev in ("DET", "ADJ", "POSS") or (prev == "POSW" and i + 1 < len(raw)
                                                      and raw[i + 1].text == "of")) and k != "VERBS":
                k = "NOUN"                              # "the middle set of skis"
            else:
                k = "VERB"
        elif k == "VERBC":
            p = out[-1].text if out else ""
            k = "VERB" if prev in ("NOUN", "PRON", "REL", "AUX", "CONJ") and (_plural(p) or prev == "REL") \
                and nxt in ("DET", "PREP", "NOUN", "ADJ", "NUM", "PRON", "ME", "") else "NOUN"
        elif k == "POSW" and t.extra in ("closest", "farthest") and prev in ("NOUN", "PRON"):
            k = "REF"               # "the cup nearest the lamp"
        elif k == "NOUN" and t.text in ("hand", "handed") and prev == "POSW" and out[-1].text in ("left", "right") \
                and nxt in ("NOUN", "ADJ", "ED", "ING"):
            continue                                    # "left hand white surfboard": the left-hand one
        elif k == "NOUN" and t.text in NOUNY_ADJECTIVES and prev in ("DET", "") and nxt == "ADJ" \
                and i + 2 < len(raw) and raw[i + 2].kind in ("PREP", "NOUN"):
            k = "ADJ"                                   # "the back half of the sandwich"
        elif k == "NOUN" and prev == "CONJ" and len(out) > 1 and out[-2].kind == "ADJ" \
                and nxt in ("NOUN", "ADJ", "ED", "ING") and _also_adjective(t.text):
            k = "ADJ"                                   # "a red and taupe patterned chair"
        elif k == "NOUN" and prev == "NOUN" and nxt == "DET" and t.text.endswith("s") \
                and not t.text.endswith("ss") and not _plural(out[-1].text):
            k = "VERB"
        elif k == "ADJ" and prev in ("", "DET") and nxt in ("PREP", "POS", "") and t.text not in ADJECTIVES \
                and not canonical_colour(t.text) and _wordnet_noun(t.text):
            k = "NOUN"                          # "husky with lighter coloring", "the husky on the right"
        elif k == "ADJ" and t.text in NOUNY_ADJECTIVES and not (prev == "CONJ" and len(out) > 1
                                                                and out[-2].kind == "ADJ") and nxt not in ("NOUN", "ADJ", "ONE", "ING", "ED",
                                                                       "VERBC", "CONJ", "SIDE") \
                and not (nxt == "NUM" and i + 2 < len(raw) and raw[i + 2].kind in ("NOUN", "ADJ")):
            k = "NOUN"
        out.append(Tok(k, t.text, t.extra, t.rank))
    return out


_WORD_LISTS = frozenset(DETERMINERS | NUMBERS | AUXILIARIES | RELATIVES | CONJUNCTIONS | NEGATIONS | PRONOUNS
                        | SPEAKER | ADVERBS | ADJECTIVES | HARD_VERBS | PLAIN_VERBS | PREPOSITIONS_TEXT)
# plain verb forms that also end a noun compound ("tv stand", "coat hang"): not -s, -ing, -ed, irregular past
_PLAIN_HARD_VERBS = frozenset(w for w in HARD_VERBS if not w.endswith(("s", "ing", "ed")) and w not in
                              "made held worn hung laid shown grown seen drawn written thrown stuck sold kept left sat "
                              "stood set".split())
