"""The assistant's options: the dialogue's, plus where input, output and logs go."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path

from dialogue.options import DialogueOptions

__all__ = ["AssistantOptions", "demo_scene_path", "default_log_path"]


def demo_scene_path() -> Path:
    """The living-room demo scene shipped inside the package."""
    return Path(str(resources.files("perception") / "data" / "demo_scene.json"))


def default_log_path() -> Path:
    import os
    import time

    base = Path(os.environ.get("XDG_STATE_HOME", Path.home() / ".local" / "state")) / "igsg-assistant"
    return base / f"session-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.jsonl"


@dataclass(frozen=True)
class AssistantOptions:
    dialogue: DialogueOptions = field(default_factory=DialogueOptions)
    scene: str = ""
    image_id: str | None = None
    mode: str = "text"
    output: str = ""
    log: str = ""

    def as_dict(self) -> dict:
        return asdict(self)
