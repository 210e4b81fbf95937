"""The assistant: channels, options and the command line (``assistant``, ``assistant eval``,
``assistant scene``); the evaluation harness in ``assistant.evaluate``."""
from .channels import ScriptedChannel, TextChannel
from .paths import demo_scene_path

__all__ = ["TextChannel", "ScriptedChannel", "demo_scene_path", "main"]


def main(argv: list[str] | None = None) -> int:
    from .cli import main as cli_main

    return cli_main(argv)
