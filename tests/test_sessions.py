"""Whole scripted sessions through the text channel: the sequence of events for clear, vague,
wrong, positional and multi-edge commands, every reply path, and bad input."""
from __future__ import annotations

import io
import json

import pytest

from conftest import VG_SCENES, need_shared


def flow(report):
    """The engine's events without the prompts said."""
    return report.kinds(said=False)


def said(report):
    return [p.text for p in report.prompts]


def test_clear_command_grounds_without_asking(run_session, demo):
    r = run_session(demo, ["grab the white cup next to the laptop"])
    assert flow(r) == ["heard", "parsed", "matched", "grounded", "ended"]
    assert r.results[0].object_id == 5 and r.results[0].questions == 0


def test_vague_command_asks_and_a_description_answers(run_session, demo):
    r = run_session(demo, ["grab the cup", "the one on the sofa"])
    assert flow(r) == ["heard", "parsed", "matched", "asked", "heard", "reply", "grounded", "ended"]
    assert said(r)[0] == ("Do you mean the green cup on the table, the white cup next to the laptop, "
                          "or the red cup on the sofa?")
    assert r.results[0].object_id == 6 and r.results[0].questions == 1


@pytest.mark.parametrize("answer, expected", [("the second one", 5), ("two", 5), ("number three", 6), ("first", 4),
                                              ("the last one", 6), ("the red one", 6), ("the green one", 4),
                                              ("the one next to the laptop", 5), ("the left one", 6),
                                              ("the first cup", 4), ("I want the second one", 5)])
def test_every_answer_form_picks_its_option(run_session, demo, answer, expected):
    r = run_session(demo, ["the cup", answer])
    assert r.results[0].status == "grounded" and r.results[0].object_id == expected


def test_wrong_attribute_says_so_and_asks(run_session, demo):
    r = run_session(demo, ["the yellow cup", "the red one"])
    assert said(r)[0].startswith("I can't see a yellow cup. Do you mean the green cup on the table")
    assert r.results[0].object_id == 6


def test_wrong_object_is_not_found(run_session, demo):
    r = run_session(demo, ["bring me the banana"])
    assert flow(r) == ["heard", "parsed", "matched", "not_found", "ended"]
    # the last-resort list is short, the objects the command's belief makes likely first
    assert said(r)[0].startswith("I can't see a banana. I can see: three cups")
    assert said(r)[0].count(",") == 5
    assert r.results[0].status == "not_found"


def test_positional_command_resolves_from_boxes(run_session, demo):
    r = run_session(demo, ["the leftmost cup", "the book on the right", "the second cup from the left"])
    assert [x.object_id for x in r.results] == [6, 13, 4]
    assert all(x.questions == 0 for x in r.results)


def test_multi_edge_command(run_session, demo):
    r = run_session(demo, ["the cup on the table next to the laptop"])
    assert r.results[0].object_id == 5 and r.results[0].questions == 0


def test_validation_yes_and_no(run_session, paper_scene):
    r = run_session(paper_scene, ["the green cup under the table", "yes"])
    assert said(r)[0] == "Do you mean the green cup on the table?"
    assert flow(r) == ["heard", "parsed", "matched", "asked", "heard", "reply", "grounded", "ended"]
    assert r.results[0].object_id == 9
    r = run_session(paper_scene, ["the green cup under the table", "no", "no", "none of them"])
    assert said(r)[1].startswith("Then do you mean")  # turned down: the next tier is offered once
    assert "widened" in flow(r)
    # then the belief's own one question (no green cup among its options), then it gives up
    assert r.results[0].questions == 3 and "green cup" not in said(r)[2]
    assert r.results[0].status == "not_found" and said(r)[-1].startswith("Then I can't find the green cup.")
    r = run_session(paper_scene, ["the green cup under the table", "no"], policy="paper")
    assert r.results[0].status == "not_found" and said(r)[-1].startswith("Then I can't find the green cup.")


def test_none_of_them_and_rejected_all(run_session, demo):
    r = run_session(demo, ["the cup", "none of them", "none of them"])
    assert r.results[0].status == "not_found" and r.results[0].questions == 2
    first, second = (set(p.option_ids) for p in r.prompts[:2])
    assert first and second and not first & second   # the belief offers on, never a cup turned down


def test_repeat_says_the_question_again(run_session, demo):
    r = run_session(demo, ["the plate", "say that again", "the one on the shelf"])
    assert said(r)[0] == said(r)[1] and r.results[0].object_id == 14
    assert r.results[0].questions == 1


def test_cancel(run_session, demo):
    r = run_session(demo, ["the cup", "never mind"])
    assert flow(r)[-2:] == ["cancelled", "ended"] and r.results[0].status == "cancelled"


def test_new_command_instead_of_an_answer(run_session, demo):
    r = run_session(demo, ["the cup", "grab the laptop"])  # the open command ends as replaced: one line each
    assert [(x.status, x.command, x.object_id) for x in r.results] == [("replaced", "the cup", None),
                                                                      ("grounded", "grab the laptop", 3)]
    r = run_session(demo, ["the cup", "the remote"])
    assert [(x.status, x.object_id) for x in r.results] == [("replaced", None), ("grounded", 9)]


def test_not_understood_is_re_asked_once_with_a_hint_then_ends(run_session, demo):
    r = run_session(demo, ["the cup", "blah blah", "zzz"])
    assert said(r)[1].startswith("Please say first, second or third, or none of them. Do you mean")
    assert flow(r).count("not_understood") == 2
    assert r.results[0].status == "not_understood"


def test_question_limit(run_session, demo):
    r = run_session(demo, ["the cup", "blah"], max_questions=1)
    assert r.results[0].status == "too_many_questions"


def test_empty_and_huge_and_gibberish_input(run_session, demo):
    r = run_session(demo, ["", "   ", "x" * 10_000, "qwzx vbnm", "the cup", "the first one"])
    texts = said(r)
    assert texts[0] == texts[1] == "I didn't catch that. What should I get?"
    assert texts[2].startswith("That was too long")
    assert texts[3].startswith("I can't see a")
    assert r.results[-1].object_id == 4


def test_reply_when_no_question_is_open(run_session, demo):
    r = run_session(demo, ["yes", "the second one"])
    assert said(r) == ["There is no open question. What should I get?"] * 2
    assert not r.results


def test_eof_in_the_middle_of_a_question_is_logged(run_session, demo, tmp_path):
    log = tmp_path / "log.jsonl"
    r = run_session(demo, ["the cup"], log=log)
    assert r.results[0].status == "no_reply"
    records = [json.loads(line) for line in log.read_text().splitlines()]
    kinds = [x["kind"] for x in records]
    assert kinds[0] == "session" and kinds[-3:] == ["not_found", "ended", "result"]
    assert any(x["kind"] == "ended" and x["reason"] == "end of input" for x in records)
    assert any(x["kind"] == "asked" for x in records)


def test_quit_ends_the_session(run_session, demo):
    r = run_session(demo, ["quit", "the cup"])
    assert flow(r) == ["heard", "ended"]


def test_paper_policy_session(run_session, paper_scene):
    r = run_session(paper_scene, ["the white plate", "the one next to the lamp"], policy="paper")
    assert r.results[0].object_id == 3 and r.results[0].questions == 1


def test_ingress_policy_offers_one_at_a_time(run_session, demo):
    r = run_session(demo, ["the cup", "no", "no"], policy="ingress")
    assert all(p.startswith("Do you mean the") and " or " not in p for p in said(r)[:2])
    assert r.results[0].status == "grounded" and r.results[0].questions == 2  # the last one left is taken


def test_text_channel_over_streams(engine_for, demo):
    from assistant.channels import TextChannel
    from dialogue.session import Session

    out = io.StringIO()
    Session(demo, TextChannel(io.StringIO("the cup\nthe second one\n"), out), engine=engine_for(demo)).run()
    text = out.getvalue()
    assert "assistant: Do you mean the green cup on the table" in text and "assistant: OK, the white cup." in text


# --- Visual Genome scene graphs (ideal scene graphs) -----------------------------------------
@pytest.fixture(scope="module")
def vg():
    need_shared(VG_SCENES)
    from perception.loaders import load_scene

    return {i: load_scene(VG_SCENES, image_id=i) for i in (1, 2, 4, 5)}


def test_vg_clear(run_session, vg):
    r = run_session(vg[4], ["the chair next to the table"])
    assert r.results[0].object_id == 1060303 and r.results[0].questions == 0
    r = run_session(vg[2], ["the red car"])
    assert r.results[0].object_id == 1023836


def test_vg_vague_asks_with_distinct_options(run_session, vg):
    r = run_session(vg[2], ["the tree next to the road", "the second one"])
    options = r.results[0].options_asked[0]
    assert len(options) == 3 and len(set(options)) == 3
    assert r.results[0].object_id == 5075


def test_vg_wrong_and_not_found(run_session, vg):
    r = run_session(vg[4], ["the banana on the couch"])
    assert r.results[0].questions >= 1 or r.results[0].status == "not_found"
    r = run_session(vg[4], ["the giraffe", "no"])
    assert r.results[0].status == "not_found" and r.results[0].questions <= 1


def test_vg_multi_edge_and_predicate_case(run_session, vg):
    r = run_session(vg[5], ["the chair against the wall", "the one near the desk"])
    assert r.results[0].object_id == 1060348


def test_many_candidates_are_narrowed_by_colour_then_position(run_session):
    from conftest import make_scene

    colours = ["red", "blue", "green"]
    objects = [(i, "bottle", [colours[i % 3]], (40 + 60 * i, 100, 30, 80)) for i in range(12)]
    scene = make_scene(objects, [], size=(800, 400))
    r = run_session(scene, ["the bottle", "the blue one", "the second one"])
    assert said(r)[0] == "I can see 12 bottles. Which colour is it: the red one, the blue one, or the green one?"
    assert said(r)[1].startswith("Do you mean the blue bottle")  # four blue ones: a plain choice now
    assert r.results[0].object_id == 4 and r.results[0].questions == 2


def test_simulated_user_answers_a_group_question(run_session):
    from assistant.channels import ScriptedChannel
    from assistant.simuser import SimulatedUser
    from conftest import make_scene
    from dialogue.engine import DialogueEngine
    from dialogue.session import Session

    objects = [(i, "bottle", ["red" if i < 10 else "blue"], (40 + 60 * i, 100, 30, 80)) for i in range(12)]
    scene = make_scene(objects, [], size=(800, 400))
    user = SimulatedUser(scene, scene.object(11).box_xywh, seed=3)
    report = Session(scene, ScriptedChannel(["the bottle"], replier=user), engine=DialogueEngine(scene)).run(max_commands=1)
    assert report.results[0].object_id == 11


def test_a_missing_kind_offers_the_same_kind_of_thing(run_session):
    from conftest import make_scene

    scene = make_scene([(1, "cat", ["gray"], (100, 100, 80, 60)), (2, "remote", ["black"], (300, 120, 60, 20))], [])
    r = run_session(scene, ["the dog on the couch", "yes"])
    assert said(r)[0].startswith("I can't see a dog. Do you mean the gray cat")
    assert r.results[0].object_id == 1
    r = run_session(scene, ["the banana"])
    assert r.results[0].status == "not_found"


def test_a_group_question_over_mixed_kinds_does_not_name_one_kind(run_session):
    from conftest import make_scene

    names = ["cup", "book", "plate"]
    objects = [(i, names[i % 3], ["red" if i < 6 else "blue"], (40 + 60 * i, 100, 30, 80)) for i in range(12)]
    r = run_session(make_scene(objects, [], size=(800, 400)), ["the thing"])
    assert said(r)[0] == "I can see 12 things that could fit. Which colour is it: the red one or the blue one?"


def test_recogniser_homophones_count_only_for_speech(engine_for, demo):
    from dialogue.channel import Utterance

    engine = engine_for(demo)
    engine.handle(Utterance("the cup", source="speech"))
    turn = engine.handle(Utterance("to", source="speech"))
    assert turn.result is not None and turn.result.object_id == 5
    engine = engine_for(demo)
    engine.handle(Utterance("the cup"))
    turn = engine.handle(Utterance("to"))
    assert turn.result is None and turn.prompts[0].kind == "hint"


def test_replies_that_choose_nothing_are_asked_again(run_session, demo):
    r = run_session(demo, ["the cup", "the fifth one", "the second one"])
    assert said(r)[1].startswith("Please say first, second or third") and r.results[0].object_id == 5
    r = run_session(demo, ["the cup", "not the green one", "the one on the sofa"])
    assert "green" not in said(r)[1] and r.results[0].object_id == 6
    r = run_session(demo, ["the cup", "", "the second one"])
    assert said(r)[1].startswith("I didn't catch that.") and r.results[0].object_id == 5 and r.results[0].questions == 1
    r = run_session(demo, ["the green cup under the sofa", "the second one", "yes"])  # one option: no "second"
    assert said(r)[1].startswith("Please say yes or no.") and r.results[0].object_id == 4


def test_a_correction_after_no_is_followed(run_session, paper_scene):
    r = run_session(paper_scene, ["the green cup under the table", "no, the red one", "yes"])
    assert "red cup" in said(r)[1] and r.results[0].object_id == 11


def test_quit_in_any_spelling_and_a_one_without_a_question(run_session, demo):
    assert flow(run_session(demo, ["Quit.", "the cup"])) == ["heard", "ended"]
    assert flow(run_session(demo, ["good bye"])) == ["heard", "ended"]
    r = run_session(demo, ["the one on the left"])
    assert said(r) == ["There is no open question. What should I get?"] and not r.results


def test_two_colours_in_one_box_are_two_objects(run_session):
    from conftest import make_scene

    scene = make_scene([(1, "cup", ["red"], (100, 100, 40, 40)), (2, "cup", ["green"], (100, 100, 40, 40)),
                        (3, "cup", ["blue"], (300, 100, 40, 40))], [])
    r = run_session(scene, ["the cup", "the green one"])
    assert len(r.results[0].options_asked[0]) == 3 and r.results[0].object_id == 2


def test_ctrl_c_in_a_question_still_reports(engine_for, demo):
    from dialogue.channel import Utterance
    from dialogue.session import Session

    class Interrupted:
        def __init__(self):
            self.n = 0

        def hear(self, expect):
            self.n += 1
            if self.n == 1:
                return Utterance("the cup")
            raise KeyboardInterrupt

        def say(self, prompt):
            pass

        def close(self):
            pass

    got = []
    report = Session(demo, Interrupted(), engine=engine_for(demo), on_result=got.append).run()
    assert [r.status for r in report.results] == ["no_reply"] and got == list(report.results)


def test_silence_from_a_microphone_ends_the_session(engine_for, demo):
    from dialogue.channel import Utterance
    from dialogue.session import Session

    class Silent:
        def hear(self, expect):
            return Utterance("", source="speech")

        def say(self, prompt):
            self.last = prompt

        def close(self):
            pass

    channel = Silent()
    report = Session(demo, channel, engine=engine_for(demo), max_idle_turns=3).run()
    assert report.kinds()[-1] == "ended" and channel.last.text.startswith("I haven't heard anything")


def test_an_empty_scene(run_session):
    from conftest import make_scene

    r = run_session(make_scene([], []), ["the cup"])
    assert said(r) == ["I can't see a cup: I can't see any objects here."]


def test_an_answer_that_fits_every_option_is_asked_again(run_session, demo):
    r = run_session(demo, ["the cup", "the cup", "the second one"])
    assert said(r)[1].startswith("Please say first, second or third") and r.results[0].object_id == 5


def test_a_fault_inside_the_engine_is_logged_and_the_session_goes_on(engine_for, demo):
    from dialogue.channel import Utterance

    engine = engine_for(demo)
    engine.handle(Utterance("the cup"))

    def broken(*args, **kwargs):
        raise ValueError("boom")

    engine.parse = broken
    turn = engine.handle(Utterance("grab the laptop"))
    assert [e.kind for e in turn.events] == ["error"] and "boom" in turn.events[0].data["error"]
    assert turn.result is not None and turn.result.status == "error"
    assert turn.prompts[0].text.startswith("Sorry, something went wrong")
    from perception.language.parser import parse

    engine.parse = parse
    assert engine.handle(Utterance("the white cup next to the laptop")).result.object_id == 5


# --- policies behind one interface -------------------------------------------------------------
def test_a_fourth_policy_is_one_class_and_one_registry_line(run_session, demo):
    from dialogue.policies.default import DefaultPolicy
    from dialogue.options import register_policy
    from dialogue.policy import Move

    class FirstFit(DefaultPolicy):
        """Never asks: hands over the best candidate (a toy)."""
        def next_move(self, progress, scene):
            if progress.candidates:
                return Move("ground", object_id=progress.candidates[0].object_id)
            return super().next_move(progress, scene)

    register_policy("first-fit", FirstFit)
    r = run_session(demo, ["the cup", "the banana"], policy="first-fit")
    assert flow(r) == ["heard", "parsed", "matched", "grounded", "heard", "parsed", "matched", "not_found", "ended"]
    assert r.results[0].policy == "first-fit" and r.results[0].object_id == 4 and r.results[0].questions == 0


def test_the_built_in_policies_are_the_literal_and_unknown_names_are_refused():
    from typing import get_args

    from dialogue.options import POLICIES, DialogueOptions, PolicyName, make_policy
    from dialogue.policy import Policy

    assert POLICIES == get_args(PolicyName) == ("default", "paper", "ingress")
    for name in POLICIES:
        policy = make_policy(DialogueOptions(policy=name))
        assert isinstance(policy, Policy) and policy.name == name
    with pytest.raises(ValueError, match="expected a policy among default, paper, ingress"):
        DialogueOptions(policy="nonsense")


# --- the flow in the tables, one state, one dataclass per event ------------------------------
def test_every_reading_has_a_handler_and_every_event_one_shape(engine_for, demo):
    from typing import get_args

    from dialogue.channel import Utterance
    from dialogue.engine import HANDLERS, State
    from dialogue.flow import TRANSITIONS, Trigger
    from dialogue.replies import REPLY_KINDS, Handler

    assert set(HANDLERS) == set(Handler)  # every handler of the reply table is run by the engine
    assert len({k.name for k in REPLY_KINDS}) == len(REPLY_KINDS)
    assert all(k.handle is not None or k.unasked is not None for k in REPLY_KINDS)
    assert set(get_args(Trigger)) == {t["trigger"] for t in TRANSITIONS}
    engine = engine_for(demo)
    first = engine.handle(Utterance("the cup"))
    assert engine.state is State.WAITING_REPLY and first.expect.kind == "reply"
    again = engine.handle(Utterance("the cup"))  # fits every option: asked again with a hint
    asked = [e.to_json() for e in (*first.events, *again.events) if e.kind == "asked"]
    assert [sorted(a) for a in asked] == [sorted(asked[0])] * 2 and [a["hint"] for a in asked] == [False, True]
    done = engine.handle(Utterance("the second one"))
    assert engine.state is State.GROUNDED and done.expect.kind == "command" and done.result.object_id == 5
    assert [e.kind for e in done.events] == ["heard", "reply", "grounded"]
    assert done.events[1].to_json() == {"kind": "reply", "reply": "choice", "index": 1, "text": "the second one",
                                         "reading": "choice"}
    engine.handle(Utterance("the banana"))
    assert engine.state is State.NOT_FOUND


def test_the_result_names_the_sentence_model_it_used(run_session, demo):
    from dialogue.grounding.similarity import locate_sentence_model
    report = run_session(demo, ["the laptop"])
    assert report.results[0].to_json()["settings"]["sentence_model"] == str(locate_sentence_model())


# --- the reply table: every kind reached and handled, a kind added in one row -----------------
def _reply_reading(turn):
    return next(e.reading for e in turn.events if e.kind == "reply")


ANSWERS = [  # (command, answer, the reply kind it reads as)
    ("the cup", "", "empty"), ("the cup", "quit", "quit"), ("the cup", "cancel", "cancel"),
    ("the cup", "say that again", "repeat"), ("the cup", "grab the laptop", "command"),
    ("the cup", "the cup", "not_understood"), ("the cup", "not the green one", "exclude"),
    ("the cup", "the second one", "choice"), ("the cup", "none of them", "none"),
    ("the cup under the laptop", "yes", "yes"), ("the cup under the laptop", "no", "no"),
    ("the cup under the laptop", "no, the red one", "correction")]


@pytest.mark.parametrize("command, answer, kind", ANSWERS)
def test_every_reply_kind_is_read_and_handled_with_a_question_open(engine_for, demo, command, answer, kind):
    from dialogue.channel import Utterance

    engine = engine_for(demo)
    assert engine.handle(Utterance(command)).expect.kind == "reply"
    turn = engine.handle(Utterance(answer))
    assert _reply_reading(turn) == kind and turn.events[0].kind == "heard"


def test_the_reply_table_is_covered_by_the_sessions_above(engine_for, demo):
    """Every row of the table is reached: with a question open (above) or with none (here)."""
    from dialogue.channel import Utterance
    from dialogue.replies import REPLY_KINDS

    unasked = {}
    for text in ("", "yes", "quit", "the laptop"):
        engine = engine_for(demo)
        unasked[text] = [e.kind for e in engine.handle(Utterance(text)).events]
    assert unasked == {"": ["heard"], "yes": ["heard", "ignored"], "quit": ["heard", "ended"],
                       "the laptop": ["heard", "parsed", "matched", "grounded"]}
    asked = {k for _, _, k in ANSWERS}
    assert {k.name for k in REPLY_KINDS} == asked | {"stray_answer"}


def test_a_reply_kind_added_as_one_row_of_the_table(engine_for, demo, sim):
    """A kind said in its own words that does what "repeat" does: one row (its phrases, its
    transition, its handler), no other change. Without the row the same words are not an answer."""
    from dialogue.channel import Utterance
    from dialogue.engine import DialogueEngine
    from dialogue.flow import State
    from dialogue.replies import REPLY_KINDS, Handler, ReplyKind, Said

    hold_on = ReplyKind("hold_on", Handler.REPEAT, said=Said(frozenset({"hold on", "wait a moment", "one moment"})),
                        trigger="reask")
    engine = DialogueEngine(demo, sim=sim, replies=(*REPLY_KINDS, hold_on))
    asked = engine.handle(Utterance("the cup"))
    turn = engine.handle(Utterance("Hold on!"))
    assert [e.kind for e in turn.events] == ["heard", "reply"] and _reply_reading(turn) == "hold_on"
    assert turn.prompts[0].text == asked.prompts[0].text and engine.state is State.WAITING_REPLY
    done = engine.handle(Utterance("the second one"))
    assert done.result.object_id == 5 and done.result.questions == 1
    stray = engine.handle(Utterance("wait a moment"))  # no question open: an answer's words alone
    assert [e.kind for e in stray.events] == ["heard", "ignored"]
    plain = engine_for(demo)
    plain.handle(Utterance("the cup"))
    assert _reply_reading(plain.handle(Utterance("hold on"))) != "hold_on"
