#!/usr/bin/env python3
"""Round trips and memory of ``assistant serve``.

``assistant serve --port 0 --no-log`` is started as its own process on the demo scene; this
script is the client (the real ``websockets`` library), so client and server do not share a GIL.

* **Round trip, one session**: a typed command ("the cup") until its question arrives, then a
  typed reply ("the second one") until the result arrives; ``--rounds`` times; p50 / p99.
* **20 concurrent sessions** (``--sessions``): every session in its own thread does the same
  command and reply ``--rounds`` times at once; p50 / p99 over all of them, and the wall time.
* **Added RSS per session**: the server's RSS (``/proc/PID/status`` VmRSS) with the concurrent
  sessions open, each after its commands, minus the RSS before they connected, divided by
  their number.
* **Flood** (``--flood``): another session's typed command ("the bowl" on a COCO photo from
  ../shared, else a synthesised picture; from the command to its first prompt) ``--rounds`` times
  while nobody else sends anything, then as many times while one session sends frames as fast as
  it can (binary JPEG, 640x480, without waiting for answers); 50 ms between commands; p50 / p99
  of both, their ratio, and how many of the flood's frames were taken and refused ``busy``.

    .venv/bin/python scripts/bench_serve.py [--quick] [--rounds 30] [--sessions 20] [--flood] [--json PATH]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMAND, REPLY = "the cup", "the second one"
PAUSE_S = 0.05   # --flood: between the other session's commands


def python_exe() -> str:
    exe = ROOT / ".venv" / "bin" / "python"
    return str(exe) if exe.exists() else sys.executable


def rss_mb(pid: int) -> float:
    text = Path(f"/proc/{pid}/status").read_text()
    return int(re.search(r"VmRSS:\s+(\d+) kB", text).group(1)) / 1024


def pct(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, max(0, round(q / 100 * (len(s) - 1))))]


class Session:
    def __init__(self, url: str) -> None:
        from websockets.sync.client import connect

        self.ws = connect(url, max_size=None, open_timeout=30).__enter__()
        self.until("prompt")            # ready, then the greeting

    def until(self, kind: str) -> dict:
        while True:
            msg = json.loads(self.ws.recv(timeout=120))
            if msg["type"] == kind:
                return msg
            if msg["type"] == "error":
                raise RuntimeError(msg["error"])

    def round_trip(self) -> tuple[float, float]:
        """(command -> question, reply -> result) in milliseconds."""
        t0 = time.perf_counter()
        self.ws.send(json.dumps({"type": "text", "text": COMMAND}))
        q = self.until("prompt")
        t1 = time.perf_counter()
        if q["kind"] != "question":
            raise RuntimeError(f"expected a question, got {q['kind']}: {q['text']}")
        self.ws.send(json.dumps({"type": "text", "text": REPLY}))
        self.until("result")
        t2 = time.perf_counter()
        return (t1 - t0) * 1000, (t2 - t1) * 1000

    def close(self) -> None:
        self.ws.close()


def start_server() -> tuple[subprocess.Popen, str]:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env.pop("ASSISTANT_TOKEN", None)
    proc = subprocess.Popen([python_exe(), "-m", "assistant.cli", "serve", "--port", "0", "--no-log"],
                            cwd=str(ROOT), env=env, stderr=subprocess.PIPE, text=True)
    line = proc.stderr.readline()
    m = re.search(r"listening on http://(127\.0\.0\.1:\d+)/", line)
    if m is None:
        proc.kill()
        raise SystemExit(f"bench_serve: the server did not start: {line.strip() or proc.wait()}")
    threading.Thread(target=proc.stderr.read, daemon=True).start()   # keep its stderr drained
    return proc, f"ws://{m.group(1)}/v1/session"


def run(rounds: int, sessions: int) -> dict:
    proc, url = start_server()
    try:
        warm = Session(url)                       # loads the sentence model, embeds the scene
        for _ in range(3):
            warm.round_trip()
        one = [warm.round_trip() for _ in range(rounds)]
        warm.close()
        time.sleep(0.5)
        rss_before = rss_mb(proc.pid)
        clients = [Session(url) for _ in range(sessions)]
        results: list[list[tuple[float, float]]] = [[] for _ in clients]
        errors: list[str] = []

        def work(k: int) -> None:
            try:
                results[k] = [clients[k].round_trip() for _ in range(rounds)]
            except Exception as exc:  # noqa: BLE001 - reported, not raised
                errors.append(f"{type(exc).__name__}: {exc}")

        threads = [threading.Thread(target=work, args=(k,)) for k in range(sessions)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wall_s = time.perf_counter() - t0
        rss_open = rss_mb(proc.pid)
        for c in clients:
            c.close()
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    if errors:
        raise SystemExit(f"bench_serve: {len(errors)} session(s) failed: {errors[0]}")
    many = [rt for r in results for rt in r]

    def stats(rts: list[tuple[float, float]]) -> dict:
        cmd, rep = [a for a, _ in rts], [b for _, b in rts]
        return {"command_p50_ms": pct(cmd, 50), "command_p99_ms": pct(cmd, 99), "reply_p50_ms": pct(rep, 50),
                "reply_p99_ms": pct(rep, 99), "n": len(rts), "command_mean_ms": statistics.fmean(cmd)}

    return {"rounds": rounds, "sessions": sessions, "one_session": stats(one), "concurrent": stats(many),
            "concurrent_wall_s": wall_s, "round_trips_per_s": len(many) / wall_s,
            "rss_before_mb": rss_before, "rss_sessions_open_mb": rss_open,
            "added_rss_per_session_mb": (rss_open - rss_before) / sessions, "cpus": os.cpu_count()}


def flood_frame() -> tuple[bytes, str]:
    """(a 640x480 JPEG, the command to give in its scene)."""
    import cv2
    import numpy as np

    photo = ROOT.parent / "shared" / "data" / "coco" / "images" / "000000000009.jpg"
    image = cv2.imread(str(photo)) if photo.exists() else None
    command = "the bowl"
    if image is None:   # no ../shared: a drawn table of shapes
        image = np.full((480, 640, 3), 180, np.uint8)
        for k in range(6):
            cv2.circle(image, (80 + 95 * k, 240), 35, (40 * k, 90, 200 - 30 * k), -1)
        command = "the cup"
    return cv2.imencode(".jpg", cv2.resize(image, (640, 480)), [cv2.IMWRITE_JPEG_QUALITY, 90])[1].tobytes(), command


def run_flood(rounds: int, flooders: int = 1) -> dict:
    import logging

    from websockets.sync.client import connect

    logging.getLogger("websockets").setLevel(logging.CRITICAL)   # the flood's own closing is not news

    frame, command = flood_frame()
    proc, url = start_server()
    try:
        floods = [connect(url, max_size=None, open_timeout=30).__enter__() for _ in range(flooders)]
        other = Session(url)
        floods[0].send(frame)                             # the scene both measure in: the photo's
        while json.loads(floods[0].recv(timeout=120))["type"] != "scene":
            pass

        def command_ms() -> float:
            time.sleep(PAUSE_S)                           # a person's pace, and the flood gets the CPU between
            t0 = time.perf_counter()
            other.ws.send(json.dumps({"type": "text", "text": command}))
            q = other.until("prompt")
            ms = (time.perf_counter() - t0) * 1000
            if q["expect"] == "reply":
                other.ws.send(json.dumps({"type": "cancel"}))
                other.until("result")
            return ms

        for _ in range(3):
            command_ms()
        quiet = [command_ms() for _ in range(rounds)]
        stop = threading.Event()
        counts = {"sent": 0, "scene": 0, "busy": 0, "other_error": 0}
        lock = threading.Lock()

        def send_frames(ws) -> None:
            while not stop.is_set():
                try:
                    ws.send(frame)
                except Exception:  # noqa: BLE001 - the end of the flood
                    return
                with lock:
                    counts["sent"] += 1

        def drain(ws) -> None:
            while True:
                try:
                    msg = json.loads(ws.recv(timeout=2 if stop.is_set() else 60))
                except Exception:  # noqa: BLE001 - the end of the flood
                    return
                key = "scene" if msg["type"] == "scene" else "busy" if msg.get("error", "").startswith("busy") \
                    else "other_error" if msg["type"] == "error" else None
                if key:
                    with lock:
                        counts[key] += 1

        threads = [threading.Thread(target=f, args=(ws,), daemon=True) for ws in floods for f in (send_frames, drain)]
        for t in threads:
            t.start()
        time.sleep(1.0)                                   # the flood is under way
        t0 = time.perf_counter()
        flooded = [command_ms() for _ in range(rounds)]
        flood_s = time.perf_counter() - t0
        stop.set()
        for t in threads:
            t.join(60)
        for ws in floods:
            ws.close()
        other.close()
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    return {"rounds": rounds, "flooders": flooders, "command": command, "quiet_p50_ms": pct(quiet, 50), "quiet_p99_ms": pct(quiet, 99),
            "flood_p50_ms": pct(flooded, 50), "flood_p99_ms": pct(flooded, 99),
            "p99_ratio": pct(flooded, 99) / pct(quiet, 99), "frames_sent": counts["sent"],
            "frames_taken": counts["scene"], "frames_busy": counts["busy"], "other_errors": counts["other_error"],
            "flood_s": flood_s, "cpus": os.cpu_count(), "loadavg": Path("/proc/loadavg").read_text().split()[:3]}


def flood_markdown(f: dict) -> str:
    return "\n".join([
        f"Another session's typed command (\"{f['command']}\", to its first prompt) while {f['flooders']} session(s) flood "
        f"frames ({f['cpus']} CPUs, load {' '.join(f['loadavg'])} at the end):",
        "",
        "| | commands | p50 (ms) | p99 (ms) |",
        "|---|---:|---:|---:|",
        f"| no flood | {f['rounds']} | {f['quiet_p50_ms']:.1f} | {f['quiet_p99_ms']:.1f} |",
        f"| {f['flooders']} session(s) flooding frames | {f['rounds']} | {f['flood_p50_ms']:.1f} | {f['flood_p99_ms']:.1f} |",
        "",
        f"p99 ratio **{f['p99_ratio']:.2f}x**. The flood sent {f['frames_sent']} frames in {f['flood_s']:.1f} s: "
        f"{f['frames_taken']} taken, {f['frames_busy']} refused busy, {f['other_errors']} other errors.",
    ])


def markdown(r: dict) -> str:
    one, many = r["one_session"], r["concurrent"]
    return "\n".join([
        f"WebSocket round trips against `assistant serve` (demo scene, default policy; client in another process; "
        f"{r['cpus']} CPUs). Command: typed \"{COMMAND}\" until its question; reply: \"{REPLY}\" until the result.",
        "",
        "| sessions | round trips | command p50 / p99 (ms) | reply p50 / p99 (ms) |",
        "|---|---:|---|---|",
        f"| 1 | {one['n']} | {one['command_p50_ms']:.1f} / {one['command_p99_ms']:.1f} | "
        f"{one['reply_p50_ms']:.1f} / {one['reply_p99_ms']:.1f} |",
        f"| {r['sessions']} at once | {many['n']} | {many['command_p50_ms']:.1f} / {many['command_p99_ms']:.1f} | "
        f"{many['reply_p50_ms']:.1f} / {many['reply_p99_ms']:.1f} |",
        "",
        f"{r['sessions']} concurrent sessions: {r['round_trips_per_s']:.1f} command+reply round trips per second "
        f"({r['concurrent_wall_s']:.1f} s wall). Server RSS {r['rss_before_mb']:.0f} MB before they connected, "
        f"{r['rss_sessions_open_mb']:.0f} MB with all {r['sessions']} open: "
        f"**{r['added_rss_per_session_mb']:.2f} MB added per session**.",
    ])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="10 rounds")
    ap.add_argument("--rounds", type=int, default=None, help="command+reply round trips per session (default 30)")
    ap.add_argument("--sessions", type=int, default=20, help="concurrent sessions (default 20)")
    ap.add_argument("--flood", action="store_true", help="only the flood: another session's command p99 while "
                                                         "one session floods frames")
    ap.add_argument("--flooders", type=int, default=1, help="--flood: sessions flooding at once (default 1)")
    ap.add_argument("--json", type=Path, help="write the figures as JSON here")
    args = ap.parse_args(argv)
    rounds = args.rounds or (10 if args.quick else 30)
    if rounds < 1 or args.sessions < 1:
        ap.error("expected --rounds and --sessions of at least 1")
    if args.flood:
        r = run_flood(rounds, max(1, args.flooders))
        print(flood_markdown(r))
    else:
        r = run(rounds, args.sessions)
        print(markdown(r))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(r, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
