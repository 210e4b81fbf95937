"""Load scene graphs from files: the project's own JSON format and Visual Genome entries.

Project format (one image; ``"images": [...]`` of such objects for several)::

    {"format": "igsg-scene/1", "image_id": "demo", "image_size_wh": [1280, 720],
     "objects": [{"id": 1, "name": "cup", "aliases": ["mug"], "attributes": ["green"],
                  "box_xywh": [410, 300, 60, 70], "score": 0.93}],
     "relations": [{"subject": 1, "predicate": "on", "object": 2, "score": 0.8}]}

Visual Genome: a list of per-image entries as in ``scene_graphs.json`` (``image`` or
``image_id``; objects with ``object_id``, ``names``, ``x, y, w, h``, ``attributes``;
relationships with ``subject_id``/``object_id`` or nested ``subject``/``object`` dicts as in
``relationships.json``). Predicates in any case. A file holding many images needs an image id.
"""
from __future__ import annotations

import json
import math
import re
import stat
from pathlib import Path
from typing import Any

from perception.language.lexicon import normalise_name, normalise_predicate
from perception.scene import ObjectId, Relation, SceneGraph, SceneObject

__all__ = ["SceneError", "load_scene", "load_json_file", "scene_from_dict", "scene_to_dict", "parse_image_id", "MAX_SCENE_BYTES",
           "MAX_OBJECTS", "MAX_ID_DIGITS", "MAX_IMAGE_SIDE_PX", "MAX_WORDS_PER_OBJECT", "MAX_SCENE_WORDS"]

MAX_SCENE_BYTES = 1 << 30        # a scene file larger than 1 GiB is refused before reading
MAX_OBJECTS = 10_000             # matching is interactive up to here (scripts/bench_grounding.py); beyond, refused
MAX_ID_DIGITS = 18               # integer ids fit in 64 bits
MAX_IMAGE_SIDE_PX = 1_000_000
MAX_WORDS_PER_OBJECT = 256       # attributes (or names) of one object; a real one has a handful
MAX_SCENE_WORDS = 20_000         # distinct names, attributes and predicates: each is embedded once
_JSON_DEPTH = 64                 # scene files are a few levels deep; deeper is not a scene


class SceneError(ValueError):
    """A scene file that cannot be used; the message is one line naming file and place (control
    characters escaped, at most ``MAX_MESSAGE_CHARS``, whatever the file held)."""

    def __init__(self, message: str) -> None:
        text = message if message.isprintable() else "".join(c if c.isprintable() else ascii(c)[1:-1] for c in message)
        if len(text) > MAX_MESSAGE_CHARS:
            text = text[:MAX_MESSAGE_CHARS - 20] + f"... ({len(text)} characters)"
        super().__init__(text)


MAX_MESSAGE_CHARS = 400


def load_scene(path: str | Path, image_id: ObjectId | None = None) -> SceneGraph:
    """Read a scene file (project JSON or Visual Genome) and return one image's scene graph."""
    return scene_from_dict(load_json_file(path), image_id=image_id, source=str(path))


def load_json_file(path: str | Path) -> Any:
    """A JSON file's data: a regular file of at most ``MAX_SCENE_BYTES``, UTF-8, parsed by
    :func:`parse_json`; every failure a :class:`SceneError` of one line."""
    if str(path) == "":
        raise SceneError("expected a scene file, got an empty path")
    p = Path(path)
    try:
        st = p.stat()  # stat, not open: opening a FIFO would block until someone writes to it
    except FileNotFoundError:
        raise SceneError(f"scene file not found: {p}") from None
    except OSError as exc:
        raise SceneError(f"cannot read scene file {p}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise SceneError(f"expected a scene file, got a directory: {p}")
    if not stat.S_ISREG(st.st_mode):
        raise SceneError(f"expected a regular scene file, got {_file_kind(st.st_mode)}: {p}")
    if st.st_size > MAX_SCENE_BYTES:
        raise SceneError(f"expected a scene file of at most {MAX_SCENE_BYTES >> 20} MiB, got {st.st_size >> 20} MiB: {p}")
    try:
        with p.open("rb") as fh:
            raw = fh.read(MAX_SCENE_BYTES + 1)
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(f"cannot read scene file {p}: not UTF-8 text (byte {exc.start})") from None
    except MemoryError:
        raise SceneError(f"cannot read scene file {p}: not enough memory for {st.st_size >> 20} MiB") from None
    except OSError as exc:
        raise SceneError(f"cannot read scene file {p}: {exc.strerror or exc}") from None
    if len(raw) > MAX_SCENE_BYTES:
        raise SceneError(f"expected a scene file of at most {MAX_SCENE_BYTES >> 20} MiB: {p}")
    return parse_json(text, str(p))


def parse_json(text: str, source: str) -> Any:
    """JSON text to data, every failure one line: syntax (line, column), nesting deeper than a
    scene ever is, integers beyond Python's digit limit, and text that is not valid Unicode."""
    depth = _max_depth(text)
    if depth > _JSON_DEPTH:
        raise SceneError(f"{source}: expected JSON nested at most {_JSON_DEPTH} deep, got {depth}")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError(f"invalid JSON in {source} at line {exc.lineno}, column {exc.colno}: {exc.msg}") from None
    except (ValueError, RecursionError, MemoryError) as exc:  # "Exceeds the limit (4300 digits) ..."
        raise SceneError(f"invalid JSON in {source}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None


def _max_depth(text: str) -> int:
    """The deepest bracket nesting outside strings (a cheap scan; json.loads would recurse)."""
    if text.count("[") + text.count("{") <= _JSON_DEPTH:
        return 0
    depth = deepest = 0
    for m in _BRACKETS.finditer(text):
        tok = m.group()
        if tok in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif tok in "]}":
            depth -= 1
    return deepest


_BRACKETS = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def _file_kind(mode: int) -> str:
    for test, kind in ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "a special file"


def parse_image_id(text: str | None) -> ObjectId | None:
    """``--image-id`` as given: ASCII digits (at most 18) become an int, other text stays a
    string; anything else is one line."""
    if text is None:
        return None
    if not isinstance(text, str) or not text.strip() or len(text) > 200 or not _valid_text(text):
        raise SceneError(f"expected an image id (a number or a name of at most 200 characters), got {_short(text)}")
    t = text.strip()
    if re.fullmatch(r"[0-9]{1,%d}" % MAX_ID_DIGITS, t):
        return int(t)
    return t


def _valid_text(s: str) -> bool:
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _short(v: Any, n: int = 60) -> str:
    try:
        r = repr(v)
    except ValueError:  # an int too long for repr
        return f"an integer of over {MAX_ID_DIGITS} digits"
    return r if len(r) <= n else r[:n] + f"... ({len(r)} characters)"


def scene_from_dict(data: Any, image_id: ObjectId | None = None, source: str = "<data>") -> SceneGraph:
    entries = _entries(data, source)
    if not entries:
        raise SceneError(f"{source}: holds no scene")
    if image_id is None:
        if len(entries) > 1:
            ids = ", ".join(str(_entry_image_id(e, i)) for i, e in enumerate(entries))
            raise SceneError(f"{source} holds {len(entries)} images; choose one with an image id: {ids}")
        entry, index = entries[0], 0
    else:
        matches = [(e, i) for i, e in enumerate(entries) if str(_entry_image_id(e, i)) == str(image_id)]
        if not matches:
            ids = ", ".join(str(_entry_image_id(e, i)) for i, e in enumerate(entries))
            raise SceneError(f"{source}: no image with id {image_id}; valid ids: {ids}")
        entry, index = matches[0]
    where = f"{source} (image {_entry_image_id(entry, index)})"
    if not isinstance(entry.get("objects", []), list):
        raise SceneError(f"{where}: expected an 'objects' list, got {type(entry.get('objects')).__name__}")
    if "relationships" in entry or any("object_id" in o for o in entry.get("objects", []) if isinstance(o, dict)):
        return _from_vg(entry, where, source, _entry_image_id(entry, index))
    return _from_project(entry, where, source, _entry_image_id(entry, index))


def _entries(data: Any, source: str) -> list[dict]:
    if isinstance(data, dict) and "images" in data:
        data = data["images"]
    if isinstance(data, dict):
        data = [data]
    if not isinstance(data, list) or not all(isinstance(e, dict) for e in data):
        raise SceneError(f"{source}: expected a scene object or a list of them, got {type(data).__name__}")
    return data


def _entry_image_id(entry: dict, index: int) -> ObjectId:
    if "image_id" in entry:
        return _id(entry["image_id"], f"image #{index}: image_id")
    img = entry.get("image")
    if isinstance(img, dict) and "image_id" in img:
        return _id(img["image_id"], f"image #{index}: image.image_id")
    if isinstance(img, (int, str)) and not isinstance(img, bool):
        return _id(img, f"image #{index}: image")
    return index


def _image_size(entry: dict, where: str) -> tuple[int, int] | None:
    size = entry.get("image_size_wh")
    pairs = []
    if size is not None:
        if not (isinstance(size, (list, tuple)) and len(size) == 2):
            raise SceneError(f"{where}: expected image_size_wh as [width, height], got {size!r}")
        pairs.append((size[0], size[1]))
    for holder in (entry, entry.get("image") if isinstance(entry.get("image"), dict) else {}):
        if "width" in holder and "height" in holder:
            pairs.append((holder["width"], holder["height"]))
    for w, h in pairs[:1]:
        if any(isinstance(v, bool) or not isinstance(v, (int, float)) or not _finite(v) or not 0 < v <= MAX_IMAGE_SIDE_PX
               for v in (w, h)):
            raise SceneError(f"{where}: expected a positive image width and height of at most {MAX_IMAGE_SIDE_PX} pixels, "
                             f"got {_short([w, h])}")
        return (int(w), int(h))
    return None


def _finite(v: Any) -> bool:
    """A number that is finite as a float (a 401-digit integer is not)."""
    try:
        return math.isfinite(float(v))
    except (OverflowError, ValueError, TypeError):
        return False


def _box(raw: Any, where: str) -> tuple[float, float, float, float]:
    if not isinstance(raw, (list, tuple)) or len(raw) != 4:
        raise SceneError(f"{where}: expected box_xywh as [x, y, w, h], got {_short(raw)}")
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in raw):
        raise SceneError(f"{where}: expected four numbers in the box, got {_short(raw)}")
    if not all(_finite(v) and abs(float(v)) <= 1e9 for v in raw):
        raise SceneError(f"{where}: expected finite numbers of at most 1e9 in the box, got {_short(raw)}")
    x, y, w, h = (float(v) for v in raw)
    if w <= 0 or h <= 0:
        raise SceneError(f"{where}: expected a positive box width and height, got {_short(raw)}")
    return (x, y, w, h)


def _id(raw: Any, where: str) -> ObjectId:
    if isinstance(raw, bool) or not isinstance(raw, (int, str)):
        raise SceneError(f"{where}: expected an id that is a number or a string, got {_short(raw)}")
    if isinstance(raw, int) and not -(1 << 63) <= raw < (1 << 63):
        raise SceneError(f"{where}: expected an integer id that fits in 64 bits, got {_short(raw)}")
    if isinstance(raw, str) and (len(raw) > 200 or not _valid_text(raw)):
        raise SceneError(f"{where}: expected an id of at most 200 characters of valid Unicode, got {_short(raw)}")
    return raw


def _text(raw: str, where: str) -> str:
    """Text from a scene file must be valid Unicode (no lone surrogates) and of a sane length."""
    if not _valid_text(raw):
        raise SceneError(f"{where}: expected valid Unicode text, got {_short(raw)} (a lone surrogate)")
    if len(raw) > 1000:
        raise SceneError(f"{where}: expected a word or phrase of at most 1000 characters, got {len(raw)}")
    return raw


def _words(raw: Any, where: str = "") -> tuple[str, ...]:
    if raw is None:
        return ()
    if isinstance(raw, str):
        raw = [raw]
    if not isinstance(raw, (list, tuple)) or not all(isinstance(a, str) or (isinstance(a, (int, float))
                                                                         and not isinstance(a, bool) and _finite(a))
                                                     for a in raw):
        raise SceneError(f"{where}: expected a word or a list of words, got {_short(raw)}")
    if len(raw) > MAX_WORDS_PER_OBJECT:
        raise SceneError(f"{where}: expected at most {MAX_WORDS_PER_OBJECT} words in a list, got {len(raw)}")
    return tuple(dict.fromkeys(w for w in (" ".join(_text(str(a), where).lower().split()) for a in raw) if w))


def _from_project(entry: dict, where: str, source: str, image_id: ObjectId) -> SceneGraph:
    raw_objects = entry.get("objects")
    if not isinstance(raw_objects, list):
        raise SceneError(f"{where}: expected an 'objects' list, got {type(raw_objects).__name__}")
    if not isinstance(entry.get("relations", []), list):
        raise SceneError(f"{where}: expected a 'relations' list, got {type(entry.get('relations')).__name__}")
    objects: list[SceneObject] = []
    for i, o in enumerate(raw_objects):
        if not isinstance(o, dict):
            raise SceneError(f"{where}: object #{i} is not an object: {o!r}")
        oid = _id(o.get("id", i), f"{where}: object #{i}")
        label = f"{where}: object #{i} (id {oid})"
        if not isinstance(o.get("name", ""), str):
            raise SceneError(f"{label}: expected a name that is a string, got {_short(o.get('name'))}")
        name = normalise_name(_text(o.get("name", ""), label))
        if not name:
            raise SceneError(f"{label} has no name")
        if "box_xywh" not in o:
            raise SceneError(f"{label} '{name}' has no box_xywh")
        aliases = tuple(a for a in (normalise_name(a) for a in _words(o.get("aliases"), label)) if a and a != name)
        objects.append(SceneObject(id=oid, name=name, box_xywh=_box(o["box_xywh"], label),
                                   attributes=_words(o.get("attributes"), label),
                                   aliases=aliases, score=_score(o.get("score"), label)))
    return _finish(objects, _relations(entry.get("relations", []), ("subject", "object"), where), entry, source, image_id, where)


def _from_vg(entry: dict, where: str, source: str, image_id: ObjectId) -> SceneGraph:
    objects: dict[ObjectId, SceneObject] = {}

    def add(o: Any, label: str) -> ObjectId:
        if not isinstance(o, dict):
            raise SceneError(f"{label}: expected an object, got {o!r}")
        oid = o.get("object_id", o.get("id"))
        if oid is None:
            raise SceneError(f"{label} has no object_id")
        oid = _id(oid, label)
        if oid in objects:
            return oid
        names = [normalise_name(n) for n in _words(o.get("names") or o.get("name"), label)]
        names = list(dict.fromkeys(n for n in names if n))
        if not names:
            raise SceneError(f"{label} (id {oid}) has no name")
        if not all(k in o for k in ("x", "y", "w", "h")):
            raise SceneError(f"{label} (id {oid}) '{names[0]}' has no box (x, y, w, h)")
        raw = [o["x"], o["y"], o["w"], o["h"]]
        if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in raw):
            raise SceneError(f"{label} (id {oid}): expected numbers in x, y, w, h, got {raw!r}")
        box = _box([raw[0], raw[1], max(raw[2], 1), max(raw[3], 1)], f"{label} (id {oid})")  # VG has 0-wide boxes
        objects[oid] = SceneObject(id=oid, name=names[0], box_xywh=box, attributes=_words(o.get("attributes"), label),
                                   aliases=tuple(names[1:]))
        return oid

    for key in ("objects", "relationships"):
        if not isinstance(entry.get(key, []), list):
            raise SceneError(f"{where}: expected a '{key}' list, got {type(entry.get(key)).__name__}")
    for i, o in enumerate(entry.get("objects", [])):
        add(o, f"{where}: object #{i}")
    relations: list[Relation] = []
    for i, r in enumerate(entry.get("relationships", [])):
        label = f"{where}: relationship #{i}"
        if not isinstance(r, dict):
            raise SceneError(f"{label}: expected an object, got {r!r}")
        subj = add(r["subject"], label + " subject") if isinstance(r.get("subject"), dict) else r.get("subject_id")
        obj = add(r["object"], label + " object") if isinstance(r.get("object"), dict) else r.get("object_id")
        pred = normalise_predicate(_text(r.get("predicate", ""), label)) if isinstance(r.get("predicate", ""), str) else ""
        if not isinstance(subj, (int, str)) or not isinstance(obj, (int, str)) or subj not in objects or obj not in objects or not pred:
            continue  # VG has relationships to objects it does not list; they cannot be grounded
        relations.append(Relation(subj, pred, obj))
    return _finish(list(objects.values()), relations, entry, source, image_id, where)


def _relations(raw: Any, keys: tuple[str, str], where: str) -> list[Relation]:
    if not isinstance(raw, list):
        raise SceneError(f"{where}: expected a 'relations' list, got {type(raw).__name__}")
    out = []
    for i, r in enumerate(raw):
        label = f"{where}: relation #{i}"
        if not isinstance(r, dict) or keys[0] not in r or keys[1] not in r or not isinstance(r.get("predicate"), str) \
                or not r["predicate"].strip():
            raise SceneError(f"{label}: expected subject, predicate and object, got {r!r}")
        out.append(Relation(_id(r[keys[0]], label), normalise_predicate(_text(r["predicate"], label)), _id(r[keys[1]], label),
                            _score(r.get("score"), label)))
    return out


def _score(raw: Any, where: str) -> float | None:
    if raw is None:
        return None
    if isinstance(raw, bool) or not isinstance(raw, (int, float, str)) or not _finite(raw):
        raise SceneError(f"{where}: expected a finite number as score, got {_short(raw)}")
    return float(raw)


def _finish(objects: list[SceneObject], relations: list[Relation], entry: dict, source: str,
            image_id: ObjectId, where: str) -> SceneGraph:
    if len(objects) > MAX_OBJECTS:
        raise SceneError(f"{where}: holds {len(objects)} objects; at most {MAX_OBJECTS} are supported "
                         f"(each command would take seconds to minutes)")
    words = {w for o in objects for w in (o.name, *o.aliases, *o.attributes)} | {r.predicate for r in relations}
    if len(words) > MAX_SCENE_WORDS:
        raise SceneError(f"{where}: holds {len(words)} distinct names, attributes and predicates; at most {MAX_SCENE_WORDS}")
    ids = {o.id for o in objects}
    if len(ids) != len(objects):
        raise SceneError(f"{where}: object ids are not unique")
    for r in relations:
        for end in (r.subject_id, r.object_id):
            if end not in ids:
                raise SceneError(f"{where}: relation '{r.predicate}' names unknown object id {end!r}")
    return SceneGraph(objects=tuple(objects), relations=tuple(relations), image_size_wh=_image_size(entry, where),
                      image_id=image_id, source=source)


def scene_to_dict(scene: SceneGraph) -> dict:
    """The project format of a scene graph (inverse of :func:`scene_from_dict`)."""
    return {
        "format": "igsg-scene/1",
        "image_id": scene.image_id,
        "image_size_wh": list(scene.image_size_wh) if scene.image_size_wh else None,
        "objects": [{"id": o.id, "name": o.name, "aliases": list(o.aliases), "attributes": list(o.attributes),
                     "box_xywh": [round(v, 2) for v in o.box_xywh], **({"score": o.score} if o.score is not None else {})}
                    for o in scene.objects],
        "relations": [{"subject": r.subject_id, "predicate": r.predicate, "object": r.object_id,
                       **({"score": r.score} if r.score is not None else {})} for r in scene.relations],
    }
