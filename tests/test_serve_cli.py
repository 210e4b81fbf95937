"""``assistant serve`` as a process, and ``scripts/robot_client.py`` grounding against it."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from audio_fixtures import synth  # noqa: F401  (fixture)

ROOT = Path(__file__).resolve().parents[1]
TOKEN = "cli-token-abcdefgh"


@pytest.fixture(scope="module")
def service_process(tmp_path_factory):
    """``python -m assistant.cli serve --port 0`` on the demo scene; yields its base URL."""
    logs = tmp_path_factory.mktemp("serve-logs")
    env = {**os.environ, "ASSISTANT_TOKEN": TOKEN, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "assistant.cli", "serve", "--port", "0", "--log-dir", str(logs)],
                            cwd=str(ROOT), env=env, stderr=subprocess.PIPE, text=True)
    line = proc.stderr.readline()
    match = re.search(r"listening on (http://127\.0\.0\.1:\d+)/", line)
    if match is None:
        proc.kill()
        pytest.fail(f"serve did not start: {line!r}")
    url = match.group(1)
    deadline = time.monotonic() + 60
    while httpx.get(url + "/healthz", headers={"X-Assistant-Token": TOKEN}).json()["models"]["sentence"] != "loaded":
        assert time.monotonic() < deadline, "the sentence model never loaded"
        time.sleep(0.2)
    yield url, line
    proc.terminate()
    proc.wait(timeout=20)


def _client(url: str, *args: str, stdin: str = "", token: str | None = TOKEN):
    env = {k: v for k, v in os.environ.items() if k != "ASSISTANT_TOKEN"}
    if token:
        env["ASSISTANT_TOKEN"] = token
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "robot_client.py"), "--url",
                           url.replace("http://", "ws://") + "/v1/session", *args],
                          input=stdin, capture_output=True, text=True, timeout=180, env=env)


def test_start_up_line_names_the_scene_and_the_token(service_process):
    _, line = service_process
    assert "demo_scene.json (16 objects)" in line and "token required" in line and TOKEN not in line


def test_robot_client_answers_a_question_from_the_terminal(service_process):
    url, _ = service_process
    r = _client(url, "grab the cup", stdin="the one on the sofa\n")
    assert r.returncode == 0, r.stderr
    assert "Do you mean" in r.stderr and "box_xywh=" in r.stderr
    first, json_line = r.stdout.strip().splitlines()
    assert first.startswith("hand to the arm: cup (id 6) centre (323, 401) size 46x52 px")
    assert json.loads(json_line)["box_xywh"] == [300.0, 375.0, 46.0, 52.0]


def test_robot_client_spoken_command(service_process, synth):  # noqa: F811
    url, _ = service_process
    r = _client(url, "--wav", str(synth("pick up the laptop")))
    assert r.returncode == 0, r.stderr
    assert "heard: " in r.stderr and r.stdout.startswith("hand to the arm: laptop")


def test_robot_client_without_a_token_is_one_line(service_process):
    url, _ = service_process
    r = _client(url, "the cup", token=None)
    assert r.returncode == 2 and "HTTP 401" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_robot_client_reads_its_token_from_a_file(service_process, tmp_path):
    url, _ = service_process
    secret = tmp_path / "token"
    secret.write_text(TOKEN + "\n")
    r = _client(url, "--token-file", str(secret), "grab the cup", stdin="the one on the sofa\n", token=None)
    assert r.returncode == 0 and r.stdout.startswith("hand to the arm: cup"), r.stderr
    secret.write_text("\n")
    r = _client(url, "--token-file", str(secret), "the cup", token=None)
    assert r.returncode == 2 and "empty line" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = _client(url, "--token-file", str(tmp_path / "absent"), "the cup", token=None)
    assert r.returncode == 2 and "cannot read" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_robot_client_wrong_token_says_why(service_process):
    url, _ = service_process
    r = _client(url, "the cup", token="not-the-token")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "HTTP 401" in r.stderr and "got a wrong one" in r.stderr


def test_robot_client_stops_on_the_services_error_instead_of_waiting(service_process, tmp_path):
    url, _ = service_process
    not_wav = tmp_path / "command.wav"
    not_wav.write_text("not a recording")
    r = _client(url, "--wav", str(not_wav))            # once waited for a result forever
    assert r.returncode == 1 and "the service refused: audio: expected WAV bytes" in r.stderr
    r = _client(url, "the cup", "--frame", str(not_wav))   # no box from a view the robot did not send
    assert r.returncode == 1 and "the service refused: frame: expected JPEG or PNG" in r.stderr
    assert r.stdout == ""
    r = _client(url, "the cup", "--frame", str(tmp_path / "missing.jpg"))
    assert r.returncode == 2 and r.stderr.strip() == (f"robot_client: --frame: expected a readable file, "
                                                      f"got {str(tmp_path / 'missing.jpg')!r} (no such file)")


@pytest.mark.skipif(__import__("shutil").which("openssl") is None, reason="needs openssl to make a test certificate")
def test_https_with_a_certificate(tmp_path):
    """Browsers give the microphone to a page on another machine only over HTTPS."""
    cert, key = tmp_path / "cert.pem", tmp_path / "key.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-subj", "/CN=localhost", "-days", "1",
                    "-keyout", str(key), "-out", str(cert)], check=True, capture_output=True, timeout=60)
    proc = subprocess.Popen([sys.executable, "-m", "assistant.cli", "serve", "--port", "0", "--no-log", "--lexical",
                             "--tls-cert", str(cert), "--tls-key", str(key)],
                            cwd=str(ROOT), stderr=subprocess.PIPE, text=True, env={**os.environ, "ASSISTANT_TOKEN": ""})
    try:
        line = proc.stderr.readline()
        match = re.search(r"listening on (https://127\.0\.0\.1:\d+)/", line)
        assert match, line
        deadline = time.monotonic() + 30
        while True:
            try:
                r = httpx.get(match.group(1) + "/healthz", verify=False)
                break
            except httpx.ConnectError:
                assert time.monotonic() < deadline
                time.sleep(0.2)
        assert r.status_code == 200 and r.json()["models"]["sentence"] == "lexicon only"
        with pytest.raises(httpx.HTTPError):
            httpx.get(match.group(1).replace("https", "http") + "/healthz")
    finally:
        proc.terminate()
        proc.wait(timeout=20)
