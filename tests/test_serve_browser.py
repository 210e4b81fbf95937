"""The web view in a real browser: Debian's headless Chromium driven by selenium against the real
server. Load the page, type a command, see the question and the numbered boxes, answer, see the
result; push-to-talk with Chromium's fake microphone playing speech synthesised by espeak-ng.
Screenshots go into the test's temp folder."""
from __future__ import annotations

import shutil
import time

import pytest

from audio_fixtures import synth  # noqa: F401  (fixture)
from serve_fixtures import TOKEN, start_server

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
pytestmark = pytest.mark.skipif(CHROMIUM is None or DRIVER is None,
                                reason="needs Debian chromium and chromium-driver (scripts/setup.sh test installs them)")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    srv, service = start_server(log_dir=tmp_path_factory.mktemp("logs"))
    yield srv, service
    srv.stop()


def _driver(profile, fake_audio=None):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", "--window-size=1280,900", f"--user-data-dir={profile}",
                 "--autoplay-policy=no-user-gesture-required"):
        opts.add_argument(flag)
    if fake_audio is not None:
        opts.add_argument("--use-fake-ui-for-media-stream")
        opts.add_argument("--use-fake-device-for-media-stream")
        opts.add_argument(f"--use-file-for-fake-audio-capture={fake_audio}")
    return webdriver.Chrome(options=opts, service=Service(executable_path=DRIVER))


def _wait(driver, condition, timeout=60, what=""):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.1).until(lambda d: condition(d), message=what)


def _frame_loaded(d, session):
    return d.execute_script("const i = document.getElementById('frame'); "
                            "return i.complete && i.naturalWidth > 0 && i.src.includes('session=' + arguments[0]) "
                            "? i.naturalWidth : 0;", session)


def test_web_view_question_numbered_boxes_answer_result(server, tmp_path):
    from selenium.webdriver.common.by import By

    srv, service = server
    driver = _driver(tmp_path / "profile")
    try:
        driver.get(f"{srv.url}/?token={TOKEN}")
        status = _wait(driver, lambda d: d.find_element(By.ID, "status").get_attribute("data-state") == "connected"
                       and d.find_element(By.ID, "status"), what="page never connected")
        session = status.get_attribute("data-session")
        assert session in service.sessions
        _wait(driver, lambda d: d.find_elements(By.CSS_SELECTOR, "#conversation .msg.assistant"),
              what="no greeting")  # the greeting first, as a person would see it, then the command
        box = driver.find_element(By.ID, "text")
        box.send_keys("the cup\n")
        options = _wait(driver, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#options li")) == 3
                        and d.find_elements(By.CSS_SELECTOR, "#options li button"), what="no numbered options")
        assert [o.get_attribute("data-number") for o in options] == ["1", "2", "3"]
        said = [(e.get_attribute("class"), e.text) for e in driver.find_elements(By.CSS_SELECTOR, "#conversation .msg")]
        assert said[-2] == ("msg you", "the cup")
        assert said[-1][0] == "msg assistant" and said[-1][1].startswith("Do you mean")
        # the picture shown is the session's annotated frame, the size of the scene's image
        width = _wait(driver, lambda d: _frame_loaded(d, session), what="frame never loaded")
        assert width == service.view.scene.image_size_wh[0]
        assert service.sessions[session].option_numbers == (1, 2, 3)
        wanted = int(options[1].get_attribute("data-object-id"))
        driver.save_screenshot(str(tmp_path / "question.png"))
        box.send_keys("the second one\n")
        result = _wait(driver, lambda d: d.find_element(By.ID, "result").get_attribute("data-status") == "grounded"
                       and d.find_element(By.ID, "result"), what="no result shown")
        assert f"(id {wanted})" in result.text and "cup" in result.text
        assert not driver.find_elements(By.CSS_SELECTOR, "#options li")
        assert service.sessions[session].grounded_id == wanted
        _wait(driver, lambda d: _frame_loaded(d, session), what="frame never reloaded")
        time.sleep(0.3)
        driver.save_screenshot(str(tmp_path / "result.png"))
        assert (tmp_path / "question.png").stat().st_size > 10_000 and (tmp_path / "result.png").stat().st_size > 10_000
        box.send_keys("the plate\n")          # the next command's question: the last result is no longer shown
        _wait(driver, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#options li")) == 2, what="no plate question")
        assert driver.find_element(By.ID, "result").text == ""
        assert driver.find_element(By.ID, "result").get_attribute("data-status") is None
        # the page loads nothing that fails (a favicon request once answered 404 in the console)
        assert not [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
    finally:
        driver.quit()


def test_web_view_push_to_talk_sends_wav_from_the_microphone(server, synth, tmp_path):  # noqa: F811
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    import numpy as np
    import soundfile as sf

    srv, _ = server
    clip, rate = sf.read(str(synth("the laptop")), dtype="float32")
    # silence around the words: the fake microphone loops its file from when the page opens it
    speech = tmp_path / "microphone.wav"
    sf.write(str(speech), np.concatenate([np.zeros(rate), clip, np.zeros(8 * rate)]).astype(np.float32), rate)
    hold_s = 1.0 + len(clip) / rate + 0.8
    # Capture is real time: on a loaded machine Chromium's audio callback can drop a buffer and the
    # words arrive damaged ("the lamp top"). A person would press again; so does the test, once.
    for attempt in range(2):
        driver = _driver(tmp_path / f"profile{attempt}", fake_audio=speech)
        try:
            driver.get(f"{srv.url}/?token={TOKEN}")
            _wait(driver, lambda d: d.find_element(By.ID, "status").get_attribute("data-state") == "connected",
                  what="page never connected")
            talk = driver.find_element(By.ID, "talk")
            ActionChains(driver).click_and_hold(talk).perform()
            _wait(driver, lambda d: "recording" in talk.get_attribute("class"), timeout=10, what="never recorded")
            time.sleep(hold_s)
            ActionChains(driver).release(talk).perform()
            _wait(driver, lambda d: d.find_element(By.ID, "result").get_attribute("data-status")
                  or d.find_elements(By.CSS_SELECTOR, "#options li"), timeout=120, what="no answer after speaking")
            heard = [e.text for e in driver.find_elements(By.CSS_SELECTOR, "#conversation .msg.you")]
            result = driver.find_element(By.ID, "result")
            status, text = result.get_attribute("data-status"), result.text
            driver.save_screenshot(str(tmp_path / "spoken.png"))
        finally:
            driver.quit()
        if heard and "laptop" in heard[0]:
            break
    assert heard and "laptop" in heard[0], heard
    assert status == "grounded" and "laptop" in text
