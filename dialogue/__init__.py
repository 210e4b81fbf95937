"""Reasoning over scene graphs and talking about them: similarity, matching (IGSG Algorithms 1-2),
asking (Algorithm 3), reply understanding, the dialogue state machine and sessions."""
from .channel import Channel, Expectation, Prompt, Utterance
from .engine import DialogueEngine, State, Turn
from .events import Event
from .options import POLICIES, DialogueOptions
from .result import GroundingResult
from .session import Session, SessionLog, SessionReport
from .similarity import Similarity, SimilarityError

__all__ = ["Channel", "Expectation", "Prompt", "Utterance", "DialogueEngine", "State", "Event", "Turn",
           "DialogueOptions", "POLICIES", "GroundingResult", "Session", "SessionLog", "SessionReport",
           "Similarity", "SimilarityError"]
