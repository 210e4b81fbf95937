"""Reasoning over scene graphs and talking about them: similarity, matching, the policies (IGSG
Algorithms 1-3 and the project's own), understanding replies, the dialogue state machine and sessions."""
from .channel import Channel, Expectation, Prompt, Utterance
from .engine import DialogueEngine, State, Turn
from .events import Event
from .options import POLICIES, DialogueOptions
from .policy import Move, Policy, PolicyName, Progress, register_policy
from .result import GroundingResult
from .session import Session, SessionLog, SessionReport
from .similarity import Similarity, SimilarityError
from .understanding import Reading, understand

__all__ = ["Channel", "Expectation", "Prompt", "Utterance", "DialogueEngine", "State", "Event", "Turn",
           "DialogueOptions", "POLICIES", "Policy", "PolicyName", "Move", "Progress", "register_policy",
           "GroundingResult", "Session", "SessionLog", "SessionReport", "Similarity", "SimilarityError",
           "Reading", "understand"]
