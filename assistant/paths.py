"""Where the assistant finds its demo scene and writes its session logs."""
from __future__ import annotations

import os
import time
from importlib import resources
from pathlib import Path

__all__ = ["demo_scene_path", "default_log_path"]


def demo_scene_path() -> Path:
    """The living-room demo scene shipped inside the package."""
    return Path(str(resources.files("perception") / "data" / "demo_scene.json"))


def default_log_path() -> Path:
    """``$XDG_STATE_HOME/igsg-assistant/session-<time>-<pid>.jsonl`` (``~/.local/state`` by default)."""
    base = Path(os.environ.get("XDG_STATE_HOME", Path.home() / ".local" / "state")) / "igsg-assistant"
    return base / f"session-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.jsonl"
