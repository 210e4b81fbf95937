"""The dialogue state machine: commands in, questions out, until the object is known.

The flow is one declared ``transitions`` table over :class:`State`; :class:`DialogueEngine`
wraps it in typed methods. The engine is pure: it takes utterances and returns a :class:`Turn`
(prompts to say, events to log, what to expect next, a result when a command ends).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Callable

from transitions import Machine

from perception.language import LanguageGraph
from perception.scene import ObjectId, SceneGraph
from perception.vocabulary import ORDINAL_WORDS, SHORT_ANSWERS, choice_words

from .asking import describe
from .candidates import Candidate, MatchResult, drop, narrow_to
from .channel import Expectation, Prompt, PromptKind, Utterance
from .options import DialogueOptions
from .policy import Move, Progress, make_policy
from .understanding import Reading, understand
from .result import GroundingResult
from .similarity import Similarity, SimilarityError

__all__ = ["State", "TRANSITIONS", "Event", "Turn", "DialogueEngine"]


class State(Enum):
    WAITING_COMMAND = "waiting_command"
    GROUNDING = "grounding"
    WAITING_REPLY = "waiting_reply"
    GROUNDED = "grounded"
    NOT_FOUND = "not_found"
    CANCELLED = "cancelled"
    ENDED = "ended"


_DONE = [State.GROUNDED, State.NOT_FOUND, State.CANCELLED]
TRANSITIONS = [
    {"trigger": "command", "source": [State.WAITING_COMMAND, State.WAITING_REPLY, *_DONE], "dest": State.GROUNDING},
    {"trigger": "ask", "source": State.GROUNDING, "dest": State.WAITING_REPLY},
    {"trigger": "answer", "source": State.WAITING_REPLY, "dest": State.GROUNDING},
    {"trigger": "reask", "source": State.WAITING_REPLY, "dest": State.WAITING_REPLY},
    {"trigger": "found", "source": State.GROUNDING, "dest": State.GROUNDED},
    {"trigger": "give_up", "source": [State.GROUNDING, State.WAITING_REPLY], "dest": State.NOT_FOUND},
    {"trigger": "cancel", "source": [State.GROUNDING, State.WAITING_REPLY], "dest": State.CANCELLED},
    {"trigger": "ready", "source": [State.WAITING_COMMAND, *_DONE], "dest": State.WAITING_COMMAND},
    {"trigger": "end", "source": "*", "dest": State.ENDED},
    {"trigger": "recover", "source": "*", "dest": State.WAITING_COMMAND},
]


@dataclass(frozen=True)
class Event:
    """One logged step: ``kind`` is heard, parsed, matched, asked, reply, grounded, not_found,
    cancelled, not_understood, ignored, ended."""

    kind: str
    data: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Turn:
    prompts: tuple[Prompt, ...]
    events: tuple[Event, ...]
    expect: Expectation
    result: GroundingResult | None = None
    ended: bool = False


@dataclass
class _Command:
    text: str
    graph: LanguageGraph
    match: MatchResult
    candidates: list[Candidate]
    questions: int = 0
    misunderstood: int = 0
    rejections: int = 0
    rejected_ids: set = field(default_factory=set)
    widened: bool = False
    move: Move | None = None
    asked: list = field(default_factory=list)


def _question(move: Move, kind: PromptKind, text: str | None = None) -> Prompt:
    groups = tuple(o.ids for o in move.options) if any(o.members for o in move.options) else ()
    return Prompt(move.text if text is None else text, kind, tuple(o.text for o in move.options),
                  tuple(o.object_id for o in move.options), groups)


class _Model:
    state: State


class DialogueEngine:
    """Pure dialogue core over one scene. ``parse`` is the language parser; ``warm_now=False``
    embeds the scene's labels on the first command instead of now (while the model loads)."""

    def __init__(self, scene: SceneGraph, options: DialogueOptions | None = None, sim: Similarity | None = None,
                 parse: Callable[[str], LanguageGraph] | None = None, warm_now: bool = True) -> None:
        if parse is None:
            from perception.parser import parse as default_parse
            parse = default_parse
        self.scene = scene
        self.options = options or DialogueOptions()
        self.sim = sim or Similarity(self.options.similarity_threshold, self.options.sentence_model or None,
                                     self.options.use_embeddings)
        self.parse = parse
        self.policy = make_policy(self.options)
        self._model = _Model()
        self._machine = Machine(model=self._model, states=State, transitions=TRANSITIONS,
                                initial=State.WAITING_COMMAND, auto_transitions=False)
        self._cmd: _Command | None = None
        self._cold = True
        self._spoken = False
        if warm_now:
            self._warm()

    def _warm(self) -> None:
        """Embed every label of the scene in one batch (once; the cache is per process)."""
        if self._cold:
            self.sim.warm(self._scene_labels())
            self._cold = False

    # --- typed wrappers over the transitions table -------------------------------------------
    @property
    def state(self) -> State:
        return self._model.state

    def _fire(self, trigger: str) -> None:
        getattr(self._model, "trigger")(trigger)

    def _scene_labels(self) -> set[str]:
        labels: set[str] = set()
        for o in self.scene.objects:
            labels.update(o.names)
            labels.update(o.attributes)
        labels.update(r.predicate for r in self.scene.relations)
        return labels

    # --- expectations ----------------------------------------------------------------------------
    def expect_command(self) -> Expectation:
        words = sorted(self.scene.vocabulary())
        return Expectation("command", vocabulary=tuple(words), replies=(), options=())

    def _expect_reply(self, move: Move) -> Expectation:
        opts = tuple(o.text for o in move.options)
        vocab = sorted({w for t in opts for w in t.split()})
        replies = choice_words(len(opts)) if move.kind == "choice" else SHORT_ANSWERS
        return Expectation("reply", vocabulary=tuple(vocab), replies=replies, options=opts)

    # --- the flow --------------------------------------------------------------------------------
    def handle(self, utterance: Utterance | None) -> Turn:
        """Take what was heard (``None``: input ended) and return what to say and log.

        A fault inside the engine never ends the session with a traceback: it is logged as an
        ``error`` event, the command in progress ends with status ``error``, and the person is
        asked for the command again."""
        try:
            return self._handle(utterance)
        except SimilarityError:
            raise  # the sentence model cannot load: nothing to go on with, the caller says why
        except Exception as exc:  # defence in depth: keep the session alive, keep the evidence
            result = self._result("error") if self._cmd is not None else None
            self._cmd = None
            self._fire("recover")
            event = Event("error", {"error": f"{type(exc).__name__}: {exc}",
                                    "text": utterance.text if utterance is not None else None})
            return Turn((Prompt("Sorry, something went wrong on my side. Please say the command again.", "hint"),),
                        (event,), self.expect_command(), result=result)

    def _handle(self, utterance: Utterance | None) -> Turn:
        if self.state is State.ENDED:
            return Turn((), (Event("ignored", {"reason": "session ended"}),), self.expect_command(), ended=True)
        if utterance is None:
            return self._end("end of input")
        text = " ".join(utterance.text.split())
        self._spoken = utterance.source == "speech"
        heard = Event("heard", {"text": text, "source": utterance.source, "state": self.state.value,
                                **({"heard_text": utterance.heard_text} if utterance.heard_text is not None else {}),
                                **({"repairs": [list(r) for r in utterance.repairs]} if utterance.repairs else {})})
        if len(text) > 1000:
            return self._say_only([heard, Event("not_understood", {"reason": "too long", "length": len(text)})],
                                  "That was too long for me. Please say it in a few words.")
        question = self._cmd.move if self.state is State.WAITING_REPLY and self._cmd is not None else None
        reading = understand(text, question, self.scene, parse=self.parse, sim=self.sim, policy=self.policy,
                             spoken=self._spoken)
        if question is not None:
            return self._on_reply(heard, reading)
        if reading.kind == "quit":
            return self._end("quit", [heard])
        if reading.kind == "empty":
            return self._say_only([heard], "I didn't catch that. What should I get?")
        if reading.kind == "stray_answer":
            return self._say_only([heard, Event("ignored", {"reason": "reply with no open question"})],
                                  "There is no open question. What should I get?")
        return self._on_command(heard, text, reading.graph)

    def _say_only(self, events: list[Event], text: str, kind: PromptKind = "hint") -> Turn:
        expect = self._expect_reply(self._cmd.move) if (self.state is State.WAITING_REPLY and self._cmd and self._cmd.move) \
            else self.expect_command()
        return Turn((Prompt(text, kind),), tuple(events), expect)

    def _end(self, reason: str, events: list[Event] | None = None) -> Turn:
        ev = list(events or [])
        result = None
        if self.state is State.WAITING_REPLY and self._cmd is not None:
            result = self._result("no_reply")
            ev.append(Event("not_found", {"status": "no_reply", "reason": reason}))
        self._fire("end")
        ev.append(Event("ended", {"reason": reason}))
        return Turn((), tuple(ev), self.expect_command(), result=result, ended=True)

    def _on_command(self, heard: Event, text: str, graph: LanguageGraph | None = None) -> Turn:
        graph = graph if graph is not None else self.parse(text)
        self._warm()
        self._fire("command")
        events = [heard, Event("parsed", {"graph": graph.describe(), "target": graph.target_node().name if graph.nodes else None,
                                          "triplets": [list(t) for t in graph.triplets()]})]
        if graph.is_empty:
            self._fire("give_up")
            self._fire("ready")
            events.append(Event("not_understood", {"reason": "no object named"}))
            return Turn((Prompt("Sorry, I didn't understand which object you mean. What should I get?", "hint"),),
                        tuple(events), self.expect_command())
        result = self.policy.match(graph, self.scene, self.sim)
        self._cmd = _Command(text, graph, result, list(result.candidates))
        events.append(self._matched_event(result))
        return self._advance(events)

    def _matched_event(self, result: MatchResult) -> Event:
        return Event("matched", {"candidates": [c.object_id for c in result.candidates],
                                 "tiers": [list(c.tier) for c in result.candidates], "stage": result.stage,
                                 "missing_name": result.missing_name, "positional": result.positional_resolved,
                                 "trace": list(result.trace)})

    def _advance(self, events: list[Event]) -> Turn:
        cmd = self._cmd
        if cmd is None:
            raise RuntimeError("no command in progress")
        progress = Progress(cmd.graph, cmd.match, tuple(cmd.candidates),
                            rejected_all=bool(cmd.match.candidates) and not cmd.candidates,
                            rejected_some=cmd.rejections > 0, widened=cmd.widened)
        move = self.policy.next_move(progress, self.scene)
        if move.kind == "ground" and move.object_id is not None:
            return self._finish("grounded", events, move.object_id)
        if move.kind == "not_found":
            return self._finish("not_found", events, prompt=Prompt(move.text, "not_found"))
        if cmd.questions >= self.options.max_questions:
            return self._finish("too_many_questions", events,
                                prompt=Prompt("I'm sorry, I still don't know which one you mean.", "not_found"))
        cmd.move = move
        cmd.questions += 1
        cmd.asked.append(tuple(o.text for o in move.options))
        self._fire("ask")
        kind: PromptKind = "question" if move.kind == "choice" else "validation"
        events.append(Event("asked", {"question": move.kind, "text": move.text, "options": [o.text for o in move.options],
                                      "option_ids": [o.object_id for o in move.options], "number": cmd.questions}))
        return Turn((_question(move, kind),), tuple(events), self._expect_reply(move))

    def _finish(self, status: str, events: list[Event], object_id: ObjectId | None = None,
                prompt: Prompt | None = None) -> Turn:
        result = self._result(status, object_id)
        if status == "grounded":
            self._fire("found")
            events.append(Event("grounded", {"object_id": object_id, "name": result.name, "box_xywh": list(result.box_xywh or ()),
                                             "questions": result.questions}))
            prompt = Prompt(f"OK, {describe(self.scene.object(object_id), None)}.", "result")
        elif status == "cancelled":
            self._fire("cancel")
            events.append(Event("cancelled", {"questions": result.questions}))
        else:
            self._fire("give_up")
            events.append(Event("not_found", {"status": status, "questions": result.questions}))
        self._fire("ready")
        self._cmd = None
        return Turn((prompt,) if prompt else (), tuple(events), self.expect_command(), result=result)

    def _result(self, status: str, object_id: ObjectId | None = None) -> GroundingResult:
        cmd = self._cmd
        common = {"command": cmd.text if cmd else "", "questions": cmd.questions if cmd else 0,
                  "policy": self.options.policy, "options_asked": tuple(cmd.asked) if cmd else (),
                  "settings": self.options.as_dict()}
        if object_id is not None:
            return GroundingResult.for_object(self.scene, object_id, **common)
        return GroundingResult(status=status, image_size_wh=self.scene.image_size_wh, image_id=self.scene.image_id, **common)

    # --- replies ---------------------------------------------------------------------------------
    def _on_reply(self, heard: Event, reading: Reading) -> Turn:
        cmd = self._cmd
        if cmd is None or cmd.move is None:
            raise RuntimeError("no open question")
        move, kind = cmd.move, reading.kind
        form = reading.form
        events = [heard, Event("reply", {"reply": form.kind if form else kind, "index": form.index if form else None,
                                         "text": reading.text})]
        if kind == "empty":  # a blank line: ask again, nothing counted
            self._fire("reask")
            return Turn((_question(move, "hint", f"I didn't catch that. {move.text}"),), tuple(events),
                        self._expect_reply(move))
        if kind == "quit":
            return self._end("quit", events)
        if kind == "cancel":
            return self._finish("cancelled", events, prompt=Prompt("OK, cancelled.", "info"))
        if kind == "repeat":
            self._fire("reask")
            return Turn((_question(move, "question" if move.kind == "choice" else "validation"),), tuple(events),
                        self._expect_reply(move))
        if kind == "command":
            events.append(Event("ignored", {"reason": "new command instead of an answer"}))
            self._cmd = None
            turn = self._on_command(Event("heard", {"text": reading.text, "restart": True}), reading.text, reading.graph)
            return Turn(turn.prompts, (*events, *turn.events[1:]), turn.expect, turn.result, turn.ended)
        if kind == "not_understood":
            return self._not_understood(events, move)
        self._fire("answer")
        if kind == "exclude":  # "not the green one": every offered option but that
            cmd.rejections += 1
            cmd.rejected_ids |= set(reading.excluded)
            cmd.candidates = narrow_to(cmd.candidates, list(reading.picked)) or cmd.candidates
            if len(cmd.candidates) == 1:
                return self._finish("grounded", events, cmd.candidates[0].object_id)
            return self._advance(events)
        cmd.misunderstood = 0
        if kind in ("choice", "yes"):
            if len(reading.picked) == 1:
                return self._finish("grounded", events, reading.picked[0])
            cmd.candidates = narrow_to(cmd.candidates, list(reading.picked)) or cmd.candidates  # a narrowed set
            return self._advance(events)
        # "no", "none of them", or a correction ("no, the red one")
        offered = {i for o in move.options for i in o.ids}
        cmd.rejections += 1
        cmd.rejected_ids |= offered
        cmd.candidates = drop(cmd.candidates, offered)
        wider = self.policy.widen(cmd.match, frozenset(cmd.rejected_ids)) if not cmd.candidates and not cmd.widened \
            else None
        if wider is not None:  # every best candidate was turned down: offer the next tier once
            cmd.widened = True
            cmd.candidates = wider
            events.append(Event("widened", {"candidates": [c.object_id for c in cmd.candidates]}))
        if kind == "correction" and reading.graph is not None:
            corrected = self.policy.correct(reading.graph, cmd.graph, tuple(cmd.candidates),
                                            frozenset(cmd.rejected_ids), self.scene, self.sim)
            if corrected:
                cmd.candidates = corrected
                events.append(Event("corrected", {"candidates": [c.object_id for c in corrected]}))
        return self._advance(events)

    def _not_understood(self, events: list[Event], move: Move) -> Turn:
        cmd = self._cmd
        if cmd is None:
            raise RuntimeError("no command in progress")
        cmd.misunderstood += 1
        events.append(Event("not_understood", {"count": cmd.misunderstood}))
        if cmd.questions >= self.options.max_questions:
            return self._finish("too_many_questions", events,
                                prompt=Prompt("I'm sorry, I still don't know which one you mean.", "not_found"))
        if cmd.misunderstood > 1:
            return self._finish("not_understood", events,
                                prompt=Prompt("Sorry, I didn't understand. Let's start again.", "not_found"))
        self._fire("reask")
        n = len(move.options)
        if move.kind == "choice":
            ords = ORDINAL_WORDS[:n]
            hint = f"Please say {', '.join(ords[:-1])} or {ords[-1]}, or none of them."
        else:
            hint = "Please say yes or no."
        cmd.questions += 1
        cmd.asked.append(tuple(o.text for o in move.options))
        events.append(Event("asked", {"question": move.kind, "text": f"{hint} {move.text}", "hint": True,
                                      "options": [o.text for o in move.options], "number": cmd.questions}))
        return Turn((_question(move, "hint", f"{hint} {move.text}"),), tuple(events), self._expect_reply(move))
