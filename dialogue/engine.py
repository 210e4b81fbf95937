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
from perception.vocabulary import ORDINAL_WORDS, SHORT_ANSWERS

from .answers import is_new_command, pick
from .asking import describe
from .belief import Belief
from .candidates import Candidate, MatchResult, drop, narrow_to
from .channel import Expectation, Prompt, PromptKind, Utterance
from .hearing import answer_likelihoods, belief_move, checked_answer, choose_reading, readings_of
from .options import DialogueOptions
from .policy import Move, Progress, make_policy
from .replies import QUIT_WORDS, choice_words, normalise_utterance, understand_reply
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
    belief: Belief | None = None        # spoken commands: the belief over what was heard and meant
    belief_asked: bool = False          # the belief has asked its question for this command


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
        self._utterance: Utterance | None = None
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
        self._utterance = utterance
        heard = Event("heard", {"text": text, "source": utterance.source, "state": self.state.value,
                                **({"heard_text": utterance.heard_text} if utterance.heard_text is not None else {}),
                                **({"repairs": [list(r) for r in utterance.repairs]} if utterance.repairs else {})})
        if len(text) > 1000:
            return self._say_only([heard, Event("not_understood", {"reason": "too long", "length": len(text)})],
                                  "That was too long for me. Please say it in a few words.")
        if self.state is State.WAITING_REPLY and self._cmd is not None and self._cmd.move is not None:
            return self._on_reply(heard, text)
        if normalise_utterance(text) in QUIT_WORDS:
            return self._end("quit", [heard])
        if not text:
            return self._say_only([heard], "I didn't catch that. What should I get?")
        if self._stray_reply(text):
            return self._say_only([heard, Event("ignored", {"reason": "reply with no open question"})],
                                  "There is no open question. What should I get?")
        return self._on_command(heard, text)

    def _stray_reply(self, text: str) -> bool:
        """An answer ("yes", "the second one") typed when no question is open."""
        reply = understand_reply(text, "choice", 6, self.parse, spoken=self._spoken)
        if reply.kind in ("yes", "no", "choice", "none", "exclude", "repeat", "cancel"):
            return True
        graph = self.parse(text)  # "the one on the left": an answer's words, no object named
        return not graph.is_empty and graph.target_node().name in ("one", "ones")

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

    def _on_command(self, heard: Event, text: str) -> Turn:
        self._warm()
        readings, belief, result = readings_of(self._utterance), None, None
        graph = None
        if readings:  # several readings of speech: the belief picks the one the scene fits
            belief, chosen, graph, result = choose_reading(
                readings, text, self.parse, lambda g: self.policy.match(g, self.scene, self.sim))
            heard = Event(heard.kind, {**heard.data, "belief": belief.to_json(),
                                       **({"reading": chosen} if chosen != text else {})})
            text = chosen
        graph = graph if graph is not None else self.parse(text)
        self._fire("command")
        events = [heard, Event("parsed", {"graph": graph.describe(), "target": graph.target_node().name if graph.nodes else None,
                                          "triplets": [list(t) for t in graph.triplets()]})]
        if graph.is_empty:
            self._fire("give_up")
            self._fire("ready")
            events.append(Event("not_understood", {"reason": "no object named"}))
            return Turn((Prompt("Sorry, I didn't understand which object you mean. What should I get?", "hint"),),
                        tuple(events), self.expect_command())
        result = result if result is not None else self.policy.match(graph, self.scene, self.sim)
        self._cmd = _Command(text, graph, result, list(result.candidates), belief=belief)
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
        if cmd.belief is not None and move.kind == "ground" and not cmd.belief_asked:
            move, keep = belief_move(move, cmd.belief, self.scene)
            if keep is not None:  # a shaky hearing: confirm, or choose among the likely objects
                cmd.candidates = keep
                cmd.belief_asked = True
                events.append(Event("belief", {"move": move.kind, "objects": [c.object_id for c in keep],
                                               **cmd.belief.to_json()}))
        if move.kind == "ground" and move.object_id is not None:
            return self._finish("grounded", events, move.object_id)
        if move.kind == "not_found":
            return self._finish("not_found", events, prompt=Prompt(move.text, "not_found"))
        if cmd.questions >= self.options.max_questions:
            return self._finish("too_many_questions", events,
                                prompt=Prompt("I'm sorry, I still don't know which one you mean.", "not_found"))
        return self._ask(events, move)

    def _ask(self, events: list[Event], move: Move) -> Turn:
        cmd = self._cmd
        if cmd is None:
            raise RuntimeError("no command in progress")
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
    def _on_reply(self, heard: Event, text: str) -> Turn:
        cmd = self._cmd
        if cmd is None or cmd.move is None:
            raise RuntimeError("no open question")
        move = cmd.move
        question = "choice" if move.kind == "choice" else "validation"
        reply = understand_reply(text, question, len(move.options), self.parse, self._option_nouns(move),
                                 spoken=self._spoken)
        events = [heard, Event("reply", {"reply": reply.kind, "index": reply.index, "text": text})]
        if reply.kind == "empty" and not self._spoken:  # a blank line: ask again, nothing counted
            self._fire("reask")
            return Turn((_question(move, "hint", f"I didn't catch that. {move.text}"),), tuple(events),
                        self._expect_reply(move))
        if reply.kind == "quit":
            return self._end("quit", events)
        if reply.kind == "cancel":
            return self._finish("cancelled", events, prompt=Prompt("OK, cancelled.", "info"))
        if reply.kind == "repeat":
            self._fire("reask")
            return Turn((_question(move, "question" if question == "choice" else "validation"),), tuple(events),
                        self._expect_reply(move))
        if reply.kind == "new_command" or (reply.kind == "describe" and is_new_command(reply, move, self.scene, self.sim)):
            events.append(Event("ignored", {"reason": "new command instead of an answer"}))
            return self._restart(events, text)
        if reply.kind == "exclude":  # "not the green one": every offered option but that
            excluded = pick(replace(reply, kind="choice" if reply.index is not None else "describe"), move, self.scene,
                            self.sim, self.policy)
            if excluded == "unknown" or excluded == "rejected":
                return self._not_understood(events, move)
            gone = set(excluded) if isinstance(excluded, list) else {excluded}
            rest = [i for o in move.options for i in o.ids if i not in gone]
            if not rest:
                return self._not_understood(events, move)
            self._fire("answer")
            cmd.rejections += 1
            cmd.rejected_ids |= gone
            cmd.candidates = narrow_to(cmd.candidates, rest) or cmd.candidates
            if len(cmd.candidates) == 1:
                return self._finish("grounded", events, cmd.candidates[0].object_id)
            return self._advance(events)
        picked = pick(reply, move, self.scene, self.sim, self.policy)
        if self._spoken and isinstance(picked, (int, str)) and picked not in ("unknown", "rejected"):
            ids = [i for o in move.options for i in o.ids]
            heard = answer_likelihoods(self._utterance, picked, ids, lambda t: self._read(t, move, question))
            belief, confirm = checked_answer(picked, move, cmd.belief, heard)
            if confirm is not None:  # the answer was heard shakily: confirm it before handing over
                self._fire("answer")
                cmd.belief = belief
                cmd.candidates = narrow_to(cmd.candidates, [picked]) or cmd.candidates
                events.append(Event("belief", {"move": "confirm", **belief.to_json()}))
                return self._ask(events, confirm)
        if picked == "unknown" or (isinstance(picked, list) and len(move.options) > 1
                                   and set(picked) >= {i for o in move.options for i in o.ids}):
            return self._not_understood(events, move)  # nothing chosen, or every option fits the answer
        self._fire("answer")
        cmd.misunderstood = 0
        if isinstance(picked, list):  # a narrowed set of candidates
            if len(picked) == 1:
                return self._finish("grounded", events, picked[0])
            cmd.candidates = narrow_to(cmd.candidates, picked) or cmd.candidates
            return self._advance(events)
        if picked == "rejected":
            if cmd.belief is not None:
                cmd.belief = cmd.belief.without({i for o in move.options for i in o.ids})
            cmd.rejections += 1
            cmd.rejected_ids |= {i for o in move.options for i in o.ids}
            cmd.candidates = drop(cmd.candidates, {i for o in move.options for i in o.ids})
            wider = self.policy.widen(cmd.match, frozenset(cmd.rejected_ids)) if not cmd.candidates and not cmd.widened \
                else None
            if wider is not None:  # every best candidate was turned down: offer the next tier once
                cmd.widened = True
                cmd.candidates = wider
                events.append(Event("widened", {"candidates": [c.object_id for c in cmd.candidates]}))
            if reply.graph is not None:  # "no, the red one": the correction says what they mean
                corrected = self.policy.correct(reply.graph, cmd.graph, tuple(cmd.candidates),
                                                frozenset(cmd.rejected_ids), self.scene, self.sim)
                if corrected:
                    cmd.candidates = corrected
                    events.append(Event("corrected", {"candidates": [c.object_id for c in corrected]}))
            return self._advance(events)
        return self._finish("grounded", events, picked)

    def _read(self, text: str, move: Move, question: str):
        """What one reading of a spoken answer picks (for weighing the readings)."""
        r = understand_reply(text, question, len(move.options), self.parse, self._option_nouns(move), spoken=True)
        if r.kind not in ("choice", "describe", "yes", "no", "none"):
            return None
        return pick(r, move, self.scene, self.sim, self.policy)

    def _option_nouns(self, move: Move) -> frozenset[str]:
        words: set[str] = set()
        for o in move.options:
            for i in o.ids:
                for n in self.scene.object(i).names:
                    words.update(n.split())
        return frozenset(words)

    def _restart(self, events: list[Event], text: str) -> Turn:
        self._cmd = None
        turn = self._on_command(Event("heard", {"text": text, "restart": True}), text)
        return Turn(turn.prompts, (*events, *turn.events[1:]), turn.expect, turn.result, turn.ended)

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
