"""Robot descriptions as data: ``robots/NAME/robot.toml`` -> resources, classes, features, scenes.

A description is plain TOML (see ``robots/README.md``); nothing in it is executed. Loading
validates every key and reports the first problem as one :class:`CblResourceError` naming the
file and the key. Sections a plant needs (``[mujoco]``, per-resource ``mujoco`` tables) are kept
as plain dictionaries for that plant to interpret.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from cbl.errors import CblResourceError
from cbl.tables import Tables

PREDICATE_SYMBOLS = ("X", "-", "0", "1")
DESCRIPTION_FILE = "robot.toml"


# the plants whose tables a description may hold ([mujoco], effectors' mujoco = {...}); the
# registry of plants (cbl.plants.PLANTS) is these
PLANT_KINDS = ("mujoco", "kinematic", "planar")


@dataclass(frozen=True)
class TypeDef:
    name: str
    dim: int | None  # None: the dimension depends on the resource (theta: n joints)
    doc: str = ""
    references: tuple[str, ...] = ()  # the named references its signals have (q: center)


@dataclass(frozen=True)
class SensorDef:
    name: str
    type: str
    coupled: str | None = None  # the effector this sensor belongs to
    doc: str = ""
    plant: Mapping[str, Any] = field(default_factory=dict, compare=False)


@dataclass(frozen=True)
class EffectorDef:
    name: str
    type: str
    doc: str = ""
    plant: Mapping[str, Any] = field(default_factory=dict, compare=False)
    mount: str | None = None  # the effector this one is mounted on (a hand on its arm)


@dataclass(frozen=True)
class FeatureDef:
    """A context feature: ``continuous`` (a real vector of ``dim``) or ``discrete`` (``values``)."""

    name: str
    kind: str
    dim: int = 1
    values: tuple[str, ...] = ()
    doc: str = ""


@dataclass(frozen=True)
class Range:
    low: tuple[float, ...]
    high: tuple[float, ...]


@dataclass(frozen=True)
class SceneDef:
    """A context an episode can be drawn from: an object whose radius, position and velocity
    are drawn uniformly from ranges (metres, metres per second, robot frame)."""

    name: str
    radius: Range
    position: Range
    velocity: Range
    doc: str = ""


@dataclass(frozen=True)
class Robot:
    name: str
    path: Path
    types: Mapping[str, TypeDef]
    sensors: Mapping[str, SensorDef]
    effectors: Mapping[str, EffectorDef]
    classes: Mapping[str, tuple[str, ...]]
    features: Mapping[str, FeatureDef]
    scenes: Mapping[str, SceneDef]
    plant: Mapping[str, Any] = field(default_factory=dict, compare=False)
    doc: str = ""

    @property
    def resources(self) -> dict[str, str]:
        """Every sensor and effector name -> its type."""
        out = {n: s.type for n, s in self.sensors.items()}
        out.update({n: e.type for n, e in self.effectors.items()})
        return out

    def class_type(self, cls: str) -> str:
        return self.resources[self.classes[cls][0]]

    def sensors_of(self, type_: str) -> tuple[str, ...]:
        return tuple(n for n, s in self.sensors.items() if s.type == type_)

    def effectors_of(self, type_: str) -> tuple[str, ...]:
        return tuple(n for n, e in self.effectors.items() if e.type == type_)

    def coupled_sensor(self, sensor_type: str, effector: str) -> str | None:
        """The sensor of ``sensor_type`` coupled to ``effector``, if there is one."""
        for n, s in self.sensors.items():
            if s.type == sensor_type and s.coupled == effector:
                return n
        return None


# --- loading --------------------------------------------------------------------------------


def load_robot(directory: str | Path) -> Robot:
    """Load and validate ``DIRECTORY/robot.toml``."""
    d = Path(directory)
    f = d / DESCRIPTION_FILE
    if not f.is_file():
        raise CblResourceError(f"{f}: no robot description ({DESCRIPTION_FILE}) in {d}")
    try:
        raw = tomllib.loads(f.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise CblResourceError(f"{f}: not valid TOML: {e}") from None
    return _Reader(f).robot(raw, d)


def description_files(robot: Robot, plant: str | None = None) -> list[Path]:
    """The files that describe ``robot`` to ``plant``: its ``robot.toml``, then the model file
    that plant's table names (``[mujoco] model = "dexter.xml"``), where there is one, and the
    files that model includes and loads (:func:`cbl.model_files.model_files`)."""
    files = [robot.path / DESCRIPTION_FILE]
    table = robot.plant.get(plant) if plant is not None else None
    model = table.get("model") if isinstance(table, Mapping) else None
    if isinstance(model, str) and (robot.path / model).is_file():
        from cbl.model_files import model_files

        files.extend(model_files(robot.path / model))
    return files


def find_robot(name: str, near: str | Path | None = None) -> Path | None:
    """The folder of robot ``name``: ``robots/NAME`` beside ``near`` (a program's folder, and
    its parents), then the robots installed with CBL."""
    if near is not None:
        start = Path(near).resolve()
        for d in (start, *start.parents):
            cand = d / "robots" / name
            if (cand / DESCRIPTION_FILE).is_file():
                return cand
            if cand.is_dir():  # not passed over for another robot of that name
                raise CblResourceError(f"{cand / DESCRIPTION_FILE}: no such file (the folder of "
                                       f"robot '{name}' holds its description there)")
    cand = installed_robots() / name
    if (cand / DESCRIPTION_FILE).is_file():
        return cand
    return None


def known_robots(near: str | Path | None = None) -> list[str]:
    names: set[str] = set()
    dirs = [installed_robots()]
    if near is not None:
        start = Path(near).resolve()
        dirs += [d / "robots" for d in (start, *start.parents)]
    for base in dirs:
        if base.is_dir():
            names.update(p.name for p in base.iterdir() if (p / DESCRIPTION_FILE).is_file())
    return sorted(names)


def installed_robots() -> Path:
    """``robots/`` of the repository, or ``cbl/robots`` inside an installed wheel."""
    here = Path(__file__).resolve().parent
    repo = here.parent / "robots"
    if (repo / "dexter" / DESCRIPTION_FILE).is_file():
        return repo
    try:
        import cbl.robots as pkg  # the data package of an installed wheel

        return Path(next(iter(pkg.__path__)))
    except (ImportError, StopIteration):
        return repo


_cache: dict[Path, Robot] = {}


def robot_by_name(name: str, near: str | Path | None = None) -> Robot:
    d = find_robot(name, near)
    if d is None:
        from cbl.errors import did_you_mean

        raise CblResourceError(f"unknown robot '{name}'{did_you_mean(name, known_robots(near))}")
    d = d.resolve()
    if d not in _cache:
        _cache[d] = load_robot(d)
    if _cache[d].name != name:
        raise CblResourceError(f"{d / DESCRIPTION_FILE}: key 'name': is '{_cache[d].name}', "
                               f"but its folder is found as robot '{name}'")
    return _cache[d]


class _Reader(Tables):
    """Validates the TOML tables one key at a time, naming the key on failure."""

    def floats(self, v: Any, key: str, n: int | None = None) -> tuple[float, ...]:
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            v = [v]
        if not isinstance(v, list) or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v
        ):
            raise self.fail(key, "must be a number or a list of numbers")
        if n is not None and len(v) != n:
            raise self.fail(key, f"must have {n} numbers, not {len(v)}")
        if not all(math.isfinite(x) for x in v):
            raise self.fail(key, "must be finite numbers (not nan or inf)")
        return tuple(float(x) for x in v)

    def range(self, raw: Mapping[str, Any], key: str, n: int) -> Range:
        v = raw.get(key.rsplit(".", 1)[-1])
        if not isinstance(v, list) or len(v) != 2:
            raise self.fail(key, "must be [low, high]")
        lo, hi = self.floats(v[0], key, n), self.floats(v[1], key, n)
        if any(a > b for a, b in zip(lo, hi)):
            raise self.fail(key, "low above high")
        return Range(lo, hi)

    def ident(self, name: str, key: str) -> str:
        if not name.isidentifier() or not name.isascii():
            raise self.fail(key, f"'{name}' is not an identifier")
        return name

    def _known(self, v: Mapping[str, Any], k: str, keys: tuple[str, ...],
               plant_tables: bool = False) -> None:
        """Every key of table ``k`` is one of ``keys`` (or, with ``plant_tables``, a plant's
        table of its own, ``mujoco = {...}``): a misspelt ``velocity`` would be a still scene."""
        from cbl.errors import did_you_mean

        for key, value in v.items():
            if key in keys or (plant_tables and key in PLANT_KINDS and isinstance(value, dict)):
                continue
            known = [*keys, *(PLANT_KINDS if plant_tables else ())]
            raise self.fail(f"{k}.{key}", "unknown key" + did_you_mean(key, known)
                            + (" (or a plant's table: " + ", ".join(PLANT_KINDS) + ")"
                               if plant_tables else ""))

    def robot(self, raw: Mapping[str, Any], d: Path) -> Robot:
        name = self.ident(self.string(raw, "name", "name"), "name")
        types = {}
        for t, v in self.table(raw, "types", "types").items():
            k = f"types.{self.ident(t, 'types')}"
            if not isinstance(v, dict):
                raise self.fail(k, "must be a table")
            self._known(v, k, ("dim", "doc", "references"))
            dim = v.get("dim")
            if dim is not None and (not isinstance(dim, int) or isinstance(dim, bool) or dim < 1):
                raise self.fail(f"{k}.dim", "must be a positive integer (or absent)")
            refs = v.get("references", [])
            if not isinstance(refs, list) or not all(isinstance(r, str) and r.isidentifier() for r in refs):
                raise self.fail(f"{k}.references", "must be a list of names")
            types[t] = TypeDef(t, dim, str(v.get("doc", "")), tuple(refs))

        effectors = {}
        for n, v in self.table(raw, "effectors", "effectors").items():
            k = f"effectors.{self.ident(n, 'effectors')}"
            if not isinstance(v, dict):
                raise self.fail(k, "must be a table")
            self._known(v, k, ("type", "doc", "mount"), plant_tables=True)
            t = self.string(v, "type", f"{k}.type")
            if t not in types:
                raise self.fail(f"{k}.type", f"unknown type '{t}'")
            effectors[n] = EffectorDef(n, t, str(v.get("doc", "")), _plant(v))
        for n, v in self.table(raw, "effectors", "effectors").items():
            m = v.get("mount")
            if m is not None and (not isinstance(m, str) or m not in effectors or m == n):
                raise self.fail(f"effectors.{n}.mount", f"unknown effector '{m}'")
            if m is not None:
                e = effectors[n]
                effectors[n] = EffectorDef(e.name, e.type, e.doc, e.plant, m)

        sensors = {}
        for n, v in self.table(raw, "sensors", "sensors").items():
            k = f"sensors.{self.ident(n, 'sensors')}"
            if not isinstance(v, dict):
                raise self.fail(k, "must be a table")
            if n in effectors:
                raise self.fail(k, f"'{n}' is already an effector")
            self._known(v, k, ("type", "doc", "coupled"), plant_tables=True)
            t = self.string(v, "type", f"{k}.type")
            if t not in types:
                raise self.fail(f"{k}.type", f"unknown type '{t}'")
            c = v.get("coupled")
            if c is not None and c not in effectors:
                raise self.fail(f"{k}.coupled", f"unknown effector '{c}'")
            sensors[n] = SensorDef(n, t, c, str(v.get("doc", "")), _plant(v))

        resources = {**{n: s.type for n, s in sensors.items()},
                     **{n: e.type for n, e in effectors.items()}}
        classes = {}
        for n, v in self.table(raw, "classes", "classes", required=False).items():
            k = f"classes.{self.ident(n, 'classes')}"
            if n in resources or n in types:
                raise self.fail(k, f"'{n}' is already a resource or type")
            if not isinstance(v, list) or not v or not all(isinstance(x, str) for x in v):
                raise self.fail(k, "must be a non-empty list of resource names")
            for x in v:
                if x not in resources:
                    raise self.fail(k, f"unknown resource '{x}'")
            if len({resources[x] for x in v}) != 1:
                raise self.fail(k, "members must all have one type")
            classes[n] = tuple(v)

        features = {}
        for n, v in self.table(raw, "features", "features", required=False).items():
            k = f"features.{self.ident(n, 'features')}"
            if not isinstance(v, dict):
                raise self.fail(k, "must be a table")
            self._known(v, k, ("kind", "dim", "values", "doc"))
            kind = self.string(v, "kind", f"{k}.kind")
            if kind == "continuous":
                dim = v.get("dim", 1)
                if not isinstance(dim, int) or dim < 1:
                    raise self.fail(f"{k}.dim", "must be a positive integer")
                features[n] = FeatureDef(n, kind, dim, (), str(v.get("doc", "")))
            elif kind == "discrete":
                vals = v.get("values")
                if not isinstance(vals, list) or not vals or not all(isinstance(x, str) for x in vals):
                    raise self.fail(f"{k}.values", "must be a non-empty list of names")
                for x in vals:
                    self.ident(x, f"{k}.values")
                    if x in PREDICATE_SYMBOLS or x == "_":
                        raise self.fail(f"{k}.values", f"'{x}' is a predicate symbol")
                features[n] = FeatureDef(n, kind, 1, tuple(vals), str(v.get("doc", "")))
            else:
                raise self.fail(f"{k}.kind", f"must be 'continuous' or 'discrete', not '{kind}'")

        scenes = {}
        for n, v in self.table(raw, "scenes", "scenes", required=False).items():
            k = f"scenes.{self.ident(n, 'scenes')}"
            if not isinstance(v, dict):
                raise self.fail(k, "must be a table")
            self._known(v, k, ("radius", "position", "velocity", "doc"))
            radius = self.range(v, f"{k}.radius", 1)
            if radius.low[0] <= 0.0:
                raise self.fail(f"{k}.radius", "must be above 0 m")
            scenes[n] = SceneDef(
                n,
                radius,
                self.range(v, f"{k}.position", 3),
                self.range(v, f"{k}.velocity", 3) if "velocity" in v else Range((0.0,) * 3, (0.0,) * 3),
                str(v.get("doc", "")),
            )

        taken: dict[str, str] = {}
        for kind, names in (("type", types), ("resource", resources), ("class", classes),
                            ("feature", features)):
            for n in names:
                if n in taken and taken[n] != kind:
                    raise self.fail(n, f"'{n}' is both a {taken[n]} and a {kind}")
                taken[n] = kind
        language = ("name", "doc", "types", "sensors", "effectors", "classes", "features", "scenes")
        plant = {k: v for k, v in raw.items() if k not in language}
        for k in plant:  # a misspelt [scene.front] would be a plant's table, and no scene
            if k not in PLANT_KINDS:
                from cbl.errors import did_you_mean

                raise self.fail(k, "unknown table" + did_you_mean(k, [*language, *PLANT_KINDS])
                                + f" (the plants' tables are {', '.join(PLANT_KINDS)})")
        return Robot(name, d, types, sensors, effectors, classes, features, scenes, plant,
                     str(raw.get("doc", "")))


def _plant(v: Mapping[str, Any]) -> dict[str, Any]:
    """Per-resource tables for plants (``mujoco = {...}``), kept as plain data."""
    return {k: x for k, x in v.items() if k not in ("type", "coupled", "doc", "mount")}
