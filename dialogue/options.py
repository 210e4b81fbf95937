"""Options of the dialogue, in one frozen dataclass that every result echoes, and the policies
its ``policy`` may name: the built-in names are :data:`PolicyName`; :func:`make_policy` imports
``dialogue.policies.<name>`` and builds its ``POLICY``, so adding a policy is one new module plus
its name in :data:`PolicyName`. :func:`register_policy` adds one at run time (a plug-in, a test).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from importlib import import_module
from typing import Callable, Literal, get_args

from dialogue.policy import Policy

__all__ = ["DialogueOptions", "EMBEDDINGS", "POLICIES", "PolicyName", "register_policy", "make_policy", "policy_names"]

PolicyName = Literal["default", "paper", "ingress"]
POLICIES: tuple[str, ...] = get_args(PolicyName)  # the built-in policies
EMBEDDINGS: tuple[str, ...] = ("fast", "reference")  # how sentence embeddings are computed


@dataclass(frozen=True)
class DialogueOptions:
    """``policy``: ``default`` (the project's), ``paper`` (Algorithms 1-3 as written),
    ``ingress`` (rank by similarity, offer one candidate at a time), or one registered with
    :func:`register_policy`; options of one policy alone live with its class.
    ``similarity_threshold``: Sentence-BERT cosine for a match (the paper's 0.8).
    ``max_questions``: questions per command before it ends as not grounded.
    ``max_options``: options in one choice question. ``duplicate_iou``: boxes this close with the
    same or a synonym name are one object. ``sentence_model``: a model directory, or "" for the
    packaged all-MiniLM-L6-v2; ``use_embeddings=False`` matches by the lexicon alone.
    ``embeddings``: ``fast`` (the model run in numpy, :mod:`dialogue.grounding.encoder`: no torch
    on the path of an answer) or ``reference`` (sentence-transformers; the same cosines within 1e-4)."""

    policy: PolicyName = "default"
    similarity_threshold: float = 0.8
    max_questions: int = 5
    max_options: int = 4
    duplicate_iou: float = 0.7
    sentence_model: str = ""
    use_embeddings: bool = True
    embeddings: str = "fast"

    def __post_init__(self) -> None:
        if self.policy not in policy_names():
            raise ValueError(f"expected a policy among {', '.join(policy_names())}, got {self.policy!r}")
        if not 0.0 < self.similarity_threshold <= 1.0:
            raise ValueError(f"expected a similarity threshold in (0, 1], got {self.similarity_threshold}")
        if self.embeddings not in EMBEDDINGS:
            raise ValueError(f"expected embeddings among {', '.join(EMBEDDINGS)}, got {self.embeddings!r}")
        if self.max_questions < 1:
            raise ValueError(f"expected max_questions >= 1, got {self.max_questions}")
        if not 2 <= self.max_options <= 6:
            raise ValueError(f"expected max_options between 2 and 6, got {self.max_options}")

    def as_dict(self) -> dict:
        return asdict(self)


PolicyFactory = Callable[[DialogueOptions], Policy]
_REGISTERED: dict[str, PolicyFactory] = {}


def register_policy(name: str, factory: PolicyFactory) -> None:
    """Make ``DialogueOptions(policy=name)`` build its policy with ``factory(options)``."""
    if not name or not isinstance(name, str):
        raise ValueError(f"expected a policy name, got {name!r}")
    _REGISTERED[name] = factory


def policy_names() -> tuple[str, ...]:
    """The built-in policies, then those registered at run time."""
    return (*POLICIES, *(n for n in _REGISTERED if n not in POLICIES))


def make_policy(options: DialogueOptions) -> Policy:
    """The policy ``options.policy`` names (the built-in module is imported on first use)."""
    name = options.policy
    if name in _REGISTERED:
        return _REGISTERED[name](options)
    if name in POLICIES:
        return import_module(f"dialogue.policies.{name}").POLICY(options)
    raise ValueError(f"expected a policy among {', '.join(policy_names())}, got {name!r}")
