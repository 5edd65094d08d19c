"""Shared fixtures. Other test modules may append fixtures here."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PROGRAMS = REPO / "programs"


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


@pytest.fixture(scope="session")
def programs_dir() -> Path:
    return PROGRAMS


@pytest.fixture(scope="session")
def dexter():
    from cbl.robot import robot_by_name

    return robot_by_name("dexter")


@pytest.fixture(scope="session")
def spec_text() -> str:
    """The examples of LANGUAGE.md s.3-6 as one program."""
    from cbl_spec_examples import SPEC_PROGRAM

    return SPEC_PROGRAM
