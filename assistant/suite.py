"""Evaluation suites: one JSON case per line, over scene files or photos.

Scene case: ``{"id", "scene", "image_id"?, "command", "target": id | null, "category"}``.
Image case: ``{"id", "image", "command", "target_box": [x, y, w, h] | null, "category"}``.
Paths are relative to the suite file (or to ``--scenes DIR``) unless absolute.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

__all__ = ["Case", "SuiteError", "load_suite", "CATEGORIES"]

CATEGORIES = ("clear", "vague", "wrong", "not_solvable")


class SuiteError(ValueError):
    """A suite line that cannot be used; the message names file and line."""


@dataclass(frozen=True)
class Case:
    id: str
    command: str
    category: str
    scene: Path | None = None
    image: Path | None = None
    image_id: int | str | None = None
    target: int | str | None = None
    target_box: tuple[float, float, float, float] | None = None
    note: str = ""
    position: int | None = None   # the case's place in its suite file (0-based): the simulated user's
                                  # wording is seeded by it, so a case reads the same alone or with others

    @property
    def kind(self) -> str:
        return "image" if self.image is not None else "scene"

    @property
    def source(self) -> Path:
        src = self.image if self.image is not None else self.scene
        if src is None:
            raise SuiteError(f"case {self.id}: has neither scene nor image")
        return src

    @property
    def expects_nothing(self) -> bool:
        return self.target is None and self.target_box is None


def load_suite(path: str | Path, scenes_dir: str | Path | None = None) -> list[Case]:
    p = Path(path)
    if not p.is_file():
        raise SuiteError(f"suite file not found: {p}")
    base = Path(scenes_dir) if scenes_dir else p.parent
    cases: list[Case] = []
    seen: set[str] = set()
    for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        where = f"{p} line {n}"
        try:
            raw = json.loads(line)
        except json.JSONDecodeError as exc:
            raise SuiteError(f"{where}: invalid JSON: {exc.msg}") from None
        if not isinstance(raw, dict):
            raise SuiteError(f"{where}: expected a JSON object, got {type(raw).__name__}")
        case = _case(raw, where, base)
        if case.id in seen:
            raise SuiteError(f"{where}: duplicate case id {case.id!r}")
        seen.add(case.id)
        cases.append(replace(case, position=len(cases)))
    return cases


def _case(raw: dict, where: str, base: Path) -> Case:
    cid = str(raw["id"]) if raw.get("id") is not None else where.rsplit(" ", 1)[-1]
    command = raw.get("command")
    if not isinstance(command, str) or not command.strip():
        raise SuiteError(f"{where}: expected a non-empty 'command', got {command!r}")
    category = raw.get("category", "clear")
    if category not in CATEGORIES:
        raise SuiteError(f"{where}: expected category among {', '.join(CATEGORIES)}, got {category!r}")
    has_scene, has_image = "scene" in raw, "image" in raw
    if has_scene == has_image:
        raise SuiteError(f"{where}: expected exactly one of 'scene' or 'image'")

    def resolve(value: object, key: str) -> Path:
        if not isinstance(value, str) or not value:
            raise SuiteError(f"{where}: expected a path in {key!r}, got {value!r}")
        q = Path(value)
        return q if q.is_absolute() else (base / q)

    for key in ("target", "image_id"):
        value = raw.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, str))):
            raise SuiteError(f"{where}: expected {key!r} to be an id (a number or a string) or null, got {value!r}")
    if has_scene:
        if "target" not in raw:
            raise SuiteError(f"{where}: expected 'target' (an object id, or null)")
        return Case(cid, command, category, scene=resolve(raw["scene"], "scene"), image_id=raw.get("image_id"),
                    target=raw["target"], note=str(raw.get("note", "")))
    if "target_box" not in raw:
        raise SuiteError(f"{where}: expected 'target_box' ([x, y, w, h], or null)")
    box = raw["target_box"]
    if box is not None:
        if not (isinstance(box, list) and len(box) == 4 and all(isinstance(v, (int, float)) for v in box)):
            raise SuiteError(f"{where}: expected target_box as [x, y, w, h], got {box!r}")
        box = tuple(float(v) for v in box)
    return Case(cid, command, category, image=resolve(raw["image"], "image"), target_box=box,
                note=str(raw.get("note", "")))
