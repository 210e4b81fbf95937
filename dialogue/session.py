"""A session: the dialogue engine driven through a channel, every step logged as it happens."""
from __future__ import annotations

import json
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from perception.scene import SceneGraph

from dialogue.channel import Channel, Prompt
from dialogue.engine import DialogueEngine
from dialogue.events import Event, Said
from dialogue.lines import LineWriter
from dialogue.options import DialogueOptions
from dialogue.result import GroundingResult

__all__ = ["Session", "SessionReport", "SessionLog"]


class SessionLog:
    """JSON lines, one per event, flushed per line. ``path=None`` keeps events in memory only."""

    def __init__(self, path: str | Path | None = None) -> None:
        self.path = Path(path) if path else None
        self._out: LineWriter | None = None
        if self.path is not None:  # whole lines; a full disk is said once and the session goes on
            self._out = LineWriter(self.path, name=f"the session log {self.path}")
        self._t0 = time.monotonic()

    def write(self, kind: str, data: dict) -> dict:
        record = {"t_s": round(time.monotonic() - self._t0, 4), "kind": kind}
        record.update((k, v) for k, v in data.items() if k not in record)
        if self._out is not None:
            self._out.write_line(json.dumps(record, default=str))
        return record

    @property
    def bytes_written(self) -> int:
        return self._out.bytes_written if self._out is not None else 0

    def close(self) -> None:
        if self._out is not None:
            self._out.close()
            self._out = None


@dataclass(frozen=True)
class SessionReport:
    """Everything that happened: ``events`` (engine events plus ``said``), ``prompts`` said and the
    ``results`` of each command in order."""

    events: tuple[Event, ...]
    prompts: tuple[Prompt, ...]
    results: tuple[GroundingResult, ...]
    event_count: int = -1     # how many in all (the tuples hold the last ``Session.keep_last``); -1: len()
    prompt_count: int = -1
    result_count: int = -1

    def __post_init__(self) -> None:
        for name, held in (("event_count", self.events), ("prompt_count", self.prompts), ("result_count", self.results)):
            if getattr(self, name) < 0:
                object.__setattr__(self, name, len(held))

    @property
    def input_ended(self) -> bool:
        """True when the session stopped because input ended or the person quit."""
        return any(e.kind == "ended" for e in self.events)

    def kinds(self, *, said: bool = True) -> list[str]:
        return [e.kind for e in self.events if said or e.kind != "said"]


class Session:
    """Run the dialogue over ``channel`` until input ends, "quit", or ``max_commands`` results."""

    def __init__(self, scene: SceneGraph, channel: Channel, options: DialogueOptions | None = None,
                 log: SessionLog | None = None, engine: DialogueEngine | None = None,
                 on_result: Callable[[GroundingResult], None] | None = None, greeting: str | None = None,
                 max_idle_turns: int = 5, close: bool = True, keep_last: int = 1000) -> None:
        self.engine = engine or DialogueEngine(scene, options)
        self.channel = channel
        self.log = log or SessionLog(None)
        self.on_result = on_result
        self.greeting = greeting
        self.max_idle_turns = max_idle_turns
        self.close = close  # False: the channel and log stay open for another session (camera mode)
        self.keep_last = keep_last  # events, prompts, results the report keeps (memory stays bounded)

    def run(self, max_commands: int | None = None) -> SessionReport:
        events: deque[Event] = deque(maxlen=self.keep_last)
        prompts: deque[Prompt] = deque(maxlen=self.keep_last)
        results: deque[GroundingResult] = deque(maxlen=self.keep_last)
        counts = {"events": 0, "prompts": 0, "results": 0}

        def event(ev: Event, data: dict | None = None) -> None:
            events.append(ev)
            counts["events"] += 1
            self.log.write(ev.kind, ev.data if data is None else data)

        def result(r: GroundingResult) -> None:
            results.append(r)
            counts["results"] += 1
            self.log.write("result", r.to_json())
            if self.on_result is not None:
                self.on_result(r)

        def say(p: Prompt) -> None:
            prompts.append(p)
            counts["prompts"] += 1
            ev = Said(p.text, p.kind, tuple(p.options))
            events.append(ev)
            counts["events"] += 1
            self.log.write(ev.kind, ev.data)
            self.channel.say(p)

        self.log.write("session", {"policy": self.engine.options.policy, "scene": self.engine.scene.source,
                                   "image_id": self.engine.scene.image_id, "objects": len(self.engine.scene.objects),
                                   "settings": self.engine.options.as_dict()})
        if self.greeting:
            say(Prompt(self.greeting, "info"))
        expect = self.engine.expect_command()
        idle = 0
        try:
            while True:
                utterance = self.channel.hear(expect)
                # silence from a microphone, again and again: stop rather than ask for ever
                heard_nothing = utterance is not None and not utterance.text.strip() and utterance.source == "speech"
                idle = idle + 1 if heard_nothing else 0
                if idle > self.max_idle_turns:
                    say(Prompt("I haven't heard anything for a while, so I'll stop.", "goodbye"))
                    utterance = None
                turn = self.engine.handle(utterance)
                for ev in turn.events:
                    event(ev)
                for p in turn.prompts:
                    say(p)
                for r in turn.results:
                    result(r)
                expect = turn.expect
                if turn.ended or (max_commands is not None and counts["results"] >= max_commands):
                    break
        except KeyboardInterrupt:
            turn = self.engine.handle(None)
            for ev in turn.events:
                event(ev, {**ev.data, "interrupted": True})
            for r in turn.results:  # Ctrl-C in the middle of a question still reports the command
                result(r)
        finally:
            if self.close:
                self.channel.close()
                self.log.close()
        return SessionReport(tuple(events), tuple(prompts), tuple(results), counts["events"], counts["prompts"],
                             counts["results"])
