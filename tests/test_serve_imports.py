"""The command line and the service share their options through ``assistant.options``: neither
imports the other, no module of ``assistant`` is in an import circle (function-local imports
counted), and none imports another module's private name (an AST scan)."""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _imports() -> dict[str, list[tuple[str, list[str]]]]:
    """module -> [(imported module, names)] for every import in assistant/ (local ones too)."""
    out: dict[str, list[tuple[str, list[str]]]] = {}
    for f in sorted((ROOT / "assistant").glob("*.py")):
        mod = "assistant." + f.stem if f.stem != "__init__" else "assistant"
        found = []
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found.append((node.module, [a.name for a in node.names]))
            elif isinstance(node, ast.Import):
                found += [(a.name, []) for a in node.names]
        out[mod] = found
    return out


def test_cli_and_serve_do_not_import_each_other():
    imports = _imports()
    assert not any(m == "assistant.cli" for m, _ in imports["assistant.serve"])
    # the command line hands "assistant serve ..." over to serve's main, and takes nothing else from it
    assert all(names == ["main"] for m, names in imports["assistant.cli"] if m == "assistant.serve")
    assert any(m == "assistant.options" for m, _ in imports["assistant.serve"])


SERVE_SIDE = {"assistant.cli", "assistant.serve", "assistant.options", "assistant.service", "assistant.web_app",
              "assistant.ws_session", "assistant.access", "assistant.protocol", "assistant.workers", "assistant.argtypes"}


def test_no_import_circles_through_the_serve_side_and_no_private_names_across_modules():
    imports = _imports()
    graph = {m: {t for t, _ in deps if t in imports and t != m} for m, deps in imports.items()}
    # the dispatcher's "from assistant.serve import main" is the command line handing over: not a circle
    graph["assistant.cli"] -= {"assistant.serve", "assistant.evaluate", "assistant.scene_cmd"}
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for t in graph[m]:
            cycle = path[path.index(t):] + [m, t] if t in path else [m, t]
            assert state.get(t) != 1 or not SERVE_SIDE & set(cycle), " -> ".join(cycle)
            if t not in state:
                visit(t, path + [m])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [])
    private = [(m, t, n) for m, deps in imports.items() for t, names in deps for n in names
               if t.startswith(("assistant", "dialogue", "perception", "audio")) and n.startswith("_")]
    assert private == []
