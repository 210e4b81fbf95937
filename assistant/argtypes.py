"""Command-line values checked where they are read: every bad value is one line ("expected X,
got Y") and exit status 2, never a traceback and never a NaN let through; and the second look's
arguments, shared by ``assistant`` and ``assistant eval``."""
from __future__ import annotations

import argparse
import math
import sys
from typing import Callable, NoReturn

from dialogue.lines import one_line

__all__ = ["OneLineParser", "add_look_arguments", "look_options", "finite_float", "unit_float",
           "positive_float", "positive_int", "nonneg_int", "nonneg_float"]


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (no usage block): ``prog: error: ... (see --help)``."""

    def error(self, message: str) -> NoReturn:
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


def add_look_arguments(p: argparse.ArgumentParser) -> None:
    """The second look's options, shared by ``assistant`` and ``assistant eval``."""
    g = p.add_argument_group("second look (photos and cameras)")
    g.add_argument("--second-look", choices=("on", "off"), default="on",
                   help="look again for what a command names: a lower threshold for that class only, tiles (default on)")
    g.add_argument("--classifier", action="store_true",
                   help="also classify proposals with the ImageNet classifier for nouns the detector has no class for "
                        "(off by default: it did not raise success on the photo suite)")
    g.add_argument("--no-verify", action="store_true",
                   help="second look: no ImageNet classifier confirming weak peaks of a named class the frame lacks")
    g.add_argument("--no-tiles", action="store_true", help="no tiles in the second look")
    g.add_argument("--look-score-min", type=float, default=None, help="second look: threshold for a named class the frame holds (0.1)")
    g.add_argument("--max-crops", type=int, default=None, help="second look with --classifier: proposals classified per frame (8)")


def look_options(args):
    """LookOptions from the arguments (None with --second-look off); ValueError for bad values."""
    if getattr(args, "second_look", "on") == "off":
        return None
    from perception.vision.second_look import LookOptions  # heavy (numpy, cv2): photos and cameras only

    base = LookOptions()
    return LookOptions(classifier=bool(args.classifier), verify=not getattr(args, "no_verify", False),
                       tiles=0 if args.no_tiles else base.tiles,
                       score_min=base.score_min if args.look_score_min is None else args.look_score_min,
                       max_crops=base.max_crops if args.max_crops is None else args.max_crops)
