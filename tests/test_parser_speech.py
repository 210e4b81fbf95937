"""Recogniser-style commands: a speaker's own clause before the object is not the object."""
from __future__ import annotations

import pytest

from perception.language.parser import parse


@pytest.mark.parametrize("text, described", [
    ("we need the red cup", "red cup"),
    ("then i can drawer", "drawer"),
    ("you know the cup on the table", "cup -on-> table"),
    ("they have a red cup on the table", "red cup -on-> table"),
    ("i want the cup", "cup"),
])
def test_speaker_clause_is_dropped(text, described):
    assert parse(text).describe() == described
