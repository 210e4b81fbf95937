"""Word lists of the rule-based language scene graph parser (:mod:`perception.language.parser`).

Hand-written closed classes (determiners, prepositions, auxiliaries), a list of common adjectives
and verbs of scene descriptions, and the multiword phrases read as one token. Open classes are
only hints: a word no list knows is read as a noun. The tagger that reads them is
:mod:`perception.language.tagger` (which also re-exports them).
"""
from __future__ import annotations

from perception.language.lexicon import COLOURS
from perception.language.vocabulary import COMMAND_VERBS, NOUN_LIKE_VERBS, ORDINALS as _ORDINALS

__all__ = [
    "COMMAND_PREFIXES", "TRAILING_WORDS", "DETERMINERS", "NUMBERS", "ORDINALS", "AUXILIARIES",
    "RELATIVES", "CONJUNCTIONS", "NEGATIONS", "PRONOUNS", "SPEAKER", "ADVERBS", "QUANTITY_NOUNS",
    "PORTION_NOUNS", "CONTAINER_NOUNS", "PREPOSITIONS", "PREPOSITIONS_TEXT", "POSITION_PHRASES",
    "FROM_PHRASES", "REFERENCE_PHRASES", "POSITION_WORDS", "SIDE_WORDS", "OPPOSITE_KIND",
    "COMPOUND_NOUNS", "MATERIALS", "ADJECTIVES", "ADJECTIVE_SUFFIXES", "Y_NOUNS", "PLACE_NOUNS",
    "COLOUR_SHADES", "COLOUR_FILLERS", "COMPOUND_PARTICIPLES", "NOUNY_ADJECTIVES", "HARD_VERBS",
    "PLAIN_VERBS", "ING_NOUNS", "ED_NOUNS", "CLOSED_CLASSES", "TAG_PRECEDENCE",
]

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


# every word some list above knows (the tagger and perception.language.spelling read it)
_WORD_LISTS = frozenset(DETERMINERS | NUMBERS | AUXILIARIES | RELATIVES | CONJUNCTIONS | NEGATIONS | PRONOUNS
                        | SPEAKER | ADVERBS | ADJECTIVES | HARD_VERBS | PLAIN_VERBS | PREPOSITIONS_TEXT)
# plain verb forms that also end a noun compound ("tv stand", "coat hang"): not -s, -ing, -ed, irregular past
_PLAIN_HARD_VERBS = frozenset(w for w in HARD_VERBS if not w.endswith(("s", "ing", "ed")) and w not in
                              "made held worn hung laid shown grown seen drawn written thrown stuck sold kept left sat "
                              "stood set".split())
