"""Spatial and other predicates: the groups a relation word belongs to ("beside" is "next to"),
the same relation seen from the other object ("under" for "on"), and contradictions ("on" and
"under"). Takes normalised predicates (:func:`perception.language.lexicon.normalise_predicate`)."""
from __future__ import annotations

__all__ = ["predicate_group", "inverse_groups", "predicates_opposite"]

_PREDICATE_GROUPS: dict[str, set[str]] = {
    "next to": {"next to", "near", "beside", "by", "close to", "adjacent to", "alongside", "along",
                "nearby", "near to", "at", "with"},
    "on": {"on", "on top of", "atop", "onto", "upon", "sitting on", "lying on", "laying on", "placed on",
           "resting on", "standing on", "parked on", "sits on", "is on", "over"},
    "under": {"under", "below", "underneath", "beneath", "under the"},
    "in": {"in", "inside", "inside of", "within", "into", "in the"},
    "in front of": {"in front of", "before", "front of"},
    "behind": {"behind", "in back of", "back of"},
    "above": {"above", "over", "hanging above", "on top of"},
    "left of": {"left of", "to the left of", "on the left of", "left"},
    "right of": {"right of", "to the right of", "on the right of", "right"},
    "wearing": {"wearing", "wears", "wear", "dressed in", "in", "has on", "with"},
    "has": {"has", "have", "with", "having", "containing", "contains", "holding", "carrying"},
    "holding": {"holding", "holds", "hold", "carrying", "carries", "carry", "has"},
    "against": {"against", "leaning on", "leaning against", "next to"},
}
_OPPOSITES = [("on", "under"), ("above", "under"), ("left of", "right of"), ("in front of", "behind"),
              ("in", "behind"), ("above", "below")]


def predicate_group(pred: str) -> set[str]:
    """The canonical groups a predicate belongs to (possibly several, e.g. "with")."""
    p = _drop_auxiliary(pred)
    return {g for g, members in _PREDICATE_GROUPS.items() if p == g or p in members}


def _drop_auxiliary(pred: str) -> str:
    for aux in ("is ", "are ", "was ", "being ", "sitting ", "standing ", "lying ", "placed ", "parked ", "hanging "):
        if pred.startswith(aux) and pred[len(aux):] in {m for ms in _PREDICATE_GROUPS.values() for m in ms}:
            return pred[len(aux):]
    return pred


# "X under Y" is said of the same pair as "Y on X": the groups of the predicate seen from the other side
_INVERSES: dict[str, set[str]] = {
    "on": {"under", "has"}, "under": {"on", "above"}, "above": {"under"}, "in front of": {"behind"},
    "behind": {"in front of"}, "left of": {"right of"}, "right of": {"left of"}, "in": {"has"},
    "has": {"in", "on"},      # "the sofa with the pillow": the scene's "pillow on sofa"
}


def inverse_groups(pred: str) -> set[str]:
    """The predicate groups that state the same relation from the other object's side
    ("under" -> on, above; "left of" -> right of)."""
    return {inv for g in predicate_group(pred) for inv in _INVERSES.get(g, ())}


def predicates_opposite(a: str, b: str) -> bool:
    """True when the two predicates contradict each other ("on" vs "under")."""
    ga, gb = predicate_group(a), predicate_group(b)
    if ga & gb:
        return False
    return any((x in ga and y in gb) or (y in ga and x in gb) for x, y in _OPPOSITES)
