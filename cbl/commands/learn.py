"""learn a program's policies over an experiment's trials (the paper's section 4.2)"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from cbl.commands import seed
from cbl.errors import CblUsageError


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="a .cbl file with experiments")
    p.add_argument("--experiment", action="append", metavar="NAME",
                   help="an experiment of the file (repeatable; default: every experiment)")
    p.add_argument("--out", required=True, metavar="DIR", help="where results go")
    p.add_argument("--trials", type=int, metavar="N", help="trials per experiment (default: its own)")
    p.add_argument("--episodes", type=int, metavar="N", help="cap the episodes of each trial")
    p.add_argument("--jobs", type=int, default=max(1, (os.cpu_count() or 1)), metavar="J",
                   help="parallel processes (default: one per core)")
    p.add_argument("--seed", type=seed, default=0,
                   help="seed of the run: trial k of each experiment is seeded by (SEED, k) (default 0)")
    p.add_argument("--plant", default="mujoco", choices=("mujoco", "kinematic", "planar"),
                   help="mujoco: full physics (default); kinematic: the light model of docs/kinematic.md")
    p.add_argument("--physics-hz", type=float, metavar="HZ",
                   help="MuJoCo physics rate (default 500; 200 runs the experiments ~1.7x faster, "
                        "see robots/dexter/README.md for what it changes)")
    p.add_argument("--explore-off-after", type=int, metavar="N",
                   help="turn exploration off after N episodes (the robot protocol of Fig. 6)")
    p.add_argument("--reference", metavar="CSV", help="another run's curves.csv to draw beside these")
    p.add_argument("--resume", action="store_true",
                   help="continue unfinished trials in DIR from their last saved episode")


def run(args: argparse.Namespace) -> int:
    from cbl.lang.load import load_program

    for flag in ("trials", "episodes", "jobs"):
        v = getattr(args, flag)
        if v is not None and v < 1:
            raise CblUsageError(f"--{flag} must be at least 1, not {v}")
    if args.explore_off_after is not None and args.explore_off_after < 0:
        raise CblUsageError(f"--explore-off-after must be 0 or more, not {args.explore_off_after}")
    from cbl.plants import rate_options

    plant_options = rate_options(args.plant, args.physics_hz)
    plant_label = args.plant + "".join(f", {v:g} Hz physics" for _, v in plant_options)
    checked = load_program(args.file)
    names = args.experiment or list(checked.experiments)
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise CblUsageError(f"--experiment {', '.join(twice)} is given twice")
    if not names:
        raise CblUsageError(f"{args.file} declares no experiment")
    for n in names:
        if n not in checked.experiments:
            from cbl.errors import did_you_mean

            raise CblUsageError(f"unknown experiment '{n}'{did_you_mean(n, list(checked.experiments))}")
    if checked.robot is not None:  # (said once here, not by every trial's worker)
        from cbl.plants import plant_problem

        problem = plant_problem(args.plant, checked.robot)
        if problem:
            raise CblUsageError(problem)
    reference = None
    if args.reference:
        from cbl.learn.report import read_reference

        reference = read_reference(args.reference)
    if not args.out.strip():  # ('' would be the folder the command runs in)
        raise CblUsageError("--out names no folder: give one (it is made if it does not exist)")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise CblUsageError(f"--out {out}: not a directory (it is a file)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise CblUsageError(f"--out {out}: {e.strerror}") from None
    if not os.access(out, os.W_OK):
        raise CblUsageError(f"--out {out}: not writable")
    from cbl.learn.experiment import earlier_outputs, jobs_for, run_jobs, unfinished, unresumable
    from cbl.learn.lock import hold
    from cbl.learn.report import report_problem

    hold(out / ".cbl-learn.lock", f"--out {out}")
    from cbl.outputs import program_files

    reads = program_files(args.file, checked)
    if args.reference:
        reads += [Path(args.reference), Path(args.reference).parent / "summary.json"]
    problem = report_problem(out, names, reads)
    if problem:
        raise CblUsageError(problem)
    all_jobs = {name: jobs_for(args.file, name, range(args.trials or checked.experiments[name].trials),
                               seed=args.seed, plant=args.plant, out=out, resume=args.resume,
                               episodes=args.episodes, explore_after=args.explore_off_after,
                               plant_options=plant_options)
                for name in names}
    every = [j for js in all_jobs.values() for j in js]
    if not args.resume:  # a stopped run's trials are what --resume continues: not replaced
        stopped, unreadable = unfinished(every)
        if unreadable:
            raise CblUsageError(f"--out {out} holds {len(unreadable)} trial file(s) that cannot "
                                f"be read: {unreadable[0]}"
                                + (f" and {len(unreadable) - 1} more" if len(unreadable) > 1 else "")
                                + "; they are not replaced: remove them to start those trials "
                                "over, or use another --out")
        if stopped:
            shown = ", ".join(stopped[:3]) + (f" and {len(stopped) - 3} more" if len(stopped) > 3 else "")
            raise CblUsageError(f"--out {out} holds {len(stopped)} unfinished trial(s) ({shown}): "
                                "--resume continues them; to start over, remove them or use "
                                "another --out")
    refused = unresumable(every, checked)
    if refused:
        for f in refused:
            print(f"cbl learn: {f}", file=sys.stderr)
        print(f"cbl learn: {len(refused)} saved trial(s) cannot be resumed: nothing ran, nothing "
              f"written to {out} (its earlier results are as they were)", file=sys.stderr)
        return 1

    # the report is of this run's trials: a trial that failed (a checkpoint saved for another
    # plan, a plant error) is left out, and what its file holds is not read as this run's
    docs: dict[str, list[dict[str, Any]]] = {}
    failures: list[str] = []
    for name in names:
        jobs = all_jobs[name]
        trials = len(jobs)
        finished: dict[int, dict[str, Any]] = {}
        with _progress(f"{name} ({plant_label})", trials) as advance:
            def done(job, doc, err):
                if err:
                    failures.append(f"{name} trial {job.trial}: {err}")
                elif doc is not None:
                    finished[job.trial] = doc
                advance(job.trial, doc)

            run_jobs(jobs, args.jobs, done)
        if finished:
            docs[name] = [finished[t] for t in sorted(finished)]
    for f in failures:
        print(f"cbl learn: {f}", file=sys.stderr)
    if not docs:
        print(f"cbl learn: no trial finished: nothing written to {out} (its earlier results "
              "are as they were)", file=sys.stderr)
        return 1
    from cbl.learn.report import write_report

    written, summary = write_report(checked, docs, out, reference=reference)
    for p in written:
        print(f"wrote {p}")
    if summary:
        from cbl.learn.results_table import results_table

        print()
        print(results_table(summary, str(out / "summary.json")))
    earlier = earlier_outputs(out, every, names)
    if earlier:  # (kept: they may be a user's; but the figures and summary are not of them)
        shown = ", ".join(earlier[:3]) + (f" and {len(earlier) - 3} more" if len(earlier) > 3 else "")
        print(f"cbl learn: note: {out} also holds {len(earlier)} output(s) of an earlier run "
              f"({shown}); this report is not of them (remove them, or use another --out)",
              file=sys.stderr)
    return 1 if failures else 0


class _progress:
    """A rich progress bar over trials (plain lines when not a terminal)."""

    def __init__(self, label: str, total: int):
        self.label, self.total = label, total

    def __enter__(self):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.p = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                          TimeElapsedColumn(), TextColumn("{task.fields[info]}"))
        self.p.__enter__()
        self.task = self.p.add_task(self.label, total=self.total, info="")

        def advance(trial: int, doc: dict[str, Any] | None) -> None:
            info = ""
            if doc:
                recs = doc["records"]
                goals = sum(r["goal"] for r in recs)
                info = f"trial {trial}: {goals}/{len(recs)} episodes reached the goal"
            self.p.update(self.task, advance=1, info=info)

        return advance

    def __exit__(self, *exc: object) -> None:
        self.p.__exit__(*exc)
