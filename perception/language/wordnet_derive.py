"""Deriving the tables :class:`perception.language.wordnet.WordNet` reads from the WordNet 3.0 database,
through nltk's ``WordNetCorpusReader`` (seconds; done once, then cached by
:func:`perception.language.wordnet.load`; the database's files and format are
:mod:`perception.language.wordnet_source`'s): noun senses with their lemmas, lexicographer files, hypernyms,
part holonyms and whether they are proper names; tagged-use counts; parts of speech; and the kinds
WordNet's glosses give its young animals ("lamb: young sheep")."""
from __future__ import annotations

import os
import re
import shutil
import warnings
from pathlib import Path

from perception.language.wordnet_source import (FORMAT, LEXNAMES, NEEDED, OPTIONAL, WordNetError, atomic_write,
                                                lexnames_text, source_key)

__all__ = ["derive"]


def _corpus_copy(root: Path, where: Path) -> Path:
    """A copy of the database with ``lexnames`` under ``where/nltk_data/corpora/wordnet`` (nltk
    refuses files that resolve outside its data folders, so links would not do)."""
    dest = where / "nltk_data" / "corpora" / "wordnet"
    dest.mkdir(parents=True, exist_ok=True)
    for name in NEEDED + OPTIONAL:
        src = root / name
        if src.is_file() and (not (dest / name).is_file() or (dest / name).stat().st_size != src.stat().st_size):
            tmp = dest / f".{name}.tmp{os.getpid()}"
            shutil.copyfile(src, tmp)
            os.replace(tmp, dest / name)
    if not (dest / "lexnames").is_file():
        atomic_write(dest / "lexnames", lexnames_text())
    return dest


def derive(root: Path, where: Path) -> dict:
    """Reads the database through nltk (seconds) and returns the tables :class:`WordNet` uses."""
    try:   # nltk (a second to import) only here: a cached start never imports it
        import nltk
        from nltk.corpus.reader.wordnet import WordNetCorpusReader
    except ImportError:
        raise WordNetError("nltk is missing: install it with 'pip install nltk'") from None
    corpus = _corpus_copy(root, where)
    data_root = str(corpus.parents[1])
    if data_root not in nltk.data.path:
        nltk.data.path.append(data_root)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # "multilingual functions are not available": not used
        reader = WordNetCorpusReader(nltk.data.find("corpora/wordnet"), None)
    synsets = list(reader.all_synsets("n"))
    index = {s.offset(): i for i, s in enumerate(synsets)}
    lexnames = list(LEXNAMES)
    rows = []
    for s in synsets:
        hyp = [index[h.offset()] for h in s.hypernyms() + s.instance_hypernyms() if h.offset() in index]
        lemmas = list(dict.fromkeys(n.replace("_", " ").lower() for n in s.lemma_names()))
        parts = [index[h.offset()] for h in s.part_holonyms() if h.offset() in index]
        instance = int(bool(s.instance_hypernyms()) and not s.hypernyms())   # a proper name: "Warren Burger"
        rows.append([s.offset(), lexnames.index(s.lexname()), lemmas, hyp, parts, instance])
    for young, animal in _young_of(reader):      # "lamb: young sheep": a lamb is a kind of sheep
        row = rows[index[young.offset()]]
        if index[animal.offset()] not in row[3]:
            row[3].append(index[animal.offset()])
    nouns: dict[str, list[int]] = {}
    for name in reader.all_lemma_names("n"):
        key = name.replace("_", " ").lower()
        for s in reader.synsets(name, "n"):
            if name in s.lemma_names() or name.lower() in (n.lower() for n in s.lemma_names()):
                i = index[s.offset()]
                if i not in nouns.setdefault(key, []):
                    nouns[key].append(i)
    pos: dict[str, str] = {}
    for letter, tag in (("v", "v"), ("a", "a"), ("r", "r")):
        for name in reader.all_lemma_names(tag):
            key = name.replace("_", " ").lower()
            pos[key] = pos.get(key, "") + letter
    tagged: dict[tuple[str, int], int] = {}
    sense_index = corpus / "index.sense"
    if sense_index.is_file():        # "banana%1:13:00:: 07753592 2 1": lemma, offset, sense number, uses
        for line in sense_index.read_text(encoding="utf-8").splitlines():
            parts = line.split()
            if len(parts) >= 4 and "%1:" in parts[0]:
                tagged[(parts[0].split("%")[0].replace("_", " ").lower(), int(parts[1]))] = int(parts[3])
    counts = {k: [tagged.get((k, rows[i][0]), 0) for i in v] for k, v in nouns.items()}
    noun_exc = {}
    for line in (corpus / "noun.exc").read_text(encoding="utf-8").splitlines():
        parts = line.split()
        if len(parts) >= 2:
            noun_exc[parts[0].replace("_", " ")] = parts[1].replace("_", " ")
    return {"format": FORMAT, "source": source_key(root), "lexnames": lexnames, "synsets": rows,
            "nouns": nouns, "counts": counts, "pos": pos, "noun_exc": noun_exc}


_GLOSS_STOP = frozenset("under such e.g. especially that which with in from for as or and".split())


def _young_of(reader) -> list[tuple[object, object]]:
    """(young animal, animal) pairs read from the glosses of WordNet's young animals ("lamb: young
    sheep", "foal: a young horse", "calf: young of domestic cattle", "kitten: young domestic cat"),
    which WordNet files under "young mammal" rather than under their kind: the last animal noun
    after "young" and before a clause or preposition."""
    try:
        root = reader.synset("young.n.01")
    except Exception:   # another WordNet version without that synset: no such links
        return []
    out = []
    for s in root.closure(lambda x: x.hyponyms()):
        words = re.split(r"[;,(]", s.definition().lower())[0].split()
        if "young" not in words:
            continue
        words = words[words.index("young") + 1:]
        if words[:1] == ["of"]:
            words = words[1:]
        animal = None
        for w in words:
            if w in _GLOSS_STOP:
                break
            lemma = reader.morphy(w, "n")
            kinds = [x for x in reader.synsets(lemma, "n") if x.lexname() == "noun.animal"] if lemma else []
            if kinds:
                animal = kinds[0]
        if animal is not None and animal != s:
            out.append((s, animal))
    return out
