"""run a program or experiment on a robot (MuJoCo by default), learning where it learns, recorded to Rerun"""

from __future__ import annotations

import argparse
import json
import os
import socket
import sys
from pathlib import Path
from typing import Any

from cbl.commands import seed
from cbl.errors import CblUsageError
from cbl.lang.problems import words
from cbl.outputs import output_problem
from cbl.runtime.observer import Observer

DEFAULT_VIEWER = ("127.0.0.1", 9876)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="a .cbl file")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--experiment", metavar="NAME", help="run one trial of this experiment")
    what.add_argument("--program", metavar="NAME", help="run this program over --episodes")
    p.add_argument("--episodes", type=int, metavar="N",
                   help="episodes (default: the experiment's, or 5 for a program)")
    p.add_argument("--scene", action="append", metavar="NAME",
                   help="scene(s) to draw episodes from (repeatable; default: the stage's, or all)")
    p.add_argument("--seed", type=seed, default=0,
                   help="seed of the scenes' draws, exploration and psi's ties, with --trial (default 0)")
    p.add_argument("--trial", type=seed, default=0, help="which trial of the experiment (seeds it)")
    p.add_argument("--plant", default="mujoco", choices=("mujoco", "kinematic", "planar"),
                   help="mujoco: full physics (default); kinematic: the light model of docs/kinematic.md")
    p.add_argument("--physics-hz", type=float, metavar="HZ", help="MuJoCo physics rate (default 500)")
    p.add_argument("--control-hz", type=float, metavar="HZ", help="control rate (default 100)")
    p.add_argument("--policy", metavar="FILE", help="start from a learned policy (policy.json)")
    p.add_argument("--greedy", action="store_true", help="no exploration and no learning")
    p.add_argument("--save-policy", metavar="FILE", help="save the learned policy after every episode")
    p.add_argument("--progress", metavar="FILE",
                   help="where progress is saved after every episode (default: NAME.progress.json)")
    p.add_argument("--resume", action="store_true", help="continue from the saved progress")
    p.add_argument("--summary", metavar="FILE", help="write a per-episode JSON summary")
    rec = p.add_mutually_exclusive_group()
    rec.add_argument("--record", metavar="FILE.rrd", help="record to this file")
    rec.add_argument("--spawn", action="store_true", help="start the Rerun viewer and stream to it")
    rec.add_argument("--connect", metavar="URL", help="stream to a running viewer (rerun+http://...)")
    rec.add_argument("--no-record", action="store_true", help="record nothing")
    p.add_argument("--record-every", type=int, default=2, metavar="N",
                   help="record every N-th control tick (default 2)")


def run(args: argparse.Namespace) -> int:
    from cbl.lang.load import load_program

    for flag in ("episodes", "record_every"):
        v = getattr(args, flag)
        if v is not None and v < 1:
            raise CblUsageError(f"--{flag.replace('_', '-')} must be at least 1, not {v}")
    for flag in ("summary", "save_policy", "progress"):
        _check_output(getattr(args, flag), "--" + flag.replace("_", "-"))
    if args.connect is not None:
        from cbl.record.target import kind_of

        if kind_of(args.connect) != "grpc":  # (it wrote a file of that name, replacing one)
            raise CblUsageError(f"--connect {args.connect}: not a viewer's address (rerun+http://"
                                "HOST:PORT/proxy); to write a file, use --record FILE.rrd")
    from cbl.plants import rate_options

    options: dict[str, Any] = dict(rate_options(args.plant, args.physics_hz, args.control_hz))
    checked = load_program(args.file)
    if checked.robot is None:
        raise CblUsageError(f"{args.file} names no robot: nothing to run it on")
    plan, name = _plan(checked, args)

    from cbl.learn.store import load_policy, save_policy
    from cbl.learn.learner import learner_from_policy, new_learner
    from cbl.learn.plan import on_plant, with_program
    from cbl.learn.trial import run_trial

    plan = with_program(plan, args.file, checked)  # --resume goes on only with this program
    from cbl.plants import make_plant, run_params

    import numpy as np

    rng = np.random.default_rng([plan.seed, plan.trial])
    if args.policy:
        from cbl.errors import CblDataError

        try:
            learner = learner_from_policy(checked, load_policy(args.policy), rng)
        except CblDataError as e:
            where = str(args.policy)
            raise e if e.message.startswith(where) else CblDataError(f"{where}: {e.message}") from None
    else:
        learner = new_learner(checked, plan.program, rng)
    if learner.program.name != plan.program:
        raise CblUsageError(f"--policy is for program '{learner.program.name}', not '{plan.program}'")
    plant = make_plant(args.plant, checked.robot, **options)
    params = run_params(args.plant, checked.robot)
    plan = on_plant(plan, checked.robot, args.plant, sorted(options.items()))
    if args.policy or args.greedy:  # (a resume goes on only from the same start, the same way)
        from dataclasses import replace

        from cbl.learn.store import source_hash

        plan = replace(plan, greedy=bool(args.greedy),
                       start=source_hash(Path(args.policy).read_bytes()) if args.policy else "")
    progress = Path(args.progress or f"{name}.progress.json")
    _check_files(args, checked, progress, name)
    from cbl.learn.lock import hold

    for path in (progress, *([Path(args.summary)] if args.summary else [])):  # links followed
        real = Path(os.path.realpath(path))
        hold(real.with_name(f".{real.name}.lock"), str(path))
    saved, done = _saved_progress(progress, args.resume, plan, params)  # before any file opens
    first = len(saved)
    observers = []
    recorder = None if done else _recorder(args, checked, plan.program, plant, name, learner, first)
    if recorder is not None:
        if first:  # its timelines go on from the recording of the episodes before
            recorder.follow_on([(r["episode"], r["ticks"], r["time"]) for r in saved])
        observers.append(recorder)
    collect = _Collect(Path(args.summary) if args.summary else None, first)
    observers.append(collect)
    bar = _Bar(plan.episodes, name, first)

    def on_episode(rec) -> None:
        if args.save_policy:
            save_policy(args.save_policy, learner.to_policy(plan, rec.episode + 1))
        bar.advance(rec)

    recording_failed: CblUsageError | None = None
    try:
        with bar:
            doc = run_trial(checked, plan, plant, checkpoint=progress, resume=args.resume, params=params,
                            observers=tuple(observers), on_episode=on_episode, learner=learner,
                            explore=not args.greedy, learning=not args.greedy, greedy_runs=False)
    finally:
        collect.close()
        if recorder is not None:
            try:  # a viewer that went away: the run's own results are still reported and saved
                recorder.close()
            except CblUsageError as e:
                recording_failed = e
    records = doc["records"]
    goals = sum(r["goal"] for r in records)
    rpt = [r["reward"] / r["transitions"] if r["transitions"] else 0.0 for r in records]
    print(f"{name}: {len(records)} episodes on {args.plant}, goal reached in {goals}; "
          f"mean reward per transition {sum(rpt) / max(1, len(rpt)):.3f}"
          f" (last 10: {sum(rpt[-10:]) / max(1, len(rpt[-10:])):.3f})")
    if args.summary:
        collect.save()
        print(f"summary: {args.summary}")
    if args.save_policy:
        if done:  # a resumed run with nothing left to run (else each episode saved it)
            save_policy(args.save_policy, learner.to_policy(plan, len(records)))
        print(f"policy: {args.save_policy}")
    print(f"progress: {progress}")
    if recording_failed is not None:
        kept = ["progress", *(["summary"] if args.summary else []),
                *(["policy"] if args.save_policy else [])]
        print(f"cbl: {recording_failed.render()} (the run finished: its {words(kept, 'and')} "
              f"{'are' if len(kept) > 1 else 'is'} saved)", file=sys.stderr)
        return 1
    if recorder is not None:
        where = recorder.target if recorder.kind != "file" else str(Path(recorder.target).resolve())
        import shlex

        print(f"recording: {where}" + (f"  (open it with: cbl view {shlex.quote(recorder.target)})"
                                        if recorder.kind == "file" else "")
              + (f"; episodes {first} on (the episodes before are in the earlier recording)"
                 if first else ""))
    return 0


def _check_files(args, checked, progress: Path, name: str) -> None:
    """The files the run writes, all at once, before any is opened: none of them the same file
    as another or as the program's, none that holds something else replaced."""
    from cbl.outputs import program_files, same_files

    if not args.progress:
        _check_output(str(progress), "the progress file")
    named: dict[str, Path] = {"--progress": progress}
    if args.summary:
        named["--summary"] = Path(args.summary)
        named["--summary's journal"] = Path(args.summary + ".partial")
    if args.save_policy:
        named["--save-policy"] = Path(args.save_policy)
    if args.record:
        named["--record"] = Path(args.record)
    elif not (args.no_record or args.connect or args.spawn):  # (unless a viewer listens then)
        named["the default recording"] = Path(f"{name}.rrd")
    problem = same_files(named, program_files(args.file, checked))
    if problem is None and args.policy and args.save_policy and \
            os.path.realpath(args.policy) == os.path.realpath(args.save_policy):
        problem = (f"--save-policy {args.save_policy} would replace the --policy the run starts "
                   "from, and a stopped run could not --resume from it: save to another file")
    if problem:
        raise CblUsageError(problem)
    from cbl.outputs import holds_other, is_policy_file

    for flag, kind, ours in (("--save-policy", "a CBL policy", is_policy_file),
                             ("--summary", "a cbl run summary", _is_summary)):
        path = named.get(flag)
        why = holds_other(path, kind, ours) if path is not None else None
        if why:
            raise CblUsageError(f"{flag} {path} {why}")


def _is_summary(path: Path) -> bool:
    from cbl.outputs import json_object

    doc = json_object(path)
    return doc is not None and isinstance(doc.get("episodes"), list)


def _check_output(path: str | None, flag: str) -> None:
    """A file the run writes, checked before it starts: not a folder, in a folder that exists."""
    if path is None:
        return
    problem = output_problem(Path(path))
    if problem:
        raise CblUsageError(f"{flag} {path}: {problem}")


def _saved_progress(progress: Path, resume: bool, plan, params) -> tuple[list[dict[str, Any]], bool]:
    """(the episodes saved, whether the run is done) of the progress a run goes on from: checked
    before anything is opened, so that a refused --resume leaves every file as it was. Without
    --resume, saved progress is replaced only when its run is finished: an unfinished run, or
    a file that is not CBL progress, is the user's to keep."""
    from cbl.errors import CblDataError
    from cbl.learn.trial_file import check_resume, load_trial

    if resume:
        if not progress.exists():
            raise CblUsageError(f"--resume: no saved progress at {progress}")
        doc = check_resume(progress, plan, params)
        return doc["records"], bool(doc["done"])
    if progress.exists():
        try:
            doc = load_trial(progress)
        except CblDataError as e:
            raise CblUsageError(f"{e.message}; it is not replaced: remove it, or name another "
                                "file with --progress") from None
        if not doc["done"]:
            raise CblUsageError(f"{progress} holds an unfinished run ({len(doc['records'])} "
                                "episodes saved): --resume continues it; to start over, remove "
                                "the file or name another with --progress")
        progress.unlink()
    return [], False


def _plan(checked, args):
    from cbl.lang.checked import StageDef
    from cbl.learn.plan import Plan, plan_of

    if args.program is None and (args.experiment or checked.experiments):
        name = args.experiment or next(iter(checked.experiments))
        if name not in checked.experiments:
            from cbl.errors import did_you_mean

            raise CblUsageError(f"unknown experiment '{name}'{did_you_mean(name, list(checked.experiments))}")
        exp = checked.experiments[name]
        total = sum(st.episodes for st in exp.stages)
        if args.episodes is not None and args.episodes > total:
            raise CblUsageError(f"--episodes {args.episodes}: experiment '{name}' has {total} "
                                "episodes (--episodes runs its first N)")
        plan = plan_of(exp, seed=args.seed, trial=args.trial, episodes=args.episodes)
        if args.scene:
            _check_scenes(checked, args.scene)
            plan = Plan(plan.program, tuple(StageDef(s.episodes, tuple(args.scene), s.only)
                                            for s in plan.stages), plan.seed, plan.trial, name)
        return plan, name
    name = args.program or (list(checked.programs)[-1] if checked.programs else None)
    if name is None:
        raise CblUsageError(f"{args.file} declares no program")
    if name not in checked.programs:
        from cbl.errors import did_you_mean

        raise CblUsageError(f"unknown program '{name}'{did_you_mean(name, list(checked.programs))}")
    scenes = tuple(args.scene or ())
    _check_scenes(checked, scenes)
    return Plan(name, (StageDef(args.episodes or 5, scenes, ()),), args.seed, args.trial, name), name


def _check_scenes(checked, scenes) -> None:
    from cbl.errors import did_you_mean

    known = list(checked.robot.scenes)
    for s in scenes:
        if s not in known:
            raise CblUsageError(f"unknown scene '{s}'{did_you_mean(s, known)}")


def _viewer_listening() -> bool:
    try:
        with socket.create_connection(DEFAULT_VIEWER, timeout=0.2):
            return True
    except OSError:
        return False


def _recorder(args, checked, program, plant, name, learner, first: int = 0):
    if args.no_record:
        return None
    if args.connect:
        target = args.connect
    elif args.spawn:
        target = "spawn"
    elif args.record:
        target = args.record
    elif _viewer_listening():
        target = "rerun+http://%s:%d/proxy" % DEFAULT_VIEWER
    else:
        target = f"{name}.rrd"
    if first and target.lower().endswith(".rrd") and Path(target).exists():
        # a resumed run keeps the recording of the episodes before (a .rrd cannot be appended to)
        target = str(Path(target).with_suffix(f".from-{first}.rrd"))
    from cbl.record import Recorder

    from cbl.record.learning import learner_views

    return Recorder(target, checked=checked, program=program, plant=plant,
                    every=args.record_every, **learner_views(learner))


class _Collect(Observer):
    """Keeps what --summary reports of each episode. With a summary file, each episode is also
    appended to a journal beside it (``FILE.partial``, a JSON line an episode, written before
    the progress is saved), so that the summary a --resume writes holds the killed run's
    episodes too; the journal goes once the summary is written."""

    def __init__(self, path: Path | None = None, first: int = 0) -> None:
        self.path = path
        self.episodes: list[dict[str, Any]] = []
        self._journal = None
        if path is None:
            return
        from cbl.learn.store import write_atomic

        journal = self._journal_path()
        self.episodes = self._kept(first) if first else []
        text = "".join(json.dumps(e) + "\n" for e in self.episodes)
        write_atomic(journal, text.encode("utf-8"), "summary journal")
        self._journal = open(journal, "a", encoding="utf-8")

    def _journal_path(self) -> Path:
        assert self.path is not None
        return self.path.with_name(self.path.name + ".partial")

    def _kept(self, first: int) -> list[dict[str, Any]]:
        """The entries of the episodes before ``first``: from the journal of a run that did not
        finish, else from the summary of one that did."""
        assert self.path is not None
        entries: list[Any] = []
        journal = self._journal_path()
        try:
            if journal.is_file():
                for line in journal.read_text(encoding="utf-8").splitlines():
                    try:
                        entries.append(json.loads(line))
                    except ValueError:
                        break  # the line the kill cut
            elif self.path.is_file():
                entries = json.loads(self.path.read_text(encoding="utf-8"))["episodes"]
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
            entries = entries if isinstance(entries, list) else []
        return [e for e in entries if isinstance(e, dict) and isinstance(e.get("episode"), int)
                and e["episode"] < first]

    def save(self) -> None:
        """The summary, atomically; its journal is then no longer needed."""
        if self.path is None:
            return
        from cbl.learn.store import write_atomic

        text = json.dumps({"episodes": self.episodes}, indent=2) + "\n"
        write_atomic(self.path, text.encode("utf-8"), "summary")
        self.close()
        self._journal_path().unlink(missing_ok=True)

    def close(self) -> None:
        if self._journal is not None:
            self._journal.close()
            self._journal = None

    def on_episode_end(self, result, context) -> None:
        self.episodes.append({
            "episode": result.episode, "scene": result.scene, "seed": result.seed,
            "goal": result.goal, "outcome": result.result.outcome, "reward": result.reward,
            "context": dict(context), "message": result.message,
            "restores": list(result.restores),
            "transitions": [
                {"program": t.program, "depth": t.depth, "state": list(t.state),
                 "action": t.action_text, "binding": [list(b) for b in t.binding],
                 "next_state": list(t.next_state), "reward": t.reward, "ticks": t.ticks,
                 "reason": t.reason}
                for t in result.result.transitions],
        })
        if self._journal is not None:
            self._journal.write(json.dumps(self.episodes[-1]) + "\n")
            self._journal.flush()


class _Bar:
    """A rich progress bar over episodes with the running reward."""

    def __init__(self, total: int, label: str, first: int = 0):
        self.total, self.label, self.first = total, label, first
        self.goals = 0
        self.rpt: list[float] = []

    def __enter__(self):
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.p = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                          TimeElapsedColumn(), TextColumn("{task.fields[info]}"),
                          console=Console(file=sys.stderr))
        self.p.__enter__()
        self.task = self.p.add_task(self.label, total=self.total, completed=self.first, info="")
        return self

    def advance(self, rec) -> None:
        self.goals += bool(rec.goal)
        self.rpt.append(rec.reward_per_transition)
        last = self.rpt[-10:]
        self.p.update(self.task, advance=1,
                      info=f"{rec.scene}: {'goal' if rec.goal else 'no goal'}  "
                           f"reward/transition (last 10) {sum(last) / len(last):.3f}")

    def __exit__(self, *exc: object) -> None:
        self.p.__exit__(*exc)
