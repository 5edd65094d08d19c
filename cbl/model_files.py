"""The files an MJCF model reads: the model, the files it includes, and the assets it loads.

For the robot description's hash (a saved run names the robot it ran on): an edited mesh or an
included body file is another robot, as much as an edited ``robot.toml``. The model is read as
XML only (the standard library; nothing is executed, MuJoCo is not imported). The paths follow
MuJoCo's rules: an ``<include file>`` is relative to the main model's folder; a mesh, height
field or skin file to ``<compiler meshdir>``, a texture to ``texturedir``, both defaulting to
``assetdir``, each relative to the main model's folder unless absolute; ``strippath`` keeps the
file name alone. Where that file does not exist but one of that name beside the file that names
it does, MuJoCo 4 reads that one, and so is it listed. A file that is missing or not XML is
listed as it is (MuJoCo reports it when the plant loads the model).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

# the elements that load an asset file: tag -> (its file attributes, the compiler folder)
_ASSETS: dict[str, tuple[tuple[str, ...], str]] = {
    "mesh": (("file",), "meshdir"),
    "hfield": (("file",), "meshdir"),
    "skin": (("file",), "meshdir"),
    "texture": (("file", "fileright", "fileleft", "fileup", "filedown", "filefront",
                 "fileback"), "texturedir"),
}
MAX_INCLUDES = 256  # a guard against an include cycle


def model_files(model: Path) -> list[Path]:
    """``model`` first, then every file it includes (depth first, in document order), then the
    asset files they load (file by file, in document order), each once."""
    root = model.parent
    xml_files: list[Path] = []
    trees: list[tuple[Path, ET.Element]] = []  # (its file's folder, the parsed file)
    todo = [model]
    while todo and len(xml_files) < MAX_INCLUDES:
        f = todo.pop(0)
        if f in xml_files:
            continue
        xml_files.append(f)
        tree = _parse(f)
        if tree is None:
            continue
        trees.append((f.parent, tree))
        todo[:0] = [_found(root, "", f.parent, e.get("file")) for e in tree.iter("include")
                    if e.get("file")]
    dirs = _compiler_dirs([t for _, t in trees])
    assets: list[Path] = []
    for here, tree in trees:
        for e in tree.iter():
            if e.tag not in _ASSETS:
                continue
            attrs, folder = _ASSETS[e.tag]
            for a in attrs:
                name = e.get(a)
                if not name:
                    continue
                if dirs["strippath"] == "true":
                    name = Path(name.replace("\\", "/")).name
                p = _found(root, dirs[folder], here, name)
                if p not in assets and p not in xml_files:
                    assets.append(p)
    return xml_files + assets


def _parse(f: Path) -> ET.Element | None:
    try:
        return ET.parse(f).getroot()
    except (OSError, ET.ParseError):
        return None


def _compiler_dirs(trees: list[ET.Element]) -> dict[str, str]:
    """meshdir, texturedir (assetdir where unset) and strippath ("true"/"false") of the
    ``<compiler>`` elements, the last one that sets an attribute winning."""
    got: dict[str, str] = {}
    for tree in trees:
        for c in tree.iter("compiler"):
            got.update(c.attrib)
    asset = got.get("assetdir", "")
    return {"meshdir": got.get("meshdir", asset), "texturedir": got.get("texturedir", asset),
            "strippath": got.get("strippath", "false").lower()}


def _found(root: Path, folder: str, here: Path, name: str) -> Path:
    """``name`` by the main model's folder (``root``, then ``folder``), else beside the file
    that names it (``here``), where only that exists: MuJoCo 4 tries them in that order."""
    first = _under(root, folder, name)
    if first.is_file():
        return first
    second = _under(here, "", name)
    return second if second.is_file() else first


def _under(root: Path, folder: str, name: str) -> Path:
    p = Path(name)
    if p.is_absolute():
        return p
    d = Path(folder)
    return (d if d.is_absolute() else root / d) / p
