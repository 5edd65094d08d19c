"""What ``cbl learn`` leaves in its output folder, from the saved trial documents.

``curves.csv`` (condition, episode, mean, spread, trials), ``figure.png`` (Fig. 5 style),
``summary.json`` (per condition), ``policy.json`` (the last trial's learned policy of the last
condition that has a procedural policy, else of the last condition; and one per condition under
``CONDITION/``), the greedy declarative policy as ``policy.txt``, ``policy.dot``
and ``policy.png`` (Fig. 4 style), the procedural tree as ``tree.txt`` and ``tree.png``
(Fig. 8 style).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from cbl.errors import CblUsageError
from cbl.lang.checked import CheckedProgram
from cbl.learn import figures
from cbl.learn.curves import (Curve, curve_of, curves_csv, goal_share_at_plateau, greedy_per_scene,
                              shared_optima, summary_of)
from cbl.learn.store import save_policy


@dataclass(frozen=True)
class Reference:
    """Another run drawn beside this one (``--reference``): its curves.csv, one curve per
    condition, the program each condition learns and, per program and scene, the optima its
    summary.json lends."""

    path: str
    curves: dict[str, Curve]  # in curves.csv's order
    programs: dict[str, str]  # condition -> program, from summary.json (empty without one)
    optima: dict[str, dict[str, float]]

    def curve_for(self, program: str) -> Curve:
        """The curve drawn beside a run of ``program``: the reference's first condition that
        learns it (a Fig. 6 run beside Fig. 5's staged, not beside its flat), else its first."""
        same = [c for name, c in self.curves.items() if self.programs.get(name) == program]
        return (same or list(self.curves.values()))[0]


def _write(path: Path, text: str) -> None:
    """A report file, atomically (a full disk leaves the earlier one, and says which)."""
    from cbl.learn.store import write_atomic

    write_atomic(path, text.encode("utf-8"), "report file")


def read_reference(path: str) -> Reference:
    """Read a ``--reference`` run, once, before any trial runs: a bad one is a usage error
    now, not after the learning."""
    programs, optima = _reference_summary(path)
    return Reference(path, _reference_curves(path), programs, optima)


POLICY_FILES = ("policy.json", "policy.txt", "policy.dot", "policy.png", "tree.txt", "tree.png")
TOP_FILES = ("curves.csv", "summary.json", "figure.png")


def report_files(out: Path, conditions: Sequence[str]) -> list[Path]:
    """Every file :func:`write_report` may write for these conditions."""
    return [*(out / n for n in (*TOP_FILES, *POLICY_FILES)),
            *(out / c / n for c in conditions for n in POLICY_FILES)]


def report_problem(out: Path, conditions: Sequence[str], reads: Sequence[Path]) -> str | None:
    """Why the report cannot be written into ``out``, checked before any trial runs: one of its
    files is a file the run reads (the program, an import, the ``--reference``), or holds
    something a report would not (a file of someone else's that happens to bear its name).
    In a folder of an earlier ``cbl learn`` run (``trials/`` in it) its own files are
    replaced; elsewhere only where they are what the report writes, or empty."""
    import os

    read = {os.path.realpath(r): r for r in reads}
    ours = (out / "trials").is_dir()
    strange = []
    for f in report_files(out, conditions):
        if not (f.is_file() or f.is_symlink()):
            continue
        if os.path.realpath(f) in read:
            return (f"--out {out}: the report's {f.relative_to(out)} would replace "
                    f"{read[os.path.realpath(f)]}, which this run reads (use another --out)")
        if f.is_file() and f.stat().st_size and not _is_report_file(f, ours):
            strange.append(str(f.relative_to(out)))
    if strange:
        shown = ", ".join(strange[:4]) + (f" and {len(strange) - 4} more" if len(strange) > 4 else "")
        why = ("they are not what a cbl learn report holds" if ours else
               "nothing there shows they are a cbl learn report's (no trials/ folder of a run)")
        return (f"--out {out} holds {shown}, which the report would replace, and {why}: remove "
                "them, or name an empty or new folder")
    return None


def _is_report_file(f: Path, in_a_run: bool) -> bool:
    """Whether ``f`` holds what the report writes under its name. JSON and CSV are read; the
    text and images of a folder that holds an earlier run's trials are taken for its own."""
    from cbl.outputs import is_policy_file, json_object

    if f.name == "policy.json":
        return is_policy_file(f)
    if f.name == "summary.json":
        doc = json_object(f)
        return doc is not None and all(isinstance(v, dict) and "trials" in v for v in doc.values())
    if f.name == "curves.csv":
        try:
            with f.open(encoding="utf-8") as fh:
                return fh.readline().strip().startswith("condition,episode,mean,spread")
        except (OSError, UnicodeDecodeError):
            return False
    if f.suffix == ".png":
        try:
            with f.open("rb") as fh:
                return fh.read(8) == b"\x89PNG\r\n\x1a\n" and in_a_run
        except OSError:
            return False
    return in_a_run


def write_report(checked: CheckedProgram, docs: Mapping[str, Sequence[dict[str, Any]]], out: Path,
                 *, reference: Reference | None = None) -> tuple[list[Path], dict[str, Any]]:
    """Write the run's outputs; returns the files written and the summary (``summary.json``'s
    content; empty when no condition has trials)."""
    written: list[Path] = []
    curves: list[Curve] = []
    summary: dict[str, Any] = {}
    # conditions that learn the same program (staged, concurrent) share its optimum
    optima = shared_optima(docs, {n: checked.experiments[n].program for n in docs})
    # and a reference run of that program lends its own: a run that stops exploring (Fig. 6)
    # may never see a scene's best, and normalised by its own best it would look better
    lent = reference.optima if reference else {}
    for name, ds in docs.items():
        if not ds:
            continue
        prog = checked.programs[checked.experiments[name].program]
        eps = prog.learn.epsilon if prog.learn else 0.0
        optimum, measured_in = optima[name]
        if prog.name in lent:
            ref_best = lent[prog.name]
            optimum = {s: max(optimum.get(s, 0.0), ref_best.get(s, 0.0)) for s in {*optimum, *ref_best}}
            measured_in = [*measured_in, reference.path]
        c = curve_of(name, ds, eps, optimum)
        curves.append(c)
        summary[name] = summary_of(c)
        summary[name]["program"] = prog.name
        summary[name]["trial_numbers"] = [d["plan"]["trial"] for d in ds]  # the trials reported
        plants = {json.dumps(d["plan"].get("plant"), sort_keys=True) for d in ds}
        if len(plants) == 1 and ds[0]["plan"].get("plant"):  # (older trial files name none)
            summary[name]["plant"] = ds[0]["plan"]["plant"]
        summary[name]["optimum_from"] = measured_in
        summary[name]["greedy"] = greedy_per_scene(ds, optimum)
        summary[name]["goal_share_at_plateau"] = goal_share_at_plateau(ds, len(c.mean))
        written += _policy_outputs(checked, name, ds[-1], out / name)
    if not curves:
        return written, {}
    _write(out / "curves.csv", curves_csv(curves))
    _write(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    first_program = checked.experiments[next(iter(docs))].program
    figures.plot_curves(curves, out / "figure.png",
                        reference=reference.curve_for(first_program) if reference else None)
    written += [out / "curves.csv", out / "summary.json", out / "figure.png"]
    # the top level's policy answers `cbl query`: the last condition's that has a tree, if any
    with_tree = [n for n in docs if docs[n][-1]["policy"].get("procedural")]
    last = (with_tree or list(docs))[-1]
    top = _policy_outputs(checked, last, docs[last][-1], out)
    for name in ("tree.txt", "tree.png"):  # an earlier run's, which this one's policy lacks
        if out / name not in top:
            (out / name).unlink(missing_ok=True)
    return written + top, summary


def _policy_outputs(checked: CheckedProgram, condition: str, doc: dict[str, Any], folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    policy = doc["policy"]
    prog = checked.programs[policy["meta"]["program"]]
    actions = [a.text for a in prog.actions]
    save_policy(folder / "policy.json", policy)
    edges = figures.policy_edges(doc.get("greedy", []))
    _write(folder / "policy.txt", figures.policy_table(policy.get("qtable"), actions))
    _write(folder / "policy.dot", figures.policy_dot(edges, prog.name))
    figures.plot_policy_graph(edges, folder / "policy.png", f"{prog.name}: greedy policy ({condition})")
    out = [folder / "policy.json", folder / "policy.txt", folder / "policy.dot", folder / "policy.png"]
    proc = _procedural(checked, policy)
    if proc is not None:
        views = {k: proc.view(k) for k in proc.models}
        tree = "\n\n".join(proc.describe(k, views[k]) for k in proc.models)
        _write(folder / "tree.txt", tree + "\n")
        figures.plot_trees([(k, v, proc.encoder, labels) for k, (v, labels) in views.items()],
                           folder / "tree.png", f"{prog.name}: procedural policy psi", tree)
        out += [folder / "tree.txt", folder / "tree.png"]
    return out


def _procedural(checked: CheckedProgram, policy: dict[str, Any]) -> Any:
    if not policy.get("procedural") or checked.robot is None:
        return None
    from cbl.learn.procedural import ProceduralPolicy

    return ProceduralPolicy.from_json(policy["procedural"], checked.robot, np.random.default_rng(0))


def _reference_summary(path: str) -> tuple[dict[str, str], dict[str, dict[str, float]]]:
    """(condition -> program, program -> scene -> the best reward per transition) of the
    reference run, from the ``summary.json`` beside its curves.csv (none there, or one from
    before summaries named their program: nothing lent)."""
    f = Path(path).parent / "summary.json"
    if not f.is_file():
        return {}, {}
    try:
        doc = json.loads(f.read_text(encoding="utf-8"))
        out: dict[str, dict[str, float]] = {}
        programs: dict[str, str] = {}
        for name, cond in doc.items():
            prog = cond.get("program")
            if prog is None:
                continue
            programs[str(name)] = str(prog)
            best = out.setdefault(str(prog), {})
            for scene, v in cond["optimum_per_scene"].items():
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0:
                    raise ValueError(f"optimum_per_scene.{scene} = {v!r}")
                best[str(scene)] = max(best.get(str(scene), 0.0), float(v))
    except (OSError, ValueError, TypeError, KeyError, AttributeError) as e:
        raise CblUsageError(f"--reference {path}: {f} is not a summary.json of cbl learn ({e})") from None
    return programs, out


def _reference_curves(path: str) -> dict[str, Curve]:
    try:
        rows = list(csv.DictReader(Path(path).open(encoding="utf-8")))
        by: dict[str, list[tuple[int, float, float, int]]] = {}
        for r in rows:
            by.setdefault(r["condition"], []).append(
                (int(r["episode"]), float(r["mean"]), float(r["spread"]), int(r["trials"])))
    except (OSError, KeyError, ValueError, TypeError, UnicodeDecodeError, csv.Error) as e:
        # (a short row leaves None in its missing columns: TypeError)
        raise CblUsageError(f"--reference {path}: not a curves.csv ({e})") from None
    if not by:
        raise CblUsageError(f"--reference {path}: no rows")
    out = {}
    for name, pts in by.items():
        pts.sort()
        out[name] = Curve(name, np.array([p[1] for p in pts]), np.array([p[2] for p in pts]),
                          pts[0][3], (), {}, 0.2)
    return out
