"""Command-line values checked where they are read: every bad value is one line ("expected X,
got Y") and exit status 2, never a traceback and never a NaN let through."""
from __future__ import annotations

import argparse
import math
import sys
from typing import Callable, NoReturn

__all__ = ["OneLineParser", "finite_float", "unit_float", "open_unit_float", "positive_float", "positive_int", "nonneg_int",
           "nonneg_float"]


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (no usage block): ``prog: error: ... (see --help)``."""

    def error(self, message: str) -> NoReturn:
        from dialogue.lines import one_line

        line = one_line(" ".join(message.split()))
        if sys.stderr is not None:
            print(f"{self.prog}: error: {line} (see --help)", file=sys.stderr)
        raise SystemExit(2)


def _float(text: str) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError, OverflowError):
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def _int(text: str) -> int:
    t = text.strip() if isinstance(text, str) else text
    if not isinstance(t, str) or not t.lstrip("+-").isascii() or not t.lstrip("+-").isdigit() or len(t) > 12:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}")
    return int(t)


def _checked(conv: Callable[[str], float], ok: Callable[[float], bool], what: str) -> Callable[[str], float]:
    def parse(text: str):
        v = conv(text)
        if not ok(v):
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return v
    parse.__name__ = what  # argparse names the type in its messages
    return parse


finite_float = _checked(_float, lambda v: True, "a finite number")
unit_float = _checked(_float, lambda v: 0.0 <= v <= 1.0, "a number from 0 to 1")
open_finite_float = _checked(_float, lambda v: True, "a finite number")
unit_float = _checked(_float, lambda v: 0.0 < v <= 1.0, "a number above 0 and at most 1")
positive_float = _checked(_float, lambda v: 0.0 < v <= 3600.0, "a number of seconds above 0 and at most 3600")
positive_int = _checked(_int, lambda v: 1 <= v <= 1_000_000, "a whole number from 1 to 1000000")
nonneg_int = _checked(_int, lambda v: 0 <= v <= 1_000_000, "a whole number from 0 to 1000000")
nonneg_float = _checked(_float, lambda v: 0.0 <= v <= 86400.0, "a number of seconds from 0 to 86400")
