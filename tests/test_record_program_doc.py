"""The program as a document in the recording: numbered actions, rules, and its sub-programs."""

from __future__ import annotations

from pathlib import Path

from cbl.lang.load import load_program
from cbl.record.program_doc import document, programs_under

PROGRAMS = Path(__file__).parent / "programs" / "planar.cbl"


def test_sub_programs_follow_their_caller():
    c = load_program(PROGRAMS)
    assert programs_under(c, "reach_touch") == ["reach_touch", "saccade_track"]
    assert programs_under(c, "reach_only") == ["reach_only"]


def test_document_numbers_the_actions():
    text = document(load_program(PROGRAMS), "reach_touch")
    assert "program reach_touch" in text and "program saccade_track" in text
    assert "    1: touch(f, hand) <| reach(x, arm)" in text
    assert "(_, -, -) => saccade_track" in text
    assert "goal (_, _, 1)" in text and "limit 12" in text
