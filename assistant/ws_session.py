"""One WebSocket session of ``assistant serve``: a reader, a worker and an idle watch.

The reader takes messages off the socket: a ``ping`` and a malformed short message are answered
at once; everything else goes into the session's own bounded line (``QUEUE_MESSAGES`` messages,
at most ``QUEUE_LARGE`` of them over ``SMALL_MESSAGE_CHARS``). While the line is full the reader
waits, so the sender waits too (TCP back-pressure): nothing piles up in memory, and a flood costs
the service no more than handling it at its own pace. The worker handles the line in order, one
message at a time: long messages are parsed off the event loop; frames, audio and grounding run
in worker threads, frames and audio through the service's shared bounded work (over its line:
one ``busy`` error, after which that session's next message waits ``BUSY_PAUSE_S``, so that
refusing costs little). So a session that floods frames waits only for itself. With ``idle_timeout_s``, a session with no command or reply for that long
(pings do not count) gets a ``bye`` message, a log line, and is closed.
"""
from __future__ import annotations

import asyncio
from typing import Any

from starlette.concurrency import run_in_threadpool
from starlette.websockets import WebSocket, WebSocketDisconnect

from dialogue.channel import Prompt, Utterance

from assistant.protocol import (SMALL_MESSAGE_CHARS, ClientMessage, Limits, ProtocolError, error_message,
                                heard_message, message, parse_binary_message, parse_text_message, prompt_message,
                                result_message, scene_summary)
from assistant.service import ServeSession, Service, ServiceError

__all__ = ["Connection", "GREETING", "QUEUE_MESSAGES", "QUEUE_LARGE", "BUSY_PAUSE_S"]

GREETING = "What should I get? Type or say a command."
QUEUE_MESSAGES = 8
QUEUE_LARGE = 2
BUSY_PAUSE_S = 0.5   # after a "busy" error, this session's next message waits this long
_GONE = (WebSocketDisconnect, RuntimeError, OSError)   # the client went away mid-send


class Connection:
    """One WebSocket session: messages in, turns of the session's engine, messages out."""

    def __init__(self, ws: WebSocket, service: Service, sess: ServeSession, limits: Limits,
                 idle_timeout_s: float | None = None) -> None:
        self.ws, self.service, self.sess, self.limits = ws, service, sess, limits
        self.idle_timeout_s = idle_timeout_s
        self.ended = False
        self.connected = True
        self.working = False
        self.queue: asyncio.Queue = asyncio.Queue(QUEUE_MESSAGES)
        self.large_slots = asyncio.Semaphore(QUEUE_LARGE)
        self._send_lock = asyncio.Lock()
        self._loop = asyncio.get_running_loop()
        self.last_active = self._loop.time()

    async def send(self, msg: dict) -> None:
        async with self._send_lock:
            await self.ws.send_json(msg)

    async def run(self) -> None:
        sess = self.sess
        worker = watch = reader = None
        try:
            await self.send(message("ready", session=sess.id, scene=scene_summary(sess.view.scene, sess.view.version),
                                    expect="command", prompt_audio=sess.prompt_audio, limits=self._limits()))
            await self.say([Prompt(GREETING, "info")], "command")
            worker, reader = asyncio.create_task(self._work()), asyncio.create_task(self._read())
            if self.idle_timeout_s:
                watch = asyncio.create_task(self._watch_idle())
            # the reader ends when the client goes; the worker when the session ends (quit)
            await asyncio.wait({worker, reader}, return_when=asyncio.FIRST_COMPLETED)
        except _GONE:
            pass   # the client went away (mid-send or mid-question): end its command below
        finally:
            self.connected = False
            for task in (watch, reader):
                if task is not None:
                    task.cancel()
            if worker is not None:   # the message being handled finishes; the rest are dropped
                while not self.queue.empty():
                    self.queue.get_nowait()
                self.queue.put_nowait(None)
                await asyncio.gather(worker, return_exceptions=True)
            if reader is not None:
                await asyncio.gather(reader, return_exceptions=True)
            if not self.ended:
                await self.turn(None)      # "input ended": a question left open ends as no_reply
            self.service.close_session(sess)

    def _limits(self) -> dict:
        lim = self.limits
        return {"max_frame_bytes": lim.max_frame_bytes, "max_audio_bytes": lim.max_audio_bytes,
                "max_text_chars": lim.max_text_chars, "max_frame_pixels": lim.max_frame_pixels,
                "max_json_chars": lim.max_json_chars, "queue_messages": QUEUE_MESSAGES,
                "idle_timeout_s": self.idle_timeout_s or None}

    async def _read(self) -> None:
        while not self.ended:
            raw = await self.ws.receive()
            if raw["type"] == "websocket.disconnect":
                return
            data, text = raw.get("bytes"), raw.get("text")
            item: Any = raw
            large = data is not None and len(data) > SMALL_MESSAGE_CHARS or len(text or "") > SMALL_MESSAGE_CHARS
            if data is None and not large:
                try:
                    item = parse_text_message(text or "", self.limits)
                except ProtocolError as exc:
                    await self._refuse(str(exc))
                    continue
                if item.kind == "ping":
                    await self.send(message("pong"))
                    continue
            # A full line is not read from: the sender waits (the WebSocket library holds at most a
            # few messages, TCP the rest), so a flood costs the service no more than its own answers.
            if large:
                await self.large_slots.acquire()
            await self.queue.put((item, large))

    async def _refuse(self, line: str) -> None:
        self.sess.log.write("error", {"error": line})
        await self.send(error_message(line))

    async def _work(self) -> None:
        while True:
            entry = await self.queue.get()
            if entry is None:
                return
            item, large = entry
            if large:
                self.large_slots.release()
            self.working = True
            spoke = False    # a command or reply (not a frame, hello or ping) keeps the session from idling
            try:
                if isinstance(item, ClientMessage):
                    msg = item
                elif item.get("bytes") is not None:     # a binary message is only looked at: no parsing
                    msg = parse_binary_message(item["bytes"], self.limits)
                else:                                   # a long JSON message is parsed off the event loop
                    msg = await run_in_threadpool(parse_text_message, item.get("text") or "", self.limits)
                spoke = msg.kind in ("text", "audio", "cancel")
                if spoke:
                    self.last_active = self._loop.time()
                await self.dispatch(msg)
            except (ProtocolError, ServiceError) as exc:   # one line back; the connection stays
                await self._refuse(str(exc))
                if str(exc).startswith("busy:"):   # a sender told "busy" is read again only after a pause
                    await asyncio.sleep(BUSY_PAUSE_S)
            except _GONE:
                return
            except Exception as exc:  # noqa: BLE001 - a fault on this side: say so in one line, go on
                await self._refuse(f"internal error ({type(exc).__name__}): {(str(exc).splitlines() or [''])[0]}")
            finally:
                self.working = False
                if spoke:    # the idle time runs from the answer, not from the question
                    self.last_active = self._loop.time()
            if self.ended:
                await self.ws.close(code=1000)
                return

    async def _watch_idle(self) -> None:
        limit = float(self.idle_timeout_s or 0)
        while not self.ended:
            wait = self.last_active + limit - self._loop.time()
            if wait > 0 or self.working:    # a long recognition is not idleness
                await asyncio.sleep(max(wait, 0.5))
                continue
            # logged here; the reader then sees the socket close, and a question left open ends as no_reply
            self.sess.log.write("ended", {"reason": "idle", "idle_timeout_s": limit})
            try:
                await self.send(message("bye", reason="idle", idle_timeout_s=limit))
                await self.ws.close(code=1000)
            except _GONE:
                pass
            return

    async def dispatch(self, msg: ClientMessage) -> None:
        sess = self.sess
        if msg.kind == "ping":
            await self.send(message("pong"))
        elif msg.kind == "hello":
            if msg.prompt_audio is not None:
                sess.prompt_audio = msg.prompt_audio
            await self.send(message("hello", session=sess.id, prompt_audio=sess.prompt_audio))
        elif msg.kind == "frame":
            if self.service.frame_work.full():   # refused here, without a trip to a worker thread
                raise ServiceError(self.service.frame_work.busy_line())
            view = await run_in_threadpool(self.service.set_frame, msg.data)
            sess.log.write("frame", {"version": view.version, "bytes": len(msg.data), "objects": len(view.scene.objects)})
            await self.send(message("scene", **scene_summary(view.scene, view.version)))
        elif msg.kind == "text":
            await self.turn(Utterance(msg.text, source="text"))
        elif msg.kind == "audio":
            if sess.expect.kind == "command":
                await run_in_threadpool(self.service.renew_engine, sess)
            utt = await run_in_threadpool(self.service.recognise, msg.data, sess.expect)
            await self.turn(utt, renewed=True)
        elif msg.kind == "cancel":
            if sess.expect.kind == "reply":
                await self.turn(Utterance("cancel", source="client"))
            else:
                await self.say([Prompt("There is nothing to cancel. What should I get?", "hint")], "command")

    async def turn(self, utt: Utterance | None, renewed: bool = False) -> None:
        sess = self.sess
        if utt is not None and not renewed and sess.expect.kind == "command":
            await run_in_threadpool(self.service.renew_engine, sess)
        if utt is not None:
            await self.send(heard_message(utt))
        turn = await run_in_threadpool(sess.engine.handle, utt)
        for ev in turn.events:
            sess.log.write(ev.kind, ev.data if utt is not None else {**ev.data, "disconnected": True})
        sess.expect = turn.expect
        self.service.last_active = sess.id
        for p in turn.prompts:
            if p.option_ids:
                self._show_options(p)
        for earlier in turn.earlier:  # a command replaced by a new one still gets its line
            sess.log.write("result", earlier.to_json())
        if turn.result is not None:
            sess.option_ids, sess.option_numbers = (), ()
            sess.grounded_id = turn.result.object_id if turn.result.grounded else None
            sess.log.write("result", turn.result.to_json())
        elif turn.expect.kind == "command":
            sess.option_ids, sess.option_numbers = (), ()
        if self.connected:
            await self.say(list(turn.prompts), turn.expect.kind)
            for r in turn.results:
                await self.send(result_message(r))
            if turn.ended:
                await self.send(message("end", reason=next((e.data.get("reason") for e in turn.events
                                                            if e.kind == "ended"), "ended")))
        self.ended = self.ended or turn.ended

    def _show_options(self, p: Prompt) -> None:
        sess = self.sess
        if p.option_groups:   # every member of a group option carries that option's number
            sess.option_ids = tuple(m for g in p.option_groups for m in g)
            sess.option_numbers = tuple(k + 1 for k, g in enumerate(p.option_groups) for _ in g)
        else:
            sess.option_ids = tuple(p.option_ids)
            sess.option_numbers = tuple(range(1, len(p.option_ids) + 1))
        sess.grounded_id = None

    async def say(self, prompts: list[Prompt], expect: str) -> None:
        for p in prompts:
            self.sess.log.write("said", {"text": p.text, "prompt_kind": p.kind, "options": list(p.options)})
            wav: Any = await run_in_threadpool(self.service.speak, p.text) if self.sess.prompt_audio else None
            await self.send(prompt_message(p, self.sess.view.scene, expect, wav))
