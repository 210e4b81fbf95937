"""The assistant: channels, options and the command line (``assistant``, ``assistant eval``,
``assistant scene``); the evaluation harness in ``assistant.evaluate``.

Names are imported on first use, so that starting the command line imports nothing heavy before
it can handle Ctrl-C."""
from __future__ import annotations

import os as _os
import sys as _sys

__all__ = ["TextChannel", "ScriptedChannel", "demo_scene_path", "main"]


def __getattr__(name: str):
    if name in ("TextChannel", "ScriptedChannel"):
        from assistant import channels

        return getattr(channels, name)
    if name == "demo_scene_path":
        from assistant.paths import demo_scene_path

        return demo_scene_path
    raise AttributeError(f"module 'assistant' has no attribute {name!r}")


def main(argv: list[str] | None = None) -> int:
    from assistant.cli import main as cli_main

    return cli_main(argv)


def _early_stop(signum, frame) -> None:  # noqa: ARG001 - the signal API
    """Ctrl-C while the command line is still importing: one line, no traceback."""
    try:
        _os.write(2, b"assistant: interrupted\n")
    finally:
        _os._exit(128 + signum)


def _install_early_stop() -> None:
    """Only when this process is the ``assistant`` command (``python -m assistant.cli`` is
    located with ``sys.argv[0] == "-m"``); ``assistant.cli.main`` installs the real handlers."""
    if not _sys.argv or not (_os.path.basename(_sys.argv[0]) == "assistant" or _sys.argv[0] == "-m"):
        return
    import signal

    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _early_stop)


_install_early_stop()
