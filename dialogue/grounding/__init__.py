"""The grounding wing: which scene objects a language scene graph may mean, and how sure.

Owns word similarity (``similarity``: embeddings, WordNet, the lexicon; ``naming``: WordNet's
opinion of names; ``embedding_cache``: the disk cache of vectors), matching (``matching``:
object -> subject -> predicate -> attribute, IGSG Algorithm 1; ``candidates``: candidates and
positional resolution; ``closest``: the closest objects to a name the scene lacks) and the belief
over objects (``belief``).

It may import :mod:`perception` (scene and language graphs, the language wing); never a
conversation module of :mod:`dialogue` (engine, flow, understanding, asking, policies, session).
"""
from dialogue.grounding.belief import Belief, BeliefOptions
from dialogue.grounding.candidates import Candidate, MatchResult
from dialogue.grounding.similarity import Similarity, SimilarityError

__all__ = ["Belief", "BeliefOptions", "Candidate", "MatchResult", "Similarity", "SimilarityError"]
