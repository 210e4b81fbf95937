"""The assistant: channels, options and the command line (``assistant``, ``assistant eval``,
``assistant scene``); the evaluation harness in ``assistant.evaluate``.

Names are imported on first use, so that starting the command line imports nothing heavy before
it can handle Ctrl-C."""
from __future__ import annotations

import os as _os
import signal as _signal
import sys as _sys

__all__ = ["TextChannel", "ScriptedChannel", "demo_scene_path", "main"]


def __getattr__(name: str):
    if name in ("TextChannel", "ScriptedChannel"):
        from assistant import channels  # deferred: the dialogue and parser (~0.5 s) load after the Ctrl-C handler

        return getattr(channels, name)
    if name == "demo_scene_path":
        from assistant.paths import demo_scene_path  # deferred with the names above (see the docstring)

        return demo_scene_path
    raise AttributeError(f"module 'assistant' has no attribute {name!r}")


def main(argv: list[str] | None = None) -> int:
    from assistant.cli import main as cli_main  # deferred: the command line imports the dialogue and parser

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
    if _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler:
        _signal.signal(_signal.SIGINT, _early_stop)


_install_early_stop()
