"""Loading an MJCF model: one clear error for a missing file, a bad model or any warning."""

from __future__ import annotations

import warnings
from pathlib import Path

import mujoco

from cbl.errors import CblPlantError


def load_model(path: Path) -> mujoco.MjModel:
    """Compile ``path``; a missing file, a compile error or a MuJoCo warning is a CblPlantError."""
    if not path.is_file():
        raise CblPlantError(f"{path}: no such MJCF file")
    heard: list[str] = []
    old = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(heard.append)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as e:
        raise CblPlantError(f"{path}: not a valid MJCF model: {_one_line(str(e))}") from None
    finally:
        mujoco.set_mju_user_warning(old)
    heard += [str(w.message) for w in caught]
    if heard:
        raise CblPlantError(f"{path}: MuJoCo warned while loading: {_one_line(heard[0])}")
    return model


def _one_line(text: str) -> str:
    return " ".join(text.split())
