"""Reasoning over scene graphs and talking about them: similarity, matching, the policies (IGSG
Algorithms 1-3 and the project's own), understanding replies, the dialogue state machine and sessions."""
from dialogue.channel import Channel, Expectation, Prompt, Utterance
from dialogue.engine import DialogueEngine, State, Turn
from dialogue.events import Event
from dialogue.options import POLICIES, DialogueOptions, PolicyName, register_policy
from dialogue.policy import Move, Policy, Progress
from dialogue.result import GroundingResult
from dialogue.session import Session, SessionLog, SessionReport
from dialogue.grounding.similarity import Similarity, SimilarityError
from dialogue.understanding import Reading, understand

__all__ = ["Channel", "Expectation", "Prompt", "Utterance", "DialogueEngine", "State", "Event", "Turn",
           "DialogueOptions", "POLICIES", "Policy", "PolicyName", "Move", "Progress", "register_policy",
           "GroundingResult", "Session", "SessionLog", "SessionReport", "Similarity", "SimilarityError",
           "Reading", "understand"]
