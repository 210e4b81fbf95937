"""Shared fixtures: the real sentence model (loaded once), the demo scene, the paper's scenes,
and the path to ../shared (tests that need it skip with a reason when it is absent)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")
# the persistent embedding cache of the tests (and of the commands they start) lives apart from the user's
os.environ.setdefault("ASSISTANT_EMBEDDING_CACHE", tempfile.mkdtemp(prefix="igsg-test-cache-"))

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
VG_SCENES = SHARED / "data" / "vg" / "scene_graphs.json"


def write_video(path: Path, frames, fps: float = 10.0) -> Path:
    """An MJPG video of the given BGR frames (what --camera reads in tests: no camera here)."""
    import cv2

    frames = list(frames)
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (w, h))
    for f in frames:
        writer.write(f)
    writer.release()
    return path


def need_shared(path: Path) -> Path:
    if not path.exists():
        pytest.skip(f"needs {path} (../shared is absent on this machine)")
    return path


@pytest.fixture(scope="session")
def sim():
    from dialogue.grounding.similarity import Similarity

    return Similarity(0.8)


@pytest.fixture(scope="session")
def demo():
    from assistant.paths import demo_scene_path
    from perception.loaders import load_scene

    return load_scene(demo_scene_path())


def make_scene(objects, relations, size=(800, 600)):
    """A scene from compact tuples: objects (id, name, attrs, (x, y, w, h)), relations (s, p, o)."""
    from perception.scene import Relation, SceneGraph, SceneObject

    objs = tuple(SceneObject(i, n, tuple(box), tuple(a)) for i, n, a, box in objects)
    rels = tuple(Relation(s, p, o) for s, p, o in relations)
    return SceneGraph(objs, rels, image_size_wh=size, image_id="test")


@pytest.fixture(scope="session")
def paper_scene():
    """The paper's running examples in one room: three white plates (near a black cat, next to a
    lamp, next to a silver fork), a lamp next to the table, a yellow cup and a green cup on the
    table, a red cup on the sofa."""
    return make_scene(
        [(1, "table", ["wooden"], (200, 300, 400, 150)), (2, "plate", ["white"], (250, 280, 60, 20)),
         (3, "plate", ["white"], (400, 280, 60, 20)), (4, "plate", ["white"], (520, 285, 60, 20)),
         (5, "cat", ["black"], (180, 230, 60, 60)), (6, "lamp", ["black"], (620, 100, 50, 300)),
         (7, "fork", ["silver"], (590, 290, 10, 30)), (8, "cup", ["yellow"], (330, 270, 30, 35)),
         (9, "cup", ["green"], (470, 268, 30, 35)), (10, "sofa", ["red"], (20, 350, 170, 200)),
         (11, "cup", ["red"], (60, 330, 30, 35))],
        [(2, "on", 1), (3, "on", 1), (4, "on", 1), (2, "near", 5), (3, "next to", 6), (4, "next to", 7),
         (6, "next to", 1), (8, "on", 1), (9, "on", 1), (11, "on", 10)])


@pytest.fixture()
def engine_for(sim):
    from dialogue.engine import DialogueEngine
    from dialogue.options import DialogueOptions

    def build(scene, **opts):
        return DialogueEngine(scene, DialogueOptions(**opts), sim=sim)
    return build


@pytest.fixture()
def run_session(engine_for):
    """Run a scripted session; returns the SessionReport."""
    from assistant.channels import ScriptedChannel
    from dialogue.session import Session

    def run(scene, lines, log=None, **opts):
        from dialogue.session import SessionLog

        return Session(scene, ScriptedChannel(lines), engine=engine_for(scene, **opts),
                       log=SessionLog(log) if log else None).run()
    return run


@pytest.fixture()
def run_session_with():
    """Run a scripted session whose parser and matcher read the given ``Words``."""
    from functools import partial

    from assistant.channels import ScriptedChannel
    from dialogue.engine import DialogueEngine
    from dialogue.grounding.similarity import Similarity
    from dialogue.options import DialogueOptions
    from dialogue.session import Session
    from perception.language.parser import parse

    def run(words, scene, lines, **opts):
        engine = DialogueEngine(scene, DialogueOptions(**opts), sim=Similarity(0.8, words=words),
                                parse=partial(parse, words=words))
        return Session(scene, ScriptedChannel(lines), engine=engine).run()
    return run
