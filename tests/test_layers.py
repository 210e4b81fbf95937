"""The conversation, speech and evaluation modules import in one direction: an AST scan of the
project's imports (every import statement, at the top or inside a function) finds no circle
through them."""
from __future__ import annotations

import ast
from pathlib import Path

from test_language_wing import imports

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("assistant", "dialogue", "perception", "audio")
# the modules this scan guards; other wings are guarded where their own circles are removed
GUARDED = ("dialogue.", "audio.", "assistant.evaluate", "assistant.eval_cmd", "assistant.report")


def _imports() -> dict[str, set[str]]:
    """Every project module and the project modules it imports (at the top or inside a function)."""
    paths = {".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"): p
             for package in PACKAGES for p in (ROOT / package).rglob("*.py")}
    return {m: imports(ast.parse(p.read_text(encoding="utf-8")), paths) - {m} for m, p in paths.items()}


def _circles(edges: dict[str, set[str]]) -> list[set[str]]:
    """Strongly connected components of two or more modules (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[set[str]] = []
    for start in edges:
        if start in index:
            continue
        work = [(start, iter(sorted(edges[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    part = set()
                    while True:
                        top = stack.pop()
                        on_stack.discard(top)
                        part.add(top)
                        if top == node:
                            break
                    if len(part) > 1:
                        found.append(part)
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(edges[child]))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return found


def test_the_scan_finds_a_circle_when_there_is_one():
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [{"a", "b", "c"}]
    assert _circles({"a": {"b"}, "b": set()}) == []


def test_no_import_circle_runs_through_the_conversation_speech_or_evaluation():
    circles = _circles(_imports())
    guarded = [sorted(c) for c in circles if any(m.startswith(GUARDED) for m in c)]
    assert guarded == []
