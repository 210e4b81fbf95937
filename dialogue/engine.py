"""The dialogue state machine: commands in, questions out, until the object is known.

The flow is declared in two tables: :data:`TRANSITIONS` (the ``transitions`` machine over
:class:`State`, which also opens and closes the command in progress, so the machine's model is the
one source of truth for both) and :data:`~dialogue.replies.REPLY_KINDS` (each kind of reply: how it
is said, its transition and its :class:`~dialogue.replies.Handler`, run here by :data:`HANDLERS`).
:class:`DialogueEngine` wraps them in typed methods. The engine is pure: it takes utterances and
returns a :class:`Turn` (prompts to say, events to log, what to expect next, a result when a
command ends). Each utterance is read once (:func:`~dialogue.understanding.understand`: its
parse, and that of every reading of speech, travel in the :class:`Reading`); the engine never
parses, and it places a description among the options with the policy before it is handled.

A command rests in ``grounded``, ``not_found`` or ``cancelled`` once it ends, until the next
command; ``grounding`` is the engine deciding (matching or taking an answer) within one turn.

Over 400 lines: one class holds the machine's model, every reply kind's handler and the moves and
endings they share; splitting the handlers off would put the command in progress in two places.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Callable

from transitions import Machine

from perception.language_graph import LanguageGraph
from perception.scene import ObjectId, SceneGraph
from perception.language.parser import parse as default_parse
from perception.language.vocabulary import ORDINAL_WORDS

from dialogue.asking import describe
from dialogue.grounding.candidates import drop, narrow_to
from dialogue.channel import Expectation, Prompt, Utterance
from dialogue.events import (Asked, Cancelled, Corrected, Ended, Event, Failed, Grounded, Heard, Ignored, Matched, NotFound,
                     LookedAgain, NotUnderstood, Parsed, Replied, Widened)
from dialogue.flow import (TRANSITIONS, CommandInProgress, MachineModel, State, Trigger, Turn, ask_kind, expectation,
                           question_prompt)
from dialogue.hearing import (Believed, answer_likelihoods, belief_move, checked_answer, choose_reading, likely_first,
                              separate_nouns, still_believed, typed_belief)
from dialogue.honest import unknown_noun_text
from dialogue.lines import log_text, valid_text
from dialogue.options import DialogueOptions, make_policy
from dialogue.policy import Move, Progress
from dialogue.result import GroundingResult
from dialogue.grounding.similarity import Similarity, SimilarityError
from dialogue.replies import CORRECTION, DESCRIPTION, REPLY_KINDS, Handler, ReplyKind
from dialogue.understanding import Alternative, Reading, placed, understand

__all__ = ["State", "TRANSITIONS", "HANDLERS", "Event", "Turn", "DialogueEngine"]


_STILL_UNSURE = "I'm sorry, I still don't know which one you mean."


class DialogueEngine:
    """Pure dialogue core over one scene. ``parse`` is the language parser; ``warm_now=False``
    embeds the scene's labels on the first command instead of now (while the model loads).
    ``looker`` (a :class:`perception.vision.second_look.SceneLooker`) is asked to look again for what each
    command names before it is matched; what it adds is logged as a ``looked_again`` event. ``replies``:
    the reply table (:data:`~dialogue.replies.REPLY_KINDS`, or one with kinds of its own)."""

    def __init__(self, scene: SceneGraph, options: DialogueOptions | None = None, sim: Similarity | None = None,
                 parse: Callable[[str], LanguageGraph] | None = None, warm_now: bool = True,
                 looker=None, replies: tuple[ReplyKind, ...] = REPLY_KINDS) -> None:
        self.scene = scene
        self.options = options or DialogueOptions()
        self.sim = sim or Similarity(self.options.similarity_threshold, self.options.sentence_model or None,
                                     self.options.use_embeddings, embeddings=self.options.embeddings)
        words = self.sim.words   # the matcher's words parse the command too
        self.parse = parse if parse is not None else (lambda text: default_parse(text, words))
        self.replies = replies
        self.policy = make_policy(self.options)
        self._model = MachineModel()
        self._machine = Machine(model=self._model, states=State, transitions=TRANSITIONS,
                                initial=State.WAITING_COMMAND, auto_transitions=False)
        self._cold = True
        self.looker = looker
        self._unknown: frozenset[str] = frozenset()
        if warm_now:
            self._warm()

    def _warm(self) -> None:
        """Embed every label of the scene in one batch (once; the cache is per process)."""
        if self._cold:
            labels = {w for o in self.scene.objects for w in (*o.names, *o.attributes)}
            self.sim.warm(labels | {r.predicate for r in self.scene.relations})
            self._cold = False

    # --- typed wrappers over the transitions table -------------------------------------------
    @property
    def state(self) -> State:
        return self._model.state

    def _fire(self, trigger: Trigger, *args: object) -> None:
        getattr(self._model, "trigger")(trigger, *args)

    @property
    def _cmd(self) -> CommandInProgress:
        """The command in progress (only while grounding or waiting for a reply)."""
        if self._model.command is None:
            raise RuntimeError("no command in progress")
        return self._model.command

    @property
    def _open_question(self) -> Move | None:
        return self._model.command.move if self.state is State.WAITING_REPLY and self._model.command else None

    def expect_command(self) -> Expectation:
        return expectation(self.scene, None)

    def _turn(self, events: list[Event], *prompts: Prompt, result: GroundingResult | None = None) -> Turn:
        return Turn(prompts, tuple(events), expectation(self.scene, self._open_question), result=result,
                    ended=self.state is State.ENDED)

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
            result = self._result("error") if self._model.command is not None else None
            self._fire("recover")
            event = Failed(f"{type(exc).__name__}: {exc}", utterance.text if utterance is not None else None)
            return self._turn([event], Prompt("Sorry, something went wrong on my side. Please say the command again.",
                                              "hint"), result=result)

    def _handle(self, utterance: Utterance | None) -> Turn:
        if self.state is State.ENDED:
            return self._turn([Ignored("session ended")])
        if utterance is None:
            return self._end("end of input", [])
        text = " ".join(valid_text(utterance.text).split())
        heard = Heard(log_text(text), utterance.source, self.state.value, utterance.heard_text, tuple(utterance.repairs))
        if len(text) > 1000:  # a command gets its result line; an answer leaves the question open
            return self._turn([heard, NotUnderstood("too long", length=len(text))],
                              Prompt("That was too long for me. Please say it in a few words.", "hint"),
                              result=None if self._open_question else self._unheard_result("not_understood", text))
        question = self._open_question
        reading = understand(text, question, self.scene, parse=self.parse, sim=self.sim,
                             spoken=utterance.source == "speech", alternatives=utterance.alternatives,
                             confidence=utterance.confidence, kinds=self.replies)
        events: list[Event] = [heard]
        if question is None:
            handler = reading.reply.unasked
        else:
            reading = self._placed(reading, question)
            form = reading.form
            events.append(Replied(form.kind if form else reading.kind, form.index if form else None, text, reading.kind))
            handler = reading.reply.handle
            if handler is not None and reading.reply.trigger is not None:
                self._fire(reading.reply.trigger)
        if handler is None:
            raise RuntimeError(f"no handler for a {reading.kind!r} reading (question open: {question is not None})")
        return HANDLERS[handler](self, events, reading)

    def _placed(self, reading: Reading, question: Move) -> Reading:
        """A description among the options, placed by the policy (the reading itself is pure)."""
        if reading.reply is not DESCRIPTION or reading.graph is None:
            return reading
        return placed(reading, question, self.policy.describe_among(reading.graph, list(reading.among), self.scene,
                                                                      self.sim))

    # --- readings with no question open -------------------------------------------------------
    def _quit(self, events: list[Event], reading: Reading) -> Turn:
        return self._end("quit", events)

    def _nothing_said(self, events: list[Event], reading: Reading) -> Turn:
        return self._turn(events, Prompt("I didn't catch that. What should I get?", "hint"))

    def _stray_answer(self, events: list[Event], reading: Reading) -> Turn:
        return self._turn([*events, Ignored("reply with no open question")],
                          Prompt("There is no open question. What should I get?", "hint"))

    def _new_command(self, events: list[Event], reading: Reading) -> Turn:
        """A command; one given instead of an answer ends the open one first, with status
        ``replaced``, so every command has exactly one result line."""
        if self._open_question is None:
            return self._start_command(events, reading)
        replaced = self._result("replaced")
        events += [Ignored("new command instead of an answer"), NotFound("replaced", replaced.questions)]
        turn = self._start_command(events, reading)
        return replace(turn, earlier=(replaced, *turn.earlier))

    def _start_command(self, events: list[Event], reading: Reading) -> Turn:
        self._warm()
        text, graph, result, belief = reading.text, reading.graph, None, None
        if reading.alternatives:  # several readings of speech: go on with the one the scene fits best
            belief, text, chosen, result = choose_reading(reading.alternatives, text,
                                                          lambda g: self.policy.match(g, self.scene, self.sim))
            graph = chosen if chosen is not None else graph
            if text != reading.text:  # logged when the belief goes on with another reading than the top one
                events.append(Believed("reading", text, belief.to_json()))
        if graph is None:
            raise RuntimeError("a command reading without its parse")
        events.append(Parsed(graph.describe(), graph.target_node().name if graph.nodes else None,
                             tuple(graph.triplets())))
        if graph.is_empty:
            self._fire("command", None)
            self._fire("give_up")
            return self._turn([*events, NotUnderstood("no object named")],
                              Prompt("Sorry, I didn't understand which object you mean. What should I get?", "hint"),
                              result=self._unheard_result("not_understood", reading.text))
        if self.looker is not None:
            seen = self.scene
            events.append(self._look_again(graph))
            if self.scene is not seen:   # the second look changed the scene: match again
                result = None
        result = result if result is not None else self.policy.match(graph, self.scene, self.sim)
        self._fire("command", CommandInProgress(text, graph, result, list(result.candidates), belief=belief))
        events.append(Matched(tuple(c.object_id for c in result.candidates), tuple(c.tier for c in result.candidates),
                              result.stage, result.missing_name, result.positional_resolved, result.trace))
        return self._advance(events)

    def _look_again(self, graph: LanguageGraph) -> Event:
        """The second look: the looker may return a richer scene (new objects, new relations)."""
        look = self.looker.look_again(graph, self.scene)
        if look.scene is not self.scene:
            self.scene = look.scene
            self._cold = True
            self._warm()
        self._unknown = frozenset(look.unknown)
        return LookedAgain(dict(look.log))

    # --- readings of an answer -------------------------------------------------------------------
    def _blank_reply(self, events: list[Event], reading: Reading) -> Turn:
        """A blank line: ask again, nothing counted."""
        move = self._cmd.move
        return self._turn(events, question_prompt(move, "hint", f"I didn't catch that. {move.text}"))

    def _repeat(self, events: list[Event], reading: Reading) -> Turn:
        move = self._cmd.move
        return self._turn(events, question_prompt(move, ask_kind(move)))

    def _cancel(self, events: list[Event], reading: Reading) -> Turn:
        return self._finish("cancelled", events, prompt=Prompt("OK, cancelled.", "info"))

    def _exclude(self, events: list[Event], reading: Reading) -> Turn:
        """ "not the green one": every offered option but that."""
        cmd = self._cmd
        cmd.rejections += 1
        cmd.rejected_ids |= set(reading.excluded)
        cmd.candidates = narrow_to(cmd.candidates, list(reading.picked)) or cmd.candidates
        if len(cmd.candidates) == 1:
            return self._finish("grounded", events, cmd.candidates[0].object_id)
        return self._advance(events)

    def _choose(self, events: list[Event], reading: Reading) -> Turn:
        """A choice or a yes: one object is the answer; several (a group, a description) narrow."""
        cmd = self._cmd
        move = cmd.move
        cmd.misunderstood = 0
        if len(reading.picked) == 1 and reading.spoken and move is not None:
            picked = reading.picked[0]
            heard = answer_likelihoods(reading.alternatives, reading.confidence, picked,
                                       [i for o in move.options for i in o.ids], lambda a: self._picks(a, move))
            cmd.belief, confirm = checked_answer(picked, move, cmd.belief, heard)
            if confirm is not None:  # the answer was heard shakily: confirm it before handing over
                cmd.candidates = narrow_to(cmd.candidates, [picked]) or cmd.candidates
                events.append(Believed("confirm", reading.text, cmd.belief.to_json()))
                cmd.move = confirm
                return self._ask(events, confirm, "ask")
        if len(reading.picked) == 1:
            return self._finish("grounded", events, reading.picked[0])
        cmd.candidates = narrow_to(cmd.candidates, list(reading.picked)) or cmd.candidates
        return self._advance(events)

    def _reject(self, events: list[Event], reading: Reading) -> Turn:
        """ "no", "none of them", or a correction ("no, the red one")."""
        cmd = self._cmd
        offered = {i for o in (cmd.move.options if cmd.move else ()) for i in o.ids}
        if cmd.belief is not None:
            cmd.belief = cmd.belief.without(offered)
        cmd.misunderstood = 0
        cmd.rejections += 1
        cmd.rejected_ids |= offered
        cmd.candidates = drop(cmd.candidates, offered)
        wider = self.policy.widen(cmd.match, frozenset(cmd.rejected_ids)) if not cmd.candidates and not cmd.widened \
            else None
        if wider is not None:  # every best candidate was turned down: offer the next tier once
            cmd.widened, cmd.candidates = True, wider
            events.append(Widened(tuple(c.object_id for c in wider)))
        heard = cmd.belief is not None and cmd.belief.heard   # other readings of speech may offer after the belief asked
        if not cmd.candidates and reading.reply is not CORRECTION and (heard or not cmd.belief_asked):
            cmd.candidates = still_believed(self._belief(), cmd.rejected_ids, self.options.max_questions - cmd.questions)
            cmd.belief_asked = cmd.belief_asked or bool(cmd.candidates)
            if cmd.candidates:
                events.append(Widened(tuple(c.object_id for c in cmd.candidates)))
        if reading.reply is CORRECTION and reading.graph is not None:
            corrected = self.policy.correct(reading.graph, cmd.graph, tuple(cmd.candidates),
                                            frozenset(cmd.rejected_ids), self.scene, self.sim)
            if corrected:
                cmd.candidates = corrected
                events.append(Corrected(tuple(c.object_id for c in corrected)))
        return self._advance(events)

    def _belief(self):
        """The command's belief: several readings of speech, else (made when first needed, since
        only a command with nothing left to offer asks it) the scene-wide prior of a typed one."""
        cmd = self._cmd
        if cmd.belief is None and self.policy.believes:
            cmd.belief = typed_belief(cmd.graph, self.scene, self.sim, cmd.match)
        return cmd.belief

    def _picks(self, alternative: Alternative, move: Move) -> list[ObjectId] | None:
        """What one reading of a spoken answer picks (for weighing the readings of an answer)."""
        if alternative.reading is None:
            return None
        r = self._placed(alternative.reading, move)
        return list(r.picked) if r.kind in ("choice", "yes") else None

    def _not_understood(self, events: list[Event], reading: Reading) -> Turn:
        cmd = self._cmd
        move = cmd.move
        cmd.misunderstood += 1
        events.append(NotUnderstood("not an answer", count=cmd.misunderstood))
        if cmd.questions >= self.options.max_questions:
            return self._finish("too_many_questions", events, prompt=Prompt(_STILL_UNSURE, "not_found"))
        if cmd.misunderstood > 1:
            return self._finish("not_understood", events,
                                prompt=Prompt("Sorry, I didn't understand. Let's start again.", "not_found"))
        if move.kind == "choice":
            ords = ORDINAL_WORDS[:len(move.options)]
            hint = f"Please say {', '.join(ords[:-1])} or {ords[-1]}, or none of them."
        else:
            hint = "Please say yes or no."
        return self._ask(events, move, "reask", f"{hint} {move.text}")

    # --- moves and endings -------------------------------------------------------------------
    def _advance(self, events: list[Event]) -> Turn:
        """Ask the policy for the next move on the command in progress, and make it."""
        cmd = self._cmd
        unseeable = cmd.match.missing_name is not None and cmd.match.missing_name in self._unknown
        if not cmd.candidates and not cmd.rejections and not cmd.belief_asked and not unseeable:
            # nothing matched: the belief offers what fits best (not when the camera has no class for the noun)
            cmd.candidates = still_believed(self._belief(), (), self.options.max_questions - cmd.questions)
            cmd.belief_asked = bool(cmd.candidates)
            if cmd.candidates:
                events.append(Widened(tuple(c.object_id for c in cmd.candidates)))
        progress = Progress(cmd.graph, cmd.match, tuple(cmd.candidates),
                            rejected_all=bool(cmd.match.candidates) and not cmd.candidates,
                            rejected_some=cmd.rejections > 0, widened=cmd.widened,
                            likely=likely_first(self._belief(), cmd.rejected_ids) if not cmd.candidates else ())
        move = self.policy.next_move(progress, self.scene)
        if move.kind == "ground" and not cmd.rejections and not cmd.belief_asked:
            move, keep = separate_nouns(move, cmd.graph, self.scene, self.sim)
            if keep is not None:   # two things named, nothing ties them: ask which
                cmd.candidates, cmd.belief_asked = keep, True
        if cmd.belief is not None and cmd.belief.heard and move.kind == "ground" and not cmd.belief_asked:
            move, keep = belief_move(move, cmd.belief, self.scene)
            if keep is not None:  # a shaky hearing: confirm, or choose among the likely objects
                cmd.candidates, cmd.belief_asked = keep, True
                events.append(Believed(move.kind, cmd.text, cmd.belief.to_json()))
        if cmd.match.missing_name and cmd.match.missing_name in self._unknown:
            move = replace(move, text=unknown_noun_text(move.text, cmd.match.missing_name))
        if move.kind == "ground" and move.object_id is not None:
            return self._finish("grounded", events, move.object_id)
        if move.kind == "not_found":
            return self._finish("not_found", events, prompt=Prompt(move.text, "not_found"))
        if cmd.questions >= self.options.max_questions:
            return self._finish("too_many_questions", events, prompt=Prompt(_STILL_UNSURE, "not_found"))
        cmd.move = move
        return self._ask(events, move, "ask")

    def _ask(self, events: list[Event], move: Move, trigger: str, hint_text: str | None = None) -> Turn:
        """Ask ``move``'s question (``hint_text``: again, with a hint); every question is counted."""
        cmd = self._cmd
        cmd.questions += 1
        cmd.asked.append(tuple(o.text for o in move.options))
        self._fire(trigger)
        text = move.text if hint_text is None else hint_text
        events.append(Asked(move.kind, text, tuple(o.text for o in move.options),
                            tuple(o.object_id for o in move.options), cmd.questions, hint=hint_text is not None))
        return self._turn(events, question_prompt(move, "hint" if hint_text else ask_kind(move), text))

    def _finish(self, status: str, events: list[Event], object_id: ObjectId | None = None,
                prompt: Prompt | None = None) -> Turn:
        result = self._result(status, object_id)
        if status == "grounded" and object_id is not None:
            self._fire("found")
            events.append(Grounded(object_id, result.name, tuple(result.box_xywh or ()), result.questions))
            prompt = Prompt(f"OK, {describe(self.scene.object(object_id), None)}.", "result")
        elif status == "cancelled":
            self._fire("cancel")
            events.append(Cancelled(result.questions))
        else:
            self._fire("give_up")
            events.append(NotFound(status, result.questions))
        return self._turn(events, *((prompt,) if prompt else ()), result=result)

    def _end(self, reason: str, events: list[Event]) -> Turn:
        result = None
        if self._open_question is not None:
            result = self._result("no_reply")
            events.append(NotFound("no_reply", result.questions, reason))
        self._fire("end")
        events.append(Ended(reason))
        return Turn((), tuple(events), self.expect_command(), result=result, ended=True)

    def _unheard_result(self, status: str, text: str) -> GroundingResult:
        """The result line of a command with nothing to ground in it (none named, too long)."""
        return GroundingResult(status, log_text(text), 0, self.options.policy, settings=self.options.as_dict(),
                               image_size_wh=self.scene.image_size_wh, image_id=self.scene.image_id)

    def _result(self, status: str, object_id: ObjectId | None = None) -> GroundingResult:
        cmd = self._model.command
        common = {"command": cmd.text if cmd else "", "questions": cmd.questions if cmd else 0,
                  "policy": self.options.policy, "options_asked": tuple(cmd.asked) if cmd else (),
                  "settings": {**self.options.as_dict(), "sentence_model": self.sim.model_path or "none (lexical)"}}
        if object_id is not None:
            return GroundingResult.for_object(self.scene, object_id, **common)
        return GroundingResult(status=status, image_size_wh=self.scene.image_size_wh, image_id=self.scene.image_id,
                               **common)


# What each handler of the reply table is (:class:`~dialogue.replies.Handler`); a test checks
# that every handler has one.
HANDLERS: dict[Handler, Callable[[DialogueEngine, list[Event], Reading], Turn]] = {
    Handler.QUIT: DialogueEngine._quit, Handler.NOTHING_SAID: DialogueEngine._nothing_said,
    Handler.STRAY_ANSWER: DialogueEngine._stray_answer, Handler.NEW_COMMAND: DialogueEngine._new_command,
    Handler.BLANK_REPLY: DialogueEngine._blank_reply, Handler.REPEAT: DialogueEngine._repeat,
    Handler.CANCEL: DialogueEngine._cancel, Handler.NOT_UNDERSTOOD: DialogueEngine._not_understood,
    Handler.EXCLUDE: DialogueEngine._exclude, Handler.CHOOSE: DialogueEngine._choose,
    Handler.REJECT: DialogueEngine._reject,
}
