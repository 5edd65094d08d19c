"""Policy files: one JSON document per learned program (never pickle).

::

    {"format": "cbl-policy", "version": 2,
     "meta": {"program": NAME, "file_hash": "sha256:...", "seed": N, "episodes": N, ...},
     "qtable": QTABLE or null,          # cbl.learn.qlearning.QTable.to_json()
     "procedural": PROCEDURAL or null,  # cbl.learn.procedural.ProceduralPolicy.to_json()
     "references": {...} or null}       # the saccade reference memory, the runtime's own data

``save_policy`` validates what it writes and replaces the file atomically (a temporary file in
the same folder, flushed and fsynced, then ``os.replace``): a crash mid-write leaves the old
file. ``load_policy`` validates the whole document and raises :class:`CblDataError` with a
one-line reason (``FILE: qtable.entries[2].values: must have 5 items, not 4``).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

from cbl.control.sampled import SampleMemory
from cbl.errors import CblDataError
from cbl.learn import jsoncheck as jc
from cbl.learn.procedural_json import validate_procedural
from cbl.learn.qlearning import validate_qtable

FORMAT = "cbl-policy"
VERSION = 2  # 2: psi per objective (cbl.learn.procedural_json)
META_KEYS = {"program": str, "file_hash": str, "seed": int, "episodes": int}


def make_policy(*, program: str, file_hash: str, seed: int, episodes: int,
                qtable: dict[str, Any] | None = None, procedural: dict[str, Any] | None = None,
                references: dict[str, Any] | None = None,
                programs: dict[str, dict[str, Any]] | None = None, **meta: Any) -> dict[str, Any]:
    """A policy document; extra keyword arguments go into ``meta`` (JSON values).
    ``programs``: the Q-tables of the programs it runs as actions that learn too, by name
    (the key is left out when there are none)."""
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "meta": {"program": program, "file_hash": file_hash, "seed": seed, "episodes": episodes,
                 **meta},
        "qtable": qtable,
        "procedural": procedural,
        "references": references,
    }
    if programs:
        doc["programs"] = programs
    return doc


def source_hash(text: str | bytes) -> str:
    """``sha256:HEX`` of a program's source, for ``meta.file_hash``."""
    data = text.encode("utf-8") if isinstance(text, str) else text
    return "sha256:" + hashlib.sha256(data).hexdigest()


def save_policy(path: str | Path, policy: dict[str, Any]) -> None:
    """Validate ``policy`` and write it to ``path`` atomically."""
    path = Path(path)
    validate_policy(policy, "policy")
    try:
        text = json.dumps(policy, indent=1, allow_nan=False, sort_keys=False) + "\n"
    except (TypeError, ValueError) as e:
        raise CblDataError(f"{path}: the policy is not plain JSON data: {e}") from None
    write_atomic(path, text.encode("utf-8"))


def load_policy(path: str | Path) -> dict[str, Any]:
    """Read and validate a policy file."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise CblDataError(f"{path}: cannot read the policy file: {e.strerror or e}") from None
    try:
        d = json.loads(raw.decode("utf-8"), parse_constant=_no_constant)
    except UnicodeDecodeError:
        raise CblDataError(f"{path}: not a CBL policy file (not UTF-8 text)") from None
    except RecursionError:
        raise CblDataError(f"{path}: not a CBL policy file (nested too deeply)") from None
    except (json.JSONDecodeError, ValueError) as e:
        raise CblDataError(f"{path}: not a CBL policy file (not JSON: {e})") from None
    try:
        return validate_policy(d, "policy")
    except CblDataError as e:
        raise CblDataError(f"{path}: {e.message}") from None


def validate_policy(d: Any, where: str = "policy") -> dict[str, Any]:
    """Check a whole policy document; returns it unchanged."""
    d = jc.obj(d, where)
    if d.get("format") != FORMAT:
        raise jc.fail(f"{where}.format", f"must be '{FORMAT}' (this is not a CBL policy file)")
    version = jc.integer(jc.key(d, "version", where), f"{where}.version", 1)
    if version > VERSION:
        raise jc.fail(f"{where}.version", f"{version} is newer than this CBL reads ({VERSION})")
    unknown = set(d) - {"format", "version", "meta", "qtable", "procedural", "references",
                        "programs"}
    if unknown:
        raise jc.fail(where, f"unknown key(s) {', '.join(sorted(unknown))}")
    meta = jc.obj(jc.key(d, "meta", where), f"{where}.meta")
    for k, kind in META_KEYS.items():
        v = jc.key(meta, k, f"{where}.meta")
        if kind is int:
            jc.integer(v, f"{where}.meta.{k}", 0)
        else:
            jc.string(v, f"{where}.meta.{k}")
    if "robot" in meta:  # the robot it was learned on (cbl query reads it)
        jc.string(meta["robot"], f"{where}.meta.robot")
    if jc.key(d, "qtable", where) is not None:
        validate_qtable(d["qtable"], "qtable")
    if jc.key(d, "procedural", where) is not None:
        validate_procedural(d["procedural"], "procedural")
    if jc.key(d, "references", where) is not None:  # a sample memory per effector
        for effector, memory in jc.obj(d["references"], "references").items():
            try:
                SampleMemory.from_json(memory)
            except CblDataError as e:
                raise jc.fail(f"references.{effector}", e.message) from None
    for name, table in jc.obj(d.get("programs", {}), "programs").items():
        validate_qtable(table, f"programs.{name}")
    return d


def check_program(policy: dict[str, Any], program: str, file_hash: str | None = None) -> None:
    """CblDataError unless ``policy`` was learned for ``program`` (and, when given, the same
    source text)."""
    meta = policy["meta"]
    if meta["program"] != program:
        raise CblDataError(f"the policy is for program '{meta['program']}', not '{program}'")
    if file_hash is not None and meta["file_hash"] != file_hash:
        raise CblDataError(f"the policy was learned from another version of '{program}' "
                           f"({meta['file_hash'][:19]}..., now {file_hash[:19]}...)")


def write_atomic(path: Path, data: bytes, what: str = "policy file") -> None:
    """Write ``data`` to ``path`` through a temporary file, fsync and rename: all or nothing.
    ``what`` names the file in an error (``cannot write the policy file: ...``). A symbolic
    link is written through: its target gets the data, and the link stays a link. A file
    replaced keeps its permissions; a new one gets those open() would give it."""
    shown, path = path, Path(os.path.realpath(path))
    folder = path.parent
    try:
        mode = os.stat(path).st_mode & 0o7777
    except OSError:
        mode = _new_file_mode()
    try:  # (the temporary name is kept short: a long file name must still fit beside it)
        short = path.name.encode("utf-8")[:64].decode("utf-8", errors="ignore")  # bytes, not chars
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{short}.", suffix=".tmp")
    except OSError as e:
        raise CblDataError(f"{shown}: cannot write the {what}: {e.strerror or e}") from None
    try:
        if hasattr(os, "fchmod"):  # not mkstemp's 0600
            os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(e, OSError):
            raise CblDataError(f"{shown}: cannot write the {what}: {e.strerror or e}") from None
        raise
    _fsync_folder(folder)


def _new_file_mode() -> int:
    """0666 less the process's umask (read without changing it where /proc says it)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)  # elsewhere: read it by setting it, and put it back at once
    os.umask(mask)
    return 0o666 & ~mask


def _fsync_folder(folder: Path) -> None:
    """Make the rename itself durable where the platform allows it."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _no_constant(name: str) -> None:
    raise ValueError(f"{name} is not a number a policy file may hold")
