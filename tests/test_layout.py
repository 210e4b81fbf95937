"""The house's layout, checked from the source: no import circles among the project's modules, the
wings import only what their docstrings allow, and no module is over ~400 lines without a reason.

Every import counts, at any depth (a function-local import closes a circle just as well), except
those under ``if TYPE_CHECKING:``, which never run.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("assistant", "dialogue", "perception", "audio")
MAX_LINES = 400
# Conversation modules of dialogue/: the grounding wing and perception may not import them.
CONVERSATION = "dialogue."


def _modules() -> dict[str, Path]:
    mods = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            mods[name] = path
    return mods


MODULES = _modules()


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.body:
                skipped.update(id(n) for n in ast.walk(child))
    return skipped


def imports_of(name: str) -> set[str]:
    """The project modules ``name`` imports (a package counts as its ``__init__``)."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped = _type_checking_nodes(tree)
    is_package = path.name == "__init__.py"
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = name.split(".") if is_package else name.split(".")[:-1]
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
        else:
            continue
        found.update(t for t in targets if t in MODULES)
    # a module's own package (and its parents) is imported by Python anyway: no edge
    return {m for m in found if m != name and not name.startswith(m + ".")}


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    circles: list[list[str]] = []
    counter = 0
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        circles.append(sorted(component))
    return circles


def test_the_scan_finds_a_circle_it_is_shown():
    assert import_circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert import_circles({"a": {"b"}, "b": set()}) == []


def test_no_import_circles_among_the_projects_modules():
    graph = {name: imports_of(name) for name in MODULES}
    circles = import_circles(graph)
    assert not circles, "import circles: " + "; ".join(" <-> ".join(c) for c in circles)


@pytest.mark.parametrize("wing", ["dialogue.grounding", "perception"])
def test_no_wing_imports_a_conversation_module(wing):
    bad = {}
    for name in MODULES:
        if name == wing or name.startswith(wing + "."):
            wrong = {m for m in imports_of(name)
                     if (m.startswith(CONVERSATION) and not m.startswith("dialogue.grounding")) or m.startswith("assistant")
                     or (wing == "perception" and m.startswith("audio"))}
            if wrong:
                bad[name] = sorted(wrong)
    assert not bad, f"{wing} imports the conversation or the assistant: {bad}"


def test_the_language_wing_sees_no_pixels():
    bad = {name: sorted(m for m in imports_of(name) if m.startswith("perception.vision"))
           for name in MODULES if name.startswith("perception.language.")}
    assert not {k: v for k, v in bad.items() if v}


def test_every_wing_says_what_it_owns_and_exports_a_public_api():
    for wing in ("perception.language", "perception.vision", "dialogue.grounding"):
        path = MODULES[wing]
        tree = ast.parse(path.read_text(encoding="utf-8"))
        doc = ast.get_docstring(tree) or ""
        assert "import" in doc, f"{path}: the docstring should say what the wing may import"
        assert any(isinstance(n, ast.Assign) and any(getattr(t, "id", "") == "__all__" for t in n.targets)
                   for n in tree.body), f"{path}: no __all__"


def test_no_module_is_over_400_lines_without_a_reason():
    long = []
    for name, path in sorted(MODULES.items()):
        lines = path.read_text(encoding="utf-8").count("\n")
        if lines > MAX_LINES:
            doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
            if "lines" not in doc.lower():  # the reason says why it stays long: "... N lines because ..."
                long.append(f"{path.relative_to(ROOT)} ({lines} lines)")
    assert not long, "modules over 400 lines with no reason in their docstring: " + ", ".join(long)
